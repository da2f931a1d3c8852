#!/usr/bin/env bash
# CADAM at d0 = 0.025 m, 2nd-1st with FAST_DAMBREAK, a second, equally valid member: the adaptive step's
# bound 0.95x the preset's (0.0035 s against 0.00369 s), to size a single run's scatter at this spacing;
# from the same snapshot (387d792's jaxsph); resumable: the same command continues it
cd /work/jaxsph_runs/s48/snap
export PYTHONPATH=/work/jaxsph_runs/s48/snap
/work/main/.venv/bin/python benchmarks/speed_accuracy.py run --case cadam --d0 0.025 --schemes 2nd-1st --dt-modes adaptive \
  --formulations fast_dambreak --scene-extra '{"dt": 0.0035}' --results /work/jaxsph_runs/s48/sa_results \
  --cadam-work /work/jaxsph_runs/s48/cadam_work --work /work/jaxsph_runs/s48/cadam_work/sa > /work/jaxsph_runs/s48/sa_0.025_member.log 2>&1
