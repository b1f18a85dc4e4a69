#!/usr/bin/env python3
"""Issue 22, end to end: the example tasks' candidates from NLopt's SLSQP and from codex's SQP
(fast setting), paired by task and seed. Reads codex-demo's output folders
RUNS/<solver>_s<seed>/<task>/ (report.json, candidates.json), or per_run.jsonl, the extract of
them this script writes with --extract (the records keep that, not the 65 MB of folders)."""
import json, math, os, sys, statistics as st

ROOT = sys.argv[1] if len(sys.argv) > 1 else "/tmp/e2e/runs"
EXTRACT = "--extract" in sys.argv
FROM_FILE = ROOT.endswith(".jsonl")
ROWS = {}
if FROM_FILE:
    for line in open(ROOT):
        r = json.loads(line)
        ROWS[(r["solver"], r["seed"], r["task"])] = r
TASKS = ["spray_plant", "glue_wood", "grind_salt", "illuminate_toy", "pump_soap",
         "clean_keyboard", "spray_plant_mesh"]

def wilson(k, n, z=1.96):
    if n == 0: return (0, 0)
    p = k / n; d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d; h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0, c - h), min(1, c + h))

def load(solver, seed, task):
    if FROM_FILE:
        return ROWS.get((solver, seed, task))
    d = f"{ROOT}/{solver}_s{seed}/{task}"
    if not os.path.exists(f"{d}/report.json"): return None
    r = json.load(open(f"{d}/report.json")); c = json.load(open(f"{d}/candidates.json"))
    a = r["analytic"]
    return {
        "avg": a["average"]["success"], "avg_n": a["average"]["trials"],
        "oracle": a["oracle"]["success"], "oracle_n": a["oracle"]["trials"],
        "stab": a["average"]["grasp_stability"], "act": a["average"]["correct_actuation"],
        "held": c["synthesis_rounds"]["held"], "rounds": len(c["synthesis_rounds"]["rounds"]),
        "screened": len(c["screening"]["screened"]),
        "restarts": c["restarts"], "feasible": c["feasible"],
        "syn_s": c.get("synthesis_seconds", float("nan")), "sel_s": c["seconds"],
        "lbar": st.mean(x["l_bar"] for x in c["candidates"]),
        "policy_every": r["policy_every_candidate"]["success"],
        "fails": a["average"]["failures"],
        "dropped": a["average"]["dropped"],
        "scr_stab": st.mean(x["summary"]["grasp_stability"] for x in c["screening"]["screened"]),
        "scr_score": st.mean(x["score"] for x in c["screening"]["screened"]),
    }

seeds = (sorted({k[1] for k in ROWS}) if FROM_FILE
         else sorted({int(d.split("_s")[1]) for d in os.listdir(ROOT) if "_s" in d}))
if EXTRACT:
    with open("per_run.jsonl", "w") as f:
        for seed in seeds:
            for task in TASKS:
                for solver in ["nlopt", "codex"]:
                    x = load(solver, seed, task)
                    if x: f.write(json.dumps({"solver": solver, "seed": seed, "task": task, **x}) + "\n")
print(f"seeds {seeds}\n")
hdr = ("| task | solver | Analytical average (trials) [95 %] | oracle-best, mean over seeds | "
       "held in screening / screened | screening: grasp stability, score (all screened) | Analytical grasp stability, dropped | synthesis s (restarts, feasible) | mean l_bar kept |")
print(hdr); print("|" + "---|" * 9)
pooled = {"nlopt": [0, 0], "codex": [0, 0]}
paired = []
for task in TASKS:
    for solver in ["nlopt", "codex"]:
        rows = [x for x in (load(solver, s, task) for s in seeds) if x]
        if not rows: continue
        k = sum(round(x["avg"] * x["avg_n"]) for x in rows); n = sum(x["avg_n"] for x in rows)
        pooled[solver][0] += k; pooled[solver][1] += n
        lo, hi = wilson(k, n)
        print(f"| {task} | {solver} | {100*k/n:.1f} % ({n}) [{100*lo:.1f}, {100*hi:.1f}] | "
              f"{100*st.mean(x['oracle'] for x in rows):.0f} % | "
              f"{sum(x['held'] for x in rows)} / {sum(x['screened'] for x in rows)} | "
              f"{st.mean(x['scr_stab'] for x in rows):.2f}, {st.mean(x['scr_score'] for x in rows):.2f} | "
              f"{st.mean(x['stab'] for x in rows):.2f}, {st.mean(x['dropped'] for x in rows):.2f} | "
              f"{sum(x['syn_s'] for x in rows):.1f} ({sum(x['restarts'] for x in rows)}, "
              f"{sum(x['feasible'] for x in rows)}) | {st.mean(x['lbar'] for x in rows):.3f} |")
    for s in seeds:
        a, b = load("nlopt", s, task), load("codex", s, task)
        if a and b: paired.append((task, s, a, b))
print()
for solver, (k, n) in pooled.items():
    if n:
        lo, hi = wilson(k, n)
        print(f"pooled Analytical average {solver}: {100*k/n:.1f} % of {n} [{100*lo:.1f}, {100*hi:.1f}]")
if paired:
    d = [b["avg"] - a["avg"] for _, _, a, b in paired]
    do = [b["oracle"] - a["oracle"] for _, _, a, b in paired]
    ts = [a["syn_s"] / b["syn_s"] for _, _, a, b in paired if b["syn_s"] > 0]
    def ci(v):
        m = st.mean(v); h = 1.96 * st.stdev(v) / math.sqrt(len(v)) if len(v) > 1 else float("nan")
        return f"{100*m:+.1f} ± {100*h:.1f} points"
    print(f"paired (task, seed) = {len(paired)}: Analytical average codex - nlopt {ci(d)}; "
          f"oracle-best {ci(do)}")
    for key, what in [("stab", "Analytical grasp stability"), ("scr_stab", "screening grasp stability"),
                      ("scr_score", "screening score"), ("lbar", "mean l_bar kept")]:
        v = [b[key] - a[key] for _, _, a, b in paired]
        m = st.mean(v); h = 1.96 * st.stdev(v) / math.sqrt(len(v)) if len(v) > 1 else float("nan")
        print(f"  {what}: codex - nlopt {m:+.3f} ± {h:.3f} (higher / lower {sum(x > 0 for x in v)} / {sum(x < 0 for x in v)})")
    print(f"  codex higher / equal / lower Analytical average: "
          f"{sum(x > 0 for x in d)} / {sum(x == 0 for x in d)} / {sum(x < 0 for x in d)}")
    syn_n = sum(a["syn_s"] for *_, a, b in paired); syn_c = sum(b["syn_s"] for *_, a, b in paired)
    print(f"  synthesis seconds in all: nlopt {syn_n:.1f}, codex {syn_c:.1f} (ratio {syn_n/syn_c:.2f}); "
          f"median per-run ratio {st.median(ts):.2f}")
    fn = sum(a["feasible"] for *_, a, b in paired); fc = sum(b["feasible"] for *_, a, b in paired)
    rn = sum(a["restarts"] for *_, a, b in paired); rc = sum(b["restarts"] for *_, a, b in paired)
    print(f"  restarts (feasible): nlopt {rn} ({fn}), codex {rc} ({fc}); "
          f"seconds per feasible: nlopt {1000*syn_n/fn:.1f} ms, codex {1000*syn_c/fc:.1f} ms (2 threads, wall)")
    rr = sum(a["rounds"] for *_, a, b in paired), sum(b["rounds"] for *_, a, b in paired)
    print(f"  synthesis rounds: nlopt {rr[0]}, codex {rr[1]}")
