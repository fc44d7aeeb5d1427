"""Do ``StabilityEstimator()``'s defaults work? Hidden Gaussian mixtures in 2-20 dimensions.

    python bench/stability_defaults.py [--dims 2 4 6 10 20] [--seeds 5] [--fallback-tpr P] [--json]

Each (dimension d, seed) draws a **hidden mixture**: 1-4 components (weights Dirichlet(2)),
means uniform in [-5, 5]^d at least 6 apart (rejection sampling), covariances with random orientation and standard deviations
log-uniform in [0.2, 1] (units of X). Stable samples come from that mixture; unstable ones "from
elsewhere", half from each component widened (standard deviations x 5) and half from each
component shifted by ``2 r90`` Mahalanobis units in a random direction, where ``r90`` is the
radius holding 90 % of a d-D Gaussian (``sqrt(chi2_d^{-1}(0.9))``), so the shift grows with d
as the stable shell does. These settings were fixed on the true density alone (its FPR at
TPR 0.90 is <= 0.06 in 2-D and ~0 from 6-D up), so the target is reachable in every dimension.

Methods, all fitted on ``n_train`` stable samples only (one-class, no negatives):

- ``defaults``: ``StabilityEstimator()``; its threshold is the ``1 - fallback_tpr`` quantile of
  the log-likelihoods on its own held-out 25 % of the training samples. ``--fallback-tpr P``
  runs ``StabilityEstimator(fallback_tpr=P)`` there instead (how the default 0.95 was chosen
  over 0.90); the ``eq3`` row and the oracle follow it.
- ``eq3``: ``StabilityEstimator(threshold_bounds="eq3")``, the seed's literal rule (the same
  quantile clipped into eq. (3)'s [a, b]); fitted at the component count BIC chose for
  ``defaults`` (the same mixture, as EM is seeded per count, without a second BIC search).
- ``ocsvm``: scikit-learn ``OneClassSVM(nu=0.1, gamma="scale")``, the peer.
- ``oracle``: the hidden mixture's own log density, thresholded at its ``1 - fallback_tpr``
  quantile (the defaults' 5 %) on the training samples: what a perfect density model reaches
  at the TPR the defaults aim at.

TPR and FPR are measured on freshly drawn held-out samples (``n_test`` stable, ``n_test``
unstable), never on the fitting samples. Per dimension: mean and worst (least TPR, largest FPR)
over the seeds. Target for ``defaults``: TPR >= 0.85 and FPR <= 0.10 in every dimension. The
seed of a (d, s) pair is ``1000 d + s``; the whole run is deterministic. About 1 min of CPU on one core.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from learning import gmm_math  # noqa: E402
from learning.stability import StabilityEstimator  # noqa: E402

METHODS = ("defaults", "eq3", "ocsvm", "oracle")
TARGET = {"tpr_min": 0.85, "fpr_max": 0.10}


def hidden_mixture(d: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A random GMM in d dimensions: ``(weights (m,), means (m, d), covariances (m, d, d))``."""
    m = int(rng.integers(1, 5))
    weights = rng.dirichlet(np.full(m, 2.0))
    means = rng.uniform(-5.0, 5.0, size=(1, d))
    while means.shape[0] < m:  # rejection: component means at least 6 apart (stds are <= 1)
        c = rng.uniform(-5.0, 5.0, size=(1, d))
        if np.min(np.linalg.norm(means - c, axis=1)) >= 6.0:
            means = np.vstack([means, c])
    covs = np.empty((m, d, d))
    for i in range(m):
        q, _ = np.linalg.qr(rng.normal(size=(d, d)))
        std = np.exp(rng.uniform(np.log(0.2), np.log(1.0), size=d))
        covs[i] = (q * std**2) @ q.T
    return weights, means, covs


def draw(mix, n: int, rng: np.random.Generator, kind: str = "stable") -> np.ndarray:
    """``n`` samples (n, d) of the mixture (``"stable"``) or of its unstable companion
    (``"unstable"``: half widened x 5, half shifted by ``2 r90`` Mahalanobis units)."""
    from scipy.stats import chi2

    weights, means, covs = mix
    d = means.shape[1]
    comp = rng.choice(weights.size, size=n, p=weights)
    z = rng.normal(size=(n, d))
    chols = np.linalg.cholesky(covs)
    if kind == "unstable":
        wide = np.arange(n) < n // 2
        z[wide] *= 5.0
        u = rng.normal(size=(n, d))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        z[~wide] += 2.0 * np.sqrt(chi2.ppf(0.9, d)) * u[~wide]
    return means[comp] + np.einsum("nij,nj->ni", chols[comp], z)


def rates(predict, pos: np.ndarray, neg: np.ndarray) -> tuple[float, float]:
    return float(np.mean(predict(pos) == 1)), float(np.mean(predict(neg) == 1))


