"""Pour episodes: render the table, perceive the bottle, run the pour trial with theta.

One episode (the seed's Fig. 1 from step (i)): a squeezable bottle stands on the table at a
nominal position (plus a seeded jitter of ``position_jitter_m`` and a random yaw, as when a
person puts the bottle back); the robot's head camera (``camera_preset``, the seed's Orbbec
Astra, seen from the robot side with seeded jitter) takes one RGBD image with the sensor's
depth noise; :mod:`perception` turns it into the bottle's base position, grasp height and grasp
radius, the only information the controller gets (:class:`~sim.tasks.pour.GraspTarget`); then
:func:`sim.tasks.pour.run_trial` executes the grasp and returns the stage reached and penalty.

``theta`` is either given, or chosen from the perceived radius by a policy (the global model's
:meth:`~learning.global_model.GlobalModel.best_for`). Every random choice derives from the
episode seed, so an episode is a pure function of ``(bottle, position, seed, theta/policy)``:
evaluation trials can run in worker processes (:func:`run_episodes`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from graspchain.config import require
from graspchain.errors import PerceptionError
from grasping.pour.policy import grasp_block
from perception.observations import Bottle, Observation
from perception.pipeline import analyse
from sim.camera import Camera, Light, orbit_pose
from sim.depth_sensor import camera_preset
from sim.objects.squeezable import SqueezableBottle, squeezable
from sim.tasks.pour import GraspParams, GraspTarget, PourConfig, TrialResult, run_trial
from sim.world import World

# the seed's validation: centre and +-10 cm along the two table directions
VALIDATION_OFFSETS_M = ((0.0, 0.0), (0.10, 0.0), (-0.10, 0.0), (0.0, 0.10), (0.0, -0.10))


@dataclass(frozen=True)
class EpisodeConfig:
    """Scene and camera of an episode (m, deg) and the task configuration."""

    camera_preset: str = "orbbec-astra"
    camera_distance_m: float = 0.85
    camera_elevation_deg: float = 50.0
    camera_jitter_deg: float = 2.0
    position_jitter_m: float = 0.01
    settle_s: float = 0.2
    task: PourConfig = PourConfig()

    def __post_init__(self) -> None:
        camera_preset(self.camera_preset)
        require(0.3 <= self.camera_distance_m <= 3.0, "camera_distance_m", "a distance in [0.3, 3] m",
                self.camera_distance_m)
        require(10 <= self.camera_elevation_deg <= 85, "camera_elevation_deg", "an angle in [10, 85] deg",
                self.camera_elevation_deg)
        require(self.camera_jitter_deg >= 0 and self.position_jitter_m >= 0, "camera_jitter_deg/position_jitter_m",
                "non-negative jitters", (self.camera_jitter_deg, self.position_jitter_m))


@dataclass(frozen=True)
class Placement:
    """Where an episode's bottle really stands: base centre ``xy`` (world, m) and ``yaw`` (rad)."""

    xy: tuple[float, float]
    yaw: float


def placement(position_xy, seed: int, config: EpisodeConfig = EpisodeConfig()) -> Placement:
    """The seeded true placement around the nominal ``position_xy`` (m)."""
    rng = np.random.default_rng([int(seed), 11])
    jitter = rng.uniform(-1, 1, 2) * config.position_jitter_m
    return Placement((float(position_xy[0] + jitter[0]), float(position_xy[1] + jitter[1])),
                     float(rng.uniform(0, 2 * np.pi)))


def _bottle_detection(objects: list[Observation], near_xy) -> Bottle:
    bottles = [o for o in objects if isinstance(o, Bottle)]
    if not bottles:
        raise PerceptionError(f"no bottle found in the image (found classes {[o.kind for o in objects]})")
    return min(bottles, key=lambda o: float(np.hypot(o.position_m[0] - near_xy[0], o.position_m[1] - near_xy[1])))


@dataclass(frozen=True)
class View:
    """What the head camera delivers: ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) float32 metres
    with the sensor's noise (0 = no reading), intrinsics ``K`` (3, 3) and the world-to-camera
    pose ``R`` (3, 3), ``t`` (3,) m (OpenCV camera frame)."""

    rgb: np.ndarray
    depth: np.ndarray
    K: np.ndarray
    R: np.ndarray
    t: np.ndarray


def render_view(bottle: SqueezableBottle, place: Placement, seed: int, config: EpisodeConfig = EpisodeConfig(),
                aim_xy=None) -> View:
    """Build the scene, let the bottle settle and take one RGBD image.

    The camera looks at ``aim_xy`` (default: ``place.xy``; episodes aim at the nominal table
    point the bottle was put at, not its true position)."""
    rng = np.random.default_rng([int(seed), 13])
    preset = camera_preset(config.camera_preset)
    aim = place.xy if aim_xy is None else aim_xy
    with World(config.task.world, seed=seed) as world:
        body = bottle.build(world.bullet, [place.xy[0], place.xy[1], 0.0005], place.yaw)
        world.add_step_hook(body.update)
        world.run(config.settle_s)
        jit = np.radians(config.camera_jitter_deg)
        R, t = orbit_pose([aim[0], aim[1], 0.08], config.camera_distance_m,
                          np.radians(config.camera_elevation_deg) + rng.uniform(-jit, jit), rng.uniform(-jit, jit))
        frame = Camera(preset.intrinsics, R, t).render(world.bullet, Light())
    return View(frame.rgb, preset.noise.apply(frame.depth, rng), preset.intrinsics.K, R, t)


