import os
import tempfile

# One persistent compilation cache for the suite and the subprocesses it starts (benchmark smoke
# runs, notebooks): a program compiled once (the same scene at the same size) is not compiled
# again. JAX keys entries on the program, its flags and the jax version.
os.environ.setdefault("JAX_COMPILATION_CACHE_DIR",
                      os.path.join(tempfile.gettempdir(), f"jaxsph-test-jax-cache-{os.getuid()}"))
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "1")

import jaxsph  # noqa: F401,E402  (first: its XLA CPU options must precede JAX's first compile, jaxsph._xla)
import jax  # noqa: E402

# Accuracy tests run in float64 (float32 accuracy is measured in benchmarks/operators.py).
jax.config.update("jax_enable_x64", True)

import pytest


def _memory_maps():
    """(memory maps of this process, the kernel's limit vm.max_map_count), or None off Linux."""
    try:
        with open("/proc/self/maps") as f:
            count = sum(1 for _ in f)
        with open("/proc/sys/vm/max_map_count") as f:
            return count, int(f.read())
    except (OSError, ValueError):
        return None


@pytest.fixture(scope="module", autouse=True)
def _release_compiled_programs():
    """After a test file, drops jax's in-memory compiled programs once this process holds more than
    0.4 x the kernel's memory-map limit. Each loaded XLA CPU executable keeps its memory maps (~12
    for a small program, measured) until jax's caches let it go; one process running the whole
    suite passed 65,000 maps (vm.max_map_count 65,530) in the benchmark smoke tests and crashed
    loading the next program (SIGABRT / SIGSEGV). Within a file programs are shared as before; the
    next file finds them in the persistent cache."""
    yield
    maps = _memory_maps()
    if maps is not None and maps[0] > 0.4 * maps[1]:
        import gc

        jax.clear_caches()
        gc.collect()


@pytest.fixture
def report(request):
    """Record a measured figure that a test reports but does not assert; printed at the end.

    Kept in the test's user_properties, so the figures reach the summary from xdist workers too.
    """
    return lambda line: request.node.user_properties.append(("report", str(line)))


def pytest_terminal_summary(terminalreporter):
    lines = [v for reports in terminalreporter.stats.values() for r in reports
             if getattr(r, "when", None) == "call" for k, v in getattr(r, "user_properties", ()) if k == "report"]
    if lines:
        terminalreporter.section("reported figures (measured, not asserted)")
        for line in lines:
            terminalreporter.write_line(line)


BENCHMARKS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "benchmarks")


def run_benchmark(script, *args):
    """Runs ``benchmarks/<script>`` with ``args`` inside this test process, as ``python script
    args`` would, and returns a ``subprocess.CompletedProcess`` (returncode, stdout, stderr with
    the traceback of a failure).

    In-process, a smoke run skips the interpreter's start and jax's import (~3 s each) and shares
    the programs this worker has already traced. Only for scripts that leave jaxsph as they found
    it: those that swap jaxsph's functions or clear jax's caches (materialize.py and the probes
    built on it, mg_compaction.py), set XLA options or pin cores (xla_flags.py, cores.py) or time
    fresh processes (neighbor_allocation.py) run as subprocesses.
    """
    import contextlib
    import io
    import runpy
    import subprocess
    import sys
    import traceback

    path = os.path.join(BENCHMARKS, script)
    argv = [path, *map(str, args)]
    out, err, code = io.StringIO(), io.StringIO(), 0
    saved_argv, saved_path = sys.argv, list(sys.path)
    sys.argv = argv
    sys.path.insert(0, BENCHMARKS)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                runpy.run_path(path, run_name="__main__")
            except SystemExit as e:  # argparse errors, sys.exit(main()), raise SystemExit("why")
                if isinstance(e.code, str):
                    print(e.code, file=sys.stderr)
                code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
            except Exception:
                traceback.print_exc()
                code = 1
    finally:
        sys.argv, sys.path[:] = saved_argv, saved_path
    return subprocess.CompletedProcess(argv, code, out.getvalue(), err.getvalue())


@pytest.fixture
def bench():
    """``run_benchmark``: a benchmark script run in this process."""
    return run_benchmark
