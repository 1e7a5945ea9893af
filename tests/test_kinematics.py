"""Characteristic defect frequencies (rigid kinematics, no slip)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from ballpass.simulate import BearingGeometry, bearing_by_name, fault_frequencies, fault_orders


def test_6305_at_1200_rpm_matches_patil_2010():
    """Patil et al. (2010), section 4.1: BPFO 51.8 Hz, BPFI 88.19 Hz, cage 46.5 rad/s."""
    f = fault_frequencies(bearing_by_name("6305"), 1200 / 60)
    assert f["bpfo"] == pytest.approx(51.81, abs=0.005)
    assert f["bpfi"] == pytest.approx(88.19, abs=0.005)
    assert 2 * math.pi * f["ftf"] == pytest.approx(46.50, abs=0.005)
    assert f["bsf"] == pytest.approx(35.88, abs=0.005)
    assert f["shaft"] == 20.0


def test_6205_orders_match_the_cwru_table():
    """CWRU drive-end 6205: 3.5848 / 5.4152 / 0.39828 / 2.357 times the shaft speed."""
    orders = fault_orders(bearing_by_name("6205"))
    assert orders.bpfo == pytest.approx(3.5848, abs=5e-5)
    assert orders.bpfi == pytest.approx(5.4152, abs=5e-5)
    # The published table rounds inconsistently (9 x 0.39828 = 3.5845): 1e-4 relative.
    assert orders.ftf == pytest.approx(0.39828, rel=1e-4)
    assert orders.bsf == pytest.approx(2.357, abs=5e-4)


def test_za2115_at_2000_rpm_matches_the_ims_rig_figures():
    """The IMS rig's Rexnord ZA-2115 (16 rollers, 0.331 in on a 2.815 in pitch, 15.17 deg), the
    catalogue's one contact angle, at 2000 rpm (Qiu et al., J. Sound Vib. 2006): BPFO 236.4,
    BPFI 296.9, BSF 139.9 Hz; the angle enters as cos(alpha) (cos^2 would put BPFO at 237.4)."""
    f = fault_frequencies(bearing_by_name("ZA-2115"), 2000 / 60)
    assert f["bpfo"] == pytest.approx(236.4, abs=0.05)
    assert f["bpfi"] == pytest.approx(296.9, abs=0.05)
    assert f["bsf"] == pytest.approx(139.9, abs=0.05)
    assert f["ftf"] == pytest.approx(236.4 / 16, abs=0.01)


@given(
    z=st.integers(3, 30),
    ratio=st.floats(0.05, 0.4),
    angle_deg=st.floats(0.0, 40.0),
    shaft_hz=st.floats(0.5, 500.0),
)
def test_kinematic_identities(z, ratio, angle_deg, shaft_hz):
    """BPFO + BPFI = Z fr; BPFO = Z FTF; BPFI = Z (fr - FTF); frequencies scale with speed."""
    pitch = 50e-3
    d = ratio * pitch
    if pitch * math.sin(math.pi / z) <= d:
        return  # the balls would overlap: not a bearing
    g = BearingGeometry(n_balls=z, ball_diameter_m=d, pitch_diameter_m=pitch,
                        contact_angle_rad=math.radians(angle_deg))
    f = fault_frequencies(g, shaft_hz)
    assert f["bpfo"] + f["bpfi"] == pytest.approx(z * shaft_hz, rel=1e-12)
    assert f["bpfo"] == pytest.approx(z * f["ftf"], rel=1e-12)
    assert f["bpfi"] == pytest.approx(z * (shaft_hz - f["ftf"]), rel=1e-12)
    assert 0 < f["ftf"] < shaft_hz / 2 and f["bpfi"] > f["bpfo"]
    doubled = fault_frequencies(g, 2 * shaft_hz)
    assert doubled["bpfi"] == pytest.approx(2 * f["bpfi"], rel=1e-12)
    assert doubled["two_bsf"] == pytest.approx(2 * f["two_bsf"], rel=1e-12)


def test_contact_angle_moves_lines_towards_the_rigid_limit():
    """A larger contact angle shortens the effective ball ratio: BPFO rises, BPFI falls."""
    base = dict(n_balls=9, ball_diameter_m=7.94e-3, pitch_diameter_m=39.04e-3)
    flat = fault_orders(BearingGeometry(**base))
    tilted = fault_orders(BearingGeometry(**base, contact_angle_rad=math.radians(30)))
    assert tilted.bpfo > flat.bpfo and tilted.bpfi < flat.bpfi
    assert tilted.ftf > flat.ftf
