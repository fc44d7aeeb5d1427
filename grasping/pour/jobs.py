"""The seed-001 training and evaluation jobs on the pour episodes (resumable JSONL trial logs).

- :func:`train_bo`: an individual model, the seed's protocol (5 random + 50 BO iterations,
  shrink to the hyperrectangle of predicted P <= -200, 25 more) on one bottle.
- :func:`train_global`: the global model, one GP on (theta, perceived radius) from the trials of
  several individual runs, saved with :meth:`learning.global_model.GlobalModel.save`.
- :func:`finetune`: the global model's prediction for the bottle's perceived radius as the prior
  mean (seed eqs. 3-5) and ``trials`` more BO iterations.
- :func:`evaluate`: the seed's validation (5 positions x 5 repetitions) of a policy (a global
  model, an individual/fine-tuned run's predicted optimum, or a fixed theta).
- :func:`grid_search`: the 375 evenly spaced samples baseline.

Logs: one JSON object per line. The first line is the job's ``config`` record (the optimiser's
history header plus ``job``); then one ``trial`` record per trial (the optimiser's event plus
the whole episode record) and the ``shrink`` record where the domain shrank. A job started
again with ``resume=True`` replays the log (the optimiser re-fits on the same observations and
asks the same next points) and continues; a torn last line from a crash is dropped.
Trial ``i`` of a job with seed ``s`` runs episode seed ``s * 10000 + i``.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from graspchain.errors import InputError
from graspchain.io import TrialLog
from grasping.pour.episodes import (Episode, EpisodeConfig, observe, placement, run_episode, run_episodes,
                                    validation_episodes)
from grasping.pour.policy import ROBUST_KAPPA
from grasping.pour.domain import hey5_domain
from learning.bo import PRE_ISSUE23, BayesianOptimizer, run_two_stage
from learning.domain import DiscreteDomain
from learning.global_model import GlobalModel
from sim.objects.squeezable import squeezable
from sim.tasks.pour import SUCCESS_PENALTY

GRID_SIZES = (5, 5, 5, 3)  # 375 evenly spaced samples: thumb, index, mrl, height offset


# -- JSONL logs ------------------------------------------------------------------------------------
def _open_log(path, job: dict, resume: bool) -> tuple[TrialLog, list[dict]]:
    """The log and its records: existing ones (``resume``, job header checked) or none."""
    log = TrialLog(path)
    if not log.exists():
        log.path.parent.mkdir(parents=True, exist_ok=True)
        return log, []
    if not resume:
        raise InputError("trial log already exists: pass --resume to continue it or choose another --log",
                         source=str(log.path))
    records = log.read()
    if not records or records[0].get("event") != "config":
        raise InputError("line 1: expected the job's config record", source=str(log.path))
    have = records[0].get("job", {})
    for key, value in job.items():
        if have.get(key) != value:
            raise InputError(f"the log was written by another job: {key} is {have.get(key)!r}, this job has "
                             f"{value!r}", source=str(log.path))
    return log, records


def _summary(trials: Sequence[dict]) -> dict:
    """Counts over trial records: successes, stages, failure modes, first success (1-based)."""
    pen = [float(t["y"] if "y" in t else t["penalty"]) for t in trials]
    succ = [p <= SUCCESS_PENALTY for p in pen]
    stages: dict[str, int] = {}
    failures: dict[str, int] = {}
    for t in trials:
        ep = t.get("episode", t)
        stages[ep.get("stage", "none")] = stages.get(ep.get("stage", "none"), 0) + 1
        f = ep.get("failure") or "none"
        failures[f] = failures.get(f, 0) + 1
    first = next((i + 1 for i, s in enumerate(succ) if s), None)
    return {"trials": len(pen), "successes": int(sum(succ)), "success_rate": float(np.mean(succ)) if pen else 0.0,
            "first_success_trial": first, "mean_penalty": float(np.mean(pen)) if pen else None,
            "best_penalty": float(min(pen)) if pen else None, "stages": stages, "failures": failures}


def _progress(total: int, desc: str, done: int = 0, enabled: bool = True):
    from tqdm import tqdm

    off = {} if enabled else {"disable": True}  # unset when enabled, so that TQDM_DISABLE=1 still turns it off
    return tqdm(total=total, initial=done, desc=desc, unit="trial", leave=False, dynamic_ncols=True, **off)


# -- individual models ---------------------------------------------------------------------------
def _objective(bottle: str, seed: int, opt: BayesianOptimizer, config: EpisodeConfig, last: dict) -> Callable:
    def objective(x: np.ndarray) -> float:
        ep = Episode(bottle, (0.0, 0.0), seed=seed * 10000 + opt.n_observations, theta=tuple(float(v) for v in x))
        rec = run_episode(ep, config)
        last.clear()
        last.update(rec)
        return float(rec["penalty"])

    return objective


def _run_bo(opt: BayesianOptimizer, log: TrialLog, records: list[dict], job: dict, bottle: str, seed: int,
            n_stage1: int, n_stage2: int, config: EpisodeConfig, desc: str, progress: bool) -> BayesianOptimizer:
    history = [(r["x"], r["y"]) for r in records if r.get("event") == "trial"]
    total = opt.n_initial + n_stage1 + n_stage2
    bar = _progress(total, desc, len(history), progress)
    last: dict = {}

    def callback(rec: dict) -> None:
        if rec.get("event") == "config":
            rec = dict(rec, job=job)
            log.start(rec)
            return
        if rec.get("event") == "trial":
            rec = dict(rec, episode=dict(last), ask=dict(opt.last_ask))
            bar.update(1)
            bar.set_postfix(best=rec.get("best_y"))
        log.append(rec)

    try:
        run_two_stage(_objective(bottle, seed, opt, config, last), opt, n_stage1=n_stage1, n_stage2=n_stage2,
                      history=history, callback=callback)
    finally:
        bar.close()
    return opt


def train_bo(bottle: str, log_path, *, seed: int = 0, resume: bool = False, n_initial: int = 5,
             n_stage1: int = 50, n_stage2: int = 25, acquisition: str = "ei", initial_design: str = "maximin",
             config: EpisodeConfig = EpisodeConfig(), progress: bool = True) -> dict:
    """One individual model on ``bottle`` (the seed's 5 + 50 + shrink + 25 protocol). The 5
    initial points are a space-filling design (``initial_design="maximin"``: the domain centre
    and a maximin Latin hypercube, :func:`learning.bo.maximin_design`) or, as in the seed,
    uniform random draws (``"random"``). ``progress``: a trial bar on stderr."""
    squeezable(bottle)
    job = {"kind": "bo", "bottle": bottle, "seed": int(seed), "schedule": [n_initial, n_stage1, n_stage2],
           "acquisition": acquisition, "initial_design": initial_design}
    log, records = _open_log(log_path, job, resume)
    settings = dict(PRE_ISSUE23, acquisition=acquisition, initial_design=initial_design)
    opt = BayesianOptimizer(hey5_domain(), n_initial=n_initial, random_state=int(seed), **settings)
    _run_bo(opt, log, records, job, bottle, seed, n_stage1, n_stage2, config, f"bo {bottle}", progress)
    return _run_report(log, opt)


def _run_report(log: TrialLog, opt: BayesianOptimizer) -> dict:
    records = log.read()
    trials = [r for r in records if r.get("event") == "trial"]
    theta, pred = predicted_optimum(opt)
    shrink = next((r for r in records if r.get("event") == "shrink"), None)
    asks = [r["ask"]["seconds"] for r in trials if r.get("ask", {}).get("how") not in (None, "random", "sobol", "flat-sobol")]
    return {"log": str(log.path), **_summary(trials), "predicted_optimum": theta.tolist(),
            "predicted_penalty": pred, "shrink": shrink,
            "mean_trial_wall_s": float(np.mean([r["episode"].get("wall_time_s", 0.0) for r in trials])) if trials else None,
            "mean_ask_s": float(np.mean(asks)) if asks else None}


def predicted_optimum(opt: BayesianOptimizer, kappa: float = ROBUST_KAPPA,
                      candidates: int = 4096) -> tuple[np.ndarray, float]:
    """The model's optimum (the theta the seed validates for an individual or fine-tuned
    model): among the ``candidates`` current-domain points of least posterior mean, the one of
    least ``mean + kappa * std`` (the global model's robust choice, ``kappa = 0``: the least
    mean); returns it and its predicted mean."""
    post = opt.posterior()
    mean = post.mean()
    if kappa == 0:
        i = int(np.argmin(mean))
        return opt.domain.point(i), float(mean[i])
    m = min(candidates, mean.size)
    idx = np.sort(np.argpartition(mean, m - 1)[:m]) if m < mean.size else np.arange(mean.size)
    j = int(idx[int(np.argmin(mean[idx] + kappa * post.std_at(idx)))])
    return opt.domain.point(j), float(mean[j])


def load_run(log_path) -> BayesianOptimizer:
    """Rebuild the optimiser of a ``train bo`` or ``train finetune`` log."""
    log = TrialLog(log_path)
    records = log.read()
    if not records or records[0].get("event") != "config":
        raise InputError("line 1: expected the job's config record", source=str(log.path))
    job = records[0].get("job", {})
    prior = None
    if job.get("kind") == "finetune":
        prior = GlobalModel.load(job["model"]).prior_for(job["radius_m"])
    return BayesianOptimizer.from_history(records, prior_mean=prior)


def run_samples(log_path) -> tuple[np.ndarray, np.ndarray, np.ndarray, str]:
    """``(theta (n, 4), penalty (n,), perceived radius (n,), bottle)`` of a ``train bo`` log; a
    trial whose perception failed gets the run's median radius."""
    records = TrialLog(log_path).read()
    trials = [r for r in records if r.get("event") == "trial"]
    if not trials:
        raise InputError("the log holds no trials", source=str(log_path))
    radii = [r["episode"].get("perceived", {}).get("grasp_radius_m") for r in trials]
    med = float(np.median([v for v in radii if v is not None])) if any(v is not None for v in radii) else None
    if med is None:
        raise InputError("no trial of the log perceived the bottle", source=str(log_path))
    theta = np.array([r["x"] for r in trials], dtype=float)
    y = np.array([r["y"] for r in trials], dtype=float)
    radius = np.array([med if v is None else v for v in radii], dtype=float)
    return theta, y, radius, str(records[0].get("job", {}).get("bottle", "?"))


