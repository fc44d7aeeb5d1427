"""The shipped grasp-stability estimator on new objects: tactile trials on ``stability-v1`` members (issue 25).

The estimator (``trained/stability-gmm.*``) was trained on the four Table I objects; its cup
figure (TPR 95.9 % / FPR 4.1 %) guided the feature, floor and sensor choices, so it is a
validation figure. Here it is scored on members of a population split
(:mod:`sim.objects.populations.tactile`), with nothing refitted: the threshold is the one the
training data chose (stored in the model).

Trials (:func:`record_member_trials`): the ``tactile`` job's protocol
(:func:`grasping.stability.trial.protocol_trial` with :class:`TactileProtocol`'s defaults, i.e.
``datasets/tactile.toml``: 8 s at 100 Hz, ``K_min`` by a 6-step bisection on [2, 300] N/m,
positives ramped from 1.15 ``K_min`` to 125 % with 10 % noise, the same BioTac model) at the
member's weight. Per member, ``positives`` positive trials, then ``negatives`` negative ones whose
kinds cycle through :data:`NEGATIVE_KINDS` starting at ``index mod 3`` (so every kind occurs over
the members). One deviation: the lateral spread of fingers 1 and 2 is capped at 70 % of the
member's lateral half-extent (a box's wider half side, a round object's mid-height radius), as in
the population's adaptation trial (:mod:`grasping.stability.population`), so both fingers stay on
a narrow face. Trial ``k`` of member ``index`` draws from ``default_rng([seed, index, k])`` in a
world reset with seed ``1000 index + k``. Labels are physical
(:func:`grasping.stability.trial.physical_labels`); fragile members' crush limits play no part
(the estimator judges slip, not damage).

Figures (:func:`evaluate_trials`), for the GMM and, when given, the one-class SVM baseline
(:func:`grasping.stability.model.svm_baseline`, trained on the training data only):

- frame level, as :func:`grasping.stability.model.evaluate_stability` counts them: TPR over the
  stable samples (label 1) of positive trials, FPR over the unstable samples (label 0, at least
  two fingertips on the object) of every trial; Wilson 95 % intervals over frames, which are
  too narrow (the 100 Hz frames of one trial are strongly correlated);
- trial level: the share of stable trials (positive trials with at least
  :data:`MIN_STABLE_FRAMES` stable frames) whose stable frames are accepted at least
  :data:`ACCEPT_SHARE` of the time, and the share of unstable trials (at least
  :data:`MIN_UNSTABLE_FRAMES` unstable frames: most negatives are lost within 0.1-0.2 s) whose
  unstable frames are accepted that often (missed: the adaptation would not have reacted);
  Wilson 95 % intervals over trials; and the mean over trials of the per-trial rates;
- all of it over every trial, per object kind and per weight band (:func:`weight_band`: within
  the trained 10-155 g, or beyond).
"""

from __future__ import annotations

import time
from typing import Callable

import numpy as np

from grasping.stability.data import Trial
from grasping.stability.trial import NEGATIVE_KINDS, TactileProtocol, protocol_trial
from learning.intervals import wilson_interval
from sim.objects import BoxSpec
from sim.objects.populations import Member, members, population
from sim.world import World, WorldConfig

TRAINED_MAX_KG = 0.155
"""The heaviest Table I weight (the 155 g cup): members up to it are in the trained band."""
ACCEPT_SHARE = 0.9
MIN_STABLE_FRAMES = 50
MIN_UNSTABLE_FRAMES = 5
"""Trial-level figures count a trial once it has this many frames of the kind (0.5 s and 0.05 s at 100 Hz)."""
SPREAD_SHARE = 0.7
TIMESTEP_S = 0.005
DEFAULT_POSITIVES = 2
DEFAULT_NEGATIVES = 2


def weight_band(weight_kg: float) -> str:
    """``"trained"`` for a weight (kg) within Table I's 10-155 g, ``"beyond"`` above."""
    return "trained" if weight_kg <= TRAINED_MAX_KG + 1e-9 else "beyond"


