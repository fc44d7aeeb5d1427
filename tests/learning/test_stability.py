"""StabilityEstimator: eqs. (1), (3), (4), (6) against scipy / explicit formulas; BIC; threshold; files."""

import json

import numpy as np
import pytest
from scipy.stats import multivariate_normal

from graspchain.errors import InputError, ModelFileError
from learning.stability import StabilityEstimator, validation_split

W = np.array([0.3, 0.7])
MU = np.array([[0.0, 0.0, 0.0], [2.0, 1.0, -1.0]])
COV = np.array([
    [[1.0, 0.3, 0.1], [0.3, 0.5, 0.05], [0.1, 0.05, 0.8]],
    [[0.6, -0.2, 0.0], [-0.2, 1.2, 0.3], [0.0, 0.3, 0.9]],
])
THRESHOLD = -6.0


@pytest.fixture
def est():
    return StabilityEstimator.from_parameters(W, MU, COV, THRESHOLD)


@pytest.fixture
def pts():
    return np.random.default_rng(1).normal(0.5, 1.5, size=(25, 3))


def test_eq1_score_samples_matches_scipy(est, pts):
    expected = np.log(sum(W[i] * multivariate_normal(MU[i], COV[i]).pdf(pts) for i in range(2)))
    np.testing.assert_allclose(est.score_samples(pts), expected, rtol=1e-10, atol=1e-10)
    comp = est.log_component_densities(pts)
    np.testing.assert_allclose(comp[:, 1], multivariate_normal(MU[1], COV[1]).logpdf(pts), rtol=1e-10)


def test_eq4_half_mahalanobis_on_marginal(est, pts):
    dims = [2, 0]
    q = pts[:, dims]
    f = est.mahalanobis(q, dims)
    assert f.shape == (25, 2)
    for i in range(2):
        sub = COV[i][np.ix_(dims, dims)]
        diff = q - MU[i, dims]
        expected = 0.5 * np.einsum("nj,jk,nk->n", diff, np.linalg.inv(sub), diff)
        np.testing.assert_allclose(f[:, i], expected, rtol=1e-10)
    np.testing.assert_array_equal(est.nearest_component(q, dims), np.argmin(f, axis=1))
    # f_i = 2 exactly at two standard deviations along a principal axis of the marginal
    sub = COV[0][np.ix_(dims, dims)]
    val, vec = np.linalg.eigh(sub)
    edge = MU[0, dims] + 2.0 * np.sqrt(val[0]) * vec[:, 0]
    assert est.mahalanobis(edge, dims)[0, 0] == pytest.approx(2.0)


def test_eq6_gmr_matches_explicit_formula(est, pts):
    in_dims, out_dims = [1, 2], [0]
    q = pts[:, in_dims]
    got = est.condition_mean(q, in_dims, out_dims)
    assert got.shape == (25, 1)
    num = np.zeros((25, 1))
    den = np.zeros(25)
    for i in range(2):
        s_qq = COV[i][np.ix_(in_dims, in_dims)]
        s_kq = COV[i][np.ix_(out_dims, in_dims)]
        h = W[i] * multivariate_normal(MU[i, in_dims], s_qq).pdf(q)
        cond = MU[i, out_dims] + (s_kq @ np.linalg.inv(s_qq) @ (q - MU[i, in_dims]).T).T
        num += h[:, None] * cond
        den += h
    np.testing.assert_allclose(got, num / den[:, None], rtol=1e-9, atol=1e-12)
    h = est.responsibilities(q, in_dims)
    np.testing.assert_allclose(h.sum(axis=1), 1.0)


def test_eq6_single_component_is_gaussian_conditional():
    one = StabilityEstimator.from_parameters([1.0], MU[:1], COV[:1], 0.0)
    q = np.array([[0.4, -0.3]])
    s = COV[0]
    expected = MU[0, 0] + s[0, 1:] @ np.linalg.solve(s[1:, 1:], q[0] - MU[0, 1:])
    assert one.condition_mean(q, [1, 2], [0])[0, 0] == pytest.approx(expected)


