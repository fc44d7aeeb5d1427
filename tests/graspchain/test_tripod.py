"""The tripod preshape geometry of the impedance hand."""

import numpy as np
import pytest

from graspchain.errors import FieldError, InputError
from graspchain.tripod import FINGERTIP_RADIUS_M, Preshape, preshape_fingertips, rest_lengths_of


def test_preshape_places_fingertips_on_the_surface_normal():
    q = preshape_fingertips(0.033, Preshape(spread_m=0.02, gap_m=0.0))
    np.testing.assert_allclose(np.linalg.norm(q[:, :2], axis=1), 0.033 + 0.015)  # round: radius + pad
    contacts = q[:, :2] * 0.033 / 0.048  # the contact points lie on the radius to the centres
    np.testing.assert_allclose(contacts[:2, 1], [-0.02, 0.02])
    assert q[2, 0] > 0 > q[0, 0] and q[2, 1] == 0
    flat = preshape_fingertips(0.02, Preshape(gap_m=0.0), "flat")
    np.testing.assert_allclose(np.abs(flat[:, 0]), 0.035)
    with pytest.raises(InputError):
        preshape_fingertips(0.01, Preshape(spread_m=0.02))
    with pytest.raises(FieldError):
        Preshape(spread_m=-1.0)


def test_rest_lengths_are_distances_to_the_centroid():
    q = preshape_fingertips(0.03, Preshape(spread_m=0.02, gap_m=0.0))
    d = rest_lengths_of(q)
    np.testing.assert_allclose(d, np.linalg.norm(q - q.mean(axis=0), axis=1))
    assert d[0] == pytest.approx(d[1]) and FINGERTIP_RADIUS_M == 0.015
