"""Learned thin-sheet manipulation (seed 003): initial grasp, stand-up and rotation, closed loop
on images only.

* **Initial grasp** (eq. 1): ``down`` to the ratchet-lock depth, back image ``u_i``, then
  ``d_close = GRNN_initial(IFEE(u_i))`` and ``close`` by it.
* **Stand-up** (Fig. 5): at every key state the back image and the previous motion type go
  through the key-state generator (:class:`learning.keystate.KeyStateMotionGenerator`: FEE,
  end-judgment softmax, motion-type softmax, four per-motion GRNNs); the predicted primitive
  runs to completion and the loop repeats until the generator judges the end (or ``max_commands``).
* **Baseline** (imitate every frame): :class:`learning.keystate.EveryFrameMotionGenerator`, the
  same networks trained on every frame, queried at every frame (``frame_rate_hz``) with a
  per-frame increment.
* **Rotation**: :func:`grasping.sheet.rotation.optimise_rotation` (safe BO on side images).

The learned decisions read only camera images (and the gripper's own commands); the simulator's
ground truth is used only to score the outcome (``SheetScene.standing``, falls).

The models and their training are in :mod:`grasping.sheet.models`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from graspchain.errors import InputError

import numpy as np

from grasping.sheet.models import SheetModels
from sim.objects import get as get_object
from sim.objects.primitives import SheetSpec
from sim.tasks.sheet import Episode, SheetScene, SheetState, SheetTaskConfig


# -- episodes ----------------------------------------------------------------------------------------
@dataclass
class StandUpResult:
    """Outcome of one initial grasp + stand-up with learned models."""

    object: str
    success: bool
    d_close_m: float
    commands: list[tuple[str, float]]
    recoveries: int
    judged_end: bool
    seconds: float
    failure: str | None = None
    tilt_deg: float = 0.0


def _recoveries(commands: list[tuple[str, float]]) -> int:
    """Recovery motions: a stand-up ``down`` or ``open`` (the demonstrated re-grasp)."""
    return sum(m in ("down", "open") for m, _ in commands)


def lock_down(scene: SheetScene) -> None:
    """The initial grasp's fixed ``down`` to the ratchet-lock depth (no image read)."""
    c = scene.config
    scene.execute("down", c.approach_height_m - c.down_height_m)


def initial_grasp(scene: SheetScene, models: SheetModels) -> float:
    lock_down(scene)
    d = models.close_distance(scene.back_image())
    scene.execute("close", d)
    return d


def stand_up(scene: SheetScene, models: SheetModels, max_commands: int = 10) -> tuple[list, bool]:
    """Key-state loop (Fig. 5): returns the commands and whether the generator judged the end."""
    previous, commands = "close", []
    for _ in range(max_commands):
        done, motion, amount = models.generator.step(scene.back_image(), previous)
        if done:
            return commands, True
        scene.execute(motion, amount)
        commands.append((motion, float(amount)))
        previous = motion
    return commands, False


def stand_up_every_frame(scene: SheetScene, models: SheetModels, max_seconds: float = 15.0) -> tuple[list, bool]:
    """Baseline: query the every-frame generator at every frame and move by its increment."""
    previous, commands = "close", []
    period = 1.0 / scene.config.frame_rate_hz
    for _ in range(int(max_seconds / period)):
        done, motion, amount = models.baseline.step(scene.back_image(), previous)
        if done:
            return commands, True
        scene.step_motion(motion, amount, period)
        if commands and commands[-1][0] == motion:
            commands[-1] = (motion, commands[-1][1] + amount)
        else:
            commands.append((motion, float(amount)))
        previous = motion
    return commands, False


def stand_up_fixed(scene: SheetScene, lift_m: float) -> tuple[list, bool]:
    """Blind baseline: one ``up`` of ``lift_m`` (m) and end, no image read."""
    scene.execute("up", lift_m)
    return [("up", float(lift_m))], True


def mean_demonstrated_lift(models: SheetModels) -> float:
    """The mean ``up`` amount (m) of the key states the generator learned from (the blind
    baseline's lift)."""
    grnn = models.generator.grnns_.get("up")
    if grnn is None:
        raise InputError("the sheet generator has no 'up' GRNN (no demonstrated lift)")
    return float(np.mean(grnn.y_))


