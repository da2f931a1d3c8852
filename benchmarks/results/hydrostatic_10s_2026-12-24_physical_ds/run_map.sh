#!/usr/bin/env bash
# The still tank over the paper's 10 s, 2nd-1st with STILL_WATER and the kernel round in the physical
# frame (the dynamic stabilizer measuring physical distances, commit 7589ebd), the scene's fixed step,
# two streams side by side from a snapshot of the code (resumable: finished runs are skipped):
#   a: d0 = 2.5 cm (400 fluid, 5e-4 s, 20,000 steps), R = 2-24 cm;
#   b: d0 = 1.25 cm (1,600 fluid, 2.5e-4 s, 40,000 steps), R = 24, 16, 22, 18 cm (20 cm: run_d1.25_10s.sh).
SNAP=${SNAP:-/work/jaxsph_runs/s43/snap}
RUNS=/work/jaxsph_runs/s43
X='{"relaxation_target": "initial", "wall_vstar": "gravity", "free_surface_frame": "physical", "clamp_wall_pressure": false, "normal_walls": "below", "surface_cone": true, "shifting": false, "hydrostatic_split": true, "kernel_frame": "physical"}'
cd $SNAP
export PYTHONPATH=$SNAP
sweep() { d=$1; shift; /work/main/.venv/bin/python benchmarks/hydrostatic.py sweep --d0 $d --t-end 10.0 --schemes 2nd-1st \
  --extra "$X" --results $RUNS/map/d$d --work $RUNS/map_work --rsin "$@"; }
sweep 2.5 24 22 20 18 16 14 12 10 8 6 4 2 > $RUNS/map_a.log 2>&1 &
( sweep 1.25 24 16 22 18 > $RUNS/map_b.log 2>&1 ) &
wait
