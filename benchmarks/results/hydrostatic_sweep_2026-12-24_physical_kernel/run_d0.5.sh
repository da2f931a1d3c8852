#!/usr/bin/env bash
# The paper's full tank (d0 = 0.5 cm, 10 s) with STILL_WATER + LONG_STEP at the force limit (the
# time-to-solution set) and the kernel round in the physical frame (hydro_extra_phys.json), two runs
# side by side from a snapshot of the code (resumable: the same command continues each run):
# first R = 20 and 18 cm (where the frame's kernel failed: R = 16 at 2.5 s, 18 in the first chunk),
# then 24 and 16, then 2 / 6 / 10 cm (against the frame's kernel's 0.015 / 0.018 / 0.029 %).
SNAP=${SNAP:-/work/jaxsph_runs/s42/snap}  # a worktree of commit cd2799d
RUNS=/work/jaxsph_runs/s42
EXTRA=$(cat $RUNS/hydro_extra_phys.json)
cd $SNAP
export PYTHONPATH=$SNAP
v() { /work/main/.venv/bin/python benchmarks/hydrostatic.py validate --d0 0.5 --t-end 10 --rsin $1 --schemes 2nd-1st \
      --extra "$EXTRA" --results $RUNS/d0.5_results --work $RUNS/d0.5_work > $RUNS/d0.5_R$1.log 2>&1; }
( v 20; v 24; v 2; v 10 ) &
( v 18; v 16; v 6 ) &
wait
