import pytest

from grasping.stability.supported_weight import WeightTestConfig, run_setup, weight_test
from graspchain.errors import FieldError
from grasping.stability.impedance_plan import DEFAULT_MODEL
from sim.world import World, WorldConfig


def test_run_setups_are_seeded_and_start_at_the_lightest_table_one_weight():
    a, _ = run_setup("cup", 2, WeightTestConfig())
    b, _ = run_setup("cup", 2, WeightTestConfig())
    c, _ = run_setup("cup", 3, WeightTestConfig())
    assert a == b and a != c and a.mass_kg == pytest.approx(0.010)
    with pytest.raises(FieldError):
        WeightTestConfig(rate_kgps=0.0)


@pytest.mark.slow
def test_without_adaptation_the_can_slips_soon_after_its_lightest_weight():
    world = World(WorldConfig(timestep_s=0.005))
    res = weight_test(world, "cola-can", 0, None, WeightTestConfig(rate_kgps=0.01))
    world.close()
    assert res["ended"] in ("steady-slip", "lost")
    assert 0.016 < res["supported_kg"] < 0.05 and res["counts"] is None


@pytest.mark.slow
@pytest.mark.skipif(not DEFAULT_MODEL.is_file(), reason="no trained model committed")
def test_short_adaptation_episode_runs_the_estimator_every_sample():
    from learning.stability_pipeline import StabilityPipeline

    pipe = StabilityPipeline.load(DEFAULT_MODEL)
    world = World(WorldConfig(timestep_s=0.005))
    res = weight_test(world, "cola-can", 0, pipe, WeightTestConfig(rate_kgps=0.02, max_mass_factor=1.2))
    world.close()
    assert sum(res["counts"].values()) == len(res["log"]) > 10
    assert res["supported_kg"] > 0.016 and res["ended"] in ("steady-slip", "lost", "cap")


@pytest.mark.slow
def test_paired_runs_are_the_same_on_every_backend():
    from grasping.stability.impedance_plan import DEFAULT_MODEL
    from grasping.stability.supported_weight import paired_runs

    def key(runs):
        return [(r["supported_kg"], r["ended"], r["k_min_npm"]) for cond in ("without", "with") for r in runs[cond]]

    one = paired_runs("box", 2, str(DEFAULT_MODEL))
    assert key(paired_runs("box", 2, str(DEFAULT_MODEL), workers=2)) == key(one)
    pytest.importorskip("ray", reason="Ray is not installed (pip install 'graspchain[ray]')")
    import ray

    try:
        assert key(paired_runs("box", 2, str(DEFAULT_MODEL), workers=2, backend="ray")) == key(one)
    finally:
        ray.shutdown()
