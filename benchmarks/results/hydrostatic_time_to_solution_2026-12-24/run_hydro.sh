#!/usr/bin/env bash
# The paper's full tank (d0 = 0.5 cm, 10 s) with STILL_WATER + LONG_STEP at the force limit, R = 6 then 10 cm, each alone
cd /work/jaxsph_runs/s40/wt2
export PYTHONPATH=/work/jaxsph_runs/s40/wt2
EXTRA=$(cat /work/jaxsph_runs/s40/hydro_extra.json)
for R in 6 10; do
  /work/main/.venv/bin/python benchmarks/hydrostatic.py validate --d0 0.5 --t-end 10 --rsin $R --schemes 2nd-1st --extra "$EXTRA" --results /work/jaxsph_runs/s40/hydro_results --work /work/jaxsph_runs/s40/hydro_work
done