# -- global model and fine-tuning -------------------------------------------------------------
def train_global(logs: Sequence, out_path) -> dict:
    """Fit the global model on the trials of individual-run ``logs`` and save it to ``out_path``."""
    thetas, ys, rs, names = [], [], [], []
    for path in logs:
        theta, y, r, name = run_samples(path)
        thetas.append(theta)
        ys.append(y)
        rs.append(r)
        names.append(name)
    model = GlobalModel(hey5_domain()).fit(np.vstack(thetas), np.concatenate(ys), np.concatenate(rs))
    path = model.save(out_path)
    best = {}
    for name, r in zip(names, rs):
        theta, pred, std = model.best_for(float(np.median(r)), kappa=ROBUST_KAPPA)
        best[name] = {"radius_m": float(np.median(r)), "theta": theta.tolist(), "predicted_penalty": pred,
                      "penalty_std": std}
    return {"model": str(path), "bottles": names, "samples": int(sum(len(y) for y in ys)), "best_for": best}


def perceived_radius(bottle: str, seed: int, config: EpisodeConfig = EpisodeConfig()) -> float:
    """The grasp radius perception reports for ``bottle`` at the table centre (episode ``seed``)."""
    target, _ = observe(squeezable(bottle), placement((0.0, 0.0), seed, config), seed, config, aim_xy=(0.0, 0.0))
    return target.radius_m


