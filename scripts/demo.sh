#!/usr/bin/env bash
# The README's main job: install dependencies, build the examples, and run the most complete example
# program present. Today that is codex-grasp-metrics on the shipped example grasps; the end-to-end
# MuJoCo pipeline replaces it when it lands.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build --parallel "$(nproc)" --target codex-grasp-metrics
metrics=build/examples/grasp_metrics/codex-grasp-metrics
for grasp in examples/grasp_metrics/data/tetrahedron.csv examples/grasp_metrics/data/antipodal.csv; do
  echo "== $grasp"
  "$metrics" --mu 0.5 --edges 8 "$grasp"
done
