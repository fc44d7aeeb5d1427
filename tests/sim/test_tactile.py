from types import SimpleNamespace

import numpy as np
import pytest

from sim.tactile import (ELECTRODES, N_ELECTRODES, BioTacArray, BioTacConfig, compress, decompress, electrode_patterns,
                         electrode_response, electrode_sites, stick_slip_level)

PAD = np.array([1.0, 0.0, 0.0])  # pad normal along +x, up along +z


def _contact(fn, direction=PAD, ft=(0.0, 0.0, 0.0), slip=(0.0, 0.0, 0.0)):
    return SimpleNamespace(normal_force_n=fn, normal=-np.asarray(direction, float), tangential_force=np.asarray(ft, float),
                           slip_velocity=np.asarray(slip, float))


def test_electrode_layout_is_19_unit_sites_around_the_pad():
    sites = electrode_sites(PAD)
    assert sites.shape == (N_ELECTRODES, 3) == (ELECTRODES.shape[0], 3)
    np.testing.assert_allclose(np.linalg.norm(sites, axis=1), 1.0)
    np.testing.assert_allclose(sites[0], PAD)
    angles = np.degrees(np.arccos(sites @ PAD))
    np.testing.assert_allclose(angles[1:7], 22.0, atol=1e-9)
    np.testing.assert_allclose(angles[7:], 45.0, atol=1e-9)


def test_known_contact_peaks_under_the_contact_and_scales_with_force():
    sites = electrode_sites(PAD)
    r1 = electrode_response(sites, 1.0, PAD, np.zeros(3), np.zeros(3))
    r2 = electrode_response(sites, 2.0, PAD, np.zeros(3), np.zeros(3))
    assert np.argmax(r1) == 0
    np.testing.assert_allclose(r1[0], BioTacConfig().gain_counts_per_n * 1.0)  # exp(0) at the centre
    assert r2[0] == 2 * r1[0] and np.all(r2 >= r1 - 1e-12)
    # the inner ring reads more than the outer ring: a patch decaying from the contact
    assert r1[1:7].min() > r1[7:].max()
    # a contact towards 'up' (azimuth 90 deg) moves the peak to the up side of the pad
    tilted = np.array([np.cos(0.4), 0.0, np.sin(0.4)])
    r_up = electrode_response(sites, 1.0, tilted, np.zeros(3), np.zeros(3))
    up_side = sites[:, 2] > 0.1
    assert r_up[up_side].mean() > r_up[~up_side].mean()
    assert np.all(electrode_response(sites, 0.0, PAD, np.zeros(3), np.zeros(3)) == 0)


def test_shear_and_slip_change_the_pattern():
    sites = electrode_sites(PAD)
    still = electrode_response(sites, 1.0, PAD, np.zeros(3), np.zeros(3))
    # the fingertip pushes the object up (ft +z): the skin is dragged down (-z)
    sheared = electrode_response(sites, 1.0, PAD, np.array([0, 0, 0.5]), np.zeros(3))
    down = sites[:, 2] < -0.1
    up = sites[:, 2] > 0.1
    assert (sheared - still)[down].mean() > 0 > (sheared - still)[up].mean()
    slipping = electrode_response(sites, 1.0, PAD, np.array([0, 0, 0.5]), np.array([0, 0, -0.02]))
    assert np.abs(slipping - sheared).max() > 20.0  # the patch is dragged along the slip


