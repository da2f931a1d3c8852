"""The d0 = 1.25 cm and 2.5 cm stability maps of the three settings side by side (run from this folder):
2nd-1st with STILL_WATER and the paper's kernel (round in the frame) or the physical kernel, and (at
1.25 cm) 0th-0th with the set less the split. Reads the sweeps' summary JSON; writes stability_kernel_frames_d<d0>.png."""
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
from jaxsph import plotting  # noqa: E402

HERE = Path(__file__).resolve().parent
R = HERE.parent
SW125 = R / "hydrostatic_sweep_2026-12-24_still_water_d1.25"
SOURCES = {
    1.25: {"2nd-1st, physical kernel": HERE / "hydrostatic_sweep_d1.25_t1_STILL_WATER_kernel_framephysical.json",
           "2nd-1st, frame's kernel": SW125 / "2nd-1st_hydrostatic_sweep_d1.25_t1_STILL_WATER.json",
           "0th-0th, frame's kernel": SW125 / ("0th-0th_hydrostatic_sweep_d1.25_t1_clamp_wall_pressureFalse_free_surface_"
                                               "framephysical_normal_wallsbelow_relaxation_targetinitial_shiftingFalse_"
                                               "surface_coneTrue_wall_vstargravity.json")},
    2.5: {"2nd-1st, physical kernel": HERE / "d2.5" / "hydrostatic_sweep_d2.5_t1_STILL_WATER_kernel_framephysical.json",
          "2nd-1st, frame's kernel": R / ("hydrostatic_sweep_d2.5_t1_clamp_wall_pressureFalse_free_surface_framephysical_"
                                          "hydrostatic_splitTrue_normal_wallsbelow_relaxation_targetinitial_shiftingFalse_"
                                          "surface_coneTrue_wall_vstargravity.json")},
}
for d0, files in SOURCES.items():
    rows = []
    for label, path in files.items():
        for r in json.loads(Path(path).read_text())["rows"]:
            rows.append(dict(r, scheme=label, stable=r["failed_because"] is None))
    plotting.stability_map(rows, HERE / f"stability_kernel_frames_d{d0:g}.png",
                           title=f"still tank with STILL_WATER, d0 = {d0:g} cm, t = 1 s")
