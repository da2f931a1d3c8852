"""The host driver: HDF5 layout, diagnosis of failures, overflow reallocation, kill -9 and resume."""
import json
import os
import signal
import subprocess
import sys
import time
from types import SimpleNamespace

import h5py
import jax.numpy as jnp
import numpy as np
import pytest

import jaxsph
from jaxsph import driver, io, scenes
from jaxsph import state as st

ARGS = dict(d0=2.5, rsin=6.0, output_interval=0.02)
T_END = 0.1
CHUNK = 20


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    path = tmp_path_factory.mktemp("run") / "full.h5"
    final = jaxsph.run(scenes.hydrostatic(**ARGS), T_END, path, chunk=CHUNK, progress=False)
    return path, final


def test_output_layout(uninterrupted):
    path, final = uninterrupted
    with h5py.File(path, "r") as f:
        assert f.attrs["scene"] == "hydrostatic"
        cfg = json.loads(f.attrs["config"], parse_constant=lambda c: pytest.fail(f"config holds {c}, not JSON"))
        assert cfg["parameters"]["d0"] == 2.5 and cfg["config"]["scheme"] == "2nd-1st"
        assert cfg["config"]["max_stencil_spread"] == "inf"  # a non-finite float, as a string
        assert f.attrs["jaxsph_version"] == jaxsph.__version__ and "cm" in f.attrs["units"]
        names = sorted(f["snapshots"])
        assert names == [f"{k:08d}" for k in range(0, 201, 40)]
        g = f["snapshots"][names[-1]]
        assert g.attrs["step"] == 200 and g.attrs["t"] == pytest.approx(T_END)
        for k in ("x", "y", "u", "v", "p", "rho", "kind", "free_surface"):
            assert g[k].shape == (final.xi.size,)
        d = f["diagnostics"]
        for k in ("t", "dt", "ppe_iterations", "ppe_residual", "max_speed", "fluid_volume"):
            assert d[k].shape == (200,)
        np.testing.assert_array_equal(d["step"][()], np.arange(1, 201))
        vol = d["fluid_volume"][()]
        assert np.all(np.abs(vol / vol[0] - 1) < 5e-3)


