"""Compiled (numba) distances between capsules, spheres and boxes, with witness points, and the
Jacobian of a distance with respect to the active coordinates.

Closed forms: segment–segment (Ericson, *Real-Time Collision Detection* §5.1.9) for
capsule/sphere pairs; segment–box by minimising the convex piecewise-quadratic squared distance
exactly on each interval between the parameters where the segment crosses a slab of the box;
box–box as the smallest of the distances of the 12 edges of each box to the other box (exact
for separated boxes: a closest point lies on an edge of one of them; an overlap shows as an
edge inside the other box). Penetration (distance 0 of the cores): the
deepest point (a golden-section search on the convex signed distance along a segment; the
deepest vertex for two boxes) and the nearest face give a negative distance and its normal.

Everything is SI (m) in the model's world frame. For a pair (A, B) the kernels return the
distance d, a witness point on A's core and one on B, and the unit normal n along which moving
B increases d (from A to B when separated). Since d is the distance of the cores minus the
radii, ḋ = n · (v_B(p_B) − v_A(p_A)) for the velocities of the witness points on their links.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)
from .._views import unowned

__all__ = [
    "KIND_BOX",
    "KIND_CAPSULE",
    "collision_distances",
    "distance_rows",
    "pair_distance",
    "segment_box",
    "segment_segment",
]

KIND_CAPSULE = 0  # a segment swept by a sphere (a sphere: a segment of length 0)
KIND_BOX = 1
EPS = 1e-12
_GOLD = 0.5 * (math.sqrt(5.0) - 1.0)


@njit(cache=True)
def _clamp01(v: float) -> float:
    return 0.0 if v < 0.0 else (1.0 if v > 1.0 else v)


@njit(cache=True)
def segment_segment(
    p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray, c1: np.ndarray, c2: np.ndarray
) -> float:
    """Closest points ``c1`` on p1–q1 and ``c2`` on p2–q2; returns their distance [m]."""
    # the directions and the offset as scalars (no temporary arrays: this runs per pair)
    d10, d11, d12 = q1[0] - p1[0], q1[1] - p1[1], q1[2] - p1[2]
    d20, d21, d22 = q2[0] - p2[0], q2[1] - p2[1], q2[2] - p2[2]
    r0, r1, r2 = p1[0] - p2[0], p1[1] - p2[1], p1[2] - p2[2]
    a = d10 * d10 + d11 * d11 + d12 * d12
    e = d20 * d20 + d21 * d21 + d22 * d22
    f = d20 * r0 + d21 * r1 + d22 * r2
    if a <= EPS and e <= EPS:
        s = 0.0
        t = 0.0
    elif a <= EPS:
        s = 0.0
        t = _clamp01(f / e)
    else:
        c = d10 * r0 + d11 * r1 + d12 * r2
        if e <= EPS:
            t = 0.0
            s = _clamp01(-c / a)
        else:
            b = d10 * d20 + d11 * d21 + d12 * d22
            denom = a * e - b * b
            s = _clamp01((b * f - c * e) / denom) if denom > EPS * a * e else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                t = 0.0
                s = _clamp01(-c / a)
            elif t > 1.0:
                t = 1.0
                s = _clamp01((b - c) / a)
    c1[0], c1[1], c1[2] = p1[0] + s * d10, p1[1] + s * d11, p1[2] + s * d12
    c2[0], c2[1], c2[2] = p2[0] + t * d20, p2[1] + t * d21, p2[2] + t * d22
    return math.sqrt((c1[0] - c2[0]) ** 2 + (c1[1] - c2[1]) ** 2 + (c1[2] - c2[2]) ** 2)


@njit(cache=True)
def _local_sq(a: np.ndarray, u: np.ndarray, h: np.ndarray, t: float) -> float:
    """Squared distance of a + t u to the box [−h, h] (box frame)."""
    s = 0.0
    for i in range(3):
        x = a[i] + t * u[i]
        if x > h[i]:
            s += (x - h[i]) ** 2
        elif x < -h[i]:
            s += (x + h[i]) ** 2
    return s


@njit(cache=True)
def _local_sd(a: np.ndarray, u: np.ndarray, h: np.ndarray, t: float) -> float:
    """Signed distance of a + t u to the box [−h, h] (negative inside)."""
    out = 0.0
    inside = -1e300
    for i in range(3):
        x = abs(a[i] + t * u[i]) - h[i]
        if x > 0.0:
            out += x * x
        if x > inside:
            inside = x
    return math.sqrt(out) if out > 0.0 else inside


@njit(cache=True)
def _segment_box_local(
    a: np.ndarray, u: np.ndarray, h: np.ndarray, ts: np.ndarray
) -> tuple[float, float]:
    """(t, squared distance) of the point of a + t u (t ∈ [0, 1]) nearest to the box [−h, h]:
    the exact minimum of the convex piecewise quadratic, interval by interval (``ts``: scratch
    of 8)."""
    m = 0
    ts[m] = 0.0
    m += 1
    for i in range(3):
        if abs(u[i]) > EPS:
            for sgn in (-1.0, 1.0):
                t = (sgn * h[i] - a[i]) / u[i]
                if 0.0 < t < 1.0:
                    ts[m] = t
                    m += 1
    ts[m] = 1.0
    m += 1
    for i in range(1, m):  # insertion sort
        v = ts[i]
        j = i - 1
        while j >= 0 and ts[j] > v:
            ts[j + 1] = ts[j]
            j -= 1
        ts[j + 1] = v
    best_t = 0.0
    best = _local_sq(a, u, h, 0.0)
    for k in range(m - 1):
        lo, hi = ts[k], ts[k + 1]
        mid = 0.5 * (lo + hi)
        num = 0.0
        den = 0.0
        for i in range(3):
            x = a[i] + mid * u[i]
            if x > h[i]:
                num += u[i] * (a[i] - h[i])
                den += u[i] * u[i]
            elif x < -h[i]:
                num += u[i] * (a[i] + h[i])
                den += u[i] * u[i]
        t = lo if den <= EPS else min(max(-num / den, lo), hi)
        v = _local_sq(a, u, h, t)
        if v < best:
            best = v
            best_t = t
    v = _local_sq(a, u, h, 1.0)
    if v < best:
        best = v
        best_t = 1.0
    return best_t, best


@njit(cache=True)
def segment_box(
    p: np.ndarray,
    q: np.ndarray,
    R: np.ndarray,
    c: np.ndarray,
    h: np.ndarray,
    wa: np.ndarray,
    wb: np.ndarray,
    n: np.ndarray,
    scratch: np.ndarray,
) -> float:
    """Signed distance [m] of the segment p–q to the box (rotation ``R`` whose columns are the
    box axes, centre ``c``, half-extents ``h``), the witness ``wa`` on the segment, ``wb`` on
    the box surface and the normal ``n`` along which moving the box increases the distance
    (``scratch``: 20 floats)."""
    a = scratch[0:3]
    u = scratch[3:6]
    x = scratch[6:9]
    y = scratch[9:12]
    ts = scratch[12:20]
    ln0 = 0.0
    ln1 = 0.0
    ln2 = 0.0
    for i in range(3):
        a[i] = R[0, i] * (p[0] - c[0]) + R[1, i] * (p[1] - c[1]) + R[2, i] * (p[2] - c[2])
        u[i] = R[0, i] * (q[0] - p[0]) + R[1, i] * (q[1] - p[1]) + R[2, i] * (q[2] - p[2])
    t, sq = _segment_box_local(a, u, h, ts)
    if sq > 1e-24:
        for i in range(3):
            x[i] = a[i] + t * u[i]
            y[i] = min(max(x[i], -h[i]), h[i])
        d = math.sqrt(sq)
        ln0, ln1, ln2 = (y[0] - x[0]) / d, (y[1] - x[1]) / d, (y[2] - x[2]) / d
    else:  # penetration: the deepest point of the segment, pushed out through its nearest face
        lo, hi = 0.0, 1.0
        if u[0] * u[0] + u[1] * u[1] + u[2] * u[2] > EPS:
            x1 = hi - _GOLD * (hi - lo)
            x2 = lo + _GOLD * (hi - lo)
            f1 = _local_sd(a, u, h, x1)
            f2 = _local_sd(a, u, h, x2)
            for _ in range(40):
                if f1 < f2:
                    hi = x2
                    x2 = x1
                    f2 = f1
                    x1 = hi - _GOLD * (hi - lo)
                    f1 = _local_sd(a, u, h, x1)
                else:
                    lo = x1
                    x1 = x2
                    f1 = f2
                    x2 = lo + _GOLD * (hi - lo)
                    f2 = _local_sd(a, u, h, x2)
        t = 0.5 * (lo + hi)
        d = _local_sd(a, u, h, t)
        k = 0
        depth = -1e300
        for i in range(3):
            x[i] = a[i] + t * u[i]
            v = abs(x[i]) - h[i]
            if v > depth:
                depth = v
                k = i
        for i in range(3):
            y[i] = x[i]
        sgn = 1.0 if x[k] >= 0.0 else -1.0
        y[k] = sgn * h[k]
        # the box moving against its nearest face's outward normal frees the point
        if k == 0:
            ln0 = -sgn
        elif k == 1:
            ln1 = -sgn
        else:
            ln2 = -sgn
    for i in range(3):
        wa[i] = c[i] + R[i, 0] * x[0] + R[i, 1] * x[1] + R[i, 2] * x[2]
        wb[i] = c[i] + R[i, 0] * y[0] + R[i, 1] * y[1] + R[i, 2] * y[2]
        n[i] = R[i, 0] * ln0 + R[i, 1] * ln1 + R[i, 2] * ln2
    return float(d)


@njit(cache=True)
def _box_vertex(R: np.ndarray, c: np.ndarray, h: np.ndarray, k: int, out: np.ndarray) -> None:
    s0 = 1.0 if k & 1 else -1.0
    s1 = 1.0 if k & 2 else -1.0
    s2 = 1.0 if k & 4 else -1.0
    for i in range(3):
        out[i] = c[i] + R[i, 0] * s0 * h[0] + R[i, 1] * s1 * h[1] + R[i, 2] * s2 * h[2]


@njit(cache=True)
def _point_box_rc(p: np.ndarray, R: np.ndarray, c: np.ndarray, h: np.ndarray) -> float:
    """Distance of point ``p`` to the box (axes ``R``, centre ``c``, half-extents ``h``)."""
    s = 0.0
    for i in range(3):
        x = R[0, i] * (p[0] - c[0]) + R[1, i] * (p[1] - c[1]) + R[2, i] * (p[2] - c[2])
        v = abs(x) - h[i]
        if v > 0.0:
            s += v * v
    return math.sqrt(s)


@njit(cache=True)
def _edges_to_box(
    Ra: np.ndarray,
    ca: np.ndarray,
    ha: np.ndarray,
    Rb: np.ndarray,
    cb: np.ndarray,
    hb: np.ndarray,
    best: float,
    on_b: np.ndarray,
    on_a: np.ndarray,
    n: np.ndarray,
    sign: float,
    scratch: np.ndarray,
) -> float:
    """The 12 edges of box a (vertex pairs differing in one bit) against box b: where an edge
    comes closer than ``best`` [m], its distance is the new best, ``on_b``/``on_a`` take the
    witnesses on box b and on the edge, ``n`` the normal from box b times ``sign``."""
    p = scratch[20:23]
    q = scratch[23:26]
    ta = scratch[26:29]
    tb = scratch[29:32]
    tn = scratch[32:35]
    for k in range(8):
        for bit in (1, 2, 4):
            if k & bit:
                continue
            _box_vertex(Ra, ca, ha, k, p)
            _box_vertex(Ra, ca, ha, k | bit, q)
            if best < 1e300:  # an edge whose midpoint is too far cannot be closer
                half = 0.5 * math.sqrt((q[0] - p[0]) ** 2 + (q[1] - p[1]) ** 2 + (q[2] - p[2]) ** 2)
                for i in range(3):
                    tb[i] = 0.5 * (p[i] + q[i])
                if _point_box_rc(tb, Rb, cb, hb) - half >= best:
                    continue
            d = segment_box(p, q, Rb, cb, hb, ta, tb, tn, scratch)
            if d < best:
                best = d
                on_a[:] = ta
                on_b[:] = tb
                for i in range(3):
                    n[i] = sign * tn[i]
    return best


@njit(cache=True)
def _box_box(
    R1: np.ndarray,
    c1: np.ndarray,
    h1: np.ndarray,
    R2: np.ndarray,
    c2: np.ndarray,
    h2: np.ndarray,
    wa: np.ndarray,
    wb: np.ndarray,
    n: np.ndarray,
    scratch: np.ndarray,
) -> float:
    """Signed distance of box 1 to box 2 (see the module docstring), witnesses and normal
    (``scratch``: 35 floats)."""
    # the edges of box 1 against box 2, then those of box 2 against box 1 (its vertices
    # included: a plate pierced by a rod overlaps with no edge of the plate in the rod);
    # moving box 2 against box 1's normal frees it
    best = _edges_to_box(R1, c1, h1, R2, c2, h2, 1e300, wb, wa, n, 1.0, scratch)
    return _edges_to_box(R2, c2, h2, R1, c1, h1, best, wa, wb, n, -1.0, scratch)


@njit(cache=True)
def pair_distance(
    kind_a: int,
    Wa: np.ndarray,
    pa: np.ndarray,
    kind_b: int,
    Wb: np.ndarray,
    pb: np.ndarray,
    wa: np.ndarray,
    wb: np.ndarray,
    n: np.ndarray,
    scratch: np.ndarray,
) -> float:
    """Signed distance [m] of shape A (``kind_a``, world pose ``Wa`` 4 × 4, parameters ``pa``:
    capsule [half-length, radius, 0], box [hx, hy, hz]) to shape B; witness points ``wa``,
    ``wb`` on the cores and the unit normal ``n`` (moving B along n increases d); ``scratch``:
    at least 47 floats."""
    if kind_a == KIND_CAPSULE and kind_b == KIND_CAPSULE:
        a0 = scratch[35:38]
        a1 = scratch[38:41]
        b0 = scratch[41:44]
        b1 = scratch[44:47]
        for i in range(3):
            a0[i] = Wa[i, 3] - pa[0] * Wa[i, 2]
            a1[i] = Wa[i, 3] + pa[0] * Wa[i, 2]
            b0[i] = Wb[i, 3] - pb[0] * Wb[i, 2]
            b1[i] = Wb[i, 3] + pb[0] * Wb[i, 2]
        dist = segment_segment(a0, a1, b0, b1, wa, wb)
        if dist > 1e-12:
            for i in range(3):
                n[i] = (wb[i] - wa[i]) / dist
        else:  # crossing cores: any direction normal to both
            n[0] = Wa[1, 2] * Wb[2, 2] - Wa[2, 2] * Wb[1, 2]
            n[1] = Wa[2, 2] * Wb[0, 2] - Wa[0, 2] * Wb[2, 2]
            n[2] = Wa[0, 2] * Wb[1, 2] - Wa[1, 2] * Wb[0, 2]
            m = math.sqrt(n[0] ** 2 + n[1] ** 2 + n[2] ** 2)
            if m < 1e-12:
                n[0], n[1], n[2] = Wa[0, 0], Wa[1, 0], Wa[2, 0]
            else:
                for i in range(3):
                    n[i] /= m
        return float(dist - pa[1] - pb[1])
    if kind_a == KIND_BOX and kind_b == KIND_BOX:
        return _box_box(Wa[:3, :3], Wa[:3, 3], pa, Wb[:3, :3], Wb[:3, 3], pb, wa, wb, n, scratch)
    swap = kind_a == KIND_BOX  # a box and a capsule: the capsule first
    Wc, pc, Wx, px = (Wb, pb, Wa, pa) if swap else (Wa, pa, Wb, pb)
    s0 = scratch[35:38]
    s1 = scratch[38:41]
    for i in range(3):
        s0[i] = Wc[i, 3] - pc[0] * Wc[i, 2]
        s1[i] = Wc[i, 3] + pc[0] * Wc[i, 2]
    d = segment_box(s0, s1, Wx[:3, :3], Wx[:3, 3], px, wa, wb, n, scratch) - float(pc[1])
    if swap:  # A is the box: exchange the witnesses, and B (the capsule) moves the other way
        for i in range(3):
            t = wa[i]
            wa[i] = wb[i]
            wb[i] = t
            n[i] = -n[i]
    return d


@njit(cache=True)
def _point_box(p: np.ndarray, W: np.ndarray, h: np.ndarray) -> float:
    """Distance of point ``p`` to the box (pose ``W``, half-extents ``h``), 0 inside."""
    s = 0.0
    for i in range(3):
        x = W[0, i] * (p[0] - W[0, 3]) + W[1, i] * (p[1] - W[1, 3]) + W[2, i] * (p[2] - W[2, 3])
        v = abs(x) - h[i]
        if v > 0.0:
            s += v * v
    return math.sqrt(s)


@njit(cache=True)
def _box_gap(Wa: np.ndarray, ha: np.ndarray, Wb: np.ndarray, hb: np.ndarray) -> float:
    """A lower bound of the distance of two boxes: their largest gap along the 6 face normals
    (a separating-axis bound)."""
    dx = Wb[0, 3] - Wa[0, 3]
    dy = Wb[1, 3] - Wa[1, 3]
    dz = Wb[2, 3] - Wa[2, 3]
    gap = -1e300
    for side in range(2):
        W1, h1, W2, h2 = (Wa, ha, Wb, hb) if side == 0 else (Wb, hb, Wa, ha)
        for k in range(3):
            a0, a1, a2 = W1[0, k], W1[1, k], W1[2, k]
            r2 = 0.0
            for j in range(3):
                r2 += h2[j] * abs(a0 * W2[0, j] + a1 * W2[1, j] + a2 * W2[2, j])
            g = abs(a0 * dx + a1 * dy + a2 * dz) - h1[k] - r2
            if g > gap:
                gap = g
    return gap


@njit(cache=True)
def _lower_bound(
    kind_a: int, Wa: np.ndarray, pa: np.ndarray, ra: float,
    kind_b: int, Wb: np.ndarray, pb: np.ndarray, rb: float,
) -> float:  # fmt: skip
    """A cheap lower bound of a pair's distance: bounding spheres, a sphere against a box, the
    face-normal gaps of two boxes."""
    dx = Wa[0, 3] - Wb[0, 3]
    dy = Wa[1, 3] - Wb[1, 3]
    dz = Wa[2, 3] - Wb[2, 3]
    lb = math.sqrt(dx * dx + dy * dy + dz * dz) - ra - rb
    if kind_a == KIND_BOX and kind_b == KIND_BOX:
        return max(lb, _box_gap(Wa, pa, Wb, pb))
    if kind_b == KIND_BOX:
        lb = max(lb, _point_box(Wa[:3, 3], Wb, pb) - ra)
    if kind_a == KIND_BOX:
        lb = max(lb, _point_box(Wb[:3, 3], Wa, pa) - rb)
    return lb


@njit(cache=True)
def collision_distances(
    oMi: np.ndarray,
    joint: np.ndarray,
    local: np.ndarray,
    kind: np.ndarray,
    param: np.ndarray,
    bound: np.ndarray,
    pairs: np.ndarray,
    influence: float,
    world: np.ndarray,
    dist: np.ndarray,
    wa: np.ndarray,
    wb: np.ndarray,
    normal: np.ndarray,
) -> int:
    """Distances of every pair of shapes; returns the index of the closest pair (−1: none).

    ``oMi`` joint placements (world, 4 × 4 each); shape s is carried by joint ``joint[s]`` at
    ``local[s]`` (4 × 4) with ``kind[s]``, ``param[s]`` (3) and bounding radius ``bound[s]``;
    ``pairs`` (m × 2) indexes the shapes. Writes the shapes' world poses into ``world`` and per
    pair the distance ``dist`` [m], witnesses ``wa``, ``wb`` and ``normal``. A pair whose lower
    bound (bounding spheres, and a sphere against a box) is at least ``influence`` and at least
    the smallest distance found so far is not computed exactly: its ``dist`` is that bound
    (≥ ``influence``), so the smallest distance and every distance below ``influence`` are
    exact."""
    scratch = np.empty(48)
    return int(_distances(
        oMi, joint, local, kind, param, bound, pairs, influence, world, dist, wa, wb, normal,
        scratch,
    ))  # fmt: skip


@njit(cache=True)
def _distances(  # type: ignore[no-untyped-def]
    oMi, joint, local, kind, param, bound, pairs, influence, world, dist, wa, wb, normal, scratch
):  # fmt: skip
    """:func:`collision_distances` with the 48 floats of ``scratch``; every array used without
    its owner (``_views.unowned``: the caller holds them), so that the views of the pairs'
    poses, witnesses and scratch count no references (≈ 100 ns a pair)."""
    oMi, joint, local, kind = unowned(oMi), unowned(joint), unowned(local), unowned(kind)
    param, bound, pairs, world = unowned(param), unowned(bound), unowned(pairs), unowned(world)
    dist, wa, wb, normal = unowned(dist), unowned(wa), unowned(wb), unowned(normal)
    scratch = unowned(scratch)
    ns = joint.shape[0]
    for s in range(ns):
        M = oMi[joint[s]]
        L = local[s]
        for r in range(3):
            for k in range(4):
                world[s, r, k] = M[r, 0] * L[0, k] + M[r, 1] * L[1, k] + M[r, 2] * L[2, k]
            world[s, r, 3] += M[r, 3]
        world[s, 3, 0] = world[s, 3, 1] = world[s, 3, 2] = 0.0
        world[s, 3, 3] = 1.0
    npairs = pairs.shape[0]
    # pass 1: bounding-sphere bounds (contiguous centres, no views); the pair of the smallest
    # is computed exactly first, so that "best" is small early
    centre = np.empty((ns, 3))
    for s in range(ns):
        centre[s, 0], centre[s, 1], centre[s, 2] = world[s, 0, 3], world[s, 1, 3], world[s, 2, 3]
    first = -1
    low = 1e300
    for k in range(npairs):
        a, b = pairs[k, 0], pairs[k, 1]
        dx = centre[a, 0] - centre[b, 0]
        dy = centre[a, 1] - centre[b, 1]
        dz = centre[a, 2] - centre[b, 2]
        lb = math.sqrt(dx * dx + dy * dy + dz * dz) - bound[a] - bound[b]
        dist[k] = lb
        if lb < low:
            low = lb
            first = k
    best = 1e300
    arg = -1
    if first >= 0:
        a, b = pairs[first, 0], pairs[first, 1]
        best = pair_distance(
            kind[a], world[a], param[a], kind[b], world[b], param[b],
            wa[first], wb[first], normal[first], scratch,
        )  # fmt: skip
        dist[first] = best
        arg = first
    # pass 2: the other pairs whose bound is below the influence distance or the best so far:
    # a sharper bound for boxes, then the exact distance if still needed
    for k in range(npairs):
        if k == first:
            continue
        lb = dist[k]
        if lb >= influence and lb >= best:
            continue  # dist[k] keeps the bound (≥ influence)
        a, b = pairs[k, 0], pairs[k, 1]
        if kind[a] == KIND_BOX or kind[b] == KIND_BOX:
            lb = max(
                lb,
                _lower_bound(
                    kind[a], world[a], param[a], bound[a], kind[b], world[b], param[b], bound[b]
                ),
            )
            if lb >= influence and lb >= best:
                dist[k] = lb
                continue
        d = pair_distance(
            kind[a], world[a], param[a], kind[b], world[b], param[b], wa[k], wb[k], normal[k],
            scratch,
        )  # fmt: skip
        dist[k] = d
        if d < best:
            best = d
            arg = k
    return arg


@njit(cache=True)
def distance_rows(
    J: np.ndarray,
    src: np.ndarray,
    vidx: np.ndarray,
    coef: np.ndarray,
    support: np.ndarray,
    pairs: np.ndarray,
    dist: np.ndarray,
    wa: np.ndarray,
    wb: np.ndarray,
    normal: np.ndarray,
    influence: float,
    rows: np.ndarray,
    which: np.ndarray,
) -> int:
    """The Jacobians ∂d/∂x (one row of ``rows`` per pair closer than ``influence``, over the
    active coordinates) from Pinocchio's world joint Jacobian ``J`` (6 × nv, at the world
    origin) and the tangent map (``src``, ``vidx``, ``coef``); ``support[s, v]`` marks the
    tangent indices moving shape s. ``which`` receives the pair of each row; returns the count.

    ḋ = n · (v_B(p_B) − v_A(p_A)) with v(p) = v₀ + ω × p per column, so a column contributes
    n · v₀ (B − A) + ω · (p_B × n) (B) − ω · (p_A × n) (A)."""
    m = 0
    nx = rows.shape[1]
    for k in range(pairs.shape[0]):
        if dist[k] >= influence:
            continue
        a, b = pairs[k, 0], pairs[k, 1]
        n0, n1, n2 = normal[k, 0], normal[k, 1], normal[k, 2]
        pa, pb = wa[k], wb[k]
        ma0, ma1, ma2 = pa[1] * n2 - pa[2] * n1, pa[2] * n0 - pa[0] * n2, pa[0] * n1 - pa[1] * n0
        mb0, mb1, mb2 = pb[1] * n2 - pb[2] * n1, pb[2] * n0 - pb[0] * n2, pb[0] * n1 - pb[1] * n0
        row = rows[m]
        for c in range(nx):
            row[c] = 0.0
        for i in range(src.shape[0]):
            v = vidx[i]
            on_a = support[a, v] != 0
            on_b = support[b, v] != 0
            if on_a == on_b:  # moves both or neither: no change of the distance
                continue
            lin = n0 * J[0, v] + n1 * J[1, v] + n2 * J[2, v]
            if on_b:
                val = lin + J[3, v] * mb0 + J[4, v] * mb1 + J[5, v] * mb2
            else:
                val = -(lin + J[3, v] * ma0 + J[4, v] * ma1 + J[5, v] * ma2)
            row[src[i]] += coef[i] * val
        which[m] = k
        m += 1
    return m
