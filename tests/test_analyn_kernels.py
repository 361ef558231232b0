"""The numba kernels of ANALYN give the numpy reference's force laws, region forces and
peak pressures and areas to rounding, on real and synthetic separation fields."""
from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("numba")

from turnout_contact import accel  # noqa: E402
from turnout_contact.contact import AnalynContact, HertzContact, LocalGeometry  # noqa: E402
from turnout_contact.load_sharing import _LAW_APPROACH_MM  # noqa: E402
from turnout_contact.model import ContactModel  # noqa: E402

if not accel.enabled():
    pytest.skip("numba kernels switched off (TURNOUT_CONTACT_NUMBA=0)", allow_module_level=True)

RTOL = 1e-12
A_WHEEL = 1 / (2 * 430.0)
#: the force-law table, tiny approaches and approaches below the wells' bottoms
APPROACHES = np.concatenate((_LAW_APPROACH_MM, [1e-7, 3e-7, -0.5, -1e-9, 1.5, 3.0]))
PATCH_APPROACHES = (1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 0.01, 0.05, 0.2, 1.0, -0.1)


@pytest.fixture
def kernels():
    """Switch the kernels on or off for one call: ``kernels(flag, f, *args)``."""
    def run(flag, f, *args):
        accel._enabled = flag
        try:
            return f(*args)
        finally:
            accel._enabled = True
    return run


def assert_close(fast, ref):
    fast, ref = np.asarray(fast, dtype=float), np.asarray(ref, dtype=float)
    assert fast.shape == ref.shape
    scale = np.maximum(np.abs(ref), 1e-300)
    assert np.all(np.abs(fast - ref) <= RTOL * scale), float(np.max(np.abs(fast - ref) / scale))


def check_contact(kernels, contact: AnalynContact):
    for method, arg in ((contact.force, APPROACHES), (contact.region_forces, APPROACHES),
                        (contact.force, 0.01), (contact.force, APPROACHES[::3])):
        assert_close(kernels(True, method, arg), kernels(False, method, arg))
    for d in PATCH_APPROACHES:
        assert_close(kernels(True, contact.peak_and_area, d), kernels(False, contact.peak_and_area, d))
    N = 0.5 * float(kernels(False, contact.force, 0.05)) + 1.0
    assert kernels(True, contact.approach, N) == pytest.approx(kernels(False, contact.approach, N), rel=1e-12)


def candidates(model: ContactModel):
    for s in np.arange(5.0, 6.61, 0.2):
        for y in np.arange(-4.0, 12.01, 1.0):
            rig = model.geometry.solve(float(s), float(y))
            yield from (c.local for c in rig.candidates + rig.opposite)


@pytest.mark.parametrize("model", [dict(), dict(plain_rail="60e1", wheel="s1002")], ids=["panel", "plain_rail"])
def test_real_separation_fields(kernels, model):
    branches = set()
    for local in candidates(ContactModel(**model)):
        contact = AnalynContact(local)
        check_contact(kernels, contact)
        branches.add((contact._uniform_A, contact._taylor_A, len(contact.wells) > 1))
    assert len(branches) >= 2


def synthetic_geometries():
    t = np.linspace(-20.0, 20.0, 201)
    yield LocalGeometry.elliptic(A_WHEEL, A_WHEEL / 3, 10.0, 101)                  # uniform A
    yield LocalGeometry.elliptic(A_WHEEL, A_WHEEL * 4, 3.0, 61)                    # long lateral strip
    yield LocalGeometry(t, np.minimum((t - 8) ** 2, (t + 8) ** 2 + 0.002) / 800, A_WHEEL)   # two wells
    yield LocalGeometry(t, t**2 / 900, A_WHEEL * (1 + 0.3 * np.sin(t / 7)))       # Taylor A
    yield LocalGeometry(t, t**2 / 900, A_WHEEL * np.exp(0.1 * t))                 # general A
    two = np.minimum((t - 8) ** 2, (t + 8) ** 2 + 0.002) / 800
    yield LocalGeometry(t, two, A_WHEEL * np.exp(0.12 * t))                       # general A, two wells
    yield LocalGeometry(t, 4 * 25 * np.log1p((t / 5) ** 2) / 600, A_WHEEL)        # flattened well
    yield LocalGeometry(t, np.abs(t) ** 3 / 5e3 + 0.5, A_WHEEL)                   # bottom above 0
    yield ripple_at_bottom()


def ripple_at_bottom():
    """A well whose bottom fits a concave quadratic (a ripple below the prominence): no Hertz fallback."""
    t = np.linspace(-2.0, 2.0, 201)
    h = t**2 / 900
    h[[99, 101]] = 1e-5
    geom = LocalGeometry(t, h, A_WHEEL)
    assert not AnalynContact(geom)._has_hertz.any()
    return geom


@pytest.mark.parametrize("geom", list(synthetic_geometries()), ids=lambda g: f"{g.n}")
def test_synthetic_separation_fields(kernels, geom):
    check_contact(kernels, AnalynContact(geom))
    check_contact(kernels, AnalynContact(geom, min_strips=12))


@pytest.mark.parametrize("ratio", [0.2, 1.0, 5.0])
def test_kernels_give_hertz_for_elliptic_cases(ratio):
    A, B = A_WHEEL, A_WHEEL / ratio
    hz = HertzContact(A, B)
    N = 1e5
    an = AnalynContact(LocalGeometry.elliptic(A, B, 1.5 * math.sqrt(hz.approach(N) / B), 101))
    delta = hz.approach(N)
    force, p_max, area = an.peak_and_area(delta)
    assert an.force(delta) == pytest.approx(N, rel=0.01)
    assert force == pytest.approx(N, rel=0.01)
    assert p_max == pytest.approx(hz.max_pressure(N), rel=0.01)
    assert area == pytest.approx(hz.area(N), rel=0.01)
