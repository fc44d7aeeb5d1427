"""Randomised table scenes: objects, colours, textures, light, exposure and camera, sampled from a seed.

:func:`sample_scene` draws a :class:`Scene` (a plain description) from a
:class:`SceneConfig` and a generator; :func:`build_scene` creates it in a :class:`~sim.world.World`
and lets it settle; :func:`sample_view` draws a camera. Same seed → same scene.
"""

from __future__ import annotations

import colorsys
from dataclasses import dataclass, field

import numpy as np

from graspchain.config import require
from sim import objects as objreg
from sim.camera import Camera, Exposure, Light, orbit_pose  # noqa: F401  (Camera: returned by sample_view)
from sim.depth_sensor import PRESETS as CAMERA_PRESETS
from sim.objects.base import ObjectSpec, base_pose
from sim.textures import VARIANTS, texture_path
from sim.world import World


@dataclass(frozen=True)
class ObjectGroup:
    """``name`` is a procedural family (``bottle``, ``sheet``, ``clutter``) or a preset name;
    each scene holds between ``count[0]`` and ``count[1]`` of it (inclusive)."""

    name: str
    count: tuple[int, int] = (0, 1)

    def __post_init__(self) -> None:
        require(self.name in objreg.FAMILIES or self.name in objreg.PRESETS, "name",
                "a family (" + ", ".join(sorted(objreg.FAMILIES)) + ") or a preset listed by 'graspchain objects list'",
                self.name)
        require(0 <= self.count[0] <= self.count[1] <= 10, "count", "[low, high] with 0 <= low <= high <= 10",
                list(self.count))


@dataclass(frozen=True)
class CameraRanges:
    """Camera sampling: a preset per view, then distance/elevation/azimuth about a look-at
    point on the table near the objects."""

    presets: tuple[str, ...] = ("orbbec-astra", "realsense-d435")
    distance_m: tuple[float, float] = (0.6, 1.1)
    elevation_deg: tuple[float, float] = (35.0, 70.0)
    azimuth_deg: tuple[float, float] = (-60.0, 60.0)
    roll_deg: tuple[float, float] = (-3.0, 3.0)
    target_jitter_m: float = 0.05
    noise: bool = True

    def __post_init__(self) -> None:
        require(len(self.presets) > 0 and all(p in CAMERA_PRESETS for p in self.presets), "presets",
                "camera presets among " + ", ".join(sorted(CAMERA_PRESETS)), list(self.presets))
        require(0.2 <= self.distance_m[0] <= self.distance_m[1] <= 3.0, "distance_m",
                "[near, far] within 0.2–3.0 m", list(self.distance_m))
        require(5 <= self.elevation_deg[0] <= self.elevation_deg[1] <= 90, "elevation_deg",
                "[low, high] within 5–90 degrees", list(self.elevation_deg))
        require(-360 <= self.azimuth_deg[0] <= self.azimuth_deg[1] <= 360, "azimuth_deg",
                "[low, high] within -360–360 degrees", list(self.azimuth_deg))
        require(-180 <= self.roll_deg[0] <= self.roll_deg[1] <= 180, "roll_deg",
                "[low, high] within -180–180 degrees", list(self.roll_deg))
        require(0 <= self.target_jitter_m <= 1, "target_jitter_m", "a length in [0, 1] m", self.target_jitter_m)