def perceive(view: View, seed: int, near_xy) -> tuple[GraspTarget, Bottle]:
    """Perceive the bottle nearest ``near_xy`` (world, m) in ``view``; returns the grasp target
    and the perceived bottle (:class:`PerceptionError` when there is none)."""
    det = _bottle_detection(analyse(view.rgb, view.depth, view.K, view.R, view.t, seed=int(seed)).objects, near_xy)
    return GraspTarget(det.position_m, det.grasp_height_m, det.grasp_radius_m), det


def observe(bottle: SqueezableBottle, place: Placement, seed: int,
            config: EpisodeConfig = EpisodeConfig(), aim_xy=None) -> tuple[GraspTarget, Bottle]:
    """Render one RGBD image (:func:`render_view`) and perceive the bottle nearest the point the
    camera aims at (:func:`perceive`); returns the grasp target and the perceived bottle."""
    return perceive(render_view(bottle, place, seed, config, aim_xy), seed, place.xy if aim_xy is None else aim_xy)


def act(bottle: SqueezableBottle, place: Placement, target: GraspTarget, theta, seed: int,
        config: EpisodeConfig = EpisodeConfig()) -> TrialResult:
    """Run the pour trial with ``theta`` (4,: thumb, index, mrl rad, height offset m) on the
    perceived ``target``, the bottle standing where ``place`` says."""
    return run_trial(bottle, (*place.xy, 0.0), target, GraspParams.from_array(theta), config.task, yaw=place.yaw,
                     seed=seed)


@dataclass(frozen=True)
class Episode:
    """One episode to run: bottle preset, nominal position (m), seed and either ``theta`` (4
    values) or ``model`` (path of a global model whose ``best_for`` chooses theta)."""

    bottle: str
    position_xy: tuple[float, float] = (0.0, 0.0)
    seed: int = 0
    theta: tuple[float, ...] | None = None
    model: str | None = None
    tags: dict = field(default_factory=dict)


def run_episode(ep: Episode, config: EpisodeConfig = EpisodeConfig()) -> dict:
    """Run ``ep``; returns the trial's JSON-ready record (penalty, stage, failure, perception,
    theta, timings). A perception failure is a failed trial (stage ``none``, +100)."""
    bottle = squeezable(ep.bottle)
    place = placement(ep.position_xy, ep.seed, config)
    rec: dict = {"bottle": ep.bottle, "seed": ep.seed, "position_xy": list(ep.position_xy),
                 "true_xy": [round(v, 6) for v in place.xy], **ep.tags}
    try:
        target, det = observe(bottle, place, ep.seed, config, aim_xy=ep.position_xy)
    except PerceptionError as exc:
        rec.update(penalty=100.0, stage="none", failure="perception", success=False, error=str(exc))
        return rec
    rec["perceived"] = {"position_m": list(target.base_position_m), "grasp_height_m": target.grasp_height_m,
                        "grasp_radius_m": target.radius_m}
    if ep.theta is not None:
        theta = np.asarray(ep.theta, dtype=float)
    else:
        require(ep.model is not None, "model", "a theta or a model path", None)
        block = grasp_block(det, ep.model)
        theta = np.array([block["thumb_rad"], block["index_rad"], block["mrl_rad"], block["height_offset_m"]])
        rec["predicted_penalty"], rec["penalty_std"] = block["predicted_penalty"], block["penalty_std"]
    rec["theta"] = [float(v) for v in theta]
    rec.update(act(bottle, place, target, theta, ep.seed, config).to_dict())
    return rec


def _episode_task(config: EpisodeConfig, ep: Episode) -> dict:
    return run_episode(ep, config)


def run_episodes(episodes: Sequence[Episode], workers: int = 1, config: EpisodeConfig = EpisodeConfig(),
                 progress: Callable[[dict], None] | None = None, backend: str = "local",
                 address: str | None = None) -> list[dict]:
    """Run ``episodes`` on ``workers`` local processes or on Ray (``backend="ray"``, the cluster
    at ``address`` or a local one; see :mod:`grasping.backends`). Each result is deterministic
    for its episode and ``progress`` is called in episode order whatever the completion order,
    so logs written from it are the same bytes for any backend and worker count."""
    from grasping.backends import imap_ordered

    require(workers >= 1, "workers", "a positive integer", workers)
    out: list[dict] = []
    for _, rec in imap_ordered(_episode_task, episodes, workers=workers, backend=backend, address=address,
                               init=_config_context, init_args=(config,)):
        out.append(rec)
        if progress is not None:
            progress(rec)
    return out


def _config_context(config: EpisodeConfig) -> EpisodeConfig:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    return config


def validation_episodes(bottle: str, seed: int = 0, repetitions: int = 5, centre_xy=(0.0, 0.0),
                        **kwargs) -> list[Episode]:
    """The seed's validation: 5 positions (centre, +-10 cm along x and y) x ``repetitions``."""
    eps = []
    for k, (dx, dy) in enumerate(VALIDATION_OFFSETS_M):
        for r in range(repetitions):
            eps.append(Episode(bottle, (centre_xy[0] + dx, centre_xy[1] + dy), seed=seed * 100000 + k * 100 + r,
                               tags={"position": k, "repetition": r}, **kwargs))
    return eps
