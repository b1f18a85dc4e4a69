#!/usr/bin/env python3
"""Compare two codex-demo run folders of the same task and seed, figure by figure.

    python3 benchmarks/compare_run_folders.py BEFORE/spray_plant AFTER/spray_plant

Reads report.json, goal.json, candidates.json, policy.json, training.json, best_validation.json
and training.csv of each folder and prints every value that differs, ignoring what measures time
(seconds, rates, thread counts). Exits 0 when the figures are identical, 1 otherwise. Used to show
that a refactoring leaves a run's results unchanged (the runs are deterministic by seed).
Python 3 standard library only.
"""
import csv
import json
import sys

RUN_FILES = ["report.json", "goal.json", "candidates.json", "policy.json", "training.json",
             "best_validation.json"]
# Fields that measure time, not the method: left out of the comparison.
TIME_FIELDS = {"seconds", "training_seconds", "validation_seconds", "solve_time_s",
               "synthesis_seconds", "episodes_per_second", "communication_per_update", "threads"}


def without_time(value):
    if isinstance(value, dict):
        return {k: without_time(v) for k, v in value.items()
                if k not in TIME_FIELDS and not k.endswith("_s")}
    if isinstance(value, list):
        return [without_time(v) for v in value]
    return value


def differences(a, b, path):
    if type(a) is not type(b):
        return [f"{path}: {str(a)[:80]} != {str(b)[:80]}"]
    if isinstance(a, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'the second' if k not in a else 'the first'}")
            else:
                out += differences(a[k], b[k], f"{path}.{k}")
        return out
    if isinstance(a, list):
        if len(a) != len(b):
            return [f"{path}: {len(a)} entries != {len(b)}"]
        out = []
        for i, (x, y) in enumerate(zip(a, b)):
            out += differences(x, y, f"{path}[{i}]")
        return out
    return [] if a == b else [f"{path}: {str(a)[:80]} != {str(b)[:80]}"]


def csv_rows(path):
    with open(path, newline="") as f:
        return [{k: v for k, v in row.items() if k != "seconds"} for row in csv.DictReader(f)]


def main(argv):
    if len(argv) != 3 or argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if len(argv) == 2 else 2
    first, second = argv[1], argv[2]
    found = []
    for name in RUN_FILES:
        try:
            with open(f"{first}/{name}") as f:
                a = without_time(json.load(f))
            with open(f"{second}/{name}") as f:
                b = without_time(json.load(f))
        except OSError as e:
            found.append(f"{name}: {e}")
            continue
        d = differences(a, b, name)
        print(f"{name}: {len(d)} differences")
        found += d
    d = differences(csv_rows(f"{first}/training.csv"), csv_rows(f"{second}/training.csv"),
                    "training.csv")
    print(f"training.csv: {len(d)} differences")
    found += d
    for line in found:
        print("  " + line)
    print("identical figures" if not found else f"{len(found)} differences")
    return 0 if not found else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
