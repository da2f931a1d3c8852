#!/usr/bin/env bash
# The stability sweep with jaxsph.STILL_WATER at d0 = 1.25 cm (1,600 fluid particles), 1 s, the scene's
# fixed step (2.5e-4 s), R = 2-24 cm; 2nd-1st with the set, 0th-0th with the set less the hydrostatic
# split (its Monaghan gradient cannot take it); the two schemes side by side, from a snapshot of the code.
SNAP=/work/jaxsph_runs/s41/snap
RUNS=/work/jaxsph_runs/s41
SW='{"relaxation_target": "initial", "wall_vstar": "gravity", "free_surface_frame": "physical", "clamp_wall_pressure": false, "normal_walls": "below", "surface_cone": true, "shifting": false'
cd $SNAP
PYTHONPATH=$SNAP /work/main/.venv/bin/python benchmarks/hydrostatic.py sweep --d0 1.25 --t-end 1.0 --schemes 2nd-1st \
  --extra "$SW, \"hydrostatic_split\": true}" --results $RUNS/sw_results_2nd-1st --work $RUNS/sw_work > $RUNS/sw_2nd-1st.log 2>&1 &
PYTHONPATH=$SNAP /work/main/.venv/bin/python benchmarks/hydrostatic.py sweep --d0 1.25 --t-end 1.0 --schemes 0th-0th \
  --extra "$SW}" --results $RUNS/sw_results_0th-0th --work $RUNS/sw_work > $RUNS/sw_0th-0th.log 2>&1 &
wait