@dataclass(frozen=True)
class SceneConfig:
    objects: tuple[ObjectGroup, ...] = (ObjectGroup("bottle", (1, 2)), ObjectGroup("sheet", (0, 1)),
                                        ObjectGroup("clutter", (0, 2)))
    min_objects: int = 1
    max_objects: int = 5
    area_m: tuple[float, float] = (0.5, 0.4)  # x, y extent of the placement area, centred on the table
    sheet_at_edge: float = 0.6  # probability that a sheet lies with one edge at the table edge
    min_gap_m: float = 0.015
    randomize_colors: bool = True
    textures: bool = True
    settle_s: float = 0.3

    def __post_init__(self) -> None:
        require(len(self.objects) > 0, "objects", "at least one object group", list(self.objects))
        require(0 <= self.min_objects <= self.max_objects <= 10, "min_objects",
                "0 <= min_objects <= max_objects <= 10", (self.min_objects, self.max_objects))
        require(sum(g.count[1] for g in self.objects) >= self.min_objects, "objects",
                "groups whose maximum counts add up to at least min_objects", self.min_objects)
        require(0 <= self.sheet_at_edge <= 1, "sheet_at_edge", "a probability", self.sheet_at_edge)
        require(0 <= self.settle_s <= 5, "settle_s", "a duration in [0, 5] s", self.settle_s)


def _range(value, low: float, high: float) -> bool:
    return len(value) == 2 and low <= value[0] <= value[1] <= high


@dataclass(frozen=True)
class LightRanges:
    """Light and exposure sampling, one draw per scene (a ``[v, v]`` range fixes a value).

    - direction (towards the light): ``elevation_deg`` above the table plane, ``azimuth_deg``
      about world z, both uniform (15 deg is a low sun: long shadows);
    - colour: each channel ``1 - tint * u`` with ``u`` uniform in [0, 1] (0: white light);
    - TinyRenderer's ``ambient``, ``diffuse`` and ``specular`` coefficients, uniform;
    - shadows, with probability ``shadow_probability``;
    - exposure: ``gain`` and ``gamma`` uniform (:class:`sim.camera.Exposure`).

    ``legacy = true`` ignores all of these and draws the light of the datasets made before
    issue 22 (a near-overhead direction, ambient 0.45–0.7, diffuse 0.3–0.6, specular 0–0.1,
    white, no shadows, no exposure change) with the same random draws, so an old spec plus
    ``[light] legacy = true`` makes the old bytes.
    """

    legacy: bool = False
    elevation_deg: tuple[float, float] = (15.0, 90.0)
    azimuth_deg: tuple[float, float] = (-180.0, 180.0)
    tint: float = 0.15
    ambient: tuple[float, float] = (0.3, 0.7)
    diffuse: tuple[float, float] = (0.3, 0.7)
    specular: tuple[float, float] = (0.0, 0.3)
    shadow_probability: float = 0.8
    gain: tuple[float, float] = (0.75, 1.25)
    gamma: tuple[float, float] = (0.9, 1.1)

    def __post_init__(self) -> None:
        require(_range(self.elevation_deg, 5, 90), "elevation_deg", "[low, high] within 5–90 degrees",
                list(self.elevation_deg))
        require(_range(self.azimuth_deg, -360, 360), "azimuth_deg", "[low, high] within -360–360 degrees",
                list(self.azimuth_deg))
        require(0 <= self.tint <= 0.8, "tint", "a tint in [0, 0.8]", self.tint)
        for name in ("ambient", "diffuse", "specular"):
            require(_range(getattr(self, name), 0, 1.5), name, "[low, high] within 0–1.5", list(getattr(self, name)))
        require(0 <= self.shadow_probability <= 1, "shadow_probability", "a probability", self.shadow_probability)
        require(_range(self.gain, 0.2, 4), "gain", "[low, high] within 0.2–4", list(self.gain))
        require(_range(self.gamma, 0.4, 2.5), "gamma", "[low, high] within 0.4–2.5", list(self.gamma))


LEGACY_LIGHT = LightRanges(legacy=True)


