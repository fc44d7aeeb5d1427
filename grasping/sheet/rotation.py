"""Rotation manipulation by safe Bayesian optimisation (seed 003, Sec. III-C, Algorithm 1).

One exploring trial at grasp point ``a = [y, z]`` (metres; ``y`` along the object from its left
end in the side image, ``z`` down from its top edge): the object is set up standing in the open
gripper (:class:`sim.tasks.rotation.RotationScene`), the side camera measures the object's
extent, the gripper grasps at ``a``, loosens and stops (one camera frame, ``latency_s``, after)
the side image shows a rotation above ``onset_deg``; once it has settled the rotation angle
``theta`` is measured from the side image and ``J = 90 - |90 - theta|`` (eq. 11) is returned. When
the side images show the object sliding against the pinch (the pinched object point, carried
with the silhouette, has moved more than ``slip_stop_m`` away from the pinch) the gripper closes
again at once and the trial goes on from there (``caught``). An object whose silhouette no
longer comes within 15 mm of the grasp point has dropped out of the grasp: ``J = 0`` ("no
rotation, which indicates falling down").

Everything the optimiser sees comes from side images; the simulator's ground truth is read only
to count falls and to report the true angle next to the measured one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspchain.config import require
from grasping.sheet.rotation_domain import initial_grasp_point, rotation_criterion, rotation_domain, rotation_stop
from learning.safeopt import NoSafePointError, SafeBayesianOptimizer, run_safe_bo
from perception.side_view import AngleTracker, SideView, carried_point, measure
from sim.objects.primitives import SheetSpec
from sim.tasks.rotation import RotationConfig, RotationScene


@dataclass(frozen=True)
class SafeBOSettings:
    """Algorithm 1's constants. ``beta`` multiplies sigma in the bounds (the seed: 60 as printed);
    ``lengthscale_m`` is b (the seed: 7.07 mm); ``signal_std`` the prior std of J in degrees;
    ``noise_std`` the observation noise sigma_w (the seed: 0.05). ``set_down_window_deg``: a trial
    whose angle misses 90 by 5 to this many degrees is set on the table (the seed's finish,
    :func:`set_down_on_table`); ``None`` turns that off (the rotation alone must meet the stop rule)."""

    beta: float = 2.0
    lengthscale_m: float = 0.00707
    signal_std: float = 30.0
    noise_std: float = 0.05
    max_trials: int = 10
    onset_deg: float = 2.0
    set_down_window_deg: float | None = 20.0

    def __post_init__(self) -> None:
        if self.set_down_window_deg is not None:
            require(5.0 < self.set_down_window_deg <= 45.0, "set_down_window_deg",
                    "an angle in (5, 45] degrees or None", self.set_down_window_deg)
        require(self.beta > 0, "beta", "a positive number", self.beta)
        require(self.lengthscale_m > 0, "lengthscale_m", "a positive length in m", self.lengthscale_m)
        require(self.max_trials >= 1, "max_trials", "a positive integer", self.max_trials)


@dataclass(frozen=True)
class Extent:
    """The object in the grasp plane from a side image (world metres): x of its left and right
    ends, z of its top and bottom, and the silhouette centroid (x, z)."""

    left_x: float
    right_x: float
    top_z: float
    bottom_z: float
    centroid: tuple[float, float]


def _plane_point(camera, u: float, v: float, plane_y: float) -> np.ndarray:
    K = camera.intrinsics.K
    ray = camera.R.T @ np.linalg.solve(K, [u, v, 1.0])
    C = camera.position
    s = (plane_y - C[1]) / ray[1]
    return C + s * ray


def extent_from_view(view: SideView, camera, plane_y: float) -> Extent:
    """Back-project the silhouette's bounding box and centroid onto the grasp plane ``y = plane_y``."""
    u0, v0, u1, v1 = view.bbox_px
    corners = np.array([_plane_point(camera, u0, v0, plane_y), _plane_point(camera, u1, v1, plane_y)])
    c = _plane_point(camera, *view.centroid_px, plane_y)
    return Extent(left_x=float(corners[:, 0].min()), right_x=float(corners[:, 0].max()),
                  top_z=float(corners[:, 2].max()), bottom_z=float(corners[:, 2].min()),
                  centroid=(float(c[0]), float(c[2])))


def first_point(extent: Extent, domain=None) -> np.ndarray:
    """Eqs. (18)-(19) in domain coordinates: ``y_c`` the centroid from the left end, ``z_c`` from
    the top edge, ``l_1``/``l_2`` the extents left/right of the centroid."""
    domain = domain or rotation_domain()
    y_c = extent.centroid[0] - extent.left_x
    z_c = extent.top_z - extent.centroid[1]
    return initial_grasp_point(y_c, z_c, y_c, extent.right_x - extent.centroid[0], domain)


