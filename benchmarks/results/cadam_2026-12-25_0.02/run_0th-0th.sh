#!/usr/bin/env bash
# CADAM at d0 = 0.02 m, 0th-0th with FAST_DAMBREAK (box 4 H0, the default), from a snapshot of the
# code (a7e7d69's jaxsph); resumable: the same command continues it from its last snapshot
cd /work/jaxsph_runs/s49/snap
export PYTHONPATH=/work/jaxsph_runs/s49/snap
/work/main/.venv/bin/python benchmarks/speed_accuracy.py run --case cadam --d0 0.02 --schemes 0th-0th --dt-modes adaptive \
  --formulations fast_dambreak --results /work/jaxsph_runs/s49/sa_results --cadam-work /work/jaxsph_runs/s49/cadam_work \
  --work /work/jaxsph_runs/s49/cadam_work/sa > /work/jaxsph_runs/s49/sa_0.02_0th-0th.log 2>&1
