"""The sheet stand-up on the ``sheet-v1`` population (``graspchain eval population --task sheet``).

One trial is one randomised episode of :func:`grasping.sheet.standup.episode` on a population
sheet with the trial seed (placement, yaw and the friction factor drawn from it by
:meth:`sim.tasks.sheet.Episode.draw`, the IR noise too): the learned initial grasp (eq. 1,
``d_close = GRNN_initial(IFEE(u_i))``), then the arm's stand-up. Success is
:meth:`SheetScene.standing` (after a 1 s hold the sheet stands at 65-115 degrees touching the
gripper); the failure mode is what the scene's scoring state tells
(:func:`grasping.sheet.standup.failure_mode`: ``fell``, ``slipped``, ``not-upright``;
``blow-up`` when the physics diverged). Stand-up only: the rotation (safe BO) is issue 24.

Arms, all on the shipped models (``trained/sheet``):

* ``key-state`` (METHOD): the key-state generator loop, what ``graspchain eval sheet`` runs;
* ``blind-fixed-lift`` (BASELINE): the learned initial grasp, then one ``up`` of the mean
  demonstrated lift (:func:`~grasping.sheet.standup.mean_demonstrated_lift`, 56.9 mm) and end,
  no image read during the stand-up;
* ``every-frame`` (OTHERS): the every-frame generator queried at every frame.

The controllers read only back-camera images; the scene's ground truth only scores.
"""

from __future__ import annotations

from dataclasses import dataclass

from graspchain.errors import InputError, SimulationError
from grasping.sheet.models import SheetModels
from grasping.sheet.standup import episode, mean_demonstrated_lift
from sim.objects.primitives import SheetSpec

METHOD = "key-state"
BASELINE = "blind-fixed-lift"
OTHERS = ("every-frame",)
DEFAULT_TRIALS = 2


@dataclass(frozen=True)
class Context:
    """The shipped sheet models and the blind baseline's lift (m)."""

    models: SheetModels
    lift_m: float


def context() -> Context:
    models = SheetModels.load()
    return Context(models, mean_demonstrated_lift(models))


def trial(ctx: Context, spec: SheetSpec, arm: str, seed: int) -> dict:
    """One episode of ``arm`` on ``spec`` with ``seed``: ``success``, ``failure`` and small figures
    (``d_close_mm``, the stand-up's number of ``commands`` and ``up_mm``, the sum of its commanded
    ``up`` amounts (the stage itself stops at 200 mm), whether the generator ``judged_end``, the
    scored ``tilt_deg``)."""
    if arm not in (METHOD, BASELINE, *OTHERS):
        raise InputError(f"sheet population arm: expected one of {METHOD}, {BASELINE}, {', '.join(OTHERS)}, "
                         f"got {arm!r}")
    try:
        r = episode(spec, ctx.models, seed, baseline=arm == "every-frame",
                    fixed_lift_m=ctx.lift_m if arm == BASELINE else None)
    except SimulationError:
        return {"success": False, "failure": "blow-up"}
    return {"success": r.success, "failure": r.failure, "d_close_mm": round(r.d_close_m * 1000, 2),
            "commands": len(r.commands), "up_mm": round(sum(a for m, a in r.commands if m == "up") * 1000, 2),
            "judged_end": r.judged_end, "tilt_deg": round(r.tilt_deg, 1)}
