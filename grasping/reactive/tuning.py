"""Tuning the reactive controller's gains with Bayesian optimisation (seed 000, section 3.3 and
Algorithm 1), evaluating gains, and the gain files under ``trained/``.

Search space. Each gain ``g_j`` (mm of width per unit of state per 70 Hz sample) is searched
as ``log10 |g_j|`` on a grid (``G = -10**theta``, see :mod:`grasping.reactive.controller` for the sign).
The upper end follows the seed's rule: the smallest value the sensor registers when grasping
an object (``min_registered``: five resolution steps, 0.5 N for ``F_t``, 1.0 N for ``F_z``,
0.0125 N m for ``tau_z``) times a larger gain would command more than the actuator can move in
one sample (``max_speed / rate`` = 110 mm/s / 70 Hz = 1.57 mm), so the gripper would overshoot
for any object. The lower end is four decades lower, where the controller is as good as off: a
1 N error moves the fingers by 0.16 µm per sample (0.011 mm/s, less than 0.4 mm in a 30 s
route). ``G_init`` is the centre of
the (logarithmic) box, equally far from every side, as in the seed.

Training (Algorithm 1): iteration 1 runs ``G_init``; every iteration runs one training
pick-and-place (:func:`sim.tasks.routes.get` ``"train"``, a new seeded perturbation each
cycle), computes ``J`` (eq. 3.4; a failed grasp counts as gone: the penalty ``rho`` applies
from the moment the cup crushed or the object slipped or dropped, see :func:`trial_cost`) and
tells the optimiser ``J`` itself (eq. 3.7: ``J`` is the GP; a GP on ``log J`` was tried and is
risk-seeking: with one noisy trial per gain set, the geometric mean of a lucky success,
J ≈ 2, and a drop, J ≈ 1700, beats a gain that holds every time with J ≈ 190, and the tuned
gains then dropped the bottle in the shake test). The optimiser
(:class:`learning.bo.BayesianOptimizer`, RBF kernel, probability of improvement; see
:data:`OPTIMISER`) asks ``INITIAL_POINTS - 1`` space-filling points after ``G_init`` (a Latin
hypercube around the centre: with one observation every unseen point ties and PI took the
same corner of the box twice), then PI. The GP's lengthscales are bounded below by two grid
steps: one cycle is a noisy measurement (the same gains held the bottle with J = 1.5 and
dropped it with J = 1737), and without the bound the GP explained every drop by a spike
between neighbouring grid points (fitted lengthscales of 0.03 with zero noise), so the
posterior mean was the single lucky value and PI kept sampling it. After ``M`` iterations
``G_opt`` is the tried gain set with the lowest posterior mean of ``J`` (see
:func:`summarise_training`). Every iteration is one JSONL line, so a killed training resumes
where it stopped.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from graspchain.config import require
from graspchain.errors import InputError
from graspchain.io import atomic_write_text, read_json
from graspchain.modelfile import load_arrays, save_arrays
from graspchain.paths import TRAINED_DIR
from grasping.reactive.controller import STATE_NAMES, FixedForceController, ReactiveConfig, ReactiveController
from learning.bo import PRE_ISSUE23, BayesianOptimizer
from learning.domain import DiscreteDomain
from sim.objects.contents import get as get_object
from sim.tasks.pick_place import ORACLE_PLAN, OUTCOMES, TrialConfig, plan_description, run_trial
from sim.tasks.routes import get as get_route

GAINS_KIND = "reactive-gains"
GAINS_VERSION = 1
LOG_FORMAT = "graspchain-reactive-training"
EVAL_SEED_BASE = 100_000
INITIAL_POINTS = 4
"""``G_init`` plus three space-filling points before PI takes over."""
OPTIMISER = {"acquisition": "pi", "kernel": "rbf", "initial_design": "maximin", "n_initial": INITIAL_POINTS,
             "min_lengthscale": 0.1}
"""The optimiser's settings (recorded in every training log's header): ``min_lengthscale`` is
two grid steps of a 21-point axis, as a fraction of the axis."""


def _optimiser(domain: DiscreteDomain, settings: dict, seed: int) -> BayesianOptimizer:
    pinned = dict(PRE_ISSUE23, acquisition=settings["acquisition"], kernel=settings["kernel"],
                  initial_design=settings.get("initial_design", "random"),
                  min_lengthscale=settings.get("min_lengthscale", 0.01))
    return BayesianOptimizer(domain, n_initial=settings.get("n_initial", 0), random_state=int(seed), **pinned)


@dataclass(frozen=True)
class SearchSpace:
    """The gain grid: per state ``points`` values of ``log10 |g|`` from ``log10(upper) -
    decades`` to ``log10(upper)``; ``upper`` in mm per N, mm per N, mm per N m."""

    upper: tuple[float, float, float]
    decades: float = 4.0
    points: int = 21

    def __post_init__(self) -> None:
        require(len(self.upper) == 3 and all(u > 0 for u in self.upper), "upper", "three positive gains",
                self.upper)
        require(self.decades > 0, "decades", "a positive number of decades", self.decades)
        require(self.points >= 3 and self.points % 2 == 1, "points", "an odd number >= 3", self.points)

    def domain(self) -> DiscreteDomain:
        hi = np.log10(np.asarray(self.upper, dtype=float))
        return DiscreteDomain([np.round(np.linspace(h - self.decades, h, self.points), 6) for h in hi])

    def centre(self) -> np.ndarray:
        """``theta`` of ``G_init``: the middle grid point of every axis."""
        return np.array([axis[self.points // 2] for axis in self.domain().axes])

    @staticmethod
    def gains(theta) -> np.ndarray:
        """Gains ``G = -10**theta`` (3,)."""
        return -np.power(10.0, np.asarray(theta, dtype=float))

    def describe(self) -> dict:
        lo = [u / 10 ** self.decades for u in self.upper]
        return {"upper": list(self.upper), "lower": lo, "decades": self.decades, "points": self.points,
                "g_init": self.gains(self.centre()).tolist(), "states": list(STATE_NAMES)}


def search_space(trial: TrialConfig = TrialConfig(), control: ReactiveConfig = ReactiveConfig(),
                 min_registered: tuple[float, float, float] | None = None) -> SearchSpace:
    """The seed's search space from the actuator speed and the sensor resolution (module doc)."""
    res = trial.sensor.resolution
    if min_registered is None:
        min_registered = (5 * res[0], 5 * res[2], 5 * res[5])
    step_mm = 1000.0 * trial.gripper.max_speed_mps / control.rate_hz
    return SearchSpace(upper=tuple(float(step_mm / m) for m in min_registered))


