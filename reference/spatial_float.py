"""Distances between the cores of spatial primitives in float64, and the margins that
make the float answers sound.

The geometry is the one of docs/spatial.md ("Which sets meet"): every primitive is a
*core* (a point, a segment or a box) grown by a radius, and two primitives meet iff
the distance between their cores is at most the sum of their radii; touching meets.
Every predicate here is vectorised over K pairs at once (``float_*``) and answers
with two masks, *surely meets* and *surely apart*; a pair in neither is left for the
exact path, whose predicates, one pair at a time over arb balls or Fractions, are
the twins of these in ``reference/spatial_geometry.py``.  How the answers are made
sound is explained in :func:`margins`.

The pair kinds, with r the sum of the two radii:

* point–point, point–segment, point–box: the squared distance against r²;
* segment–segment: the least distance of the four ends to the other segment
  (*bmin*), and the interior critical point only where it can be lower (see
  ``spatial_geometry.exact_segment_segment``); robust for parallel segments;
* segment–box: 0 when the segment meets the box (separating axis test with the
  box's faces and the segment's direction crossed with the box's edges; a witness
  point otherwise), else the least of the ends' distances to the box and the
  segment's distances to the twelve edges;
* box–box (r = 0): the separating axis theorem with 15 axes (a zero cross product
  never separates); meeting is shown by a witness point inside both.

The kinds' codes and a box's corners and edges, here, serve both sides.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

POINT, SEGMENT, BOX = 0, 1, 2
KIND_NAMES = ("point", "segment", "box")

COND = 1e-6  # segments with sin²(angle) below this are "nearly parallel" in float
AXIS_MIN = 1e-4  # a float cross axis shorter than this is not used to claim separation

# the 8 corners of a box and its 12 edges, as sign patterns
CORNERS = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))  # (8, 3)
_EDGE_START: list[list[float]] = []
_EDGE_AXIS: list[int] = []
for _k in range(3):
    for _s1, _s2 in itertools.product((-1.0, 1.0), repeat=2):
        _v = [0.0, 0.0, 0.0]
        _o = [i for i in range(3) if i != _k]
        _v[_k], _v[_o[0]], _v[_o[1]] = -1.0, _s1, _s2
        _EDGE_START.append(_v)
        _EDGE_AXIS.append(_k)
EDGE_START = np.array(_EDGE_START)  # (12, 3): times the half sizes, the edge's start
EDGE_DIR = 2.0 * np.eye(3)[_EDGE_AXIS]  # (12, 3): times the half sizes, its direction
EDGE_AXIS = tuple(_EDGE_AXIS)  # (12,): the axis each edge runs along


U = 2.0 ** -53  # float64's unit roundoff
MAX_SCALE = 2.0 ** 200  # beyond this scale the float pass is off (squares could overflow)
MAX_ROTATION_ERROR = 2.0 ** -20  # and beyond this error on a float rotation
PAD = 1e-9  # the relative padding kept on top of the proven bound


def margins(scale: float, joint_size: float, rot_err: float = 0.0,
            pos_err: float = 0.0) -> tuple[float, float, float]:
    """The float pass's margins ``(m1, m2, m2p)``: on lengths, on squared lengths for a
    pair with a segment (segment–segment, segment–box), and on squared lengths for a
    pair with a point (point–point, point–segment, point–box, and the grasp); or all
    three infinite: the float pass is off (docs/spatial.md, "Deciding exactly", step 1).

    The arguments: ``scale`` S bounds every coordinate the geometry meets (every core
    point of the arm, reached through all its translations, every obstacle point, every
    half size and radius; for the grasp the object and the tolerance too);
    ``joint_size`` V is the sum of the joints' largest |values| plus the number of
    kinematic steps; ``rot_err`` E_R bounds ‖R̃ − R‖_F for every float rotation of a
    link or a primitive (R̃ float, R exact) and ``pos_err`` E_T bounds |p̃ − p| for
    every float origin.  The caller proves E_R and E_T
    (``reference.spatial_bounds.error_bounds``: decimal→float64 rounding, the
    accurate constants of ``reference.urdf``, NumPy's sin and cos within 4 ulps of 1,
    every product's rounding, added along the chain).  Write s = max(S, 1) (so that
    underflow, at most 2⁻¹⁰⁷⁵ per operation, is negligible: every margin has an
    absolute floor), u = 2⁻⁵³ and

        L = E_T + 2·(E_R + 4u)·s,

    a bound on how far any float core point c̃ + R̃·h' (|h'| ≤ s: a segment end, a box
    corner, a point along an axis) lies from the exact one; ρ = E_R + 4u bounds the
    relative error of every direction (a segment's, a box's axes), and ρ·s ≤ L/2.
    Exact coordinates are ≤ s, float ones ≤ 2s (the guard keeps L ≤ 2⁻²⁰·s).  Then,
    kernel by kernel (each predicate is the sign of one of these quantities against a
    margin; every quantity is ≤ 9s²):

    * point–point, point–segment, point–box: the vector from a core to the point is
      off by δ ≤ 5L + 23u·s; the float clamped parameter of a segment moves the witness
      by ≤ 8L + 17u·s (|d|·|Δt|: the numerator (p − a)·d carries relative errors only);
      a squared length is then off by ≤ 2·3s·δ + δ² + 28u·s², with the witness's shift:
      ≤ 2⁸·L·s + 2⁸·L² + 2¹⁰·u·s² (m2p);
    * segment–segment, and a segment against a box's twelve edges (in the box's frame,
      its ends off by L' = 5L + 20u·s, its direction by 2ρ): ``bmin`` as above; the line
      distance (sin² ≥ COND) is |r·n̂|, off by 2L' + |r|·|Δn̂| with |Δn̂| ≤ 2|Δn|/|n| ≤
      4.1·10³·2ρ, so ≤ 1.3·10⁴·L, its square by ≤ 7.8·10⁴·L·s; bmin − 4·den/(a + e) is
      off by bmin's error plus 64·ρ·s²; where the interior critical point is judged
      outside the square it may in truth lie inside, within |d|·|Δs| ≤ 2·10⁷·L +
      4.4·10⁸·u·s of its edge (two factors 1/sin ≤ 10³), and the least value is then
      at most that squared below bmin: ≤ 2¹⁷·L·s + 2⁴⁹·L² + 2¹⁸·u·s² (m2);
    * segment–box and box–box gaps along an axis n̂ (any float vector will do: the
      exact gap along it bounds the distance from below), and witness points inside a
      box: off by ≤ 9L + 2.1·10⁴·u·s (a segment's own extent along a float cross axis
      included); the prefilter's bounding spheres and the broad phase's boxes by
      ≤ 2L + 20u·s: ≤ 16·L + 2¹⁶·u·s (m1).

    The kernels' own rounding is in the u·s and u·s² terms (short computations on
    numbers ≤ a few s, with at most the factor 10³ = COND^(-1/2) of a division, twice
    for the parameter s).  The margins are these bounds plus the padding kept from
    before, PAD·s·(1 + V) on lengths and PAD·s²·(1 + V) on squares.

    The guard: if any bound is not finite, s > MAX_SCALE (2²⁰⁰: the kernels form
    products of up to five lengths, ≤ 2¹⁰¹⁰), E_R > 2⁻²⁰ or L > 2⁻²⁰·s, the float pass
    is off: the margins are infinite, so no margin test can pass, and every test goes
    to the exact path.  A value that overflowed or is NaN never passes a margin test
    either (``float_meet`` checks its inputs; the callers' comparisons are False on
    NaN in the deciding direction).
    """
    inf = math.inf
    off = inf, inf, inf
    if not all(math.isfinite(x) for x in (scale, joint_size, rot_err, pos_err)):
        return off
    s = max(scale, 1.0)
    if s > MAX_SCALE or rot_err > MAX_ROTATION_ERROR:
        return off
    length = pos_err + 2.0 * (rot_err + 4.0 * U) * s
    if length > MAX_ROTATION_ERROR * s:
        return off
    pad = PAD * (1.0 + joint_size)
    m1 = 16.0 * length + 2.0 ** 16 * U * s + pad * s
    m2 = 2.0 ** 17 * length * s + 2.0 ** 49 * length * length + 2.0 ** 18 * U * s * s
    m2p = 2.0 ** 8 * length * s + 2.0 ** 8 * length * length + 2.0 ** 10 * U * s * s
    out = m1, m2 + pad * s * s, m2p + pad * s * s
    return out if all(math.isfinite(m) for m in out) else off


# --------------------------------------------------------------------------------------
# float64, vectorised over K pairs (arrays of shape (K, 3), (K, 3, 3), (K,))


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    out: FloatArray = np.einsum("...i,...i->...", a, b)
    return out


def point_segment_d2(p: FloatArray, a: FloatArray, d: FloatArray) -> FloatArray:
    """Squared distance of points p to segments a + t·d, t ∈ [0, 1] (d ≠ 0).

    Computed at a clamped t̃: a witness on the segment, so an upper bound; and close
    to the least, since |d|·|t̃ − t*| is at most a few u·S.
    """
    t = np.clip(_dot(p - a, d) / _dot(d, d), 0.0, 1.0)
    w = p - (a + t[..., None] * d)
    return _dot(w, w)


def float_segment_segment(a1: FloatArray, d1: FloatArray, a2: FloatArray,
                          d2: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(lower, upper) estimates of the squared distance of two segments.

    ``upper``: the least of bmin and the distance of two witness points (the clamped
    closest points of the lines).  ``lower``: the least of bmin and a lower bound of
    the interior critical value, the larger of the line distance (if not nearly
    parallel) and bmin − 4·den/(a + e) (see :func:`exact_segment_segment`).
    """
    bmin = np.minimum(
        np.minimum(point_segment_d2(a1, a2, d2), point_segment_d2(a1 + d1, a2, d2)),
        np.minimum(point_segment_d2(a2, a1, d1), point_segment_d2(a2 + d2, a1, d1)))
    a, e, b = _dot(d1, d1), _dot(d2, d2), _dot(d1, d2)
    r = a1 - a2
    c, f = _dot(d1, r), _dot(d2, r)
    n = np.cross(d1, d2)
    nn = _dot(n, n)
    well = nn >= COND * a * e
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        safe = np.where(well, nn, 1.0)
        s_line = (b * f - c * e) / safe  # the lines' closest points (if not parallel)
        t_line = (a * f - b * c) / safe
        s = np.where(well, np.clip(s_line, 0.0, 1.0), 0.0)
        t = np.clip((b * s + f) / e, 0.0, 1.0)
        s = np.clip((b * t - c) / a, 0.0, 1.0)
        w = (a1 + s[..., None] * d1) - (a2 + t[..., None] * d2)
        upper = np.minimum(bmin, _dot(w, w))
        rn = _dot(r, n) / np.sqrt(safe)  # r·n̂: (r·n)² itself could overflow
        line = np.where(well, rn * rn, -np.inf)
        # how far off s_line and t_line may be: their numerators are off by a few
        # u·|r|·|d1|·|d2|² (resp. |d1|²·|d2|), nn is |d1|²|d2|²·sin², sin² ≥ COND
        slack = 1e-12 * np.sqrt(_dot(r, r)) * a * e / safe
        eta_s = slack / np.sqrt(a) + 1e-9
        eta_t = slack / np.sqrt(e) + 1e-9
        possible = ~well | ((s_line >= -eta_s) & (s_line <= 1.0 + eta_s)
                            & (t_line >= -eta_t) & (t_line <= 1.0 + eta_t))
    den = a * e - b * b
    interior = np.where(possible, np.maximum(line, bmin - 4.0 * den / (a + e)), np.inf)
    return np.minimum(bmin, interior), upper


