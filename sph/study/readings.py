"""VC's two readings of eq. 8 on a periodic shear mode: the measured per-step response of
½∇×v against the linear prediction (docs/methods.md §3).

On the lattice of the ci Taylor–Green box (positions and densities frozen: the test is
linear), a body force adds ΔA to the amplitude of c = ½∇×v's mode cos(ky) every step, and VC
(eq. 7 for ω, eqs. 9–10 for v) runs after it. β is the mode's curl response to the gather of
eqs. 9–10, ½∇×(Σ g δω × x) = β δω, measured on the same lattice. While ω tracks c, c then
grows by ΔA/(1 + β) per step under the restore reading and by ΔA/(1 − β) under the increment
reading, whatever α; the lag u = ω − c of a mode q evolves as u ← (1 − α(1 ± β_q)) u, so the
readings are linearly stable for 0 < α(1 ± β_q) < 2 on every lattice mode q.

MP's explicit step (docs/methods.md §2) on the same lattice: with D the fluid difference curl
(eq. 6), v̇ = ν_t D ω and ω̇ = Θ⁻¹ ν_t (D v − 2ω) are advanced together by explicit Euler. On a
mode D e = μ e the rates are λ² + 2Θ⁻¹ν_t λ − Θ⁻¹ν_t² μ² = 0: one root grows (the exchange
that viscosity must beat), the other, λ₋ = −ν_t (Θ⁻¹ + √(Θ⁻² + Θ⁻¹ μ²)), is damped and bounds
the step: |1 + Δt λ₋| ≤ 1 for Δt ≤ 2/|λ₋| at the lattice's largest |μ| (ζ's smoothing, which
only damps, left out). The largest |μ| scales as 1/r.
"""
import math

import numpy as np


def _lattice():
    from ..scenes import load_scene
    from ..simulate import Simulation
    sim = Simulation(load_scene("taylor_green", [("scale", "ci")], method="velocity_correction"))
    return sim.st


def _tools(st):
    from ..operators import difference_curl
    from ..turbulence.velocity_correction import gather_velocity_correction
    n = st.n

    def curl(v):
        out = np.zeros_like(st.v)
        ff, fb = st.ff, st.fb
        difference_curl(n, st.mass, st.rho, v, ff.start, ff.index, ff.grad, False, st.density0,
                        st.vol_b, st.v_b, fb.start, fb.index, fb.grad, out)
        return out

    def gather(delta_omega, free_vortex, v):
        dv = np.zeros_like(st.v)
        gather_velocity_correction(n, st.x, delta_omega, st.radius, st.support, free_vortex,
                                   st.ff.start, st.ff.index, st.periodic, st.period, dv, v)
    return curl, gather


def _response(st, profile, delta_omega):
    """½∇×(Σ g δω × x): the curl response of eqs. 9–10 to the field delta_omega."""
    curl, gather = _tools(st)
    v = np.zeros_like(st.v)
    gather(delta_omega, profile == "free_vortex", v)
    return 0.5 * curl(v)


def _coefficient(field, wave, n):
    """field's component along wave: (field·wave)/(wave·wave) over the n fluid particles."""
    return float((field[:n] * wave[:n]).sum() / (wave[:n] * wave[:n]).sum())


def curl_response(st, profile, wavenumber):
    """β of the mode cos(ky) ẑ (k = 2π m/L_y, m = wavenumber) for an eq. 10 profile."""
    n = st.n
    dw = np.zeros_like(st.v)
    dw[:n, 2] = np.cos(2 * math.pi * wavenumber / st.period[1] * st.x[:n, 1])
    return _coefficient(_response(st, profile, dw), dw, n)


def mode_basis(st, m):
    """The real plane waves of the periodic lattice's wavevector k = 2π m/L (m: three integers):
    cos(k·x) and sin(k·x) times each axis, as (n, 3) fields; a wave that vanishes on every
    particle (sin at k = 0 or at the zone's edge) is left out."""
    n = st.n
    k = 2 * math.pi * np.asarray(m, dtype=float) / np.asarray(st.period, dtype=float)
    phase = st.x[:n] @ k
    out = []
    for wave in (np.cos(phase), np.sin(phase)):
        if float(wave @ wave) < 1e-9 * n:
            continue
        for axis in range(3):
            f = np.zeros_like(st.v)
            f[:n, axis] = wave
            out.append(f)
    return out


def response_matrix(st, profile, m):
    """(M, basis): the curl response ½∇×(Σ g δω × x) of eqs. 9–10 restricted to the plane waves
    of wavevector m (mode_basis). On a regular periodic lattice the response of such a wave
    holds only waves of the same k, so the eigenvalues of M are the β of every mode at k."""
    basis = mode_basis(st, m)
    M = np.zeros((len(basis), len(basis)))
    for col, b in enumerate(basis):
        r = _response(st, profile, b)
        for row, e in enumerate(basis):
            M[row, col] = _coefficient(r, e, st.n)
    return M, basis