def run_case(d: int, seed: int, n_train: int, n_test: int, params: dict) -> dict:
    """Every method on one hidden mixture: ``{method: {"tpr", "fpr"}}`` plus the mixture's size."""
    from sklearn.svm import OneClassSVM

    rng = np.random.default_rng(1000 * d + seed)
    mix = hidden_mixture(d, rng)
    X = draw(mix, n_train, rng)
    pos, neg = draw(mix, n_test, rng), draw(mix, n_test, rng, "unstable")
    out: dict = {"d": d, "seed": seed, "hidden_components": int(mix[0].size)}
    t0 = time.perf_counter()
    est = StabilityEstimator(**params).fit(X)
    out["defaults"] = dict(zip(("tpr", "fpr"), rates(est.predict, pos, neg)),
                           n_components=int(est.n_components_), seconds=round(time.perf_counter() - t0, 2))
    # the count BIC chose above: EM per count is seeded alike, so this is the same mixture
    eq3 = StabilityEstimator(**params, n_components=est.n_components_, threshold_bounds="eq3").fit(X)
    out["eq3"] = dict(zip(("tpr", "fpr"), rates(eq3.predict, pos, neg)), threshold_rule=eq3.threshold_rule_)
    svm = OneClassSVM(nu=0.1, gamma="scale").fit(X)
    out["ocsvm"] = dict(zip(("tpr", "fpr"), rates(lambda A: (svm.predict(A) > 0).astype(int), pos, neg)))
    chols = gmm_math.cholesky_factors(mix[2])
    true_log = lambda A: gmm_math.log_mixture(A, mix[0], mix[1], chols)  # noqa: E731
    t = float(np.quantile(true_log(X), 1.0 - est.fallback_tpr))
    out["oracle"] = dict(zip(("tpr", "fpr"), rates(lambda A: (true_log(A) > t).astype(int), pos, neg)))
    return out


def summarise(cases: list[dict], dims: list[int]) -> dict:
    """Per dimension and method: mean TPR/FPR and the worst seed (least TPR, largest FPR)."""
    table = {}
    for d in dims:
        rows = [c for c in cases if c["d"] == d]
        table[str(d)] = {m: {"tpr_mean": float(np.mean([r[m]["tpr"] for r in rows])),
                             "tpr_worst": float(np.min([r[m]["tpr"] for r in rows])),
                             "fpr_mean": float(np.mean([r[m]["fpr"] for r in rows])),
                             "fpr_worst": float(np.max([r[m]["fpr"] for r in rows]))} for m in METHODS}
    return table


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dims", type=int, nargs="+", default=[2, 4, 6, 10, 20])
    ap.add_argument("--seeds", type=int, default=5, help="hidden mixtures per dimension")
    ap.add_argument("--n-train", type=int, default=2000, help="stable fitting samples per mixture")
    ap.add_argument("--n-test", type=int, default=2000, help="held-out stable and unstable samples each")
    ap.add_argument("--fallback-tpr", type=float, default=None,
                    help="StabilityEstimator fallback_tpr for the defaults and eq3 rows (default: its default)")
    ap.add_argument("--json", action="store_true", help="print one JSON object with the figures")
    args = ap.parse_args(argv)
    if min(args.dims) < 1 or args.seeds < 1 or args.n_train < 2 or args.n_test < 1 or not (
            args.fallback_tpr is None or 0 < args.fallback_tpr < 1):
        print("stability_defaults: --dims >= 1, --seeds >= 1, --n-train >= 2, --n-test >= 1, "
              "0 < --fallback-tpr < 1", file=sys.stderr)
        return 2
    params = {} if args.fallback_tpr is None else {"fallback_tpr": args.fallback_tpr}
    t0 = time.perf_counter()
    cases = [run_case(d, s, args.n_train, args.n_test, params) for d in args.dims for s in range(args.seeds)]
    table = summarise(cases, args.dims)
    met = all(table[str(d)]["defaults"]["tpr_worst"] >= TARGET["tpr_min"]
              and table[str(d)]["defaults"]["fpr_worst"] <= TARGET["fpr_max"] for d in args.dims)
    out = {"bench": "stability_defaults", "defaults": StabilityEstimator(**params).config(),
           "n_train": args.n_train, "n_test": args.n_test, "seeds": args.seeds, "dims": args.dims,
           "target": TARGET, "target_met_worst_case": met, "table": table, "cases": cases,
           "seconds": round(time.perf_counter() - t0, 1)}
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"{'d':>3} | " + " | ".join(f"{m:>21}" for m in METHODS))
    print(f"{'':>3} | " + " | ".join(f"{'TPR mean/worst  FPR m/w':>21}" for _ in METHODS))
    for d in args.dims:
        row = table[str(d)]
        print(f"{d:>3} | " + " | ".join(f"{row[m]['tpr_mean']:.2f}/{row[m]['tpr_worst']:.2f}  "
                                        f"{row[m]['fpr_mean']:.2f}/{row[m]['fpr_worst']:.2f}   " for m in METHODS))
    print(f"target (defaults, worst seed): TPR >= {TARGET['tpr_min']}, FPR <= {TARGET['fpr_max']}: "
          f"{'met' if met else 'NOT met'}; {out['seconds']} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
