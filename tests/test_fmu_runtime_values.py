"""The FMU runtime's value access (fmu_support/fmi2_runtime.py) in this process, on a small
pythonfmu slave: the calls the C half makes for fmi2Set*/fmi2Get*, with the host's arrays as
memoryviews. A value-reference array is resolved once per slave and kept (hosts pass the same
arrays every step); these tests hold what must not change with that: the FMI setting rules in
every mode, refusals every time, warnings logged once, exceptions as fmi2Error, a reset.
"""
from __future__ import annotations

import importlib.util
import struct
import textwrap

import numpy as np
import pytest

from fmu_util import REPO

RUNTIME = REPO / "fmu_src" / "fmu_support" / "fmi2_runtime.py"

# u, w: Real inputs (w with its own setter, which warns above 10 and raises below 0); y: a plain
# Real output, z: one with its own getter; k: Integer output; p: tunable, fixed: fixed parameter;
# flag: Boolean output; label: String parameter
SLAVE = textwrap.dedent('''
    import warnings
    from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String

    class ValueSlave(Fmi2Slave):
        def __init__(self, **kwargs):
            super().__init__(**kwargs)
            self.u, self.w, self.y, self.k, self.p, self.fixed, self.flag, self.label = (
                0.0, 0.0, 1.5, 3, 2.0, 1.0, False, "a")
            par = Fmi2Causality.parameter
            self.register_variable(Real("u", causality=Fmi2Causality.input))
            self.register_variable(Real("w", causality=Fmi2Causality.input, setter=self._set_w))
            self.register_variable(Real("y", causality=Fmi2Causality.output))
            self.register_variable(Real("z", causality=Fmi2Causality.output, getter=lambda: self.k + 0.25))
            self.register_variable(Integer("k", causality=Fmi2Causality.output, variability=Fmi2Variability.discrete))
            self.register_variable(Real("p", causality=par, variability=Fmi2Variability.tunable))
            self.register_variable(Real("fixed", causality=par, variability=Fmi2Variability.fixed))
            self.register_variable(Boolean("flag", causality=Fmi2Causality.output,
                                           variability=Fmi2Variability.discrete))
            self.register_variable(String("label", causality=par, variability=Fmi2Variability.fixed))

        def _set_w(self, value):
            if value < 0.0:
                raise ValueError(f"w = {value} is negative")
            if value > 10.0:
                warnings.warn("w is large", RuntimeWarning)
            self.w = value

        def do_step(self, current_time, step_size):
            return True
''')
U, W, Y, Z, K, P, FIXED, FLAG, LABEL = range(9)


@pytest.fixture(scope="module")
def runtime(tmp_path_factory):
    """A private copy of the runtime module, loaded as the C half loads it, with the slave above."""
    resources = tmp_path_factory.mktemp("resources")
    (resources / "value_slave.py").write_text(SLAVE)
    (resources / "slavemodule.txt").write_text("value_slave\n")
    spec = importlib.util.spec_from_file_location("_fmu_runtime_values_test", RUNTIME,
                                                  submodule_search_locations=[str(resources)])
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module, str(resources)


@pytest.fixture
def inst(runtime):
    module, resources = runtime
    return module.instantiate("values", resources, 0, 1)


def _vrs(*refs):
    return memoryview(struct.pack(f"{len(refs)}I", *refs))


TYPE = {"R": "Real", "I": "Integer", "B": "Boolean"}


def set_values(inst, kind, refs, values):
    fmt = {"R": "d", "I": "i", "B": "i"}[kind]
    values = memoryview(struct.pack(f"{len(refs)}{fmt}", *values))
    return int(inst.set(f"fmi2Set{TYPE[kind]}", kind, _vrs(*refs), values))


def get_values(inst, kind, refs):
    fmt = {"R": "d", "I": "i", "B": "i"}[kind]
    buf = bytearray(struct.calcsize(f"{len(refs)}{fmt}"))
    status = int(inst.get(f"fmi2Get{TYPE[kind]}", kind, _vrs(*refs), memoryview(buf)))
    return status, list(struct.unpack(f"{len(refs)}{fmt}", buf))


def log(inst):
    """The queued messages as (status, category, text)."""
    records = inst.take_log().split(b"\0")
    return [(int(records[i][:1]), records[i][1:].decode(), records[i + 1].decode())
            for i in range(0, len(records) - 1, 2)]


def to_stepping(inst):
    assert int(inst.setup_experiment(0, 0.0, 0.0, 0, 0.0)) == 0
    assert int(inst.enter_initialization_mode()) == 0
    assert int(inst.exit_initialization_mode()) == 0


