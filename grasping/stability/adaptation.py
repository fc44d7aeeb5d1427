"""Grasp adaptation of Li et al. (seed 002, Sec. III) on the simulated impedance hand.

:class:`GraspAdaptation` is called after every tactile sample (100 Hz) with the current
stiffness ``K``, rest lengths ``L`` and tactile reading ``S``. It asks the learned
:class:`learning.stability_pipeline.StabilityPipeline` what to do
(:func:`learning.grasp_adaptation.decide_adaptation`):

- ``stable``: nothing (an exploration in progress ends);
- ``impedance``: the stiffness is set to the GMR expectation ``E[K | L, S]`` of eq. (6), clipped
  to ``[k_min_npm, k_max_npm]`` (the hand's physical range) and, with ``raise_only`` (default),
  never below the current stiffness (a grasp predicted unstable is not loosened; why:
  docs/stability.md);
- ``explore``: finger 1 moves towards the rest lengths ``L^c`` of the
  nearest component (eqs. 7–8, the gradient ``v`` of ``J = Σ (L_i − L^c_i)²`` with respect to
  finger 1's position, projected on the contact tangent plane, ``α = 0.03``, the component
  recomputed every ``N_max = 5`` steps). In this controller the rest length is tied to the
  configuration: ``L_i = d_i − δ_i`` with the squeeze ``δ_i = d_i − L_i`` frozen when the
  exploration starts, so ``∂J/∂P_1`` is the gradient of ``Σ (d_i − (L^c_i + δ_i))²`` and the
  rest lengths follow the fingertips during the exploration. Finger 1 is driven by the hand's
  fingertip impedance controller towards ``P_1* ← P_1* − α v*``: the target starts at the
  fingertip and accumulates the steps (a target re-set to ``P_1 − α v*`` every 10 ms would ask
  for forces below the friction that holds the finger, and the finger would never move); it is
  kept within ``max_lead_m`` of the fingertip. When the exploration ends the new grasp shape
  is latched. The last step of every round of ``N_max`` steps also adapts the stiffness
  ("then adapt the stiffness again").

Which of impedance and explore an unstable grasp gets is :class:`AdaptationSettings`'s ``rule``
(see :func:`learning.grasp_adaptation.decide_adaptation`): ``"distance"`` is the seed's (some
Gaussian has ``f_i < f_max``, eq. 4; ``f_max`` None follows the estimator's ``two_sigma``
reading: the seed's 2 for ``"radius"``; ``inf`` never explores), ``"stiffen-first"`` adapts the
stiffness whenever eq. (6) asks for more and explores otherwise. :data:`PRESETS` names the
three settings the benchmark compares.

Every decision is logged (``log``: time, mode, log-likelihood, min f_i, K, L, finger-1
position) for plots like the seed's Fig. 11.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from graspchain.config import require
from learning.grasp_adaptation import (N_MAX, RULES, STEP_SIZE, ExplorationState, exploration_step,
                                       project_on_tangent_plane)
from sim.hands.impedance import rest_lengths_of


@dataclass(frozen=True)
class AdaptationSettings:
    """How an unstable grasp is corrected: ``rule`` (``"distance"``, the seed's, or
    ``"stiffen-first"``), ``f_max`` (the eq. 4 bound of ``"distance"``; None: the seed's 2 for the
    estimator's ``two_sigma="radius"``; ``math.inf``: always impedance, never explore) and
    ``raise_only`` (eq. 6 never lowers the stiffness of a grasp predicted unstable)."""

    rule: str = "distance"
    f_max: float | None = None
    raise_only: bool = True

    def __post_init__(self) -> None:
        require(self.rule in RULES, "rule", " or ".join(repr(r) for r in RULES), self.rule)
        require(self.f_max is None or (isinstance(self.f_max, (int, float)) and not isinstance(self.f_max, bool)
                                       and self.f_max > 0), "f_max", "a positive number, inf or None", self.f_max)
        require(isinstance(self.raise_only, bool), "raise_only", "true or false", self.raise_only)


PRESETS = {"seed": AdaptationSettings(),
           "stiffen-first": AdaptationSettings(rule="stiffen-first"),
           "stiffness-only": AdaptationSettings(f_max=math.inf)}
"""The controllers of the Table II benchmark: the seed's rule (``f_i < 2``), eq. (6) first with
exploration when it asks for no more, and eq. (6) alone (exploration never triggered)."""


@dataclass
class GraspAdaptation:
    """The adaptation controller (see module doc); ``pipeline`` is a fitted StabilityPipeline."""

    pipeline: object
    settings: AdaptationSettings = AdaptationSettings()
    n_max: int = N_MAX
    step_size: float = STEP_SIZE
    k_min_npm: float = 1.0
    k_max_npm: float = 1000.0
    max_lead_m: float = 0.01
    log: list = field(default_factory=list)

    def __post_init__(self) -> None:
        self.state = ExplorationState()
        self._squeeze: np.ndarray | None = None
        self._target: np.ndarray | None = None
        self.counts = {"stable": 0, "impedance": 0, "explore": 0}

    def __call__(self, grasp, sample: dict) -> None:
        hand = grasp.hand
        K, L, S = sample["K"], sample["L"], sample["S"]
        decision = self.pipeline.decide(K, L, S, self.state, f_max=self.settings.f_max,
                                        n_max=self.n_max, rule=self.settings.rule)
        self.counts[decision.mode] += 1
        q = sample["fingertips"]
        self.log.append({"t": float(sample["t"]), "mode": decision.mode, "log_likelihood": decision.log_likelihood,
                         "f_min": float(np.min(decision.distances)), "K": np.asarray(K).tolist(),
                         "L": np.asarray(L).tolist(), "finger1": np.asarray(q[0]).tolist(),
                         "mass_kg": float(sample["mass"])})
        if decision.mode != "explore":
            self._end_exploration(hand)
        if decision.stiffness is not None:
            K_new = np.clip(decision.stiffness, self.k_min_npm, self.k_max_npm)
            if self.settings.raise_only:
                K_new = np.maximum(K_new, hand.stiffness)
            hand.set_stiffness(K_new)
        if decision.mode == "explore":
            self.state = decision.state
            self._explore(hand, q, decision.target_rest_length, sample["contacts"][0])

    def _explore(self, hand, q: np.ndarray, target_rest_length: np.ndarray, contact) -> None:
        d = rest_lengths_of(q)
        if self._squeeze is None:
            self._squeeze = d - hand.rest_length
            self._target = q[0].copy()
        step = exploration_step(q, target_rest_length + self._squeeze, finger=0, step_size=self.step_size)
        normal = contact.normal if contact.in_contact else hand.pad_normals[0] * -1.0
        v_star = project_on_tangent_plane(step.gradient, normal)
        target = self._target - self.step_size * v_star
        lead = target - q[0]
        norm = float(np.linalg.norm(lead))
        if norm > self.max_lead_m:
            target = q[0] + lead * self.max_lead_m / norm
        self._target = target
        hand.set_explore_target(target, normal)
        hand.set_rest_lengths(np.maximum(d - self._squeeze, 0.0))

    def _end_exploration(self, hand) -> None:
        if self._squeeze is not None:
            hand.clear_explore_target()
            hand.latch_shape()
        self._squeeze = None
        self._target = None
        self.state = ExplorationState()
