#!/usr/bin/env bash
# The adaptive defaults (bound 4x the fixed step), 2nd-1st, d0 = 0.0375 m, started when the FAST_DAMBREAK 2nd-1st point stopped
cd /work/jaxsph_runs/s40/wt
PYTHONPATH=/work/jaxsph_runs/s40/wt /work/main/.venv/bin/python benchmarks/speed_accuracy.py run --case cadam --d0 0.0375 --schemes 2nd-1st --dt-modes adaptive --formulations default --results /work/jaxsph_runs/s40/sa_results --cadam-work /work/jaxsph_runs/s40/cadam_work --work /work/jaxsph_runs/s40/cadam_work/sa