@dataclass(frozen=True)
class RotationTrial:
    """One exploring trial: grasp point ``a`` (m), measured ``theta_deg`` and ``J``, the true
    rotation (deg, ground truth), whether the object fell (ground truth, for counting), the grasp
    depth used, the actuator force when the rotation was seen to start (N), how far the object
    slid against the pinch (ground truth, m), whether the side images showed it sliding (``caught``:
    the gripper then closed again at once) and the largest slide they showed (m on the grasp plane)."""

    a: tuple[float, float]
    theta_deg: float
    J: float
    true_theta_deg: float
    fallen: bool
    depth_used_m: float
    onset_force_n: float = 0.0
    slip_m: float = 0.0
    caught: bool = False
    image_slip_m: float = 0.0
    set_down: bool = False
    set_down_theta_deg: float = 0.0
    true_set_down_theta_deg: float = 0.0

    @property
    def completed(self) -> bool:
        """The manipulation reached its goal: the rotation itself gave ``|J - 90| < 5``, or the set-down
        on the table (:func:`set_down_on_table`) left the measured angle within 5 degrees of 90."""
        return bool(_STOP(self.J) or (self.set_down and _STOP(90.0 - abs(90.0 - self.set_down_theta_deg))))


_STOP = rotation_stop()  # |J - 90| < 5
TABLE_TOP_Z_M = 0.0  # the workcell's table top (sim.world.TableConfig: top at z = 0)


def lowest_point_z(extent: Extent, pinch_xz, theta_rad: float) -> float:
    """World z (m) of the object's lowest corner after a rotation by ``|theta_rad|`` about the pinch
    ``(x, z)`` (m, grasp plane), in the sense that lowers its centroid (gravity turned it).

    The object is the rectangle of ``extent`` (measured standing, before the grasp)."""
    px, pz = float(pinch_xz[0]), float(pinch_xz[1])
    corners = np.array([[extent.left_x, extent.top_z], [extent.right_x, extent.top_z],
                        [extent.left_x, extent.bottom_z], [extent.right_x, extent.bottom_z]]) - [px, pz]
    centroid = np.asarray(extent.centroid) - [px, pz]
    best = None
    for sign in (1.0, -1.0):
        c, s = np.cos(sign * abs(theta_rad)), np.sin(sign * abs(theta_rad))
        R = np.array([[c, -s], [s, c]])
        cz = (R @ centroid)[1]
        if best is None or cz < best[0]:
            best = (cz, float(np.min((corners @ R.T)[:, 1])))
    return pz + best[1]


def set_down_on_table(scene: RotationScene, gap_m: float, force_n: float, approach_m: float = 0.002,
                      press_m: float = 0.004, relax: float = 0.0, settle_s: float = 0.8,
                      tighten_s: float = 0.3) -> None:
    """The seed's finish (Sec. III-C, last paragraph): an object turned to near 90 degrees is set on
    the table, whose contact turns it onto its edge; then it is lifted back.

    With the full grip the stage comes down ``gap_m - approach_m`` (``gap_m``: the object's lowest
    point above the table, from :func:`lowest_point_z`), the squeeze drops to ``force_n`` (the
    force at which the rotation started), the stage comes down ``approach_m + press_m`` more (the
    lowest corner meets the table, which then carries the object), the actuator's force drops to
    ``relax * force_n`` for ``settle_s`` (0: released; the fingers keep their target and guide the
    faces, so the object settles onto its edge), the gripper grips with the full force again
    (``tighten_s``) and goes back up to where it started. (Holding ``force_n`` while pressing left
    the thick objects where they were: the pinch's friction kept the angle.)"""
    first = max(gap_m - approach_m, 0.0)
    scene.move_gripper_by(-first)
    scene.set_grip_force(force_n)
    scene.move_gripper_by(-(gap_m - first + press_m))
    scene.set_grip_force(relax * force_n)
    scene.run(settle_s)
    scene.tighten()
    scene.run(tighten_s)
    scene.move_gripper_by(gap_m + press_m)
    scene.run(0.2)


def _held(view, grip_uv, radius_px: float) -> bool:
    """The silhouette still reaches the pinch point: its box comes within ``radius_px`` of it."""
    if view is None:
        return False
    u0, v0, u1, v1 = view.bbox_px
    gu, gv = grip_uv
    return bool(u0 - radius_px <= gu <= u1 + radius_px and v0 - radius_px <= gv <= v1 + radius_px)


