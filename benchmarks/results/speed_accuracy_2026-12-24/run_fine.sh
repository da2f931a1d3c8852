#!/usr/bin/env bash
# CADAM speed-accuracy points at d0 = 0.05 m (2026-12-24): FAST_DAMBREAK, then the adaptive defaults, both schemes side by side
cd /work/jaxsph_runs/s39/wt
PY=/work/main/.venv/bin/python
R=/work/jaxsph_runs/s39/sa_results
W=/work/jaxsph_runs/s39/cadam_work
export PYTHONPATH=/work/jaxsph_runs/s39/wt
for S in 2nd-1st 0th-0th; do
  ( $PY benchmarks/speed_accuracy.py run --case cadam --d0 0.05 --schemes $S --dt-modes adaptive --formulations fast_dambreak --results $R --cadam-work $W --work $W/sa &&
    $PY benchmarks/speed_accuracy.py run --case cadam --d0 0.05 --schemes $S --dt-modes adaptive --formulations default --results $R --cadam-work $W --work $W/sa ) > /work/jaxsph_runs/s39/sa_fine_$S.log 2>&1 &
done
wait
