#!/usr/bin/env bash
# The paper's full tank (d0 = 0.5 cm, 10 s), STILL_WATER + LONG_STEP with the surface XSPH raised from 0.1 to
# 0.5 (hydro_extra_phys_xsph0.5.json), physical kernel: R = 20 cm (which crosses a wall at 0.1) and then 16 cm
# (bursts at 0.1), from a snapshot of the code (commit 146aca3; resumable).
SNAP=${SNAP:-/work/jaxsph_runs/s44/snap}
RUNS=/work/jaxsph_runs/s44
EXTRA=$(cat $RUNS/hydro_extra_phys_xsph0.5.json)
cd $SNAP
export PYTHONPATH=$SNAP
v() { /work/main/.venv/bin/python benchmarks/hydrostatic.py validate --d0 0.5 --t-end 10 --rsin $1 --schemes 2nd-1st \
      --extra "$EXTRA" --results $RUNS/xsph_results --work $RUNS/xsph_work > $RUNS/xsph_R$1.log 2>&1; }
for r in "$@"; do v $r; done
