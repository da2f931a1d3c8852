#!/usr/bin/env bash
# CADAM at d0 = 0.025 m, 0th-0th with FAST_DAMBREAK (box 4 H0, the default), alone on the machine,
# from a snapshot of the code (387d792's jaxsph); resumable: the same command continues it
cd /work/jaxsph_runs/s48/snap
export PYTHONPATH=/work/jaxsph_runs/s48/snap
/work/main/.venv/bin/python benchmarks/speed_accuracy.py run --case cadam --d0 0.025 --schemes 0th-0th --dt-modes adaptive \
  --formulations fast_dambreak --results /work/jaxsph_runs/s48/sa_results --cadam-work /work/jaxsph_runs/s48/cadam_work \
  --work /work/jaxsph_runs/s48/cadam_work/sa > /work/jaxsph_runs/s48/sa_0.025_0th-0th.log 2>&1