def trial_cost(ctrl: ReactiveController, result) -> float | None:
    """Eq. 3.4 over the reactive part of a finished trial, with every failure counted as the
    object being gone: besides the samples where the sensors read no grip (``rho`` of the
    controller), ``rho`` applies at every sample from the moment the physics says the trial
    failed (``result.failure_time_s``: the cup crushed, the object slid or turned past the slip
    threshold, or dropped). Without it a gain that crushes the paper cup, or lets the bottle
    slip past the threshold, costs less than one that holds it (it squeezes for a moment, or
    not at all, and then tracks), and the optimiser learned to crush and to slip. ``None`` when the
    controller never reached its reactive phase."""
    return ctrl.cost(gone_from_s=result.failure_time_s) if ctrl.log["e"] else None


def run_cycle(object_name: str, route: str, gains, seed: int, control: ReactiveConfig = ReactiveConfig(),
              trial: TrialConfig = TrialConfig()) -> tuple[dict, ReactiveController, object]:
    """One trial of ``gains`` on ``route``; returns ``(record, controller, result)``."""
    ctrl = ReactiveController(gains, control)
    res = run_trial(get_object(object_name), get_route(route), ctrl, seed=seed, config=trial)
    record = res.summary()
    record["J"] = trial_cost(ctrl, res)
    record["gains"] = [float(g) for g in ctrl.gains]
    return record, ctrl, res


# -- training (Algorithm 1) ------------------------------------------------------------------------
def _read_log(path: Path) -> list[dict]:
    """The records of a JSONL log; a last line cut short by a crash is dropped."""
    if not path.exists():
        return []
    lines = [ln for ln in path.read_text(encoding="utf-8").splitlines() if ln.strip()]
    records = []
    for n, line in enumerate(lines, 1):
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError:
            if n == len(lines):
                break
            raise InputError(f"line {n} is not valid JSON (expected one training record per line)",
                             source=str(path)) from None
    return records


def _append(path: Path, record: dict) -> None:
    with path.open("a", encoding="utf-8") as fh:
        fh.write(json.dumps(record, sort_keys=True) + "\n")
        fh.flush()
        os.fsync(fh.fileno())


