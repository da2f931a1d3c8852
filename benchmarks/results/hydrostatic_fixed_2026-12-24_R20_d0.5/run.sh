#!/usr/bin/env bash
# R = 20 cm over the paper's 10 s at the paper's d0 = 0.5 cm and fixed step 1e-4 s (1e5 steps, ~3.5 h alone),
# 2nd-1st, STILL_WATER with the physical kernel (its stabilizer distance and search), from a snapshot of the
# code (SNAP, a git worktree of the commit named in the log). Resumable: the same command continues the run
# from the last state in $RUNS/work (a SIGTERM writes the last completed 200-step chunk).
SNAP=${SNAP:?a worktree of the code}
RUNS=${RUNS:-/work/jaxsph_runs/d0.5_fixed_R20_guess}  # the extrapolated start (STILL_WATER's since 2026-12-24, evening)
mkdir -p $RUNS
X='{"relaxation_target": "initial", "wall_vstar": "gravity", "free_surface_frame": "physical", "clamp_wall_pressure": false, "normal_walls": "below", "surface_cone": true, "shifting": false, "hydrostatic_split": true, "ppe_guess": "extrapolated", "kernel_frame": "physical"}'
cd $SNAP
export PYTHONPATH=$SNAP
echo "$(date -u) start, code $(git -C $SNAP rev-parse --short HEAD)" >> $RUNS/R20.log
/work/main/.venv/bin/python benchmarks/hydrostatic.py sweep --d0 0.5 --t-end 10.0 --rsin 20 --schemes 2nd-1st \
  --extra "$X" --results $RUNS/results --work $RUNS/work >> $RUNS/R20.log 2>&1
echo "$(date -u) exit $?" >> $RUNS/R20.log
