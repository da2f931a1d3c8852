"""Where a compiled step's time goes, by source line: a `jax.profiler` trace of a chunk, each
executed XLA operation attributed to the Python line that made it (the compiled program's stack
frames).

  python benchmarks/profile_step.py [--scene dambreak|tank|tank_long|cadam] [--steps 5] [--top 25] [--small]

The scene is developed from rest (``common.developed``), a chunk of ``--steps`` steps compiled and
run once, then run under the profiler. Each operation's time (summed over its executions) goes to
two keys: the call made inside ``make_step``'s step (the phase: the PPE solve, the neighbor
update, an operator of the set-up) and the innermost line of its stack (a fusion counts where its
root operation was written: a matvec fused into the subtraction that uses it counts there). Operations outside the
step (the scan's bookkeeping) fall under "?". Writes results/profile_step_<scene>.json (ms per
step per key, the chunk's wall time) and prints the largest keys. Profiling adds its own
overhead: compare keys within one profile, and time changes with the benchmarks that alternate
variants (e.g. ``materialize.py``).
"""
from __future__ import annotations

import argparse
import collections
import gzip
import json
import os
import re
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import developed, long_step_tank, speed_scenes, write  # noqa: E402

STEP = "make_step.<locals>.step"


def scenes(small: bool):
    """{key: (scene maker, steps to develop)} of ``common.speed_scenes``, and (not small) "tank_long":
    the paper's tank with ``STILL_WATER`` + ``LONG_STEP`` at the force limit (its re-projections)."""
    out = {k: (make, develop) for k, (_, make, develop) in speed_scenes(small).items()}
    if not small:
        out["tank_long"] = (long_step_tank, 20)
    return out


def stack_frames(hlo: str):
    """frame id -> its stack, outermost first, as (file, function, line), from the tables an XLA
    HLO module's text ends with (FileNames, FunctionNames, FileLocations, StackFrames; a frame's
    parent_frame_id is one more than the parent's id, 0 for none)."""
    tables, current = {}, None
    for line in hlo.splitlines():
        if line in ("FileNames", "FunctionNames", "FileLocations", "StackFrames"):
            current = tables.setdefault(line, {})
            continue
        m = re.match(r"(\d+) (.*)", line) if current is not None else None
        if m is None:
            current = None
            continue
        current[int(m.group(1))] = m.group(2)
    files = {k: os.path.basename(v.strip('"')) for k, v in tables.get("FileNames", {}).items()}
    funcs = {k: v.strip('"') for k, v in tables.get("FunctionNames", {}).items()}
    locs = {}
    for k, v in tables.get("FileLocations", {}).items():
        d = dict(re.findall(r"(\w+)=(\d+)", v))
        locs[k] = (files[int(d["file_name_id"])], funcs[int(d["function_name_id"])], int(d["line"]))
    parent = {}
    for k, v in tables.get("StackFrames", {}).items():
        d = dict(re.findall(r"(\w+)=(\d+)", v))
        parent[k] = (int(d["file_location_id"]), int(d["parent_frame_id"]) - 1)

    def stack(fid):
        out = []
        while fid in parent and len(out) < 200:
            loc, fid = parent[fid]
            out.append(locs[loc])
        return out[::-1]

    return stack


def attribute(hlo: str, op_us: dict, steps: int) -> dict:
    """{"phase": {key: ms per step}, "line": {...}} for op name -> microseconds (a trace)."""
    stack = stack_frames(hlo)
    frame_of = dict(re.findall(r"^\s*(?:ROOT )?%?([\w.\-]+) = .*?stack_frame_id=(\d+)", hlo, re.M))
    # a loop's or branch's event spans the events of the operations inside it: count those only;
    # but a "small call" (how XLA's CPU compiler runs a scatter: a loop compiled whole) traces
    # nothing inside, so it counts as one operation (until 2026-12-21 it was skipped: PySPH's dam
    # break's scatter loops, 36 ms a step, went unattributed)
    control = set(re.findall(r"^\s*(?:ROOT )?%?([\w.\-]+) = [^\n]*? (?:while|conditional|call)\(", hlo, re.M))
    control -= set(re.findall(r"^\s*(?:ROOT )?%?([\w.\-]+) = [^\n]*? call\([^\n]*xla_cpu_small_call", hlo, re.M))
    phase, line = collections.Counter(), collections.Counter()
    for name, us in op_us.items():
        if name not in frame_of or name in control:
            continue
        st = stack(int(frame_of[name]))
        inner = [i for i, f in enumerate(st) if f[1] == STEP]
        key = (lambda f: f"{f[0]}:{f[2]} {f[1]}")
        phase[key(st[inner[-1] + 1]) if inner and inner[-1] + 1 < len(st) else "?"] += us / 1e3 / steps
        line[key(st[-1]) if st else "?"] += us / 1e3 / steps
    return {"phase": dict(phase.most_common()), "line": dict(line.most_common())}


def profile(make, develop: int, steps: int) -> dict:
    import jax

    from jaxsph import solver

    sc = make()
    config, s, nb, _ = developed(sc, develop)
    chunk = jax.jit(solver.simulate, static_argnums=(0, 4)).trace(config, sc.params, s, nb, steps).lower().compile()
    (s1, _), _ = jax.block_until_ready(chunk(sc.params, s, nb))
    t0 = time.perf_counter()
    jax.block_until_ready(chunk(sc.params, s, nb))
    wall = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as d:
        with jax.profiler.trace(d):
            jax.block_until_ready(chunk(sc.params, s, nb))
        (trace,) = Path(d).glob("**/*.trace.json.gz")
        events = json.load(gzip.open(trace))["traceEvents"]
    op_us = collections.Counter()
    for e in events:
        if e.get("ph") == "X":
            op_us[e["name"]] += e.get("dur", 0)
    out = attribute(chunk.as_text(), op_us, steps)
    return dict(particles=int(s.xi.size), steps=steps, status=int(s1.status), ms_per_step=1e3 * wall / steps,
                attributed_ms_per_step=sum(out["line"].values()), **out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", choices=("dambreak", "tank", "tank_long", "cadam"), default="dambreak")
    ap.add_argument("--steps", type=int, default=5)
    ap.add_argument("--top", type=int, default=25)
    ap.add_argument("--small", action="store_true", help="the suite's smoke run: a coarse dam break")
    ap.add_argument("--results", type=Path, default=None)
    a = ap.parse_args(argv)
    make, develop = scenes(a.small)["dambreak" if a.small else a.scene]
    r = profile(make, develop, a.steps)
    print(f"{a.scene}: {r['particles']} particles, {r['ms_per_step']:.1f} ms a step unprofiled, "
          f"{r['attributed_ms_per_step']:.1f} ms attributed (status {r['status']})")
    for part in ("phase", "line"):
        print(f"== by {part}")
        for k, v in list(r[part].items())[:a.top]:
            print(f"{v:9.2f} ms  {k}")
    name = f"profile_step_{a.scene}" + ("_small" if a.small else "")
    print("wrote", write(name, r, *([a.results] if a.results else [])))
    return r


if __name__ == "__main__":
    main()
