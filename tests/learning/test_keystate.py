"""Key-state extraction, the datasets of eq. (8), and the Fig. 5 motion generators."""

import json

import numpy as np
import pytest
import torch

from graspchain.errors import InputError, ModelFileError
from learning.keystate import (MOTIONS, Demonstration, EveryFrameMotionGenerator, KeyStateMotionGenerator,
                               every_frame_dataset, key_state_dataset, key_state_indices, one_hot)

torch.set_num_threads(1)

# the commands of the seed's Fig. 16 stand-up manipulation (metres)
PLAN = [("down", 0.0162), ("close", 0.0083), ("up", 0.01165), ("close", 0.00427)]
EXPECTED = [m for m, _ in PLAN]


class PoolEncoder:
    """A tiny fixed image encoder (stands in for the IFEE): 2x2 mean pooling of 8x8 images."""

    def encode(self, images):
        images = np.asarray(images, dtype=float)
        return images.reshape(len(images), 4, 2, 4, 2).mean(axis=(2, 4)).reshape(len(images), 16)


def patterns():
    rng = np.random.default_rng(123)
    return rng.uniform(0.0, 1.0, size=(len(PLAN) + 1, 8, 8))


def make_demo(j, lengths=(6, 5, 7, 4), noise=0.01):
    """Frames morph from the pattern of stage k to that of stage k + 1 during command k."""
    pats = patterns()
    rng = np.random.default_rng(1000 + j)
    frames, segments = [], []
    for k, ((motion, amount), n) in enumerate(zip(PLAN, lengths)):
        last = k == len(PLAN) - 1
        steps = n - 1 if last else n
        for s in range(n):
            frac = s / steps
            frames.append((1 - frac) * pats[k] + frac * pats[k + 1])
        segments.append((motion, amount * (1 + 0.05 * j), n))
    frames = np.clip(np.array(frames) + 0.02 * j + noise * rng.normal(size=(len(frames), 8, 8)), 0, 1)
    return Demonstration.from_segments(frames, segments)


def test_key_state_indices_hand_computed():
    motions = ["down"] * 3 + ["close"] * 2 + ["up"] * 4 + ["close"] * 3
    np.testing.assert_array_equal(key_state_indices(motions), [0, 3, 5, 9, 11])
    np.testing.assert_array_equal(key_state_indices([0, 0, 2, 2, 2, 3, 3]), [0, 2, 5, 6])
    with pytest.raises(InputError, match="last command starts on the last frame"):
        key_state_indices(["down", "down", "up"])
    with pytest.raises(InputError, match="motion type"):
        key_state_indices(["down", "sideways"])


def test_one_hot_is_eq4():
    np.testing.assert_array_equal(one_hot(["close"]), [[0, 0, 1, 0]])
    assert one_hot(MOTIONS).tolist() == np.eye(4).tolist()


def test_demonstration_checks_and_segment_merging():
    frames = np.zeros((7, 2, 2))
    demo = Demonstration.from_segments(frames, [("down", 0.01, 2), ("down", 0.005, 1), ("open", 0.02, 4)])
    np.testing.assert_array_equal(demo.motions, [0, 0, 0, 3, 3, 3, 3])
    np.testing.assert_allclose(demo.amounts_m, [0.015] * 3 + [0.02] * 4)
    np.testing.assert_array_equal(demo.key_states, [0, 3, 6])
    with pytest.raises(InputError, match="amount changes within one command"):
        Demonstration(frames, ["down"] * 3 + ["up"] * 4, [0.01, 0.01, 0.02, 0.01, 0.01, 0.01, 0.01])
    with pytest.raises(InputError, match=r"frames \(T, H, W\)"):
        Demonstration(frames[:5], ["down"] * 3 + ["up"] * 4, [0.01] * 7)
    with pytest.raises(InputError, match=">= 0"):
        Demonstration(frames, ["down"] * 3 + ["up"] * 4, [-0.01] * 7)


