import sys, collections, math, statistics as st
def ci(v):
    if len(v) < 2: return float('nan')
    return 1.96 * st.stdev(v) / math.sqrt(len(v))
d = collections.defaultdict(dict)
for fn in sys.argv[1:]:
    for line in open(fn):
        if line.startswith('#'): continue
        name, seed, solver, att, lb = line.split()
        d[(name, int(seed))].setdefault(solver, {})[int(att)] = float(lb)
pooled = collections.defaultdict(list)
for (name, seed), s in sorted(d.items()):
    n, f = s.get('nlopt', {}), s.get('fast', {})
    common = sorted(set(n) & set(f))
    diff = [f[a] - n[a] for a in common]
    fo = [f[a] for a in set(f) - set(n)]; no = [n[a] for a in set(n) - set(f)]
    pooled[name] += diff
    print(f"{name:10s} seed {seed}: nlopt {len(n):3d} mean {st.mean(n.values()):.3f} | fast {len(f):3d} mean {st.mean(f.values()):.3f} "
          f"(diff {st.mean(f.values())-st.mean(n.values()):+.3f}) | both {len(common):3d}: fast-nlopt {st.mean(diff):+.3f} +- {ci(diff):.3f}, "
          f"nlopt on them {st.mean([n[a] for a in common]):.3f} | fast-only {len(fo):3d} mean {st.mean(fo) if fo else float('nan'):.3f} | nlopt-only {len(no):3d} mean {st.mean(no) if no else float('nan'):.3f}")
for name, v in pooled.items():
    print(f"{name}: pooled paired diff {st.mean(v):+.3f} +- {ci(v):.3f} over {len(v)} restarts, fast higher on {sum(x>1e-4 for x in v)}, lower on {sum(x<-1e-4 for x in v)}")
# From the same 200 starts: how many candidates reach NLopt's own median l_bar (per object and seed).
print()
tot = collections.defaultdict(lambda: [0, 0])
for (name, seed), s in sorted(d.items()):
    n, f = s.get('nlopt', {}), s.get('fast', {})
    med = st.median(n.values())
    cn = sum(v >= med for v in n.values()); cf = sum(v >= med for v in f.values())
    tot[name][0] += cn; tot[name][1] += cf
    print(f"{name:10s} seed {seed}: candidates with l_bar >= NLopt's median {med:.3f}: nlopt {cn}, fast {cf}")
for name, (cn, cf) in tot.items():
    print(f"{name}: over the seeds, nlopt {cn}, fast {cf}")
# The best five candidates from the same 200 starts (what a caller keeping five gets), mean l_bar.
print()
wins = collections.defaultdict(lambda: [0, 0, 0])
for (name, seed), s in sorted(d.items()):
    n = sorted(s.get('nlopt', {}).values(), reverse=True)[:5]; f = sorted(s.get('fast', {}).values(), reverse=True)[:5]
    dn, df = st.mean(n), st.mean(f)
    w = wins[name]; w[0 if df > dn + 1e-4 else 1 if df < dn - 1e-4 else 2] += 1
    print(f"{name:10s} seed {seed}: best five, mean l_bar: nlopt {dn:.3f}, fast {df:.3f}")
for name, (hi, lo, eq) in wins.items():
    print(f"{name}: fast's best five higher on {hi} seeds, lower on {lo}, equal on {eq}")