def rotation_trial(spec: SheetSpec, a, seed: int = 0, onset_deg: float = 2.0, latency_s: float | None = None,
                   slip_stop_m: float = 0.005, config: RotationConfig = RotationConfig(), scene: RotationScene | None = None,
                   set_down_window_deg: float | None = None) -> RotationTrial:
    """Set up, grasp at ``a`` (m), loosen until the rotation starts, hold the force, let it settle,
    tighten again and measure (see the module docstring). ``latency_s``: how long the stop command
    takes to reach the actuator (default one camera frame, ``1 / config.camera_rate_hz``).
    ``slip_stop_m``: a slide of the object against the pinch larger than this (side images, on the
    grasp plane) makes the gripper close again at once.
    ``scene``: a fresh scene to use (closed afterwards); by default one is built for ``spec``.
    ``set_down_window_deg``: when the measured angle misses 90 by 5 degrees or more but by at most
    this much, the object is set on the table (:func:`set_down_on_table`) and its angle measured
    again (``None``: never)."""
    latency_s = 1.0 / config.camera_rate_hz if latency_s is None else float(latency_s)
    scene = scene or RotationScene(spec, config, seed=seed)
    a = (float(a[0]), float(a[1]))
    try:
        scene.park_gripper()
        view = measure(scene.side_image())
        if view is None:
            return RotationTrial(a, 0.0, 0.0, 0.0, True, 0.0)
        cam = scene.camera.camera
        ext = extent_from_view(view, cam, scene.plane_y)
        depth = float(np.clip(a[1], 0.0, scene.max_depth_m))
        pinch = np.array([ext.left_x + a[0], scene.plane_y, ext.top_z - depth])
        scene.grasp(pinch[0], pinch[2])
        truth0 = scene.object_state().rotation_rad
        start = measure(scene.side_image())
        grip_uv = cam.project(pinch[None])[0][0]
        radius_px = 0.015 * cam.intrinsics.K[0, 0] / scene.plane_depth_m  # 15 mm on the grasp plane
        if not _held(start, grip_uv, radius_px):
            return RotationTrial(a, 0.0, 0.0, 0.0, True, depth)
        tracker = AngleTracker(start)
        every = max(1, int(round(1.0 / (config.camera_rate_hz * scene.world.dt))))
        slip_limit_px = slip_stop_m * cam.intrinsics.K[0, 0] / scene.plane_depth_m
        theta, lost, slid, tight, slip_px = 0.0, False, False, False, 0.0

        def look() -> None:
            nonlocal theta, lost, slid, slip_px
            v = measure(scene.side_image())
            if _held(v, grip_uv, radius_px):
                theta = tracker.update(v)
                if not v.clipped:  # a silhouette cut by the image border has a shifted centroid
                    slip_px = max(slip_px, float(np.linalg.norm(carried_point(start, v, theta, grip_uv) - grip_uv)))
                    slid = slid or slip_px > slip_limit_px
            else:
                lost = True

        def catch() -> None:
            # the object slides against the pinch: grip again at once (one camera frame later)
            nonlocal tight
            scene.world.run(latency_s)
            scene.tighten()
            tight = True

        scene.start_opening()
        onset_force = 0.0
        for k in range(int(config.max_open_s / scene.world.dt)):
            scene.world.step()
            if k % every == 0:
                look()
                if lost or slid or abs(theta) > np.radians(onset_deg):
                    onset_force = scene.grip_force_n
                    break
        if slid:
            catch()
        else:
            scene.world.run(latency_s)  # the stop command reaches the actuator one camera frame later
            scene.stop_opening()
        for k in range(int(config.settle_s / scene.world.dt)):
            scene.world.step()
            if k % every == 0 and not lost:
                look()
                if slid and not tight:
                    catch()
        if not lost:
            if not tight:
                scene.tighten()
            scene.world.run(config.tighten_s)
            look()
        truth = scene.object_state()
        theta_deg = 0.0 if lost else abs(float(np.degrees(theta)))
        J = 0.0 if lost else max(rotation_criterion(np.radians(theta_deg)), 0.0)
        out = dict(a=a, theta_deg=theta_deg, J=float(J),
                   true_theta_deg=abs(float(np.degrees(truth.rotation_rad - truth0))),
                   fallen=truth.fallen, depth_used_m=depth, onset_force_n=float(onset_force),
                   slip_m=scene.pinch_slip_m(), caught=bool(slid),
                   image_slip_m=float(slip_px * scene.plane_depth_m / cam.intrinsics.K[0, 0]))
        if (not lost and set_down_window_deg is not None and not _STOP(J)
                and abs(theta_deg - 90.0) <= float(set_down_window_deg)):
            gap = lowest_point_z(ext, (pinch[0], pinch[2]), np.radians(theta_deg)) - TABLE_TOP_Z_M
            set_down_on_table(scene, gap, force_n=onset_force)
            v = measure(scene.side_image())
            # a silhouette cut by two image borders has an image corner for a vertex: no angle from it
            read = _held(v, grip_uv, radius_px) and v.clipped_sides <= 1
            after = scene.object_state()
            out.update(set_down=True, set_down_theta_deg=abs(float(np.degrees(tracker.update(v)))) if read else 0.0,
                       true_set_down_theta_deg=abs(float(np.degrees(after.rotation_rad - truth0))),
                       fallen=after.fallen)
        return RotationTrial(**out)
    finally:
        scene.close()


