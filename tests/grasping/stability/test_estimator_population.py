import numpy as np
import pytest

from grasping.stability.estimator_population import (evaluate_trials, lateral_half_m, record_member_trials,
                                                     weight_band)
from grasping.stability.impedance_plan import DEFAULT_MODEL
from grasping.stability.trial import TactileProtocol
from learning.stability_pipeline import StabilityPipeline
from sim.objects.populations import member, population

SHORT = TactileProtocol(duration_s=1.0, search_iterations=2, search_hold_s=0.5)


def test_weight_bands_and_lateral_extent():
    assert weight_band(0.155) == "trained" and weight_band(0.0101) == "trained" and weight_band(0.156) == "beyond"
    box = member(population("stability"), 4).spec  # a 37 g box of 20.6 mm half-width
    assert lateral_half_m(box) == pytest.approx(max(box.size_m[:2]) / 2)


def test_a_recorded_trial_on_a_population_member_is_labelled_and_counted_consistently():
    m = member(population("stability"), 4)  # a train member: a 37 g box
    assert m.split == "train" and m.params["kind"] == "box"
    trials = record_member_trials(m, positives=1, negatives=1, seed=3, protocol=SHORT)
    pos, neg = trials
    assert pos.meta["positive"] and pos.meta["negative_kind"] is None and pos.meta["band"] == "trained"
    assert neg.meta["negative_kind"] == "overweight"  # member 4: the kinds start at 4 mod 3
    assert neg.meta["mass_kg"] > 1.5 * pos.meta["mass_kg"] * 0.999
    assert pos.meta["initial_stiffness_npm"] == pytest.approx(1.15 * pos.meta["k_min_npm"])
    assert pos.arrays["S"].shape == (100, 57) and not pos.meta["lost"]
    assert set(np.unique(pos.arrays["label"])) <= {0, 1, 2} and pos.meta["stable_samples"] > 80
    pipe = StabilityPipeline.load(DEFAULT_MODEL)
    figures = evaluate_trials(trials, pipe)
    rows = figures["rows"]
    assert rows[0]["positive_frames"] == pos.meta["stable_samples"] and rows[1]["positive_frames"] == 0
    assert rows[1]["stable_frames"] == neg.meta["stable_samples"]
    for r in rows:
        assert 0 <= r["gmm"]["positive"] <= r["positive_frames"] and 0 <= r["gmm"]["unstable"] <= r["unstable_frames"]
        assert r["gmm"]["stable"] <= r["stable_frames"]
    g = figures["overall"]["gmm"]
    assert g["tpr_frames"]["n"] == pos.meta["stable_samples"] and g["tpr_frames"]["accepted"] == rows[0]["gmm"]["positive"]
    lo, hi = g["tpr_frames"]["wilson95"]
    assert lo <= g["tpr_frames"]["rate"] <= hi
    assert g["stable_trials_accepted"]["n"] == 1
    assert figures["per_kind"]["box"]["gmm"] == g and list(figures["per_band"]) == ["trained"]
    assert figures["threshold"] == pytest.approx(-29.02, abs=0.01)  # the shipped model's, nothing refitted
    again = record_member_trials(m, positives=1, negatives=0, seed=3, protocol=SHORT)
    np.testing.assert_array_equal(again[0].arrays["S"], pos.arrays["S"])
