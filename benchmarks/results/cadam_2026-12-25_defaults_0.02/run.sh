#!/usr/bin/env bash
# CADAM at d0 = 0.02 m, 2nd-1st with FAST_DAMBREAK, frictionless, 40 s, on the dam breaks' defaults of
# code 8af5fc9 (pair-share guard 1.0 and close-pair guard min_pair_distance = 0.5, both now defaults;
# the adaptive step's bound the preset's, as the first 0.02 m member); resumable: the same command
# continues it
cd /work/jaxsph_runs/s54/snap
export PYTHONPATH=/work/jaxsph_runs/s54/snap
W=/work/jaxsph_runs/s54/run
mkdir -p $W
/work/main/.venv/bin/python benchmarks/speed_accuracy.py run --case cadam --d0 0.02 --schemes 2nd-1st --dt-modes adaptive \
  --formulations fast_dambreak --results $W/sa_results --cadam-work $W/cadam_work \
  --work $W/cadam_work/sa >> $W/defaults_0.02.log 2>&1
