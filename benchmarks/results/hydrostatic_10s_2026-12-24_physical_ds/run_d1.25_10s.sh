#!/usr/bin/env bash
# R = 20 cm over the paper's 10 s at d0 = 1.25 cm (1,600 fluid), the fixed step 2.5e-4 s (40,000 steps),
# STILL_WATER with the kernel round in the physical frame and the dynamic stabilizer measuring physical
# distances (commit 7589ebd); from a snapshot of the code.
SNAP=${SNAP:-/work/jaxsph_runs/s43/snap}
RUNS=/work/jaxsph_runs/s43
X='{"relaxation_target": "initial", "wall_vstar": "gravity", "free_surface_frame": "physical", "clamp_wall_pressure": false, "normal_walls": "below", "surface_cone": true, "shifting": false, "hydrostatic_split": true, "kernel_frame": "physical"}'
cd $SNAP
PYTHONPATH=$SNAP /work/main/.venv/bin/python benchmarks/hydrostatic.py sweep --d0 1.25 --t-end 10.0 --rsin ${RSIN:-20} --schemes 2nd-1st \
  --extra "$X" --results $RUNS/d1.25_10s --work $RUNS/d1.25_10s_work
