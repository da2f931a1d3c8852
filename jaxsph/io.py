"""HDF5 output (h5py) that a crash or a kill cannot corrupt.

Layout: root attributes ``scene``, ``config`` (JSON of every parameter), ``jaxsph_version``,
``units``, and ``stopped`` (the diagnosis) while the run's last attempt ended in a failure;
``/snapshots/<step as 8 digits>`` with attributes ``t``, ``step``, ``status``,
``neighbor_capacity``, ``cell_capacity``, ``support_slots`` (where set: the lists' sizes, for an
exact resume) and datasets
``x``, ``y`` (physical), ``u``, ``v``, ``p``, ``rho``, ``kind`` (0 = fluid), ``free_surface``,
plus ``xi``, ``zeta`` (computational), ``rho_target`` (the relaxation target) and ``p_rate`` (the
PPE's extrapolated start), for exact resume;
``/diagnostics`` with per-step ``t``, ``dt``, ``ppe_iterations``, ``ppe_residual``,
``max_speed``, ``fluid_volume``, ``step``, ``ppe_initial_residual`` (of the warm start),
``ppe_fallback`` (1 where the GMRES retry was used), ``wall_guarded`` (particles the wall guard
mirrored back, ``Config.wall_guard``); ``/gauges/<name>`` (one per configured
gauge) with per-step ``t``, ``level`` (free-surface elevation y) and ``depth`` (above the bed),
attribute ``x``.

Every write goes to a copy of the file that then atomically replaces it (os.replace), so the
file on disk is always the last complete write.
"""
from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import h5py
import numpy as np

from . import coordinates as co
from .state import State

DIAGNOSTICS = ("step", "t", "dt", "ppe_iterations", "ppe_residual", "ppe_initial_residual", "ppe_fallback",
               "max_speed", "fluid_volume", "free_surface_count", "reproject_iterations",
               "wall_guarded")


def _dataset(g, k):
    """g[k], created (zeros, as long as g["t"]) in a file written before the field existed."""
    if k not in g:
        g.create_dataset(k, data=np.zeros(g["t"].shape[0]), maxshape=(None,))
    return g[k]