def test_eq3_bounds_are_component_densities_at_two_sigma(est):
    liks = []
    for i in range(2):
        edge = MU[i] + np.linalg.cholesky(COV[i]) @ np.array([0.0, 2.0, 0.0])  # Mahalanobis distance 2
        liks.append(multivariate_normal(MU[i], COV[i]).logpdf(edge))
        d = 3
        explicit = np.log((2 * np.pi) ** (-d / 2) * np.linalg.det(COV[i]) ** -0.5 * np.exp(-2))
        assert liks[-1] == pytest.approx(explicit)
    assert est.bounds_ == pytest.approx((min(liks), max(liks)))


def test_eq3_mass_interpretation_shifts_bounds_by_chi2_radius(est):
    from scipy.stats import chi2

    mass = StabilityEstimator.from_parameters(W, MU, COV, THRESHOLD, two_sigma="mass")
    r2 = chi2.ppf(0.9544997361036416, 3)
    np.testing.assert_allclose(np.array(mass.bounds_), np.array(est.bounds_) - (r2 - 4.0) / 2.0)
    one_d = StabilityEstimator.from_parameters([1.0], [[0.0]], [[[2.0]]], 0.0, two_sigma="mass")
    assert one_d.bounds_[0] == pytest.approx(multivariate_normal(0.0, 2.0).logpdf(2.0 * np.sqrt(2.0)))
    with pytest.raises(InputError):
        StabilityEstimator.from_parameters(W, MU, COV, THRESHOLD, two_sigma="3sigma")


def test_predict_obvious_points(est):
    inside = MU.copy()
    outside = np.array([[50.0, 50.0, 50.0], [-30.0, 10.0, 4.0]])
    np.testing.assert_array_equal(est.predict(inside), [1, 1])
    np.testing.assert_array_equal(est.predict(outside), [0, 0])
    assert est.predict(inside).dtype.kind == "i"


def _three_blobs(n_per=200, seed=0):
    rng = np.random.default_rng(seed)
    centres = np.array([[-3.0, 0.0], [0.0, 3.0], [3.0, 0.0]])
    return np.vstack([rng.normal(c, 0.4, size=(n_per, 2)) for c in centres])


def test_bic_picks_three_components():
    X = _three_blobs(150)
    est = StabilityEstimator(max_components=5, random_state=0).fit(X)
    assert est.n_components_ == 3
    assert est.bic_.shape == (5,)
    np.testing.assert_array_equal(est.bic_components_, np.arange(1, 6))
    assert int(np.argmin(est.bic_)) == 2


def _scaled_blobs(seed=0):
    """Two components of very different spread: a wide eq.-(3) interval."""
    rng = np.random.default_rng(seed)
    X = np.vstack([rng.normal([0.0, 0.0], 0.05, size=(300, 2)), rng.normal([2.0, 0.0], 0.5, size=(300, 2))])
    neg = rng.uniform(-3.0, 5.0, size=(400, 2))
    return X, neg


def test_eq3_option_keeps_threshold_within_bounds_with_and_without_negatives():
    """``threshold_bounds="eq3"``, the seed's literal rule: the threshold always lies in [a, b]."""
    X, neg = _scaled_blobs()
    with_neg = StabilityEstimator(n_components=2, target_fpr=0.01, threshold_bounds="eq3").fit(X, neg)
    a, b = with_neg.bounds_
    assert a <= with_neg.threshold_ <= b
    assert with_neg.threshold_rule_ == "roc"  # interior: not clipped
    assert with_neg.validation_fpr_ <= 0.01
    fpr, tpr, thr = with_neg.roc_
    assert fpr[0] == 0 and tpr[-1] == 1 and np.all(np.diff(thr[:-1]) < 0)
    without = StabilityEstimator(n_components=2, threshold_bounds="eq3").fit(X)
    assert without.bounds_[0] <= without.threshold_ <= without.bounds_[1]
    assert without.threshold_rule_.startswith("fallback")
    assert np.isnan(without.validation_fpr_)
    # the same data with equal-spread components: the interval is narrow and the threshold is clipped
    blobs = StabilityEstimator(n_components=3, threshold_bounds="eq3").fit(
        _three_blobs(), np.random.default_rng(0).uniform(-5, 5, (300, 2)))
    assert blobs.bounds_[0] <= blobs.threshold_ <= blobs.bounds_[1]


