"""Pour episodes: placement and validation layout, perception in the loop (slow)."""

from __future__ import annotations

import numpy as np
import pytest

from grasping.pour.episodes import VALIDATION_OFFSETS_M, Episode, observe, placement, run_episode, validation_episodes
from perception.observations import Bottle
from sim.objects.squeezable import squeezable


def test_placement_is_seeded_and_jittered():
    a, b = placement((0.1, 0.0), 3), placement((0.1, 0.0), 3)
    assert a == b and placement((0.1, 0.0), 4) != a
    assert abs(a.xy[0] - 0.1) <= 0.01 and abs(a.xy[1]) <= 0.01


def test_validation_is_five_positions_by_five_repetitions():
    eps = validation_episodes("bottle-d", seed=2, theta=(5.0, 3.0, 6.0, 0.0))
    assert len(eps) == 25 and len({e.seed for e in eps}) == 25
    assert sorted({e.position_xy for e in eps}) == sorted(VALIDATION_OFFSETS_M)


def test_perceived_target_is_close_to_the_truth():
    bottle = squeezable("bottle-a")
    place = placement((0.0, 0.0), 1)
    target, det = observe(bottle, place, seed=1, aim_xy=(0.0, 0.0))
    zg, rg = bottle.bottle.grasp_point()
    assert np.hypot(target.base_position_m[0] - place.xy[0], target.base_position_m[1] - place.xy[1]) < 0.004
    assert abs(target.radius_m - rg) < 0.002 and abs(target.grasp_height_m - zg) < 0.01
    assert isinstance(det, Bottle) and (det.grasp_radius_m, det.grasp_height_m) == (target.radius_m,
                                                                                   target.grasp_height_m)


@pytest.mark.slow
def test_episode_is_deterministic():
    ep = Episode("bottle-a", (0.0, 0.0), seed=7, theta=(6.1, 2.6, 6.8, 0.0))
    r1, r2 = run_episode(ep), run_episode(ep)
    for key in ("penalty", "stage", "failure", "max_deflection_m", "perceived"):
        assert r1[key] == r2[key]


def _exploding_world():
    """A World class whose first instance throws every body upwards at 10 km/s on step 60."""
    from sim.world import World

    class Exploding(World):
        built = 0

        def __init__(self, *args, **kwargs):
            Exploding.built += 1
            self._kick_at = 60 if Exploding.built == 1 else -1
            self._steps = 0
            super().__init__(*args, **kwargs)

        def step(self, n: int = 1) -> None:
            for _ in range(int(n)):
                self._steps += 1
                if self._steps == self._kick_at:
                    b = self.bullet
                    for k in range(b.getNumBodies()):
                        b.resetBaseVelocity(b.getBodyUniqueId(k), [0, 0, 1e4], [0, 0, 0])
                super().step(1)

    return Exploding


@pytest.mark.slow
def test_physics_blow_up_is_a_recorded_failure_and_the_job_goes_on(monkeypatch):
    import sim.tasks.pour as task
    from grasping.pour.episodes import run_episodes

    monkeypatch.setattr(task, "World", _exploding_world())
    eps = [Episode("bottle-a", (0.0, 0.0), seed=s, theta=(6.1, 2.6, 6.8, 0.0)) for s in (7, 8)]
    first, second = run_episodes(eps)
    assert first["failure"] == "physics" and not first["success"] and "m/s" in first["physics_error"]
    assert second["failure"] != "physics" and "physics_error" not in second and second["sim_time_s"] > 1.0


@pytest.mark.slow
def test_episodes_on_ray_are_identical_to_local():
    pytest.importorskip("ray", reason="Ray is not installed (pip install 'graspchain[ray]')")
    from grasping.pour.episodes import run_episodes

    eps = [Episode("bottle-a", (0.0, 0.0), seed=s, theta=(1.6, 1.6, 1.6, 0.0)) for s in (3, 4, 5)]
    seen = []
    local = run_episodes(eps, workers=1)
    remote = run_episodes(eps, workers=2, backend="ray", progress=lambda r: seen.append(r["seed"]))
    assert seen == [3, 4, 5]  # progress (what logs are written from) runs in episode order
    for a, b in zip(local, remote):
        a, b = dict(a), dict(b)
        a.pop("wall_time_s"), b.pop("wall_time_s")
        assert a == b
