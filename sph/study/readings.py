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


def curl_response(st, profile, wavenumber):
    """β of the mode cos(ky) ẑ (k = 2π m/L_y, m = wavenumber) for an eq. 10 profile."""
    curl, gather = _tools(st)
    n = st.n
    mode = np.cos(2 * math.pi * wavenumber / st.period[1] * st.x[:n, 1])
    dw = np.zeros_like(st.v)
    dw[:n, 2] = mode
    v = np.zeros_like(st.v)
    gather(dw, profile == "free_vortex", v)
    return float(0.5 * (curl(v)[:n, 2] * mode).sum() / (mode * mode).sum())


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


def readings_table(relax_factors=(0.2, 0.4), wavenumbers=(1, 2, 4, 8, 16), st=None):
    """Rows for the report: per profile, β of the longest mode, the measured and predicted
    response per reading and α, and the linear α limit over the listed modes (0: unstable at
    any α; the measurement excites the longest mode only, so it may still be finite)."""
    st = st if st is not None else _lattice()
    rows = []
    for profile in ("free_vortex", "literal"):
        betas = {m: curl_response(st, profile, m) for m in wavenumbers}
        beta = betas[wavenumbers[0]]
        bmax, bmin = max(betas.values()), min(betas.values())
        limits = {"restore": 2 / (1 + bmax),
                  "increment": (2 / (1 - bmin)) if bmax < 1 else 0.0}
        for reading, sign in (("restore", 1.0), ("increment", -1.0)):
            predicted = 1 / (1 + sign * beta)
            for a in relax_factors:
                measured = shear_response(st, profile, reading, a)
                if not (math.isfinite(measured) and abs(measured) < 1e6):
                    measured = math.nan
                rows.append({"profile": profile, "reading": reading, "relax_factor": a,
                             "beta": beta, "measured": measured, "predicted": predicted,
                             "beta_max": bmax, "alpha_limit": limits[reading],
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
