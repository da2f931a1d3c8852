#!/usr/bin/env bash
# CADAM, 2nd-1st with FAST_DAMBREAK, frictionless, 40 s: the Smagorinsky eddy viscosity at SPH's SPS
# constant C_s = 0.12 (Config.eddy_viscosity; not fitted) against none, from one snapshot of the code
# (6263007's jaxsph); D the spacings (default 0.05 m); resumable: the same command continues it
cd /work/jaxsph_runs/s50/snap2
export PYTHONPATH=/work/jaxsph_runs/s50/snap2
W=/work/jaxsph_runs/s50/eddy
mkdir -p $W
for d0 in ${D:-0.05}; do
  for extra in '{"eddy_viscosity": 0.12}' '{"eddy_viscosity": 0.0}'; do
    /work/main/.venv/bin/python benchmarks/speed_accuracy.py run --case cadam --d0 $d0 --schemes 2nd-1st --dt-modes adaptive \
      --formulations fast_dambreak --scene-extra "$extra" --results $W/sa_results --cadam-work $W/cadam_work \
      --work $W/cadam_work/sa >> $W/eddy_$d0.log 2>&1
  done
done
