#!/usr/bin/env bash
# CADAM speed-accuracy points finer than 0.05 m (2026-12-24, later): FAST_DAMBREAK, both schemes side by side, 0.0375 then 0.03 m
cd /work/jaxsph_runs/s40/wt
PY=/work/main/.venv/bin/python
R=/work/jaxsph_runs/s40/sa_results
W=/work/jaxsph_runs/s40/cadam_work
export PYTHONPATH=/work/jaxsph_runs/s40/wt
for S in 2nd-1st 0th-0th; do
  ( for D in 0.0375 0.03; do  # 0.03 m was not run: the loops were stopped after 0.0375 m
      $PY benchmarks/speed_accuracy.py run --case cadam --d0 $D --schemes $S --dt-modes adaptive --formulations fast_dambreak --results $R --cadam-work $W --work $W/sa
    done ) > /work/jaxsph_runs/s40/sa_finer_$S.log 2>&1 &
done
wait
