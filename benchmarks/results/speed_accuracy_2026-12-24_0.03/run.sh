#!/usr/bin/env bash
# CADAM at d0 = 0.03 m, 2nd-1st with FAST_DAMBREAK (the finest spacing's headline setting; box 4 H0, the default),
# alone on the machine, from a snapshot of the code (c5470a7's jaxsph); resumable: the same command continues it
cd /work/jaxsph_runs/s41/snap
export PYTHONPATH=/work/jaxsph_runs/s41/snap
/work/main/.venv/bin/python benchmarks/speed_accuracy.py run --case cadam --d0 0.03 --schemes 2nd-1st --dt-modes adaptive \
  --formulations fast_dambreak --results /work/jaxsph_runs/s41/sa_results --cadam-work /work/jaxsph_runs/s41/cadam_work \
  --work /work/jaxsph_runs/s41/cadam_work/sa > /work/jaxsph_runs/s41/sa_0.03.log 2>&1
