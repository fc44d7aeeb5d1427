"""Object instances: pixels raised above the table plane, plus pixels on it whose colour is not
the table's (thin sheets below the depth noise), split at depth discontinuities and merged when
their footprints on the table touch or when they are two pieces of one object seen around an
occluder; regions without depth next to an instance (nearer than the sensor's range) join it by
colour.

Why this works on table scenes: objects rest on the table with gaps between their footprints,
so two objects that touch in the image overlap only by occlusion, which leaves a depth jump of
at least the gap along the viewing ray; two pieces of one object seen around an occluder either
project onto touching footprints or face each other across the nearer occluder in the image. The table's colour is modelled as one chromaticity (its
textures and the light only change brightness) and a brightness range; a pixel differs
from it when its chromaticity is off by more than the table's own spread, or it is brighter than
the range. A pixel darker than the range with the table's chromaticity is the table in a shadow:
a shadow takes away the direct light, which dims all channels alike (and an exposure gain or
gamma keeps a uniform dimming uniform), while a sheet has its own albedo. Such a dark region still
counts when its median height is clearly above the table (a dark sheet of the table's hue, thick
enough for the depth to tell; a shadow has no height).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from perception.plane import Plane

RAISED_SIGMAS = 3.0  # a pixel is raised when its smoothed height exceeds this many noise sigmas
MIN_RAISED_M = 0.003
SMOOTHING = 0.45  # noise of the 5x5 median over that of one reading (0.3–0.65 measured on tables)
JUMP_M = 0.008  # depth discontinuity: at least this, plus 3 sigmas of the smoothed difference
CHROMA_MIN = 0.008  # chromaticity distance (r, g over r + g + b) that always counts as the same
CHROMA_GREY = 4.0  # ... and, times the brightness (grey levels), the smallest difference that counts
CHROMA_SIGMAS = 6.0
BRIGHT_MARGIN = 0.07  # relative brightness difference that always counts as the same
BRIGHT_SIGMAS = 3.5
MIN_PIXELS = 60
MERGE_GAP_M = 0.006
MERGE_MIN_CELLS = 3
MAX_OBJECT_M = 0.15  # footprint diagonal above which two pieces are two objects
MIN_HOLE_PIXELS = 30
HOLE_CHROMA = 0.03  # chromaticity distance (r, g over r + g + b)
HOLE_SHARE = 0.2  # least share of a hole's border along the instance (the far floor beyond the range: 0.1)
GRID_M = 0.004
DARK_MIN_M = 0.0005  # a shadow-like region this far above the table (median) is a sheet
DARK_SIGMAS = 4.0


@dataclass
class Segmentation:
    """``labels`` (H, W) int32: 0 background, 1..n instances; ``raised`` and ``colour`` the
    (H, W) bool candidate masks from depth and from colour; ``table`` the pixels taken as bare
    table for the colour model."""

    labels: np.ndarray
    count: int
    raised: np.ndarray
    colour: np.ndarray
    table: np.ndarray


def colour_mask(rgb: np.ndarray, table_px: np.ndarray, candidates: np.ndarray) -> np.ndarray:
    """Pixels of ``candidates`` whose colour differs from the table pixels ``table_px``.

    The statistics are medians and median deviations, so sheets lying among the table pixels
    (a few per cent of them) do not widen the model."""
    f = rgb.astype(np.float32)
    bright = f.sum(axis=2) + 3.0
    ys, xs = np.nonzero(table_px[::3, ::3])
    if len(ys) < 100:
        return np.zeros(rgb.shape[:2], dtype=bool)
    tf = f[3 * ys, 3 * xs]
    tb = bright[3 * ys, 3 * xs]
    tc = tf[:, :2] / tb[:, None]
    c0 = np.median(tc, axis=0)
    # chromaticity error times brightness is about the 8-bit quantisation, in grey levels
    spread = 1.4826 * float(np.median(np.linalg.norm(tc - c0, axis=1) * tb))
    b0 = float(np.median(tb))
    b_spread = 1.4826 * float(np.median(np.abs(tb - b0))) / b0
    # |chroma - c0| * brightness without dividing: (r, g) - c0 * (r + g + b + 3)
    dr = f[..., 0] - c0[0] * bright
    dg = f[..., 1] - c0[1] * bright
    dist_b = np.sqrt(dr * dr + dg * dg)
    tol_b = max(BRIGHT_MARGIN, BRIGHT_SIGMAS * b_spread)
    off = (dist_b > max(CHROMA_GREY, CHROMA_SIGMAS * spread)) & (dist_b > CHROMA_MIN * bright)
    # darker with the table's chromaticity is the table in a shadow (it dims all channels alike)
    dark = ~off & (b0 - bright > tol_b * b0)
    off |= bright - b0 > tol_b * b0
    return off & candidates, dark & candidates


def raised_dark(dark: np.ndarray, h_f: np.ndarray, sigma_f: np.ndarray) -> np.ndarray:
    """Regions of ``dark`` (shadow-like: darker, with the table's chromaticity) whose median
    smoothed height is clearly above the table: a dark sheet of the table's hue, not a shadow."""
    n, comp = cv2.connectedComponents(
        cv2.morphologyEx(dark.astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8)), connectivity=4)
    out = np.zeros(dark.shape, dtype=bool)
    if n <= 1:
        return out
    flat = comp.ravel()
    sizes = np.bincount(flat, minlength=n)
    for c in np.flatnonzero(sizes >= MIN_PIXELS):
        if c == 0:
            continue
        m = comp == c
        # the 5x5 median correlates readings over about 25 pixels
        se = 1.2533 * float(np.median(sigma_f[m])) * 5.0 / np.sqrt(sizes[c])
        if float(np.median(h_f[m])) > max(DARK_MIN_M, DARK_SIGMAS * se):
            out |= m
    return out


