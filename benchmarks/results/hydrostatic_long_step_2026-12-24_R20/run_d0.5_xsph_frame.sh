#!/usr/bin/env bash
# The accuracy cost of the stronger surface XSPH: the paper's full tank (d0 = 0.5 cm, 10 s), R = 10 cm,
# STILL_WATER + LONG_STEP with the paper's kernel (round in the frame), surface XSPH 0.1 (LONG_STEP's) and 0.5,
# side by side from a snapshot of the code (commit 146aca3; resumable).
SNAP=${SNAP:-/work/jaxsph_runs/s44/snap}
RUNS=/work/jaxsph_runs/s44
cd $SNAP
export PYTHONPATH=$SNAP
v() { /work/main/.venv/bin/python benchmarks/hydrostatic.py validate --d0 0.5 --t-end 10 --rsin $1 --schemes 2nd-1st \
      --extra "$(cat $RUNS/hydro_extra_frame_xsph$2.json)" --results $RUNS/xsph_frame_results --work $RUNS/xsph_frame_work > $RUNS/xsph_frame_R$1_$2.log 2>&1; }
v 10 0.1 & v 10 0.5 &
wait
