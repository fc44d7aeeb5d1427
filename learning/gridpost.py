"""Exact GP posterior at every point of a :class:`~learning.domain.DiscreteDomain`, in chunks.

The domain is a Cartesian grid, so the scaled squared distance between grid point ``x`` and
training point ``x_j`` is a sum of per-axis terms, ``r2 = sum_d dz_d(i_d, j) ** 2`` with
``dz_d(i, j) = |z_d[i] - z_jd|`` (``z`` = unit-cube coordinate / lengthscale). The axes are
split into an *outer* group (leading axes) and an *inner* group (trailing axes, ``Q`` grid
points); a chunk is a block of outer indices times all ``Q`` inner points.

Two exact ways to get the ``(n, chunk)`` correlation block ``Ct``:

- **table** (used when the training inputs sit on few distinct offsets from the grid, as when
  they are grid points themselves): the distinct values of ``dz_d`` per axis (rounded to
  1e-12 of their range only to merge equal values) index a table ``T[outer offset, inner
  offset] = c(r2)``, computed once with about as many kernel evaluations as the domain has
  points; a chunk is then gathered row by row (``np.take``) with no ``exp``/``sqrt`` at all;
- **direct**: ``r2`` by one broadcast add of the precomputed outer and inner partial sums,
  then the correlation in place.

From ``Ct`` the mean is one matrix-vector product and the variance ``s - |B Ct|^2`` one
triangular matrix product (BLAS ``dtrmm`` with ``B = s L^-1``) and a column-wise dot product.
Chunks run on a thread pool with single-threaded BLAS; results do not depend on the pool size.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from typing import Callable

import numpy as np

from graspchain.errors import InputError
from learning.domain import DiscreteDomain
from learning.gp import GaussianProcess
from learning.kernels import correlation
from learning.threads import resolve_jobs, single_threaded_blas

TABLE_LIMIT = 1 << 23
"""Largest offset table (entries) before the direct path is used instead."""
CHUNK_POINTS = 16384
"""Target number of domain points per chunk."""
STD_BOUND_MARGIN = 1e-9
"""Relative margin added to the variance bound of :meth:`DomainPosterior.std_bound`."""


def prior_on_domain(prior_mean: Callable, domain: DiscreteDomain, chunk: int = 65536) -> np.ndarray:
    """A prior mean at every domain point, ``(domain.size,)``.

    Uses ``prior_mean.on_domain(domain)`` when the callable provides it (the fast grid path of
    :mod:`learning.transfer`), else calls it on blocks of ``chunk`` points.
    """
    if hasattr(prior_mean, "on_domain"):
        values = np.asarray(prior_mean.on_domain(domain), dtype=float)
    else:
        values = np.empty(domain.size)
        for start in range(0, domain.size, chunk):
            stop = min(start + chunk, domain.size)
            values[start:stop] = np.asarray(prior_mean(domain.points(start, stop)), dtype=float)
    if values.shape != (domain.size,) or not np.all(np.isfinite(values)):
        raise InputError(f"prior_mean: expected {domain.size} finite values over the domain, "
                         f"got shape {values.shape}")
    return values


def _distinct(dz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distinct values of ``dz`` ``(k, n)`` (merged within 1e-12 of the range) and the inverse."""
    q = 1e-12 * max(1.0, float(dz.max(initial=0.0)))
    keys = np.rint(dz / q).astype(np.int64).ravel()
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    return dz.ravel()[first], inverse.reshape(dz.shape)


def _group_sum(parts: list[np.ndarray]) -> np.ndarray:
    """Flattened outer sum ``sum_d parts[d][i_d]`` over the C-ordered product of the parts."""
    out = np.zeros(1)
    for p in parts:
        out = (out[:, None] + p[None, :]).ravel()
    return out


def _group_index(invs: list[np.ndarray], sizes: list[int], n: int) -> np.ndarray:
    """Flat table index ``(n, prod(grid sizes))`` of every (obs, grid point) pair of a group."""
    idx = np.zeros((1, n), dtype=np.int64)
    for inv, size in zip(invs, sizes):
        idx = (idx[:, None, :] * size + inv[None, :, :]).reshape(-1, n)
    return np.ascontiguousarray(idx.T)


def _group_partial(dz2: list[np.ndarray], n: int) -> np.ndarray:
    """Partial sums of squared offsets ``(n, prod(grid sizes))`` over a group of axes."""
    acc = np.zeros((1, n))
    for part in dz2:
        acc = (acc[:, None, :] + part[None, :, :]).reshape(-1, n)
    return np.ascontiguousarray(acc.T)


