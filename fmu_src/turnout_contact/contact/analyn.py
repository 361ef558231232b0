"""ANALYN: a strip method for non-Hertzian wheel-rail normal contact.

After Sichani, Enblom and Berg, "A novel method to model wheel-rail normal
contact in vehicle dynamics simulation", Vehicle System Dynamics 52 (2014)
1752-1764, in the form CONTACT (Vollebregt & Co) implements it
(``snorm_analyn_method``): the contact is cut into lateral strips (CONTACT's grid
rows); each strip has its own curvatures and local penetration, corrected by
Hertz-based factors so that an elliptic case gives the Hertz ellipse exactly, and
carries a semi-elliptical pressure along the rolling direction.

Per strip t of a region (a well of h, see below) at approach ``delta`` (lengths mm):

1. Local curvatures: ``A(t)`` longitudinal (the geometry's), ``B(t)`` lateral, the second
   difference of h over ``LATERAL_CURVATURE_STEP_MM`` (see there), both floored at
   ``MIN_CURVATURE`` (CONTACT's ``hz_min_curv``: a concave strip counts as nearly flat).
2. Shape factors from Hertz with A(t), B(t) at the total penetration ``d = delta - h_min``:
   ``a^2 = eps_x d / A``, ``b^2 = eps_y d / B`` (``hertz.hertz_shape_factors`` of the local
   ratio A(t)/B(t); CONTACT's ``alpha1 = 1/eps_x``, ``beta1 = 1/eps_y``). They depend on the
   ratio alone, so they are set up once per strip.
3. Local penetration ``d_loc(t) = d - g(t)/eps_y(t)``, ``g = h - h_min``: the strip is in
   contact where it is positive; half-length ``a(t) = sqrt(eps_x d_loc / A)``, peak pressure
   the Hertz ``p0`` at d_loc with A(t), B(t): ``p0(t) = F(t) E* A(t) a(t)`` (F = p0/(E* A a) of
   the Hertz solution); strip force ``pi/2 p0 a dt = pi/2 E* F eps_x d_loc dt``.
   For ``h = B t^2`` this is the Hertz ellipse and pressure exactly.

The force is thus ``pi/2 E* sum_t q(t) (d - u(t))_+ dt`` with ``q = F eps_x`` and
``u = g/eps_y`` fixed per strip: with u sorted, a prefix sum gives it in O(log n).

Regions. ANALYN treats each connected region of interpenetration as one contact:
separate regions are separate contacts whose forces add. The strips are split into
wells at the ridges (local maxima) of h; a ridge lower than ``min_prominence_mm`` above
the shallower well's bottom is a ripple, not a ridge. Neighbouring wells become one
region when the approach floods the crest between them, as it does when the ridge between
two wells vanishes (a ridge of 1e-4 mm under an approach of 0.06 mm, present in one section
and not in the next). Evaluated as one region at once, the force would step at the flood
point (the region's g is measured from its deeper bottom: the shallower well's strips lose
penetration); evaluated as two wells however deeply flooded, the result would
jump where a ridge appears or vanishes under the approach (the split cuts one contact in
two). So the merge is gradual: at the flood point the wells are separate, once the approach
floods the crest by ``MERGE_FLOOD_RATIO`` times the ridge's prominence (its height above
the shallower bottom) they are one region, and between the two the forces (and peak
pressure and area) are blended linearly from the wells' to the region's. The force law
is continuous in the approach and in the geometry: a ridge that vanishes under the
approach has flooded deeper than the ratio and changes nothing. Where the region carries
much less than its wells did (two similar lobes) the blend can let the force dip by about
1 % over the blend; ``load_sharing.ForceLaw`` tabulates its running maximum. The regions
every approach can form (the wells, and their unions as the crests flood, lowest first)
are set up once, as a binary tree.

Hertz fallback. Where a region's Hertz patch (A and B from a quadratic fit of h around
its minimum) spans fewer than ``min_strips`` strips the strip sums are too coarse; that
region then uses that Hertz contact. Between ``min_strips`` and ``2 min_strips`` strips
the force is blended linearly (in the strip count) from Hertz to ANALYN, so the force law
is continuous and monotone; ``patch`` draws the Hertz ellipse below ``min_strips`` strips.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from .. import accel
from ..errors import InputError, NoContactError
from ..validation import check_positive, check_real, check_real_array
from .hertz import ELLIPSE_STRIPS, HertzContact, combined_modulus, hertz_shape_factors, shape_factor_table
from .local import LocalGeometry
from .patch import ContactPatch, index_runs

#: default minimum number of strips in contact for the strip sums to be trusted
MIN_STRIPS = 5
#: default height (mm) a ridge of h must rise above the shallower well to split wells
MIN_PROMINENCE_MM = 1e-4
#: two wells are one region once the approach floods the crest between them by this many times
#: the ridge's prominence (a ridge that low under the approach is an undulation of one contact);
#: from the flood point to there their forces blend into the region's
MERGE_FLOOD_RATIO = 4.0
#: strips used to draw a Hertz-fallback region in a patch (the numba kernels import it)
_FALLBACK_STRIPS = ELLIPSE_STRIPS
_TINY = 1e-300
#: lateral step (mm) of the second difference of h that gives a strip's lateral curvature B(t).
#: CONTACT takes B(y) as the second difference of the gap between neighbouring rows of its
#: grid, so over its element size DY, with no further smoothing; its published ANALYN
#: example (examples/mbench_a22_kpec.inp, Manchester case A-2.2) uses DY = 0.2 mm. The scale
#: matters: the gap's curvature is concentrated at a profile's slope break (LMA tread
#: 1:40/1:15), and over 0.1 mm the peak pressure there is 40 % higher than over 0.2 mm. With
#: 0.2 mm our ANALYN gives CONTACT's on that example within 5 % (peak pressure, approach, area;
#: tests/test_manchester_a22.py). Our strips (0.1 mm) are finer than that grid, so the
#: difference spans the nearest whole number of strips (at least one).
LATERAL_CURVATURE_STEP_MM = 0.2
#: smallest curvature (1/mm) of a strip, A and B (CONTACT's ``hz_min_curv``)
MIN_CURVATURE = 1e-4


def strip_factors(h: np.ndarray, A: np.ndarray, dt: float):
    """``(A, eps_x, eps_y, F)`` per strip of the separation h with longitudinal curvatures A on
    strips of width dt: A floored, and the Hertz shape factors of the local curvature ratio
    A(t)/B(t), B(t) the second difference of h over ``LATERAL_CURVATURE_STEP_MM`` (centred,
    shifted inward at the ends as CONTACT's), both floored at ``MIN_CURVATURE``."""
    n = h.size
    s = curvature_step(n, dt)
    B = np.empty(n)  # (slices: fancy indexing costs more than the arithmetic on these small arrays)
    np.subtract(h[2 * s:], 2.0 * h[s:n - s], out=B[s:n - s])
    B[s:n - s] += h[:n - 2 * s]
    B[:s], B[n - s:] = B[s], B[n - s - 1]
    B *= lateral_curvature_scale(s, dt)
    A = floored_curvature(A)
    eps_x, eps_y, F = hertz_shape_factors(log_curvature_ratio(A, B))
    return A, eps_x, eps_y, F


# The per-strip rules of strip_factors, for arrays (above) and for one strip's floats (its numba
# twin, contact/_kernels.py, compiles these same functions).
def lateral_curvature_scale(s: int, dt: float) -> float:
    """What turns the second difference of h over ``s`` strips of width ``dt`` into the lateral
    curvature B (1/mm)."""
    return 0.5 / (s * dt) ** 2


def floored_curvature(c):
    """A curvature floored at ``MIN_CURVATURE`` (CONTACT's ``hz_min_curv``)."""
    return np.maximum(c, MIN_CURVATURE)


def log_curvature_ratio(A_floored, B):
    """The Hertz shape factors' argument log(A/B), the lateral curvature B floored as A is."""
    return np.log(A_floored / np.maximum(B, MIN_CURVATURE))


def curvature_step(n: int, dt: float) -> int:
    """Strips spanned by the second difference that gives a strip's lateral curvature (of n
    strips of width dt): ``LATERAL_CURVATURE_STEP_MM`` in whole strips, at least one, at most
    what the strips allow. (Also the numba ``strip_factors``'s.)"""
    return min(max(1, round(LATERAL_CURVATURE_STEP_MM / dt)), (n - 1) // 2)


class AnalynContact:
    """ANALYN normal contact on a :class:`LocalGeometry`, units mm, N, MPa.

    geom : the undeformed separation around the contact
    E, nu : Young's modulus (MPa) and Poisson's ratio of both bodies
    min_strips : below this many strips in contact a region falls back to Hertz
    min_prominence_mm : smallest ridge of h that separates two wells (lower ones are ripples)

    ``wells`` are the wells of h, ``regions`` the interpenetration regions they can form,
    ``(lo, hi_exclusive, i_min)`` strip ranges: the wells first, then their unions, the last
    one all of them (see ``_regions``).
    """

    def __init__(self, geom: LocalGeometry, E: float = 206000.0, nu: float = 0.3,
                 min_strips: int = MIN_STRIPS, min_prominence_mm: float = MIN_PROMINENCE_MM):
        if not isinstance(geom, LocalGeometry):
            raise InputError("geom", type(geom).__name__, "expected a LocalGeometry")
        E_star = combined_modulus(E, nu)
        min_strips = int(check_positive("min_strips", min_strips))
        prominence = check_real("min_prominence_mm", min_prominence_mm, lo=0.0)
        self._setup(geom, float(E), float(nu), E_star, min_strips, prominence)

    def _setup(self, geom: LocalGeometry, E: float, nu: float, E_star: float, min_strips: int,
               prominence: float) -> None:
        self.geom = geom
        self.E, self.nu, self.E_star = E, nu, E_star
        self.min_strips = min_strips
        h, t = geom.h, geom.t
        self._h = h
        self._dt = dt = float((t[-1] - t[0]) / (t.size - 1))  # geom.dt
        if accel.enabled():
            self._setup_kernel(geom, prominence)
            return
        self._A, self._eps_x, self._eps_y, self._F = strip_factors(h, geom.A, dt)
        self._kdata = None  # the numba kernels' view of the tables, built on their first use
        self.wells = _find_wells(h, prominence)  # ((lo, hi_exclusive, i_min), ...)
        self.regions, self._crest, self._merge_depth, self._parent, self._children = _regions(
            h, self.wells, MERGE_FLOOD_RATIO)
        self._single = len(self.regions) == 1
        self._sizes = [hi - lo for lo, hi, _ in self.regions]
        # the regions' strips one after the other (regions overlap: a union holds its wells' strips)
        self._offsets = np.cumsum([0] + self._sizes[:-1]).tolist()
        strips = None if self._single else np.concatenate([np.arange(lo, hi) for lo, hi, _ in self.regions])
        i_min = [im for _, _, im in self.regions]
        self._hmin = h[i_min]
        self._t_min = t[i_min]
        # u = g / eps_y, g = h - h_min of the region: the strip is in contact where d > u
        h_rel = (h if strips is None else h[strips]) - self._per_strip(self._hmin)
        self._u = h_rel / (self._eps_y if strips is None else self._eps_y[strips])
        q = self._eps_x * self._F
        self._ramps = [_ramp_table(self._u[o:o + m], q[lo:hi], dt)
                       for o, m, (lo, hi, _) in zip(self._offsets, self._sizes, self.regions)]
        self._hertz = [self._fallback(im, geom.lateral_curvature_at_min(im)) for im in i_min]
        self._kappa = np.array([np.inf if hz is None else hz.approach_coefficient for hz in self._hertz])
        self._has_hertz = np.isfinite(self._kappa)

    def _setup_kernel(self, geom: LocalGeometry, prominence: float) -> None:
        """The set-up of the numpy path (``strip_factors`` included) by ``_kernels.setup_field``,
        straight into the packed layout of ``_kernel_data``; the numpy path's per-region tables are
        views of it (``patch`` uses them)."""
        K = _kernels_module()
        t = geom.t
        table_L, table = shape_factor_table()
        (self._A, self._eps_x, self._eps_y, self._F, wells, wi, i_min, wf, hs, cum, u, B) = K.setup_field(
            self._h, geom.A, t, self._dt, curvature_step(t.size, self._dt), table_L, table,
            prominence, MERGE_FLOOD_RATIO)
        self._crest, self._merge_depth = wf[:, K.CREST], wf[:, K.MERGE_DEPTH]
        self._parent, self._children = wi[:, K.PARENT], wi[:, K.LEFT:K.RIGHT + 1]
        if wi.shape[0] == 1:  # the usual single well: its tables are the whole arrays
            im = int(i_min[0])
            self.wells = self.regions = ((0, t.size, im),)
            self._single = True
            self._sizes = [t.size]
            self._offsets = [0]
            self._ramps = [(hs, cum)]
            self._hertz = [self._fallback(im, float(B[0]))]
        else:
            bounds = wi.tolist()
            i_min_list = i_min.tolist()
            self.wells = tuple((lo, hi, im) for lo, hi, im in wells.tolist())
            self.regions = tuple((row[K.LO], row[K.HI], im) for row, im in zip(bounds, i_min_list))
            self._single = False
            self._sizes = [row[K.HI] - row[K.LO] for row in bounds]
            self._offsets = [row[K.OFF] for row in bounds]
            self._ramps = [(hs[o:o + m], cum[:, o + w:o + m + w + 1])
                           for w, (o, m) in enumerate(zip(self._offsets, self._sizes))]
            self._hertz = [self._fallback(im, b) for im, b in zip(i_min_list, B.tolist())]
        self._hmin = wf[:, K.HMIN]
        self._t_min = t[i_min]
        self._u = u
        for w, hz in enumerate(self._hertz):
            if hz is None:
                wf[w, K.KAPPA] = np.inf
            else:
                wf[w, K.KAPPA], wf[w, K.HAS_HERTZ] = hz.approach_coefficient, 1.0
                wf[w, K.ALPHA], wf[w, K.M1], wf[w, K.MAJOR_X] = hz.semi_axis_coefficient, hz.m1, hz.major_along_x
        self._kappa = wf[:, K.KAPPA]
        self._has_hertz = np.isfinite(self._kappa)
        self._kdata = (wi, wf, hs, cum, u, self._eps_x, self._F, self._A, self._dt, self.min_strips, self.E_star)

    def _per_strip(self, values: np.ndarray) -> np.ndarray:
        """Per-region values (along the last axis) repeated over each region's strips; one region:
        as they are, to broadcast (the same values, without the copy)."""
        return values if self._single else np.repeat(values, self._sizes, axis=-1)

    def _fallback(self, im: int, B: float) -> HertzContact | None:
        """The Hertz contact of the region with its minimum at strip im, from the local curvatures
        there (B: ``geom.lateral_curvature_at_min(im)``); None where h is not convex there or the
        curvatures are too extreme for Hertz."""
        if not B > 0.0:
            return None
        try:
            return HertzContact.prevalidated(float(self._A[im]), B, self.E, self.nu, self.E_star)
        except InputError:
            return None

    # ------------------------------------------------------------ the model
    def _state(self, delta: np.ndarray, full: bool = False):
        """Per-region quantities for approaches ``delta`` (1-D): each region's share of the force,
        its force times its weight (nd, n_regions), or with ``full`` a dict of what :meth:`patch`
        needs (``force`` there is each region's own force, ``weight`` its weight)."""
        if not full and accel.enabled():
            return _kernels_module().well_forces(np.ascontiguousarray(delta), *self._kernel_data())
        d = delta[:, None] - self._hmin                      # (nd, nw) penetration depth
        pos = d > 0.0
        dc = np.where(pos, d, 0.0)                           # (entries without penetration are masked out)
        R, S = self._ramp_sums(dc)
        force = (0.5 * math.pi * self.E_star) * R
        # Hertz where the patch spans too few strips, blended into ANALYN between min_strips and
        # 2 min_strips so that the force law stays continuous. The patch's width in strips, from the
        # area S = sum (d - u)_+ dt: 1.5 S / d for an ellipse (exact for u = B t^2 / eps_y),
        # continuous in d (a count of the strips in contact would step)
        strips = S * 1.5 / (np.maximum(dc, _TINY) * self._dt)
        # (clipped by ufuncs: ndarray.clip costs more than the arithmetic on these small arrays)
        w_hertz = np.minimum(np.maximum(2.0 - strips / self.min_strips, 0.0), 1.0) * self._has_hertz
        if w_hertz.any():
            force = force + w_hertz * ((dc / self._kappa) ** 1.5 - force)
        force = np.where(pos, force, 0.0)
        if self._single:
            weight = merged = np.ones_like(force)
        else:
            weight, merged = self._weights(delta)
            pos &= weight > 0.0
        if not full:
            return force if self._single else force * weight
        return dict(force=force, weight=weight, merged=merged, pos=pos, d=dc,
                    w_hertz=w_hertz, use_hertz=pos & (strips < self.min_strips) & self._has_hertz)

    def _weights(self, delta: np.ndarray):
        """``(weight, merged)`` of each region at approaches ``delta`` (1-D), (nd, n_regions):
        ``merged`` how far a union has merged (0 up to its crest, 1 from ``MERGE_FLOOD_RATIO``
        prominences above it; a well: 1), and the weight of its force ``merged`` times
        ``1 - merged`` of each union above it. The weights of the wells a union is made of go
        to it as it merges: at every approach the strips' weights add up to 1."""
        x = (delta[:, None] - self._crest) / np.maximum(self._merge_depth, _TINY)
        merged = np.where(self._children[:, 0] < 0, 1.0, np.minimum(np.maximum(x, 0.0), 1.0))
        above = np.empty_like(merged)  # product of 1 - merged over the unions above
        for r in range(len(self.regions) - 1, -1, -1):  # a union comes after its two regions
            up = self._parent[r]
            above[:, r] = 1.0 if up < 0 else above[:, up] * (1.0 - merged[:, up])
        return merged * above, merged

    def _ramp_sums(self, d: np.ndarray) -> np.ndarray:
        """``sum_t v(t) (d - u(t))_+ dt`` over each region for penetrations ``d`` (nd, nw), for the
        strip weights ``v = q`` and ``v = 1``: shape (2, nd, nw).

        With u sorted in the region, the strips in contact are the first k, so each sum is
        ``d V[k] - UV[k]`` from prefix sums: O(log n) per level instead of a pass over the strips.
        """
        parts = []
        for w, (us, cum) in enumerate(self._ramps):
            dw = d[:, w]
            c = cum.take(us.searchsorted(dw), axis=1)
            parts.append(dw * c[0::2] - c[1::2])
        return parts[0][..., None] if self._single else np.stack(parts, axis=-1)

    def force(self, delta):
        """Normal force (N) for normal approach ``delta`` (mm); vectorised over any array shape.

        Approaches at or below the bottom of every well give 0.
        """
        arr = check_real_array("delta", delta)
        total = self._state(arr.reshape(-1)).sum(axis=1)
        return float(total[0]) if arr.ndim == 0 else total.reshape(arr.shape)

    def force23_table(self, delta: np.ndarray) -> np.ndarray:
        """``load_sharing.force23_table(self.force(delta))`` at increasing approaches ``delta``
        (1-D float64, mm): the table column of a ``load_sharing.ForceLaw``, in one compiled call
        (``_kernels.law_force23``) when the kernels are enabled."""
        if accel.enabled():
            return _kernels_module().law_force23(delta, *self._kernel_data())
        return _load_sharing_module().force23_table(self.force(delta))

    def region_forces(self, delta) -> np.ndarray:
        """Each region's share of the force (N), shape ``(len(delta), len(regions))``: its own
        force times its weight (the wells' weights pass to their union as the approach floods
        the crest between them, see the module's Regions); the shares add up to :meth:`force`."""
        arr = np.atleast_1d(check_real_array("delta", delta)).reshape(-1)
        return self._state(arr)

    def approach(self, N) -> float:
        """Normal approach (mm) that gives normal force N (N); relative force tolerance 1e-9.

        Bracketed root find (Brent) on the force law (monotone but for the small dip a merge
        blend can make).
        """
        N = check_real("N", N, lo=0.0)
        if N == 0.0:
            return 0.0
        f = lambda d: float(self._state(np.array([d])).sum()) - N
        main = int(np.argmin(self._hmin))
        hz = self._hertz[main]
        hi = hz.approach(N) if hz is not None else 0.01
        hi = max(hi, 1e-6)
        lo = 0.0
        for _ in range(200):
            if f(hi) >= 0.0:
                break
            lo, hi = hi, 2.0 * hi
        else:
            raise NoContactError(f"no approach found for a normal force of {N:g} N")
        return brentq(f, lo, hi, xtol=1e-16, rtol=1e-14, maxiter=200)

    # ---------------------------------------------------------------- patch
    def patch(self, delta) -> ContactPatch:
        """The contact patch at normal approach ``delta`` (mm): strips, edges, pressure.

        Regions below ``min_strips`` strips are drawn as their Hertz ellipse; in the
        blend zone (up to ``2 min_strips``) the strips are ANALYN's while
        ``normal_force_N`` is the blended force of :meth:`force`. Wells merging into one
        region are drawn as the region once it has half merged, as the wells before;
        ``normal_force_N`` is the blended force. :meth:`peak_and_area` blends peak pressure
        and area in both zones.
        """
        delta = check_real("delta", delta)
        st, contacts = self._contact_strips(delta)
        drawn = self._drawn(st["merged"])
        contacts = [cw for cw in contacts if cw[0] in drawn]
        ts, aa, pp, ww, regions, methods = [], [], [], [], [], []
        # interpenetration reaching the end of the samples: the patch is cut off there
        edge = bool(delta > self._h[0] or delta > self._h[-1])
        for w, t, a, p0, width, idx, hertz_edges in contacts:
            ts.append(t); aa.append(a); pp.append(p0); ww.append(np.full(a.size, width))
            if idx is None:
                regions.append(hertz_edges)
                methods.append("hertz")
                continue
            for i0, i1 in index_runs(idx):
                t_lo, t_hi, cut = self._edges(i0, i1, w, float(st["d"][w]))
                edge |= cut
                regions.append((t_lo, t_hi))
                methods.append("analyn")
        cat = lambda parts: np.concatenate(parts) if parts else np.zeros(0)
        return ContactPatch(approach_mm=delta, normal_force_N=float((st["force"] * st["weight"]).sum()),
                            t_mm=cat(ts), half_length_mm=cat(aa), p0_MPa=cat(pp), strip_width_mm=cat(ww),
                            regions=tuple(regions), methods=tuple(methods), touches_domain_edge=edge)

    def peak_and_area(self, delta) -> tuple[float, float, float]:
        """``(normal_force_N, max_pressure_MPa, area_mm2)`` of :meth:`patch` at approach ``delta``
        (mm), without building the patch (its edges, its sorted strips): what a sweep row needs.

        In the blend zones the peak pressure and area are blended as the force is: a region's
        Hertz ellipse and its strips by the weight of the Hertz force (between ``min_strips``
        and ``2 min_strips`` strips), merging wells and their region by their weights; so they
        are continuous where the patch drawn switches from the ellipse to the strips or from
        the wells to the region.
        """
        delta = check_real("delta", delta)
        if accel.enabled():
            return _kernels_module().peak_and_area(delta, *self._kernel_data())
        st, contacts = self._contact_strips(delta)
        n = len(self.regions)
        peak, areas = [0.0] * n, [0.0] * n
        for w, _, a, p0, width, idx, _ in contacts:
            p, area = (float(p0.max()) if p0.size else 0.0), float(np.sum(2.0 * a * width))
            w_hertz = float(st["w_hertz"][w])
            if idx is not None and w_hertz > 0.0:  # Hertz blend zone: blended as the force is
                _, a_h, p0_h, width_h, _ = self._hertz_strips(w, float(st["force"][w]))
                p = w_hertz * float(p0_h.max()) + (1.0 - w_hertz) * p
                area = w_hertz * float(np.sum(2.0 * a_h * width_h)) + (1.0 - w_hertz) * area
            peak[w], areas[w] = p, area
        if self._single:
            return float(st["force"].sum()), peak[0], areas[0]
        weight, merged = st["weight"], st["merged"]
        area = 0.0
        for r in range(n):
            area += areas[r] * float(weight[r])
            left, right = self._children[r]
            if left >= 0:  # a union's peak: blended from its two regions' (their larger) to its own
                m = float(merged[r])
                peak[r] = m * peak[r] + (1.0 - m) * max(peak[left], peak[right])
        return float((st["force"] * weight).sum()), peak[-1], area

    def _drawn(self, merged: np.ndarray) -> set:
        """The regions :meth:`patch` draws: from the union of all down, a union that has merged
        at least halfway (``merged``: of :meth:`_weights` at one approach), else its two regions."""
        out, todo = set(), [len(self.regions) - 1]
        while todo:
            r = todo.pop()
            left, right = self._children[r]
            if left < 0 or merged[r] >= 0.5:
                out.add(r)
            else:
                todo += [int(left), int(right)]
        return out

    def _kernel_data(self) -> tuple:
        """The arguments of the ``_kernels`` functions that follow the approach: the regions'
        tables concatenated, their bounds and scalars, the strips' factors (see there)."""
        if self._kdata is None:
            K = _kernels_module()
            wf = np.zeros((len(self.regions), K.N_COLUMNS))
            wf[:, K.HMIN], wf[:, K.KAPPA] = self._hmin, self._kappa
            wf[:, K.HAS_HERTZ] = self._has_hertz
            wf[:, K.CREST], wf[:, K.MERGE_DEPTH] = self._crest, self._merge_depth
            for w, hz in enumerate(self._hertz):
                if hz is not None:
                    wf[w, K.ALPHA], wf[w, K.M1], wf[w, K.MAJOR_X] = hz.semi_axis_coefficient, hz.m1, hz.major_along_x
            wi = np.array([(lo, hi, off, up, left, right) for (lo, hi, _), off, up, (left, right) in
                           zip(self.regions, self._offsets, self._parent, self._children)], dtype=np.int64)
            if self._single:
                hs, cum = self._ramps[0]
            else:
                hs = np.concatenate([hs for hs, _ in self._ramps])
                cum = np.concatenate([cum for _, cum in self._ramps], axis=1)
            self._kdata = (wi, wf, hs, cum, self._u, self._eps_x, self._F, self._A, self._dt, self.min_strips,
                           self.E_star)
        return self._kdata

    def _contact_strips(self, delta: float):
        """The state of :meth:`_state` at one approach and the strips of each region in contact,
        ``(region, t, a, p0, width, idx, hertz_edges)``: strip centres, half-lengths, peak pressures
        and their common width; for an ANALYN region its strip indices ``idx`` (hertz_edges None),
        for a Hertz-fallback region its drawn ellipse and lateral edges (idx None)."""
        st = {k: v[0] for k, v in self._state(np.array([delta]), full=True).items()}
        contacts = []
        for w, ((lo, hi, _), off) in enumerate(zip(self.regions, self._offsets)):
            if not st["pos"][w]:
                continue
            if st["use_hertz"][w]:
                t, a, p0, width, edges = self._hertz_strips(w, float(st["force"][w]))
                contacts.append((w, t, a, p0, width, None, edges))
                continue
            d_loc = st["d"][w] - self._u[off:off + hi - lo]     # local penetration
            k = np.flatnonzero(d_loc > 0.0)                    # the region's strips in contact
            a, p0 = self._strip_pressure(k + lo, d_loc[k])
            contacts.append((w, self.geom.t[k + lo], a, p0, self._dt, k + lo, None))
        return st, contacts

    def _strip_pressure(self, idx: np.ndarray, d_loc: np.ndarray):
        """Half-lengths ``a(t)`` and peak pressures ``p0(t)`` of strips ``idx`` with local
        penetrations d_loc: Hertz at d_loc with the strip's curvatures."""
        A = self._A[idx]
        a = np.sqrt(self._eps_x[idx] * d_loc / A)
        return a, self._F[idx] * self.E_star * A * a

    def _edges(self, i0: int, i1: int, w: int, d: float):
        """Lateral edges of the strip run ``[i0, i1)`` of region w (penetration d) by linear
        interpolation of the local penetration."""
        t, dt, n = self.geom.t, self._dt, self.geom.n
        h, hmin, eps_y = self._h, self._hmin[w], self._eps_y
        g = lambda i: d - (h[i] - hmin) / eps_y[i]  # local penetration, extended past the region
        cut = False
        # a neighbour past the region's crest still penetrating belongs to the next region: split midway
        if i0 == 0:
            t_lo, cut = t[0] - 0.5 * dt, True
        elif g(i0 - 1) > 0.0:
            t_lo = t[i0] - 0.5 * dt
        else:
            t_lo = t[i0] - dt * g(i0) / (g(i0) - g(i0 - 1))
        if i1 == n:
            t_hi, cut = t[-1] + 0.5 * dt, True
        elif g(i1) > 0.0:
            t_hi = t[i1 - 1] + 0.5 * dt
        else:
            t_hi = t[i1 - 1] + dt * g(i1 - 1) / (g(i1 - 1) - g(i1))
        return float(t_lo), float(t_hi), cut

    def _hertz_strips(self, w: int, N: float):
        """The Hertz-fallback ellipse of region w at force N, centred on its minimum, drawn on fine
        strips: centres, half-lengths, peak pressures, strip width and the lateral edges."""
        return self._hertz[w].strips(N, float(self._t_min[w]), _FALLBACK_STRIPS)

    def __repr__(self) -> str:
        return (f"AnalynContact({self.geom.n} strips of {self._dt:g} mm, {len(self.wells)} well(s), "
                f"E={self.E:g}, nu={self.nu:g})")


#: the numba forms (``contact._kernels``), imported on first use: they import this module's constants
_kernels_module = accel.lazy_module("._kernels", __package__)
#: ``load_sharing`` (the force-law table's rule), imported on first use: it imports this module
_load_sharing_module = accel.lazy_module("..load_sharing", __package__)


def _ramp_table(u: np.ndarray, q: np.ndarray, dt: float):
    """``(u_sorted, cum)`` of one region: its u ascending and, in that order, the prefix sums
    (with a leading 0) of ``v dt`` and ``u v dt`` for the strip weights ``v = q`` and ``v = 1``,
    as rows ``q, u q, 1, u``: shape (4, n + 1)."""
    order = np.argsort(u, kind="stable")
    us = u[order]
    # built in place, the leading 0 column included in the prefix sums: few small array operations
    cum = np.empty((4, u.size + 1))
    cum[:, 0] = 0.0
    np.multiply(q[order], dt, out=cum[0, 1:])
    cum[2, 1:] = dt
    np.multiply(cum[0::2, 1:], us, out=cum[1::2, 1:])
    np.cumsum(cum, axis=1, out=cum)
    return us, cum


def _find_wells(h: np.ndarray, min_prominence: float):
    """Split the strips at the ridges of h into wells ``(lo, hi_exclusive, i_min)``.

    A ridge is where h stops rising and starts falling (plateaus skipped); ridges
    that rise less than ``min_prominence`` above the shallower neighbouring
    well's minimum are dropped, so numerical ripples do not split a contact.
    """
    n = h.size
    dh = h[1:] - h[:-1]
    i = int(h.argmin())
    # the usual single well: h falls to its (first) minimum and rises after it
    if (dh[:i] <= 0.0).all() and (dh[i:] >= 0.0).all():
        return ((0, n, i),)
    nz = np.flatnonzero(dh)
    rising = dh[nz] > 0.0
    # split right after the last point of each crest (a rise followed by a fall: start of its descent)
    cuts = (nz[1:][rising[:-1] > rising[1:]] + 1).tolist()
    while True:
        bounds = [0] + cuts + [n]
        mins = [float(h[bounds[j]:bounds[j + 1]].min()) for j in range(len(bounds) - 1)]
        weakest, weakest_k = np.inf, -1
        for k, c in enumerate(cuts):
            crest = float(h[c - 1])
            prom = crest - max(mins[k], mins[k + 1])
            if prom < weakest:
                weakest, weakest_k = prom, k
        if weakest_k < 0 or weakest >= min_prominence:
            break
        del cuts[weakest_k]
    bounds = [0] + cuts + [n]
    wells = []
    for j in range(len(bounds) - 1):
        lo, hi = bounds[j], bounds[j + 1]
        wells.append((lo, hi, lo + int(np.argmin(h[lo:hi]))))
    return tuple(wells)


def _regions(h: np.ndarray, wells: tuple, ratio: float):
    """The regions of interpenetration the wells can form, as a binary tree:
    ``(regions, crest, merge_depth, parent, children)``.

    ``regions``: ``(lo, hi_exclusive, i_min)``, the wells first (in their order), then the
    union of two regions for each crest, made as an approach rising from below floods the
    crests, the lowest first (ties: from the left); the last region is all the strips. Per
    region (arrays): the crest whose flooding makes it (a well: -inf), the flood depth over it
    at which it has merged, ``ratio`` times the ridge's prominence (its height above the
    shallower of the two regions' bottoms; a well: 0), its parent (the union it goes into;
    the last region: -1) and its two regions (a well: -1, -1). A crest is the last strip
    before the cut of ``_find_wells``.
    """
    n = len(wells)
    if n == 1:
        return wells, np.full(1, -np.inf), np.zeros(1), np.full(1, -1), np.full((1, 2), -1)
    crests = [float(h[lo - 1]) for lo, _, _ in wells[1:]]
    regions = list(wells)
    crest, depth, parent, children = [-np.inf] * n, [0.0] * n, [-1] * n, [(-1, -1)] * n
    group = list(range(n))  # the region each well is in once the crests so far are flooded
    for k in sorted(range(n - 1), key=crests.__getitem__):
        left, right = group[k], group[k + 1]
        lo, hi = regions[left][0], regions[right][1]
        new = len(regions)
        prominence = crests[k] - max(float(h[regions[left][2]]), float(h[regions[right][2]]))
        regions.append((lo, hi, lo + int(np.argmin(h[lo:hi]))))
        crest.append(crests[k])
        depth.append(ratio * prominence)
        parent[left] = parent[right] = new
        parent.append(-1)
        children.append((left, right))
        group = [new if g in (left, right) else g for g in group]
    return tuple(regions), np.array(crest), np.array(depth), np.array(parent), np.array(children)
