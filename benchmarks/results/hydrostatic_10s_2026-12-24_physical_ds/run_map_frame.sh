#!/usr/bin/env bash
# The paper's kernel (round in the frame) over the same 10 s at d0 = 2.5 cm, R = 2-24 cm, 2nd-1st with
# STILL_WATER at the fixed step 5e-4 s: the side-by-side for run_map.sh's physical-kernel map.
SNAP=${SNAP:-/work/jaxsph_runs/s43/snap}
RUNS=/work/jaxsph_runs/s43
X='{"relaxation_target": "initial", "wall_vstar": "gravity", "free_surface_frame": "physical", "clamp_wall_pressure": false, "normal_walls": "below", "surface_cone": true, "shifting": false, "hydrostatic_split": true}'
cd $SNAP
export PYTHONPATH=$SNAP
/work/main/.venv/bin/python benchmarks/hydrostatic.py sweep --d0 2.5 --t-end 10.0 --schemes 2nd-1st \
  --extra "$X" --results $RUNS/map/d2.5_frame --work $RUNS/map_work --rsin 24 22 20 18 16 14 12 10 8 6 4 2 > $RUNS/map_frame.log 2>&1
