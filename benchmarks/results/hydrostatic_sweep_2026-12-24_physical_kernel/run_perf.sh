#!/usr/bin/env bash
# The step's cost with the kernel round in the physical frame against the frame's kernel, d0 = 1 cm
# (2,500 fluid particles), STILL_WATER, R = 6 and 20 cm (and at R = 20 with Jacobi, to separate the
# multigrid's wider level-1 stencils), one warm process, nothing else running; then the d0 = 0.5 cm batch.
SNAP=${SNAP:-/work/jaxsph_runs/s42/snap}  # a worktree of commit cd2799d
RUNS=/work/jaxsph_runs/s42
cd $SNAP
PYTHONPATH=$SNAP /work/main/.venv/bin/python benchmarks/hydrostatic.py perf --d0 1.0 --steps 50 --tag kernel_frame \
  --results $RUNS/perf_results --variants "2nd-1st R=6 STILL_WATER" "2nd-1st R=6 STILL_WATER, physical kernel" \
  "2nd-1st R=20 STILL_WATER" "2nd-1st R=20 STILL_WATER, physical kernel" "2nd-1st R=20 STILL_WATER Jacobi PPE" \
  "2nd-1st R=20 STILL_WATER Jacobi PPE, physical kernel" > $RUNS/perf.log 2>&1
$RUNS/run_d0.5.sh
