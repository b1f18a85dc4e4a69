"""Session 28, issue 22: the polishing solve's development runs (seeds 1-5), from polish_raw.txt.xz.

Each section of the raw file is one run of paired_polish.cpp (one object, one seed, one variant);
its name says which: nl_<object>_<seed> (NLopt and the one-reset fast setting, for the objects
session 27's paired_restarts_raw.txt lacks), p<N>_... (the one-reset fast setting + a polish of at
most N evaluations, no limit on its resets; p0 is the fast setting itself), r0p<N>r<R>_... (no
reset in the first solve, polish of at most N evaluations with R resets; r0p<N>_... has no limit on
them; r0p0 has neither reset nor polish), x5.../x4... (first solve's xtol_rel 1e-5 / 1e-4),
allr0p100r1 (infeasible ends polished too).
NLopt's candidates for the other objects are session 27's (same starts, same code path).

Prints, per variant and seed, the rule's quality test against NLopt (objects with mean l_bar lower /
higher beyond the 95 % interval, restart success lower) and the evaluations per feasible candidate
over the fast setting's (median over the benchmark's eight objects); then, per object, candidates at
or above NLopt's median l_bar per 10,000 evaluations.
usage: python3 analyse_polish.py [variant ...]
"""
import lzma, math, os, re, statistics as st, sys

HERE = os.path.dirname(os.path.abspath(__file__))
RAW27 = os.path.join(HERE, '../../session27/synthesis/paired_restarts_raw.txt')
SECTIONS = {}
name = None
with lzma.open(os.path.join(HERE, 'polish_raw.txt.xz'), 'rt') as f:
    for line in f:
        if line.startswith('== '):
            name = line[3:].strip().removesuffix('.txt')
            SECTIONS[name] = []
        else:
            SECTIONS[name].append(line)


def parse(section, solver):
    d, hdr = {}, {}
    for line in SECTIONS[section]:
        if line.startswith('#'):
            m = re.match(r'# (\S+) seed (\d+) (\S+): feasible (\d+) of (\d+)', line)
            if m and m.group(3) == solver:
                hdr['feasible'] = int(m.group(4))
                hdr['attempts'] = int(m.group(5))
            m = re.match(r'# evals main (\d+) polish (\d+)', line)
            if m and solver == 'fast':
                hdr['evals'] = int(m.group(1)) + int(m.group(2))
            continue
        p = line.split()
        if len(p) == 5 and p[2] == solver:
            d[int(p[3])] = float(p[4])
    return d, hdr


def nlopt(o, s):
    if o in ('sphere', 'capsule'):
        return parse(f'nl_{o}_{s}', 'nlopt')[0]
    d = {}
    for line in open(RAW27):
        p = line.split()
        if not line.startswith('#') and p[0] == o and p[1] == str(s) and p[2] == 'nlopt':
            d[int(p[3])] = float(p[4])
    return d


def section(v, o, s):
    if v == '0' and o in ('sphere', 'capsule'):
        return f'nl_{o}_{s}'
    return (f'p{v}' if v[0].isdigit() else v) + f'_{o}_{s}'


def mean_se(v):
    return st.mean(v), st.stdev(v) / math.sqrt(len(v))


OBJECTS = ['sphere', 'box', 'cylinder', 'capsule', 'spray', 'flashlight', 'meshsphere', 'meshbox',
           'gridsphere']
BENCH = OBJECTS[:-1]  # gridsphere is the pipeline's form of the mesh sphere, not a benchmark row
variants = sys.argv[1:] or ['0', '30', '50', '100', '300', 'r0p0', 'r0p75', 'r0p100', 'r0p150', 'r0p50r0',
                            'r0p50r1', 'r0p75r1', 'r0p100r1', 'r0p1000r1', 'x5p50', 'x4p50',
                            'x5r0p100', 'allr0p100r1']
for v in variants:
    print(f'== {v}')
    for s in range(1, 6):
        lower, higher, success_lower, ratios = [], [], 0, []
        for o in OBJECTS:
            nl = nlopt(o, s)
            f, h = parse(section(v, o, s), 'fast')
            _, h0 = parse(section('0', o, s), 'fast')
            (m1, s1), (m2, s2) = mean_se(list(nl.values())), mean_se(list(f.values()))
            half = 1.96 * math.hypot(s1, s2)
            if o in BENCH:
                if m2 - m1 < -half:
                    lower.append(o)
                elif m2 - m1 > half:
                    higher.append(o)
                # restart success: normal-approximation interval on 200 restarts each
                pa, pb = len(nl) / 200, h['feasible'] / h['attempts']
                if pb - pa < -1.96 * math.sqrt(pa * (1 - pa) / 200 + pb * (1 - pb) / 200):
                    success_lower += 1
                ratios.append((h['evals'] / h['feasible']) / (h0['evals'] / h0['feasible']))
        print(f'  seed {s}: l_bar lower on {len(lower)} {lower}, higher on {len(higher)}; '
              f'success lower on {success_lower}; evaluations per feasible x{st.median(ratios):.2f}')
print('\ncandidates with l_bar >= NLopt\'s median (that object and seed) per 10,000 evaluations, '
      'seeds 1-5')
print('object      ' + ' '.join(f'{v:>10s}' for v in variants))
for o in OBJECTS:
    row = []
    for v in variants:
        good = evals = 0
        for s in range(1, 6):
            med = st.median(nlopt(o, s).values())
            f, h = parse(section(v, o, s), 'fast')
            good += sum(1 for x in f.values() if x >= med - 1e-9)
            evals += h['evals']
        row.append(f'{1e4 * good / evals:10.2f}')
    print(f'{o:11s} ' + ' '.join(row))

# The chosen variant (no reset + polish 75 with one reset) against NLopt from the same starts, on
# the restarts both make feasible (session 27's paired comparison), seeds 1-5 pooled.
print('\nno reset + polish 75 (r0p75r1) - NLopt, paired by start, seeds 1-5 [95 %]')
for o in OBJECTS:
    d = []
    for s in range(1, 6):
        nl = nlopt(o, s)
        f, _ = parse(section('r0p75r1', o, s), 'fast')
        d += [f[k] - nl[k] for k in set(f) & set(nl)]
    print(f'  {o:11s} {st.mean(d):+.3f} +- {1.96 * st.stdev(d) / math.sqrt(len(d)):.3f} '
          f'(n = {len(d)})')