def train(object_name: str, log_path: str | Path, iterations: int = 30, seed: int = 0, resume: bool = False,
          control: ReactiveConfig = ReactiveConfig(), trial: TrialConfig = TrialConfig(),
          on_iteration: Callable[[dict], None] | None = None) -> dict:
    """Algorithm 1 for ``object_name``: ``iterations`` training cycles, one JSONL line each in
    ``log_path``. With ``resume`` the logged iterations are replayed into the optimiser and the
    training continues; without it an existing log is an error. Returns the summary (``G_init``,
    ``G_opt``, ``J`` per iteration)."""
    get_object(object_name)
    require(iterations >= 1, "iterations", "a positive number of iterations", iterations)
    path = Path(log_path)
    space = search_space(trial, control)
    header = {"format": LOG_FORMAT, "object": object_name, "seed": int(seed), "space": space.describe(),
              "objective": "J with failure penalty", "plan": plan_description(trial), **OPTIMISER}
    records = _read_log(path)
    if records and resume:  # drop a line cut by a crash before appending to the log
        atomic_write_text(path, "".join(json.dumps(r, sort_keys=True) + "\n" for r in records))
    if records and not resume:
        raise InputError("training log exists (pass --resume to continue it, or choose another --log)",
                         source=str(path))
    if records:
        head = {"plan": ORACLE_PLAN, **records[0]}  # a log without a plan ran the oracle plan
        if {k: head.get(k) for k in header} != header:
            raise InputError("training log belongs to another object, seed, search space, grasp plan or "
                             f"optimiser setting (expected {header['object']!r}, seed {seed}, plan "
                             f"{header['plan']}, {OPTIMISER})", source=str(path))
    else:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("", encoding="utf-8")
        _append(path, header)
        records = [header]
    done = [r for r in records[1:] if r.get("event") == "iteration"]
    bo = _optimiser(space.domain(), header, seed)
    for r in done:
        bo.tell(r["theta"], r["J"])
    for it in range(len(done), iterations):
        theta = space.centre() if it == 0 else bo.ask()
        record, ctrl, _ = run_cycle(object_name, "train", space.gains(theta), seed * 1000 + it, control, trial)
        how = "init" if it == 0 else ("space-filling" if it < header["n_initial"] else header["acquisition"])
        record.update(event="iteration", iteration=it + 1, theta=[float(v) for v in theta], how=how)
        bo.tell(theta, record["J"])
        _append(path, record)
        done.append(record)
        if on_iteration is not None:
            on_iteration(record)
    return summarise_training(header, done)


def summarise_training(header: dict, iterations: list[dict]) -> dict:
    """``G_opt`` is the tried gain set with the lowest GP posterior mean of ``J`` (one
    training cycle per gain set is a noisy measurement: a marginal gain can be lucky once);
    ``best_observed`` is the single lowest ``J``."""
    space = SearchSpace(**{k: (tuple(v) if k == "upper" else v) for k, v in header["space"].items()
                           if k in ("upper", "decades", "points")})
    bo = _optimiser(space.domain(), header, header["seed"])
    for r in iterations:
        bo.tell(r["theta"], r["J"])
    mean, _ = bo.predict(np.asarray([r["theta"] for r in iterations]))
    k = int(np.argmin(mean))
    best = iterations[k]
    lowest = min(iterations, key=lambda r: r["J"])
    return {"object": header["object"], "iterations": len(iterations), "g_init": iterations[0]["gains"],
            "g_opt": best["gains"], "theta_opt": best["theta"], "best_iteration": best["iteration"],
            "J_init": iterations[0]["J"], "J_opt": best["J"], "J_opt_predicted": float(mean[k]),
            "best_observed": {"iteration": lowest["iteration"], "J": lowest["J"], "gains": lowest["gains"]},
            "J": [r["J"] for r in iterations], "outcomes": [r["outcome"] for r in iterations],
            "gains": [r["gains"] for r in iterations], "space": header["space"]}


def read_training(log_path: str | Path) -> dict:
    """The summary of a (finished or partial) training log."""
    path = Path(log_path)
    records = _read_log(path)
    if not records or records[0].get("format") != LOG_FORMAT:
        raise InputError(f"not a reactive training log (expected a first line with \"format\": \"{LOG_FORMAT}\")",
                         source=str(path))
    its = [r for r in records[1:] if r.get("event") == "iteration"]
    if not its:
        raise InputError("training log holds no iteration yet", source=str(path))
    return summarise_training(records[0], its)


