"""Geometry of a standing body of revolution (a bottle, can or cup) from its visible points.

Input: the object's readings in table coordinates (x, y, height above the table, metres), the
noise of each reading along its viewing ray, and the camera centre. The symmetry axis is the
table normal (objects stand on the table); its position is fitted.

1. An initial axis position: circles fitted to three slabs of the body (:func:`fit_circle`,
   the Hyper algebraic fit of Al-Sharadqah and Chernov 2009, which has no O(sigma^2) bias on
   partial arcs, where the Kasa fit common in point-cloud code shrinks a 120 deg arc with 1.5 mm
   noise by 1.7 mm; iterated with Huber weights on the geometric residuals).
2. The axis position and one radius per 2.5 mm height slice are then fitted jointly
   (:func:`fit_revolution`, Gauss-Newton with Huber weights) with the residual taken along each
   reading's ray: a single view sees under half of each circle, and its depth noise runs along
   the view, which biases a geometric circle fit (the partial-arc bias); a shared centre and
   ray-wise residuals make each slice radius a well-conditioned, unbiased fit.
3. The height is that of the top face at the axis (a line fitted to the heights of the
   points inside the top rim against their distance from the axis); the profile is smoothed with a Gaussian over neighbouring slices weighted by their
   standard errors, and the grasp point follows ``sim.objects.bottle.BottleSpec.grasp_point``:
   the narrowest radius of the 10 %–70 % band of the height, where radii within 0.5 mm of the
   minimum tie, the middle of the tied run around it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspchain.geometry import grasp_point as shared_grasp_point

SLICE_M = 0.0025
HUBER_K = 1.5
REJECT_SIGMAS = 4.0
MIN_SLICE_POINTS = 8
GRAZE = 0.3  # rays entering the circle with q / r below this (over 72 deg from the front) are left out


@dataclass(frozen=True)
class Circle:
    """A fitted circle: centre (2,), radius, robust RMS of the geometric residuals, points used."""

    centre: np.ndarray
    radius: float
    rms: float
    count: int


def _hyper(xy: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, float] | None:
    w = w / w.sum()
    m = w @ xy
    X, Y = xy[:, 0] - m[0], xy[:, 1] - m[1]
    Z = X * X + Y * Y
    M = np.stack([Z, X, Y, np.ones_like(X)], axis=1)
    Mw = (M * w[:, None]).T @ M
    Zm = float(w @ Z)
    N = np.array([[8 * Zm, 0, 0, 2], [0, 1, 0, 0], [0, 0, 1, 0], [2, 0, 0, 0]])
    try:
        ev, vec = np.linalg.eig(np.linalg.solve(N, Mw))
    except np.linalg.LinAlgError:
        return None
    ev, vec = np.real(ev), np.real(vec)
    pos = np.where(ev > 1e-15 * max(1.0, np.abs(ev).max()), ev, np.inf)
    i = int(np.argmin(pos))
    if not np.isfinite(pos[i]):
        i = int(np.argmin(np.abs(ev)))
    A = vec[:, i]
    if abs(A[0]) < 1e-14:
        return None
    c = np.array([-A[1] / (2 * A[0]), -A[2] / (2 * A[0])])
    disc = A[1] ** 2 + A[2] ** 2 - 4 * A[0] * A[3]
    if disc <= 0:
        return None
    return c + m, float(np.sqrt(disc) / (2 * abs(A[0])))


def _lmeds_start(xy: np.ndarray, fit, tries: int) -> np.ndarray:
    """Weights (0/1) of the inliers of the least-median-of-squares circle among ``fit`` and
    ``tries`` circles through random point triplets (seeded: same points, same result)."""
    rng = np.random.default_rng(len(xy))
    a, b, c = (xy[rng.integers(0, len(xy), tries)] for _ in range(3))
    # circumcircles of the triplets
    d = 2 * (a[:, 0] * (b[:, 1] - c[:, 1]) + b[:, 0] * (c[:, 1] - a[:, 1]) + c[:, 0] * (a[:, 1] - b[:, 1]))
    ok = np.abs(d) > 1e-12
    a, b, c, d = a[ok], b[ok], c[ok], d[ok]
    sa, sb, sc = (a * a).sum(1), (b * b).sum(1), (c * c).sum(1)
    centres = np.stack([sa * (b[:, 1] - c[:, 1]) + sb * (c[:, 1] - a[:, 1]) + sc * (a[:, 1] - b[:, 1]),
                        sa * (c[:, 0] - b[:, 0]) + sb * (a[:, 0] - c[:, 0]) + sc * (b[:, 0] - a[:, 0])], 1) / d[:, None]
    radii = np.linalg.norm(a - centres, axis=1)
    if fit is not None:
        centres = np.vstack([centres, fit[0][None]])
        radii = np.append(radii, fit[1])
    sample = xy[:: max(1, len(xy) // 300)]
    res = np.abs(np.linalg.norm(sample[None] - centres[:, None], axis=2) - radii[:, None])
    scores = np.median(res, axis=1)
    i = int(np.argmin(scores))
    full = np.abs(np.linalg.norm(xy - centres[i], axis=1) - radii[i])
    return (full <= 2.5 * 1.4826 * scores[i] + 1e-9).astype(float)


def fit_circle(xy: np.ndarray, iterations: int = 4, tries: int = 40) -> Circle | None:
    """Robust, essentially unbiased circle through 2-D points (n, 2) on a (partial) arc; None
    when fewer than 3 points or a degenerate (straight) set.

    A least-median-of-squares search over random triplets (RANSAC-like) picks the inliers,
    then the Hyper fit is iterated with Huber weights on the geometric residuals."""
    xy = np.asarray(xy, dtype=float)
    if len(xy) < 3:
        return None
    w = np.ones(len(xy))
    fit = _hyper(xy, w)
    if len(xy) >= 10 and tries:
        w = _lmeds_start(xy, fit, tries)
        if np.count_nonzero(w) >= 3:
            fit = _hyper(xy, w) or fit
    if fit is None:
        return None
    for _ in range(iterations):
        c, r = fit
        res = np.linalg.norm(xy - c, axis=1) - r
        s = max(1.4826 * float(np.median(np.abs(res))), 1e-6)
        a = np.abs(res)
        w = np.where(a <= HUBER_K * s, 1.0, HUBER_K * s / np.maximum(a, 1e-12))
        w[a > REJECT_SIGMAS * s] = 0.0
        if np.count_nonzero(w) < 3:
            break
        new = _hyper(xy, w)
        if new is None:
            break
        fit = new
    c, r = fit
    res = np.linalg.norm(xy - c, axis=1) - r
    rms = 1.4826 * float(np.median(np.abs(res)))
    return Circle(np.asarray(c), float(r), rms, int(np.count_nonzero(w)))


@dataclass(frozen=True)
class Revolution:
    """Axis position ``centre`` (2,) in table coordinates; ``heights`` (k,) slice centres and
    ``radii`` (k,) with standard errors ``radius_se``; ``rms`` the robust residual of the
    readings normalised by their noise (about 1 for a true body of revolution); ``height`` of
    the top and ``top_seen`` whether a top face was found (else ``height`` is that of the highest
    readings); ``inlier_fraction`` the share of readings the Huber weights keep."""

    centre: np.ndarray
    heights: np.ndarray
    radii: np.ndarray
    radius_se: np.ndarray
    rms: float
    height: float
    top_seen: bool
    inlier_fraction: float


def _huber(res: np.ndarray, scale: np.ndarray) -> np.ndarray:
    a = np.abs(res) / scale
    w = np.where(a <= HUBER_K, 1.0, HUBER_K / np.maximum(a, 1e-12))
    w[a > REJECT_SIGMAS] = 0.0
    return w


def _initial_centre(P: np.ndarray, min_height: float, zmax: float) -> np.ndarray | None:
    """Median of the circle centres fitted to three slabs of the lower body (below any neck)."""
    centres = []
    for lo, hi in ((0.1, 0.3), (0.3, 0.5), (0.5, 0.7)):
        a, b = min_height + lo * (zmax - min_height), min_height + hi * (zmax - min_height)
        s = (P[:, 2] >= a) & (P[:, 2] < b)
        if s.sum() >= 3 * MIN_SLICE_POINTS:
            c = fit_circle(P[s, :2][:: max(1, int(s.sum()) // 300)], iterations=2)
            if c is not None and c.radius < 0.3:
                centres.append(c.centre)
    if not centres:
        c = fit_circle(P[:, :2])
        if c is None:
            return None
        centres = [c.centre]
    return np.median(np.asarray(centres), axis=0)


def fit_revolution(points: np.ndarray, sigma: np.ndarray, camera: np.ndarray, min_height: float,
                   top_height: float | None = None, iterations: int = 10) -> Revolution | None:
    """Fit a vertical body of revolution to ``points`` (n, 3) in table coordinates.

    ``sigma`` (n,) is each reading's noise along its ray (m) and ``camera`` (3,) the optical
    centre in table coordinates; points below ``min_height`` are ignored; ``top_height``, when
    given, is the known top (else found from the top face).

    Each reading lies on its pixel's ray, known exactly; only its range along the ray is noisy.
    The residual is therefore taken along the ray: measured horizontal range minus the range at
    which the ray enters the fitted circle of its slice. It is linear in the noise and its
    Jacobian depends only on the ray and the parameters, so the fit has none of the
    errors-in-variables bias of a geometric circle fit to readings whose noise runs along the
    view (there the centre shifts towards the camera by about ``sigma^2 / r``: 1.3 mm for a
    30 mm radius and 4 mm of noise). Readings whose ray grazes the circle (where the range
    is ill-conditioned) are left out; slices are assigned by the height at the entry point."""
    sel = points[:, 2] >= min_height
    if sel.sum() < 30:
        return None
    P, S = points[sel], sigma[sel]
    zmax = float(np.quantile(P[:, 2], 0.995))
    centre = _initial_centre(P, min_height, zmax)
    if centre is None:
        return None
    top_seen = True
    if top_height is None:
        top_height, top_seen = _top_height(P, centre, zmax)
    body = P[:, 2] < top_height - 2.0 * np.maximum(S, 0.001)
    P, S = P[body], S[body]
    if len(P) < 30:
        return None
    cam = np.asarray(camera, dtype=float)
    rel = P - cam
    horiz = np.linalg.norm(rel[:, :2], axis=1)
    w2 = rel[:, :2] / np.maximum(horiz, 1e-9)[:, None]  # horizontal ray direction
    perp = np.c_[-w2[:, 1], w2[:, 0]]
    slope = rel[:, 2] / np.maximum(horiz, 1e-9)  # height change per metre of horizontal range
    t = horiz  # measured horizontal range
    st = np.maximum(S * horiz / np.linalg.norm(rel, axis=1), 1e-4)  # its noise
    n = max(int(np.ceil((top_height - min_height) / SLICE_M)), 1)

    def slices(h):
        return np.clip(((h - min_height) / SLICE_M).astype(np.int64), 0, n - 1)

    k = slices(P[:, 2])
    d = np.linalg.norm(P[:, :2] - centre, axis=1)
    r_k = np.bincount(k, weights=d, minlength=n) / np.maximum(np.bincount(k, minlength=n), 1)
    w = np.ones(len(P))
    for it in range(iterations):
        c_rel = centre - cam[:2]
        a = w2 @ c_rel  # range of the ray's closest approach to the axis
        m = perp @ c_rel  # signed distance of the ray from the axis
        rr = np.maximum(r_k[k], 1e-3)
        q2 = rr * rr - m * m
        ok = q2 > (GRAZE * rr) ** 2
        q = np.sqrt(np.maximum(q2, (GRAZE * rr) ** 2))
        t_entry = a - q
        e = t - t_entry
        w = _huber(e, st) * ok / (st * st)
        # joint Gauss-Newton step on (centre, radii) by the Schur complement of the diagonal
        # radius block: t_entry = a - q, d t/d r = -r/q, d t/d c = w2 + (m/q) perp
        jr = -rr / q
        jc = w2 + (m / q)[:, None] * perp
        D = np.bincount(k, weights=w * jr * jr, minlength=n)
        br = np.bincount(k, weights=w * jr * e, minlength=n)
        Acr = np.stack([np.bincount(k, weights=w * jr * jc[:, j], minlength=n) for j in (0, 1)])
        Dinv = np.where(D > 0, 1.0 / np.maximum(D, 1e-30), 0.0)
        A = (jc * w[:, None]).T @ jc - (Acr * Dinv) @ Acr.T
        b = (jc * w[:, None]).T @ e - (Acr * Dinv) @ br
        if np.linalg.cond(A) > 1e12:
            break
        step = np.linalg.solve(A, b)
        dr = Dinv * (br - Acr.T @ step)
        centre = centre + step
        r_k = r_k + dr
        # slices by the height where the ray enters the body
        k = np.where(ok, slices(cam[2] + slope * (t_entry + jc @ step + jr * dr[k])), k)
        if np.linalg.norm(step) < 5e-6 and np.abs(dr).max() < 5e-6 and it >= 2:
            break
    c_rel = centre - cam[:2]
    a, m = w2 @ c_rel, perp @ c_rel
    rr = np.maximum(r_k[k], 1e-3)
    q2 = rr * rr - m * m
    ok = q2 > (GRAZE * rr) ** 2
    q = np.sqrt(np.maximum(q2, (GRAZE * rr) ** 2))
    e = t - (a - q)
    hub = _huber(e, st) * ok
    w = hub / (st * st)
    jr = rr / q
    info = np.bincount(k, weights=w * jr * jr, minlength=n)
    counts = np.bincount(k, weights=(hub > 0).astype(float), minlength=n)
    chi = np.bincount(k, weights=hub * (e / st) ** 2, minlength=n) / np.maximum(counts, 1)
    se = np.sqrt(np.maximum(chi, 1.0) / np.maximum(info, 1e-30))
    good = (counts >= MIN_SLICE_POINTS) & (info > 0)
    if not good.any():
        return None
    heights = min_height + (np.arange(n) + 0.5) * SLICE_M
    rms = 1.4826 * float(np.median(np.abs(e[ok] / st[ok]))) if ok.any() else np.inf
    return Revolution(centre, heights[good], r_k[good], se[good], rms, float(top_height), top_seen,
                      float(np.mean(hub > 0)))


def _top_height(P: np.ndarray, centre: np.ndarray, zmax: float) -> tuple[float, bool]:
    """``(height, found)`` of the top face at the axis: a line ``h = H - s * rho`` fitted to the
    heights of the points above 85 % of the height that lie within 0.7 of the radius of the
    highest ring (flat caps give ``s = 0``, domed or conical ones their apex); ``zmax`` and
    False when no top face is seen."""
    d = np.linalg.norm(P[:, :2] - centre, axis=1)
    high = P[:, 2] > 0.85 * zmax
    if high.sum() < 5:
        return zmax, False
    ring = float(np.median(d[high]))
    cap = high & (d < 0.7 * ring)
    if cap.sum() < 8:
        return zmax, False
    rho, h = d[cap], P[cap, 2]
    A = np.c_[np.ones_like(rho), rho]
    coef = np.linalg.lstsq(A, h, rcond=None)[0]
    res = h - A @ coef
    keep = np.abs(res) < 3 * 1.4826 * np.median(np.abs(res)) + 1e-4
    if keep.sum() >= 8:
        coef = np.linalg.lstsq(A[keep], h[keep], rcond=None)[0]
    return (float(coef[0]) if coef[1] <= 0 else float(np.median(h))), True


def smooth_profile(heights: np.ndarray, radii: np.ndarray, se: np.ndarray, width_m: float = 0.001) -> np.ndarray:
    """Radii smoothed by a Gaussian of ``width_m`` over heights, weighted by ``1/se^2``."""
    dz = heights[:, None] - heights[None, :]
    w = np.exp(-0.5 * (dz / width_m) ** 2) / np.maximum(se, 1e-5)[None, :] ** 2
    return (w @ radii) / w.sum(axis=1)


def grasp_point(heights: np.ndarray, radii: np.ndarray, total_height: float) -> tuple[float, float]:
    """``(grasp_height, grasp_radius)`` of a measured profile by the shared rule
    (:func:`graspchain.geometry.grasp_point`, the one the dataset labels use)."""
    return shared_grasp_point(lambda z: np.interp(z, heights, radii), total_height)
