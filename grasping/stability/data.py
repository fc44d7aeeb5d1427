"""Reading a ``tactile`` dataset and splitting it the seed's way (Sec. IV-B).

- :func:`load_trials`: every finished item of a ``graspchain dataset generate`` output of kind
  ``tactile`` (``trial.npz`` read with ``allow_pickle=False`` + ``trial.json``).
- :func:`split_trials`: for each of the first three objects one weight (drawn with
  ``default_rng(seed)``) is held out for testing; the unseen object (the cup) is all test; the
  rest trains. Negatives are split the same way: the training weights' negatives choose the
  threshold, the held-out ones only test (the seed tests on all its negatives and picks the
  threshold on that ROC; here the test negatives are never seen in training).
- :func:`frames`: the samples of a set of trials as raw ``(K (n, 3), L (n, 3), S (n, 57))``:
  ``positive`` frames are the physically stable samples (label 1) of the positive trials (the
  seed's positive data: what the estimator is fitted on and what TPR is measured on),
  ``stable`` frames the stable samples of any trial (including the moments before a negative
  trial fails), ``unstable`` frames the unstable samples (label 0) of any trial while at least
  two fingertips still touch the object (the negatives); transient samples (label 2, see
  :func:`grasping.stability.trial.physical_labels`) are in none.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from graspchain.errors import InputError
from graspchain.io import read_json
from sim.tactile import BioTacConfig

UNSEEN_OBJECT = "cup"
HOLDOUT_OBJECTS = ("cola-can", "food-box", "box")


@dataclass
class Trial:
    """One stored trial: ``meta`` (trial.json) and ``arrays`` (trial.npz)."""

    meta: dict
    arrays: dict

    @property
    def object(self) -> str:
        return self.meta["object"]

    @property
    def weight_index(self) -> int:
        return int(self.meta["weight_index"])


def load_trials(root: str | Path) -> list[Trial]:
    """All trials of the tactile dataset in ``root`` (an output folder of the ``tactile`` job)."""
    root = Path(root)
    job = read_json(root / "job.json", "dataset metadata") if (root / "job.json").is_file() else None
    if not isinstance(job, dict) or job.get("kind") != "tactile":
        raise InputError("is not a tactile dataset (expected a job.json of kind 'tactile'; generate one with "
                         "'graspchain dataset generate datasets/tactile.toml --out DIR')", source=str(root))
    split = root / job.get("spec", {}).get("split", "trials")
    sensor = asdict(BioTacConfig())
    trials = []
    for folder in sorted(split.glob("[0-9]" * 6)):
        npz, meta = folder / "trial.npz", folder / "trial.json"
        if not (npz.is_file() and meta.is_file()):
            continue
        try:
            with np.load(npz, allow_pickle=False) as data:
                arrays = {k: data[k] for k in data.files}
        except Exception as exc:
            raise InputError(f"cannot read trial arrays ({exc.__class__.__name__})", source=str(npz)) from None
        info = json.loads(meta.read_text())
        _check_sensor(info, sensor, meta)
        trials.append(Trial(info, arrays))
    if not trials:
        raise InputError("holds no finished trials", source=str(split))
    return trials


def _check_sensor(info: dict, expected: dict, path: Path) -> None:
    """Refuse a trial whose readings come from another tactile model than ``expected`` (the
    library's :class:`BioTacConfig` as a dict)."""
    got = info.get("sensor")
    if got != expected:
        diff = ("missing (written before the sensor model was recorded)" if not isinstance(got, dict) else
                ", ".join(f"{k} {got.get(k)!r} (expected {v!r})" for k, v in expected.items() if got.get(k) != v)
                or f"keys {sorted(got)} (expected {sorted(expected)})")
        raise InputError(f"field 'sensor': the readings come from another tactile sensor model: {diff}; "
                         "regenerate the dataset with 'graspchain dataset generate datasets/tactile.toml --out DIR'",
                         source=str(path))


def split_trials(trials: list[Trial], seed: int = 0, unseen: str = UNSEEN_OBJECT,
                 holdout_objects=HOLDOUT_OBJECTS) -> dict:
    """``{"train": [...], "heldout": [...], "unseen": [...], "heldout_weights": {object: index}}``."""
    rng = np.random.default_rng(seed)
    held = {name: int(rng.integers(5)) for name in holdout_objects}
    out = {"train": [], "heldout": [], "unseen": [], "heldout_weights": held}
    for t in trials:
        if t.object == unseen:
            out["unseen"].append(t)
        elif held.get(t.object) == t.weight_index:
            out["heldout"].append(t)
        else:
            out["train"].append(t)
    return out


def frames(trials: list[Trial], which: str, stride: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Raw ``(K, L, S)`` of the ``"positive"``, ``"stable"`` or ``"unstable"`` samples of
    ``trials`` (every ``stride``-th of each trial; see the module doc)."""
    if which not in ("positive", "stable", "unstable"):
        raise InputError(f"frames: which must be 'positive', 'stable' or 'unstable', got {which!r}")
    Ks, Ls, Ss = [], [], []
    for t in trials:
        a = t.arrays
        if which == "positive" and not t.meta.get("positive", False):
            continue
        if which in ("positive", "stable"):
            keep = a["label"] == 1
        else:
            keep = (a["label"] == 0) & (a["n_contacts"] >= 2)
        idx = np.flatnonzero(keep)[::stride]
        Ks.append(a["K"][idx])
        Ls.append(a["L"][idx])
        Ss.append(a["S"][idx])
    if not Ks:
        return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 57))
    return np.concatenate(Ks), np.concatenate(Ls), np.concatenate(Ss)
