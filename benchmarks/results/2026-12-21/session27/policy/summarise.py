#!/usr/bin/env python3
"""Issue 22, session 27: the trained policy at codex-demo's default budget from each solver's
candidates (run.sh), with session 26's spray_plant seeds 1-2 beside them."""
import json, os, sys
here = os.path.dirname(os.path.abspath(__file__))
root = sys.argv[1] if len(sys.argv) > 1 else "/tmp/pol27/runs"
s26 = os.path.join(here, "..", "..", "session26", "policy_spray_plant")
print("| task | seed | solver | policy success [95 %] | its failures | Analytical average | oracle-best | training episodes | synthesis s |")
print("|---|---|---|---|---|---|---|---|---|")
rows = [("spray_plant", s, v, f"{s26}/{v}_s{s}") for s in (1, 2) for v in ("nlopt", "codex")]
rows += [(t, s, v, f"{root}/{t}_{v}_s{s}") for t, s in (("spray_plant", 3), ("spray_plant", 4),
         ("glue_wood", 1), ("glue_wood", 2)) for v in ("nlopt", "codex")]
for task, seed, solver, d in rows:
    if os.path.exists(f"{d}/{task}/report.json"): d = f"{d}/{task}"  # a run folder, or the records' copy
    if not os.path.exists(f"{d}/report.json"): continue
    r = json.load(open(f"{d}/report.json")); c = json.load(open(f"{d}/candidates.json"))
    p = r["policy"]; a = r["analytic"]
    lo, hi = p["intervals"]["success"]
    fails = ", ".join(f"{v} {k}" for k, v in p["failures"].items() if v)
    t = r["training"]
    eps = t.get("episodes", t.get("episodes_trained", "?"))
    print(f"| {task} | {seed} | {solver} | {100*p['success']:.0f} % [{100*lo:.0f}, {100*hi:.0f}] | {fails or 'none'} | "
          f"{100*a['average']['success']:.1f} % | {100*a['oracle']['success']:.0f} % | {eps} | {c['synthesis_seconds']:.2f} |")
