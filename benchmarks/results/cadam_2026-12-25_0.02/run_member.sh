#!/usr/bin/env bash
# CADAM at d0 = 0.02 m, 2nd-1st with FAST_DAMBREAK, a second, equally valid member: the adaptive step's
# bound 0.95x the preset's (0.0028 s against 0.00295 s), to size a single run's scatter at this spacing
# (as the 0.025 m member); from a snapshot of the code (7e55f99's jaxsph, the same solver as a7e7d69's);
# resumable: the same command continues it from its last snapshot
cd /work/jaxsph_runs/s50/snap
export PYTHONPATH=/work/jaxsph_runs/s50/snap
/work/main/.venv/bin/python benchmarks/speed_accuracy.py run --case cadam --d0 0.02 --schemes 2nd-1st --dt-modes adaptive \
  --formulations fast_dambreak --scene-extra '{"dt": 0.0028}' --results /work/jaxsph_runs/s50/sa_results \
  --cadam-work /work/jaxsph_runs/s50/cadam_work --work /work/jaxsph_runs/s50/cadam_work/sa > /work/jaxsph_runs/s50/sa_0.02_member.log 2>&1
