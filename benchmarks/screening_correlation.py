#!/usr/bin/env python3
"""How well the grasp screening's score predicts each kept candidate's evaluation (issue 62).

For every committed run folder (a report.json whose candidates carry a screening_score and whose
analytic.per_candidate holds each candidate's Analytical evaluation over the test starts, in the
same order), this compares the screening's order of the kept candidates with their evaluated
grasp stability and success:
  - Spearman's rank correlation per run (average ranks for ties; runs where either side is
    constant are left out), and its mean over runs;
  - pooled concordance: over every pair of candidates of the same run that differ in both the
    score and the evaluated figure, the fraction ordered the same way (0.5 is chance), with a
    Wilson 95 % interval over the pairs;
  - how often the screening's first choice is the run's most stable candidate, and the mean
    stability gap between the most stable candidate and the first choice.
The figures compared: grasp stability, lifted, held (lifted with the grasp stable; runs since it
was recorded), mean reward and success. On the arm, grasp stability counts a trial the IK stopped
before the lift as stable, so it rewards grasps the arm cannot lift; held and lifted do not.
Python 3 standard library only.

    python3 benchmarks/screening_correlation.py [--robot panda] [DIR ...]

DIR defaults to benchmarks/results. Only runs made with --robot ROBOT (report.json's "robot")
are counted.
"""
import argparse
import json
import math
import os
import sys


def ranks(values):
    order = sorted(range(len(values)), key=lambda i: values[i])
    r = [0.0] * len(values)
    i = 0
    while i < len(order):
        j = i
        while j + 1 < len(order) and values[order[j + 1]] == values[order[i]]:
            j += 1
        for k in range(i, j + 1):
            r[order[k]] = (i + j) / 2.0 + 1
        i = j + 1
    return r


def spearman(x, y):
    if len(set(x)) < 2 or len(set(y)) < 2:
        return None
    rx, ry = ranks(x), ranks(y)
    mx, my = sum(rx) / len(rx), sum(ry) / len(ry)
    sxy = sum((a - mx) * (b - my) for a, b in zip(rx, ry))
    sxx = sum((a - mx) ** 2 for a in rx)
    syy = sum((b - my) ** 2 for b in ry)
    return sxy / math.sqrt(sxx * syy)


def wilson(k, n, z=1.96):
    if n == 0:
        return (float("nan"), float("nan"))
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (c - h, c + h)


def runs(dirs, robot):
    for top in dirs:
        for root, _, files in sorted(os.walk(top)):
            if "report.json" not in files:
                continue
            with open(os.path.join(root, "report.json")) as f:
                r = json.load(f)
            if r.get("robot", "floating") != robot:
                continue
            cands = r.get("candidates", {}).get("candidates", [])
            per = r.get("analytic", {}).get("per_candidate", [])
            if len(cands) < 2 or len(per) != len(cands):
                continue
            if any("screening_score" not in c for c in cands):
                continue
            yield root, r.get("task", "?"), [c["screening_score"] for c in cands], per


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dirs", nargs="*", default=[os.path.join(os.path.dirname(__file__), "results")])
    ap.add_argument("--robot", default="panda")
    a = ap.parse_args()
    found = list(runs(a.dirs, a.robot))
    if not found:
        print("no run folders with screening scores and per-candidate evaluations", file=sys.stderr)
        return 1
    print(f"{len(found)} runs (robot {a.robot}), {sum(len(s) for _, _, s, _ in found)} candidates")
    keys = ["grasp_stability", "lifted", "mean_reward", "success"]
    if all("held" in p for _, _, _, per in found for p in per):
        keys.insert(1, "held")
    for key in keys:
        rhos, agree, pairs = [], 0, 0
        for _, _, score, per in found:
            y = [p[key] for p in per]
            rho = spearman(score, y)
            if rho is not None:
                rhos.append(rho)
            for i in range(len(score)):
                for j in range(i + 1, len(score)):
                    ds, dy = score[i] - score[j], y[i] - y[j]
                    if ds == 0 or dy == 0:
                        continue
                    pairs += 1
                    agree += (ds > 0) == (dy > 0)
        lo, hi = wilson(agree, pairs)
        mean_rho = sum(rhos) / len(rhos) if rhos else float("nan")
        print(f"{key}: mean Spearman {mean_rho:+.2f} over {len(rhos)} runs; concordant pairs "
              f"{agree}/{pairs} = {agree / pairs if pairs else float('nan'):.2f} "
              f"[{lo:.2f}, {hi:.2f}]")
    first_best, gaps = 0, []
    for _, _, score, per in found:
        stab = [p["grasp_stability"] for p in per]
        first = max(range(len(score)), key=lambda i: (score[i], -i))
        first_best += stab[first] == max(stab)
        gaps.append(max(stab) - stab[first])
    print(f"first choice is the most stable candidate in {first_best}/{len(found)} runs; "
          f"mean stability gap to the most stable {100 * sum(gaps) / len(gaps):.1f} points")
    return 0


if __name__ == "__main__":
    sys.exit(main())
