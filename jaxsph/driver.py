"""The host driver: chunks of lax.scan steps, neighbor reallocation, output, diagnosis, resume.

``run(scene, t_end, out)`` advances the scene in chunks of ``chunk`` steps with
``solver.simulate``. Between chunks it checks the status bits: a neighbor overflow re-allocates
the list with more capacity and redoes the chunk; any other error writes the last good state and
raises ``SimulationError`` with the diagnosis; an interrupt (Ctrl-C, SIGTERM) or any other exception
first writes the last completed chunk. Each chunk starts from a freshly rebuilt neighbor list of the
same capacity, so a resumed run repeats an uninterrupted one exactly. ``restore(scene, out, step)``
gives a file's state at a snapshot and ``advance`` steps it as ``run`` does: a stopped run taken
apart, or a stretch replayed with other settings.
"""
from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import os
import signal
import sys
import threading
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from . import coordinates as co
from . import io
from . import state as st
from ._jaxmd import partition
from .solver import multigrid_cells, pair_slots, search_for, simulate_jit, size_multigrid, through_walls

PEC = partition.PartitionErrorCode


class SimulationError(RuntimeError):
    """A run stopped with a diagnosis; ``status`` holds the error bits, ``state`` the last good
    state, ``path`` the output file (which holds it as its last snapshot)."""

    def __init__(self, message, status, state, path):
        super().__init__(message)
        self.status, self.state, self.path = status, state, path


CELLS = 9  # 2D: a particle's candidates come from the 3 x 3 cells around it


def _candidate_width(nbrs, default):
    """Most candidates a particle can have in the list's cell list (cell capacity x CELLS);
    ``default`` where the list has no cell list."""
    return default if nbrs.cell_list_capacity is None else nbrs.cell_list_capacity * CELLS


