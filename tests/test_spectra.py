"""The periodic box's turbulence measures (sph.study.spectra) against known answers."""
import math

import numpy as np
import pytest

from sph.scenes.build import taylor_green_3d_velocity
from sph.study.spectra import (dissipation_rate, energy_spectrum, grid_velocity, spectral_slope,
                               windowed_dissipation_rate)

L = 2 * math.pi


def nodes(n):
    g = L * np.arange(n) / n
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    return np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)


def test_dissipation_rate_of_an_exponential_decay_on_uneven_rows():
    t = np.cumsum(np.r_[0.0, 0.05 + 0.03 * np.sin(np.arange(199))])   # uneven steps
    a, e0 = 0.3, 0.125
    eps = dissipation_rate(t, e0 * np.exp(-a * t))
    np.testing.assert_allclose(eps, a * e0 * np.exp(-a * t), rtol=2e-3)


def test_dissipation_rate_finds_a_dns_like_peak():
    """E(t) = E0 − ∫ε with ε a peak of 0.0127 at t = 9 (the shape of the Re = 1600 Taylor–
    Green curve): the rows, 0.05 s apart, give the peak back to 0.1 % and its time to 0.05."""
    fine = np.linspace(0.0, 20.0, 200001)
    eps = 0.002 + 0.0107 * np.exp(-((fine - 9.0) / 2.5) ** 2)
    energy = 0.125 - np.concatenate([[0.0], np.cumsum(0.5 * (eps[1:] + eps[:-1]) *
                                                      np.diff(fine))])
    rows = np.arange(0, len(fine), 500)
    got = dissipation_rate(fine[rows], energy[rows])
    i = int(np.argmax(got))
    assert got[i] == pytest.approx(0.0127, rel=1e-3)
    assert fine[rows][i] == pytest.approx(9.0, abs=0.05)


def test_dissipation_rate_refuses_bad_rows():
    with pytest.raises(ValueError, match="at least 3"):
        dissipation_rate([0.0, 1.0], [1.0, 0.5])
    with pytest.raises(ValueError, match="increase"):
        dissipation_rate([0.0, 1.0, 1.0], [1.0, 0.5, 0.2])


def test_windowed_dissipation_rate_keeps_the_rate_and_drops_the_jitter():
    """E = exp(−0.3 t)/8 on rows 0.05 s apart, plus a random jitter of 2·10⁻⁵ per row (as a
    run's energy has): the row rate's largest error is 2·10⁻³ (seed 2), larger than a laminar
    rate; the 1 s window's is 7.5·10⁻⁵, 28× smaller (10× to 40× over seeds 0–4). On the smooth
    curve the window gives the rate back to its (λw/2)²/6 = 0.4 % bias."""
    t = np.arange(0, 10.0001, 0.05)
    e = np.exp(-0.3 * t) / 8
    jitter = 2e-5 * np.random.default_rng(2).standard_normal(len(t))
    tc, eps = windowed_dissipation_rate(t, e, 1.0)
    assert tc[0] == pytest.approx(0.5) and tc[-1] == pytest.approx(9.5)
    exact = 0.3 * np.exp(-0.3 * tc) / 8
    assert np.abs(eps / exact - 1).max() < 0.005
    raw = np.abs(dissipation_rate(t, e + jitter) - 0.3 * e).max()
    _, noisy = windowed_dissipation_rate(t, e + jitter, 1.0)
    assert raw > 1e-3
    assert np.abs(noisy - eps).max() < raw / 10
    with pytest.raises(ValueError, match="window"):
        windowed_dissipation_rate(t, e, 0.0)


def test_taylor_green_spectrum_holds_its_energy_in_one_shell():
    """The 3-D Taylor–Green start has its modes at (±1, ±1, ±1), |k| = √3: on particles at
    the grid's nodes all of ½⟨|u|²⟩ = U²/8 is in the shell k = 2 (Parseval, to round-off)."""
    n = 16
    x = nodes(n)
    v = taylor_green_3d_velocity(x, 1.0, L)
    k, e = energy_spectrum(x, v, [0, 0, 0], L, n)
    dk = k[0]
    assert dk == pytest.approx(1.0)
    assert (e * dk).sum() == pytest.approx(0.125, rel=1e-12)
    assert e[1] * dk == pytest.approx(0.125, rel=1e-12)          # shell 2
    assert np.all(np.abs(np.delete(e, 1)) < 1e-14)
    # and it is divergence-free: k·û = 0 for every wave vector of the grid
    u = grid_velocity(x, v, [0, 0, 0], L, n)
    uk = np.fft.fftn(u, axes=(1, 2, 3))
    m = np.fft.fftfreq(n, 1.0 / n)
    mx, my, mz = np.meshgrid(m, m, m, indexing="ij")
    assert np.abs(mx * uk[0] + my * uk[1] + mz * uk[2]).max() < 1e-9 * np.abs(uk).max()


def test_single_mode_lands_in_its_shell_with_its_energy():
    n, m, a = 32, 5, 0.7
    x = nodes(n)
    v = np.zeros_like(x)
    v[:, 1] = a * np.sin(m * x[:, 0])                             # ½⟨u²⟩ = a²/4
    k, e = energy_spectrum(x, v + [0.3, 0.0, 0.0], [0, 0, 0], L, n)   # a mean flow is left out
    assert k[m - 1] == pytest.approx(m)
    assert e[m - 1] * k[0] == pytest.approx(a * a / 4, rel=1e-12)
    assert (e * k[0]).sum() == pytest.approx(a * a / 4, rel=1e-12)


def test_particles_off_the_nodes_keep_the_spectrum_near():
    """Particles of the scene's lattice (half a spacing off the nodes) and then jittered by
    up to 0.3 d: the interpolation smooths the field a little, the peak shell stays 2 and
    the energy within 5 %."""
    n = 32
    d = L / n
    rng = np.random.default_rng(7)
    x = nodes(n) + 0.5 * d + rng.uniform(-0.3 * d, 0.3 * d, size=(n ** 3, 3))
    v = taylor_green_3d_velocity(x, 1.0, L)
    k, e = energy_spectrum(x % L, v, [0, 0, 0], L, n)
    assert int(np.argmax(e)) == 1
    assert (e * k[0]).sum() == pytest.approx(0.125, rel=0.05)
    u = grid_velocity(x % L, v, [0, 0, 0], L, n)
    assert np.all(np.isfinite(u)) and np.abs(u.mean(axis=(1, 2, 3))).max() < 1e-3


def test_spectral_slope_of_a_power_law():
    k = np.arange(1, 40, dtype=float)
    assert spectral_slope(k, 3.0 * k ** (-5.0 / 3.0), 4, 30) == pytest.approx(-5 / 3, rel=1e-12)
    with pytest.raises(ValueError, match="at least 3"):
        spectral_slope(k, k ** -2.0, 4.5, 5.5)