def lateral_half_m(spec) -> float:
    """Half the extent (m) the lateral fingers 1 and 2 sit across: a box's wider half side, a
    round object's radius at mid height."""
    if isinstance(spec, BoxSpec):
        return max(spec.size_m[:2]) / 2.0
    return float(spec.radius_at(spec.height_m / 2.0))


def record_member_trials(member: Member, positives: int = DEFAULT_POSITIVES, negatives: int = DEFAULT_NEGATIVES,
                         seed: int = 0, protocol: TactileProtocol = TactileProtocol(),
                         world: World | None = None, on_trial: Callable[[Trial], None] | None = None) -> list[Trial]:
    """The trials of ``member`` (module doc) as :class:`grasping.stability.data.Trial`\\ s
    (``meta``: the member, its kind, weight and band, the trial's parameters and outcome)."""
    spec = member.spec
    own = world is None
    world = World(WorldConfig(timestep_s=TIMESTEP_S)) if own else world
    out = []
    try:
        for k in range(positives + negatives):
            kind = None if k < positives else NEGATIVE_KINDS[(member.index + k - positives) % len(NEGATIVE_KINDS)]
            rng = np.random.default_rng([seed, member.index, k])
            weight = float(spec.mass_kg)
            record, outcome = protocol_trial(world, protocol, rng, spec.name, weight, kind,
                                             reset_seed=1000 * member.index + k, spec=spec,
                                             max_spread_m=SPREAD_SHARE * lateral_half_m(spec))
            meta = {"object": spec.name, "index": member.index, "kind": member.params["kind"],
                    "weight_kg": round(weight, 4), "band": weight_band(weight), "trial": k, "positive": kind is None,
                    "negative_kind": kind, "k_min_at_ceiling": outcome["k_min_npm"] >= protocol.stiffness_search_npm[1],
                    **outcome}
            out.append(Trial(meta, record.arrays))
            if on_trial is not None:
                on_trial(out[-1])
    finally:
        if own:
            world.close()
    return out


def _accepted(predict, pipe, a: dict, keep: np.ndarray) -> int:
    idx = np.flatnonzero(keep)
    if idx.size == 0:
        return 0
    return int(np.sum(predict(pipe.transform(a["K"][idx], a["L"][idx], a["S"][idx])) == 1))


def trial_row(trial: Trial, pipe, svm=None) -> dict:
    """One trial's counts: ``positive_frames`` (stable frames of a positive trial, 0 otherwise),
    ``stable_frames`` (stable frames of any trial), ``unstable_frames`` (label 0 with at least
    two contacts) and, per classifier, how many of each were accepted as stable."""
    a, m = trial.arrays, trial.meta
    stable = a["label"] == 1
    unstable = (a["label"] == 0) & (a["n_contacts"] >= 2)
    positive = stable if m["positive"] else np.zeros_like(stable)
    row = {k: m[k] for k in ("object", "index", "kind", "weight_kg", "band", "trial", "negative_kind", "k_min_npm",
                             "k_min_at_ceiling", "samples", "lost", "lost_at_s")}
    row.update(positive_frames=int(positive.sum()), stable_frames=int(stable.sum()),
               unstable_frames=int(unstable.sum()))
    for name, model in (("gmm", pipe.estimator_), ("svm", svm)):
        if model is not None:
            row[name] = {"positive": _accepted(model.predict, pipe, a, positive),
                         "stable": _accepted(model.predict, pipe, a, stable),
                         "unstable": _accepted(model.predict, pipe, a, unstable)}
    return row


def _rate(k: int, n: int) -> dict:
    lo, hi = wilson_interval(k, n)
    return {"accepted": k, "n": n, "rate": k / n if n else None, "wilson95": [round(lo, 4), round(hi, 4)]}