def test_kill_and_resume_matches_uninterrupted(uninterrupted, tmp_path):
    path, final = uninterrupted
    out = tmp_path / "killed.h5"
    cmd = [sys.executable, "-m", "jaxsph.cli", "run", "hydrostatic", "--out", str(out), "--t-end", str(T_END),
           "--chunk", str(CHUNK)] + [f"{k}={v}" for k, v in ARGS.items()]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 300
    while time.time() < deadline:
        time.sleep(0.2)
        try:
            if out.exists() and len(io.snapshot_names(out)) >= 3:
                break
        except OSError:
            pass
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    names = io.snapshot_names(out)  # the file is readable after kill -9
    assert 3 <= len(names) < 6, names
    r = subprocess.run(cmd + ["--resume"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    a, b = io.read_snapshot(out), io.read_snapshot(path)
    assert a["step"] == b["step"] == 200
    for k in ("xi", "zeta", "u", "v", "p"):
        np.testing.assert_array_equal(a[k], b[k])
    np.testing.assert_array_equal(io.read_diagnostics(out)["step"], np.arange(1, 201))


def test_restore_a_snapshot_and_advance_it_as_the_run_did(uninterrupted):
    """jaxsph.restore: the state at step 160 of the file, advanced by two chunks as the driver steps
    them, is the file's last snapshot exactly; a step without a snapshot and a file of other
    settings are refused, the latter kept with check=False (a replay with other settings)."""
    path, _ = uninterrupted
    scene = scenes.hydrostatic(**ARGS)
    config, s, nbrs = jaxsph.restore(scene, path, 160)
    assert int(s.step) == 160 and float(s.t) == pytest.approx(0.08)
    for _ in range(2):
        (s, nbrs), _ = driver.advance(config, scene.params, s, nbrs, CHUNK, T_END)
    end = io.read_snapshot(path)
    assert int(s.step) == end["step"] == 200 and int(s.status) == 0
    assert float(s.t) == end["t"]
    for k in ("xi", "zeta", "u", "v", "p", "rho", "rho_target", "p_rate", "free_surface"):
        np.testing.assert_array_equal(np.asarray(getattr(s, k)), end[k])
    with pytest.raises(ValueError, match="no snapshot at step 170; it has steps 0, 40, 80, 120, 160, 200$"):
        jaxsph.restore(scene, path, 170)
    other = scenes.hydrostatic(**(ARGS | dict(rsin=4.0)))
    with pytest.raises(ValueError, match="was run with other settings: rsin = 6.0 in the file, 4.0 now"):
        jaxsph.restore(other, path)
    assert int(jaxsph.restore(other, path, check=False)[1].step) == 200


@pytest.mark.parametrize("how", ["sigterm", "keyboard"])
def test_an_interrupt_writes_the_last_chunk_and_resume_ends_as_uninterrupted(how, uninterrupted, tmp_path, monkeypatch):
    """A SIGTERM (raised as SystemExit(143) while a run is in progress) or a KeyboardInterrupt in
    the fourth chunk call: the driver first writes the third chunk's state (step 60, between two
    snapshot times) with its diagnostics and marks the file stopped; the resumed run ends in the
    uninterrupted run's state, bit for bit, with every step's diagnostics once."""
    path, final = uninterrupted
    real, calls = driver.simulate_jit, []

    def interrupted(*a, **k):
        calls.append(1)
        if len(calls) == 4:
            if how == "keyboard":
                raise KeyboardInterrupt
            assert signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL, "the driver did not take SIGTERM"
            signal.raise_signal(signal.SIGTERM)
        return real(*a, **k)

    ended = []

    def terminate(code):  # the process's end after a SIGTERM (os._exit), held here
        ended.append(code)
        raise SystemExit(code)

    monkeypatch.setattr(driver, "simulate_jit", interrupted)
    monkeypatch.setattr(driver, "_terminate", terminate)
    out = tmp_path / "interrupted.h5"
    with pytest.raises(SystemExit if how == "sigterm" else KeyboardInterrupt) as err:
        jaxsph.run(scenes.hydrostatic(**ARGS), T_END, out, chunk=CHUNK, progress=False)
    assert ended == ([143] if how == "sigterm" else [])
    if how == "sigterm":
        assert err.value.code == 143
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL  # restored
    assert io.read_snapshot(out)["step"] == 3 * CHUNK
    assert "interrupted at t = " in io.read_attrs(out)["stopped"]
    np.testing.assert_array_equal(io.read_diagnostics(out)["step"], np.arange(1, 3 * CHUNK + 1))
    monkeypatch.setattr(driver, "simulate_jit", real)
    resumed = jaxsph.run(scenes.hydrostatic(**ARGS), T_END, out, chunk=CHUNK, progress=False, resume=True)
    for k in ("xi", "zeta", "u", "v", "p"):
        np.testing.assert_array_equal(np.asarray(getattr(resumed, k)), np.asarray(getattr(final, k)))
    np.testing.assert_array_equal(io.read_diagnostics(out)["step"], np.arange(1, 201))
    assert "stopped" not in io.read_attrs(out)


def test_sigterm_ends_a_run_at_once_in_the_middle_of_a_long_chunk(tmp_path):
    """`kill` (SIGTERM) of `jaxsph run` while XLA computes a chunk of 100,000 steps (minutes):
    the initial state is the last snapshot, the file says it was interrupted, and the process
    ends with 143 within 60 s of the signal (before os._exit, the exit waited for the chunk)."""
    out = tmp_path / "long.h5"
    cmd = [sys.executable, "-m", "jaxsph.cli", "run", "hydrostatic", "--out", str(out), "--t-end", "50",
           "--chunk", "100000"] + [f"{k}={v}" for k, v in ARGS.items()]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 300
    while time.time() < deadline and not out.exists():
        time.sleep(0.2)
    time.sleep(20)  # into the chunk (its compilation takes ~5-15 s here)
    assert proc.poll() is None, proc.stderr.read()[-2000:]
    t0 = time.time()
    proc.send_signal(signal.SIGTERM)
    try:
        code = proc.wait(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail("the run was still computing 60 s after SIGTERM")
    assert code == 143 and time.time() - t0 < 60
    assert io.read_snapshot(out)["step"] == 0
    assert "interrupted at t = 0 s" in io.read_attrs(out)["stopped"]


def test_resume_refuses_a_file_of_another_run(uninterrupted, tmp_path):
    """Resuming with another spacing, solver option or scene is refused, naming what differs,
    before anything is written (it would continue the file's particles with another kernel)."""
    path, _ = uninterrupted
    copy = tmp_path / "copy.h5"
    copy.write_bytes(path.read_bytes())
    with pytest.raises(ValueError, match=r"d0 = 2.5 in the file, 5.0 now"):
        jaxsph.run(scenes.hydrostatic(**{**ARGS, "d0": 5.0}), T_END + 0.02, copy, resume=True, progress=False)
    with pytest.raises(ValueError, match=r"ppe_tol = 1e-08 in the file, 0.0001 now"):
        jaxsph.run(scenes.hydrostatic(ppe_tol=1e-4, **ARGS), T_END + 0.02, copy, resume=True, progress=False)
    with pytest.raises(ValueError, match="holds a 'hydrostatic' run, not 'sloshing'"):
        jaxsph.run(scenes.hydrostatic(**ARGS)._replace(name="sloshing"), T_END + 0.02, copy, resume=True,
                   progress=False)
    assert path.read_bytes() == copy.read_bytes()  # untouched


def test_resume_compares_a_field_newer_than_the_file_with_its_default(uninterrupted, tmp_path):
    """A file written before a Config field existed ran with that field's default: resuming it
    with another value is refused, naming the field; with the default it is accepted."""
    path, _ = uninterrupted
    old = tmp_path / "old.h5"
    old.write_bytes(path.read_bytes())
    with h5py.File(old, "r+") as f:  # the file of a version without Config.force_number
        stored = json.loads(f.attrs["config"])
        del stored["config"]["force_number"]
        f.attrs["config"] = json.dumps(stored)
    snap = io.read_snapshot(old)
    driver.check_resumable(old, scenes.hydrostatic(**ARGS), snap)
    with pytest.raises(ValueError, match=r"force_number = 0.25 by default in the file's version, 0.1 now") as err:
        driver.check_resumable(old, scenes.hydrostatic(force_number=0.1, **ARGS), snap)
    assert "the option(s) newer than the file as it ran them: force_number=0.25)" in str(err.value)


def test_cli_resume_takes_the_files_parameters_and_refuses_to_overwrite(uninterrupted, tmp_path, capsys):
    """`jaxsph run SCENE --out F --resume` continues F with the parameters it was run with (none
    need repeating; one that disagrees is refused, naming it); without --resume or --overwrite an
    existing F is not replaced."""
    from jaxsph import cli

    path, _ = uninterrupted
    copy = tmp_path / "copy.h5"
    copy.write_bytes(path.read_bytes())
    base = ["run", "hydrostatic", "--out", str(copy), "--chunk", str(CHUNK), "--t-end", str(T_END + 0.02)]
    assert cli.main(base) == 2
    assert "exists: add --resume to continue its run or --overwrite to replace it" in capsys.readouterr().err
    assert cli.main(base + ["--resume", "d0=5.0"]) == 2
    assert "d0 = 2.5 in the file, 5.0 now" in capsys.readouterr().err
    assert cli.main(["run", "sloshing", "--out", str(copy), "--resume"]) == 2
    assert "holds a 'hydrostatic' run, not 'sloshing'" in capsys.readouterr().err
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f.create_dataset("x", data=np.zeros(3))
    assert cli.main(["run", "hydrostatic", "--out", str(other), "--resume"]) == 2
    assert "is not a jaxsph output file (no 'scene' / 'config' attributes)" in capsys.readouterr().err
    assert path.read_bytes() == copy.read_bytes()
    assert cli.main(base + ["--resume"]) == 0
    assert io.read_snapshot(copy)["step"] == 240


def test_strict_json_round_trips_nonfinite_floats():
    value = {"a": float("inf"), "b": [1.0, float("-inf"), {"c": float("nan")}], "d": "inflow", "e": 2}
    back = io.from_strict_json(json.loads(json.dumps(io.strict_json(value), allow_nan=False)))
    assert back["a"] == float("inf") and back["b"][:2] == [1.0, float("-inf")] and np.isnan(back["b"][2]["c"])
    assert back["d"] == "inflow" and back["e"] == 2


def test_a_float32_runs_time_stays_float64_on_resume():
    """Time is float64 in every scene (float32 time drifts past t_end; resumed in float32, a run
    whose time rounded to float32(t_end) < t_end looped without a step): the snapshot's t keeps
    the state's time dtype, not the fields' one."""
    sc = scenes.hydrostatic(dtype="float32", **ARGS)
    snap = {k: np.asarray(v) for k, v in sc.state._asdict().items()} | {"t": 0.1 + 1e-12, "step": 7}
    s = driver._state_from_snapshot(snap, sc.state)
    assert s.t.dtype == jnp.float64 and s.u.dtype == jnp.float32 and float(s.t) == 0.1 + 1e-12


def test_driver_refuses_bad_intervals_and_a_floor_above_the_step(tmp_path):
    sc = scenes.hydrostatic(**ARGS)
    for kw, message in ((dict(output_interval=0.0), "output_interval must be a finite time > 0"),
                        (dict(output_interval=-1.0), "output_interval must be a finite time > 0"),
                        (dict(t_end=float("inf")), "t_end must be a finite time > 0")):
        with pytest.raises(ValueError, match=message):
            jaxsph.run(sc, out=tmp_path / "x.h5", progress=False, **kw)
    with pytest.raises(ValueError, match="Config.dt_min = 1.0 is above the time step"):
        jaxsph.run(scenes.hydrostatic(dt_min=1.0, **ARGS), T_END, tmp_path / "x.h5", progress=False)
    assert not (tmp_path / "x.h5").exists()


def test_forced_nan_stops_with_diagnosis(tmp_path):
    scene = scenes.hydrostatic(**ARGS)
    fluid = np.nonzero(np.asarray(scene.state.kind) == 0)[0]
    bad = scene.state._replace(u=scene.state.u.at[fluid[50]].set(jnp.nan))
    out = tmp_path / "nan.h5"
    with pytest.raises(driver.SimulationError, match="NaN") as err:
        jaxsph.run(scene._replace(state=bad), T_END, out, chunk=CHUNK, progress=False)
    assert err.value.status & st.NAN
    assert "particle(s) concerned: #" in str(err.value)
    snap = io.read_snapshot(out)  # the last good state is on disk and readable
    assert snap["step"] == 0 and snap["x"].shape == (scene.state.xi.size,)


def test_wall_penetration_names_the_particle(tmp_path):
    """A fluid particle thrown down through the bed in one step: the diagnosis names it, where it
    went and how fast."""
    scene = scenes.hydrostatic(**ARGS)
    fluid = np.nonzero(np.asarray(scene.state.kind) == 0)[0]
    lowest = fluid[np.argmin(np.asarray(scene.state.zeta)[fluid])]
    speed = -3 * scene.config.d0 / float(scene.params.dt)  # three spacings in one step
    bad = scene.state._replace(v=scene.state.v.at[lowest].set(speed))
    with pytest.raises(driver.SimulationError, match="crossed a wall") as err:
        jaxsph.run(scene._replace(state=bad), T_END, tmp_path / "wall.h5", chunk=CHUNK, progress=False)
    assert err.value.status & st.WALL_PENETRATION
    assert f"#{lowest} at (x, y) = (" in str(err.value)
    assert "crossed a wall" in io.read_attrs(tmp_path / "wall.h5")["stopped"]  # the diagnosis stays with the file


def test_wall_guard_keeps_the_run_going_and_counts_the_contact(tmp_path, capsys):
    """The same throw with Config.wall_guard: the run reaches t_end, the particle is back above the
    bed, and the contact is counted in the diagnostics and in `jaxsph info`."""
    from jaxsph import cli

    scene = scenes.hydrostatic(wall_guard=True, **ARGS)
    fluid = np.nonzero(np.asarray(scene.state.kind) == 0)[0]
    lowest = fluid[np.argmin(np.asarray(scene.state.zeta)[fluid])]
    bad = scene.state._replace(v=scene.state.v.at[lowest].set(-3 * scene.config.d0 / float(scene.params.dt)))
    out = tmp_path / "guard.h5"
    final = jaxsph.run(scene._replace(state=bad), 0.02, out, chunk=CHUNK, progress=False)
    assert float(final.t) == pytest.approx(0.02) and int(final.status) == 0
    fl = np.asarray(final.kind) == 0
    assert np.asarray(final.zeta)[fl].min() >= 0.0
    hits = io.read_diagnostics(out)["wall_guarded"]
    assert hits[0] >= 1 and hits.sum() >= 1
    assert cli.main(["info", str(out)]) == 0
    assert "wall guard: " in capsys.readouterr().out


def test_cli_info_summarizes_a_file_and_a_resume_clears_stopped(uninterrupted, tmp_path, capsys):
    from jaxsph import cli

    path, _ = uninterrupted
    copy = tmp_path / "copy.h5"
    copy.write_bytes(path.read_bytes())
    io.set_attr(copy, "stopped", "simulation stopped: a test")
    assert cli.main(["info", str(copy)]) == 0
    out = capsys.readouterr().out
    assert "scene 'hydrostatic'" in out and "STOPPED: simulation stopped: a test" in out and "volume drift" in out
    jaxsph.run(scenes.hydrostatic(**ARGS), T_END + 0.02, copy, chunk=CHUNK, resume=True, progress=False)
    assert "stopped" not in io.read_attrs(copy)
    assert cli.main(["info", str(tmp_path / "none.h5")]) == 2


def test_support_slots_change_nothing_and_grow_after_an_overflow(tmp_path):
    """Compacting each particle's pairs to those inside the kernel support (the default
    ``support_slots`` = 0: 25 slots, 1.25 x a lattice particle's 20, of this list's 28) gives the
    run of every slot (1000: the whole list) to rounding over a chunk (the summation order
    differs, and the PPE solves to 1e-8 follow it to about that level; over hundreds of steps a
    rounding difference can flip a particle's free-surface flag, a discrete change): the other
    pairs carry zeros. Slots too few for the pairs inside 2h (17) stop the chunk as an overflow
    ("support"); the driver grows them 1.5x and keeps the list's slots; the snapshots keep the grown
    slots, so a resumed run starts with them."""
    from jaxsph import solver

    scene = scenes.hydrostatic(**ARGS)
    k = solver.search_for(scene.config).allocate(scene.state.xi, scene.state.zeta).idx.shape[1]
    assert solver.pair_slots(scene.config, SimpleNamespace(idx=np.zeros((1, k)))) == 25 < k  # compacted
    t = CHUNK * float(scene.params.dt)
    compacted = jaxsph.run(scene, t, None, chunk=CHUNK, progress=False)
    every = jaxsph.run(scenes.hydrostatic(support_slots=1000, **ARGS), t, None, chunk=CHUNK, progress=False)
    for name in ("xi", "zeta", "u", "v", "p"):
        a, b = np.asarray(getattr(compacted, name)), np.asarray(getattr(every, name))
        assert np.max(np.abs(a - b)) <= 1e-7 * np.max(np.abs(b)), (name, np.max(np.abs(a - b)), np.max(np.abs(b)))
    events = []
    path = tmp_path / "short.h5"
    short = jaxsph.run(scenes.hydrostatic(support_slots=17, **ARGS), t, path, chunk=CHUNK, progress=False,
                       events=events)
    assert int(short.status) == 0 and [e["overflow"] for e in events] == [["support"]]
    assert events[0]["support_slots"] == 26 and events[0]["capacity"] == k
    for name in ("xi", "zeta", "u", "v", "p"):
        a, b = np.asarray(getattr(short, name)), np.asarray(getattr(compacted, name))
        assert np.max(np.abs(a - b)) <= 1e-7 * np.max(np.abs(b)), name
    assert io.read_snapshot(path)["support_slots"] == 26
    resumed = []
    jaxsph.run(scenes.hydrostatic(support_slots=17, **ARGS), 2 * t, path, chunk=CHUNK, progress=False,
               resume=True, events=resumed)
    assert resumed == []
    with pytest.raises(ValueError, match="support_slots"):
        scenes.hydrostatic(support_slots=0.75, **ARGS)


def test_multigrid_levels_sized_to_the_water_and_grown_when_it_spreads(monkeypatch, tmp_path):
    """jaxsph.run sizes the multigrid levels at 1.25x the cells the water occupies
    (solver.size_multigrid) and gives the run of the static bound (the padding rows are zeros);
    when a chunk ends with more occupied cells than a level holds, the level grows (an event;
    the chunk is kept) and the run goes on with the same answer. The snapshots keep the grown
    levels, and a restore (or resume) continues with them, not with levels sized anew."""
    from jaxsph import multigrid as mg
    from jaxsph import solver

    scene = scenes.hydrostatic(ppe_precond="multigrid", **ARGS)
    bound = mg.capacities(solver.multigrid_cells(scene.config), scene.state.xi.size)
    nbrs = solver.search_for(scene.config).allocate(scene.state.xi, scene.state.zeta)
    sized = solver.size_multigrid(scene.config, scene.state, nbrs).multigrid_capacity
    assert sized[0] < bound[0] and sized[-1] == bound[-1]
    t = 2 * CHUNK * float(scene.params.dt)
    fixed = jaxsph.run(scenes.hydrostatic(ppe_precond="multigrid", multigrid_capacity=bound, **ARGS), t, None,
                       chunk=CHUNK, progress=False)
    events = []
    real = mg.occupancy
    spread = iter([0, 100])  # the start, then the first chunk's end: 100 more level-1 cells
    monkeypatch.setattr(mg, "occupancy", lambda *a: (lambda o, k: (o[0] + k,) + o[1:])(real(*a), next(spread, 0)))
    out = tmp_path / "mg.h5"
    grown = jaxsph.run(scene, t, out, chunk=CHUNK, progress=False, events=events)
    (event,) = events
    assert event["overflow"] == ["multigrid"] and event["step"] == CHUNK and event["multigrid"][0] > sized[0]
    assert "multigrid_capacity" not in io.read_snapshot(out, f"{0:08d}")  # sized after the first write
    assert list(io.read_snapshot(out)["multigrid_capacity"]) == event["multigrid"]  # step 2 CHUNK, the end
    assert list(jaxsph.restore(scene, out)[0].multigrid_capacity) == event["multigrid"]
    with h5py.File(out, "r+") as f:  # capacities of another grid (three levels): sized anew, not taken
        f["snapshots"][f"{2 * CHUNK:08d}"].attrs["multigrid_capacity"] = np.asarray([9, 9, 9], np.int64)
    config, s, nbrs = jaxsph.restore(scene, out, check=False)
    assert config.multigrid_capacity == solver.size_multigrid(scene.config, s, nbrs).multigrid_capacity
    assert len(config.multigrid_capacity) == len(sized)
    for name in ("xi", "zeta", "u", "v", "p"):
        a, b = np.asarray(getattr(grown, name)), np.asarray(getattr(fixed, name))
        assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(b)), (name, np.max(np.abs(a - b)))


def test_forced_overflow_reallocates_or_stops(tmp_path, monkeypatch):
    scene = scenes.hydrostatic(neighbor_room=1.25, **ARGS)  # jax-md's room: half its list needs two growths
    real = driver._allocate
    calls = []

    def tight(search, s, capacity=None, cells=None, bathymetry=None):
        nb = real(search, s, capacity, cells, bathymetry)
        if not calls:  # first list far too small: every chunk overflows until re-allocated
            nb = driver.with_capacity(search, s, nb, nb.max_occupancy // 2, bathymetry)
        calls.append(nb.max_occupancy)
        return nb

    monkeypatch.setattr(driver, "_allocate", tight)
    final = jaxsph.run(scene, 0.02, tmp_path / "ok.h5", chunk=CHUNK, progress=False)
    # the list grows by 1.5x per overflow (from half the estimate: two re-allocations)
    assert int(final.status) == 0 and calls[1] == -(-3 * calls[0] // 2) and len(calls) == 3
    calls.clear()
    with pytest.raises(driver.SimulationError, match="neighbor list overflowed"):
        jaxsph.run(scene, 0.02, tmp_path / "fail.h5", chunk=CHUNK, progress=False, max_reallocations=0)
    assert io.read_snapshot(tmp_path / "fail.h5")["step"] == 0


def test_cell_list_overflow_grows_the_cells_not_the_slots(tmp_path, monkeypatch):
    """A first list whose cells hold half of what the fullest cell needs overflows in its cell
    list: the driver grows the cells by 1.5x until they fit and keeps the slots per particle
    (each slot costs in every step; growing them for a crowded cell made a 25k-particle dam break
    several times dearer per step). The cell size is kept in the snapshots for a resume."""
    scene = scenes.hydrostatic(**ARGS)
    real = driver._allocate
    sizes = []

    def crowded(search, s, capacity=None, cells=None, bathymetry=None):
        nb = real(search, s, capacity, cells, bathymetry)
        if not sizes:
            k = nb.max_occupancy
            nb = search.allocate(s.xi, s.zeta, bathymetry, extra_capacity=-(nb.cell_list_capacity // 2))
            nb = driver.with_capacity(search, s, nb, k, bathymetry)
        sizes.append((nb.max_occupancy, nb.cell_list_capacity))
        return nb

    monkeypatch.setattr(driver, "_allocate", crowded)
    events = []
    final = jaxsph.run(scene, 0.02, tmp_path / "cells.h5", chunk=CHUNK, progress=False, events=events)
    assert int(final.status) == 0 and len(sizes) >= 2
    assert [e["overflow"] for e in events] == [["cells"]] * (len(sizes) - 1)
    assert all(k == sizes[0][0] for k, _ in sizes)  # the slots are kept
    for (_, c0), (_, c1) in zip(sizes, sizes[1:]):
        assert c1 >= -(-3 * c0 // 2)
    assert io.read_snapshot(tmp_path / "cells.h5")["cell_capacity"] == sizes[-1][1]


def test_cli_scenes_and_bad_parameter(capsys):
    from jaxsph import cli

    assert cli.main(["scenes"]) == 0
    out = capsys.readouterr().out
    assert "hydrostatic" in out and "rsin" in out and "[cm]" in out
    assert "solver options" in out and "ppe_tol=1e-08" in out
    assert cli.main(["run", "hydrostatic", "--out", "/dev/null", "rsin=60"]) == 2
    assert "rsin = 60" in capsys.readouterr().err
    assert cli.main(["run", "hydrostatic", "--out", "/dev/null", "radius=3"]) == 2
    assert "unknown parameter(s) ['radius']" in capsys.readouterr().err


@pytest.mark.parametrize("argv, message", [
    (["rsin=abc"], "rsin must be a number, got 'abc'"),
    (["xsph=1"], "xsph must be true or false, got 1"),
    (["reproject=1.5"], "reproject must be an integer, got 1.5"),
    (["ppe_tol=-1"], "Config.ppe_tol must be > 0, got -1"),  # a solver option reaches the Config
    (["max_stencil_spread=0.5"], "Config.max_stencil_spread must be >= 1 (or inf: off), got 0.5"),
    (["max_pair_share=0"], "Config.max_pair_share must be > 0 (or inf: off), got 0"),
    (["min_pair_distance=-0.1"], "Config.min_pair_distance must be in [0, 2 h / d0) (x d0; 0: off), got -0.1"),
    (["--t-end", "-1"], "--t-end must be a finite time > 0 [s], got -1.0"),
    (["--chunk", "0"], "--chunk must be >= 1"),
    (["--resume"], "--resume needs an existing output file"),
    (["xsph=none"], "xsph cannot be none (default True)"),
    (["ppe_tol=null"], "ppe_tol cannot be none (default 1e-08)"),
    (["transform=0"], "transform must be true, false or None"),
    (["skin=nan"], "Config.skin must be >= 0"),
    (["dt_min=1"], "Config.dt_min = 1 is above the time step"),
])
def test_cli_bad_input_is_named_before_any_compilation(argv, message, tmp_path, capsys):
    from jaxsph import cli

    assert cli.main(["run", "hydrostatic", "--out", str(tmp_path / "x.h5"), *argv]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x.h5").exists()


@pytest.mark.parametrize("argv, message", [
    (["gauges=G5"], "gauges must be (name, x) pairs"),
    (["rounding=abc"], "rounding must be a length"),
    (["h_over_d0=1.6"], "the kernel support 2h reaches past the 3 wall layers (allowed: h_over_d0 <= 1.5)"),
])
def test_cli_bad_flume_input_is_named(argv, message, tmp_path, capsys):
    from jaxsph import cli

    assert cli.main(["run", "cadam_bump", "--out", str(tmp_path / "x.h5"), "d0=0.3", *argv]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x.h5").exists()


def test_every_listed_option_reaches_every_scene():
    """`jaxsph scenes` lists the Config fields as options of any scene: each builder takes all of
    them at their defaults together (none collides with a keyword the builder sets itself)."""
    from jaxsph import cli

    coarse = {"hydrostatic": 5.0, "sloshing": 2.0, "dambreak_sill": 2.0, "cadam_bump": 0.15, "column_collapse": 0.005715}
    for name, builder in scenes.SCENES.items():
        own = {k for k, _, _ in builder.PARAMETERS}
        extra = {k: v for k, v in cli.options(builder).items() if k not in own}
        assert "ppe_tol" in extra and "transform" not in extra
        sc = builder(d0=coarse[name], **extra)
        assert sc.config.ppe_tol == extra["ppe_tol"]


def test_cli_presets_and_dry_run(tmp_path, capsys):
    """`jaxsph run --preset NAME` applies a jaxsph.PRESETS option set (in the order given; KEY=VALUE
    overrides it), an unknown name is refused naming the allowed ones, and --dry-run builds the
    scene and prints the options that differ from the defaults without running or writing."""
    import jaxsph
    from jaxsph import cli

    out = tmp_path / "x.h5"
    assert set(jaxsph.PRESETS) == {"still_water", "long_step", "fast_dambreak"}
    assert jaxsph.PRESETS["fast_dambreak"] is jaxsph.FAST_DAMBREAK
    argv = ["run", "cadam_bump", "--out", str(out), "--dry-run", "--preset", "fast_dambreak", "d0=0.3",
            "adaptive_dt=true", "dt=0.044", "ppe_tol=1e-5"]
    assert cli.main(argv) == 0
    text = capsys.readouterr().out
    assert "courant=0.3" in text and "ppe_tol=1e-05" in text and "adaptive_dt=True" in text  # the override wins
    assert "wall_guard=True" in text and "bound 0.044" in text and not out.exists()
    assert cli.main(["run", "hydrostatic", "--out", str(out), "--dry-run", "--preset", "still_water",
                     "--preset", "long_step", "d0=5"]) == 0
    text = capsys.readouterr().out
    assert "shifting=False" in text and "reproject=4" in text and "options other than the defaults: none" not in text
    assert cli.main(["run", "hydrostatic", "--out", str(out), "--dry-run", "d0=5"]) == 0
    assert "options other than the defaults: none" in capsys.readouterr().out
    assert cli.main(["run", "hydrostatic", "--out", str(out), "--preset", "fast", "d0=5"]) == 2
    assert "--preset must be one of still_water, long_step, fast_dambreak, got 'fast'" in capsys.readouterr().err
    assert cli.main(["scenes"]) == 0 and "fast_dambreak  courant=0.3 ppe_tol=0.0001" in capsys.readouterr().out


def test_cli_output_directory_must_exist(tmp_path, capsys):
    from jaxsph import cli

    assert cli.main(["run", "hydrostatic", "--out", str(tmp_path / "no" / "x.h5")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_unconverged_ppe_stops_the_run(tmp_path):
    scene = scenes.hydrostatic(ppe_maxiter=3, ppe_fallback=None, **ARGS)
    with pytest.raises(driver.SimulationError, match="pressure Poisson solve did not converge"):
        jaxsph.run(scene, T_END, tmp_path / "ppe.h5", chunk=CHUNK, progress=False)
    assert io.read_snapshot(tmp_path / "ppe.h5")["step"] == 0


def test_capacity_request_beyond_the_cell_list_grows_the_cells():
    """Asking for more slots than the cell list supplies (cell capacity x 9 candidates) grows the
    cells: the list has the slots asked for and an update keeps its width (a request beyond the
    candidate width once made the rebuild narrower than the list: a shape error in a sweep at
    R = 22 cm; then, capped, overflows that only bigger cells cure stopped the run)."""
    scene = scenes.hydrostatic(**ARGS)
    search = jaxsph.solver.search_for(scene.config)
    width = search.allocate(scene.state.xi, scene.state.zeta).cell_list_capacity * driver.CELLS
    nb = driver._allocate(search, scene.state, capacity=3 * width)
    assert nb.idx.shape[1] == nb.max_occupancy == 3 * width <= nb.cell_list_capacity * driver.CELLS
    moved = scene.state.zeta + 2.0 * scene.config.d0  # beyond the skin: the update rebuilds
    again = search.update(scene.state.xi, moved, nb)
    assert again.idx.shape == nb.idx.shape
    capped = driver.with_capacity(search, scene.state, search.allocate(scene.state.xi, scene.state.zeta), 3 * width)
    assert capped.idx.shape[1] == width and search.update(scene.state.xi, moved, capped).idx.shape[1] == width


def test_neighbor_room_sizes_a_new_list_and_is_checked():
    """Config.neighbor_room is the spare capacity of a new list (slots and cells over the fullest
    row and cell; 1.5 by default, jax-md's 1.25 on request); below 1 it is refused, naming the field."""
    assert scenes.hydrostatic(**ARGS).config.neighbor_room == 1.5
    lists = {}
    for room in (1.25, 1.5):
        scene = scenes.hydrostatic(neighbor_room=room, **ARGS)
        search = jaxsph.solver.search_for(scene.config)
        assert search.grid.capacity_multiplier == room
        lists[room] = driver._allocate(search, scene.state)
    a, b = lists[1.25], lists[1.5]
    assert b.max_occupancy >= 1.15 * a.max_occupancy and b.cell_list_capacity >= 1.15 * a.cell_list_capacity
    assert not bool(b.did_buffer_overflow)
    with pytest.raises(ValueError, match="Config.neighbor_room must be .* >= 1, got 0.9"):
        scenes.hydrostatic(neighbor_room=0.9, **ARGS)


def test_resume_keeps_each_particles_relaxation_target_and_pressure_rate(tmp_path):
    """relaxation_target="initial" and ppe_guess="extrapolated": the target (each particle's
    first-step density) and the pressure rate (the PPE's start) are state, so a resumed run must
    read them back from the snapshot; resumed = uninterrupted, bit for bit."""
    args = dict(ARGS, relaxation_target="initial", ppe_guess="extrapolated")
    full = jaxsph.run(scenes.hydrostatic(**args), T_END, tmp_path / "full.h5", chunk=CHUNK, progress=False)
    part = tmp_path / "part.h5"
    jaxsph.run(scenes.hydrostatic(**args), 0.04, part, chunk=CHUNK, progress=False)
    snap = io.read_snapshot(part)
    assert snap["step"] == 80 and np.all(snap["rho_target"] > 0) and np.any(snap["p_rate"])
    resumed = jaxsph.run(scenes.hydrostatic(**args), T_END, part, chunk=CHUNK, progress=False, resume=True)
    for k in ("xi", "zeta", "u", "v", "p", "rho_target", "p_rate"):
        np.testing.assert_array_equal(np.asarray(getattr(resumed, k)), np.asarray(getattr(full, k)))


def test_resume_of_a_file_without_a_newer_diagnostic(uninterrupted, tmp_path):
    """A file written before a diagnostic existed (here reproject_iterations) resumes: the field
    is created with zeros for the old rows and extended from there."""
    path, _ = uninterrupted
    old = tmp_path / "old.h5"
    old.write_bytes(path.read_bytes())
    with h5py.File(old, "a") as f:
        del f["diagnostics"]["reproject_iterations"]
    jaxsph.run(scenes.hydrostatic(**ARGS), T_END + 0.02, old, chunk=CHUNK, resume=True, progress=False)
    d = io.read_diagnostics(old)
    assert d["reproject_iterations"].shape == d["t"].shape == (240,)
    np.testing.assert_array_equal(d["reproject_iterations"], 0)


def test_steps_after_an_error_are_skipped_not_computed():
    """A chunk whose state carries an error bit leaves it unchanged without computing the steps
    (from a failed state, with a particle out of the box, the solves ran to their iteration caps:
    a 50-step chunk took minutes). The skipped steps report zeros and active = False."""
    from jaxsph import solver

    sc = scenes.hydrostatic(**ARGS)
    nbrs = solver.search_for(sc.config).allocate(sc.state.xi, sc.state.zeta)
    bad = sc.state._replace(status=jnp.asarray(st.NAN, jnp.int32))
    (s1, _), info = solver.simulate_jit(sc.config, sc.params, bad, nbrs, 3)
    assert not np.any(np.asarray(info["active"]))
    np.testing.assert_array_equal(np.asarray(info["ppe_iterations"]), 0)
    np.testing.assert_array_equal(np.asarray(s1.xi), np.asarray(bad.xi))
    assert int(s1.step) == int(bad.step)


def test_command_line_keeps_compiled_programs_on_disk(tmp_path, monkeypatch):
    """cli.compilation_cache: $JAXSPH_CACHE (or ~/.cache/jaxsph/xla) becomes JAX's persistent
    cache, JAXSPH_CACHE=off leaves it off, and a JAX_COMPILATION_CACHE_DIR already set wins."""
    import jax

    from jaxsph import cli

    keys = ("jax_compilation_cache_dir", "jax_persistent_cache_min_compile_time_secs")
    saved = {k: getattr(jax.config, k) for k in keys}
    try:
        monkeypatch.delenv("JAX_COMPILATION_CACHE_DIR", raising=False)
        monkeypatch.setenv("JAXSPH_CACHE", str(tmp_path / "xla"))
        assert cli.compilation_cache() == str(tmp_path / "xla") == jax.config.jax_compilation_cache_dir
        assert jax.config.jax_persistent_cache_min_compile_time_secs == 0.0
        r = subprocess.run([sys.executable, "-c", "import os, jax, jax.numpy as jnp\n"
                            "from jaxsph import cli\n"
                            "cli.compilation_cache()\n"
                            "jax.jit(lambda x: jnp.sin(x) * 2)(jnp.ones(3)).block_until_ready()\n"
                            "assert os.listdir(os.environ['JAXSPH_CACHE']), 'nothing cached'\n"],
                           capture_output=True, text=True, timeout=300,
                           env={k: v for k, v in os.environ.items() if k != "JAX_COMPILATION_CACHE_DIR"})
        assert r.returncode == 0 and "Error" not in r.stderr, r.stderr[-2000:]
        monkeypatch.delenv("JAXSPH_CACHE")
        monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "home"))
        assert cli.compilation_cache() == str(tmp_path / "home" / "jaxsph" / "xla")
        for off in ("off", ""):
            jax.config.update("jax_compilation_cache_dir", None)
            monkeypatch.setenv("JAXSPH_CACHE", off)
            assert cli.compilation_cache() is None and jax.config.jax_compilation_cache_dir is None
        monkeypatch.setenv("JAX_COMPILATION_CACHE_DIR", str(tmp_path / "own"))
        monkeypatch.setenv("JAXSPH_CACHE", str(tmp_path / "xla"))
        assert cli.compilation_cache() == str(tmp_path / "own") and jax.config.jax_compilation_cache_dir is None
    finally:
        for k, v in saved.items():
            jax.config.update(k, v)
