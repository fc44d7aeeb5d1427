"""Learned thin-sheet manipulation (seed 003): initial grasp, stand-up and rotation, closed loop
on images only.

* **Initial grasp** (eq. 1): ``down`` to the ratchet-lock depth, back image ``u_i``, then
  ``d_close = GRNN_initial(IFEE(u_i))`` and ``close`` by it.
* **Stand-up** (Fig. 5): at every key state the back image and the previous motion type go
  through the key-state generator (:class:`learning.keystate.KeyStateMotionGenerator`: FEE,
  end-judgment softmax, motion-type softmax, four per-motion GRNNs); the predicted primitive
  runs to completion and the loop repeats until the generator judges the end (or ``max_commands``).
* **Baseline** (imitate every frame): :class:`learning.keystate.EveryFrameMotionGenerator`, the
  same networks trained on every frame, queried at every frame (``frame_rate_hz``) with a
  per-frame increment.
* **Rotation**: :func:`grasping.sheet.rotation.optimise_rotation` (safe BO on side images).

The learned decisions read only camera images (and the gripper's own commands); the simulator's
ground truth is used only to score the outcome (``SheetScene.standing``, falls).

Models live in one folder (``trained/sheet`` by default): ``ifee`` (conv AE, 50-d code),
``grnn-initial`` (GRNN, eq. 3), ``generator`` and ``generator-fee`` (key-state generator),
``baseline`` and ``baseline-fee`` (every-frame generator), ``sheet-models.json`` (provenance).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from graspchain.errors import InputError
from graspchain.io import atomic_write_json, read_json
from learning.autoencoder import ConvAutoencoder
from learning.grnn import GRNN, select_epsilon
from learning.keystate import Demonstration, EveryFrameMotionGenerator, KeyStateMotionGenerator, MOTIONS
from sim.objects import get as get_object
from sim.objects.primitives import SheetSpec
from sim.tasks.sheet import Episode, SheetScene, SheetTaskConfig

DEFAULT_DIR = Path("trained/sheet")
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


def train(demo_folder: str | Path, settings: TrainSettings = TrainSettings(), progress=None) -> SheetModels:
    """Train every model from a demonstrations folder (successful demonstrations only)."""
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
    if progress:
        progress(f"autoencoder on {len(images)} images")
    ifee = ConvAutoencoder().fit(images, epochs=settings.ae_epochs, random_state=settings.seed)
    codes = ifee.encode(np.stack([r.initial_image for r in good]))
    d_close = np.array([r.d_close_m for r in good])
    eps0, mse0 = select_epsilon(codes, d_close, EPSILON_GRID, n_folds=min(5, len(good)), random_state=settings.seed)
    grnn = GRNN(eps0).fit(codes, d_close)
    if progress:
        progress("key-state generator")
    generator, eps1, _ = _refit_epsilon(KeyStateMotionGenerator, ifee, demos, 0.3, settings.seed, settings.fee_epochs)
    if progress:
        progress("every-frame baseline")
    baseline, eps2, _ = _refit_epsilon(EveryFrameMotionGenerator, ifee, demos, 0.3, settings.seed,
                                       settings.fee_epochs)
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


# -- episodes ----------------------------------------------------------------------------------------
@dataclass
class StandUpResult:
    """Outcome of one initial grasp + stand-up with learned models."""

    object: str
    success: bool
    d_close_m: float
    commands: list[tuple[str, float]]
    recoveries: int
    judged_end: bool
    seconds: float


def _recoveries(commands: list[tuple[str, float]]) -> int:
    """Recovery motions: a stand-up ``down`` or ``open`` (the demonstrated re-grasp)."""
    return sum(m in ("down", "open") for m, _ in commands)


def initial_grasp(scene: SheetScene, models: SheetModels) -> float:
    c = scene.config
    scene.execute("down", c.approach_height_m - c.down_height_m)
    d = models.close_distance(scene.back_image())
    scene.execute("close", d)
    return d


def stand_up(scene: SheetScene, models: SheetModels, max_commands: int = 10) -> tuple[list, bool]:
    """Key-state loop (Fig. 5): returns the commands and whether the generator judged the end."""
    previous, commands = "close", []
    for _ in range(max_commands):
        done, motion, amount = models.generator.step(scene.back_image(), previous)
        if done:
            return commands, True
        scene.execute(motion, amount)
        commands.append((motion, float(amount)))
        previous = motion
    return commands, False


def stand_up_every_frame(scene: SheetScene, models: SheetModels, max_seconds: float = 15.0) -> tuple[list, bool]:
    """Baseline: query the every-frame generator at every frame and move by its increment."""
    previous, commands = "close", []
    period = 1.0 / scene.config.frame_rate_hz
    for _ in range(int(max_seconds / period)):
        done, motion, amount = models.baseline.step(scene.back_image(), previous)
        if done:
            return commands, True
        scene.step_motion(motion, amount, period)
        if commands and commands[-1][0] == motion:
            commands[-1] = (motion, commands[-1][1] + amount)
        else:
            commands.append((motion, float(amount)))
        previous = motion
    return commands, False


def stand_up_fixed(scene: SheetScene, lift_m: float) -> tuple[list, bool]:
    """Blind baseline: one ``up`` of ``lift_m`` (m) and end, no image read."""
    scene.execute("up", lift_m)
    return [("up", float(lift_m))], True


def mean_demonstrated_lift(models: SheetModels) -> float:
    """The mean ``up`` amount (m) of the key states the generator learned from (the blind
    baseline's lift)."""
    grnn = models.generator.grnns_.get("up")
    if grnn is None:
        raise InputError("the sheet generator has no 'up' GRNN (no demonstrated lift)")
    return float(np.mean(grnn.y_))


def episode(name: str, models: SheetModels, seed: int, baseline: bool = False,
            config: SheetTaskConfig = SheetTaskConfig(), fixed_lift_m: float | None = None) -> StandUpResult:
    """One randomised initial grasp + stand-up of object ``name`` with learned models
    (``baseline``: the every-frame generator; ``fixed_lift_m``: the learned initial grasp, then
    the blind fixed lift instead of the generator)."""
    spec = get_object(name)
    if not isinstance(spec, SheetSpec):
        raise InputError(f"--object: expected a sheet preset, got {name!r}")
    t0 = time.perf_counter()
    ep = Episode.draw(spec, config, np.random.default_rng([seed, 991]))
    scene = SheetScene(spec, ep, config, seed=seed)
    try:
        d = initial_grasp(scene, models)
        if fixed_lift_m is not None:
            commands, judged = stand_up_fixed(scene, fixed_lift_m)
        else:
            commands, judged = (stand_up_every_frame if baseline else stand_up)(scene, models)
        ok = scene.standing()
    finally:
        scene.close()
    return StandUpResult(object=name, success=ok, d_close_m=d, commands=commands,
                         recoveries=_recoveries(commands), judged_end=judged, seconds=time.perf_counter() - t0)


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


def summary(results: list[StandUpResult]) -> dict:
    n = len(results)
    return {"trials": n, "successes": int(sum(r.success for r in results)),
            "success_rate": (sum(r.success for r in results) / n) if n else 0.0,
            "recoveries": int(sum(r.recoveries for r in results)),
            "judged_end": int(sum(r.judged_end for r in results)),
            "mean_commands": float(np.mean([len(r.commands) for r in results])) if n else 0.0,
            "seconds": round(float(sum(r.seconds for r in results)), 1)}


def to_json(result: StandUpResult) -> dict:
    return {"object": result.object, "success": result.success, "d_close_m": round(result.d_close_m, 5),
            "commands": [[m, round(a, 5)] for m, a in result.commands], "recoveries": result.recoveries,
            "judged_end": result.judged_end, "seconds": round(result.seconds, 2)}


__all__ = ["SheetModels", "TrainSettings", "train", "read_demos", "episode", "grasp_block", "initial_grasp",
           "stand_up", "stand_up_every_frame", "stand_up_fixed", "mean_demonstrated_lift", "summary", "to_json",
           "DEFAULT_DIR"]
