"""The seed-001 Table 1 domain of the Hey-5 hand."""

import numpy as np
import pytest

from graspchain.errors import InputError
from grasping.pour.domain import HEY5_AXES, hey5_domain


def test_hey5_domain_is_table1():
    d = hey5_domain()
    assert d.shape == (46, 52, 76, 7) and d.size == 1_272_544
    assert len(HEY5_AXES) == 4
    np.testing.assert_allclose(d.lower, [1.6, 1.6, 1.6, -0.015])
    np.testing.assert_allclose(d.upper, [6.1, 6.7, 9.1, 0.015])
    np.testing.assert_allclose(d.axes[3], [-0.015, -0.01, -0.005, 0.0, 0.005, 0.01, 0.015], atol=1e-12)
    np.testing.assert_allclose(np.diff(d.axes[2]), 0.1, atol=1e-9)
    shifted = hey5_domain(center_height_offset=0.02)
    np.testing.assert_allclose(shifted.axes[3], d.axes[3] + 0.02, atol=1e-12)
    with pytest.raises(InputError):
        hey5_domain(float("nan"))
