#!/usr/bin/env bash
# The stability sweep at d0 = 1.25 cm (1,600 fluid particles), 1 s, the scene's fixed step (2.5e-4 s),
# R = 2-24 cm, 2nd-1st with jaxsph.STILL_WATER and the kernel round in the physical frame
# (kernel_frame "physical"; the scene sets kernel_slope and the wall rows below the bed), in two
# halves side by side from a snapshot of the code, then collected (finished runs are not redone).
SNAP=${SNAP:-/work/jaxsph_runs/s42/snap}  # a worktree of commit cd2799d
RUNS=/work/jaxsph_runs/s42
X='{"relaxation_target": "initial", "wall_vstar": "gravity", "free_surface_frame": "physical", "clamp_wall_pressure": false, "normal_walls": "below", "surface_cone": true, "shifting": false, "hydrostatic_split": true, "kernel_frame": "physical"}'
cd $SNAP
sweep() { PYTHONPATH=$SNAP /work/main/.venv/bin/python benchmarks/hydrostatic.py sweep --d0 1.25 --t-end 1.0 --schemes 2nd-1st \
  --extra "$X" --results $RUNS/sweep_phys --work $RUNS/sweep_work --rsin "$@"; }
sweep 24 2 4 6 8 10 > $RUNS/sweep_phys_a.log 2>&1 &
sweep 20 22 12 14 16 18 > $RUNS/sweep_phys_b.log 2>&1 &
wait
sweep 2 4 6 8 10 12 14 16 18 20 22 24 > $RUNS/sweep_phys.log 2>&1
