"""The early shrink velocity (labkit.inference.biot); the two velocity readings of Bi are tested in test_biot.py."""

import numpy as np
import pytest

from labkit.inference.biot import shrink_velocity


def test_shrink_velocity_of_a_line():
    t = np.arange(20.0)
    v = shrink_velocity(t, 100 - 0.5 * t, window=(0, 10))
    assert v["v_um_s"] == pytest.approx(0.5) and v["R_wet_um"] == pytest.approx(100)