@dataclass
class RotationRun:
    """A safe-BO run: the trials in order, whether the stop rule was met, the falls, a_1."""

    trials: list[RotationTrial]
    success: bool
    a1: tuple[float, float]

    @property
    def falls(self) -> int:
        return sum(t.fallen for t in self.trials)

    @property
    def finished_by_set_down(self) -> bool:
        """The run ended on a trial that the rotation alone did not complete, the set-down did."""
        return bool(self.success and not _STOP(self.trials[-1].J))

    @property
    def best(self) -> RotationTrial:
        return max(self.trials, key=lambda t: t.J)


def optimise_rotation(spec: SheetSpec, seed: int = 0, settings: SafeBOSettings = SafeBOSettings(),
                      config: RotationConfig = RotationConfig()) -> RotationRun:
    """Algorithm 1: a_1 from the side image (eqs. 18-19), then safe BO until a trial completes
    (``|J - 90| < 5``, or within 5 degrees of 90 after the set-down on the table; see
    :attr:`RotationTrial.completed`), or ``max_trials``, or no safe point is left when ``a_1``
    itself was unsafe."""
    scene = RotationScene(spec, config, seed=seed)
    try:
        scene.park_gripper()
        view = measure(scene.side_image())
        ext = extent_from_view(view, scene.camera.camera, scene.plane_y) if view is not None else None
    finally:
        scene.close()
    domain = rotation_domain()
    a1 = first_point(ext, domain) if ext is not None else domain.snap(np.array([0.052, 0.024]))
    opt = SafeBayesianOptimizer(domain, 0.0, [a1], beta=settings.beta, lengthscale=settings.lengthscale_m,
                                signal_std=settings.signal_std, noise_std=settings.noise_std, random_state=seed)
    trials: list[RotationTrial] = []

    def objective(a) -> float:
        t = rotation_trial(spec, a, seed=seed * 1000 + len(trials), onset_deg=settings.onset_deg, config=config,
                           set_down_window_deg=settings.set_down_window_deg)
        trials.append(t)
        return t.J  # the GP models the rotation itself; the set-down only decides completion

    try:
        result = run_safe_bo(objective, opt, settings.max_trials, stop=lambda _J: trials[-1].completed)
        stopped = bool(result.stopped)
    except NoSafePointError:  # a_1 itself came back unsafe: nothing is known to be safe
        stopped = False
    return RotationRun(trials=trials, success=stopped, a1=(float(a1[0]), float(a1[1])))


def safe_bo_settings(no_set_down: bool, **kw):
    """:class:`SafeBOSettings` from the ``--no-set-down`` flag (and other fields)."""
    return SafeBOSettings(**kw, **({"set_down_window_deg": None} if no_set_down else {}))


def rotation_json(run: "RotationRun") -> dict:
    """The JSON record of one rotation run (lengths in mm, angles in degrees), as the CLI and benchmarks print it."""
    return {"success": run.success, "trials": len(run.trials), "falls": run.falls, "a1_mm": [round(1e3 * v, 1) for v in run.a1],
            "best_a_mm": [round(1e3 * v, 1) for v in run.best.a], "best_J": round(run.best.J, 2),
            "explored": [{"a_mm": [round(1e3 * v, 1) for v in t.a], "J": round(t.J, 2),
                          "theta_deg": round(t.theta_deg, 2), "true_theta_deg": round(t.true_theta_deg, 2),
                          "fallen": t.fallen, "caught": t.caught, "set_down": t.set_down,
                          "set_down_theta_deg": round(t.set_down_theta_deg, 2),
                          "true_set_down_theta_deg": round(t.true_set_down_theta_deg, 2),
                          "completed": t.completed} for t in run.trials],
            "caught": int(sum(t.caught for t in run.trials)),
            "finished_by_set_down": run.finished_by_set_down,
            "completed_a_mm": [round(1e3 * v, 1) for v in run.trials[-1].a] if run.success else None}
