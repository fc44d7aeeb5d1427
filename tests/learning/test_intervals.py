import math

import pytest

from learning.intervals import Z95, wilson_interval


@pytest.mark.parametrize("s, n", [(45, 50), (23, 75), (1, 25), (7, 9)])
def test_endpoints_solve_the_score_equation(s, n):
    # Wilson's interval is the set of p with |p_hat - p| <= z sqrt(p (1 - p) / n): its ends solve the equality
    p_hat = s / n
    for p in wilson_interval(s, n):
        assert (p_hat - p) ** 2 == pytest.approx(Z95**2 * p * (1 - p) / n, rel=1e-9)


def test_known_values_and_edges():
    low, high = wilson_interval(45, 50)
    assert (round(low, 4), round(high, 4)) == (0.7864, 0.9565)
    low, high = wilson_interval(0, 10)
    assert low == 0.0 and high == pytest.approx(0.2775, abs=1e-4)
    low, high = wilson_interval(10, 10)
    assert high == pytest.approx(1.0) and low == pytest.approx(1 - 0.2775, abs=1e-4)
    assert wilson_interval(0, 0) == (0.0, 1.0)
    assert math.isclose(Z95, 1.959963984540054)
    with pytest.raises(ValueError):
        wilson_interval(11, 10)
