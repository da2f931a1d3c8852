#!/usr/bin/env bash
# CADAM at d0 = 0.03 m, 2nd-1st with FAST_DAMBREAK, frictionless, 40 s, code 49edc32, on the dam breaks' current
# defaults (the pair-share guard max_pair_share = 1.0 on); its baseline without the guard is the
# eddy_viscosity 0.0 point at 0.03 m (speed_accuracy_2026-12-24_0.03, an earlier code); resumable
cd /work/jaxsph_runs/s53/snap
export PYTHONPATH=/work/jaxsph_runs/s53/snap
W=/work/jaxsph_runs/s53/guard
mkdir -p $W
/work/main/.venv/bin/python benchmarks/speed_accuracy.py run --case cadam --d0 0.03 --schemes 2nd-1st --dt-modes adaptive \
  --formulations fast_dambreak --results $W/sa_results --cadam-work $W/cadam_work \
  --work $W/cadam_work/sa >> $W/guard_0.03.log 2>&1
