#!/usr/bin/env bash
# run_d0.5_long.sh's second batch: R = 24 cm (not run before), then 18 cm (0.069 % with the frame's
# stabilizer distance), one stream.
SNAP=${SNAP:-/work/jaxsph_runs/s43/snap}
RUNS=/work/jaxsph_runs/s43
EXTRA=$(cat $RUNS/hydro_extra_phys.json)
cd $SNAP
export PYTHONPATH=$SNAP
v() { /work/main/.venv/bin/python benchmarks/hydrostatic.py validate --d0 0.5 --t-end 10 --rsin $1 --schemes 2nd-1st \
      --extra "$EXTRA" --results $RUNS/d0.5_results --work $RUNS/d0.5_work > $RUNS/d0.5_R$1.log 2>&1; }
v 24; v 18
