#!/usr/bin/env bash
# CADAM, 2nd-1st with FAST_DAMBREAK, frictionless, 40 s, the dam breaks' defaults plus the close-pair
# guard Config.min_pair_distance = 0.5 (x d0; off by default), code cfbeebc; D=0.03 (the spacing whose
# run stopped at 14.87 s without it, cadam_2026-12-25_guard_0.03) or D=0.05 (its effect on the records,
# beside the pair-share run of cadam_2026-12-25_pair_share); resumable: the same command continues it
cd /work/jaxsph_runs/s53/snap2
export PYTHONPATH=/work/jaxsph_runs/s53/snap2
W=/work/jaxsph_runs/s53/close_pair
mkdir -p $W
/work/main/.venv/bin/python benchmarks/speed_accuracy.py run --case cadam --d0 ${D:-0.03} --schemes 2nd-1st --dt-modes adaptive \
  --formulations fast_dambreak --scene-extra '{"min_pair_distance": 0.5}' --results $W/sa_results --cadam-work $W/cadam_work \
  --work $W/cadam_work/sa >> $W/close_pair_${D:-0.03}.log 2>&1
