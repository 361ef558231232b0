"""records.frozen: a frozen dataclass whose __init__ writes its fields directly, checked
against dataclasses' own frozen __init__ on the solver's result classes."""
import dataclasses
import math
import pickle

import pytest

from turnout_contact.contact_table import TabulatedRigid
from turnout_contact.records import frozen
from turnout_contact.solution import ContactResult, Solution


def _plain(cls):
    """The same fields as a dataclass with dataclasses' generated frozen __init__."""
    return dataclasses.make_dataclass(cls.__name__, [(f.name, f.type, f) for f in dataclasses.fields(cls)],
                                      frozen=True)


def _contact(**kw):
    args = dict(rail="stock", y_rail_mm=1.5, z_rail_mm=-0.2, y_wheel_mm=3.0, rolling_radius_mm=430.1,
                contact_angle_rad=0.025, normal_force_N=8e4, vertical_force_N=7.9e4, lateral_force_N=2e3,
                penetration_mm=0.1, max_pressure_MPa=1100.0, area_mm2=150.0)
    return ContactResult(**{**args, **kw})


@pytest.mark.parametrize("cls", [ContactResult, TabulatedRigid, Solution])
def test_instances_hold_what_the_dataclass_init_stores(cls):
    plain = _plain(cls)
    values = {f.name: float(i) for i, f in enumerate(dataclasses.fields(cls))}
    required = {f.name: v for f, v in zip(dataclasses.fields(cls), values.values())
                if f.default is dataclasses.MISSING}
    for kw in (values, required):
        ours, theirs = cls(**kw), plain(**kw)
        assert vars(ours) == vars(theirs)
        assert list(vars(ours)) == list(vars(theirs))        # same field order
        assert dataclasses.astuple(ours) == dataclasses.astuple(theirs)
    # positional arguments in field order, as dataclasses' __init__ takes them
    assert vars(cls(*values.values())) == vars(plain(*values.values()))


def test_frozen_equality_hash_replace_and_pickle_as_a_dataclass():
    c = _contact()
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.normal_force_N = 0.0
    assert c == _contact() and hash(c) == hash(_contact())
    assert c != _contact(normal_force_N=1.0)
    assert c.law is None and c.x_offset_mm == 0.0 and c.patch is None     # defaults; a cached property works
    moved = dataclasses.replace(c, y_rail_mm=2.5)
    assert moved.y_rail_mm == 2.5 and moved.area_mm2 == c.area_mm2
    assert pickle.loads(pickle.dumps(c)) == c
    with pytest.raises(TypeError):
        ContactResult("stock", 1.0)                                       # fields still required
    assert math.isnan(TabulatedRigid(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, (), ()).opposite_rolling_radius_mm)


def test_refuses_what_it_does_not_build():
    class WithFactory:
        __annotations__ = {"xs": list}
        xs: list = dataclasses.field(default_factory=list)

    class WithPostInit:
        __annotations__ = {"x": float}

        def __post_init__(self):
            pass

    for cls in (WithFactory, WithPostInit):
        with pytest.raises(TypeError, match="plain fields only"):
            frozen(cls)
