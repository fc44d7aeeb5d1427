import numpy as np

from grasping.stability.plots import plot_adaptation_path, plot_roc, plot_supported_weight
from learning.stability import StabilityEstimator
from learning.stability_pipeline import StabilityPipeline
from learning.tactile_features import GraspFeatures


def _png(path):
    return path.is_file() and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plots_are_written_as_png(tmp_path):
    curve = {"fpr": np.array([0, 0.1, 1.0]), "tpr": np.array([0, 0.8, 1.0])}
    figures = {"sets": {"unseen": {"gmm": {"tpr": 0.8, "fpr": 0.1}, "gmm_roc": {"auc": 0.85, "curve": curve}}}}
    assert _png(plot_roc(figures, tmp_path))
    table = {o: {"without": {"mean_g": 20.0, "std_g": 2.0}, "with": {"mean_g": 60.0, "std_g": 5.0}}
             for o in ("cola-can", "cup")}
    assert _png(plot_supported_weight(table, tmp_path))
    rng = np.random.default_rng(0)
    K, L, S = rng.uniform(10, 50, (200, 3)), rng.uniform(0.03, 0.05, (200, 3)), rng.normal(0, 5, (200, 57))
    pipe = StabilityPipeline(GraspFeatures(8), StabilityEstimator(n_components=2)).fit(K, L, S)
    log = [{"mode": m, "L": [0.04, 0.04, 0.04], "K": [20.0 + i, 20, 20]} for i, m in
           enumerate(["impedance", "explore", "impedance", "stable"])]
    assert _png(plot_adaptation_path(pipe, log, tmp_path))