def sheet_preset(name: str) -> SheetSpec:
    """The sheet preset ``name``; :class:`InputError` for an unknown name or another object."""
    spec = get_object(name)
    if not isinstance(spec, SheetSpec):
        raise InputError(f"--object: expected a sheet preset, got {name!r}")
    return spec


def as_sheet(sheet: str | SheetSpec) -> SheetSpec:
    """``sheet`` itself when it is a :class:`SheetSpec`, else the preset (or object file) it names."""
    return sheet if isinstance(sheet, SheetSpec) else sheet_preset(sheet)


def new_scene(sheet: str | SheetSpec, seed: int, config: SheetTaskConfig = SheetTaskConfig()) -> SheetScene:
    """The workcell of episode ``seed`` with ``sheet`` (a spec, or a preset name; the sheet's
    placement, size and friction drawn from the seed); the caller closes it."""
    spec = as_sheet(sheet)
    return SheetScene(spec, Episode.draw(spec, config, np.random.default_rng([seed, 991])), config, seed=seed)


def failure_mode(state: SheetState) -> str | None:
    """Why a scored sheet state is not standing (ground truth, scoring only): ``"fell"`` off the
    table, ``"slipped"`` out of the fingers (touching neither, on the table), ``"not-upright"``
    (held, tilted outside 65-115 degrees); ``None`` when it stands."""
    if state.fallen:
        return "fell"
    if not state.held:
        return "slipped"
    if not state.vertical:
        return "not-upright"
    return None


def episode(sheet: str | SheetSpec, models: SheetModels, seed: int, baseline: bool = False,
            config: SheetTaskConfig = SheetTaskConfig(), fixed_lift_m: float | None = None) -> StandUpResult:
    """One randomised initial grasp + stand-up of ``sheet`` (a spec or a preset name) with learned
    models (``baseline``: the every-frame generator; ``fixed_lift_m``: the learned initial grasp,
    then the blind fixed lift instead of the generator)."""
    t0 = time.perf_counter()
    spec = as_sheet(sheet)
    scene = new_scene(spec, seed, config)
    try:
        d = initial_grasp(scene, models)
        if fixed_lift_m is not None:
            commands, judged = stand_up_fixed(scene, fixed_lift_m)
        else:
            commands, judged = (stand_up_every_frame if baseline else stand_up)(scene, models)
        ok = scene.standing()
        state = scene.sheet_state()
    finally:
        scene.close()
    return StandUpResult(object=spec.name, success=ok, d_close_m=d, commands=commands,
                         recoveries=_recoveries(commands), judged_end=judged, seconds=time.perf_counter() - t0,
                         failure=None if ok else failure_mode(state), tilt_deg=state.tilt_deg)


def summary(results: list[StandUpResult]) -> dict:
    n = len(results)
    return {"trials": n, "successes": int(sum(r.success for r in results)),
            "success_rate": (sum(r.success for r in results) / n) if n else 0.0,
            "recoveries": int(sum(r.recoveries for r in results)),
            "judged_end": int(sum(r.judged_end for r in results)),
            "mean_commands": float(np.mean([len(r.commands) for r in results])) if n else 0.0,
            "seconds": round(float(sum(r.seconds for r in results)), 1)}


def to_json(result: StandUpResult) -> dict:
    return {"object": result.object, "success": result.success, "d_close_m": round(result.d_close_m, 5),
            "commands": [[m, round(a, 5)] for m, a in result.commands], "recoveries": result.recoveries,
            "judged_end": result.judged_end, "failure": result.failure, "tilt_deg": round(result.tilt_deg, 1),
            "seconds": round(result.seconds, 2)}


__all__ = ["StandUpResult", "episode", "sheet_preset", "as_sheet", "new_scene", "failure_mode", "lock_down", "initial_grasp", "stand_up",
           "stand_up_every_frame", "stand_up_fixed", "mean_demonstrated_lift", "summary", "to_json"]
