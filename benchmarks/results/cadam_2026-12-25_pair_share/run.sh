#!/usr/bin/env bash
# CADAM at d0 = 0.05 m, 2nd-1st with FAST_DAMBREAK, frictionless, 40 s, with the pair-share guard
# (Config.max_pair_share = 1.0): its effect on the records, beside the same run without it
# (results/cadam_2026-12-25_eddy/speed_accuracy/..._eddy_viscosity0.0.json, code 6263007); resumable
W=/work/jaxsph_runs/s51
mkdir -p $W
.venv/bin/python benchmarks/speed_accuracy.py run --case cadam --d0 ${D:-0.05} --schemes 2nd-1st --dt-modes adaptive \
  --formulations fast_dambreak --scene-extra '{"max_pair_share": 1.0}' --results $W/sa_results --cadam-work $W/cadam_work \
  --work $W/cadam_work/sa >> $W/pair_share_${D:-0.05}.log 2>&1
