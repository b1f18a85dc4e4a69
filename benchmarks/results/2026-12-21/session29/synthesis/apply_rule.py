"""Session 29, issue 22: decision_rule.txt (session 28's rule) applied to
grasp_synthesis_benchmark's outputs for seeds 11-15 (seed11.txt ... seed15.txt), for the polished
set and, beside it, the one-reset fast setting. usage: python3 apply_rule.py"""
import os, re, statistics as st

HERE = os.path.dirname(os.path.abspath(__file__))
SETS = {'polished': ('codex_sqp, step regularisation, 0 resets, smoothed l*, polish 75',
                     'codex_sqp reg. 0 resets smoothed + polish 75'),
        'one reset': ('codex_sqp, step regularisation, 1 reset, smoothed l*',
                      'codex_sqp reg. 1 reset smoothed')}
for name, (summary, label) in SETS.items():
    ratios, ok_time, ok_quality = [], True, True
    print(f'== {name} ({label})')
    for seed in range(11, 16):
        text = open(os.path.join(HERE, f'seed{seed}.txt')).read()
        nlopt = float(re.search(r'LEAP over objects: median ([\d.]+) ms', text).group(1))
        ms = float(re.search(re.escape(f'LEAP with {summary}: median ') + r'([\d.]+) ms',
                             text).group(1))
        m = re.search(re.escape(f'nlopt_slsqp 0.') + r'\d+, ' + re.escape(label) +
                      r' ([\d.]+); mean l_bar lower beyond the interval on (\d+) objects, higher '
                      r'on (\d+); restart success lower on (\d+), higher on (\d+)', text)
        balanced, lower, higher, s_lower, s_higher = m.groups()
        wall = re.search(r'# wall ([\d.]+) s', text)
        ratios.append(nlopt / ms)
        ok_time &= ms <= 5.0
        ok_quality &= int(lower) <= 1 and int(s_lower) == 0
        print(f'  seed {seed}: NLopt {nlopt:.1f} ms, set {ms:.1f} ms, ratio {nlopt / ms:.2f}x; '
              f'l_bar lower on {lower}, higher on {higher}; success lower on {s_lower}, higher on '
              f'{s_higher}; balanced mean l_bar {balanced}; run {wall.group(1) if wall else "?"} s')
    ok_ratio = st.median(ratios) >= 3.74
    print(f'  1. every seed <= 5 ms: {"met" if ok_time else "NOT met"}')
    print(f'  2. median ratio {st.median(ratios):.2f}x >= 3.74x: {"met" if ok_ratio else "NOT met"}')
    print(f'  3. quality on every seed: {"met" if ok_quality else "NOT met"}')
    print(f'  rule: {"MET" if ok_time and ok_ratio and ok_quality else "not met"}')