def lattice_counts(st):
    """Spacings per period along each axis of the periodic lattice."""
    return [int(round(p / st.spacing)) for p in st.period]


def zone_wavevectors(st):
    """The wavevectors m of zone_scan, in its order: 0 ≤ m_a ≤ N_a/2 (a negative m gives the
    same waves), on a square cross-section only m_y ≤ m_x (the lattice's symmetry), m ≠ 0."""
    nx, ny, nz = lattice_counts(st)
    return [(mx, my, mz) for mx in range(nx // 2 + 1) for my in range(ny // 2 + 1)
            for mz in range(nz // 2 + 1)
            if not (nx == ny and my > mx) and (mx, my, mz) != (0, 0, 0)]


def zone_scan(st, profile):
    """β over the lattice's whole Brillouin zone (zone_wavevectors; m = 0, a uniform δω, has no
    curl to respond with). Returns {"beta_min", "m_min", "beta_max", "m_max"}: the extreme real
    parts of the eigenvalues of the response at each m, and the first m (in the scan's order)
    within 1e-9 of each.

    The response is translation-invariant on the regular periodic lattice, so three impulses
    give it all: with G_a(x_j − x_0) the response at particle j to δω = e_a at particle 0, a
    wave e_a e^(ik·x) answers with e^(ik·x_j) Σ_j G_a(x_j − x_0) e^(−ik·(x_j − x_0)). That 3 × 3
    matrix per k has the eigenvalues of response_matrix's 6 × 6 real one (with their
    conjugates), which tests/test_turbulence.py checks at the extreme modes."""
    n = st.n
    impulse = []
    for a in range(3):
        dw = np.zeros_like(st.v)
        dw[0, a] = 1.0
        impulse.append(_response(st, profile, dw)[:n])
    G = np.stack(impulse, axis=2)                   # G[j, b, a]: component b at j of e_a at 0
    rel = st.x[:n] - st.x[0]
    ms = zone_wavevectors(st)
    k = 2 * math.pi * np.asarray(ms, dtype=float) / np.asarray(st.period, dtype=float)
    lo, hi = np.empty(len(ms)), np.empty(len(ms))
    for i in range(len(ms)):
        phase = np.exp(-1j * (rel @ k[i]))
        beta = np.linalg.eigvals(np.einsum("j,jba->ba", phase, G)).real
        lo[i], hi[i] = beta.min(), beta.max()
    i_min = int(np.flatnonzero(lo <= lo.min() + 1e-9 * max(1.0, abs(lo.min())))[0])
    i_max = int(np.flatnonzero(hi >= hi.max() - 1e-9 * max(1.0, abs(hi.max())))[0])
    return {"beta_min": float(lo[i_min]), "m_min": ms[i_min],
            "beta_max": float(hi[i_max]), "m_max": ms[i_max]}


def eigenmode(st, profile, m, which):
    """(β, field): the mode of wavevector m with the smallest (which="min") or largest β, as a
    real (n, 3) field of unit norm."""
    M, basis = response_matrix(st, profile, m)
    values, vectors = np.linalg.eig(M)
    i = int(np.argmin(values.real) if which == "min" else np.argmax(values.real))
    field = sum(float(c) * b for c, b in zip(vectors[:, i].real, basis))
    return float(values[i].real), field / np.linalg.norm(field[:st.n])


def lag_growth(st, profile, reading, relax_factor, field, steps=6):
    """Step VC alone on the frozen lattice from ω = field, v = 0 (the lag u = ω − ½∇×v starts
    as field, a mode of response β) and return the mean growth factor per step of u's
    projection on field; the linear prediction is |1 − α(1 ± β)| (+ restore, − increment).
    The projection, not |u|: round-off seeds the other modes, and one that grows faster than
    a decaying mode would take over |u|."""
    from ..turbulence.velocity_correction import READINGS, relax_angular_velocity
    curl, gather = _tools(st)
    n = st.n
    v, delta = np.zeros_like(st.v), np.zeros_like(st.v)
    omega = field.copy()
    norms = []
    for _ in range(steps):
        relax_angular_velocity(n, relax_factor, READINGS[reading], curl(v), omega, delta)
        gather(delta, profile == "free_vortex", v)
        norms.append(abs(float(((omega - 0.5 * curl(v))[:n] * field[:n]).sum())))
    return (norms[-1] / norms[0]) ** (1.0 / (len(norms) - 1))


def linear_limits(beta_min, beta_max):
    """The linear α limits of the two readings from β's range over every mode: restore needs
    0 < α(1 + β) < 2, increment 0 < α(1 − β) < 2, on each mode (0: unstable at every α > 0)."""
    return {"restore": 2 / (1 + beta_max) if beta_min > -1 else 0.0,
            "increment": 2 / (1 - beta_min) if beta_max < 1 else 0.0}


def shear_response(st, profile, reading, relax_factor, steps=300, window=50, force=1e-3):
    """Measured growth of c's cos(ky) amplitude per step with VC, divided by the growth the
    force alone gives (the longest mode of the box)."""
    from ..turbulence.velocity_correction import READINGS, relax_angular_velocity
    curl, gather = _tools(st)
    n = st.n
    k = 2 * math.pi / st.period[1]
    mode = np.cos(k * st.x[:n, 1])
    push = force * np.sin(k * st.x[:n, 1])

    def amplitude(v):
        return float(0.5 * (curl(v)[:n, 2] * mode).sum() / (mode * mode).sum())

    v, omega, delta = (np.zeros_like(st.v) for _ in range(3))
    history = []
    for _ in range(steps):
        v[:n, 0] += push
        relax_angular_velocity(n, relax_factor, READINGS[reading], curl(v), omega, delta)
        gather(delta, profile == "free_vortex", v)
        history.append(amplitude(v))
    alone = np.zeros_like(st.v)
    alone[:n, 0] = push
    rate = (history[-1] - history[-1 - window]) / window
    return rate / amplitude(alone)


def readings_table(relax_factors=(0.2, 0.4), st=None):
    """Rows for the report: per profile, β of the longest shear mode, the measured and predicted
    response per reading and α, β's range over the lattice's whole Brillouin zone and the
    linear α limit it gives (0: unstable at any α; the measurement excites the longest mode
    only, so it may still be finite)."""
    st = st if st is not None else _lattice()
    rows = []
    for profile in ("free_vortex", "literal"):
        beta = curl_response(st, profile, 1)
        zone = zone_scan(st, profile)
        bmax, bmin = zone["beta_max"], zone["beta_min"]
        limits = linear_limits(bmin, bmax)
        for reading, sign in (("restore", 1.0), ("increment", -1.0)):
            predicted = 1 / (1 + sign * beta)
            for a in relax_factors:
                measured = shear_response(st, profile, reading, a)
                if not (math.isfinite(measured) and abs(measured) < 1e6):
                    measured = math.nan
                rows.append({"profile": profile, "reading": reading, "relax_factor": a,
                             "beta": beta, "measured": measured, "predicted": predicted,
                             "beta_max": bmax, "beta_min": bmin,
                             "mode_max": list(zone["m_max"]), "mode_min": list(zone["m_min"]),
                             "alpha_limit": limits[reading],
                             "spacing_per_period": float(st.period[1] / st.spacing)})
    return rows


def curl_spectral_radius(st, iterations=200, seed=0):
    """(μ_max, e): the largest |eigenvalue| of the fluid difference curl D on the lattice and
    an eigenvector of D for +μ_max, by power iteration on D∘D (D is symmetric on a regular
    lattice of equal masses)."""
    curl, _ = _tools(st)
    n = st.n
    w = np.zeros_like(st.v)
    w[:n] = np.random.default_rng(seed).standard_normal((n, 3))
    w /= np.linalg.norm(w[:n])
    mu2 = 0.0
    for _ in range(iterations):
        y = curl(curl(w))
        mu2 = float((y[:n] * w[:n]).sum())
        w = y / np.linalg.norm(y[:n])
    mu = math.sqrt(mu2)
    e = w + curl(w) / mu                       # the +μ part of w
    return mu, e / np.linalg.norm(e[:st.n])


def micropolar_step_limit(transfer_coefficient, inverse_inertia, curl_max):
    """Largest Δt (s) at which MP's explicit update of (v, ω) is linearly stable on a lattice
    whose difference curl has largest |eigenvalue| curl_max (1/m); inf for ν_t = 0."""
    rate = transfer_coefficient * (inverse_inertia + math.sqrt(inverse_inertia ** 2
                                                              + inverse_inertia * curl_max ** 2))
    return 2.0 / rate if rate > 0 else math.inf


def micropolar_reading(iterations=200, st=None):
    """MP's step-limit constant on the ci Taylor–Green lattice: μ_max r (the limit at another
    radius r follows from μ_max = that / r)."""
    st = st if st is not None else _lattice()
    mu, _ = curl_spectral_radius(st, iterations)
    return {"curl_max_r": mu * st.radius, "iterations": iterations,
            "spacing_per_period": float(st.period[1] / st.spacing)}