# -- gain files ---------------------------------------------------------------------------------
def save_gains(path: str | Path, gains, meta: dict) -> Path:
    """Write gains (3,) as a pickle-free model file (``.npz`` + ``.json`` sidecar)."""
    return save_arrays(path, {"gains": np.asarray(gains, dtype=float)}, kind=GAINS_KIND, version=GAINS_VERSION,
                       meta=meta)


def load_gains(path: str | Path) -> np.ndarray:
    """Gains (3,) from a model file written by :func:`save_gains`, or from a JSON file holding
    ``{"gains": [g_t, g_z, g_tau]}``."""
    p = Path(path)
    if p.suffix == ".json" and p.is_file():
        data = read_json(p, "gains file")
        if isinstance(data, dict) and data.get("format") == "graspchain-model":
            p = p.with_suffix(".npz")
        else:
            g = data.get("gains") if isinstance(data, dict) else None
            if not (isinstance(g, list) and len(g) == 3 and all(isinstance(v, (int, float)) for v in g)):
                raise InputError('expected {"gains": [g_t, g_z, g_tau]} (three numbers)', source=str(p))
            return np.asarray(g, dtype=float)
    arrays, _ = load_arrays(p, kind=GAINS_KIND, version=GAINS_VERSION)
    g = arrays.get("gains")
    if g is None or g.shape != (3,) or not np.all(np.isfinite(g)):
        raise InputError("model file holds no 'gains' array of three finite numbers", source=str(p))
    return g


def trained_path(object_name: str, root: str | Path = TRAINED_DIR) -> Path:
    return Path(root) / f"reactive-{object_name}.npz"


# -- evaluation ---------------------------------------------------------------------------------
def _eval_trial(_ctx, task: tuple) -> dict:
    object_name, route, s, gains, fixed_force_n, control, trial = task
    spec, r = get_object(object_name), get_route(route)
    if fixed_force_n is not None:
        return run_trial(spec, r, FixedForceController(fixed_force_n), seed=s, config=trial).summary()
    ctrl = ReactiveController(gains, control)
    res = run_trial(spec, r, ctrl, seed=s, config=trial)
    rec = res.summary()
    rec["J"] = trial_cost(ctrl, res)
    return rec


def evaluate(object_name: str, route: str, trials: int = 10, gains=None, fixed_force_n: float | None = None,
             seed: int = 0, control: ReactiveConfig = ReactiveConfig(), trial: TrialConfig = TrialConfig(),
             on_trial: Callable[[dict], None] | None = None, workers: int = 1, backend: str = "local",
             address: str | None = None) -> dict:
    """``trials`` seeded trials (seeds ``EVAL_SEED_BASE + 1000 * seed + i``) of ``gains`` (or of
    the fixed-force grasp when ``fixed_force_n`` is given) on ``route``; success rate and the
    count of every outcome. Trials run on ``workers`` local processes or on Ray (see
    :mod:`grasping.backends`); ``on_trial`` sees them in seed order whatever the backend."""
    from grasping.backends import imap_ordered

    require(trials >= 1, "trials", "a positive number of trials", trials)
    get_object(object_name), get_route(route)  # fail early on a bad name
    counts = {k: 0 for k in OUTCOMES}
    g = None if gains is None else tuple(float(v) for v in np.asarray(gains).ravel())
    tasks = [(object_name, route, EVAL_SEED_BASE + 1000 * seed + i, g, fixed_force_n, control, trial)
             for i in range(trials)]
    records: list[dict] = []
    for _, rec in imap_ordered(_eval_trial, tasks, workers=workers, backend=backend, address=address):
        counts[rec["outcome"]] += 1
        records.append(rec)
        if on_trial is not None:
            on_trial(rec)
    out = {"object": object_name, "route": route, "trials": trials,
           "success_rate": counts["success"] / trials, "counts": counts,
           "max_normal_n": max(r["max_normal_n"] for r in records),
           "wall_s": round(sum(r["wall_s"] for r in records), 2), "plan": plan_description(trial)}
    if fixed_force_n is not None:
        out["controller"] = {"fixed_force_n": fixed_force_n}
    else:
        out["controller"] = {"gains": [float(g) for g in np.asarray(gains, float)]}
        js = [r["J"] for r in records if r.get("J") is not None]
        out["J_mean"] = float(np.mean(js)) if js else None
    out["per_trial"] = [{"seed": EVAL_SEED_BASE + 1000 * seed + i, "outcome": r["outcome"],
                         "max_normal_n": r["max_normal_n"], "max_slip_m": r["max_slip_m"]}
                        for i, r in enumerate(records)]
    return out
