"""Command line.

  jaxsph run SCENE --out FILE.h5 [--t-end T] [--resume] [--preset NAME ...] [--dry-run] [KEY=VALUE ...]
  jaxsph scenes                  list scenes and their parameters (defaults, units)
  jaxsph info FILE.h5            summarize an output file (how far it ran, diagnostics, gauges)
  jaxsph demo                    the hydrostatic tank at small size, both schemes (the main job)
  jaxsph accuracy                print the operator accuracy table on jittered lattices

``run`` and ``demo`` keep JAX's compiled programs on disk (``compilation_cache``), so that running
a scene again at the same size does not compile it again.
"""
from __future__ import annotations

import argparse
import os
import sys
import time


def compilation_cache() -> str | None:
    """Turns on JAX's persistent compilation cache for this process and returns its folder:
    $JAXSPH_CACHE, else $XDG_CACHE_HOME/jaxsph/xla (~/.cache/jaxsph/xla); JAXSPH_CACHE=off (or
    empty) leaves it off, and a JAX_COMPILATION_CACHE_DIR already set is JAX's own (left as it
    is). JAX keys the programs on their code, flags and the jax version, so a changed scene size
    or solver option compiles afresh (parameters such as nu or alpha are traced: no compile)."""
    if os.environ.get("JAX_COMPILATION_CACHE_DIR"):
        return os.environ["JAX_COMPILATION_CACHE_DIR"]
    default = os.path.join(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "jaxsph", "xla")
    path = os.environ.get("JAXSPH_CACHE", default)
    if path.strip().lower() in ("", "off"):
        return None
    import jax

    jax.config.update("jax_compilation_cache_dir", path)
    # every program, the scene set-up's small ones too (no size cap: JAX needs the filelock
    # package for one; the folder can be deleted at any time)
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    return path


def demo(args) -> int:
    """The main job at small size: the hydrostatic tank over a wavy bottom, both schemes."""
    from . import driver, plotting, scenes
    from . import io as jio
    from .scenes.hydrostatic import exact_pressure, pressure_errors

    out = {}
    t0 = time.perf_counter()
    print(f"hydrostatic tank, R = {args.rsin} cm, d0 = {args.d0} cm, t_end = {args.t_end} s, both schemes")
    for scheme in ("2nd-1st", "0th-0th"):
        scene = scenes.hydrostatic(rsin=args.rsin, d0=args.d0, scheme=scheme, output_interval=args.t_end / 5)
        path = f"{args.prefix}_{scheme}.h5"
        driver.run(scene, args.t_end, path, chunk=100, progress=not args.quiet)
        snap = jio.read_snapshot(path)
        f = snap["kind"] == 0
        e = pressure_errors(snap["x"][f], snap["y"][f], snap["p"][f], bed=scene.params.bathymetry)
        d = jio.read_diagnostics(path)
        print(f"  {scheme}: {int(f.sum())} fluid particles, {int(d['step'][-1])} steps, pressure error "
              f"L2 {100 * e['l2']:.2f} %, max {100 * e['max']:.2f} % of rho g H, bottom third "
              f"{100 * e['l2_bottom_third']:.2f} %; PPE {d['ppe_iterations'].mean():.0f} iterations/step; "
              f"output {path}")
        out[f"{scheme} (L2 {100 * e['l2']:.2f} %)"] = snap
    plotting.pressure_fields(out, f"{args.prefix}_pressure.png", title=f"t = {args.t_end} s")
    plotting.pressure_profile(out, f"{args.prefix}_profile.png", exact_pressure, x_band=(10, 15))
    print(f"  figures {args.prefix}_pressure.png, {args.prefix}_profile.png; done in "
          f"{time.perf_counter() - t0:.0f} s")
    return 0


