"""``eval population``: a task's shipped learned method and its strongest non-learned baseline on the
same objects of a population split, the same trials and the same seeds.

Each capability has a ``population`` module (:data:`TASK_MODULES`) with:

- ``METHOD`` and ``BASELINE``: the names of the two arms; ``OTHERS``: further arms reported beside
  them (e.g. the sheet task's every-frame generator);
- ``DEFAULT_TRIALS``: trials per object and arm when ``--trials`` is not given;
- ``context()``: what every trial of a worker process shares (the shipped models), built once;
- ``trial(ctx, spec, arm, seed) -> dict``: one physical trial of ``arm`` on object ``spec`` with
  every random choice drawn from ``seed``; the result has ``success`` (bool) and ``failure`` (the
  failure mode, a short string, ``None`` on success) and may add JSON figures.

Trial ``k`` of member ``index`` runs with seed :func:`trial_seed` ``(seed, population, index, k)`` for
every arm (common random numbers: the arms differ only in what they do). Trials are independent
tasks (:mod:`grasping.backends`); their records are written to the JSONL log in task order, so the
log and the summary are the same bytes on any backend and worker count (the summary's ``seconds``
aside). A run started again with ``resume=True`` skips the trials its log holds; a torn last line
from a crash is dropped. Rates come with 95 % Wilson score intervals
(:func:`learning.intervals.wilson_interval`).
"""

from __future__ import annotations

import hashlib
import importlib
import time
from pathlib import Path
from typing import Any, Callable

from graspchain import __version__
from graspchain.errors import GraspchainError, InputError
from graspchain.io import TrialLog
from grasping.backends import check_backend, imap_ordered
from learning.intervals import wilson_interval
from sim.objects.populations import Member, member, members, population

TASK_MODULES = {
    "pour": "grasping.pour.population",
    "reactive": "grasping.reactive.population",
    "stability": "grasping.stability.population",
    "sheet": "grasping.sheet.population",
}
TASKS = tuple(TASK_MODULES)


def task_module(task: str):
    """The capability module of ``task`` (see the module docstring)."""
    if task not in TASK_MODULES:
        raise InputError(f"--task: expected one of {', '.join(TASKS)}, got {task!r}")
    return importlib.import_module(TASK_MODULES[task])


def arms(task: str) -> tuple[str, ...]:
    """The arms of ``task``: method, baseline, then the others."""
    mod = task_module(task)
    return (mod.METHOD, mod.BASELINE, *getattr(mod, "OTHERS", ()))


def trial_seed(seed: int, population_name: str, index: int, k: int) -> int:
    """The seed of trial ``k`` of member ``index`` (the same for every arm), in ``[0, 2**31)``."""
    digest = hashlib.sha256(f"{seed}/{population_name}/{index}/{k}".encode()).digest()
    return int.from_bytes(digest[:4], "little") >> 1


def _context(task: str) -> tuple[Any, Any]:
    mod = task_module(task)
    return mod, mod.context()


def _trial(ctx: tuple[Any, Any], job: tuple) -> dict:
    mod, shared = ctx
    task, index, arm, k, seed = job
    spec = member(population(task), index).spec
    out = mod.trial(shared, spec, arm, seed)
    if not isinstance(out.get("success"), bool) or "failure" not in out:
        raise GraspchainError(f"{mod.__name__}.trial returned no 'success' bool and 'failure' mode")  # programming error
    return {"event": "trial", "index": index, "arm": arm, "trial": k, "seed": seed, **out}


def _open(log_path: Path | None, header: dict, resume: bool) -> tuple[TrialLog | None, dict]:
    """The log (``None`` without a path) and the trials it already holds, keyed by (index, arm, trial)."""
    if log_path is None:
        return None, {}
    log = TrialLog(log_path)
    if not log.exists():
        log.path.parent.mkdir(parents=True, exist_ok=True)
        log.start(header)
        return log, {}
    if not resume:
        raise InputError("population log already exists: pass --resume to continue it or choose another --log",
                         source=str(log.path))
    records = log.read()
    if not records or records[0].get("event") != "config":
        raise InputError("line 1: expected the run's config record", source=str(log.path))
    for key, value in header.items():
        if key != "version" and records[0].get(key) != value:
            raise InputError(f"the log was written by another run: {key} is {records[0].get(key)!r}, this run has "
                             f"{value!r}", source=str(log.path))
    return log, {(r["index"], r["arm"], r["trial"]): r for r in records[1:] if r.get("event") == "trial"}


