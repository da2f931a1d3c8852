#!/usr/bin/env bash
# CADAM speed-accuracy points of 2026-12-24: the adaptive defaults and FAST_DAMBREAK, both schemes, side by side
cd /work/jaxsph_runs/s39/wt
PY=/work/main/.venv/bin/python
R=/work/jaxsph_runs/s39/sa_results
W=/work/jaxsph_runs/s39/cadam_work
export PYTHONPATH=/work/jaxsph_runs/s39/wt
$PY benchmarks/speed_accuracy.py run --case cadam --schemes 2nd-1st --dt-modes adaptive --formulations default fast_dambreak --results $R --cadam-work $W --work $W/sa > /work/jaxsph_runs/s39/sa_a.log 2>&1 &
$PY benchmarks/speed_accuracy.py run --case cadam --schemes 0th-0th --dt-modes adaptive --formulations default fast_dambreak --results $R --cadam-work $W --work $W/sa > /work/jaxsph_runs/s39/sa_b.log 2>&1 &&
$PY benchmarks/speed_accuracy.py run --case cadam --schemes 0th-0th --dt-modes fixed --d0 0.15 --results $R --cadam-work $W --work $W/sa >> /work/jaxsph_runs/s39/sa_b.log 2>&1 &
wait