def test_eq3_option_clips_and_the_default_does_not():
    X, neg = _scaled_blobs()
    clipped = StabilityEstimator(n_components=2, target_fpr=0.05, threshold_bounds="eq3").fit(X, neg)
    assert clipped.threshold_rule_ == "roc-clipped-to-a" and clipped.threshold_ == clipped.bounds_[0]
    free = StabilityEstimator(n_components=2, target_fpr=0.05).fit(X, neg)
    assert free.threshold_bounds == "none"
    assert free.threshold_rule_ == "roc" and free.threshold_ < free.bounds_[0]
    assert free.validation_fpr_ <= 0.05 and free.validation_tpr_ >= clipped.validation_tpr_


def _hidden_mixture(d, seed, n_fit=800, n_test=1000):
    """Fitting samples, held-out stable and held-out unstable samples of a random 3-component GMM
    (means >= 6 apart, stds 0.2-1); unstable: half widened x 5, half shifted by 2 r90 (Mahalanobis),
    as in bench/stability_defaults.py."""
    from scipy.stats import chi2

    rng = np.random.default_rng(seed)
    means = rng.uniform(-5.0, 5.0, size=(1, d))
    while means.shape[0] < 3:
        c = rng.uniform(-5.0, 5.0, size=(1, d))
        if np.min(np.linalg.norm(means - c, axis=1)) >= 6.0:
            means = np.vstack([means, c])
    chols = []
    for _ in range(3):
        q, _ = np.linalg.qr(rng.normal(size=(d, d)))
        chols.append(q * np.exp(rng.uniform(np.log(0.2), 0.0, size=d)))
    chols = np.array(chols)

    def draw(n, unstable=False):
        comp, z = rng.integers(0, 3, size=n), rng.normal(size=(n, d))
        if unstable:
            u = rng.normal(size=(n, d))
            z[: n // 2] *= 5.0
            z[n // 2:] += 2.0 * np.sqrt(chi2.ppf(0.9, d)) * (u / np.linalg.norm(u, axis=1, keepdims=True))[n // 2:]
        return means[comp] + np.einsum("nij,nj->ni", chols[comp], z)

    return draw(n_fit), draw(n_test), draw(n_test, unstable=True)


@pytest.mark.parametrize("d", [6, 12])
def test_defaults_work_on_a_hidden_mixture(d):
    """``StabilityEstimator()`` as it comes, stable samples only: held-out TPR >= 0.85 at FPR <= 0.10;
    the seed's literal eq. (3) clip on the same data rejects most stable samples."""
    X, pos, neg = _hidden_mixture(d, seed=d)
    est = StabilityEstimator().fit(X)
    assert est.threshold_bounds == "none" and est.threshold_rule_ == "fallback-quantile"
    tpr, fpr = est.predict(pos).mean(), est.predict(neg).mean()
    assert tpr >= 0.85 and fpr <= 0.10
    eq3 = StabilityEstimator(n_components=est.n_components_, threshold_bounds="eq3").fit(X)
    assert eq3.threshold_rule_ == "fallback-quantile-clipped-to-a" and eq3.threshold_ == eq3.bounds_[0]
    assert eq3.predict(pos).mean() < 0.5


def test_fit_is_seeded():
    X, neg = _scaled_blobs()
    a = StabilityEstimator(max_components=3, random_state=4).fit(X, neg)
    b = StabilityEstimator(max_components=3, random_state=4).fit(X, neg)
    np.testing.assert_array_equal(a.means_, b.means_)
    assert a.threshold_ == b.threshold_ and a.data_sha256_ == b.data_sha256_


def test_validation_split():
    tr, va = validation_split(10, 0.3, 0)
    assert va.size == 3 and tr.size == 7 and np.intersect1d(tr, va).size == 0
    tr2, va2 = validation_split(10, 0.3, 0)
    np.testing.assert_array_equal(va, va2)
    tr, va = validation_split(10, 0.0, 0)
    assert va.size == 0 and tr.size == 10


def test_save_load_round_trip_without_pickle(tmp_path):
    X, neg = _scaled_blobs()
    est = StabilityEstimator(max_components=3).fit(X, neg)
    path = est.save(tmp_path / "stab")
    assert path.suffix == ".npz"
    with np.load(path, allow_pickle=False) as npz:
        assert all(npz[k].dtype != object for k in npz.files)
    back = StabilityEstimator.load(tmp_path / "stab")
    pts = np.random.default_rng(3).normal(size=(40, 2))
    np.testing.assert_array_equal(back.score_samples(pts), est.score_samples(pts))
    np.testing.assert_array_equal(back.predict(pts), est.predict(pts))
    assert back.threshold_ == est.threshold_ and back.n_components_ == est.n_components_
    np.testing.assert_array_equal(back.bic_, est.bic_)
    assert back.validation_tpr_ == est.validation_tpr_ and back.data_sha256_ == est.data_sha256_
    side = json.loads(path.with_suffix(".json").read_text())
    assert side["kind"] == "stability-gmm" and side["meta"]["scores"]["n_components"] == est.n_components_
    assert side["meta"]["config"]["max_components"] == 3


def test_load_rejects_tampered_file(tmp_path, est):
    path = est.save(tmp_path / "m")
    data = bytearray(path.read_bytes())
    data[-10] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(ModelFileError):
        StabilityEstimator.load(path)


@pytest.mark.parametrize("call", [
    lambda e: e.score_samples(np.zeros((4, 2))),
    lambda e: e.score_samples(np.full((2, 3), np.nan)),
    lambda e: e.score_samples("abc"),
    lambda e: e.mahalanobis(np.zeros((2, 2)), [0, 0]),
    lambda e: e.mahalanobis(np.zeros((2, 2)), [0, 5]),
    lambda e: e.mahalanobis(np.zeros((2, 3)), [0, 1]),
    lambda e: e.condition_mean(np.zeros((2, 2)), [0, 1], [1]),
    lambda e: e.condition_mean(np.zeros((2, 2)), [0, 1], []),
    lambda e: e.nearest_component(np.zeros((2, 1)), [1.5]),
])
def test_bad_inputs_raise_input_error(est, call):
    with pytest.raises(InputError):
        call(est)


@pytest.mark.parametrize("args", [
    (W, MU, COV[:, :2, :2], 0.0),                       # covariance shape
    ([0.5, 0.6], MU, COV, 0.0),                         # weights do not sum to 1
    ([-0.3, 1.3], MU, COV, 0.0),                        # negative weight
    (W, MU, np.stack([COV[0], -COV[1]]), 0.0),          # not positive definite
    (W, MU, COV, float("nan")),                         # threshold
])
def test_from_parameters_validates(args):
    with pytest.raises(InputError):
        StabilityEstimator.from_parameters(*args)


@pytest.mark.parametrize("params", [
    {"n_components": 0}, {"n_components": "aic"}, {"covariance_type": "foo"}, {"target_fpr": 2.0},
    {"validation_fraction": 1.0}, {"threshold_bounds": "tight"}, {"max_components": 0}, {"reg_covar": -1.0},
    {"two_sigma": "wide"}, {"reg_covar": [0.1, 0.0]}, {"reg_covar": [0.1, 0.2, 0.3]}, {"reg_covar": "0.1"},
    {"reg_covar": [[0.1, 0.2]]}, {"reg_covar": True},
])
def test_bad_hyperparameters_raise(params):
    with pytest.raises(InputError):
        StabilityEstimator(**params).fit(_three_blobs(20))


def test_unfitted_and_bad_fit_data():
    with pytest.raises(InputError, match="not fitted"):
        StabilityEstimator().score_samples(np.zeros((1, 2)))
    with pytest.raises(InputError):
        StabilityEstimator().fit(np.zeros((1, 2)))
    with pytest.raises(InputError):
        StabilityEstimator(max_components=2).fit(_three_blobs(20), np.zeros((5, 3)))


def test_other_covariance_types_become_full():
    X = _three_blobs(60)
    for ctype in ("diag", "tied", "spherical"):
        e = StabilityEstimator(n_components=3, covariance_type=ctype, threshold_bounds="eq3").fit(X)
        assert e.covariances_.shape == (3, 2, 2)
        assert e.bounds_[0] <= e.threshold_ <= e.bounds_[1]


def test_per_dimension_reg_covar_adds_its_floor_to_each_diagonal():
    # one component: EM ends at the sample mean and the (biased) sample covariance + diag(r)
    X = np.random.default_rng(5).normal(size=(200, 3)) * [1.0, 0.3, 2.0] + [0.0, 1.0, -1.0]
    r = np.array([0.05, 0.2, 0.5])
    e = StabilityEstimator(n_components=1, reg_covar=r, validation_fraction=0.0).fit(X)
    np.testing.assert_allclose(e.means_[0], X.mean(axis=0), atol=1e-9)
    np.testing.assert_allclose(e.covariances_[0], np.cov(X.T, bias=True) + np.diag(r), atol=1e-9)
    # bic_ is in the units of X: -2 log-likelihood + (d + d (d + 1) / 2) ln n
    n, d = X.shape
    expected = -2.0 * e.score_samples(X).sum() + (d + d * (d + 1) / 2) * np.log(n)
    assert e.bic_[0] == pytest.approx(expected, rel=1e-9)
    # equal values are the scalar floor
    a = StabilityEstimator(max_components=3, reg_covar=[0.1] * 3).fit(X)
    b = StabilityEstimator(max_components=3, reg_covar=0.1).fit(X)
    np.testing.assert_allclose(a.covariances_, b.covariances_)
    np.testing.assert_allclose(a.bic_, b.bic_)
    assert a.get_params()["reg_covar"] == [0.1, 0.1, 0.1]


def test_per_dimension_reg_covar_survives_save_and_load(tmp_path):
    X, neg = _scaled_blobs()
    est = StabilityEstimator(max_components=3, reg_covar=[0.01, 0.3]).fit(X, neg)
    back = StabilityEstimator.load(est.save(tmp_path / "stab"))
    assert back.get_params()["reg_covar"] == [0.01, 0.3]
    refit = StabilityEstimator(**back.get_params()).fit(X, neg)
    np.testing.assert_allclose(refit.covariances_, est.covariances_)


def test_on_candidate_reports_each_bic_count_and_changes_nothing():
    rng = np.random.default_rng(3)
    X = np.vstack([rng.normal(-2, 0.5, (80, 2)), rng.normal(2, 0.5, (80, 2))])
    calls = []
    a = StabilityEstimator(max_components=4, random_state=0).fit(X, on_candidate=lambda d, n: calls.append((d, n)))
    b = StabilityEstimator(max_components=4, random_state=0).fit(X)
    assert calls == [(1, 4), (2, 4), (3, 4), (4, 4)]
    np.testing.assert_array_equal(a.means_, b.means_)
    assert a.threshold_ == b.threshold_
