"""The learned thin-sheet models of seed 003 and their training (no simulator).

:class:`SheetModels` is one folder (the shipped ``trained/sheet`` by default, :data:`DEFAULT_DIR`):
``ifee`` (conv AE, 50-d code), ``grnn-initial`` (GRNN, eq. 3), ``generator`` and ``generator-fee``
(key-state generator, :class:`learning.keystate.KeyStateMotionGenerator`), ``baseline`` and
``baseline-fee`` (the every-frame generator, :class:`learning.keystate.EveryFrameMotionGenerator`)
and ``sheet-models.json`` (provenance). :func:`train` fits them all from a ``sheet-demos`` job
folder; :func:`grasp_block` is the initial grasp (eq. 1, ``d_close = GRNN_initial(IFEE(u_i))``)
that ``graspchain infer --sheet-back-image`` adds to a perceived sheet.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from graspchain.errors import InputError
from graspchain.io import atomic_write_json, read_json
from graspchain.paths import TRAINED_DIR
from learning.autoencoder import ConvAutoencoder
from learning.grnn import GRNN, select_epsilon
from learning.keystate import Demonstration, EveryFrameMotionGenerator, KeyStateMotionGenerator, MOTIONS

DEFAULT_DIR = TRAINED_DIR / "sheet"
EPSILON_GRID = (0.03, 0.05, 0.1, 0.2, 0.3, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0)


# -- demonstrations on disk --------------------------------------------------------------------
@dataclass
class DemoRecord:
    """One demonstration item read back from a ``sheet-demos`` job folder."""

    meta: dict
    initial_image: np.ndarray
    d_close_m: float
    frames: np.ndarray
    motions: np.ndarray
    amounts_m: np.ndarray

    def demonstration(self) -> Demonstration | None:
        """The stand-up as a :class:`~learning.keystate.Demonstration` (commands as segments),
        ``None`` when it has fewer than two frames."""
        if self.motions.size < 2:
            return None
        segments, start = [], 0
        for t in range(1, self.motions.size + 1):
            if t == self.motions.size or self.motions[t] != self.motions[start] or \
                    self.amounts_m[t] != self.amounts_m[start]:
                segments.append((int(self.motions[start]), float(self.amounts_m[start]), t - start))
                start = t
        return Demonstration.from_segments(self.frames, segments, initial_motion="close")


def read_demos(folder: str | Path) -> list[DemoRecord]:
    """All items of a ``sheet-demos`` job output folder (``OUT`` or ``OUT/train``)."""
    folder = Path(folder)
    base = folder / "train" if (folder / "train").is_dir() else folder
    items = sorted(p for p in base.glob("[0-9]" * 6) if (p / "demo.npz").is_file())
    if not items:
        raise InputError("holds no sheet demonstrations (expected ITEM/demo.npz from 'graspchain dataset "
                         "generate datasets/sheet-demos.toml')", source=str(folder))
    out = []
    for item in items:
        with np.load(item / "demo.npz", allow_pickle=False) as z:
            out.append(DemoRecord(meta=read_json(item / "demo.json", "demonstration metadata"),
                                  initial_image=z["initial_image"], d_close_m=float(np.asarray(z["d_close_m"]).reshape(-1)[0]),
                                  frames=z["frames"], motions=z["motions"], amounts_m=z["amounts_m"]))
    return out


# -- the models ----------------------------------------------------------------------------------
@dataclass
class SheetModels:
    """IFEE + initial GRNN + key-state generator + every-frame baseline."""

    ifee: ConvAutoencoder
    grnn_initial: GRNN
    generator: KeyStateMotionGenerator
    baseline: EveryFrameMotionGenerator
    info: dict = field(default_factory=dict)

    def close_distance(self, image: np.ndarray) -> float:
        """Eq. (1): d_close (m) from one back image (192, 256) uint8."""
        code = self.ifee.encode(np.asarray(image)[None])
        return float(np.clip(self.grnn_initial.predict(code)[0], 0.0, 0.05))

    def save(self, folder: str | Path = DEFAULT_DIR) -> Path:
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        self.ifee.save(folder / "ifee")
        self.grnn_initial.save(folder / "grnn-initial")
        self.generator.save(folder / "generator")
        self.baseline.save(folder / "baseline")
        atomic_write_json(folder / "sheet-models.json", self.info)
        return folder

    @classmethod
    def load(cls, folder: str | Path = DEFAULT_DIR) -> "SheetModels":
        folder = Path(folder)
        if not (folder / "sheet-models.json").is_file():
            raise InputError("holds no sheet models (expected sheet-models.json from 'graspchain train keystate')",
                             source=str(folder))
        ifee = ConvAutoencoder.load(folder / "ifee")
        return cls(ifee=ifee, grnn_initial=GRNN.load(folder / "grnn-initial"),
                   generator=KeyStateMotionGenerator.load(folder / "generator", ifee),
                   baseline=EveryFrameMotionGenerator.load(folder / "baseline", ifee),
                   info=read_json(folder / "sheet-models.json", "sheet model metadata"))


@dataclass(frozen=True)
class TrainSettings:
    ae_epochs: int = 15
    ae_max_images: int = 1200
    fee_epochs: int = 300
    seed: int = 0


def _refit_epsilon(cls, ifee, demos, base_eps: float, seed: int, fee_epochs: int):
    """Fit a generator, choose the GRNN width by 5-fold CV on its own FEE codes, refit."""
    model = cls(ifee, epsilon=base_eps, fee_epochs=fee_epochs, random_state=seed).fit(demos)
    samples = model.dataset(demos)
    go = ~samples.end
    feats = np.concatenate([model.features(demos[d].frames[[f]], [p])
                            for d, f, p in zip(samples.demo[go], samples.frame[go], samples.previous[go])])
    y = samples.amount_m[go]
    onehot = np.eye(len(MOTIONS))[samples.motion[go]]
    X = np.hstack([feats, 1e3 * onehot])  # the one-hot keeps the CV within one motion type, as the four GRNNs do
    eps, mse = select_epsilon(X, y, EPSILON_GRID, n_folds=min(5, len(y)), random_state=seed)
    if eps != base_eps:
        model = cls(ifee, epsilon=eps, fee_epochs=fee_epochs, random_state=seed).fit(demos)
    return model, eps, mse


def train(demo_folder: str | Path, settings: TrainSettings = TrainSettings(),
          progress: Callable[[int, int, str], None] | None = None) -> SheetModels:
    """Train every model from a demonstrations folder (successful demonstrations only).

    ``progress(done, total, stage)`` is called before the first step and after every step
    (``stage`` names the step under way, ``"done"`` at the end): each autoencoder epoch, then
    the key-state generator's and the every-frame baseline's fits (each with its GRNN width
    chosen by cross-validation); ``total = settings.ae_epochs + 2``."""
    t0 = time.perf_counter()
    records = read_demos(demo_folder)
    good = [r for r in records if r.meta.get("success")]
    if len(good) < 5:
        raise InputError(f"only {len(good)} successful demonstrations; expected at least 5", source=str(demo_folder))
    demos = [d for d in (r.demonstration() for r in good) if d is not None]
    rng = np.random.default_rng(settings.seed)
    pool = [r.initial_image for r in good] + [f for d in demos for f in d.frames]
    pick = rng.choice(len(pool), size=min(settings.ae_max_images, len(pool)), replace=False)
    images = np.stack([pool[i] for i in sorted(pick)] + [r.initial_image for r in good])
    total = settings.ae_epochs + 2
    step = progress or (lambda done, total, stage: None)
    stage = f"autoencoder on {len(images)} images"
    step(0, total, stage)
    ifee = ConvAutoencoder(epochs=settings.ae_epochs, random_state=settings.seed).fit(
        images, on_epoch=lambda epoch, loss: step(epoch, total, stage))
    codes = ifee.encode(np.stack([r.initial_image for r in good]))
    d_close = np.array([r.d_close_m for r in good])
    eps0, mse0 = select_epsilon(codes, d_close, EPSILON_GRID, n_folds=min(5, len(good)), random_state=settings.seed)
    grnn = GRNN(eps0).fit(codes, d_close)
    step(settings.ae_epochs, total, "key-state generator")
    generator, eps1, _ = _refit_epsilon(KeyStateMotionGenerator, ifee, demos, 0.3, settings.seed, settings.fee_epochs)
    step(settings.ae_epochs + 1, total, "every-frame baseline")
    baseline, eps2, _ = _refit_epsilon(EveryFrameMotionGenerator, ifee, demos, 0.3, settings.seed,
                                       settings.fee_epochs)
    step(total, total, "done")
    frames_total = int(sum(d.frames.shape[0] for d in demos))
    keys = int(sum(len(d.key_states) for d in demos))
    info = {"demonstrations": len(records), "successful": len(good), "stand_up_demos": len(demos),
            "frames": frames_total, "key_state_samples": keys,
            "key_state_share": keys / frames_total if frames_total else 0.0,
            "label_counts": generator.label_counts_, "ae_images": int(len(images)),
            "ae_final_mse": float(ifee.loss_history_[-1]), "epsilon_initial": eps0,
            "epsilon_generator": eps1, "epsilon_baseline": eps2,
            "initial_cv_rmse_m": float(np.sqrt(np.min(mse0))), "d_close_std_m": float(np.std(d_close)),
            "settings": settings.__dict__, "seconds": round(time.perf_counter() - t0, 1),
            "source": str(demo_folder)}
    return SheetModels(ifee, grnn, generator, baseline, info)


def grasp_block(image: np.ndarray, models: SheetModels | None = None, folder: str | Path = DEFAULT_DIR) -> dict:
    """The sheet's ``"grasp"`` entry for ``graspchain infer``.

    ``image``: the back camera's (192, 256) uint8 IR image at the ratchet-lock depth. Returns
    ``{"model": "ae-grnn", "close_distance_m": float, "features_dim": 50, "epsilon": float,
    "model_dir": str}``.
    """
    models = models or SheetModels.load(folder)
    img = np.asarray(image)
    if img.shape != (models.ifee.height, models.ifee.width) or img.dtype != np.uint8:
        raise InputError(f"sheet grasp: expected a ({models.ifee.height}, {models.ifee.width}) uint8 back image, "
                         f"got {img.shape} {img.dtype}")
    return {"model": "ae-grnn", "close_distance_m": models.close_distance(img),
            "features_dim": int(models.ifee.code_dim), "epsilon": float(models.grnn_initial.epsilon),
            "model_dir": str(folder)}


__all__ = ["DemoRecord", "SheetModels", "TrainSettings", "train", "read_demos", "grasp_block", "DEFAULT_DIR"]
