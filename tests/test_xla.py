"""jaxsph._xla: importing jaxsph sets XLA's CPU options (fresh interpreters)."""
import os
import subprocess
import sys

import pytest

PROBE = ("import os, jaxsph; from jaxsph import _xla; "
         "print(_xla.ynn_disabled(), _xla.fusion_emitters_disabled(), repr(os.environ.get('XLA_FLAGS', '')), sep='|')")
YNN = "--xla_cpu_experimental_ynn_fusion_type="
EMIT = "--xla_cpu_use_fusion_emitters=false"


def _probe(**env):
    base = {k: v for k, v in os.environ.items() if k not in ("XLA_FLAGS", "JAXSPH_XLA_YNN", "JAXSPH_XLA_FUSION_EMITTERS")}
    r = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env={**base, **env}, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    return r.stdout.strip().split('|')


@pytest.mark.parametrize("env, ynn_off, emitters_off, flags", [
    ({}, "True", "True", f"'{YNN} {EMIT}'"),
    ({"JAXSPH_XLA_YNN": "on"}, "False", "True", f"'{EMIT}'"),  # the user keeps JAX's default
    ({"JAXSPH_XLA_YNN": "on", "JAXSPH_XLA_FUSION_EMITTERS": "on"}, "False", "False", "''"),
    ({"XLA_FLAGS": "--xla_cpu_experimental_ynn_fusion_type=dot"}, "False", "True",
     f"'--xla_cpu_experimental_ynn_fusion_type=dot {EMIT}'"),  # a user's own setting is left alone
    ({"XLA_FLAGS": "--xla_force_host_platform_device_count=1"}, "True", "True",
     f"'--xla_force_host_platform_device_count=1 {YNN} {EMIT}'"),
    ({"JAXSPH_XLA_FUSION_EMITTERS": "off", "XLA_FLAGS": "--xla_cpu_use_fusion_emitters=true"}, "True", "False",
     f"'--xla_cpu_use_fusion_emitters=true {YNN}'"),
])
def test_import_sets_the_cpu_options_unless_told_otherwise(env, ynn_off, emitters_off, flags):
    assert _probe(**env) == [ynn_off, emitters_off, flags]


def test_a_switch_that_is_neither_on_nor_off_is_refused():
    base = {k: v for k, v in os.environ.items() if k != "XLA_FLAGS"}
    r = subprocess.run([sys.executable, "-c", "import jaxsph"], capture_output=True, text=True,
                       env={**base, "JAXSPH_XLA_YNN": "maybe"}, timeout=300)
    assert r.returncode != 0 and "JAXSPH_XLA_YNN must be on or off" in r.stderr and "'maybe'" in r.stderr
