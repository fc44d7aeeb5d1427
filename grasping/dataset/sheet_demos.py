"""The ``sheet-demos`` job: demonstrations of the initial grasp and the stand-up by the scripted
expert (:mod:`grasping.sheet.expert`, privileged simulator state) on randomised sheets.

Item ``i`` of a job with seed ``s``: object ``objects[i % len(objects)]``, episode (overhang,
lateral offset, yaw, friction and, with ``size_scale`` and ``thickness_scale``, size factors) drawn from
``numpy.random.default_rng([s, i])``, world and IR noise seeded with ``s * 100003 + i``. In a
share ``slip_share`` of the items a slip is scheduled before the first stand-up command (the
sheet's friction drops to ``slip_friction_scale`` of its value for ``slip_duration_s``, starting
U(0, 0.6) s into the command): the physics decides what happens, the expert reacts to it (the
demonstrations then hold re-grasps). Files of an item:

* ``demo.npz`` (written with fixed zip timestamps, so the bytes depend only on the spec and the
  index): ``initial_image`` (192, 256) uint8 -- the back image when the right fingertip has
  reached the table (the input of eq. 1); ``d_close_m`` () the expert's closing distance;
  ``frames`` (T, 192, 256) uint8 back images of the stand-up at ``frame_rate_hz``; ``motions``
  (T,) int64 index into (down, up, close, open) of the command running at each frame (the last
  frame is the completed state of the last command); ``amounts_m`` (T,) float64 its amount;
* ``demo.json``: object, episode, the command list, recoveries, success, the key-state frame
  indices (eq. 4: where the motion type changes, plus the first and the last frame).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspchain.config import require
from graspchain.io import dumps_json
from graspchain.npz import npz_bytes
from grasping.sheet.expert import LIFT_UNTIL_DEG, run_expert
from sim.objects import get as get_object
from sim.objects.primitives import SheetSpec
from sim.tasks.sheet import MOTIONS, Episode, SheetScene, SheetTaskConfig
from sim.world import World, WorldConfig

TRAIN_OBJECTS = ("ptp-sheet", "painted-sheet-1", "painted-sheet-2", "painted-sheet-3", "painted-sheet-4",
                 "half-sheet")
TEST_OBJECTS = ("pattern-sheet", "pillbox", "ptp-sheet-2", "business-card")


@dataclass(frozen=True)
class SheetDemosJob:
    """Demonstrations job spec (``datasets/sheet-demos*.toml``)."""

    kind: str
    name: str
    demos: int
    seed: int = 0
    split: str = "train"
    objects: tuple[str, ...] = TRAIN_OBJECTS
    frame_rate_hz: float = 10.0
    max_commands: int = 12
    size_scale: tuple[float, float] = (1.0, 1.0)
    thickness_scale: tuple[float, float] = (1.0, 1.0)
    slip_share: float = 0.0
    slip_friction_scale: float = 0.2
    slip_duration_s: float = 0.4
    lift_until_deg: float = LIFT_UNTIL_DEG

    def __post_init__(self) -> None:
        require(self.kind == "sheet-demos", "kind", "'sheet-demos'", self.kind)
        require(bool(self.name) and "/" not in self.name, "name", "a non-empty name without '/'", self.name)
        require(1 <= self.demos <= 100_000, "demos", "a demonstration count in [1, 100000]", self.demos)
        require(0 <= self.seed < 2**31, "seed", "a non-negative integer below 2**31", self.seed)
        require(self.split.isidentifier(), "split", "a folder name such as 'train'", self.split)
        require(len(self.objects) > 0, "objects", "at least one object preset", list(self.objects))
        for name in self.objects:
            try:
                spec = get_object(name)
            except Exception:
                spec = None
            require(isinstance(spec, SheetSpec), "objects", "sheet presets (see 'graspchain objects list')", name)
        require(0 < self.frame_rate_hz <= 60, "frame_rate_hz", "a rate in (0, 60] Hz", self.frame_rate_hz)
        require(1 <= self.max_commands <= 50, "max_commands", "an integer in [1, 50]", self.max_commands)
        require(len(self.size_scale) == 2 and 0.5 <= self.size_scale[0] <= self.size_scale[1] <= 1.5, "size_scale",
                "[low, high] within 0.5-1.5", list(self.size_scale))
        require(len(self.thickness_scale) == 2 and 0.05 <= self.thickness_scale[0] <= self.thickness_scale[1] <= 4.0,
                "thickness_scale", "[low, high] within 0.05-4", list(self.thickness_scale))
        require(0.0 <= self.slip_share <= 1.0, "slip_share", "a share in [0, 1]", self.slip_share)
        require(0.0 < self.slip_friction_scale <= 1.0, "slip_friction_scale", "a factor in (0, 1]",
                self.slip_friction_scale)
        require(self.slip_duration_s > 0, "slip_duration_s", "a positive duration in s", self.slip_duration_s)
        require(65.0 <= self.lift_until_deg <= 110.0, "lift_until_deg", "a tilt in [65, 110] degrees (scored standing: "
                "65-115)", self.lift_until_deg)

    @property
    def items(self) -> int:
        return self.demos

    @property
    def task(self) -> SheetTaskConfig:
        return SheetTaskConfig(frame_rate_hz=self.frame_rate_hz, size_scale=tuple(self.size_scale),
                               thickness_scale=tuple(self.thickness_scale))


def make_context(spec: SheetDemosJob) -> dict[float, World]:
    """One world per physics step (thin sheets need the finer one), built on first use."""
    return {}


def _world(worlds: dict[float, World], dt: float) -> World:
    if dt not in worlds:
        worlds[dt] = World(WorldConfig(timestep_s=dt))
    return worlds[dt]


def key_states(motions: np.ndarray) -> list[int]:
    """Frames where the motion type changes (eq. 4), with the first and the last frame."""
    m = np.asarray(motions)
    if m.size == 0:
        return []
    return [0] + [int(t) for t in np.flatnonzero(m[1:] != m[:-1]) + 1] + ([int(m.size - 1)] if m.size > 1 else [])


def make_item(spec: SheetDemosJob, index: int, worlds: dict[float, World]) -> dict[str, bytes]:
    name = spec.objects[index % len(spec.objects)]
    obj = get_object(name)
    rng = np.random.default_rng([spec.seed, index])
    task = spec.task
    episode = Episode.draw(obj, task, rng)
    seed = spec.seed * 100003 + index
    world = _world(worlds, task.timestep_for(episode.sheet(obj).size_m[2]))
    scene = SheetScene(obj, episode, task, seed=seed, world=world)
    slip = bool(rng.uniform() < spec.slip_share)
    slip_after = float(rng.uniform(0.0, 0.6))

    def disturb(k: int, motion: str) -> None:
        if slip and k == 0:
            scene.schedule_slip(slip_after, spec.slip_duration_s, spec.slip_friction_scale)

    trace, image, frames, motions, amounts = run_expert(scene, spec.max_commands, record=True,
                                                        before_command=disturb, lift_until_deg=spec.lift_until_deg)
    motion_idx = np.array([MOTIONS.index(m) for m in motions], dtype=np.int64)
    arrays = {"initial_image": image, "d_close_m": np.float64(trace.d_close_m),
              "frames": np.stack(frames).astype(np.uint8), "motions": motion_idx,
              "amounts_m": np.asarray(amounts, dtype=np.float64)}
    meta = {"object": name, "index": index, "episode": episode.__dict__, "d_close_m": trace.d_close_m,
            "commands": [[m, a] for m, a in trace.commands], "recoveries": trace.recoveries,
            "success": trace.success, "reason": trace.reason, "frames": int(motion_idx.size),
            "key_states": key_states(motion_idx), "slip_scheduled": slip, "privileged_expert": True}
    return {"demo.npz": npz_bytes(arrays), "demo.json": dumps_json(meta).encode()}
