#!/usr/bin/env bash
# The adaptive defaults at d0 = 0.05 m, both schemes, bounds 3.8x and 4.2x the fixed step (the chart's 4x beside them), side by side
cd /work/jaxsph_runs/s39/wt2
PY=/work/main/.venv/bin/python
export PYTHONPATH=/work/jaxsph_runs/s39/wt2
for S in 2nd-1st 0th-0th; do
  $PY benchmarks/robustness.py run --tag default_$S --d0 0.05 --scheme $S --factors 4.2 3.8 \
      --work /work/jaxsph_runs/s39/rb --results /work/jaxsph_runs/s39/rb_results \
      --name robustness_fine > /work/jaxsph_runs/s39/rbd_$S.log 2>&1 &
done
wait
