#!/usr/bin/env bash
# Issue 22: the example tasks end to end with each synthesis solver (candidates-level: Analytical
# baseline and oracle over the kept candidates; the policy trained 16 episodes only).
set -u
demo=/work/main/build/examples/mujoco/codex-demo
for seed in 1 2 3 4 5; do
  for task in spray_plant glue_wood grind_salt illuminate_toy pump_soap clean_keyboard spray_plant_mesh; do
    for solver in nlopt codex; do
      out=/tmp/e2e/runs/${solver}_s${seed}
      mkdir -p $out
      [ -f $out/$task/report.json ] && continue
      s=$(date +%s.%N)
      $demo --task $task --budget 16 --fixed-budget --no-render --video 0 --threads 2 --seed $seed \
        --synthesis-solver $solver --out $out > $out/$task.log 2>&1
      rc=$?
      e=$(date +%s.%N)
      echo "$seed $task $solver rc=$rc wall=$(echo "$e - $s" | bc)" >> /tmp/e2e/progress.txt
    done
  done
done
echo done >> /tmp/e2e/progress.txt
