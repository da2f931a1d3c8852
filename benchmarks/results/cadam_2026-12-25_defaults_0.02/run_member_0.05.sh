#!/usr/bin/env bash
# CADAM at d0 = 0.05 m, 2nd-1st with FAST_DAMBREAK, frictionless, 40 s, on the dam breaks' defaults of
# code 8af5fc9 (both pair guards), a second member: the adaptive step's bound 0.95x the preset's
# (0.0070 s against 0.00737 s), beside the close-pair run of cadam_2026-12-25_close_pair; resumable
cd /work/jaxsph_runs/s54/snap
export PYTHONPATH=/work/jaxsph_runs/s54/snap
W=/work/jaxsph_runs/s54/member05
mkdir -p $W
/work/main/.venv/bin/python benchmarks/speed_accuracy.py run --case cadam --d0 0.05 --schemes 2nd-1st --dt-modes adaptive \
  --formulations fast_dambreak --scene-extra '{"dt": 0.0070}' --results $W/sa_results --cadam-work $W/cadam_work \
  --work $W/cadam_work/sa >> $W/member_0.05.log 2>&1