def outcome(name: str, results: list[bool]) -> dict:
    """``{"name", "successes", "trials", "rate", "wilson95": [low, high]}`` of ``results``."""
    n, s = len(results), int(sum(results))
    low, high = wilson_interval(s, n)
    return {"name": name, "successes": s, "trials": n, "rate": s / n if n else 0.0,
            "wilson95": [round(low, 4), round(high, 4)]}


def _failure_modes(records: list[dict]) -> dict[str, int]:
    modes: dict[str, int] = {}
    for r in records:
        if not r["success"]:
            modes[str(r["failure"])] = modes.get(str(r["failure"]), 0) + 1
    return dict(sorted(modes.items()))


def summarise(task: str, split: str, chosen: list[Member], by_key: dict, trials: int, seed: int) -> dict:
    """The ``eval population`` JSON of the records ``by_key`` (every (index, arm, trial) present)."""
    names = arms(task)
    per_arm = {a: [by_key[(m.index, a, k)] for m in chosen for k in range(trials)] for a in names}
    rows = []
    for m in chosen:
        row = {"name": m.name, "index": m.index, "params": m.params}
        for a in names:
            recs = [by_key[(m.index, a, k)] for k in range(trials)]
            row[a] = {"outcomes": [r["success"] for r in recs], "failures": [r["failure"] for r in recs]}
        rows.append(row)
    method, baseline, *others = names
    both = [(by_key[(m.index, method, k)]["success"], by_key[(m.index, baseline, k)]["success"])
            for m in chosen for k in range(trials)]
    return {
        "task": task, "split": split, "population": chosen[0].population, "n_objects": len(chosen),
        "trials_per_object": trials, "seed": seed, "version": __version__,
        "method": outcome(method, [r["success"] for r in per_arm[method]]),
        "baseline": outcome(baseline, [r["success"] for r in per_arm[baseline]]),
        "others": [outcome(a, [r["success"] for r in per_arm[a]]) for a in others],
        "paired": {"method_only": sum(a and not b for a, b in both), "baseline_only": sum(b and not a for a, b in both)},
        "failure_modes": {a: _failure_modes(per_arm[a]) for a in names},
        "objects": rows,
    }


def evaluate(task: str, split: str, n: int, *, trials: int | None = None, seed: int = 0, start: int = 0,
             workers: int = 1, backend: str = "local", address: str | None = None, log: str | Path | None = None,
             resume: bool = False, progress: Callable[[int, int], None] | None = None) -> dict:
    """Run every arm of ``task`` on the first ``n`` members of ``split`` (index >= ``start``),
    ``trials`` times each (the module's ``DEFAULT_TRIALS`` when ``None``); see the module docstring.
    ``progress(done, total)`` is called after each trial. Returns :func:`summarise`'s JSON plus
    ``seconds`` (wall time of this call)."""
    mod = task_module(task)
    trials = mod.DEFAULT_TRIALS if trials is None else trials
    if trials < 1:
        raise InputError(f"--trials: expected a positive number of trials per object, got {trials}")
    check_backend(backend, workers, address)
    t0 = time.perf_counter()
    pop = population(task)
    chosen = members(pop, split, n, start)
    names = arms(task)
    header = {"event": "config", "task": task, "split": split, "population": pop.name, "n": n, "start": start,
              "trials": trials, "seed": seed, "arms": list(names), "version": __version__}
    trial_log, by_key = _open(Path(log) if log else None, header, resume)
    jobs = [(task, m.index, a, k, trial_seed(seed, pop.name, m.index, k))
            for m in chosen for k in range(trials) for a in names]
    todo = [j for j in jobs if (j[1], j[2], j[3]) not in by_key]
    done = len(jobs) - len(todo)
    if progress:
        progress(done, len(jobs))
    for _, rec in imap_ordered(_trial, todo, workers=workers, backend=backend, address=address,
                               init=_context, init_args=(task,)):
        by_key[(rec["index"], rec["arm"], rec["trial"])] = rec
        if trial_log is not None:
            trial_log.append(rec)
        done += 1
        if progress:
            progress(done, len(jobs))
    out = summarise(task, split, chosen, by_key, trials, seed)
    out["seconds"] = round(time.perf_counter() - t0, 1)
    return out