def test_key_state_dataset_eq8():
    demo = make_demo(0)
    samples = key_state_dataset([demo, make_demo(1)])
    first = samples.demo == 0
    # lengths (6, 5, 7, 4): commands issued at 0, 6, 11, 18; the final state is frame 21
    np.testing.assert_array_equal(samples.frame[first], [0, 6, 11, 18, 21])
    np.testing.assert_array_equal(samples.previous[first], [2, 0, 2, 1, 2])  # close (grasp), down, close, up, close
    np.testing.assert_array_equal(samples.end[first], [False] * 4 + [True])
    np.testing.assert_array_equal(samples.motion[first], [0, 2, 1, 2, -1])
    np.testing.assert_allclose(samples.amount_m[first][:4], [a for _, a in PLAN])
    assert np.isnan(samples.amount_m[first][4])
    assert samples.label_counts() == {"down": 2, "up": 2, "close": 4, "open": 0, "end": 2}
    more_end = key_state_dataset([demo], end_frames=3)
    np.testing.assert_array_equal(more_end.frame[more_end.end], [19, 20, 21])
    with pytest.raises(InputError, match="end_frames"):
        key_state_dataset([demo], end_frames=4)


def test_every_frame_dataset():
    demo = make_demo(0)
    samples = every_frame_dataset([demo])
    assert len(samples) == 22
    np.testing.assert_array_equal(samples.frame, np.arange(22))
    np.testing.assert_array_equal(samples.end, [False] * 21 + [True])
    assert samples.previous[6] == 0 and samples.previous[7] == 2  # down fed back at frame 6, then close
    # per-frame increments: the command amount over the frame steps it spans (6, 5, 7 and 3 steps)
    np.testing.assert_allclose(samples.amount_m[[0, 6, 11, 18]],
                               [0.0162 / 6, 0.0083 / 5, 0.01165 / 7, 0.00427 / 3])


def gen_kwargs(**over):
    kw = dict(fee_code_dim=8, fee_hidden=(16,), fee_epochs=150, fee_batch_size=32, fee_lr=5e-3,
              epsilon=0.05, random_state=0)
    kw.update(over)
    return kw


def rollout(gen, demo_index, max_steps=8):
    """Closed loop on the synthetic task: a correct motion moves the object to the next stage."""
    pats = patterns()
    rng = np.random.default_rng(5000 + demo_index)
    stage, prev, issued = 0, "close", []
    for _ in range(max_steps):
        image = np.clip(pats[stage] + 0.02 * demo_index + 0.01 * rng.normal(size=(8, 8)), 0, 1)
        done, motion, amount = gen.step(image, prev)
        if done:
            return issued, True
        issued.append((motion, amount))
        if stage < len(PLAN) and motion == EXPECTED[stage]:
            stage += 1
        prev = motion
    return issued, False


def test_key_state_generator_closed_loop():
    demos = [make_demo(j) for j in range(4)]
    gen = KeyStateMotionGenerator(PoolEncoder(), **gen_kwargs()).fit(demos)
    assert gen.label_counts_["end"] == 4
    issued, done = rollout(gen, demo_index=2)
    assert done and [m for m, _ in issued] == EXPECTED
    for (m, amount), (_, base) in zip(issued, PLAN):
        assert base * 0.99 <= amount <= base * 1.16  # within the demonstrated amounts
    # on a training key state the narrow GRNN returns that demonstration's amount
    done, motion, amount = gen.step(demos[3].frames[6], "down")
    assert (done, motion) == (False, "close") and amount == pytest.approx(0.0083 * 1.15, rel=1e-3)
    pred = gen.predict(demos[0].frames[[0, 21]], ["close", "close"])
    assert pred.done.tolist() == [False, True] and pred.motion.tolist() == [0, -1]
    assert pred.p_motion.shape == (2, 4) and pred.amount_m[1] == 0.0
    assert pred.p_motion[0, 3] == 0.0  # "open" never demonstrated