def accuracy(args) -> int:
    from . import accuracy as acc

    t0 = time.perf_counter()
    print("jaxsph operator accuracy (float64, M4 kernel, h = 1.2 d0)\n")
    print("1) Exactness on phi = 1.3x^2 - 0.7xy + 2.1y^2 + 0.4x - 1.1y + 0.25, 24x24 lattice,")
    print("   jitter U(-0.3, 0.3) d0, volumes d0^2 (1 +- 30 %). Max abs error of the derivatives")
    print("   (second derivatives for sph2 / espanol_revenga, Laplacian for eq. 6, gradient otherwise):\n")
    x, y, vol = acc.jittered_lattice(24, 24, 1.0, 0.3, seed=0, volume_spread=0.3)
    errs = acc.model_errors(x, y, vol, 1.0, acc.quadratic)
    print(f"   {'model':<18}{'interior':>12}{'truncated support':>20}")
    for k in ("sph2", "gradient_2nd", "espanol_revenga", "laplacian_eq6", "gradient_1st"):
        a, b = errs[k]
        print(f"   {k:<18}{a:12.2e}{b:20.2e}")
    print("\n2) Convergence of the Laplacian of sin(2x)cos(3y) + x^3 y on [0,1]^2, jitter 0.2 d0")
    print("   (RMS error over particles at least 2h inside):\n")
    d0s, table, orders = acc.convergence_table(resolutions=tuple(args.resolutions))
    head = "".join(f"{'d0=1/' + str(round(1 / d)):>12}" for d in d0s)
    print(f"   {'model':<28}{head}{'order':>8}")
    for k, v in table.items():
        print(f"   {k:<28}" + "".join(f"{e:12.3e}" for e in v) + f"{orders[k]:8.2f}")
    print(f"\n   done in {time.perf_counter() - t0:.1f} s")
    return 0


def _value(text):
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    if low in ("none", "null"):
        return None
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return text


def parse_assignments(items) -> dict:
    out = {}
    for item in items:
        key, sep, val = item.partition("=")
        if not sep or not key:
            raise SystemExit(f"jaxsph run: expected KEY=VALUE, got {item!r}")
        out[key.replace("-", "_")] = _value(val)
    return out


# Config fields every scene sets itself (the box, the walls, the gauges, the transformation from its
# bed; hydrostatic takes `transform` as its own parameter): not options of `jaxsph run`
SCENE_SET = ("d0", "box_lower", "box_upper", "walls", "gauges", "transform")


def solver_options() -> dict:
    """{name: default} of the ``jaxsph.Config`` fields a user may set for any scene."""
    import dataclasses

    from .config import Config

    return {f.name: f.default for f in dataclasses.fields(Config) if f.name not in SCENE_SET}


def options(builder) -> dict:
    """{name: default} of what ``jaxsph run`` takes for a scene: its parameters, then the solver
    options (``solver_options``, such as ``ppe_tol``), which the builders pass on to Config."""
    return {**solver_options(), **{name: default for name, default, _ in builder.PARAMETERS}}


def check_value(key, value, default):
    """The error naming ``key`` when a KEY=VALUE does not have its default's type, else None (where
    the default is None the builder decides; a None value is refused where the default is not)."""
    if default is None:
        return None
    if value is None:
        return f"{key} cannot be none (default {default!r})"
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if isinstance(default, bool):
        ok, kind = isinstance(value, bool), "true or false"
    elif isinstance(default, int):
        ok, kind = isinstance(value, int) and not isinstance(value, bool), "an integer"
    elif isinstance(default, float):
        ok, kind = number, "a number"
    elif isinstance(default, str):
        ok, kind = isinstance(value, str), "a string"
    else:
        ok, kind = False, f"a {type(default).__name__} (Python API only)"
    return None if ok else f"{key} must be {kind}, got {value!r}"