class DomainPosterior:
    """Posterior of a fitted :class:`GaussianProcess` over all points of ``domain``.

    Args:
        gp: a fitted GP with ``gp.n_features_in_ == domain.ndim``.
        domain: the grid (points in flat C order, see :class:`DiscreteDomain`).
        prior_values: ``(domain.size,)`` prior mean at every point (output units); ``None``:
            computed from ``gp.prior_mean`` when it is set.
        n_jobs: worker threads (``None``: up to 4, the CPUs available).
        chunk_points: target points per chunk.
        table_limit: largest offset table before the direct path is used.
    """

    def __init__(self, gp: GaussianProcess, domain: DiscreteDomain, *, prior_values=None,
                 n_jobs: int | None = None, chunk_points: int = CHUNK_POINTS,
                 table_limit: int = TABLE_LIMIT):
        gp._check_fitted()
        if not isinstance(domain, DiscreteDomain):
            raise InputError(f"DomainPosterior: expected a DiscreteDomain, got {type(domain).__name__}")
        if domain.ndim != gp.n_features_in_:
            raise InputError(f"DomainPosterior: the GP has {gp.n_features_in_} inputs but the domain "
                             f"has {domain.ndim} axes")
        self.gp, self.domain = gp, domain
        self.n_jobs = resolve_jobs(n_jobs)
        if gp.prior_mean is not None and prior_values is None:
            prior_values = prior_on_domain(gp.prior_mean, domain)
        if prior_values is not None:
            prior_values = np.asarray(prior_values, dtype=float)
            if prior_values.shape != (domain.size,):
                raise InputError(f"prior_values: expected shape ({domain.size},), got {prior_values.shape}")
        self.prior_values = prior_values

        gp.weights()   # computed (and cached) here, not concurrently in the worker threads
        Zt = gp.scaled_train()
        n, d = Zt.shape
        self.n_train = n
        shape = domain.shape
        n_inner, q = 0, 1
        while n_inner < d - 1 and (q == 1 or q * shape[d - 1 - n_inner] <= chunk_points):
            q *= shape[d - 1 - n_inner]
            n_inner += 1
        self.n_outer_axes = d - n_inner
        self.outer_shape = shape[:self.n_outer_axes]
        self.inner_shape = shape[self.n_outer_axes:]
        self.P = int(np.prod(self.outer_shape, dtype=np.int64))
        self.Q = int(np.prod(self.inner_shape, dtype=np.int64))
        self.rows_per_chunk = max(1, chunk_points // self.Q)

        dz = []
        for k, axis in enumerate(domain.axes):
            z = (axis - gp.lower_[k]) / gp.scale_[k] / gp.lengthscale_[k]
            dz.append(np.abs(z[:, None] - Zt[None, :, k]))                  # (n_k, n)
        distinct = [_distinct(a) for a in dz]
        table_size = int(np.prod([u.size for u, _ in distinct], dtype=np.float64))
        self.uses_table = table_size <= table_limit
        o = self.n_outer_axes
        if self.uses_table:
            s_out = _group_sum([u ** 2 for u, _ in distinct[:o]])
            s_in = _group_sum([u ** 2 for u, _ in distinct[o:]])
            self.table = correlation(gp.kernel_, s_out[:, None] + s_in[None, :])
            self.outer_idx = _group_index([inv for _, inv in distinct[:o]],
                                          [u.size for u, _ in distinct[:o]], n)
            self.inner_idx = _group_index([inv for _, inv in distinct[o:]],
                                          [u.size for u, _ in distinct[o:]], n)
        else:
            self.outer_sum = _group_partial([a ** 2 for a in dz[:o]], n)
            self.inner_sum = _group_partial([a ** 2 for a in dz[o:]], n)

    # ------------------------------------------------------------------ correlations
    def _corr_rows(self, p0: int, p1: int) -> np.ndarray:
        """Correlations ``(n, (p1 - p0) * Q)`` of the training points to outer rows ``p0:p1``."""
        n, m = self.n_train, (p1 - p0) * self.Q
        if self.uses_table:
            Ct = np.empty((n, p1 - p0, self.Q))
            table, oidx, iidx = self.table, self.outer_idx, self.inner_idx
            rows = np.empty((p1 - p0, table.shape[1]))
            for j in range(n):   # indices are valid by construction: "clip" skips the check
                np.take(table, oidx[j, p0:p1], axis=0, out=rows, mode="clip")
                np.take(rows, iidx[j], axis=1, out=Ct[j], mode="clip")
            return Ct.reshape(n, m)
        r2 = self.outer_sum[:, p0:p1, None] + self.inner_sum[:, None, :]
        return correlation(self.gp.kernel_, r2, out=r2).reshape(n, m)

    def _corr_at(self, flat: np.ndarray) -> np.ndarray:
        """Correlations ``(n, m)`` of the training points to the domain points ``flat`` ``(m,)``."""
        p, q = np.divmod(flat.astype(np.int64), self.Q)
        if self.uses_table:
            return self.table[self.outer_idx[:, p], self.inner_idx[:, q]]
        r2 = self.outer_sum[:, p] + self.inner_sum[:, q]
        return correlation(self.gp.kernel_, r2, out=r2)

    # ------------------------------------------------------------------ chunk driver
    def _run(self, work: Callable[[int, int], None]) -> None:
        blocks = [(p, min(p + self.rows_per_chunk, self.P)) for p in range(0, self.P, self.rows_per_chunk)]
        with single_threaded_blas():
            if self.n_jobs == 1 or len(blocks) == 1:
                for b in blocks:
                    work(*b)
            else:
                with ThreadPoolExecutor(self.n_jobs) as pool:
                    for _ in pool.map(lambda b: work(*b), blocks):
                        pass

    def _output(self, lo: int, hi: int, mean: np.ndarray, std: np.ndarray | None):
        prior = None if self.prior_values is None else self.prior_values[lo:hi]
        return self.gp.to_output(mean, std, prior)

    def mean(self) -> np.ndarray:
        """Posterior mean (output units, prior mean included) at every point, ``(size,)``."""
        out = np.empty(self.domain.size)

        def work(p0, p1):
            lo, hi = p0 * self.Q, p1 * self.Q
            mu, _ = self.gp.latent_from_corr(self._corr_rows(p0, p1), False)
            out[lo:hi] = self._output(lo, hi, mu, None)[0]

        self._run(work)
        return out

    def mean_std(self) -> tuple[np.ndarray, np.ndarray]:
        """Posterior mean and standard deviation (output units) at every point, each ``(size,)``."""
        mean, std = np.empty(self.domain.size), np.empty(self.domain.size)

        def work(p0, p1):
            lo, hi = p0 * self.Q, p1 * self.Q
            mu, sd = self.gp.latent_from_corr(self._corr_rows(p0, p1), True, overwrite=True)
            mean[lo:hi], std[lo:hi] = self._output(lo, hi, mu, sd)

        self._run(work)
        return mean, std

    def prior_std(self) -> float:
        """The prior standard deviation (output units): an upper bound of the posterior std at
        every point (conditioning on data never increases the variance)."""
        return float(self.gp.y_scale_ * np.sqrt(self.gp.signal_variance_))

    def std_bound(self) -> np.ndarray:
        """An upper bound of the posterior std (output units) at every point, ``(size,)``.

        The posterior std given only the most correlated training point,
        ``s - s^2 c_max^2 / (s + noise + jitter)`` (conditioning on more data never raises the
        variance), plus a relative margin of :data:`STD_BOUND_MARGIN`: one gather pass, no
        triangular product.
        """
        gp = self.gp
        s = gp.signal_variance_
        shrink = s * s / (s + gp.noise_variance_ + gp.jitter_)
        out = np.empty(self.domain.size)

        def work(p0, p1):
            cmax = self._corr_rows(p0, p1).max(axis=0)
            var = s - shrink * cmax * cmax + STD_BOUND_MARGIN * s
            np.maximum(var, 0.0, out=var)
            out[p0 * self.Q:p1 * self.Q] = gp.y_scale_ * np.sqrt(var, out=var)

        self._run(work)
        return out

    def _check_flat(self, flat) -> np.ndarray:
        flat = np.asarray(flat, dtype=np.int64).ravel()
        if flat.size and (flat.min() < 0 or flat.max() >= self.domain.size):
            raise InputError(f"expected flat indices in [0, {self.domain.size}), "
                             f"got values in [{flat.min()}, {flat.max()}]")
        return flat

    def std_at(self, flat, block: int = 8192) -> np.ndarray:
        """Posterior standard deviation (output units) at the flat indices ``flat`` ``(m,)``."""
        flat = self._check_flat(flat)
        std = np.empty(flat.size)

        def work(start):
            part = flat[start:start + block]
            _, sd = self.gp.latent_from_corr(np.ascontiguousarray(self._corr_at(part)), True,
                                             overwrite=True)
            std[start:start + block] = self.gp.y_scale_ * sd

        starts = range(0, flat.size, block)
        with single_threaded_blas():
            if self.n_jobs == 1 or len(starts) <= 1:
                for start in starts:
                    work(start)
            else:
                with ThreadPoolExecutor(self.n_jobs) as pool:
                    for _ in pool.map(work, starts):
                        pass
        return std
