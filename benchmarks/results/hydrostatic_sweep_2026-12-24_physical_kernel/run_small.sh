#!/usr/bin/env bash
# The stability sweep at d0 = 2.5 cm (400 fluid particles), 1 s, the scene's fixed step (5e-4 s), R = 2-24 cm,
# and d0 = 1 cm (2,500 fluid), 1 s, fixed 2e-4 s, R = 16 / 18 / 20 / 24 cm: 2nd-1st with STILL_WATER and the
# kernel round in the physical frame, one after the other from a snapshot of the code,
# beside the d0 = 0.5 cm fixed-step run.
SNAP=${SNAP:-/work/jaxsph_runs/s42/snap}  # a worktree of commit cd2799d
RUNS=/work/jaxsph_runs/s42
X='{"relaxation_target": "initial", "wall_vstar": "gravity", "free_surface_frame": "physical", "clamp_wall_pressure": false, "normal_walls": "below", "surface_cone": true, "shifting": false, "hydrostatic_split": true, "kernel_frame": "physical"}'
cd $SNAP
export PYTHONPATH=$SNAP
/work/main/.venv/bin/python benchmarks/hydrostatic.py sweep --d0 2.5 --t-end 1.0 --schemes 2nd-1st \
  --extra "$X" --results $RUNS/small_d2.5 --work $RUNS/small_work > $RUNS/small_d2.5.log 2>&1
/work/main/.venv/bin/python benchmarks/hydrostatic.py sweep --d0 1.0 --t-end 1.0 --rsin 16 18 20 24 --schemes 2nd-1st \
  --extra "$X" --results $RUNS/small_d1 --work $RUNS/small_work > $RUNS/small_d1.log 2>&1
