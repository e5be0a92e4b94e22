"""Turbulence measures of a triple-periodic box (docs/methods.md §8): the kinetic energy's
dissipation rate from an energy curve, and the energy spectrum E(k) of the particle
velocities interpolated to a grid. They are the measures of a turbulent known answer such
as the 3-D Taylor–Green vortex, whose reference is a dissipation-rate curve and spectra."""
import numpy as np


def dissipation_rate(t, energy):
    """ε = −dE/dt at each row: second-order differences on the rows' own (uneven) times,
    one-sided at the two ends. E in any unit (per unit mass: m²/s², ε then m²/s³)."""
    t, e = np.asarray(t, dtype=float), np.asarray(energy, dtype=float)
    if t.ndim != 1 or t.shape != e.shape:
        raise ValueError("dissipation_rate: t and energy must be 1-D and of one length")
    if len(t) < 3:
        raise ValueError(f"dissipation_rate: needs at least 3 rows, got {len(t)}")
    if np.any(np.diff(t) <= 0):
        raise ValueError("dissipation_rate: the times must increase")
    return -np.gradient(e, t, edge_order=2)


def windowed_dissipation_rate(t, energy, window):
    """(t_c, ε): ε(t_c) = −[E(t_c + w/2) − E(t_c − w/2)]/w, E interpolated linearly between
    rows, at each row time t_c whose window [t_c − w/2, t_c + w/2] lies within the rows. A
    run's energy jitters from step to step; over a window of w/Δt rows that jitter's share
    of the rate shrinks by the same factor."""
    t, e = np.asarray(t, dtype=float), np.asarray(energy, dtype=float)
    dissipation_rate(t, e)                      # the same checks on the rows
    if not window > 0:
        raise ValueError(f"windowed_dissipation_rate: window must be > 0, got {window}")
    half = 0.5 * window
    inside = (t - half >= t[0] - 1e-12) & (t + half <= t[-1] + 1e-12)
    tc = t[inside]
    return tc, -(np.interp(tc + half, t, e) - np.interp(tc - half, t, e)) / window


def grid_velocity(x, v, lo, length, n):
    """(3, n, n, n) velocity on the periodic grid of n³ nodes at lo + length·i/n: each
    particle's velocity spread over its 8 nearest nodes with trilinear (cloud-in-cell)
    weights, each node's sum divided by the weight it received, so a node holds the
    weighted mean velocity around it (0 where no particle reaches it)."""
    x, v = np.asarray(x, dtype=float), np.asarray(v, dtype=float)
    if n < 2:
        raise ValueError(f"grid_velocity: n = {n}: needs at least 2 nodes per axis")
    if length <= 0:
        raise ValueError(f"grid_velocity: the box length {length} must be > 0")
    s = (x - np.asarray(lo, dtype=float)) / length * n
    base = np.floor(s).astype(np.int64)
    frac = s - base
    sums = np.zeros((3, n ** 3))
    weights = np.zeros(n ** 3)
    for corner in range(8):
        off = np.array([(corner >> a) & 1 for a in range(3)])
        w = np.prod(np.where(off == 1, frac, 1.0 - frac), axis=1)
        idx = (base + off) % n
        flat = (idx[:, 0] * n + idx[:, 1]) * n + idx[:, 2]
        weights += np.bincount(flat, weights=w, minlength=n ** 3)
        for c in range(3):
            sums[c] += np.bincount(flat, weights=w * v[:, c], minlength=n ** 3)
    mean = np.divide(sums, weights, out=np.zeros_like(sums), where=weights > 0)
    return mean.reshape(3, n, n, n)


def energy_spectrum(x, v, lo, length, n):
    """(k, E): the energy spectrum of the particles' velocity on an n³ grid of the periodic
    box [lo, lo + length)³. k (1/m) are the shells' centres 2π m/length, m = 1, 2, ..., the
    wave vectors rounded to the nearest shell; E(k) (m³/s²) is the spectral density, so that
    Σ_k E(k) Δk = ½⟨|u|²⟩ over the grid's nodes less the mean flow (Δk = 2π/length)."""
    u = grid_velocity(x, v, lo, length, n)
    uk = np.fft.fftn(u, axes=(1, 2, 3)) / n ** 3
    e = 0.5 * (np.abs(uk) ** 2).sum(axis=0)             # Parseval: Σ e = ½⟨|u|²⟩
    m = np.fft.fftfreq(n, 1.0 / n)
    mx, my, mz = np.meshgrid(m, m, m, indexing="ij")
    shell = np.rint(np.sqrt(mx ** 2 + my ** 2 + mz ** 2)).astype(np.int64)
    per_shell = np.bincount(shell.ravel(), weights=e.ravel())
    dk = 2 * np.pi / length
    k = dk * np.arange(1, len(per_shell))
    return k, per_shell[1:] / dk


def spectral_slope(k, energy, k_lo, k_hi):
    """The least-squares slope of log E against log k over k_lo ≤ k ≤ k_hi (−5/3 in
    Kolmogorov's inertial range); needs at least 3 shells with E > 0 there."""
    k, energy = np.asarray(k, dtype=float), np.asarray(energy, dtype=float)
    sel = (k >= k_lo) & (k <= k_hi) & (energy > 0)
    if sel.sum() < 3:
        raise ValueError(f"spectral_slope: {int(sel.sum())} shell(s) with E > 0 in "
                         f"[{k_lo:g}, {k_hi:g}] 1/m; needs at least 3")
    return float(np.polyfit(np.log(k[sel]), np.log(energy[sel]), 1)[0])
