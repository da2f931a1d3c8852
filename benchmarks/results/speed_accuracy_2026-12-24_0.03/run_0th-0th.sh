#!/usr/bin/env bash
# CADAM at d0 = 0.03 m, 0th-0th with FAST_DAMBREAK (box 4 H0), alone, from a snapshot of the code (16318c4's jaxsph)
cd /work/jaxsph_runs/s41/snap2
export PYTHONPATH=/work/jaxsph_runs/s41/snap2
/work/main/.venv/bin/python benchmarks/speed_accuracy.py run --case cadam --d0 0.03 --schemes 0th-0th --dt-modes adaptive \
  --formulations fast_dambreak --results /work/jaxsph_runs/s41/sa_results --cadam-work /work/jaxsph_runs/s41/cadam_work \
  --work /work/jaxsph_runs/s41/cadam_work/sa > /work/jaxsph_runs/s41/sa_0.03_0th-0th.log 2>&1
