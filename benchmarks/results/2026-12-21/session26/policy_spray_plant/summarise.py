#!/usr/bin/env python3
"""spray_plant at codex-demo's default budget, the policy trained on each solver's candidates."""
import json, os, sys
root = sys.argv[1] if len(sys.argv) > 1 else "/tmp/pol/runs"
print("| seed | solver | policy success [95 %] | its failures | Analytical average | oracle-best | training episodes | synthesis s |")
print("|---|---|---|---|---|---|---|---|")
for seed in (1, 2):
    for solver in ("nlopt", "codex"):
        d = f"{root}/{solver}_s{seed}/spray_plant"
        if not os.path.exists(d): d = f"{root}/{solver}_s{seed}"  # the records keep the two files only
        if not os.path.exists(f"{d}/report.json"): continue
        r = json.load(open(f"{d}/report.json")); c = json.load(open(f"{d}/candidates.json"))
        p = r["policy"]; a = r["analytic"]
        lo, hi = p["intervals"]["success"]
        fails = ", ".join(f"{v} {k}" for k, v in p["failures"].items() if v)
        t = r["training"]
        eps = t.get("episodes", t.get("episodes_trained", "?"))
        print(f"| {seed} | {solver} | {100*p['success']:.0f} % [{100*lo:.0f}, {100*hi:.0f}] | {fails or 'none'} | "
              f"{100*a['average']['success']:.1f} % | {100*a['oracle']['success']:.0f} % | {eps} | {c['synthesis_seconds']:.2f} |")
