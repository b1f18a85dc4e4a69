#!/usr/bin/env bash
# Issue 22, session 27: the trained policy (default budget) from each solver's candidates.
demo=/work/main/build/examples/mujoco/codex-demo
for job in "spray_plant 3" "spray_plant 4" "glue_wood 1" "glue_wood 2"; do
  set -- $job; task=$1; seed=$2
  for solver in nlopt codex; do
    out=/tmp/pol27/runs/${task}_${solver}_s${seed}; mkdir -p $out
    s=$(date +%s)
    $demo --task $task --no-render --video 0 --threads 2 --seed $seed \
      --synthesis-solver $solver --out $out > $out/$task.log 2>&1
    echo "$task $seed $solver rc=$? wall=$(( $(date +%s) - s )) s" >> /tmp/pol27/progress.txt
  done
done
echo done >> /tmp/pol27/progress.txt
