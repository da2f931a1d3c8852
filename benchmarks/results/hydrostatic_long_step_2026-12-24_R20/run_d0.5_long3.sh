#!/usr/bin/env bash
# The paper's full tank (d0 = 0.5 cm, 10 s), STILL_WATER + LONG_STEP at the force limit, physical kernel
# (hydro_extra_phys.json): R = 18 and 22 cm, the two the previous map left out, side by side from a snapshot
# of the code (commit 146aca3; resumable: the same command continues each run).
SNAP=${SNAP:-/work/jaxsph_runs/s44/snap}
RUNS=/work/jaxsph_runs/s43
EXTRA=$(cat $RUNS/hydro_extra_phys.json)
cd $SNAP
export PYTHONPATH=$SNAP
v() { /work/main/.venv/bin/python benchmarks/hydrostatic.py validate --d0 0.5 --t-end 10 --rsin $1 --schemes 2nd-1st \
      --extra "$EXTRA" --results $RUNS/d0.5_results --work $RUNS/d0.5_work > /work/jaxsph_runs/s44/d0.5_R$1.log 2>&1; }
v 18 & v 22 &
wait
