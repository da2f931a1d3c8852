#!/usr/bin/env bash
# Does the dissipative viscous Laplacian remove the R = 20 cm long-step failure? The run that crosses a wall at
# ~3 s (d0 = 0.5 cm, STILL_WATER + LONG_STEP, physical kernel, surface XSPH 0.1) repeated with the dissipative viscous Laplacian (Config.viscous_laplacian),
# from a snapshot of the code (SNAP, a git worktree; resumable).
SNAP=${SNAP:?a worktree of the code}
RUNS=${RUNS:-/work/jaxsph_runs/viscous}
mkdir -p $RUNS
X='{"relaxation_target": "initial", "wall_vstar": "gravity", "free_surface_frame": "physical", "clamp_wall_pressure": false, "hydrostatic_split": true, "normal_walls": "below", "surface_cone": true, "shifting": false, "reproject": 4, "reproject_tol": 0.001, "xsph_eps": 0.1, "adaptive_dt": true, "dt": 1.0, "kernel_frame": "physical", "viscous_laplacian": "dissipative"}'
cd $SNAP
export PYTHONPATH=$SNAP
echo "$(date -u) start, code $(git -C $SNAP rev-parse --short HEAD)" >> $RUNS/diss_R20.log
/work/main/.venv/bin/python benchmarks/hydrostatic.py validate --d0 0.5 --t-end 10 --rsin 20 --schemes 2nd-1st \
  --extra "$X" --results $RUNS/results --work $RUNS/work >> $RUNS/diss_R20.log 2>&1
echo "$(date -u) exit $?" >> $RUNS/diss_R20.log
