#!/usr/bin/env bash
# G4 against Ritter over the first 10 s at d0 = 0.0375 m, FAST_DAMBREAK, both schemes side by side (box 4 H0, the new default)
cd /work/main
for S in 2nd-1st 0th-0th; do
  .venv/bin/python benchmarks/speed_accuracy.py run --case cadam_ritter --d0 0.0375 --schemes $S --dt-modes adaptive --formulations fast_dambreak --results /work/jaxsph_runs/s40/sa_results --work /work/jaxsph_runs/s40/ritter_work > /work/jaxsph_runs/s40/ritter_$S.log 2>&1 &
done
wait
