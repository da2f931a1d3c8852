#!/usr/bin/env bash
# The long-step map with the viscous Laplacian $3 ("signed" by default): d0 = 0.5 cm, the paper's 10 s,
# STILL_WATER (its extrapolated PPE start included) + LONG_STEP's re-projections and surface XSPH, for R = $1 cm
# with the kernel frame $2 ("physical" or "computational", the paper's), from a snapshot of the code (SNAP, a git
# worktree; resumable).
SNAP=${SNAP:?a worktree of the code}
R=${1:?R in cm}; FRAME=${2:?kernel frame}; VL=${3:-signed}
RUNS=${RUNS:-/work/jaxsph_runs/signed}
mkdir -p $RUNS
X='{"relaxation_target": "initial", "wall_vstar": "gravity", "free_surface_frame": "physical", "clamp_wall_pressure": false, "hydrostatic_split": true, "normal_walls": "below", "surface_cone": true, "shifting": false, "ppe_guess": "extrapolated", "reproject": 4, "reproject_tol": 0.001, "xsph_eps": 0.1, "adaptive_dt": true, "dt": 1.0, "kernel_frame": "'$FRAME'", "viscous_laplacian": "'$VL'"}'
cd $SNAP
export PYTHONPATH=$SNAP
LOG=$RUNS/${VL}_R${R}_$FRAME.log
echo "$(date -u) start, code $(git -C $SNAP rev-parse --short HEAD)" >> $LOG
/work/main/.venv/bin/python benchmarks/hydrostatic.py validate --d0 0.5 --t-end 10 --rsin $R --schemes 2nd-1st \
  --extra "$X" --results $RUNS/results --work $RUNS/work >> $LOG 2>&1
echo "$(date -u) exit $?" >> $LOG