def test_arrays_of_plain_and_own_accessors_set_and_get_the_slaves_values(inst):
    assert set_values(inst, "R", [U, W, P], [1.25, 2.5, -3.0]) == 0
    assert (inst.slave.u, inst.slave.w, inst.slave.p) == (1.25, 2.5, -3.0)
    # values of other numeric types are converted as float() and int() do
    inst.slave.y, inst.slave.k, inst.slave.flag = np.float64(0.125), np.int32(7), np.bool_(True)
    assert get_values(inst, "R", [Y, Z, U, Y]) == (0, [0.125, 7.25, 1.25, 0.125])
    assert get_values(inst, "I", [K]) == (0, [7])
    assert get_values(inst, "B", [FLAG]) == (0, [1])
    inst.slave.y = 4          # an int where a Real is read
    assert get_values(inst, "R", [Y]) == (0, [4.0])
    assert get_values(inst, "R", []) == (0, [])
    assert not [m for m in log(inst) if m[0] >= 1]


def test_a_value_that_is_not_a_number_is_an_error_naming_it(inst):
    inst.slave.y = "not a number"
    status, _ = get_values(inst, "R", [U, Y])
    assert status == 3
    [(st, _, text)] = log(inst)
    assert st == 3 and "fmi2GetReal" in text and "not a number" in text


def test_setting_is_all_or_nothing_and_follows_the_mode(inst):
    refs = [U, FIXED]
    assert set_values(inst, "R", refs, [1.0, 5.0]) == 0          # instantiated: both may be set
    to_stepping(inst)
    assert set_values(inst, "R", refs, [2.0, 6.0]) == 3          # the same array, now refused
    [(st, _, text)] = log(inst)
    assert st == 3 and "fixed cannot be set" in text and "fixed parameter" in text
    assert (inst.slave.u, inst.slave.fixed) == (1.0, 5.0)       # nothing set
    assert set_values(inst, "R", [U, P], [2.0, 7.0]) == 0        # an input and a tunable parameter
    assert (inst.slave.u, inst.slave.p) == (2.0, 7.0)
    assert set_values(inst, "R", [U, Y], [3.0, 1.0]) == 3        # an output never
    assert "y cannot be set: it is an output variable" in log(inst)[0][2] and inst.slave.u == 2.0
    assert int(inst.terminate()) == 0
    assert set_values(inst, "R", [U, P], [4.0, 8.0]) == 3
    assert "terminated" in log(inst)[0][2] and inst.slave.u == 2.0


def test_unknown_and_wrongly_typed_references_are_refused_at_every_call(inst):
    for _ in range(2):
        assert get_values(inst, "R", [U, 99])[0] == 3
        assert "unknown value reference 99" in log(inst)[0][2]
        assert set_values(inst, "R", [K], [1.0]) == 3
        assert "value reference 4 (k) is of type Integer, not Real" in log(inst)[0][2]
        assert get_values(inst, "I", [Y])[0] == 3
        assert "(y) is of type Real, not Integer" in log(inst)[0][2]


def test_a_setters_warning_is_logged_once_and_its_exception_is_an_error(inst):
    for v in (20.0, 30.0, 40.0):
        assert set_values(inst, "R", [W], [v]) == 0
    warned = [m for m in log(inst) if m[0] == 1]
    assert len(warned) == 1 and "RuntimeWarning: w is large" in warned[0][2]
    assert inst.slave.w == 40.0
    assert set_values(inst, "R", [U, W], [5.0, -1.0]) == 3
    [(st, _, text)] = log(inst)
    assert st == 3 and text == "fmi2SetReal: ValueError: w = -1.0 is negative"
    assert (inst.slave.u, inst.slave.w) == (5.0, 40.0)    # set in order up to the one that failed


def test_after_a_reset_the_same_arrays_reach_the_new_slave(inst):
    to_stepping(inst)
    inputs, outputs = [U, W, P], [Y, Z, U]
    assert set_values(inst, "R", inputs, [1.0, 2.0, 3.0]) == 0
    inst.slave.y, inst.slave.k = 9.0, 10
    assert get_values(inst, "R", outputs) == (0, [9.0, 10.25, 1.0])
    assert set_values(inst, "R", [W], [20.0]) == 0      # warned once ...
    old = inst.slave
    assert int(inst.reset()) == 0
    assert inst.slave is not old
    assert get_values(inst, "R", outputs) == (0, [1.5, 3.25, 0.0])      # the new slave's start values
    assert set_values(inst, "R", inputs + [FIXED], [4.0, 5.0, 6.0, 7.0]) == 0   # instantiated again
    assert (inst.slave.u, inst.slave.w, inst.slave.p, inst.slave.fixed) == (4.0, 5.0, 6.0, 7.0)
    assert (old.u, old.w, old.p) == (1.0, 20.0, 3.0)
    log(inst)
    assert set_values(inst, "R", [W], [20.0]) == 0      # ... and once again for the new slave
    assert [m[2] for m in log(inst) if m[0] == 1] == ["RuntimeWarning: w is large"]


def test_strings_through_the_same_resolution(inst):
    assert int(inst.set_string(_vrs(LABEL), b"panel file.txt\0")) == 0
    assert inst.get_string(_vrs(LABEL, LABEL)) == b"panel file.txt\0panel file.txt\0"
    assert int(inst.set_string(_vrs(U), b"x\0")) == 3
    assert "is of type Real, not String" in log(inst)[0][2]