def summarise(rows: list[dict], name: str) -> dict:
    """Frame- and trial-level figures of classifier ``name`` (``"gmm"``/``"svm"``) over ``rows``
    (:func:`trial_row`; see the module doc)."""
    pos = [r for r in rows if r["positive_frames"] >= MIN_STABLE_FRAMES]
    neg = [r for r in rows if r["unstable_frames"] >= MIN_UNSTABLE_FRAMES]
    out = {"tpr_frames": _rate(sum(r[name]["positive"] for r in rows), sum(r["positive_frames"] for r in rows)),
           "fpr_frames": _rate(sum(r[name]["unstable"] for r in rows), sum(r["unstable_frames"] for r in rows)),
           "tpr_every_stable_frame": _rate(sum(r[name]["stable"] for r in rows), sum(r["stable_frames"] for r in rows)),
           "stable_trials_accepted": _rate(sum(r[name]["positive"] >= ACCEPT_SHARE * r["positive_frames"] for r in pos),
                                           len(pos)),
           "unstable_trials_missed": _rate(sum(r[name]["unstable"] >= ACCEPT_SHARE * r["unstable_frames"] for r in neg),
                                           len(neg))}
    out["tpr_trial_mean"] = float(np.mean([r[name]["positive"] / r["positive_frames"] for r in pos])) if pos else None
    out["fpr_trial_mean"] = float(np.mean([r[name]["unstable"] / r["unstable_frames"] for r in neg])) if neg else None
    return out


def evaluate_trials(trials: list[Trial], pipe, svm=None) -> dict:
    """Figures (module doc) of ``pipe`` (a fitted :class:`learning.stability_pipeline.StabilityPipeline`,
    its stored threshold) and ``svm`` (a fitted one-class SVM on the same features, or None) on
    ``trials``: ``overall``, ``per_kind``, ``per_band`` and the per-trial ``rows``."""
    rows = [trial_row(t, pipe, svm) for t in trials]
    names = ("gmm",) + (("svm",) if svm is not None else ())

    def group(sel: list[dict]) -> dict:
        return {"trials": len(sel), "objects": len({r["index"] for r in sel}),
                "positive_trials": sum(r["negative_kind"] is None for r in sel),
                "positive_trials_without_stable_frames": sum(r["negative_kind"] is None and r["positive_frames"] == 0
                                                             for r in sel),
                **{n: summarise(sel, n) for n in names}}

    return {"threshold": float(pipe.estimator_.threshold_), "accept_share": ACCEPT_SHARE,
            "min_frames": {"stable": MIN_STABLE_FRAMES, "unstable": MIN_UNSTABLE_FRAMES},
            "overall": group(rows),
            "per_kind": {k: group([r for r in rows if r["kind"] == k]) for k in sorted({r["kind"] for r in rows})},
            "per_band": {b: group([r for r in rows if r["band"] == b]) for b in ("trained", "beyond")
                         if any(r["band"] == b for r in rows)},
            "rows": rows}


def evaluate_population(pipe, split: str, n: int, positives: int = DEFAULT_POSITIVES,
                        negatives: int = DEFAULT_NEGATIVES, seed: int = 0, svm=None, start: int = 0,
                        on_trial: Callable[[Trial], None] | None = None) -> dict:
    """Record the trials of the first ``n`` members of ``split`` of ``stability-v1`` (one
    World, one process) and score them (:func:`evaluate_trials`); JSON-ready."""
    t0 = time.perf_counter()
    pop = population("stability")
    chosen = members(pop, split, n, start)
    trials = []
    with World(WorldConfig(timestep_s=TIMESTEP_S)) as world:
        for m in chosen:
            trials += record_member_trials(m, positives, negatives, seed, world=world, on_trial=on_trial)
    out = {"population": pop.name, "split": split, "n_objects": n, "positives_per_object": positives,
           "negatives_per_object": negatives, "seed": seed,
           "objects": [{"index": m.index, "name": m.name, **m.params} for m in chosen],
           **evaluate_trials(trials, pipe, svm)}
    out["seconds"] = round(time.perf_counter() - t0, 1)
    return out