def _atomic(path: Path, fn, create=False):
    tmp = path.with_name(path.name + ".tmp")
    if not create:
        shutil.copyfile(path, tmp)
    with h5py.File(tmp, "w" if create else "a") as f:
        fn(f)
    with open(tmp, "rb") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def strict_json(value):
    """``value`` with every non-finite float written as the string "inf", "-inf" or "nan", so that
    it dumps to strict JSON (Python's json would write Infinity, which other readers reject)."""
    if isinstance(value, float) and not np.isfinite(value):
        return str(value)
    if isinstance(value, dict):
        return {k: strict_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [strict_json(v) for v in value]
    return value


NONFINITE = {"inf": float("inf"), "-inf": float("-inf"), "nan": float("nan")}


def from_strict_json(value):
    """The inverse of ``strict_json`` on its JSON: the strings "inf", "-inf", "nan" as floats again
    (tuples come back as lists)."""
    if isinstance(value, str):
        return NONFINITE.get(value, value)
    if isinstance(value, dict):
        return {k: from_strict_json(v) for k, v in value.items()}
    if isinstance(value, list):
        return [from_strict_json(v) for v in value]
    return value


def create(path, scene_name: str, config: dict, units: str, version: str, gauges=()):
    """Creates (or truncates) an output file with its root attributes; gauges ((name, x), ...).
    ``config`` is stored as strict JSON (``strict_json``)."""
    path = Path(path)

    def init(f):
        f.attrs["scene"] = scene_name
        f.attrs["config"] = json.dumps(strict_json(config), default=str, allow_nan=False)
        f.attrs["jaxsph_version"] = version
        f.attrs["units"] = units
        f.create_group("snapshots")
        g = f.create_group("diagnostics")
        for k in DIAGNOSTICS:
            g.create_dataset(k, data=np.zeros(0), maxshape=(None,))
        gg = f.create_group("gauges")
        for name, x in gauges:
            one = gg.create_group(name)
            one.attrs["x"] = float(x)
            one.attrs["order"] = len(gg) - 1
            for k in GAUGE_FIELDS:
                one.create_dataset(k, data=np.zeros(0), maxshape=(None,))

    _atomic(path, init, create=True)


GAUGE_FIELDS = ("t", "level", "depth")


def _extend(ds, new):
    new = np.asarray(new, float).ravel()
    n = ds.shape[0]
    ds.resize((n + new.size,))
    ds[n:] = new


def append(path, state: State | None, bathymetry, diagnostics: dict[str, np.ndarray],
           neighbor_capacity: int | None = None, cell_capacity: int | None = None, support_slots: int = 0,
           multigrid_capacity: tuple[int, ...] = ()):
    """Appends diagnostics rows and (optionally) one snapshot, atomically. ``diagnostics`` may
    hold ``gauges``: per-step depths (steps, G) in the order of the file's gauges;
    ``support_slots``: the run's ``Config.support_slots`` where the driver grew it (0: not kept);
    ``multigrid_capacity``: the run's ``Config.multigrid_capacity`` (empty: not kept)."""
    path = Path(path)

    def write(f):
        g = f["diagnostics"]
        for k in DIAGNOSTICS:
            _extend(_dataset(g, k), diagnostics.get(k, np.zeros(0)))
        depths = diagnostics.get("gauges")
        if depths is not None and len(depths):
            t = np.asarray(diagnostics["t"], float)
            for i, name in enumerate(_gauge_names(f)):
                one = f["gauges"][name]
                d = np.asarray(depths)[:, i]
                _extend(one["t"], t)
                _extend(one["depth"], d)
                _extend(one["level"], d + np.asarray(bathymetry.h(np.full(1, one.attrs["x"])))[0])
        if state is not None:
            s = {k: np.asarray(v) for k, v in state._asdict().items()}
            x, y = (np.asarray(a) for a in co.to_physical(state.xi, state.zeta, bathymetry))
            grp = f["snapshots"].create_group(f"{int(s['step']):08d}")
            grp.attrs["t"] = float(s["t"])
            grp.attrs["step"] = int(s["step"])
            grp.attrs["status"] = int(s["status"])
            if neighbor_capacity is not None:
                grp.attrs["neighbor_capacity"] = int(neighbor_capacity)
            if cell_capacity is not None:
                grp.attrs["cell_capacity"] = int(cell_capacity)
            if support_slots:
                grp.attrs["support_slots"] = int(support_slots)
            if multigrid_capacity:
                grp.attrs["multigrid_capacity"] = np.asarray(multigrid_capacity, np.int64)
            for k, v in dict(x=x, y=y, u=s["u"], v=s["v"], p=s["p"], rho=s["rho"], rho_target=s["rho_target"],
                             p_rate=s["p_rate"], kind=s["kind"], free_surface=s["free_surface"], xi=s["xi"], zeta=s["zeta"]).items():
                grp.create_dataset(k, data=v)

    _atomic(path, write)


def _gauge_names(f) -> list[str]:
    if "gauges" not in f:
        return []
    return sorted(f["gauges"].keys(), key=lambda n: f["gauges"][n].attrs["order"])


def read_gauges(path) -> dict[str, dict]:
    """{name: {"x": x, "t": (n,), "level": (n,), "depth": (n,)}} of an output file."""
    with h5py.File(path, "r") as f:
        return {n: dict(x=float(f["gauges"][n].attrs["x"]), **{k: f["gauges"][n][k][()] for k in GAUGE_FIELDS})
                for n in _gauge_names(f)}


def snapshot_names(path) -> list[str]:
    with h5py.File(path, "r") as f:
        return sorted(f["snapshots"].keys())


def snapshot_times(path) -> tuple[list[str], np.ndarray]:
    """(snapshot names, their times t (n,) [s]) in step order, from the attributes only."""
    with h5py.File(path, "r") as f:
        names = sorted(f["snapshots"].keys())
        return names, np.asarray([float(f["snapshots"][n].attrs["t"]) for n in names])


def read_snapshot(path, name: str | None = None) -> dict:
    """A snapshot as a dict of arrays plus its attributes ``t``, ``step``, ``status``,
    ``neighbor_capacity``, ``cell_capacity``, ``support_slots``, ``multigrid_capacity`` (the last snapshot
    when name is None)."""
    with h5py.File(path, "r") as f:
        snaps = f["snapshots"]
        if not len(snaps):
            raise ValueError(f"{path} holds no snapshot")
        g = snaps[name or sorted(snaps.keys())[-1]]
        out = {k: g[k][()] for k in g}
        out.update({k: g.attrs[k] for k in g.attrs})
    return out


def read_diagnostics(path) -> dict[str, np.ndarray]:
    with h5py.File(path, "r") as f:
        return {k: f["diagnostics"][k][()] for k in f["diagnostics"]}


def truncate_diagnostics(path, last_step: int):
    """Drops diagnostics rows after ``last_step`` (used on resume)."""

    def cut(f):
        g = f["diagnostics"]
        keep = g["step"][()] <= last_step
        for k in DIAGNOSTICS:
            data = _dataset(g, k)[()][keep]
            g[k].resize((data.size,))
            g[k][:] = data
        t_last = g["t"][()][-1] if keep.any() else -np.inf
        for name in _gauge_names(f):
            one = f["gauges"][name]
            keep_g = one["t"][()] <= t_last + 1e-12
            for k in GAUGE_FIELDS:
                data = one[k][()][keep_g]
                one[k].resize((data.size,))
                one[k][:] = data

    _atomic(Path(path), cut)


def set_attr(path, key: str, value=None):
    """Sets (or, with value None, removes) a root attribute, atomically like every write (a removal
    of an absent attribute writes nothing: each write copies the file)."""
    if value is None and key not in read_attrs(path):
        return

    def put(f):
        if value is None:
            f.attrs.pop(key, None)
        else:
            f.attrs[key] = value

    _atomic(Path(path), put)


def read_attrs(path) -> dict:
    with h5py.File(path, "r") as f:
        return dict(f.attrs)


def read_run(path) -> dict:
    """What a run's file says of it: {"scene": name, "parameters": {...}, "config": {...}} (the
    ``config`` attribute as written, non-finite floats as the strings of ``strict_json``);
    ValueError where ``path`` is not a readable jaxsph output file."""
    try:
        attrs = read_attrs(path)
    except OSError as e:
        raise ValueError(f"{str(path)!r} is not a readable HDF5 file ({e})") from None
    if "scene" not in attrs or "config" not in attrs:
        raise ValueError(f"{str(path)!r} is not a jaxsph output file (no 'scene' / 'config' attributes)")
    stored = json.loads(attrs["config"])
    return {"scene": attrs["scene"], "parameters": stored.get("parameters", {}), "config": stored.get("config", {})}
