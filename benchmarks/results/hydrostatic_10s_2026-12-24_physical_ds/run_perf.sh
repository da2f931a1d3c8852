#!/usr/bin/env bash
# The step's cost with the physical neighbor search (solver.KernelSearch, commit in snap_new) against the
# frame's kernel, d0 = 1 cm, STILL_WATER, R = 6 and 20 cm (and R = 20 with Jacobi), one warm process,
# nothing else running; then the same R = 20 cm variants on the code before the physical search (snap,
# commit 7589ebd: the frame's search out to kernel_reach x 2h), for the ratio on this machine now.
RUNS=/work/jaxsph_runs/s43
V20=("2nd-1st R=20 STILL_WATER" "2nd-1st R=20 STILL_WATER, physical kernel" "2nd-1st R=20 STILL_WATER Jacobi PPE" "2nd-1st R=20 STILL_WATER Jacobi PPE, physical kernel")
cd $RUNS/snap_new
PYTHONPATH=$RUNS/snap_new /work/main/.venv/bin/python benchmarks/hydrostatic.py perf --d0 1.0 --steps 50 --tag physical_search \
  --results $RUNS/perf_results --variants "2nd-1st R=6 STILL_WATER" "2nd-1st R=6 STILL_WATER, physical kernel" "${V20[@]}" > $RUNS/perf_new.log 2>&1
cd $RUNS/snap
PYTHONPATH=$RUNS/snap /work/main/.venv/bin/python benchmarks/hydrostatic.py perf --d0 1.0 --steps 50 --tag frame_search \
  --results $RUNS/perf_results --variants "${V20[@]}" > $RUNS/perf_old.log 2>&1
