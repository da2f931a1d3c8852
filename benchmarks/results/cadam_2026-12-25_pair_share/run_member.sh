#!/usr/bin/env bash
# CADAM at d0 = 0.02 m, 2nd-1st with FAST_DAMBREAK, frictionless, 40 s, the second member (the adaptive
# step's bound 0.95x the preset's, 0.0028 s) again, with the pair-share guard (Config.max_pair_share =
# 1.0): without it this member stopped at 7.55 s (a particle kicked to 129 m/s); resumable
W=/work/jaxsph_runs/s51/member
mkdir -p $W
.venv/bin/python benchmarks/speed_accuracy.py run --case cadam --d0 0.02 --schemes 2nd-1st --dt-modes adaptive \
  --formulations fast_dambreak --scene-extra '{"dt": 0.0028, "max_pair_share": 1.0}' --results $W/sa_results \
  --cadam-work $W/cadam_work --work $W/cadam_work/sa >> $W/member.log 2>&1
