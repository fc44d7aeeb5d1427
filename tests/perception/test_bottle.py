"""Circle fits on partial arcs, the joint revolution fit, the grasp-point rule, and the radius
profile of a rendered bottle."""

import numpy as np
import pytest

from perception.bottle import fit_circle, fit_revolution, grasp_point, smooth_profile
from perception.observations import Bottle
from perception.pipeline import analyse


def _kasa(xy):
    A = np.c_[xy, np.ones(len(xy))]
    a, b, c = np.linalg.lstsq(A, (xy**2).sum(axis=1), rcond=None)[0]
    return np.sqrt(c + a * a / 4 + b * b / 4)


def _arc(rng, n=80, radius=0.035, arc_deg=120.0, sigma=0.0015):
    th = np.radians(rng.uniform(-arc_deg / 2, arc_deg / 2, n))
    return np.c_[0.1 + radius * np.cos(th), -0.05 + radius * np.sin(th)] + rng.normal(0, sigma, (n, 2))


def test_circle_fit_on_a_noisy_partial_arc_is_unbiased():
    rng = np.random.default_rng(0)
    ours, kasa = [], []
    for _ in range(200):
        xy = _arc(rng)
        fit = fit_circle(xy)
        ours.append(fit.radius - 0.035)
        kasa.append(_kasa(xy) - 0.035)
    # the algebraic (Kasa) fit shrinks a 120 deg arc with 1.5 mm noise by about 1.7 mm
    assert np.mean(kasa) < -0.0012
    assert abs(np.mean(ours)) < 0.0002
    assert np.median(np.abs(ours)) < 0.001


def test_circle_fit_resists_outliers():
    rng = np.random.default_rng(1)
    errs = []
    for _ in range(50):
        xy = _arc(rng, n=100, arc_deg=150.0, sigma=0.001)
        xy[:12] += rng.uniform(0.01, 0.03, (12, 2))  # 12 % of the points off the arc
        fit = fit_circle(xy)
        errs.append(abs(fit.radius - 0.035))
        assert np.linalg.norm(fit.centre - [0.1, -0.05]) < 0.003
    assert np.median(errs) < 0.0008


def test_revolution_fit_has_no_partial_arc_bias_under_ray_noise():
    """A cylinder of radius 30 mm seen from one side with 4 mm of noise along the rays: a
    geometric circle fit pulls the centre towards the camera by over a millimetre; the ray-wise
    joint fit does not."""
    rng = np.random.default_rng(2)
    cam = np.array([0.0, -0.8, 0.6])
    th, z = rng.uniform(0, 2 * np.pi, 40000), rng.uniform(0.01, 0.2, 40000)
    p = np.c_[0.03 * np.cos(th), 0.03 * np.sin(th), z]
    ray = p - cam
    ray /= np.linalg.norm(ray, axis=1)[:, None]
    front = (p[:, :2] * ray[:, :2]).sum(axis=1) < 0
    p, ray = p[front], ray[front]
    P = p + ray * rng.normal(0, 0.004, len(p))[:, None]
    rev = fit_revolution(P, np.full(len(P), 0.004), cam, 0.01, top_height=0.2)
    circle = fit_circle(P[:, :2])
    assert circle.centre[1] < -0.0008  # the geometric fit's bias
    assert np.linalg.norm(rev.centre) < 0.0004
    assert abs(np.median(rev.radii) - 0.03) < 0.00025
    assert 0.8 < rev.rms < 1.2  # residuals are at the stated noise level


@pytest.mark.parametrize("name", ["bottle-a", "bottle-b", "bottle-d", "bottle-e", "juice-box"])
def test_grasp_point_rule_matches_the_simulator_definition(name):
    from sim.objects import get

    spec = get(name)
    z = np.linspace(0, spec.height_m, 400)
    hg, rg = grasp_point(z, spec.radius_at(z), spec.height_m)
    ref_h, ref_r = spec.grasp_point()
    assert abs(rg - ref_r) < 2e-4 and abs(hg - ref_h) < 0.003


def test_smoothing_keeps_a_constant_profile():
    z = np.linspace(0, 0.2, 81)
    r = np.full_like(z, 0.03)
    np.testing.assert_allclose(smooth_profile(z, r, np.full_like(z, 1e-4)), 0.03)


def test_radius_profile_of_a_rendered_bottle(render):
    from sim.objects import get

    spec = get("bottle-a")  # waisted: 34 mm body, 26.5 mm waist at 95 mm, 13.5 mm neck
    scene = render([(spec, (0.02, 0.03), 0.4, (0.3, 0.6, 0.9, 1.0))], distance=0.7, elevation_deg=45.0, seed=3)
    an = analyse(scene.rgb, scene.depth, scene.K, scene.R, scene.t)
    bottles = [o for o in an.objects if isinstance(o, Bottle)]
    assert len(bottles) == 1
    b = bottles[0]
    prof = np.asarray(b.radius_profile_m)
    body = (prof[:, 0] > 0.1 * spec.height_m) & (prof[:, 0] < 0.85 * spec.height_m)
    err = np.abs(prof[body, 1] - spec.radius_at(prof[body, 0]))
    assert np.median(err) < 0.0006 and err.max() < 0.003
    ref_h, ref_r = spec.grasp_point()
    assert abs(b.grasp_radius_m - ref_r) < 0.001
    assert abs(b.grasp_height_m - ref_h) < 0.01
    assert abs(b.max_radius_m - spec.max_radius()) < 0.001
    assert abs(b.height_m - spec.height_m) < 0.003
    assert np.linalg.norm(np.asarray(b.position_m[:2]) - [0.02, 0.03]) < 0.002
    assert abs(b.position_m[2]) < 0.002 and b.axis[2] > 0.9999