def depth_edges(depth_f: np.ndarray, sigma_f: np.ndarray) -> np.ndarray:
    """Pixels next to a depth discontinuity of the smoothed depth (either side)."""
    tol = JUMP_M + 3.0 * np.sqrt(2.0) * sigma_f
    edge = np.zeros(depth_f.shape, dtype=bool)
    for axis in (0, 1):
        diff = np.abs(np.diff(depth_f, axis=axis)) > (tol[:-1] if axis == 0 else tol[:, :-1])
        if axis == 0:
            edge[:-1] |= diff
            edge[1:] |= diff
        else:
            edge[:, :-1] |= diff
            edge[:, 1:] |= diff
    return edge


def _grow(labels: np.ndarray, allowed: np.ndarray, depth_f: np.ndarray, tol: np.ndarray, steps: int) -> np.ndarray:
    """Give ``allowed`` unlabelled pixels the label of a 4-neighbour at a similar depth."""
    out = labels.copy()
    for _ in range(steps):
        todo = allowed & (out == 0)
        if not todo.any():
            break
        for dy, dx in ((0, 1), (0, -1), (1, 0), (-1, 0)):
            nb = np.roll(out, (dy, dx), axis=(0, 1))
            nd = np.roll(depth_f, (dy, dx), axis=(0, 1))
            ok = todo & (nb > 0) & (np.abs(nd - depth_f) < tol)
            out[ok] = nb[ok]
            todo &= ~ok
    return out


def _cells(xy: np.ndarray) -> np.ndarray:
    c = np.floor(xy / GRID_M).astype(np.int64)
    return np.unique((c[:, 0] << 32) + c[:, 1])


def _footprint_merge(labels: np.ndarray, count: int, xy_of) -> tuple[np.ndarray, int]:
    """Merge instances whose table-plane footprints (cells of :data:`GRID_M`) share at least
    :data:`MERGE_MIN_CELLS` cells once grown by :data:`MERGE_GAP_M`."""
    if count < 2:
        return labels, count
    flat = labels.ravel()
    order = np.argsort(flat, kind="stable")
    bounds = np.searchsorted(flat[order], np.arange(count + 2))
    cells = {k: _cells(xy_of(order[bounds[k]:bounds[k + 1]])) for k in range(1, count + 1)}
    reach = int(np.ceil(MERGE_GAP_M / GRID_M))
    offsets = np.array([(dx << 32) + dy for dx in range(-reach, reach + 1) for dy in range(-reach, reach + 1)],
                       dtype=np.int64)
    parent = list(range(count + 1))

    def find(a):
        while parent[a] != a:
            a = parent[a]
        return a

    for a in range(1, count + 1):
        grown = np.unique((cells[a][:, None] + offsets[None, :]).ravel())
        for b in range(a + 1, count + 1):
            if np.count_nonzero(np.isin(cells[b], grown, assume_unique=True)) >= MERGE_MIN_CELLS:
                parent[find(b)] = find(a)
    return _remap(labels, count, find)