def point_box_d2(p: FloatArray, c: FloatArray, rot: FloatArray, h: FloatArray) -> FloatArray:
    """Squared distance of points to boxes (centre c, axes the columns of rot, half
    sizes h)."""
    s = np.einsum("...ji,...j->...i", rot, p - c)
    ex = np.maximum(np.abs(s) - h, 0.0)
    return _dot(ex, ex)


def clip_inside(a: FloatArray, d: FloatArray, h: FloatArray,
                m1: float) -> tuple[BoolArray, FloatArray]:
    """Segments a + t·d (in a box's frame) clipped to the box [−h, h]: whether the
    midpoint of the clipped part lies inside the box by the margin m1, and its t.

    Such a midpoint is a witness: a point of the segment in the box."""
    inside_slab = np.abs(a) <= h
    flat = d == 0.0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # tiny d: ±inf, the limit
        t1 = (-h - a) / np.where(flat, 1.0, d)
        t2 = (h - a) / np.where(flat, 1.0, d)
    lo = np.where(flat, np.where(inside_slab, -np.inf, np.inf), np.minimum(t1, t2))
    hi = np.where(flat, np.where(inside_slab, np.inf, -np.inf), np.maximum(t1, t2))
    t0 = np.maximum(0.0, np.max(lo, axis=-1))
    t3 = np.minimum(1.0, np.min(hi, axis=-1))
    ok = t0 <= t3
    with np.errstate(invalid="ignore"):
        tm = np.where(ok, 0.5 * (t0 + t3), 0.5)
    x = a + tm[..., None] * d
    inside: BoolArray = ok & np.all(np.abs(x) <= h - m1, axis=-1)
    return inside, tm