def test_array_reading_is_57_values_seeded_noisy_and_slip_adds_chatter():
    pads = np.array([PAD, PAD, -PAD])
    a, b = BioTacArray(pads, seed=3), BioTacArray(pads, seed=3)
    contacts = [_contact(1.0), _contact(0.0), _contact(0.5, direction=-PAD)]
    ra, rb = a.read(contacts), b.read(contacts)
    assert ra.shape == (57,)
    np.testing.assert_array_equal(ra, rb)
    assert np.std(ra[19:38]) < 4 * BioTacConfig().noise_counts  # no contact: noise only
    # the centre electrodes read the compressed G F_n (1 N and 0.5 N) up to the noise
    g = BioTacConfig().gain_counts_per_n
    assert abs(ra[0] - compress(g * 1.0)) < 4 * BioTacConfig().noise_counts
    assert abs(ra[38] - compress(g * 0.5)) < 4 * BioTacConfig().noise_counts
    steady = np.array([a.read([_contact(1.0, ft=(0, 0, 0.4))] * 3)[:19] for _ in range(30)])
    slip = np.array([a.read([_contact(1.0, ft=(0, 0, 0.4), slip=(0, 0, -0.03))] * 3)[:19] for _ in range(30)])
    assert slip.std(axis=0).mean() > 5 * steady.std(axis=0).mean()


def test_compressive_response_is_odd_unit_slope_at_zero_and_sublinear():
    cfg = BioTacConfig()
    x = np.array([-4000.0, -400.0, -1.0, 0.0, 1e-3, 30.0, 400.0, 800.0, 4000.0])
    c = compress(x, cfg)
    np.testing.assert_allclose(c, -compress(-x, cfg))
    assert np.all(np.diff(c) > 0)
    assert compress(1e-3, cfg) == pytest.approx(1e-3, rel=1e-3)  # slope 1 at no load
    A = cfg.compression_counts
    assert compress(A, cfg) == pytest.approx(A * np.log(2.0))  # |x| = A
    # a doubling of a strong pressure adds about A ln 2, not the doubled reading
    assert compress(80 * A, cfg) - compress(40 * A, cfg) == pytest.approx(A * np.log(2), rel=0.02)
    np.testing.assert_allclose(decompress(c, cfg), x, atol=1e-9, rtol=1e-12)


def test_stick_slip_needs_sliding_and_makes_the_whole_pattern_fluctuate():
    cfg = BioTacConfig()
    assert stick_slip_level(np.zeros(3), cfg) == 0.0
    assert stick_slip_level(np.array([0, 0, -0.0005]), cfg) < 0.03 * cfg.stick_slip  # creep well below v_s: quiet
    assert stick_slip_level(np.array([0, 0, -0.003]), cfg) == pytest.approx(cfg.stick_slip * np.tanh(1.0))
    assert stick_slip_level(np.array([0, 0, -0.02]), cfg) == pytest.approx(cfg.stick_slip, rel=1e-6)
    slip = np.array([0, 0, -0.02])
    pressure, shear = electrode_patterns(electrode_sites(PAD), 1.0, PAD, np.array([0, 0, 0.4]), slip, cfg)
    np.testing.assert_allclose(pressure + shear, electrode_response(electrode_sites(PAD), 1.0, PAD,
                                                                    np.array([0, 0, 0.4]), slip, cfg))
    # a sliding contact: the pressure and shear patterns swing by c_s of their values, reading to reading,
    # on top of the per-electrode vibration c_v |v|
    a = BioTacArray(np.array([PAD, PAD, PAD]), config=cfg, seed=5)
    # (the readings are compressed; the fluctuation is checked in linear counts)
    sliding = decompress(np.array([a.read([_contact(1.0, ft=(0, 0, 0.4), slip=slip)] * 3)[:19] for _ in range(400)]), cfg)
    lam = stick_slip_level(slip, cfg)
    expected = np.sqrt((lam * pressure) ** 2 + (lam * shear) ** 2 + (cfg.vibration_counts_per_mps * 0.02) ** 2)
    np.testing.assert_allclose(sliding.std(axis=0)[[0, 1, 5, 15]], expected[[0, 1, 5, 15]], rtol=0.15)
    np.testing.assert_allclose(sliding.mean(axis=0)[0], pressure[0] + shear[0], rtol=0.1)
    held = np.array([a.read([_contact(1.0, ft=(0, 0, 0.4))] * 3)[0] for _ in range(200)])
    assert held.std() < 1.5 * cfg.noise_counts
