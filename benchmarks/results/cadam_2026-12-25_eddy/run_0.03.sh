#!/usr/bin/env bash
# CADAM at d0 = 0.03 m, 2nd-1st with FAST_DAMBREAK, frictionless, 40 s, with the Smagorinsky eddy
# viscosity at C_s = 0.12 only (its baseline without: speed_accuracy_2026-12-24_0.03, an earlier code
# whose 0.05 m point moved by <= 0.012 per gauge to 6263007's); from 6263007's snapshot; resumable
cd /work/jaxsph_runs/s50/snap2
export PYTHONPATH=/work/jaxsph_runs/s50/snap2
W=/work/jaxsph_runs/s50/eddy
/work/main/.venv/bin/python benchmarks/speed_accuracy.py run --case cadam --d0 0.03 --schemes 2nd-1st --dt-modes adaptive \
  --formulations fast_dambreak --scene-extra '{"eddy_viscosity": 0.12}' --results $W/sa_results --cadam-work $W/cadam_work \
  --work $W/cadam_work/sa >> $W/eddy_0.03.log 2>&1
