"""jaxsph._xla: importing jaxsph turns XLA's YNN fusions off on the CPU (fresh interpreters)."""
import os
import subprocess
import sys

import pytest

PROBE = ("import os, jaxsph; from jaxsph import _xla; "
         "print(_xla.ynn_disabled(), repr(os.environ.get('XLA_FLAGS', '')), sep='|')")


def _probe(**env):
    base = {k: v for k, v in os.environ.items() if k not in ("XLA_FLAGS", "JAXSPH_XLA_YNN")}
    r = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env={**base, **env}, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    return r.stdout.strip().split('|')


@pytest.mark.parametrize("env, disabled, flags", [
    ({}, "True", "'--xla_cpu_experimental_ynn_fusion_type='"),
    ({"JAXSPH_XLA_YNN": "on"}, "False", "''"),  # the user keeps JAX's default
    ({"XLA_FLAGS": "--xla_cpu_experimental_ynn_fusion_type=dot"}, "False",
     "'--xla_cpu_experimental_ynn_fusion_type=dot'"),  # a user's own setting is left alone
    ({"XLA_FLAGS": "--xla_force_host_platform_device_count=1"}, "True",
     "'--xla_force_host_platform_device_count=1 --xla_cpu_experimental_ynn_fusion_type='"),
])
def test_import_turns_ynn_fusions_off_unless_told_otherwise(env, disabled, flags):
    assert _probe(**env) == [disabled, flags]