def _remap(labels: np.ndarray, count: int, find) -> tuple[np.ndarray, int]:
    roots = sorted({find(k) for k in range(1, count + 1)})
    if len(roots) == count:
        return labels, count
    remap = np.zeros(count + 1, dtype=np.int32)
    for k in range(1, count + 1):
        remap[k] = roots.index(find(k)) + 1
    return remap[labels], len(roots)


def _bridge_merge(labels: np.ndarray, count: int, depth_f: np.ndarray, xy_of) -> tuple[np.ndarray, int]:
    """Merge two pieces of one object seen on both sides of a nearer occluder: the image
    segment between their closest pixels runs only over nearer instances, and together they
    fit in :data:`MAX_OBJECT_M` on the table."""
    if count < 3:  # two pieces and an occluder at least
        return labels, count
    H, W = labels.shape
    flat = labels.ravel()
    order = np.argsort(flat, kind="stable")
    bounds = np.searchsorted(flat[order], np.arange(count + 2))
    info = {}
    for k in range(1, count + 1):
        idx = order[bounds[k]:bounds[k + 1]]
        xy = xy_of(idx)
        d = depth_f.ravel()[idx]
        info[k] = (idx[:: max(1, len(idx) // 300)], xy.min(axis=0), xy.max(axis=0), float(np.median(d[d > 0])))
    parent = list(range(count + 1))

    def find(a):
        while parent[a] != a:
            a = parent[a]
        return a

    for a in range(1, count + 1):
        for b in range(a + 1, count + 1):
            ia, lo_a, hi_a, za = info[a]
            ib, lo_b, hi_b, zb = info[b]
            extent = np.maximum(hi_a, hi_b) - np.minimum(lo_a, lo_b)
            if np.hypot(*extent) > MAX_OBJECT_M:
                continue
            pa = np.c_[ia % W, ia // W].astype(float)
            pb = np.c_[ib % W, ib // W].astype(float)
            dist = ((pa[:, None] - pb[None]) ** 2).sum(axis=2)
            i, j = np.unravel_index(int(np.argmin(dist)), dist.shape)
            steps = int(np.ceil(np.sqrt(dist[i, j])))
            if steps < 2:
                continue
            f = np.linspace(0, 1, steps + 1)[1:-1]
            line = np.round(pa[i][None] + f[:, None] * (pb[j] - pa[i])[None]).astype(int)
            lab = labels[line[:, 1], line[:, 0]]
            dep = depth_f[line[:, 1], line[:, 0]]
            nearer = (lab > 0) & (lab != a) & (lab != b) & (dep > 0) & (dep < min(za, zb) - JUMP_M)
            own = (lab == a) | (lab == b)
            if nearer.any() and np.mean(nearer | own) >= 0.9:
                parent[find(b)] = find(a)
    return _remap(labels, count, find)


def _fill_holes(labels: np.ndarray, count: int, rgb: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Extend instances into the regions without depth next to them (a surface nearer than the
    sensor's minimum range, a dark or shiny one).

    Of the instances a connected no-depth region touches along at least :data:`HOLE_SHARE` of
    its border, the one with the longest shared border whose pixels along it have the region's
    median chromaticity (within :data:`HOLE_CHROMA`; shading and highlights change brightness,
    the white light keeps chromaticity) gives its label to the region's pixels of that
    chromaticity, and to what is left of the region once enclosed by the grown instance."""
    if count == 0:
        return labels
    n, comp = cv2.connectedComponents((~valid).astype(np.uint8), connectivity=8)
    if n <= 1:
        return labels
    sizes = np.bincount(comp.ravel(), minlength=n)
    out = labels.copy()
    f = rgb.astype(np.float32)
    chroma = f[..., :2] / (f.sum(axis=2, keepdims=True) + 3.0)
    for c in np.flatnonzero(sizes >= MIN_HOLE_PIXELS):
        if c == 0:
            continue
        ys, xs = np.nonzero(comp == c)
        y0, y1, x0, x1 = max(ys.min() - 1, 0), ys.max() + 2, max(xs.min() - 1, 0), xs.max() + 2
        region = comp[y0:y1, x0:x1] == c
        ring = cv2.dilate(region.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool) & ~region
        lab = out[y0:y1, x0:x1]
        near = lab[ring]
        touching, shared = np.unique(near[near > 0], return_counts=True)
        sub = chroma[y0:y1, x0:x1]
        mid = np.median(sub[region], axis=0)
        best = None
        for k, length in sorted(zip(touching, shared), key=lambda ks: -ks[1]):
            if length < HOLE_SHARE * ring.sum():
                break
            ref = np.median(sub[ring & (lab == k)], axis=0)
            if np.linalg.norm(mid - ref) <= HOLE_CHROMA:
                best = (int(k), ref)
                break
        if best is None:
            continue
        k, ref = best
        grown = (lab == k) | (region & (np.linalg.norm(sub - ref, axis=2) <= HOLE_CHROMA))
        # what is left of the region and enclosed by the grown instance (highlights, a cap)
        rest = region & ~grown
        m, parts = cv2.connectedComponents(rest.astype(np.uint8), connectivity=4)
        for j in range(1, m):
            part = parts == j
            border = cv2.dilate(part.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool) & ~part
            if grown[border].mean() >= 0.9:
                grown |= part
        lab[grown & region] = k
    return out


def segment(rgb: np.ndarray, depth_f: np.ndarray, h_f: np.ndarray, xy_of, plane: Plane) -> Segmentation:
    """Instances from the RGB image, the 5x5-median depth ``depth_f`` ((H, W) m, 0 = none), its
    heights above the table ``h_f`` (H, W) and ``xy_of(flat pixel indices) -> (n, 2)``, the
    table coordinates of those pixels' smoothed points."""
    valid = depth_f > 0
    sigma_f = SMOOTHING * plane.depth_noise(depth_f)
    h = h_f
    thr = np.maximum(MIN_RAISED_M, RAISED_SIGMAS * sigma_f)
    raised = valid & (h > thr)
    near_table = valid & (np.abs(h) <= thr)
    grown = cv2.dilate(raised.astype(np.uint8), np.ones((7, 7), np.uint8)).astype(bool)
    table_px = near_table & ~grown
    colour, dark = colour_mask(rgb, table_px, near_table)
    colour |= raised_dark(dark, h, sigma_f)
    # open and close together with the raised pixels: a one-pixel strip of colour along a raised
    # region (the side faces and far edges of a thick sheet) is part of it, not noise
    cand = cv2.morphologyEx((colour | raised).astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    cand = cv2.morphologyEx(cand, cv2.MORPH_CLOSE, np.ones((5, 5), np.uint8)).astype(bool)
    cand = (cand & (colour | near_table)) | raised
    colour = cand & ~raised
    edges = depth_edges(depth_f, sigma_f)
    core = cand & ~edges
    count, labels = cv2.connectedComponents(core.astype(np.uint8), connectivity=4)
    labels = labels.astype(np.int32)
    ys, xs = np.nonzero(cand)
    if len(ys):
        y0, y1, x0, x1 = max(ys.min() - 1, 0), ys.max() + 2, max(xs.min() - 1, 0), xs.max() + 2
        tol = JUMP_M + 3.0 * np.sqrt(2.0) * sigma_f[y0:y1, x0:x1]
        labels[y0:y1, x0:x1] = _grow(labels[y0:y1, x0:x1], cand[y0:y1, x0:x1], depth_f[y0:y1, x0:x1], tol, 3)
    sizes = np.bincount(labels.ravel(), minlength=count)
    keep = sizes >= MIN_PIXELS
    keep[0] = False
    remap = np.zeros(count, dtype=np.int32)
    remap[keep] = np.arange(1, keep.sum() + 1)
    labels = remap[labels]
    count = int(keep.sum())
    labels, count = _footprint_merge(labels, count, xy_of)
    labels, count = _bridge_merge(labels, count, depth_f, xy_of)
    labels = _fill_holes(labels, count, rgb, valid)
    return Segmentation(labels, count, raised, colour, table_px)