def finetune(bottle: str, model_path, log_path, *, trials: int = 20, seed: int = 0, resume: bool = False,
             config: EpisodeConfig = EpisodeConfig(), progress: bool = True) -> dict:
    """Transfer learning: the global model at the bottle's perceived radius as prior mean, then
    ``trials`` BO iterations (the first asks the prior's minimum)."""
    model = GlobalModel.load(model_path)
    radius = perceived_radius(bottle, seed * 10000 + 9999, config)
    job = {"kind": "finetune", "bottle": bottle, "seed": int(seed), "trials": int(trials),
           "model": str(model_path), "radius_m": round(radius, 6)}
    log, records = _open_log(log_path, job, resume)
    prior = model.prior_for(job["radius_m"])
    opt = BayesianOptimizer(hey5_domain(), prior_mean=prior, random_state=int(seed), **PRE_ISSUE23)
    before = model.best_for(job["radius_m"], kappa=ROBUST_KAPPA)
    _run_bo(opt, log, records, job, bottle, seed, int(trials), 0, config, f"finetune {bottle}", progress)
    report = _run_report(log, opt)
    report["before"] = {"theta": before[0].tolist(), "predicted_penalty": before[1]}
    report["radius_m"] = job["radius_m"]
    return report


# -- evaluation ---------------------------------------------------------------------------------
def resolve_policy(model: str | None, theta: Sequence[float] | None) -> dict:
    """``{"model": path}`` for a global model (.npz), ``{"theta": [...]}`` for a run log's
    predicted optimum (.jsonl) or an explicit theta."""
    if theta is not None:
        if model is not None:
            raise InputError("give either --model or --theta, not both")
        arr = np.asarray(theta, dtype=float)
        domain = hey5_domain()
        if arr.shape != (4,) or not np.all((arr >= domain.lower - 1e-9) & (arr <= domain.upper + 1e-9)):
            raise InputError(f"--theta: expected 4 values inside Table 1 ({domain.lower.tolist()} .. "
                             f"{domain.upper.tolist()}), got {arr.tolist()}")
        return {"theta": arr.tolist(), "source": "theta"}
    if model is None:
        raise InputError("expected --model PATH (.npz global model or .jsonl run log) or --theta")
    if str(model).endswith(".jsonl"):
        theta_star, pred = predicted_optimum(load_run(model))
        return {"theta": theta_star.tolist(), "source": str(model), "predicted_penalty": pred}
    if not str(model).endswith(".npz"):
        raise InputError(f"--model: expected a .npz global model or a .jsonl run log, got {model!r}")
    GlobalModel.load(model)  # fail early on a bad file
    return {"model": str(model), "source": str(model)}