def float_segment_box(a: FloatArray, d: FloatArray, c: FloatArray, rot: FloatArray,
                      h: FloatArray, rsum: FloatArray, m1: float,
                      m2: float) -> tuple[BoolArray, BoolArray]:
    """(surely meet, surely apart) for capsules (segments a + t·d grown by ``rsum``)
    against boxes.

    First the cheap bounds: the separating axis gaps (the box's faces, d × its edges;
    each a lower bound on the distance, off by less than m1), the ends' distances to
    the box (upper bounds) and a clipped midpoint inside the box (a witness of
    distance 0).  Only the pairs these leave open get the twelve edge distances."""
    la = np.einsum("...ji,...j->...i", rot, a - c)  # the segment in the box's frame
    ld = np.einsum("...ji,...j->...i", rot, d)
    zero = np.zeros_like(h)
    eye = np.broadcast_to(np.eye(3), (*h.shape[:-1], 3, 3))
    ends = np.minimum(point_box_d2(la, zero, eye, h), point_box_d2(la + ld, zero, eye, h))
    r2 = rsum * rsum
    inside, _ = clip_inside(la, ld, h, m1)
    meet = inside | (ends <= r2 - m2)
    mid = la + 0.5 * ld
    gaps = [np.abs(mid) - 0.5 * np.abs(ld) - h]  # the box's faces, (K, 3)
    cross = np.cross(ld[:, None, :], np.eye(3)[None, :, :])  # (K, 3, 3): d × e_i
    norm = np.sqrt(_dot(cross, cross))
    ok = norm >= AXIS_MIN * np.sqrt(_dot(ld, ld))[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        unit = cross / np.where(ok, norm, 1.0)[..., None]
    gap_x = np.abs(_dot(unit, mid[:, None, :])) - np.einsum("kij,kj->ki", np.abs(unit), h)
    gaps.append(np.where(ok, gap_x, -np.inf))
    gap = np.max(np.concatenate(gaps, axis=1), axis=1)
    apart = gap - m1 > rsum
    rest = np.flatnonzero(~meet & ~apart)
    if len(rest):
        k = len(rest)
        hr = h[rest]
        es = (EDGE_START[None, :, :] * hr[:, None, :]).reshape(-1, 3)
        ed = (EDGE_DIR[None, :, :] * hr[:, None, :]).reshape(-1, 3)
        lo_e, up_e = float_segment_segment(np.repeat(la[rest], 12, axis=0),
                                           np.repeat(ld[rest], 12, axis=0), es, ed)
        lower = np.minimum(ends[rest], lo_e.reshape(k, 12).min(axis=1))
        upper = np.minimum(ends[rest], up_e.reshape(k, 12).min(axis=1))
        separated = gap[rest] > m1  # the segment misses the box: the edges count
        meet[rest] = upper <= r2[rest] - m2
        apart[rest] = separated & (lower > r2[rest] + m2)
    return meet, apart


def float_box_box(ca: FloatArray, ra: FloatArray, ha: FloatArray, cb: FloatArray,
                  rb: FloatArray, hb: FloatArray, m1: float) -> tuple[BoolArray, BoolArray]:
    """(surely meet, surely apart) for pairs of boxes.

    Apart: one of the 15 separating axes (unit, in A's frame) shows a gap above m1.
    Meet: a witness inside both by m1 (a corner of one inside the other, or the
    midpoint of an edge of one clipped to the other)."""
    rel = np.einsum("kji,kjl->kil", ra, rb)  # B's axes in A's frame
    t = np.einsum("kji,kj->ki", ra, cb - ca)  # B's centre in A's frame
    k = ca.shape[0]

    def gaps(ax: FloatArray, rel: FloatArray, t: FloatArray, ha: FloatArray,
             hb: FloatArray) -> BoolArray:
        """Some of the axes ``ax`` (K, A, 3) separates by more than m1."""
        norm = np.sqrt(_dot(ax, ax))
        ok = norm >= AXIS_MIN
        with np.errstate(divide="ignore", invalid="ignore"):
            unit = ax / np.where(ok, norm, 1.0)[..., None]
        proj_b = np.abs(unit @ rel)  # |axis · B's axes|
        gap = (np.abs(_dot(unit, t[:, None, :])) - (np.abs(unit) @ ha[:, :, None])[..., 0]
               - (proj_b @ hb[:, :, None])[..., 0])
        out: BoolArray = np.any(ok & (gap > m1), axis=1)
        return out

    # the six face normals first; the nine cross products only where they do not tell
    apart = gaps(np.concatenate([np.broadcast_to(np.eye(3), (k, 3, 3)),
                                 np.swapaxes(rel, 1, 2)], axis=1), rel, t, ha, hb)
    more = np.flatnonzero(~apart)
    if len(more):
        cross = np.cross(np.eye(3)[None, :, None, :], np.swapaxes(rel[more], 1, 2)[:, None, :, :])
        apart[more] = gaps(cross.reshape(len(more), 9, 3), rel[more], t[more], ha[more],
                           hb[more])
    meet = np.zeros(k, dtype=bool)
    rest = np.flatnonzero(~apart)
    if len(rest):
        t, rel, ha, hb = t[rest], rel[rest], ha[rest], hb[rest]
        meet[rest] = _witness(t, rel, ha, hb, m1) | _witness(
            -np.einsum("kji,kj->ki", rel, t), np.swapaxes(rel, 1, 2), hb, ha, m1)
    return meet, apart


def _witness(t: FloatArray, rel: FloatArray, ha: FloatArray, hb: FloatArray,
             m1: float) -> BoolArray:
    """A corner of B inside A, or an edge of B through A, by the margin m1 (A's frame:
    B's centre t, B's axes the columns of rel)."""
    k = t.shape[0]
    corners = t[:, None, :] + np.einsum("kij,kcj->kci", rel, CORNERS[None] * hb[:, None, :])
    found: BoolArray = np.any(np.all(np.abs(corners) <= ha[:, None, :] - m1, axis=2), axis=1)
    starts = t[:, None, :] + np.einsum("kij,kcj->kci", rel, EDGE_START[None] * hb[:, None, :])
    dirs = np.einsum("kij,kcj->kci", rel, EDGE_DIR[None] * hb[:, None, :])
    inside, _ = clip_inside(starts.reshape(-1, 3), dirs.reshape(-1, 3),
                            np.repeat(ha, 12, axis=0), m1)
    out: BoolArray = found | np.any(inside.reshape(k, 12), axis=1)
    return out


def float_meet(kind_a: int, kind_b: int, ca: FloatArray, ra: FloatArray, ha: FloatArray,
               cb: FloatArray, rb: FloatArray, hb: FloatArray, rsum: FloatArray,
               m1: float, m2: float) -> tuple[BoolArray, BoolArray]:
    """(surely meet, surely apart) for K pairs of cores of the given kinds (ordered
    kind_a ≤ kind_b): centres (K, 3), rotations (K, 3, 3) whose columns are the axes,
    half sizes (K, 3), radius sums (K,).  A pair with a non-finite input is neither
    (docs/spatial.md, "Deciding exactly": the float pass never decides on inf or NaN)."""
    finite = (np.isfinite(ca).all(axis=-1) & np.isfinite(cb).all(axis=-1)
              & np.isfinite(ra).all(axis=(-2, -1)) & np.isfinite(rb).all(axis=(-2, -1))
              & np.isfinite(ha).all(axis=-1) & np.isfinite(hb).all(axis=-1)
              & np.isfinite(rsum))
    with np.errstate(over="ignore", invalid="ignore"):
        meet, apart = _float_meet(kind_a, kind_b, ca, ra, ha, cb, rb, hb, rsum, m1, m2)
    return meet & finite, apart & finite


def _float_meet(kind_a: int, kind_b: int, ca: FloatArray, ra: FloatArray, ha: FloatArray,
                cb: FloatArray, rb: FloatArray, hb: FloatArray, rsum: FloatArray,
                m1: float, m2: float) -> tuple[BoolArray, BoolArray]:
    r2 = rsum * rsum
    if kind_a == BOX:
        return float_box_box(ca, ra, ha, cb, rb, hb, m1)
    lower: FloatArray
    upper: FloatArray
    if kind_a == POINT and kind_b == POINT:
        w = ca - cb
        lower = upper = _dot(w, w)
    elif kind_a == POINT and kind_b == SEGMENT:
        zb = rb[..., :, 2] * hb[..., 2:3]
        lower = upper = point_segment_d2(ca, cb - zb, 2.0 * zb)
    elif kind_a == POINT:
        lower = upper = point_box_d2(ca, cb, rb, hb)
    elif kind_b == SEGMENT:
        za = ra[..., :, 2] * ha[..., 2:3]
        zb = rb[..., :, 2] * hb[..., 2:3]
        lower, upper = float_segment_segment(ca - za, 2.0 * za, cb - zb, 2.0 * zb)
    else:
        za = ra[..., :, 2] * ha[..., 2:3]
        return float_segment_box(ca - za, 2.0 * za, cb, rb, hb, rsum, m1, m2)
    return upper <= r2 - m2, lower > r2 + m2