def _allocate(search, s, capacity=None, cells=None, bathymetry=None):
    """A new list for state s with ``capacity`` slots per particle and cells holding at least
    ``cells`` particles (defaults: jax-md's estimates, which have its capacity_multiplier of spare
    room); the cells also grow where the slots need more candidates than they supply. search: a
    ``solver.KernelSearch`` (bathymetry: the run's, which a physical search needs)."""
    nbrs = search.allocate(s.xi, s.zeta, bathymetry)
    need = max(cells or 0, 0 if capacity is None else -(-capacity // CELLS))
    if nbrs.cell_list_capacity is not None and need > nbrs.cell_list_capacity:
        nbrs = search.allocate(s.xi, s.zeta, bathymetry, extra_capacity=need - nbrs.cell_list_capacity)
    k = nbrs.max_occupancy if capacity is None else capacity
    return with_capacity(search, s, nbrs, k, bathymetry) if k != nbrs.max_occupancy else nbrs


OVERFLOWS = (("neighbors", PEC.NEIGHBOR_LIST_OVERFLOW), ("cells", PEC.CELL_LIST_OVERFLOW))


def _grown(search, s, nbrs, code: int, bathymetry=None):
    """(list, what): the list re-allocated at s after an overflow, 1.5x the slots per particle
    where the list overflowed, 1.5x the cell capacity where the cell list did (a crowded cell; the
    slots are kept, since every slot costs in every step), never smaller than before; what: the
    names of the overflows in ``code`` (``OVERFLOWS``), or ["support"] (the kernel-support slots,
    no bit in jax-md's ``code``: the list is kept, ``_support_grown`` grows them)."""
    what = [name for name, bit in OVERFLOWS if code & bit] or ["support"]  # else the support slots
    if what == ["support"]:  # the list is as it was; the chunk's start rebuilds it at s
        return nbrs, what
    k, cells = nbrs.max_occupancy, nbrs.cell_list_capacity
    if "neighbors" in what:
        k = int(math.ceil(1.5 * k))
    if cells is not None and "cells" in what:
        cells = int(math.ceil(1.5 * cells))
    return _allocate(search, s, capacity=k, cells=cells, bathymetry=bathymetry), what


def _support_grown(config, nbrs):
    """The configuration with 1.5x the kernel-support slots the step kept of ``nbrs``
    (``solver.pair_slots``) after a support overflow."""
    kept = pair_slots(config, nbrs) or nbrs.idx.shape[1]
    return dataclasses.replace(config, support_slots=int(math.ceil(1.5 * kept)))


def with_capacity(search, s, nbrs, k: int, bathymetry=None):
    """The list rebuilt at s with k slots per particle (overflow flagged if too few), k capped at
    the candidate width of the cell list (``_candidate_width``: no particle can have more
    candidates; asking for more made jax-md's rebuild return a narrower list than the one it
    replaced, a shape error inside the step)."""
    n = nbrs.idx.shape[0]
    k = min(k, _candidate_width(nbrs, k))
    idx = nbrs.idx[:, :k] if k <= nbrs.idx.shape[1] else jnp.pad(
        nbrs.idx, ((0, 0), (0, k - nbrs.idx.shape[1])), constant_values=n)
    return _rebuilt(search, s, dataclasses.replace(nbrs, idx=idx, max_occupancy=k), bathymetry)


def _rebuilt(search, s, nbrs, bathymetry=None):
    """The list rebuilt from scratch at the current positions, capacity unchanged."""
    far = dataclasses.replace(nbrs, reference_position=jnp.full_like(nbrs.reference_position, jnp.inf))
    return search.update(s.xi, s.zeta, far, bathymetry)


_rebuild_jit = jax.jit(_rebuilt, static_argnums=0)


def advance(config, params, s: st.State, nbrs, n: int, t_end: float | None = None, search=None):
    """One chunk as ``run`` steps it: the neighbor list rebuilt at s (same capacity), then ``n``
    steps of ``solver.simulate`` stopping at ``t_end`` [s] (None: all n); returns ((state, nbrs),
    info), with the status bits in state.status. From ``restore``'s state, with the run's chunk, it
    repeats the file's run exactly. What ``run`` does between chunks is left to the caller: on
    ``state.NEIGHBOR_OVERFLOW`` run re-allocates the list (1.5x) and redoes the chunk, and after a
    chunk it grows the multigrid levels the water outgrew (``solver.size_multigrid``, margin 1.5).
    search: ``solver.search_for(config)``, built here where None (a caller stepping many chunks
    passes its own)."""
    nbrs = _rebuild_jit(search_for(config) if search is None else search, s, nbrs, params.bathymetry)
    return simulate_jit(config, params, s, nbrs, n, None if t_end is None else jnp.asarray(t_end, s.t.dtype))


def _state_from_snapshot(snap, like: st.State) -> st.State:
    """The State of a snapshot, in ``like``'s dtypes; time keeps its own (float64 in every scene:
    float32 time drifts past t_end)."""
    d = like.u.dtype
    return st.State(jnp.asarray(snap["xi"], d), jnp.asarray(snap["zeta"], d), jnp.asarray(snap["u"], d),
                    jnp.asarray(snap["v"], d), jnp.asarray(snap["p"], d), jnp.asarray(snap["rho"], d),
                    jnp.asarray(snap.get("rho_target", np.zeros_like(snap["rho"])), d),
                    jnp.asarray(snap.get("p_rate", np.zeros_like(snap["rho"])), d),
                    jnp.asarray(snap["free_surface"], bool), jnp.asarray(snap["kind"], jnp.int32),
                    jnp.asarray(snap["t"], like.t.dtype), jnp.asarray(snap["step"], jnp.int32),
                    jnp.asarray(0, jnp.int32))


def _from_snapshot(config, snap, like: st.State):
    """(config, state, capacity, cells) to continue a snapshot with: its State (``_state_from_snapshot``),
    the neighbor slots and cell capacity it ran with (None where the file has none) and the config
    with the kernel-support slots and multigrid capacities the run had grown to (a file without
    them: sized anew, to rounding the same answer)."""
    capacity = int(snap.get("neighbor_capacity", 0)) or None
    cells = int(snap.get("cell_capacity", 0)) or None
    if int(snap.get("support_slots", 0)) > config.support_slots:  # grown by the run before
        config = dataclasses.replace(config, support_slots=int(snap["support_slots"]))
    if "multigrid_capacity" in snap and len(snap["multigrid_capacity"]) == len(multigrid_cells(config).shapes):
        # the levels the run had sized and grown (size_multigrid grows from them); another grid's
        # (a restore with check=False) is left to be sized anew
        config = dataclasses.replace(config, multigrid_capacity=tuple(int(c) for c in snap["multigrid_capacity"]))
    return config, _state_from_snapshot(snap, like), capacity, cells


def restore(scene, path, step: int | None = None, *, check: bool = True):
    """(config, state, nbrs): a run's state at one snapshot of its file, ready to step.

    For taking apart a stopped run (``SimulationError``: its last good state is the file's last
    snapshot) or replaying a stretch with other settings. ``advance(config, scene.params, state,
    nbrs, chunk, t_end)`` from it, with the run's chunk, repeats the run's next steps exactly, as
    ``--resume`` does.

    Args:
      scene: the ``jaxsph.scenes.Scene`` the file ran (or one with other settings, ``check=False``).
      path: the run's HDF5 file.
      step: the snapshot's step (default: the last snapshot).
      check: refuse a scene other than the file's (``check_resumable``); off to replay with other
        settings, which is then no longer the file's run.
    Returns:
      config: ``scene.config`` with the file's kernel-support slots and multigrid capacities (sized
        to the state where the file has none);
      state: the ``State`` in ``scene.state``'s dtypes; nbrs: a neighbor list with the file's capacity.
    Raises:
      ValueError: no such snapshot, or (``check``) a file of another run.
    """
    name = None if step is None else f"{int(step):08d}"
    names = io.snapshot_names(path)
    if name is not None and name not in names:
        have = [int(n) for n in names]
        shown = ", ".join(map(str, have)) if len(have) <= 12 else \
            f"{', '.join(map(str, have[:6]))}, ..., {', '.join(map(str, have[-6:]))} ({len(have)} snapshots)"
        raise ValueError(f"restore: {path} has no snapshot at step {step}; it has steps {shown}")
    snap = io.read_snapshot(path, name)
    if check:
        check_resumable(path, scene, snap)
    config, s, capacity, cells = _from_snapshot(scene.config, snap, scene.state)
    nbrs = _allocate(search_for(config), s, capacity, cells, scene.params.bathymetry)
    return size_multigrid(config, s, nbrs), s, nbrs


# what a resumed run may change: scene parameters (the end and the snapshot interval) and the Config
# fields the driver itself grows during a run
RESUME_FREE = ("t_end", "output_interval")
DRIVER_SET = ("support_slots", "multigrid_capacity")


def check_resumable(path, scene, snap):
    """ValueError unless ``path`` holds a run of ``scene`` as built now: the same scene name,
    particle count, parameters (but ``RESUME_FREE``) and Config (but ``DRIVER_SET``), compared as
    stored (JSON); a Config field newer than the file is compared with its default, the behaviour
    the file's version had. A run resumed with other settings would continue the file's particles with
    another spacing, kernel or solver: neither run, and no longer the exact continuation."""
    stored = io.read_run(path)
    if stored["scene"] != scene.name:
        raise ValueError(f"resume: {path} holds a {stored['scene']!r} run, not {scene.name!r}")
    def as_stored(value):  # as io.create writes it
        return json.loads(json.dumps(io.strict_json(value), default=str))

    now = as_stored({"parameters": scene.parameters, "config": dataclasses.asdict(scene.config)})
    diff, newer = {}, []
    # a Config field the file lacks is newer than the file: its default is the behaviour the file ran with
    defaults = as_stored({f.name: f.default for f in dataclasses.fields(scene.config)
                          if f.default is not dataclasses.MISSING})
    for part, free in (("parameters", RESUME_FREE), ("config", DRIVER_SET)):
        a, b = stored[part], now[part]
        if part == "config":
            a = {**{k: defaults[k] for k in set(b) - set(a) if k in defaults}, **a}
        for k in sorted(set(a) & set(b)):  # a field only the file has: one a later version dropped
            if k not in free and k not in diff and a[k] != b[k]:
                where = "in the file" if k in stored[part] else "by default in the file's version"
                diff[k] = f"{k} = {a[k]!r} {where}, {b[k]!r} now"
                if k not in stored[part]:
                    newer.append(f"{k}={a[k]}")
    n_file, n_now = int(np.size(snap["xi"])), int(np.size(scene.state.xi))
    if n_file != n_now:
        diff["particles"] = f"{n_file} particles in the file, {n_now} now"
    if diff:
        raise ValueError(f"resume: {path} was run with other settings: {'; '.join(diff.values())}. Resume with "
                         f"the file's settings (`jaxsph info {path}` lists them; `jaxsph run --resume` takes them "
                         f"from the file" + (f"; the option(s) newer than the file as it ran them: "
                                             f"{' '.join(newer)}" if newer else "") + ") or write a new file")


def _terminate(code: int):
    """Ends the process at once with ``code``, as the default SIGTERM would, once the last good
    state is written: a SystemExit would wait for the chunk XLA is still computing (the exit joins
    it; a diverging chunk's slow solves held a killed run for five minutes)."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


@contextlib.contextmanager
def _keeping_last_good(save):
    """Runs the block with SIGTERM (a plain `kill`, a batch system's time limit) raised as
    SystemExit(143) in the main thread (a handler the caller installed is left alone); on any
    exception but SimulationError (already diagnosed and written) calls ``save(exception)``, then
    re-raises it, except after that SIGTERM, which then ends the process (``_terminate``)."""
    own = threading.current_thread() is threading.main_thread() and signal.getsignal(signal.SIGTERM) is signal.SIG_DFL
    terminated = []

    def stop(signum, frame):
        terminated.append(128 + signum)
        raise SystemExit(128 + signum)

    if own:
        signal.signal(signal.SIGTERM, stop)
    try:
        yield
    except SimulationError:
        raise
    except BaseException as e:
        save(e)
        if terminated:
            _terminate(terminated[0])
        raise
    finally:
        if own:
            signal.signal(signal.SIGTERM, signal.SIG_DFL)


def run(scene, t_end=None, out=None, *, chunk=100, output_interval=None, resume=False, progress=True,
        max_reallocations=4, timings=None, events=None):
    """Runs a scene to ``t_end`` [s], writing HDF5 snapshots to ``out``; returns the final State.

    Args:
      scene: a ``jaxsph.scenes.Scene``.
      t_end: end time [s] (default: the scene's).
      out: output path (.h5); None runs without output.
      chunk: steps per compiled lax.scan chunk (snapshots fall on chunk boundaries).
      output_interval: snapshot interval [s] (default: the scene's).
      resume: continue from the last snapshot in ``out``.
      progress: print one line per snapshot to stderr.
      timings: a list to which the wall time [s] of every chunk call is appended (the first
        includes compilation: first - median of the rest estimates the compile time).
      events: a list to which every neighbor-list reallocation is appended as a dict (``step``,
        ``call``: the index of the chunk call that overflowed, ``overflow``: "neighbors" and/or
        "cells", or "support" (the kernel-support slots), the new ``capacity`` and ``cells``);
        the redone chunk call that follows compiles again (the list's shape changed); and every
        growth of the multigrid levels (``overflow`` ["multigrid"], the new ``multigrid``
        capacities, ``solver.size_multigrid``: the chunk is kept, the next one compiles again).
    Raises:
      SimulationError on NaN, PPE non-convergence, wall penetration, a particle leaving the box or
      an overflow that re-allocation cannot fix; the last good state is then the file's last
      snapshot. Any other exception on the way (KeyboardInterrupt, SIGTERM as SystemExit, out of
      memory) first writes the last completed chunk's state as a snapshot, with the attribute
      ``stopped`` saying what interrupted it, so ``resume`` loses nothing; ValueError for bad
      arguments or, with ``resume``, a file that is not this scene's run (``check_resumable``).
    """
    from . import __version__

    config, params, s = scene.config, scene.params, scene.state
    t_end = scene.t_end if t_end is None else float(t_end)
    every = scene.output_interval if output_interval is None else float(output_interval)
    if not (math.isfinite(t_end) and t_end > 0):
        raise ValueError(f"t_end must be a finite time > 0 [s], got {t_end!r}")
    if not (math.isfinite(every) and every > 0):
        raise ValueError(f"output_interval must be a finite time > 0 [s], got {every!r}")
    if chunk < 1:
        raise ValueError(f"chunk must be >= 1, got {chunk!r}")
    if float(params.dt) < config.dt_min:
        raise ValueError(f"Config.dt_min = {config.dt_min!r} is above the time step dt = {float(params.dt)!r} "
                         f"(its bound, where adaptive): dt_min is the floor of the adaptive step")
    search = search_for(config)
    path = Path(out) if out is not None else None
    capacity = cells = None
    if resume:
        if path is None or not path.exists():
            raise ValueError(f"resume needs an existing output file, got {out!r}")
        snap = io.read_snapshot(path)  # ValueError if it holds none
        check_resumable(path, scene, snap)
        config, s, capacity, cells = _from_snapshot(config, snap, s)
        io.truncate_diagnostics(path, int(snap["step"]))
        io.set_attr(path, "stopped", None)  # a resumed run is no longer a stopped one
    nbrs = _allocate(search, s, capacity, cells, params.bathymetry)
    if path is not None and not resume:
        io.create(path, scene.name, {"parameters": scene.parameters, "config": dataclasses.asdict(config)},
                  scene.units, __version__, gauges=config.gauges)
        io.append(path, s, params.bathymetry, {}, nbrs.max_occupancy, nbrs.cell_list_capacity, config.support_slots,
                  config.multigrid_capacity)
    config = size_multigrid(config, s, nbrs)  # the multigrid levels at 1.25x the cells in use
    next_out = (math.floor(float(s.t) / every + 1e-9) + 1) * every
    fields = io.DIAGNOSTICS + (("gauges",) if config.gauges else ())
    pending = {k: [] for k in fields}
    wall0, t_start = time.perf_counter(), float(s.t)
    reallocations = calls = 0
    # on any exception but a diagnosed stop, the last completed chunk's state is written first
    with _keeping_last_good(lambda e: _interrupted(path, s, params, pending, nbrs, config, e)):
        while float(s.t) < t_end - 1e-12:
            t_chunk = time.perf_counter()
            (s1, nb1), info = advance(config, params, s, nbrs, chunk, t_end, search)
            status = int(s1.status)
            calls += 1
            if timings is not None:
                timings.append(time.perf_counter() - t_chunk)
            if status & st.NEIGHBOR_OVERFLOW:  # dropped pairs may have caused the other bits too
                reallocations += 1
                if reallocations > max_reallocations:
                    _fail(path, s, params, pending, nbrs, status, config)
                nbrs, what = _grown(search, s, nbrs, int(nb1.error.code), params.bathymetry)
                if what == ["support"]:
                    config = _support_grown(config, nbrs)
                if events is not None:
                    events.append(dict(step=int(s.step), call=calls - 1, overflow=what,
                                       capacity=int(nbrs.max_occupancy), cells=nbrs.cell_list_capacity,
                                       support_slots=pair_slots(config, nbrs)))
                if progress:
                    print(f"step {int(s.step)}: {' and '.join(what) or 'list'} overflowed; re-allocated with "
                          f"{nbrs.max_occupancy} slots ({pair_slots(config, nbrs) or nbrs.max_occupancy} inside "
                          f"2h), cells of {nbrs.cell_list_capacity}", file=sys.stderr, flush=True)
                continue
            reallocations = 0
            info = jax.tree.map(np.asarray, info)
            act = info["active"] & (info["status"] == 0)
            for k in fields:
                pending[k].append(np.arange(int(s.step) + 1, int(s.step) + chunk + 1)[act] if k == "step"
                                  else info[k][act])
            if status:
                _fail(path, s, params, pending, nbrs, status, config, failed=s1,
                      blame=_culprits(config, search, params, s1, status))
            s, nbrs = s1, nb1
            grown = size_multigrid(config, s, nbrs, margin=1.5)  # the water spread past a level's cells
            if grown is not config:
                if events is not None:
                    events.append(dict(step=int(s.step), call=calls - 1, overflow=["multigrid"],
                                       multigrid=list(grown.multigrid_capacity)))
                config = grown
            # done at t_end; or where a chunk took no step without an error (the device's own test of
            # t_end): a host loop that went on would call it forever
            done = float(s.t) >= t_end - 1e-12 or not act.any()
            if float(s.t) >= next_out - 1e-9 or done:
                if path is not None:
                    io.append(path, s, params.bathymetry, {k: np.concatenate(v) for k, v in pending.items()},
                              nbrs.max_occupancy, nbrs.cell_list_capacity, config.support_slots,
                              config.multigrid_capacity)
                pending = {k: [] for k in fields}
                while next_out <= float(s.t) + 1e-9:
                    next_out += every
                if progress:
                    wall = time.perf_counter() - wall0
                    rate = (float(s.t) - t_start) / wall if wall > 0 else 0.0  # simulated s per wall s
                    eta = f"  ETA {(t_end - float(s.t)) / rate:.0f} s" if rate > 0 and not done else ""
                    print(f"t = {float(s.t):.4f} s  step {int(s.step)}  "
                          f"PPE {int(info['ppe_iterations'][act][-1]) if act.any() else 0} it  "
                          f"max |v| {float(info['max_speed'][act].max()) if act.any() else 0:.3g}  "
                          f"wall {wall:.1f} s{eta}", file=sys.stderr, flush=True)
            if done:
                break
    return s


def _culprits(config, search, params, state, status, limit=3) -> str:
    """Which particles of a failed ``state`` set the status bits (non-finite, through a wall,
    outside the search box): their count and the first ``limit`` with index, physical position
    and velocity, as a sentence for the diagnosis ("" if none is found)."""
    xi, zeta, u, v = (np.asarray(a, float) for a in (state.xi, state.zeta, state.u, state.v))
    fluid = np.asarray(state.kind) == st.FLUID
    bad = np.zeros(xi.shape, bool)
    if status & st.NAN:
        bad |= ~(np.isfinite(xi) & np.isfinite(zeta) & np.isfinite(u) & np.isfinite(v) & np.isfinite(np.asarray(state.p)))
    if status & st.WALL_PENETRATION:
        bad |= np.asarray(through_walls(config, fluid, xi, zeta))
    if status & st.OUTSIDE_BOX:
        bad |= np.asarray(search.outside(jnp.asarray(xi), jnp.asarray(zeta), params.bathymetry))
    idx = np.nonzero(bad)[0]
    if not idx.size:
        return ""
    first = idx[:limit]
    x, y = (np.asarray(a) for a in co.to_physical(jnp.asarray(xi[first]), jnp.asarray(zeta[first]), params.bathymetry))
    each = [f"#{i} at (x, y) = ({xa:.4g}, {ya:.4g}) moving at (u, v) = ({u[i]:.3g}, {v[i]:.3g})"
            for i, xa, ya in zip(first, x, y)]
    return f"; {idx.size} particle(s) concerned: " + ", ".join(each) + (", ..." if idx.size > limit else "")


def _write_last_good(path, s, params, pending, nbrs, config):
    """Appends the diagnostics up to state s (pending rows the file has already, or of steps after
    s, dropped) and s as a snapshot, unless the file's last snapshot is s already."""
    good = int(s.step)
    diag = {k: np.concatenate(v) if v else np.zeros(0) for k, v in pending.items()}
    if diag["step"].size:
        have = io.read_diagnostics(path)["step"]
        keep = (diag["step"] > (have[-1] if have.size else -1)) & (diag["step"] <= good)
        diag = {k: v[keep] for k, v in diag.items()}
    names = io.snapshot_names(path)
    last = io.read_snapshot(path, names[-1]) if names else None
    io.append(path, s if last is None or int(last["step"]) != good else None, params.bathymetry,
              diag, nbrs.max_occupancy, nbrs.cell_list_capacity, config.support_slots, config.multigrid_capacity)


def _interrupted(path, s, params, pending, nbrs, config, error):
    """After an exception that is not a diagnosed stop: writes the last good state s and marks the
    file ``stopped`` with what interrupted it (a failure to write is reported, not raised: the
    caller re-raises the first error)."""
    if path is None:
        return
    what = f"{type(error).__name__}" + (f": {error}" if str(error) else "")
    try:
        _write_last_good(path, s, params, pending, nbrs, config)
        io.set_attr(path, "stopped", f"interrupted at t = {float(s.t):.6g} s (step {int(s.step)}, the last snapshot) "
                                     f"by {what}; --resume continues it")
        print(f"jaxsph: interrupted by {what}; the state at t = {float(s.t):.6g} s (step {int(s.step)}) is the "
              f"last snapshot in {path}", file=sys.stderr, flush=True)
    except Exception as e:  # noqa: BLE001 - the original error matters more
        print(f"jaxsph: interrupted by {what}, and writing the last good state to {path} failed: {e!r}",
              file=sys.stderr, flush=True)


def _fail(path, s, params, pending, nbrs, status, config, failed=None, blame=""):
    """Writes the last good state and the diagnostics up to it, then raises SimulationError."""
    good = int(s.step)
    if path is not None:
        _write_last_good(path, s, params, pending, nbrs, config)
    where = ""
    if failed is not None:
        where = f" between t = {float(s.t):.6g} s (step {good}, last good state) and t = {float(failed.t):.6g} s"
    message = f"simulation stopped{where}: {st.describe(status)}{blame}"
    if path is not None:
        io.set_attr(path, "stopped", message)  # the diagnosis stays with the file (`jaxsph info`)
    raise SimulationError(message + (f"; the last good state is the last snapshot in {path}" if path else ""),
                          status, s, path)