def sample_light(ranges: LightRanges, rng: np.random.Generator) -> tuple[Light, Exposure]:
    """Draw one scene's light and exposure."""
    if ranges.legacy:
        d = rng.normal(size=3)
        d[2] = abs(d[2]) + 0.8
        return Light(direction=tuple(float(v) for v in d / np.linalg.norm(d)),
                     ambient=float(rng.uniform(0.45, 0.7)), diffuse=float(rng.uniform(0.3, 0.6)),
                     specular=float(rng.uniform(0.0, 0.1))), Exposure()
    el = np.radians(rng.uniform(*ranges.elevation_deg))
    az = np.radians(rng.uniform(*ranges.azimuth_deg))
    direction = (float(np.cos(el) * np.cos(az)), float(np.cos(el) * np.sin(az)), float(np.sin(el)))
    color = tuple(float(1.0 - ranges.tint * u) for u in rng.uniform(size=3))
    light = Light(direction=direction, color=color, ambient=float(rng.uniform(*ranges.ambient)),
                  diffuse=float(rng.uniform(*ranges.diffuse)), specular=float(rng.uniform(*ranges.specular)),
                  shadow=bool(rng.random() < ranges.shadow_probability))
    return light, Exposure(gain=float(rng.uniform(*ranges.gain)), gamma=float(rng.uniform(*ranges.gamma)))


@dataclass(frozen=True)
class PlacedObject:
    spec: ObjectSpec
    position: tuple[float, float, float]
    yaw: float
    rgba: tuple[float, float, float, float]
    texture: str | None = None  # pattern name and variant "name:k"


@dataclass(frozen=True)
class Scene:
    objects: tuple[PlacedObject, ...]
    table_rgba: tuple[float, float, float, float]
    table_texture: str | None
    light: Light
    exposure: Exposure = Exposure()
    seed_entropy: tuple[int, ...] = field(default=())


def _random_rgba(rng: np.random.Generator, saturation=(0.2, 0.9), value=(0.35, 0.95)) -> tuple:
    r, g, b = colorsys.hsv_to_rgb(rng.uniform(), rng.uniform(*saturation), rng.uniform(*value))
    return (float(r), float(g), float(b), 1.0)


def _place(spec: ObjectSpec, rng: np.random.Generator, config: SceneConfig, taken: list, table, at_edge: bool):
    """Sample a collision-free (x, y, yaw) for ``spec``; None after 200 tries."""
    ax, ay = config.area_m
    radius = spec.footprint_radius()
    for _ in range(200):
        yaw = rng.uniform(-np.pi, np.pi)
        if at_edge:
            # one long edge at the table's front edge (y = -width/2), 0–8 mm inside it
            width = spec.size_m[1]
            yaw = rng.choice([0.0, np.pi]) + rng.normal(0, 0.05)
            y = -table.width_m / 2 + width / 2 + rng.uniform(0.0, 0.008)
            x = rng.uniform(-ax / 2, ax / 2)
        else:
            x = rng.uniform(-ax / 2, ax / 2)
            y = rng.uniform(-ay / 2, ay / 2)
        if all(np.hypot(x - tx, y - ty) > radius + tr + config.min_gap_m for tx, ty, tr in taken):
            taken.append((x, y, radius))
            return x, y, yaw
    return None


def sample_scene(config: SceneConfig, rng: np.random.Generator, table=None,
                 light: LightRanges = LEGACY_LIGHT) -> Scene:
    """Draw a scene description (nothing is simulated yet); its light and exposure from
    ``light`` (the pre-issue-22 light unless given)."""
    from sim.world import TableConfig

    table = table or TableConfig()
    while True:
        counts = [int(rng.integers(g.count[0], g.count[1] + 1)) for g in config.objects]
        if config.min_objects <= sum(counts):
            break
    names = [g.name for g, c in zip(config.objects, counts) for _ in range(c)]
    names = [names[i] for i in rng.permutation(len(names))[: config.max_objects]]
    placed: list[PlacedObject] = []
    taken: list = []
    for k, name in enumerate(names):
        spec = objreg.sample(name, rng, name=f"{name}-{k}" if name in objreg.FAMILIES else None)
        at_edge = spec.family == "sheet" and rng.random() < config.sheet_at_edge
        pose = _place(spec, rng, config, taken, table, at_edge)
        if pose is None:
            continue
        x, y, yaw = pose
        rgba = _random_rgba(rng) if config.randomize_colors else spec.rgba
        texture = None
        if config.textures and spec.family == "sheet" and getattr(spec, "pattern", "plain") != "plain":
            texture = f"{spec.pattern}:{int(rng.integers(VARIANTS))}"
        placed.append(PlacedObject(spec, (x, y, 0.0), float(yaw), rgba, texture))
    table_rgba = _random_rgba(rng, (0.05, 0.5), (0.3, 0.85)) if config.randomize_colors else table.rgba
    table_texture = None
    if config.textures and rng.random() < 0.5:
        table_texture = f"{rng.choice(['wood', 'speckle'])}:{int(rng.integers(VARIANTS))}"
    lamp, exposure = sample_light(light, rng)
    return Scene(tuple(placed), table_rgba, table_texture, lamp, exposure)


