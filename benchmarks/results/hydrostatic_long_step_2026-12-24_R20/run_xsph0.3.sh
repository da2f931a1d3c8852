#!/usr/bin/env bash
# One surface XSPH for both kernels? 0.3 at R = 20 cm with the physical kernel (0.1 fails, 0.5 holds) and at
# R = 10 cm with the paper's kernel (0.1 holds, 0.5 fails), the paper's full tank (d0 = 0.5 cm, 10 s),
# STILL_WATER + LONG_STEP otherwise, side by side from a snapshot of the code (commit 146aca3; resumable).
SNAP=${SNAP:-/work/jaxsph_runs/s44/snap}
RUNS=/work/jaxsph_runs/s44
cd $SNAP
export PYTHONPATH=$SNAP
v() { /work/main/.venv/bin/python benchmarks/hydrostatic.py validate --d0 0.5 --t-end 10 --rsin $1 --schemes 2nd-1st \
      --extra "$(cat $RUNS/hydro_extra_$2_xsph0.3.json)" --results $RUNS/xsph0.3_results --work $RUNS/xsph0.3_work > $RUNS/xsph0.3_R$1_$2.log 2>&1; }
v 20 phys & v 10 frame &
wait
