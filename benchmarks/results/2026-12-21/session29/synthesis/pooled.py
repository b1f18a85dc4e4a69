"""Session 29, issue 22: not part of the rule (written after the runs). The polished set's
object-by-object difference from NLopt in mean l_bar and restart success, pooled over seeds 11-15:
the mean of the five per-seed differences, with a 95 % interval from the per-seed intervals
(half-width / 1.96 as each seed's standard error, independent seeds).
usage: python3 pooled.py"""
import math, os, re

HERE = os.path.dirname(os.path.abspath(__file__))
TITLE = ('l_bar and restart success object by object, codex_sqp reg. 0 resets smoothed + polish 75 '
         'against nlopt_slsqp')
per_object = {}
for seed in range(11, 16):
    lines = open(os.path.join(HERE, f'seed{seed}.txt')).read().splitlines()
    start = next(i for i, l in enumerate(lines) if l.startswith(TITLE))
    for line in lines[start + 1:]:
        if line.startswith('Object-balanced'):
            break
        cells = [c.strip() for c in line.strip().strip('|').split('|')]
        if len(cells) != 7 or cells[0] in ('object',) or cells[0].startswith('---'):
            continue
        d, hw = re.match(r'([+-][\d.]+) ± ([\d.]+)', cells[3]).groups()
        sd, shw = re.match(r'([+-]\d+) ± (\d+) %', cells[6]).groups()
        per_object.setdefault(cells[0], []).append((float(d), float(hw), float(sd), float(shw)))
print('| object | mean l_bar, polished - NLopt, per seed | pooled (95 %) | restart success, pooled |')
print('|---|---|---|---|')
for name, rows in per_object.items():
    n = len(rows)
    mean = sum(r[0] for r in rows) / n
    half = 1.96 * math.sqrt(sum((r[1] / 1.96) ** 2 for r in rows)) / n
    smean = sum(r[2] for r in rows) / n
    shalf = 1.96 * math.sqrt(sum((r[3] / 1.96) ** 2 for r in rows)) / n
    flag = ' (lower)' if mean + half < 0 else (' (higher)' if mean - half > 0 else '')
    print(f'| {name} | {", ".join(f"{r[0]:+.3f}" for r in rows)} | {mean:+.3f} ± {half:.3f}{flag} '
          f'| {smean:+.0f} ± {shalf:.0f} % |')