def _texture_id(world: World, name: str, cache: dict) -> int:
    if name not in cache:
        pattern, variant = name.split(":")
        cache[name] = world.bullet.loadTexture(texture_path(pattern, int(variant)))
    return cache[name]


def build_scene(world: World, scene: Scene) -> list[int]:
    """Create ``scene`` in ``world`` (reset beforehand by the caller) and let it settle for the
    configured time; returns the body ids in the order of ``scene.objects``."""
    b = world.bullet
    textures: dict[str, int] = {}
    b.changeVisualShape(world.table_id, -1, rgbaColor=list(scene.table_rgba))
    if scene.table_texture:
        b.changeVisualShape(world.table_id, -1, textureUniqueId=_texture_id(world, scene.table_texture, textures))
    bodies = []
    for obj in scene.objects:
        z = 0.0005  # just above the table: no initial penetration
        body = obj.spec.build(b, [obj.position[0], obj.position[1], z], obj.yaw, obj.rgba)
        if obj.texture:
            b.changeVisualShape(body, -1, textureUniqueId=_texture_id(world, obj.texture, textures),
                                rgbaColor=[1, 1, 1, 1])
        bodies.append(body)
    return bodies


def settle(world: World, seconds: float) -> None:
    world.run(seconds)
    world.check_physics()


def sample_view(ranges: CameraRanges, rng: np.random.Generator, scene: Scene):
    """``(preset name, Camera)`` looking at the scene's objects from a random viewpoint."""
    preset = CAMERA_PRESETS[ranges.presets[int(rng.integers(len(ranges.presets)))]]
    if scene.objects:
        centre = np.mean([o.position[:2] for o in scene.objects], axis=0)
    else:
        centre = np.zeros(2)
    target = np.array([*(centre + rng.normal(0, ranges.target_jitter_m, 2)), 0.0])
    R, t = orbit_pose(target, rng.uniform(*ranges.distance_m), np.radians(rng.uniform(*ranges.elevation_deg)),
                      np.radians(rng.uniform(*ranges.azimuth_deg)), np.radians(rng.uniform(*ranges.roll_deg)))
    return preset.name, Camera(preset.intrinsics, R, t)


def object_pose_labels(world: World, body: int, spec: ObjectSpec) -> dict:
    """World pose of an object's base frame plus its geometry labels (for ``scene_labels.json``)."""
    pos, orn = base_pose(world.bullet, body)
    Rm = np.asarray(world.bullet.getMatrixFromQuaternion(orn.tolist())).reshape(3, 3)
    labels = dict(spec.labels())
    labels.update({
        "name": spec.name, "family": spec.family, "mass_kg": round(spec.mass_kg, 6),
        "position_m": np.round(pos, 6).tolist(), "axis": np.round(Rm[:, 2], 6).tolist(),
        "R_m2w": np.round(Rm, 8).ravel().tolist(),
    })
    if spec.family == "sheet":
        x_axis = Rm[:, 0]
        yaw = float(np.arctan2(x_axis[1], x_axis[0]))
        labels["yaw_rad"] = round(float((yaw + np.pi / 2) % np.pi - np.pi / 2), 6)  # long side, mod pi
        labels["center_m"] = np.round(pos + Rm[:, 2] * spec.size_m[2] / 2, 6).tolist()
    return labels