def test_generator_input_checks():
    gen = KeyStateMotionGenerator(PoolEncoder(), **gen_kwargs())
    with pytest.raises(InputError, match="fit"):
        gen.step(np.zeros((8, 8)), "down")
    gen.fit([make_demo(0)])
    with pytest.raises(InputError, match="one \\(H, W\\) image"):
        gen.step(np.zeros((1, 8, 8)), "down")
    with pytest.raises(InputError, match="motion type"):
        gen.step(np.zeros((8, 8)), "twist")
    with pytest.raises(InputError, match="Demonstration"):
        gen.fit([])


def test_every_frame_baseline():
    demos = [make_demo(j) for j in range(3)]
    base = EveryFrameMotionGenerator(PoolEncoder(), **gen_kwargs()).fit(demos)
    assert base.label_counts_["end"] == 3 and sum(base.label_counts_.values()) == 66
    frames = demos[1].frames
    prev = [demos[1].previous_motion(t) for t in range(22)]
    pred = base.predict(frames, prev)
    assert pred.done[-1] and not pred.done[:-1].any()
    accuracy = np.mean(pred.motion[:-1] == demos[1].motions[:-1])
    assert accuracy > 0.9
    np.testing.assert_allclose(pred.amount_m[0], 0.0162 * 1.05 / 6, rtol=1e-2)


def test_generator_save_load_round_trip(tmp_path):
    demos = [make_demo(j) for j in range(3)]
    gen = KeyStateMotionGenerator(PoolEncoder(), **gen_kwargs(class_weight="balanced")).fit(demos)
    gen.save(tmp_path / "gen")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["gen-fee.json", "gen-fee.pt", "gen.json", "gen.npz"]
    loaded = KeyStateMotionGenerator.load(tmp_path / "gen", PoolEncoder())
    frames = demos[0].frames
    prev = [demos[0].previous_motion(t) for t in range(len(frames))]
    a, b = gen.predict(frames, prev), loaded.predict(frames, prev)
    for field in ("done", "motion", "amount_m", "p_end", "p_motion"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    assert loaded.class_weight == "balanced" and loaded.label_counts_ == gen.label_counts_
    with pytest.raises(ModelFileError, match="kind"):
        EveryFrameMotionGenerator.load(tmp_path / "gen", PoolEncoder())
    # a FEE from another training run is refused
    other = KeyStateMotionGenerator(PoolEncoder(), **gen_kwargs(random_state=1)).fit(demos)
    other.fee_.save(tmp_path / "gen-fee")
    with pytest.raises(ModelFileError, match="sha256"):
        KeyStateMotionGenerator.load(tmp_path / "gen", PoolEncoder())
    side = json.loads((tmp_path / "gen.json").read_text())
    assert side["meta"]["params"]["epsilon"] == 0.05


def test_learning_modules_never_import_sim_or_grasping():
    import ast
    from pathlib import Path

    root = Path(__file__).resolve().parents[2] / "learning"
    for name in ("grnn", "autoencoder", "softmax", "keystate", "safeopt"):
        tree = ast.parse((root / f"{name}.py").read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                tops = [a.name.split(".")[0] for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                tops = [(node.module or "").split(".")[0]]
            else:
                continue
            assert not set(tops) & {"sim", "grasping", "perception", "pickle"}, (name, tops)


def test_generator_with_a_conv_autoencoder_as_ifee():
    from learning.autoencoder import ConvAutoencoder

    demos = [make_demo(j) for j in range(3)]
    ifee = ConvAutoencoder(8, 8, code_dim=6, channels=(4,), epochs=20, batch_size=16, lr=5e-3, random_state=0).fit(
        np.concatenate([d.frames for d in demos]))
    gen = KeyStateMotionGenerator(ifee, **gen_kwargs()).fit(demos)
    assert gen.fee_.input_dim == 10
    done, motion, amount = gen.step(demos[0].frames[0], "close")
    assert isinstance(done, bool) and (done or motion in MOTIONS) and amount >= 0.0
