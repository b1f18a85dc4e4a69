#!/usr/bin/env bash
# The README's main job: install dependencies, build codex-demo, and run the whole CoDex pipeline in
# MuJoCo on the default task (spray_plant): goal pose by cross-entropy search, functional grasp
# candidates, the Analytical baseline, PPO training of the grasp-move-actuate primitive, evaluation,
# and a report (Markdown, JSON, PNG renders). The budget here finishes in a few minutes on 2 cores;
# the figures in benchmarks/README.md use larger ones. Extra arguments go to codex-demo
# (e.g. --budget 20000, --resume after Ctrl-C, --all).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build --parallel "$(nproc)" --target codex-demo
report=$(build/examples/mujoco/codex-demo --task spray_plant --budget 6000 --trials 50 --out build/demo --overwrite "$@")
echo "== report: $report"
cat "$report"
