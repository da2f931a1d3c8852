#!/usr/bin/env bash
# Steep beds at finer spacings, side by side, from a snapshot of the code (resumable: the same command
# continues each run from its file):
#  1. the paper's full tank (d0 = 0.5 cm, 10 s) at R = 14 cm (where the paper's 2nd-1st diverged above)
#     with STILL_WATER + LONG_STEP at the force limit (the time-to-solution set, hydro_extra.json), then
#     R = 18 cm;
#  2. d0 = 1 cm, 1 s, R = 16 / 18 / 20 cm, STILL_WATER at the scene's fixed step (2e-4 s): the sweep's
#     largest stable R between d0 = 2.5 cm (20) and 1.25 cm (18).
SNAP=/work/jaxsph_runs/s41/snap
RUNS=/work/jaxsph_runs/s41
EXTRA=$(cat $RUNS/hydro_extra.json)
SW='{"relaxation_target": "initial", "wall_vstar": "gravity", "free_surface_frame": "physical", "clamp_wall_pressure": false, "normal_walls": "below", "surface_cone": true, "shifting": false, "hydrostatic_split": true}'
cd $SNAP
export PYTHONPATH=$SNAP
if [[ "${1:-}" != "then" ]]; then
( for R in 14 18; do
    /work/main/.venv/bin/python benchmarks/hydrostatic.py validate --d0 0.5 --t-end 10 --rsin $R --schemes 2nd-1st \
      --extra "$EXTRA" --results $RUNS/steep_results_d0.5 --work $RUNS/steep_work
  done ) > $RUNS/steep_d0.5.log 2>&1 &
/work/main/.venv/bin/python benchmarks/hydrostatic.py sweep --d0 1.0 --t-end 1.0 --rsin 16 18 20 --schemes 2nd-1st \
  --extra "$SW" --results $RUNS/steep_results_d1 --work $RUNS/steep_work > $RUNS/steep_d1.log 2>&1 &
wait
fi

# Then (2026-12-24, 07:20), side by side: 3. the paper's full tank at R = 16 cm with the same set;
# 4. d0 = 0.5 cm, 1 s, R = 20 cm, STILL_WATER at the paper's fixed step 1e-4 s.
if [[ "${1:-}" == "then" ]]; then
  /work/main/.venv/bin/python benchmarks/hydrostatic.py validate --d0 0.5 --t-end 10 --rsin 16 --schemes 2nd-1st \
    --extra "$EXTRA" --results $RUNS/steep_results_d0.5 --work $RUNS/steep_work > $RUNS/steep_d0.5_R16.log 2>&1 &
  /work/main/.venv/bin/python benchmarks/hydrostatic.py sweep --d0 0.5 --t-end 1.0 --rsin 20 --schemes 2nd-1st \
    --extra "$SW" --results $RUNS/steep_results_d0.5_fixed --work $RUNS/steep_work > $RUNS/steep_d0.5_R20_fixed.log 2>&1 &
  wait
fi
