"""Transfer learning (seed eqs. 3-5): a source model's mean as the prior mean of a new GP.

The seed fits a GP on previously collected data, ``P_old``, and for a new object models only
the *cost variation*:

- eq. 3: ``dP_i = P_i - mean_old(theta_i)`` at every new observation;
- eq. 4: ``dP(theta) ~ GP(mean_dP(theta), k_dP(theta', theta))``, a GP fitted (hyperparameters
  by marginal likelihood, refitted every iteration) on the ``dP_i``;
- eq. 5: ``P(theta) ~ GP(mean_old(theta) + mean_dP(theta), k_dP(theta', theta))``: the surrogate
  used by the acquisition has mean ``mean_old + mean_dP`` and the covariance of the ``dP`` GP
  (the source model's uncertainty is *not* carried over).

Remark 1 of the seed: this is a GP with prior mean ``mean_old``. That is exactly what
:class:`~learning.gp.GaussianProcess` does with ``prior_mean=``: it fits the residuals
``y - prior_mean(X)`` (eq. 3) with a zero-mean GP (eq. 4, outputs only scaled, not centred)
and predicts ``prior_mean(x) + residual mean`` with the residual GP's std (eq. 5). The classes
here are the ``mean_old`` callables, ``(n, d) -> (n,)`` in penalty units, with a fast
``on_domain(domain)`` that the grid evaluator uses instead of calling them point by point:

- :class:`GPPriorMean`: the posterior mean of a fitted source GP on the same parameters;
- :class:`GlobalModelPrior`: the global model (GP on ``(theta, radius)``) at the new object's
  radius, as in the seed's fine-tuning of the global model on bottle D.
"""

from __future__ import annotations

import numpy as np

from graspchain.errors import InputError
from learning.domain import DiscreteDomain
from learning.base import ParamsMixin
from learning.checks import as_matrix
from learning.gp import GaussianProcess
from learning.gridpost import DomainPosterior


def residuals(X, y, prior_mean) -> np.ndarray:
    """Eq. 3: ``dP_i = y_i - prior_mean(X_i)`` for ``X`` ``(n, d)``, ``y`` ``(n,)``; ``(n,)``."""
    X = as_matrix(X, "residuals X", min_rows=0)
    y = np.asarray(y, dtype=float)
    if y.shape != (X.shape[0],):
        raise InputError(f"residuals: expected y of shape ({X.shape[0]},), got {y.shape}")
    return y - np.asarray(prior_mean(X), dtype=float)


class GPPriorMean(ParamsMixin):
    """``mean_old(theta)``: the posterior mean of a fitted source :class:`GaussianProcess`.

    ``source`` must be fitted on the same parameter space (``d`` inputs, same units).
    """

    def __init__(self, source: GaussianProcess, n_jobs: int | None = None):
        if not isinstance(source, GaussianProcess):
            raise InputError(f"GPPriorMean: expected a fitted GaussianProcess, got {type(source).__name__}")
        source._check_fitted()
        self.source = source
        self.n_jobs = n_jobs

    def __call__(self, X) -> np.ndarray:
        """Source posterior mean at ``X`` ``(n, d)``; ``(n,)``."""
        return self.source.predict(X)

    def on_domain(self, domain: DiscreteDomain) -> np.ndarray:
        """Source posterior mean at every point of ``domain``; ``(domain.size,)``."""
        return DomainPosterior(self.source, domain, n_jobs=self.n_jobs).mean()

    def describe(self) -> str:
        """Short description stored in optimiser histories."""
        return (f"GPPriorMean(kernel={self.source.kernel_}, n_train={self.source.X_train_.shape[0]}, "
                f"d={self.source.n_features_in_})")


class GlobalModelPrior(ParamsMixin):
    """``mean_old(theta) = global_model.predict(theta, radius)`` at a fixed grasp radius (m)."""

    def __init__(self, model, radius: float):
        if not np.isfinite(float(radius)) or float(radius) <= 0:
            raise InputError(f"GlobalModelPrior: expected a positive radius in metres, got {radius!r}")
        self.model = model
        self.radius = radius

    def __call__(self, X) -> np.ndarray:
        """Global-model mean at ``X`` ``(n, 4)`` and the fixed radius; ``(n,)``."""
        return self.model.predict(X, float(self.radius))[0]

    def on_domain(self, domain: DiscreteDomain) -> np.ndarray:
        """Global-model mean at every point of the theta ``domain``; ``(domain.size,)``."""
        return self.model.mean_on_domain(float(self.radius), domain)

    def describe(self) -> str:
        return f"GlobalModelPrior(radius={float(self.radius)!r}, data_hash={self.model.data_hash_})"
