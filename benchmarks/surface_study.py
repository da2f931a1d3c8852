"""What disturbs the still tank's free surface: the paper's tank under surface-treatment variants.

  python benchmarks/surface_study.py --rsin 0 2 6 10 --d0 1.25 --t-end 0.5 \
      --variant defaults '{}' \
      --variant options '{"surface_depth": "kernel", "wall_vstar": "gravity", "clamp_wall_pressure": false}'
  python benchmarks/surface_study.py --bed cos ...   # h = -R cos(2 pi x / 50): flat at the walls

Each (variant, R) runs the hydrostatic scene (2nd-1st, Table 2 parameters scaled to d0) to t_end
with ten snapshots; per snapshot it records the L2 pressure error against rho0 g (H - y), the
free-surface particle count, the fastest fluid particle (speed and place) and the rms speed of all
particles. "mean2" is the mean L2 over the second half of the snapshots. A variant is a JSON dict of
Config / scene overrides. Results: results/surface_study/<bed>_R<R>_d<d0>_t<t>_<variant>.json (a
finished case is not rerun) and results/surface_study.json (the table of every case run so far).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import RESULTS, write  # noqa: E402


def cosine_bed_class():
    """h = -R cos(2 pi x / 50): the sine bed moved by a quarter wavelength (h' = 0 at the walls)."""
    import jax.numpy as jnp

    from jaxsph import bathymetry as bm

    class Cosine(bm.Sinusoidal):
        def h(self, x):
            return -self.amplitude * jnp.cos(self._k() * x)

        def dh(self, x):
            return self.amplitude * self._k() * jnp.sin(self._k() * x)

        def d2h(self, x):
            return self.amplitude * self._k() ** 2 * jnp.cos(self._k() * x)

    bm._pytree(Cosine)
    return Cosine


def one(bed: str, rsin: float, d0: float, t_end: float, extra: dict, h5: Path) -> dict:
    import numpy as np

    import jaxsph
    from jaxsph import bathymetry as bm
    from jaxsph import io, scenes
    from jaxsph.scenes.hydrostatic import pressure_errors

    real = bm.Sinusoidal
    if bed == "cos":  # the scene builds its bed from bm.Sinusoidal
        cosine = cosine_bed_class()
        bm.Sinusoidal = lambda a: cosine(float(a))
    try:
        scene = scenes.hydrostatic(rsin=rsin, d0=d0, scheme="2nd-1st", output_interval=t_end / 10, **extra)
    finally:
        bm.Sinusoidal = real
    t0 = time.time()
    try:
        jaxsph.run(scene, t_end, h5, chunk=200, progress=False)
        diagnosis = "ok"
    except jaxsph.SimulationError as e:
        diagnosis = str(e)
    rows = []
    for name in io.snapshot_names(h5)[1:]:
        sn = io.read_snapshot(h5, name)
        f = sn["kind"] == 0
        err = pressure_errors(sn["x"][f], sn["y"][f], sn["p"][f], bed=scene.params.bathymetry)
        speed = np.hypot(sn["u"], sn["v"])
        i = int(np.argmax(np.where(f, speed, -1.0)))
        rows.append(dict(t=float(sn["t"]), l2=err["l2"], free_surface=int(sn["free_surface"].sum()),
                         vmax=float(speed[i]), x_vmax=float(sn["x"][i]), y_vmax=float(sn["y"][i]),
                         vrms=float(np.sqrt(np.mean(speed**2)))))
    half = rows[len(rows) // 2:]
    return dict(bed=bed, rsin=rsin, d0=d0, t_end=t_end, extra=extra, diagnosis=diagnosis, wall_s=time.time() - t0,
                particles=int(scene.state.xi.size), rows=rows,
                mean2=sum(r["l2"] for r in half) / max(len(half), 1),
                vrms2=sum(r["vrms"] for r in half) / max(len(half), 1))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rsin", type=float, nargs="+", default=[0.0, 2.0, 6.0, 10.0])
    ap.add_argument("--d0", type=float, default=1.25)
    ap.add_argument("--t-end", type=float, default=0.5)
    ap.add_argument("--bed", choices=("sin", "cos"), default="sin")
    ap.add_argument("--variant", nargs=2, action="append", metavar=("NAME", "JSON"), required=True)
    ap.add_argument("--work", type=Path, default=Path("/tmp/jaxsph_surface_study"))
    ap.add_argument("--results", type=Path, default=RESULTS)
    args = ap.parse_args()
    args.work.mkdir(parents=True, exist_ok=True)
    folder = args.results / "surface_study"
    folder.mkdir(parents=True, exist_ok=True)
    summary = args.results / "surface_study.json"
    table = json.loads(summary.read_text())["table"] if summary.exists() else {}
    for name, js in args.variant:
        extra = json.loads(js)
        for rsin in args.rsin:
            tag = f"{args.bed}_R{rsin:g}_d{args.d0:g}_t{args.t_end:g}_{name}"
            path = folder / f"{tag}.json"
            if path.exists():
                res = json.loads(path.read_text())
            else:
                res = one(args.bed, rsin, args.d0, args.t_end, extra, args.work / f"{tag}.h5")
                write(f"surface_study/{tag}", res, args.results)
            table[tag] = dict(mean2=res["mean2"], vrms2=res["vrms2"], final=res["rows"][-1]["l2"] if res["rows"] else None,
                              diagnosis=res["diagnosis"], extra=extra)
            print(tag, f"mean L2 (2nd half) {100 * res['mean2']:.2f} %  rms speed {res['vrms2']:.2f}", flush=True)
    print(write("surface_study", dict(table=table), args.results))


if __name__ == "__main__":
    main()
