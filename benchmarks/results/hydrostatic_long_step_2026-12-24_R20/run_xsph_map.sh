#!/usr/bin/env bash
# The physical kernel's d0 = 0.5 cm, 10 s map with the surface XSPH at 0.5 (after run_d0.5_xsph.sh), R = 10, 18,
# 22, 24 cm, two at a time from a snapshot of the code (commit 146aca3; resumable). (R = 10 cm with the paper's
# kernel at 0.5 crossed a wall at 8.7-9.0 s: run_d0.5_xsph_frame.sh.)
SNAP=${SNAP:-/work/jaxsph_runs/s44/snap}
RUNS=/work/jaxsph_runs/s44
cd $SNAP
export PYTHONPATH=$SNAP
p() { /work/main/.venv/bin/python benchmarks/hydrostatic.py validate --d0 0.5 --t-end 10 --rsin $1 --schemes 2nd-1st \
      --extra "$(cat $RUNS/hydro_extra_phys_xsph0.5.json)" --results $RUNS/xsph_results --work $RUNS/xsph_work > $RUNS/xsph_R$1.log 2>&1; }
( p 10; p 22 ) &
( p 18; p 24 ) &
wait
