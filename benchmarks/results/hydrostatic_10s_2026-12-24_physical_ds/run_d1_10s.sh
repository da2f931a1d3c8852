#!/usr/bin/env bash
# R = 20 and 24 cm over the paper's 10 s at d0 = 1 cm (2,500 fluid), the fixed step 2e-4 s (50,000 steps),
# STILL_WATER with the physical kernel, stabilizer distance and search (commit 43943b5), side by side
# from a snapshot of the code (resumable).
# (R = 24 cm was stopped at 1.2 s, to let R = 20 cm finish in the session: SIGTERM, which ended it at once;
# the next session resumed it to 10 s with the same sweep command from a snapshot of commit 146aca3: d1_10s_R24.log.)
SNAP=${SNAP:-/work/jaxsph_runs/s43/snap}
RUNS=/work/jaxsph_runs/s43
X='{"relaxation_target": "initial", "wall_vstar": "gravity", "free_surface_frame": "physical", "clamp_wall_pressure": false, "normal_walls": "below", "surface_cone": true, "shifting": false, "hydrostatic_split": true, "kernel_frame": "physical"}'
cd $SNAP
export PYTHONPATH=$SNAP
s() { /work/main/.venv/bin/python benchmarks/hydrostatic.py sweep --d0 1.0 --t-end 10.0 --rsin $1 --schemes 2nd-1st \
  --extra "$X" --results $RUNS/d1_10s/R$1 --work $RUNS/d1_10s_work > $RUNS/d1_10s_R$1.log 2>&1; }
s 20 & s 24 &
wait