def run_scene(args) -> int:
    from pathlib import Path

    from . import driver, scenes
    from .config import PRESETS

    if args.scene not in scenes.SCENES:
        print(f"unknown scene {args.scene!r}; scenes: {', '.join(scenes.SCENES)}", file=sys.stderr)
        return 2
    builder = scenes.SCENES[args.scene]
    bad_preset = next((p for p in args.preset if p not in PRESETS), None)
    if bad_preset is not None:
        print(f"jaxsph run: --preset must be one of {', '.join(PRESETS)}, got {bad_preset!r}", file=sys.stderr)
        return 2
    # the presets' options in the order given, then KEY=VALUE, which overrides them
    kw = {k: v for p in args.preset for k, v in PRESETS[p].items()} | parse_assignments(args.assignments)
    out = Path(args.out)
    if args.resume and not out.is_file():
        print(f"jaxsph run: --resume needs an existing output file, {str(out)!r} is not one", file=sys.stderr)
        return 2
    stored = {}
    if args.resume:  # the run's own parameters, from the file; what the command line gives must agree
        try:
            stored = file_parameters(out, args.scene)
        except ValueError as e:
            print(f"jaxsph run: {e}", file=sys.stderr)
            return 2
    known = options(builder)
    unknown = sorted(set(kw) - set(known))
    if unknown:
        print(f"unknown parameter(s) {unknown} for scene {args.scene!r}; see `jaxsph scenes`", file=sys.stderr)
        return 2
    bad = [m for m in (check_value(k, v, known[k]) for k, v in kw.items()) if m]
    if bad:
        print(f"jaxsph run: {'; '.join(bad)}", file=sys.stderr)
        return 2
    if args.t_end is not None and not 0 < args.t_end < float("inf"):
        print(f"jaxsph run: --t-end must be a finite time > 0 [s], got {args.t_end!r}", file=sys.stderr)
        return 2
    if args.chunk < 1:
        print(f"jaxsph run: --chunk must be >= 1 (steps per compiled chunk), got {args.chunk!r}", file=sys.stderr)
        return 2
    if not out.parent.is_dir():
        print(f"jaxsph run: --out {str(out)!r}: directory {str(out.parent)!r} does not exist", file=sys.stderr)
        return 2
    try:
        scene = builder(**(stored | kw))
    except (ValueError, TypeError) as e:
        print(f"jaxsph run: {e}", file=sys.stderr)
        return 2
    if args.dry_run:
        print(describe(args.scene, scene, args.t_end))
        return 0
    if out.exists() and not (args.resume or args.overwrite):
        print(f"jaxsph run: --out {str(out)!r} exists: add --resume to continue its run or --overwrite to "
              "replace it", file=sys.stderr)
        return 2
    try:
        driver.run(scene, args.t_end, args.out, resume=args.resume, chunk=args.chunk)
    except driver.SimulationError as e:
        print(f"jaxsph run: {e}", file=sys.stderr)
        return 1
    except ValueError as e:  # the driver's own checks (a file that is not this scene's run, ...)
        print(f"jaxsph run: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # the driver wrote the last good state and said so
        return 130
    print(f"wrote {args.out}")
    return 0


def file_parameters(path, scene_name) -> dict:
    """The scene parameters a jaxsph output file was run with (its ``config`` attribute), for
    ``--resume``; ValueError where it is not a jaxsph file of scene ``scene_name`` or holds no
    snapshot to resume from."""
    from . import io as jio

    try:
        run = jio.read_run(path)
        has_snapshot = bool(jio.snapshot_names(path))
    except ValueError as e:
        raise ValueError(f"--resume: {e}") from None
    except KeyError:
        raise ValueError(f"--resume: {str(path)!r} is not a jaxsph output file (no /snapshots)") from None
    if run["scene"] != scene_name:
        raise ValueError(f"--resume: {str(path)!r} holds a {run['scene']!r} run, not {scene_name!r}")
    if not has_snapshot:
        raise ValueError(f"--resume: {str(path)!r} holds no snapshot to continue from")
    return jio.from_strict_json(run["parameters"])


def describe(name, scene, t_end) -> str:
    """What ``jaxsph run --dry-run`` prints: the scene's size, step (its bound where adaptive),
    alpha and end time, and every solver option that differs from ``jaxsph.Config``'s default
    (a scene's own choices, such as the dam breaks' guards, among them)."""
    import numpy as np

    c, n = scene.config, int(np.size(scene.state.kind))
    fluid = int(np.sum(np.asarray(scene.state.kind) == 0))
    changed = {k: getattr(c, k) for k, d in solver_options().items() if getattr(c, k) != d}
    step = "adaptive, bound" if c.adaptive_dt else "fixed"
    return (f"{name}: {n} particles ({fluid} fluid), d0 = {c.d0:g}, dt {step} {float(scene.params.dt):.4g}, "
            f"alpha {float(scene.params.alpha):.4g}, t_end {t_end if t_end is not None else scene.t_end:g}; "
            "options other than the defaults: "
            + (", ".join(f"{k}={v!r}" for k, v in sorted(changed.items())) or "none"))


def info(args) -> int:
    """A summary of an output file: scene, parameters, how far it ran and how, its gauges."""
    import json
    from pathlib import Path

    import numpy as np

    from . import io as jio
    from . import state as st

    path = Path(args.file)
    if not path.is_file():
        print(f"jaxsph info: {str(path)!r} is not a file", file=sys.stderr)
        return 2
    attrs = jio.read_attrs(path)
    config = json.loads(attrs["config"])
    names, times = jio.snapshot_times(path)
    last = jio.read_snapshot(path)
    d = jio.read_diagnostics(path)
    fluid = int((last["kind"] == 0).sum())
    print(f"{path}: scene {attrs['scene']!r}, jaxsph {attrs['jaxsph_version']}, units {attrs['units']}")
    print(f"  parameters: {json.dumps(config.get('parameters', {}), default=str)}")
    print(f"  {last['x'].size} particles ({fluid} fluid); {len(names)} snapshots, t = {times[0]:g} to {times[-1]:g} s "
          f"(step {int(last['step'])}); last snapshot status: {st.describe(int(last.get('status', 0)))}")
    if "stopped" in attrs:
        print(f"  STOPPED: {attrs['stopped']}")
    if d["step"].size:
        drift = float(np.max(np.abs(d["fluid_volume"] / d["fluid_volume"][0] - 1)))
        print(f"  steps recorded: {d['step'].size}; dt {d['dt'].min():.3g} to {d['dt'].max():.3g} s; PPE iterations "
              f"mean {d['ppe_iterations'].mean():.1f}, max {int(d['ppe_iterations'].max())}, largest residual "
              f"{d['ppe_residual'].max():.2e}; max speed {d['max_speed'].max():.3g}; volume drift {drift:.2e}")
        hits = d.get("wall_guarded", np.zeros(0))  # absent in files written before the guard
        if hits.any():
            print(f"  wall guard: {int(hits.sum())} particle contacts in {int((hits > 0).sum())} steps "
                  f"(first at t = {d['t'][hits > 0][0]:.4g} s)")
    for name, g in jio.read_gauges(path).items():
        print(f"  gauge {name} at x = {g['x']:g}: depth {g['depth'].min():.4g} to {g['depth'].max():.4g} "
              f"(last {g['depth'][-1]:.4g})" if g["t"].size else f"  gauge {name} at x = {g['x']:g}: no records")
    return 0


def list_scenes(args) -> int:
    from . import scenes

    for name, builder in scenes.SCENES.items():
        print(f"{name}: {(builder.__doc__ or '').strip().splitlines()[0]}")
        for key, default, text in builder.PARAMETERS:
            print(f"    {key:<20} default {default!r:<12} {text}")
    rest = [f"{name}={default!r}" for name, default in solver_options().items()]
    print("solver options, any scene (jaxsph.Config; its docstring describes each), with their defaults "
          "(a scene's own listing above takes precedence):")
    line = "   "
    for item in rest:
        if len(line) + len(item) > 100:
            print(line)
            line = "   "
        line += " " + item
    print(line)
    from .config import PRESETS

    print("presets (jaxsph run --preset NAME; jaxsph.PRESETS):")
    for name, opts in PRESETS.items():
        print(f"    {name:<14} " + " ".join(f"{k}={v!r}" for k, v in opts.items()))
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="jaxsph", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    d = sub.add_parser("demo", help="run the hydrostatic tank at small size, both schemes")
    d.add_argument("--d0", type=float, default=1.25)
    d.add_argument("--rsin", type=float, default=6.0)
    d.add_argument("--t-end", type=float, default=0.5)
    d.add_argument("--prefix", default="jaxsph_demo")
    d.add_argument("--quiet", action="store_true")
    a = sub.add_parser("accuracy", help="print the operator accuracy table")
    a.add_argument("--resolutions", type=int, nargs="+", default=[10, 20, 40, 80],
                   help="particles per unit length for the convergence table")
    r = sub.add_parser("run", help="run a scene with the driver, writing HDF5")
    r.add_argument("scene")
    r.add_argument("--out", required=True, help="output file (.h5)")
    r.add_argument("--t-end", type=float, default=None, help="end time [s] (default: the scene's)")
    r.add_argument("--resume", action="store_true",
                   help="continue the run in --out from its last snapshot, with the file's parameters")
    r.add_argument("--overwrite", action="store_true", help="replace --out if it exists")
    r.add_argument("--chunk", type=int, default=100, help="steps per compiled chunk")
    r.add_argument("--preset", action="append", default=[], metavar="NAME",
                   help="an option set (jaxsph.PRESETS: still_water, long_step, fast_dambreak; repeatable; "
                        "KEY=VALUE overrides it)")
    r.add_argument("--dry-run", action="store_true",
                   help="build the scene, print its size and the options that differ from the defaults, run nothing")
    r.add_argument("assignments", nargs="*", metavar="KEY=VALUE",
                   help="scene parameters and solver options (`jaxsph scenes` lists both)")
    sub.add_parser("scenes", help="list scenes and their parameters")
    i = sub.add_parser("info", help="summarize an output file (how far it ran, diagnostics, gauges)")
    i.add_argument("file")
    args, rest = parser.parse_known_args(argv)
    if rest:  # KEY=VALUE items placed after options (argparse leaves them over)
        if args.command != "run" or any(r.startswith("-") for r in rest):
            parser.error(f"unrecognized arguments: {' '.join(rest)}")
        args.assignments = list(args.assignments) + rest
    if args.command in ("run", "demo"):
        compilation_cache()
    return {"demo": demo, "accuracy": accuracy, "run": run_scene, "scenes": list_scenes, "info": info}[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
