#!/usr/bin/env python3
"""Throughput of codex.min_weight_metric_batch from Python against the C++ batch in the same run.

    PYTHONPATH=build/python python3 benchmarks/python_batch_benchmark.py [build/benchmarks/force_closure_benchmark]

Grasps: 4 contacts, 4 pyramid edges, mu 0.5, random force-closure grasps on a sphere (the C++
benchmark's BM_MinWeightBatch uses random force-closure grasps on spheres, boxes and cylinders).
Prints grasps/s per thread count for Python (median of 7 calls on 60,000 grasps, the time including
the NumPy argument checks and the result arrays), then runs BM_MinWeightBatch (60 grasps, in cache) and BM_MinWeightBatchSphereStream (60,000
grasps of the distribution drawn here) for the C++ figures.
"""
import json
import statistics
import subprocess
import sys
import time

import numpy as np

import codex


def force_closure_grasps(count, rng):
    out_p, out_n = [], []
    while len(out_p) < count:
        d = rng.normal(size=(4096, 4, 3))
        d /= np.linalg.norm(d, axis=2, keepdims=True)
        P, N = 0.05 * d, -d
        fc = codex.min_weight_metric_batch(P, N)["force_closure"]
        out_p.extend(P[fc])
        out_n.extend(N[fc])
    return np.array(out_p[:count]), np.array(out_n[:count])


def main():
    rng = np.random.default_rng(7)
    P, N = force_closure_grasps(60000, rng)
    results = {}
    for threads in (1, 2):
        for gradient in (False, True):
            times = []
            for _ in range(7):
                t0 = time.perf_counter()
                codex.min_weight_metric_batch(P, N, threads=threads, gradient=gradient)
                times.append(time.perf_counter() - t0)
            rate = len(P) / statistics.median(times)
            results[f"python threads={threads} gradient={gradient}"] = rate
            print(f"python  threads={threads} gradient={gradient!s:5}  {rate / 1e6:.3f} M grasps/s")
    if len(sys.argv) > 1:
        out = subprocess.run([sys.argv[1], "--benchmark_filter=BM_MinWeightBatch",
                              "--benchmark_repetitions=5", "--benchmark_format=json"],
                             capture_output=True, text=True, check=True)
        for b in json.loads(out.stdout)["benchmarks"]:
            if b.get("aggregate_name") == "median":
                rate = b["items_per_second"]
                print(f"C++     {b['run_name']:40}  {rate / 1e6:.3f} M grasps/s")


if __name__ == "__main__":
    main()
