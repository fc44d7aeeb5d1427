"""Key-state motion generation for the stand-up manipulation (seed Sec. III-B, eqs. 4-8, Fig. 5).

A demonstration is a sequence of ``T`` frames with, for every frame, the gripper command being
executed: a motion type of eq. (4) -- one of ``MOTIONS = (down, up, close, open)`` -- and its
operation amount in metres. Frame ``t`` is the image captured at step ``t``; ``motions[t]`` is the
command that runs from frame ``t`` to frame ``t + 1``; the amount is the total amount of that
command, so it is constant over the frames of one command.

Key states (eq. 4: "the state when u_gm changed, namely, the commanded gripper motion was
completed and the subsequent command was communicated"): with ``t_0 = 0`` and
``t_1 < ... < t_{K-1}`` the frames where ``motions[t] != motions[t-1]``, the key states are

* ``t_k`` (k = 0..K-1): the frame at which command ``k`` is issued, i.e. the state once command
  ``k - 1`` has been completed (for k = 0: the state after the initial grasp, whose last motion
  is ``initial_motion``, "close" by default);
* ``T - 1``: the last frame, the state once the last command has been completed (the
  demonstration must end when it is done, so its last command spans at least two frames).

Training samples (eq. 8, ``D = [u_i, u_e, u_gm, d_c]``): the sample of key state ``t_k`` has the
image ``frames[t_k]``, the motion that produced it (``motions[t_k - 1]``, the previous command
type fed back, eq. 5), the end label "ongoing", and the targets ``motions[t_k]`` / ``amounts_m[t_k]``
(the command issued there). The last key state is labelled "end" and has no motion target.
``u_e`` is ``[1, 0]`` for ongoing and ``[0, 1]`` for end (index 1 = end).

The generator (Fig. 5): ``u_if = IFEE(image)`` (a pluggable image encoder), ``u_c = [u_if, u_gm]``
(eq. 5), ``u_cf = FEE(u_c)`` (eq. 6, a :class:`~learning.autoencoder.DenseAutoencoder`), then an
end-judgment softmax (eq. 7), a motion-type softmax (trained on the ongoing samples) and four
GRNNs (eq. 3), one per motion type, for the operation amount.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Protocol, Sequence

import numpy as np

from graspchain.errors import InputError, ModelFileError
from graspchain.modelfile import load_arrays, save_arrays, sha256_file
from learning.autoencoder import DenseAutoencoder
from learning.base import ParamsMixin
from learning.grnn import GRNN
from learning.softmax import SoftmaxClassifier

MOTIONS: tuple[str, ...] = ("down", "up", "close", "open")
ONGOING, END = 0, 1
VERSION = 1


class ImageEncoder(Protocol):
    """Anything with ``encode((n, H, W) images) -> (n, d) features``, already fitted (the IFEE)."""

    def encode(self, images) -> np.ndarray: ...


def motion_index(motion) -> int:
    """Index in :data:`MOTIONS` of a motion name (or an index, checked)."""
    if isinstance(motion, (int, np.integer)) and not isinstance(motion, bool):
        if 0 <= int(motion) < len(MOTIONS):
            return int(motion)
    elif isinstance(motion, str) and motion.lower() in MOTIONS:
        return MOTIONS.index(motion.lower())
    raise InputError(f"expected a motion type in {MOTIONS} (or its index 0-3), got {motion!r}")


def one_hot(motions: Sequence) -> np.ndarray:
    """u_gm of eq. (4): (n,) motion names/indices -> (n, 4) one-hot rows [down, up, close, open]."""
    idx = np.array([motion_index(m) for m in motions], dtype=np.int64)
    return np.eye(len(MOTIONS))[idx]


def _runs(motions: np.ndarray) -> np.ndarray:
    """Start frames of the runs of equal motion type: [0, t_1, ..., t_{K-1}]."""
    return np.concatenate([[0], np.flatnonzero(motions[1:] != motions[:-1]) + 1]).astype(np.int64)


def key_state_indices(motions: Sequence) -> np.ndarray:
    """Key-state frame indices ``[t_0 = 0, t_1, ..., t_{K-1}, T - 1]`` of a (T,) motion sequence.

    ``t_k`` (k >= 1) is the first frame whose motion type differs from the previous frame's;
    ``T - 1`` is the final state. Raises :class:`InputError` if the last command starts on the last
    frame (its completed state was not recorded).
    """
    m = np.array([motion_index(x) for x in motions], dtype=np.int64)
    if m.size < 2:
        raise InputError(f"a demonstration needs at least 2 frames, got {m.size}")
    starts = _runs(m)
    if starts[-1] == m.size - 1:
        raise InputError("the last command starts on the last frame, so its completed state is not recorded "
                         "(expected the demonstration to end after its last command has finished)")
    return np.concatenate([starts, [m.size - 1]])


@dataclass(frozen=True, eq=False)
class Demonstration:
    """One demonstration: ``frames`` (T, H, W) images, ``motions`` (T,) motion names or indices,
    ``amounts_m`` (T,) operation amount (metres, >= 0) of the command running at each frame,
    ``initial_motion``: the motion type that produced frame 0 (the initial grasp ends closing)."""

    frames: np.ndarray
    motions: np.ndarray
    amounts_m: np.ndarray
    initial_motion: str = "close"

    def __post_init__(self):
        frames = np.asarray(self.frames)
        motions = np.array([motion_index(m) for m in np.asarray(self.motions).ravel()], dtype=np.int64)
        amounts = np.asarray(self.amounts_m, dtype=float).ravel()
        if frames.ndim != 3 or frames.shape[0] != motions.size or amounts.size != motions.size:
            raise InputError(f"Demonstration: expected frames (T, H, W), motions (T,) and amounts_m (T,), got "
                             f"{frames.shape}, ({motions.size},) and ({amounts.size},)")
        if not np.all(np.isfinite(amounts)) or np.any(amounts < 0):
            raise InputError("Demonstration: amounts_m must be finite and >= 0 (metres)")
        starts = _runs(motions)
        ends = np.append(starts[1:], motions.size)
        for s, e in zip(starts, ends):
            if np.ptp(amounts[s:e]) > 1e-12:
                raise InputError(f"Demonstration: the amount changes within one command (frames {s}-{e - 1}, "
                                 f"type {MOTIONS[motions[s]]}); expected one amount per command (merge "
                                 f"consecutive commands of one type, e.g. with Demonstration.from_segments)")
        key_state_indices(motions)
        object.__setattr__(self, "frames", frames)
        object.__setattr__(self, "motions", motions)
        object.__setattr__(self, "amounts_m", amounts)
        object.__setattr__(self, "initial_motion", MOTIONS[motion_index(self.initial_motion)])

    @classmethod
    def from_segments(cls, frames, segments: Sequence[tuple], initial_motion: str = "close") -> "Demonstration":
        """Build from commands ``(motion, amount_m, n_frames)`` in order (n_frames summing to T).

        Consecutive commands of the same type are one command for the key states (the type did
        not change); they are merged and their amounts summed.
        """
        motions, amounts = [], []
        merged: list[list] = []
        for seg in segments:
            if len(seg) != 3 or not isinstance(seg[2], (int, np.integer)) or seg[2] < 1:
                raise InputError(f"Demonstration.from_segments: expected (motion, amount_m, n_frames >= 1), got {seg!r}")
            m = motion_index(seg[0])
            if merged and merged[-1][0] == m:
                merged[-1][1] += float(seg[1])
                merged[-1][2] += int(seg[2])
            else:
                merged.append([m, float(seg[1]), int(seg[2])])
        for m, amount, n in merged:
            motions += [m] * n
            amounts += [amount] * n
        return cls(frames=frames, motions=np.array(motions), amounts_m=np.array(amounts),
                   initial_motion=initial_motion)

    @property
    def key_states(self) -> np.ndarray:
        return key_state_indices(self.motions)

    def previous_motion(self, t: int) -> int:
        """Index of the motion type that produced frame ``t``."""
        return motion_index(self.initial_motion) if t == 0 else int(self.motions[t - 1])


@dataclass(frozen=True, eq=False)
class MotionSamples:
    """Training samples (eq. 8), as references into a list of demonstrations. All (N,):
    ``demo``/``frame`` index the image, ``previous`` the fed-back motion index, ``end`` the end
    label, ``motion`` the target motion index (-1 for end samples), ``amount_m`` the target amount
    in metres (NaN for end samples)."""

    demo: np.ndarray
    frame: np.ndarray
    previous: np.ndarray
    end: np.ndarray
    motion: np.ndarray
    amount_m: np.ndarray

    def __len__(self) -> int:
        return int(self.demo.size)

    def label_counts(self) -> dict[str, int]:
        """Counts like Table I of the seed: per target motion type, and "end"."""
        counts = {m: int(np.sum((self.motion == i) & ~self.end)) for i, m in enumerate(MOTIONS)}
        counts["end"] = int(np.sum(self.end))
        return counts


def _check_demos(demos) -> list[Demonstration]:
    demos = list(demos) if not isinstance(demos, Demonstration) else [demos]
    if not demos or not all(isinstance(d, Demonstration) for d in demos):
        raise InputError("expected a non-empty sequence of Demonstration objects")
    shapes = {d.frames.shape[1:] for d in demos}
    if len(shapes) != 1:
        raise InputError(f"all demonstrations must have frames of one shape, got {sorted(shapes)}")
    return demos


def _end_frames(demo: Demonstration, end_frames: int) -> np.ndarray:
    if not isinstance(end_frames, (int, np.integer)) or end_frames < 1:
        raise InputError(f"end_frames must be a positive integer, got {end_frames!r}")
    T = demo.motions.size
    last_start = int(_runs(demo.motions)[-1])
    if T - end_frames <= last_start:
        raise InputError(f"end_frames={end_frames} reaches back to the frame where the last command is issued "
                         f"(frame {last_start} of {T}); expected the last {end_frames} frames to follow it")
    return np.arange(T - end_frames, T)


def _pack(rows: list[tuple]) -> MotionSamples:
    cols = list(zip(*rows))
    return MotionSamples(demo=np.array(cols[0], dtype=np.int64), frame=np.array(cols[1], dtype=np.int64),
                         previous=np.array(cols[2], dtype=np.int64), end=np.array(cols[3], dtype=bool),
                         motion=np.array(cols[4], dtype=np.int64), amount_m=np.array(cols[5], dtype=float))


def key_state_dataset(demos, end_frames: int = 1) -> MotionSamples:
    """Samples at the key states only (module docstring). ``end_frames`` > 1 labels the last
    ``end_frames`` frames "end" (all after the last command's issue frame, e.g. when the
    demonstrator held still at the goal), with the last motion type fed back."""
    rows = []
    for j, demo in enumerate(_check_demos(demos)):
        for t in key_state_indices(demo.motions)[:-1]:
            rows.append((j, int(t), demo.previous_motion(int(t)), False, int(demo.motions[t]),
                         float(demo.amounts_m[t])))
        for t in _end_frames(demo, end_frames):
            rows.append((j, int(t), int(demo.motions[-1]), True, -1, np.nan))
    return _pack(rows)


def every_frame_dataset(demos, end_frames: int = 1) -> MotionSamples:
    """Baseline samples at every frame ("imitate every frame").

    Frame ``t`` (not among the last ``end_frames``) gets the fed-back type ``motions[t - 1]``, the
    target type ``motions[t]`` and as target amount the per-frame increment of its command: the
    command's amount divided by the number of frame steps it spans (up to the next command's
    issue frame, or to ``T - 1`` for the last command), i.e. a constant-speed split. The last
    ``end_frames`` frames are labelled "end".
    """
    rows = []
    for j, demo in enumerate(_check_demos(demos)):
        T = demo.motions.size
        ends = set(_end_frames(demo, end_frames).tolist())
        starts = _runs(demo.motions)
        stops = np.append(starts[1:], T - 1)
        for s, e in zip(starts, stops):
            step = float(demo.amounts_m[s]) / float(e - s)
            for t in range(int(s), int(e)):
                if t not in ends:
                    rows.append((j, t, demo.previous_motion(t), False, int(demo.motions[t]), step))
        for t in sorted(ends):
            rows.append((j, t, demo.previous_motion(t), True, -1, np.nan))
    return _pack(rows)


@dataclass(frozen=True, eq=False)
class MotionPrediction:
    """Batch output of a motion generator, all (n,) but ``p_motion`` (n, 4): ``done`` (end
    judged), ``motion`` (index into MOTIONS, -1 where done), ``amount_m`` (metres, 0 where done),
    ``p_end`` (probability of "end", eq. 7), ``p_motion`` (motion-type softmax)."""

    done: np.ndarray
    motion: np.ndarray
    amount_m: np.ndarray
    p_end: np.ndarray
    p_motion: np.ndarray


class KeyStateMotionGenerator(ParamsMixin):
    """Fig. 5 motion generator trained on the key states of demonstrations.

    ``image_encoder``: a fitted :class:`ImageEncoder` (e.g. ``ConvAutoencoder``; it is not
    trained here). ``fee_*``: the FEE autoencoder (code 40-d in the seed) and its training;
    ``epsilon``: width of the four GRNNs (0.3 in the seed, in FEE code units; see
    :func:`learning.grnn.select_epsilon`); ``l2``/``class_weight``: the softmax heads;
    ``end_threshold``: "end" when its probability exceeds it; ``end_frames``: see
    :func:`key_state_dataset`.
    """

    sampling = "key_states"

    def __init__(self, image_encoder: ImageEncoder, *, fee_code_dim: int = 40, fee_hidden: Sequence[int] = (48,),
                 fee_epochs: int = 300, fee_batch_size: int = 64, fee_lr: float = 1e-3, epsilon: float = 0.3,
                 l2: float = 1e-3, class_weight: str | None = None, end_threshold: float = 0.5,
                 end_frames: int = 1, random_state: int = 0):
        self.image_encoder = image_encoder
        self.fee_code_dim = fee_code_dim
        self.fee_hidden = fee_hidden
        self.fee_epochs = fee_epochs
        self.fee_batch_size = fee_batch_size
        self.fee_lr = fee_lr
        self.epsilon = epsilon
        self.l2 = l2
        self.class_weight = class_weight
        self.end_threshold = end_threshold
        self.end_frames = end_frames
        self.random_state = random_state

    def dataset(self, demos) -> MotionSamples:
        return key_state_dataset(demos, self.end_frames)

    def _encode_samples(self, demos: list[Demonstration], samples: MotionSamples) -> np.ndarray:
        out = None
        for j, demo in enumerate(demos):
            rows = np.flatnonzero(samples.demo == j)
            if rows.size == 0:
                continue
            frames, inverse = np.unique(samples.frame[rows], return_inverse=True)
            codes = self._encode(demo.frames[frames])[inverse]
            if out is None:
                out = np.empty((len(samples), codes.shape[1]))
            out[rows] = codes
        return out

    def _encode(self, images) -> np.ndarray:
        codes = np.asarray(self.image_encoder.encode(images), dtype=float)
        if codes.ndim != 2 or codes.shape[0] != len(images) or not np.all(np.isfinite(codes)):
            raise InputError(f"image_encoder.encode must return finite (n, d) features, got shape {codes.shape}")
        return codes

    def fit(self, demos) -> "KeyStateMotionGenerator":
        """Train FEE, the two softmax heads and the four GRNNs on the samples of ``demos``."""
        if not 0.0 < float(self.end_threshold) < 1.0:
            raise InputError(f"end_threshold must lie in (0, 1), got {self.end_threshold!r}")
        demos = _check_demos(demos)
        samples = self.dataset(demos)
        u_if = self._encode_samples(demos, samples)
        u_c = np.hstack([u_if, np.eye(len(MOTIONS))[samples.previous]])
        self.fee_ = DenseAutoencoder(u_c.shape[1], self.fee_code_dim, self.fee_hidden, epochs=self.fee_epochs,
                                     batch_size=self.fee_batch_size, lr=self.fee_lr,
                                     random_state=self.random_state).fit(u_c)
        u_cf = self.fee_.encode(u_c)
        self.end_head_ = SoftmaxClassifier(2, self.l2, self.class_weight).fit(u_cf, samples.end.astype(np.int64))
        go = ~samples.end
        self.motion_head_ = SoftmaxClassifier(len(MOTIONS), self.l2, self.class_weight).fit(
            u_cf[go], samples.motion[go])
        self.grnns_ = {}
        for i, name in enumerate(MOTIONS):
            rows = go & (samples.motion == i)
            if np.any(rows):
                self.grnns_[name] = GRNN(self.epsilon).fit(u_cf[rows], samples.amount_m[rows])
        self.label_counts_ = samples.label_counts()
        return self

    def _check_fitted(self) -> None:
        if not hasattr(self, "grnns_"):
            raise InputError(f"{type(self).__name__}: call fit() (or load()) first")

    def features(self, images, previous_motions: Sequence) -> np.ndarray:
        """u_cf of eq. (6): (n, H, W) images and (n,) previous motion types -> (n, fee_code_dim)."""
        self._check_fitted()
        prev = one_hot(previous_motions)
        u_if = self._encode(images)
        if prev.shape[0] != u_if.shape[0]:
            raise InputError(f"expected one previous motion per image, got {prev.shape[0]} for {u_if.shape[0]} images")
        if u_if.shape[1] + len(MOTIONS) != self.fee_.input_dim:
            raise InputError(f"the image encoder gives {u_if.shape[1]} features; this generator was trained "
                             f"with {self.fee_.input_dim - len(MOTIONS)}")
        return self.fee_.encode(np.hstack([u_if, prev]))

    def predict(self, images, previous_motions: Sequence) -> MotionPrediction:
        """Batch version of :meth:`step`: (n, H, W) images, (n,) previous motion types."""
        u_cf = self.features(images, previous_motions)
        p_end = self.end_head_.predict_proba(u_cf)[:, END]
        p_motion = self.motion_head_.predict_proba(u_cf)
        done = p_end > float(self.end_threshold)
        motion = np.where(done, -1, np.argmax(p_motion, axis=1))
        amount = np.zeros(len(u_cf))
        for i, name in enumerate(MOTIONS):
            rows = motion == i
            if np.any(rows):
                amount[rows] = self.grnns_[name].predict(u_cf[rows])
        return MotionPrediction(done=done, motion=motion, amount_m=amount, p_end=p_end, p_motion=p_motion)

    def step(self, image, previous_motion) -> tuple[bool, str | None, float]:
        """One key state: (H, W) image and the previous motion type (only the type is fed back,
        not its amount) -> ``(done, motion, amount_m)``; ``motion`` is None and ``amount_m`` 0 when done."""
        image = np.asarray(image)
        if image.ndim != 2:
            raise InputError(f"step: expected one (H, W) image, got shape {image.shape}")
        pred = self.predict(image[None], [previous_motion])
        if pred.done[0]:
            return True, None, 0.0
        return False, MOTIONS[int(pred.motion[0])], float(pred.amount_m[0])

    # ---- model files -------------------------------------------------------------------------
    @classmethod
    def _kind(cls) -> str:
        return f"motion-generator-{cls.sampling}"

    @staticmethod
    def _fee_path(path: str | Path) -> Path:
        base = Path(path).with_suffix("")
        return base.with_name(base.name + "-fee")

    def save(self, path: str | Path) -> Path:
        """Write ``path.npz``/``.json`` (heads, GRNNs, settings) and ``path-fee.pt``/``.json`` (FEE).
        The image encoder is not saved (save it on its own)."""
        self._check_fitted()
        fee_file = self.fee_.save(self._fee_path(path))
        arrays = {**self.end_head_.to_arrays("end_"), **self.motion_head_.to_arrays("motion_")}
        for name, grnn in self.grnns_.items():
            arrays.update(grnn.to_arrays(f"grnn_{name}_"))
        meta = {"fee_file": fee_file.name, "fee_sha256": sha256_file(fee_file), "grnn_motions": list(self.grnns_),
                "label_counts": self.label_counts_,
                "params": {"fee_code_dim": self.fee_code_dim, "fee_hidden": list(self.fee_hidden),
                           "fee_epochs": self.fee_epochs, "fee_batch_size": self.fee_batch_size,
                           "fee_lr": self.fee_lr, "epsilon": self.epsilon, "l2": self.l2,
                           "class_weight": self.class_weight, "end_threshold": self.end_threshold,
                           "end_frames": self.end_frames, "random_state": self.random_state}}
        return save_arrays(path, arrays, kind=self._kind(), version=VERSION, meta=meta)

    @classmethod
    def load(cls, path: str | Path, image_encoder: ImageEncoder) -> "KeyStateMotionGenerator":
        """Load a generator saved by :meth:`save`; ``image_encoder`` must be the one it was trained with."""
        arrays, side = load_arrays(path, kind=cls._kind(), version=VERSION)
        src = str(Path(path).with_suffix(".npz"))
        meta = side.get("meta") or {}
        fee_path = cls._fee_path(path).with_suffix(".pt")
        try:
            params = dict(meta["params"])
            params["fee_hidden"] = tuple(params["fee_hidden"])
            model = cls(image_encoder, **params)
            motions = list(meta["grnn_motions"])
            fee_sha = meta["fee_sha256"]
            label_counts = dict(meta["label_counts"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ModelFileError(f"metadata lacks or mangles generator settings ({exc})", source=src) from None
        model.fee_ = DenseAutoencoder.load(fee_path)
        if sha256_file(fee_path) != fee_sha:
            raise ModelFileError(f"{fee_path.name} is not the FEE saved with this generator (sha256 differs)",
                                 source=src)
        model.end_head_ = SoftmaxClassifier.from_arrays(arrays, "end_", src)
        model.motion_head_ = SoftmaxClassifier.from_arrays(arrays, "motion_", src)
        model.grnns_ = {m: GRNN.from_arrays(arrays, f"grnn_{m}_", src) for m in motions}
        model.label_counts_ = label_counts
        return model


class EveryFrameMotionGenerator(KeyStateMotionGenerator):
    """Baseline: the same networks trained on every frame (:func:`every_frame_dataset`).

    Meant to be called at every frame; ``amount_m`` is then the per-frame increment of the motion.
    """

    sampling = "every_frame"

    def dataset(self, demos) -> MotionSamples:
        return every_frame_dataset(demos, self.end_frames)
