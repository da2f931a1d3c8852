#!/usr/bin/env bash
# 2nd-1st FAST_DAMBREAK at d0 = 0.0375 m again, with the search box 3.0 m (4 H0) above the wall tops:
# the run with the default 1.5 m stopped at 8.9 s on one spray particle leaving the box
cd /work/jaxsph_runs/s40/wt2
export PYTHONPATH=/work/jaxsph_runs/s40/wt2
/work/main/.venv/bin/python benchmarks/speed_accuracy.py run --case cadam --d0 0.0375 --schemes 2nd-1st --dt-modes adaptive --formulations fast_dambreak --scene-extra '{"headroom": 3.0}' --results /work/jaxsph_runs/s40/sa_results --cadam-work /work/jaxsph_runs/s40/cadam_work --work /work/jaxsph_runs/s40/cadam_work/sa
