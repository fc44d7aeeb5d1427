"""The pour task's population trial (``graspchain eval population --task pour``).

A trial is one episode of :mod:`grasping.pour.episodes`: the member bottle is put at one of the
seed's five validation positions (centre, +-10 cm along x and y; chosen from the trial seed),
plus the episodes' seeded 1 cm jitter and random yaw; the head camera renders one RGBD image,
perception finds the bottle, the arm chooses theta from what perception returned, and
:func:`sim.tasks.pour.run_trial` runs the staged task. Success is the task's (the bottle placed
upright after the 100 deg tilt); the failure is the failure mode of the stage that failed
(``squirt``, ``tilted_in_hand``, ``slipped``, ...; ``perception`` when no bottle was found).
Both arms see the same placement, image and perceived bottle for a seed (common random numbers).

Arms (neither reads the simulator's bottle; both see only the perceived bottle):

- :data:`METHOD` ``global-bo``: the shipped global model ``trained/global-bo.npz`` at the
  perceived grasp radius (:func:`grasping.pour.policy.grasp_block`, exactly what ``graspchain
  infer`` and ``graspchain eval bottle`` propose).
- :data:`BASELINE` ``nearest-training-theta``: the theta of the training bottle (A, B, C, the
  bottles the global model was trained on) whose perceived radius is nearest the perceived
  radius. Each training bottle's perceived radius is the mean of its trials' perceived radii
  in the model's sidecar (``meta.radii``, three clusters); its theta is its individual BO run's
  validated optimum (:data:`TRAINING_THETAS`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspchain.errors import ModelFileError, PerceptionError
from graspchain.io import read_json
from grasping.pour.episodes import VALIDATION_OFFSETS_M, act, observe, placement
from grasping.pour.policy import DEFAULT_MODEL, grasp_block

METHOD = "global-bo"
BASELINE = "nearest-training-theta"
DEFAULT_TRIALS = 2

TRAINING_THETAS = {
    "bottle-a": (3.8, 4.0, 5.3, 0.0),
    "bottle-b": (1.6, 2.8, 6.1, -0.005),
    "bottle-c": (1.8, 6.3, 4.2, 0.005),
}
"""Each training bottle's best theta (thumb, index, mrl rad, height offset m): the robust
predicted optimum of its seed-0 ``train bo`` run, the runs the global model pools
(docs/bottle.md "Training", ``validation.individual-bottle-*`` of docs/runs/bottle.json;
validated at 68 %, 100 % and 60 % on the training bottles). Chosen over the two grid samples,
which were validated on bottle A only (80 % and 68 %, within the 25-trial noise of the
individual optimum's 68 %), so every training bottle's theta comes from the same rule."""


@dataclass(frozen=True)
class Context:
    """The training bottles' mean perceived radii (m), A to C."""

    training_radii_m: tuple[float, ...]


def training_bottle_radii(sidecar) -> tuple[float, ...]:
    """Mean perceived grasp radius (m) of each training bottle, in radius order: the sidecar's
    ``meta.radii`` split at its two widest gaps (the three bottles are 7-8 mm apart)."""
    r = np.sort(np.asarray(read_json(sidecar, "global model sidecar")["meta"]["radii"], dtype=float))
    cuts = np.sort(np.argsort(np.diff(r))[-2:]) + 1
    groups = np.split(r, cuts)
    if len(groups) != 3 or min(np.diff(r)[cuts - 1]) < 0.003:
        raise ModelFileError("meta.radii: expected the perceived radii of three training bottles, >= 3 mm apart",
                             source=str(sidecar))
    return tuple(float(g.mean()) for g in groups)


def context() -> Context:
    """The shipped global model's training bottles' radii, read once per worker (the policy
    loads the model and its choice table once per process on the first trial)."""
    return Context(training_bottle_radii(DEFAULT_MODEL.with_suffix(".json")))


def nearest_training_bottle(ctx: Context, radius_m: float) -> str:
    """The training bottle whose mean perceived radius is nearest ``radius_m`` (m)."""
    names = tuple(TRAINING_THETAS)
    return names[int(np.argmin(np.abs(np.asarray(ctx.training_radii_m) - radius_m)))]


def trial_position(seed: int) -> tuple[float, float]:
    """The nominal table position (m) of a trial: one of the seed's validation positions."""
    k = int(np.random.default_rng([int(seed), 21]).integers(len(VALIDATION_OFFSETS_M)))
    return VALIDATION_OFFSETS_M[k]


def trial(ctx: Context, spec, arm: str, seed: int) -> dict:
    """One pour episode of ``arm`` on squeezable bottle ``spec`` (see the module docstring)."""
    position = trial_position(seed)
    place = placement(position, seed)
    out: dict = {"position_xy": list(position)}
    try:
        target, det = observe(spec, place, seed, aim_xy=position)
    except PerceptionError:
        return {**out, "success": False, "failure": "perception", "stage": "none", "penalty": 100.0}
    if arm == METHOD:
        block = grasp_block(det)  # the default, shipped model, as infer
        theta = (block["thumb_rad"], block["index_rad"], block["mrl_rad"], block["height_offset_m"])
    elif arm == BASELINE:
        out["nearest"] = nearest_training_bottle(ctx, det.grasp_radius_m)
        theta = TRAINING_THETAS[out["nearest"]]
    else:
        raise ValueError(f"unknown arm {arm!r}")  # programming error: the runner passes METHOD or BASELINE
    result = act(spec, place, target, theta, seed)
    return {**out, "success": result.success, "failure": result.failure, "stage": result.stage,
            "penalty": result.penalty, "perceived_radius_m": round(float(det.grasp_radius_m), 5),
            "theta": [round(float(v), 4) for v in theta]}
