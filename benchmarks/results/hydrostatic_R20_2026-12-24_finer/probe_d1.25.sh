#!/usr/bin/env bash
# R = 20 cm at d0 = 1.25 cm, 1 s, where STILL_WATER at the scaled fixed step (2.5e-4 s) loses a particle at
# 0.65 s (the d0 = 1.25 cm sweep): probes, side by side, each one change on STILL_WATER:
#   ab: half the step (1.25e-4 s); LONG_STEP's re-projections and surface XSPH at the fixed step;
#   cd: the kernel's support h = 1.5 d0 (1.2 d0); the dam breaks' SPH(2) spread guard (20);
#   ef: no dynamic stabilizer; no XSPH; gh: neither; the set without the cone scan.
SNAP=/work/jaxsph_runs/s41/snap
RUNS=/work/jaxsph_runs/s41
SW='"relaxation_target": "initial", "wall_vstar": "gravity", "free_surface_frame": "physical", "clamp_wall_pressure": false, "normal_walls": "below", "surface_cone": true, "shifting": false, "hydrostatic_split": true'
cd $SNAP
run() {  # tag, extra JSON
  PYTHONPATH=$SNAP /work/main/.venv/bin/python benchmarks/hydrostatic.py sweep --d0 1.25 --t-end 1.0 --rsin 20 --schemes 2nd-1st \
    --extra "$2" --results $RUNS/probe_$1 --work $RUNS/probe_work > $RUNS/probe_$1.log 2>&1
}
case "${1:-ab}" in
  ab) run half_dt "{$SW, \"dt\": 0.000125}" &
      run long_step_fixed "{$SW, \"reproject\": 4, \"reproject_tol\": 0.001, \"xsph_eps\": 0.1}" & ;;
  cd) run h1.5 "{$SW, \"h_over_d0\": 1.5}" &
      run spread_guard "{$SW, \"max_stencil_spread\": 20.0}" & ;;
  ef) run no_ds "{$SW, \"dynamic_stabilizer\": false}" &
      run no_xsph "{$SW, \"xsph\": false}" & ;;
  gh) run no_ds_no_xsph "{$SW, \"dynamic_stabilizer\": false, \"xsph\": false}" &
      run no_cone "{${SW/\"surface_cone\": true/\"surface_cone\": false}}" & ;;
esac
wait
