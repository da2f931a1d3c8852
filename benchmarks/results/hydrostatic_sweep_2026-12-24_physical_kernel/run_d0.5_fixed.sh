#!/usr/bin/env bash
# The paper's spacing d0 = 0.5 cm (10,000 fluid particles), R = 20 cm, 1 s at the paper's fixed step 1e-4 s,
# STILL_WATER with the kernel round in the physical frame (the frame's kernel crossed a wall at 0.20 s here);
# beside the R = 6 cm run of run_d0.5.sh, from a snapshot of the code.
SNAP=${SNAP:-/work/jaxsph_runs/s42/snap}  # a worktree of commit cd2799d
RUNS=/work/jaxsph_runs/s42
X='{"relaxation_target": "initial", "wall_vstar": "gravity", "free_surface_frame": "physical", "clamp_wall_pressure": false, "normal_walls": "below", "surface_cone": true, "shifting": false, "hydrostatic_split": true, "kernel_frame": "physical"}'
cd $SNAP
PYTHONPATH=$SNAP /work/main/.venv/bin/python benchmarks/hydrostatic.py sweep --d0 0.5 --t-end 1.0 --rsin ${1:-20} --schemes 2nd-1st \
  --extra "$X" --results $RUNS/d0.5_fixed --work $RUNS/d0.5_work > $RUNS/d0.5_fixed_R${1:-20}.log 2>&1
