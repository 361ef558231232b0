"""The numba kernels of ANALYN give the numpy reference's force laws, region forces and
peak pressures and areas to rounding, on real and synthetic separation fields."""
from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("numba")

from turnout_contact import accel  # noqa: E402
from turnout_contact.contact import AnalynContact, HertzContact, LocalGeometry  # noqa: E402
from turnout_contact.load_sharing import _LAW_APPROACH_MM, force23_table  # noqa: E402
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
    # a force law's table in one call (law_force23) is numpy's force23_table of the numpy force
    table = kernels(True, contact.force23_table, _LAW_APPROACH_MM)
    assert_close(table, force23_table(kernels(False, contact.force, _LAW_APPROACH_MM)))
    assert np.all(np.diff(table) >= 0.0)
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
        branches.add((bool(contact._has_hertz.all()), len(contact.wells) > 1))
    assert len(branches) >= 2


def synthetic_geometries():
    t = np.linspace(-20.0, 20.0, 201)
    yield LocalGeometry.elliptic(A_WHEEL, A_WHEEL / 3, 10.0, 101)                  # uniform A
    yield LocalGeometry.elliptic(A_WHEEL, A_WHEEL * 4, 3.0, 61)                    # long lateral strip
    yield LocalGeometry(t, np.minimum((t - 8) ** 2, (t + 8) ** 2 + 0.002) / 800, A_WHEEL)   # two wells
    yield LocalGeometry(t, t**2 / 900, A_WHEEL * (1 + 0.3 * np.sin(t / 7)))       # slowly varying A
    yield LocalGeometry(t, t**2 / 900, A_WHEEL * np.exp(0.1 * t))                 # strongly varying A
    two = np.minimum((t - 8) ** 2, (t + 8) ** 2 + 0.002) / 800
    yield LocalGeometry(t, two, A_WHEEL * np.exp(0.12 * t))                       # varying A, two wells
    yield LocalGeometry(t, 4 * 25 * np.log1p((t / 5) ** 2) / 600, A_WHEEL)        # flattened well
    yield LocalGeometry(t, np.abs(t) ** 3 / 5e3 + 0.5, A_WHEEL)                   # bottom above 0
    yield ripple_at_bottom()
    ridged = t**2 / 900
    ridged[[130, 150, 171]] -= (0.004, 0.006, 0.009)                              # three ridges flooded
    yield LocalGeometry(t, ridged, A_WHEEL * np.exp(0.1 * t))                     # in turn, varying A
    yield LocalGeometry(t, ridged, A_WHEEL * (1 + 0.3 * np.sin(t / 7)))           # ... slowly varying A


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


# ----------------------------------------------------------- set-up kernel
def assert_same_setup(geom: LocalGeometry, **kw):
    """The set-up kernel gives the numpy path's wells, tables and fallbacks exactly, packed as
    ``_kernel_data`` packs the numpy ones."""
    accel._enabled = False
    try:
        ref = AnalynContact(geom, **kw)
        ref_data = ref._kernel_data()
    finally:
        accel._enabled = True
    fast = AnalynContact(geom, **kw)
    assert fast.wells == ref.wells and fast.regions == ref.regions
    assert (fast._single, fast._sizes, fast._offsets) == (ref._single, ref._sizes, ref._offsets)
    for name in ("_A", "_eps_x", "_eps_y", "_F", "_hmin", "_t_min", "_u", "_kappa", "_has_hertz", "_crest",
                 "_merge_depth", "_parent", "_children"):  # the strips' factors too (_kernels.strip_factors)
        assert np.array_equal(getattr(fast, name), getattr(ref, name)), name
    for (hs, cum), (hs_ref, cum_ref) in zip(fast._ramps, ref._ramps, strict=True):
        assert np.array_equal(hs, hs_ref) and np.array_equal(cum, cum_ref)
    for x, y in zip(fast._kdata, ref_data, strict=True):
        if isinstance(y, np.ndarray):
            assert x.dtype == y.dtype and x.shape == y.shape and np.array_equal(x, y)
        else:
            assert x == y
    return fast


