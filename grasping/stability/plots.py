"""Figures of the stability estimator: the ROC (seed Fig. 9), the density over the first two
tactile components (Fig. 7) and the adaptation path over (L_1, K_1) (Fig. 11). PNGs, matplotlib
with the Agg backend; each function returns the path it wrote."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from grasping.stability.data import frames, load_trials, split_trials
from learning import gmm_math


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _marginal_density(pipe, dims, xs, ys) -> np.ndarray:
    est = pipe.estimator_
    mu, cov = gmm_math.marginal(est.means_, est.covariances_, dims)
    chols = gmm_math.cholesky_factors(cov)
    X, Y = np.meshgrid(xs, ys)
    pts = np.c_[X.ravel(), Y.ravel()]
    return np.exp(gmm_math.log_mixture(pts, est.weights_, mu, chols)).reshape(X.shape)


def plot_roc(figures: dict, folder, name: str = "stability_roc.png") -> Path:
    """ROC curves of the GMM (and SVM) on each test set of :func:`evaluate_stability` figures,
    with the operating points of the chosen threshold."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.2, 4.4))
    colours = {"heldout": "tab:blue", "unseen": "tab:red"}
    for set_name, colour in colours.items():
        entry = figures["sets"].get(set_name, {})
        for key, style, label in (("gmm_roc", "-", "GMM"), ("svm_roc", ":", "SVM")):
            if key in entry:
                c = entry[key]["curve"]
                ax.plot(c["fpr"], c["tpr"], style, color=colour,
                        label=f"{label}, {set_name} (AUC {entry[key]['auc']:.3f})")
        for key, marker in (("gmm", "o"), ("svm", "s")):
            if key in entry and entry[key]["fpr"] is not None:
                ax.plot(entry[key]["fpr"], entry[key]["tpr"], marker, color=colour, mfc="none", ms=8)
    ax.axvline(0.10, color="0.6", lw=0.8)
    ax.axhline(0.90, color="0.6", lw=0.8)
    ax.set_xlabel("false positive rate (unstable predicted stable)")
    ax.set_ylabel("true positive rate")
    ax.set_title("Grasp stability ROC (markers: chosen thresholds)")
    ax.legend(fontsize=7, loc="lower right")
    return _save(fig, folder, name)


def plot_density(pipe, root, folder, split_seed: int = 0, name: str = "stability_density.png",
                 max_points: int = 400) -> Path:
    """Fig. 7: the GMM's marginal density over the first two tactile components, with the test
    samples of all trials (dots stable, circles unstable) of each object."""
    plt = _plt()
    lay = pipe.layout
    dims = list(lay.s_dims[:2])
    parts = split_trials(load_trials(root), split_seed)
    rng = np.random.default_rng(0)
    trials_all = parts["train"] + parts["heldout"] + parts["unseen"]
    xs = ys = np.linspace(-1.6, 1.6, 160)
    dens = _marginal_density(pipe, dims, xs, ys)
    fig, ax = plt.subplots(figsize=(5.6, 4.8))
    ax.contour(xs, ys, np.log(dens + 1e-12), levels=12, cmap="viridis", linewidths=0.8)
    colours = {"cola-can": "tab:red", "food-box": "tab:orange", "box": "tab:blue", "cup": "tab:green"}
    for obj, colour in colours.items():
        trials = [t for t in trials_all if t.object == obj]
        if not trials:
            continue
        for which, kw in (("stable", dict(marker=".", s=6)), ("unstable", dict(marker="o", s=14, facecolors="none"))):
            K, L, S = frames(trials, which)
            if not K.shape[0]:
                continue
            idx = rng.choice(K.shape[0], min(max_points, K.shape[0]), replace=False)
            X = pipe.transform(K[idx], L[idx], S[idx])
            style = dict(kw)
            if which == "unstable":
                style["edgecolors"] = colour
            else:
                style["color"] = colour
            ax.scatter(X[:, dims[0]], X[:, dims[1]], label=f"{obj} {which}", **style)
    ax.set_xlim(xs[0], xs[-1])
    ax.set_ylim(ys[0], ys[-1])
    ax.set_xlabel("tactile PC 1 (normalised)")
    ax.set_ylabel("tactile PC 2 (normalised)")
    ax.set_title(f"GMM marginal density p(S1, S2), {pipe.estimator_.n_components_} components")
    ax.legend(fontsize=6, ncol=2, loc="upper right")
    return _save(fig, folder, name)


def plot_adaptation_path(pipe, log: list, folder, name: str = "stability_adaptation_path.png",
                         title: str = "") -> Path:
    """Fig. 11: the joint density over (L_1, K_1) (physical units) and the adaptation log
    (black: impedance adaptation, red: local exploration, magenta: impedance after exploring)."""
    plt = _plt()
    lay = pipe.layout
    dims = [lay.l_dims[0], lay.k_dims[0]]
    feats = pipe.features_
    xs = ys = np.linspace(-1.5, 1.5, 150)
    dens = _marginal_density(pipe, dims, xs, ys)
    # the features' own maps back to metres and N/m (finger 1's column)
    px = feats.rest_length_to_physical(np.repeat(xs[:, None], lay.n_fingers, axis=1))[:, 0]
    py = feats.stiffness_to_physical(np.repeat(ys[:, None], lay.n_fingers, axis=1))[:, 0]
    fig, ax = plt.subplots(figsize=(5.4, 4.4))
    ax.contour(px * 1000, py, np.log(dens + 1e-12), levels=12, cmap="viridis", linewidths=0.8)
    explored = False
    for entry in log:
        if entry["mode"] == "stable":
            continue
        if entry["mode"] == "explore":
            explored = True
            colour = "red"
        else:
            colour = "magenta" if explored else "black"
        ax.plot(entry["L"][0] * 1000, entry["K"][0], ".", color=colour, ms=4)
    ax.plot([], [], ".", color="black", label="impedance adaptation")
    ax.plot([], [], ".", color="red", label="local exploration")
    ax.plot([], [], ".", color="magenta", label="impedance after exploration")
    ax.set_xlabel("rest length L1 (mm)")
    ax.set_ylabel("stiffness K1 (N/m)")
    ax.set_title(title or "Adaptation path over the GMM density p(L1, K1)")
    ax.legend(fontsize=7)
    return _save(fig, folder, name)


def plot_supported_weight(table: dict, folder, name: str = "stability_table2.png") -> Path:
    """Table II as bars: supported weight (g) per object without adaptation and with every
    controller in the table (the conditions other than ``"without"``)."""
    plt = _plt()
    objs = list(table)
    conds = [c for c in table[objs[0]] if isinstance(table[objs[0]][c], dict) and "mean_g" in table[objs[0]][c]]
    conds = ["without"] + [c for c in conds if c != "without"]
    x = np.arange(len(objs))
    width = 0.8 / len(conds)
    colours = ["0.6", "tab:green", "tab:blue", "tab:orange", "tab:purple"]
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    for j, cond in enumerate(conds):
        means = [table[o][cond]["mean_g"] for o in objs]
        stds = [table[o][cond]["std_g"] for o in objs]
        label = "without adaptation" if cond == "without" else cond
        ax.bar(x + (j - (len(conds) - 1) / 2) * width, means, width, yerr=stds, color=colours[j % len(colours)],
               label=label, capsize=2)
    ax.set_xticks(x, objs)
    ax.set_ylabel("supported weight (g)")
    ax.set_title("Maximal supported weight (mean ± std over runs)")
    ax.legend(fontsize=7)
    return _save(fig, folder, name)


def _save(fig, folder, name: str) -> Path:
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path
