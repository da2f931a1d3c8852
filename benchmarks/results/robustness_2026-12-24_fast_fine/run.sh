#!/usr/bin/env bash
# FAST_DAMBREAK at d0 = 0.05 m, both schemes, two more step bounds each (7.5x, 8.5x), side by side
cd /work/jaxsph_runs/s39/wt
PY=/work/main/.venv/bin/python
export PYTHONPATH=/work/jaxsph_runs/s39/wt
for S in 2nd-1st 0th-0th; do
  $PY benchmarks/robustness.py run --tag fast_$S --d0 0.05 --scheme $S --factors 7.5 8.5 \
      --over '{"courant": 0.3, "ppe_tol": 0.0001}' --work /work/jaxsph_runs/s39/rb --results /work/jaxsph_runs/s39/rb_results \
      --name robustness_fine > /work/jaxsph_runs/s39/rb_$S.log 2>&1 &
done
wait
