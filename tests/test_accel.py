"""The optional numba kernels: switched by the environment; the FMU runs its own compiled form
(tests/test_fmu_compiled_kernels.py), without numba."""
from __future__ import annotations

import subprocess
import sys

import pytest

from turnout_contact import accel


def _enabled_in_child(env_value: str | None) -> str:
    import os
    env = dict(os.environ)
    env.pop("TURNOUT_CONTACT_NUMBA", None)
    if env_value is not None:
        env["TURNOUT_CONTACT_NUMBA"] = env_value
    code = "from turnout_contact import accel; print(accel.enabled())"
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          check=True).stdout.strip()


def test_environment_variable_switches_the_kernels_off():
    assert _enabled_in_child("0") == "False"
    assert _enabled_in_child("off") == "False"
    expected = str(accel._have_numba())
    assert _enabled_in_child(None) == expected
    assert _enabled_in_child("1") == expected


def test_disabled_kernels_are_plain_functions(monkeypatch):
    monkeypatch.setattr(accel, "_enabled", False)

    def f(x):
        return 2 * x

    assert accel.kernel(f) is f
    assert not accel.enabled()