def evaluate(bottle: str, policy: dict, *, seed: int = 0, repetitions: int = 5, workers: int = 1,
             config: EpisodeConfig = EpisodeConfig(), backend: str = "local", address: str | None = None,
             progress: bool = True) -> dict:
    """The seed's validation of ``policy`` (see :func:`resolve_policy`) on ``bottle``."""
    squeezable(bottle)
    kwargs = {"theta": tuple(policy["theta"])} if "theta" in policy else {"model": policy["model"]}
    eps = validation_episodes(bottle, seed=seed, repetitions=repetitions, **kwargs)
    bar = _progress(len(eps), f"eval {bottle}", enabled=progress)
    try:
        recs = run_episodes(eps, workers, config, progress=lambda r: bar.update(1), backend=backend, address=address)
    finally:
        bar.close()
    per_pos = {}
    for r in recs:
        per_pos.setdefault(str(r["position"]), []).append(bool(r["success"]))
    thetas = sorted({tuple(r["theta"]) for r in recs if "theta" in r})
    return {"bottle": bottle, "policy": policy, **_summary(recs),
            "success_by_position": {k: float(np.mean(v)) for k, v in per_pos.items()},
            "thetas": [list(t) for t in thetas],
            "mean_trial_wall_s": float(np.mean([r.get("wall_time_s", 0.0) for r in recs]))}


def grid_domain() -> DiscreteDomain:
    """375 evenly spaced samples of Table 1 (5 x 5 x 5 joint values x 3 heights), on its 0.1 rad /
    5 mm steps."""
    full = hey5_domain()
    axes = []
    for axis, n in zip(full.axes, GRID_SIZES):
        idx = np.round(np.linspace(0, axis.size - 1, n)).astype(int)
        axes.append(axis[idx])
    return DiscreteDomain(axes)


def grid_search(bottle: str, log_path, *, seed: int = 0, resume: bool = False, workers: int = 1,
                config: EpisodeConfig = EpisodeConfig(), backend: str = "local", address: str | None = None,
                progress: bool = True) -> dict:
    """The 375-sample grid baseline in C order (bottom-left corner first, as the seed's Fig. 3d)."""
    squeezable(bottle)
    domain = grid_domain()
    job = {"kind": "grid", "bottle": bottle, "seed": int(seed), "sizes": list(GRID_SIZES)}
    log, records = _open_log(log_path, job, resume)
    if not records:
        log.start({"event": "config", "job": job, "axes": [a.tolist() for a in domain.axes]})
    done = {int(r["trial"]) for r in records if r.get("event") == "trial"}
    todo = [i for i in range(domain.size) if i not in done]
    eps = [Episode(bottle, (0.0, 0.0), seed=seed * 10000 + i, theta=tuple(domain.point(i).tolist()),
                   tags={"trial": i}) for i in todo]
    bar = _progress(domain.size, f"grid {bottle}", len(done), progress)

    def progress(rec: dict) -> None:
        log.append({"event": "trial", "trial": rec["trial"], "x": rec["theta"], "y": rec["penalty"], "episode": rec})
        bar.update(1)

    try:
        run_episodes(eps, workers, config, progress=progress, backend=backend, address=address)
    finally:
        bar.close()
    trials = sorted((r for r in log.read() if r.get("event") == "trial"), key=lambda r: r["trial"])
    successes = [r["x"] for r in trials if r["y"] <= SUCCESS_PENALTY]
    return {"log": str(log.path), **_summary(trials), "successful_thetas": successes}


def build_choices(model_path: str, progress: bool = True) -> dict:
    """The policy's choice table for the global model at ``model_path``
    (:func:`grasping.pour.choices.build` with the policy's kappa and radius step); a missing or
    corrupt model raises :class:`~graspchain.errors.ModelFileError` before any work."""
    from grasping.pour.choices import build
    from grasping.pour.policy import RADIUS_QUANTUM_M

    GlobalModel.load(model_path)
    return build(model_path, ROBUST_KAPPA, RADIUS_QUANTUM_M, progress)
