#!/usr/bin/env bash
# The paper's full tank (d0 = 0.5 cm, 10 s) with STILL_WATER + LONG_STEP at the force limit (the
# time-to-solution set) and the kernel round in the physical frame (hydro_extra_phys.json), with the
# dynamic stabilizer measuring physical distances (commit 7589ebd): R = 16 and 20 cm, which failed with
# the frame's stabilizer distance (NaN at 0.89 s; growth from 5 s), side by side from a snapshot of the
# code (resumable: the same command continues each run); then 24 cm.
SNAP=${SNAP:-/work/jaxsph_runs/s43/snap}
RUNS=/work/jaxsph_runs/s43
EXTRA=$(cat $RUNS/hydro_extra_phys.json)
cd $SNAP
export PYTHONPATH=$SNAP
v() { /work/main/.venv/bin/python benchmarks/hydrostatic.py validate --d0 0.5 --t-end 10 --rsin $1 --schemes 2nd-1st \
      --extra "$EXTRA" --results $RUNS/d0.5_results --work $RUNS/d0.5_work > $RUNS/d0.5_R$1.log 2>&1; }
( v 20; v 24 ) &
( v 16 ) &
wait
