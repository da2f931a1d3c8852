#!/usr/bin/env bash
# The stability sweep with the defaults on the current code: R = 2-24 cm, d0 = 2.5 cm, 1 s, both schemes side by side
cd /work/main
for S in 2nd-1st 0th-0th; do
  .venv/bin/python benchmarks/hydrostatic.py sweep --d0 2.5 --t-end 1.0 --schemes $S --results /work/jaxsph_runs/s40/sweep_results_$S --work /work/jaxsph_runs/s40/sweep_work > /work/jaxsph_runs/s40/sweep_$S.log 2>&1 &
done
wait
