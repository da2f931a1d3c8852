#!/usr/bin/env bash
# Which option removes the surface particle's mode seeded at step 484 (branch.py; each to 3.2 s)
export PYTHONPATH=/work/main
P=/work/main/.venv/bin/python
for v in 'rp0 {"reproject":0}' 'fsw0 {"free_surface_width":0.0}' 'nods {"dynamic_stabilizer":false}' 'nosplit {"hydrostatic_split":false}' 'nooffset {"surface_offset":false}' 'xsph0.3 {"xsph_eps":0.3}'; do
  set -- $v
  $P branch.py $1 "$2" 3.2
done
