"""``analyse(rgb, depth, K, R=None, t=None) -> Analysis``: one RGBD image to objects and geometry.

Stages: back-projection (:mod:`perception.pointcloud`), table plane and noise model
(:mod:`perception.plane`), instances (:mod:`perception.instances`), the RGB/depth registration
check (:mod:`perception.alignment`: a line in ``warnings``), class
(:mod:`perception.classify`), then geometry (:mod:`perception.bottle`,
:mod:`perception.sheet`). Each object is a validated :mod:`perception.observations` dataclass
(:class:`~perception.observations.Bottle`, :class:`~perception.observations.Sheet`,
:class:`~perception.observations.Other`); :meth:`Analysis.to_json` (and :func:`perceive`) give
the JSON contract documented in ``docs/perception.md``; :func:`analyse` also keeps masks and
drawing geometry for the overlay.

Frames: with extrinsics (``x_cam = R x_world + t``, metres) every output is in the world frame
(z up; the table height comes from the fit, not from an assumption); without them, in the
OpenCV camera frame, and sheet yaws are measured about the table normal from the camera x axis
projected onto the table.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import cv2
import numpy as np

from graspchain.errors import FieldError, InputError
from perception.alignment import misalignment_warning
from perception.bottle import fit_revolution, grasp_point, smooth_profile
from perception.classify import SHEET_MAX_HEIGHT_M, classify, is_round, neck_ratio
from perception.instances import Segmentation, segment
from perception.observations import Bottle, Observation, Other, Sheet
from perception.plane import Plane, TableFrame, check_view, fit_table_plane
from perception.pointcloud import frame_to_camera, pixel_rays, project, ray_lengths
from perception.sheet import fit_sheet, thickness

PROFILE_STEP_M = 0.005
PLANE_STRIDE = 3
MAX_RADIUS_SMOOTHING_M = 0.004
HOLE_FRACTION = 0.05  # share of an object's pixels without depth above which it counts as cut  # the maximum of the raw profile is biased up by its noise
MIN_BODY_HEIGHT_M = 0.006
MIN_SHEET_AREA_M2 = 4e-4  # 2 x 2 cm: anything smaller is none of our objects
DECIMALS = 6


@dataclass
class Detection:
    """One object: what was perceived (``observation``), its image mask (H, W) bool and drawing
    geometry in the output frame (``axis_line`` (2, 3) base and top, ``grasp_ring`` (n, 3),
    ``corners`` (4, 3))."""

    observation: Observation
    mask: np.ndarray
    drawing: dict = field(default_factory=dict)


@dataclass
class Analysis:
    """Everything :func:`analyse` found; :meth:`to_json` is the ``infer`` output."""

    frame: str
    detections: list[Detection]
    plane: Plane
    table: TableFrame
    segmentation: Segmentation
    K: np.ndarray
    R: np.ndarray | None
    t: np.ndarray | None
    warnings: list[str] = field(default_factory=list)

    @property
    def objects(self) -> list[Observation]:
        """The perceived objects, numbered from left to right in the image (their ``id``)."""
        return [d.observation for d in self.detections]

    def to_json(self) -> dict:
        """``{"frame", "objects"}``, plus ``"warnings"`` (one line each) only when there are any."""
        out = {"frame": self.frame, "objects": [d.observation.to_json() for d in self.detections]}
        if self.warnings:
            out["warnings"] = list(self.warnings)
        return out

    def to_pixels(self, points_out: np.ndarray) -> np.ndarray:
        """Pixel coordinates (n, 2) of output-frame points (n, 3)."""
        return project(frame_to_camera(points_out, self.R, self.t), self.K)


def _check_inputs(rgb, depth, K, R, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rgb = np.asarray(rgb)
    depth = np.asarray(depth)
    K = np.asarray(K, dtype=float)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise InputError(f"rgb: expected an (H, W, 3) uint8 array, got {rgb.shape} {rgb.dtype}")
    if depth.shape != rgb.shape[:2]:
        raise InputError(f"depth: expected shape {rgb.shape[:2]} (the RGB image's), got {depth.shape}")
    depth = depth.astype(np.float32)
    if not np.all(np.isfinite(depth)) or (depth < 0).any():
        raise InputError("depth: expected finite, non-negative metres (0 = no reading)")
    if not depth.any():
        raise InputError("depth: no valid reading (all pixels are 0)")
    if K.shape != (3, 3) or not np.all(np.isfinite(K)) or not (K[0, 0] > 0 and K[1, 1] > 0):
        raise InputError("K: expected a finite 3x3 intrinsics matrix with positive focal lengths")
    if (R is None) != (t is None):
        raise InputError("extrinsics: expected both R and t, or neither")
    return rgb, depth, K


def _round(v) -> list | float:
    if np.ndim(v) == 0:
        return round(float(v), DECIMALS)
    return [round(float(x), DECIMALS) for x in np.ravel(v)]


def _yaw_out(table: TableFrame, yaw_table: float, world: bool) -> float:
    if not world:
        return yaw_table
    d = table.direction_from_table([np.cos(yaw_table), np.sin(yaw_table), 0.0])
    yaw = float(np.arctan2(d[1], d[0]))
    return (yaw + np.pi / 2) % np.pi - np.pi / 2


def perceive(rgb, depth, K, R=None, t=None) -> dict:
    """The ``infer`` JSON (see ``docs/perception.md``) of one RGBD image: ``rgb`` (H, W, 3)
    uint8, ``depth`` (H, W) metres (0 = no reading), ``K`` (3, 3) and optional world-to-camera
    ``R`` (3, 3), ``t`` (3,) metres (``x_cam = R x_world + t``)."""
    return analyse(rgb, depth, K, R, t).to_json()


def analyse(rgb, depth, K, R=None, t=None, seed: int = 0) -> Analysis:
    """Run the pipeline on ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) metres (0 = no reading),
    intrinsics ``K`` (3, 3) and optional world-to-camera ``R`` (3, 3), ``t`` (3,) metres."""
    rgb, depth, K = _check_inputs(rgb, depth, K, R, t)
    world = R is not None
    if world:
        R = np.asarray(R, dtype=float)
        t = np.asarray(t, dtype=float).reshape(3)
    H, W = depth.shape
    rays = pixel_rays(K, W, H)
    rot = R if world else np.eye(3)  # camera ray r -> output frame R^T r, i.e. r @ R
    cam_out = -R.T @ t if world else np.zeros(3)
    # the plane from every third row and column
    d2 = depth[::PLANE_STRIDE, ::PLANE_STRIDE]
    v2 = d2 > 0
    r2 = rays[::PLANE_STRIDE, ::PLANE_STRIDE][v2] @ rot.astype(np.float32)
    pts2 = cam_out.astype(np.float32) + r2 * d2[v2][:, None]
    up = np.array([0.0, 0.0, 1.0]) if world else None
    plane = fit_table_plane(pts2, r2, d2[v2], cam_out, up, np.random.default_rng(seed))
    check_view(plane, cam_out, rot.T[2] if world else np.array([0.0, 0.0, 1.0]))
    table = TableFrame.from_plane(plane)
    # pixel rays and camera centre in table coordinates: a point is cam_tab + depth * ray
    M = (rot @ table.basis.T).astype(np.float32)
    rays_tab = rays @ M
    cam_tab = table.to_table(cam_out[None])[0].astype(np.float32)
    depth_f = cv2.medianBlur(depth, 5)
    h_f = cam_tab[2] + depth_f * rays_tab[..., 2]
    flat_rays = rays_tab.reshape(-1, 3)
    flat_df = depth_f.ravel()

    def xy_of(idx):
        return cam_tab[:2] + flat_df[idx, None] * flat_rays[idx, :2]

    seg = segment(rgb, depth_f, h_f, xy_of, plane)
    analysis = Analysis("world" if world else "camera", [], plane, table, seg, K, R, t)
    warning = misalignment_warning(rgb, seg.raised)
    if warning:
        analysis.warnings.append(warning)
    scene = _Scene(depth=depth, valid=depth > 0, rays_tab=rays_tab, ray_len=ray_lengths(K, W, H),
                   cam_tab=cam_tab, plane=plane, table=table, seg=seg, K=K, world=world, analysis=analysis)
    flat = seg.labels.ravel()
    order = np.argsort(flat, kind="stable")
    bounds = np.searchsorted(flat[order], np.arange(seg.count + 2))
    found = []
    for k in range(1, seg.count + 1):
        idx = np.sort(order[bounds[k]:bounds[k + 1]])
        try:
            det = _describe(scene, seg.labels == k, idx)
        except FieldError:  # a degenerate fit (non-finite or non-positive geometry) is dropped, not reported
            det = None
        if det is not None:
            found.append((float(np.mean(idx % W)), det))
    found.sort(key=lambda fd: fd[0])
    for i, (_, det) in enumerate(found):
        det.observation = dataclasses.replace(det.observation, id=i)
        analysis.detections.append(det)
    return analysis


@dataclass
class _Scene:
    """What every object's description needs: raw depth and validity (H, W), pixel rays in table
    coordinates (H, W, 3) and their lengths (H, W) in the camera, the camera centre in table
    coordinates (3,), the plane and table frame, the segmentation and the camera."""

    depth: np.ndarray
    valid: np.ndarray
    rays_tab: np.ndarray
    ray_len: np.ndarray
    cam_tab: np.ndarray
    plane: Plane
    table: TableFrame
    seg: Segmentation
    K: np.ndarray
    world: bool
    analysis: Analysis

    def points(self, idx: np.ndarray) -> np.ndarray:
        """Table coordinates (n, 3) of the raw readings at flat pixel indices ``idx``."""
        return (self.cam_tab + self.depth.ravel()[idx, None] * self.rays_tab.reshape(-1, 3)[idx]).astype(float)

    def height_noise(self, idx: np.ndarray) -> np.ndarray:
        """Noise (m) of the raw heights at flat pixel indices ``idx``."""
        ray = self.rays_tab.reshape(-1, 3)[idx]
        return self.plane.depth_noise(self.depth.ravel()[idx].astype(float)) * np.abs(ray[:, 2])

    def to_pixels_table(self, p: np.ndarray) -> np.ndarray:
        return self.analysis.to_pixels(self.table.from_table(p))


def _describe(sc: _Scene, mask: np.ndarray, idx: np.ndarray) -> Detection | None:
    table, plane = sc.table, sc.plane
    pix = idx[sc.valid.ravel()[idx]]
    P = sc.points(pix)
    border = bool(mask[0].any() or mask[-1].any() or mask[:, 0].any() or mask[:, -1].any())
    # part of the object without depth (nearer than the sensor's range): like a cut, its top
    # may be missing from the readings
    holes = 1.0 - len(pix) / max(len(idx), 1)
    cut = border or holes > HOLE_FRACTION
    penalty = 0.5 if cut else 1.0
    top = float(np.quantile(P[:, 2], 0.98)) if len(P) else 0.0
    rays = sc.rays_tab.reshape(-1, 3)[pix].astype(float)
    ray_len = sc.ray_len.ravel()[pix].astype(float)
    depth = sc.depth.ravel()[pix].astype(float)
    sigma_ray = plane.depth_noise(depth) * ray_len  # noise along the ray (m)
    sigma_h = sigma_ray * np.abs(rays[:, 2]) / ray_len
    if top < SHEET_MAX_HEIGHT_M:
        return _sheet(sc, mask, penalty)
    min_h = max(MIN_BODY_HEIGHT_M, 3.0 * float(np.median(sigma_h)))
    rev = fit_revolution(P, sigma_ray, sc.cam_tab.astype(float), min_h)
    cls = classify(top, rev, cut)
    if cls == "bottle":
        r_s = smooth_profile(rev.heights, rev.radii, rev.radius_se)
        r_max = float(smooth_profile(rev.heights, rev.radii, rev.radius_se, MAX_RADIUS_SMOOTHING_M).max())
        hg, rg = grasp_point(rev.heights, r_s, rev.height)
        steps = np.arange(np.ceil(rev.heights[0] / PROFILE_STEP_M), np.floor(rev.heights[-1] / PROFILE_STEP_M) + 1)
        zs = steps * PROFILE_STEP_M
        profile = [[round(float(z), DECIMALS), round(float(r), DECIMALS)]
                   for z, r in zip(zs, np.interp(zs, rev.heights, r_s))]
        base = table.from_table([*rev.centre, 0.0])
        score = penalty * rev.inlier_fraction * (1.0 if neck_ratio(rev) < 0.6 else 0.8)
        obs = Bottle(id=0, score=round(float(score), 3), position_m=_round(base), axis=_round(plane.normal),
                     height_m=_round(rev.height), max_radius_m=_round(r_max), grasp_radius_m=_round(rg),
                     grasp_height_m=_round(hg), radius_profile_m=profile)
        ang = np.linspace(0, 2 * np.pi, 33)
        ring = np.c_[rev.centre[0] + rg * np.cos(ang), rev.centre[1] + rg * np.sin(ang), np.full(33, hg)]
        drawing = {"axis_line": table.from_table([[*rev.centre, 0.0], [*rev.centre, rev.height]]),
                   "grasp_ring": table.from_table(ring)}
        return Detection(obs, mask, drawing)
    if is_round(rev):
        centre = rev.centre
    else:  # a box: the middle of its top face
        high = P[:, 2] > top - max(0.005, 3.0 * float(np.median(sigma_h)))
        centre = np.median(P[high, :2], axis=0) if high.sum() >= 10 else np.median(P[:, :2], axis=0)
    return Detection(Other(id=0, position_m=_round(table.from_table([*centre, 0.0]))), mask, {})


def _sheet(sc: _Scene, mask: np.ndarray, penalty: float) -> Detection | None:
    table = sc.table
    thick, bound = thickness(mask, sc.seg.table, sc.valid, lambda i: sc.points(i)[:, 2], sc.height_noise)
    top = 0.0 if bound else thick
    fit = fit_sheet(mask, sc.rays_tab, sc.cam_tab.astype(float), top, sc.to_pixels_table)
    if fit is None or fit.length * fit.width < MIN_SHEET_AREA_M2:
        return None
    centre = table.from_table([*fit.centre, top / 2])
    obs = Sheet(id=0, score=round(penalty * fit.fill, 3), center_m=_round(centre),
                yaw_rad=_round(_yaw_out(table, fit.yaw, sc.world)), size_m=_round([fit.length, fit.width, thick]),
                thickness_is_upper_bound=bound)
    corners = table.from_table(np.c_[fit.corners, np.full(4, top)])
    return Detection(obs, mask, {"corners": corners})
