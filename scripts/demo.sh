#!/usr/bin/env bash
# The README's main job: install dependencies, build the examples, and run the most complete example
# programs present. Today: functional grasp synthesis for a box-shaped tool with a button pressed by
# the index finger (codex-synthesize), then the force-closure metrics of the shipped example grasps.
# The end-to-end MuJoCo pipeline replaces these when it lands.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build --parallel "$(nproc)" --target codex-grasp-metrics codex-synthesize
echo "== functional grasps: box 6 x 8 x 12 cm, button at (0.03, 0, 0.02) pressed along -x by the index finger"
build/examples/synthesize/codex-synthesize --object box:0.03,0.04,0.06 --p-act 0.03,0,0.02 --d-act -1,0,0 \
  --fingers index --count 3 --seed 1 --out build/demo_candidates.json
python3 -c 'import json; d = json.load(open("build/demo_candidates.json")); [print("candidate", i, "l_bar %.3f" % c["l_bar"], "actuation", c["actuation_finger"], "solve %.1f ms" % (1e3 * c["solve_time_s"])) for i, c in enumerate(d["candidates"])]; print(d["stats"])' 2>/dev/null || cat build/demo_candidates.json
metrics=build/examples/grasp_metrics/codex-grasp-metrics
for grasp in examples/grasp_metrics/data/tetrahedron.csv examples/grasp_metrics/data/antipodal.csv; do
  echo "== $grasp"
  "$metrics" --mu 0.5 --edges 8 "$grasp"
done
