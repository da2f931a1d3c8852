#!/usr/bin/env bash
# The paper's full case with the paper's kernel (kernel_frame "computational"): d0 = 0.5 cm, the paper's 10 s,
# STILL_WATER + LONG_STEP at the force limit (re-projections 4, surface XSPH 0.1), for R = $1 cm with the viscous
# Laplacian $2 ("dissipative", LONG_STEP's, "signed" or "scheme") and the viscosity $3 (default the paper's
# 9.8e-3 cm^2/s), from a snapshot of the code (SNAP, a git worktree; resumable).
SNAP=${SNAP:?a worktree of the code}
R=${1:?R in cm}; VL=${2:-dissipative}; NU=${3:-0.0098}
RUNS=${RUNS:-/work/jaxsph_runs/viscous}
mkdir -p $RUNS
X='{"relaxation_target": "initial", "wall_vstar": "gravity", "free_surface_frame": "physical", "clamp_wall_pressure": false, "hydrostatic_split": true, "normal_walls": "below", "surface_cone": true, "shifting": false, "reproject": 4, "reproject_tol": 0.001, "xsph_eps": 0.1, "adaptive_dt": true, "dt": 1.0, "kernel_frame": "computational", "viscous_laplacian": "'$VL'", "nu": '$NU'}'
cd $SNAP
export PYTHONPATH=$SNAP
LOG=$RUNS/${VL}_R${R}_computational_nu$NU.log
echo "$(date -u) start, code $(git -C $SNAP rev-parse --short HEAD)" >> $LOG
/work/main/.venv/bin/python benchmarks/hydrostatic.py validate --d0 0.5 --t-end 10 --rsin $R --schemes 2nd-1st \
  --extra "$X" --results $RUNS/results --work $RUNS/work >> $LOG 2>&1
echo "$(date -u) exit $?" >> $LOG