def plateau_and_ridge_geometries():
    t = np.linspace(-5.0, 5.0, 101)
    yield "one well", LocalGeometry(t, t**2 / 900, A_WHEEL), 1
    yield "two wells", LocalGeometry(t, np.minimum((t - 2) ** 2, (t + 2) ** 2 + 0.01) / 800, A_WHEEL), 2
    three = np.minimum(np.minimum((t - 3) ** 2, t**2 + 0.003), (t + 3) ** 2 + 0.001) / 100
    yield "three wells", LocalGeometry(t, three, A_WHEEL * np.exp(0.05 * t)), 3
    flat = np.maximum(np.abs(t) - 1.0, 0.0) ** 2 / 100                 # flat bottom: ties in the sort
    yield "plateau bottom", LocalGeometry(t, flat, A_WHEEL), 1
    crest = np.minimum((t - 2) ** 2, (t + 2) ** 2) / 800
    crest[48:53] = crest[50]                                           # a plateau on the crest
    yield "plateau crest", LocalGeometry(t, crest, A_WHEEL * (1 + 0.2 * np.sin(t))), 2
    low = np.minimum((t - 0.3) ** 2, (t + 0.3) ** 2) / 900             # ridge below the prominence
    yield "low ridge", LocalGeometry(t, low, A_WHEEL), 1
    ripple = t**2 / 900
    ripple[[30, 32, 70]] += 5e-5                                       # ripples below the prominence
    yield "ripples", LocalGeometry(t, ripple, A_WHEEL * np.exp(0.2 * t)), 1
    yield "terraces", LocalGeometry(t, np.round(t**2 / 900, 4), A_WHEEL), 1   # many plateaus
    yield "monotone", LocalGeometry(t, np.exp(t / 3), A_WHEEL), 1


@pytest.mark.parametrize("name, geom, n_wells", list(plateau_and_ridge_geometries()),
                         ids=[g[0] for g in plateau_and_ridge_geometries()])
def test_setup_kernel_on_synthetic_fields(kernels, name, geom, n_wells):
    fast = assert_same_setup(geom)
    assert len(fast.wells) == n_wells
    check_contact(kernels, fast)
    assert_same_setup(geom, min_prominence_mm=0.0)
    assert_same_setup(geom, min_prominence_mm=1.0, min_strips=9)


@pytest.mark.parametrize("geom", list(synthetic_geometries()), ids=lambda g: f"{g.n}")
def test_setup_kernel_on_test_fields(geom):
    assert_same_setup(geom)


def test_setup_kernel_on_real_fields():
    modes = set()
    for local in candidates(ContactModel()):
        fast = assert_same_setup(local)
        modes.add((bool(fast._has_hertz.all()), len(fast.wells) > 1))
    assert len(modes) >= 2


def test_stable_argsort():
    from turnout_contact.contact._kernels import stable_argsort
    rng = np.random.default_rng(3)
    for n in (1, 2, 3, 5, 8, 33, 200):
        for _ in range(50):
            for a in (rng.integers(0, 4, n).astype(float), rng.random(n),
                      np.round((np.arange(n) - rng.integers(n)) ** 2 / 7.0)):
                assert np.array_equal(stable_argsort(a), np.argsort(a, kind="stable"))


def test_force_law_contact_matches_public_constructor():
    from turnout_contact.load_sharing import ForceLaw
    cand = ContactModel().geometry.solve(5.6, 2.0).candidates[0]
    for _ in range(2):  # the second law takes the validated-material path
        law = ForceLaw.of(cand, 206000.0, 0.3)
        ref = AnalynContact(cand.local, E=206000.0, nu=0.3)
        assert law.contact.E_star == ref.E_star and law.contact.wells == ref.wells
        assert np.array_equal(law.contact.force(APPROACHES), ref.force(APPROACHES))


def test_force_law_still_validates_the_material():
    from turnout_contact.errors import InputError
    from turnout_contact.load_sharing import ForceLaw
    cand = ContactModel().geometry.solve(5.6, 2.0).candidates[0]
    for E, nu in ((-1.0, 0.3), (206000.0, 0.5), (206000.0, np.nan)):
        for _ in range(2):
            with pytest.raises(InputError):
                ForceLaw.of(cand, E, nu).contact
