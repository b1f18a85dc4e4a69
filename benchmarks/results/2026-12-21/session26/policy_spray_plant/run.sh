#!/usr/bin/env bash
# Issue 22: spray_plant with the trained policy (default budget) from each solver's candidates.
demo=/work/main/build/examples/mujoco/codex-demo
for seed in 1 2; do
  for solver in nlopt codex; do
    out=/tmp/pol/runs/${solver}_s${seed}; mkdir -p $out
    s=$(date +%s)
    $demo --task spray_plant --no-render --video 0 --threads 2 --seed $seed \
      --synthesis-solver $solver --out $out > $out/spray_plant.log 2>&1
    echo "$seed $solver rc=$? wall=$(( $(date +%s) - s )) s" >> /tmp/pol/progress.txt
  done
done
echo done >> /tmp/pol/progress.txt
