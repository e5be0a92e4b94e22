"""Micropolar model (MP; Bender, Koschier, Kugelstadt, Weiler, TVCG 2018; docs/methods.md §2).

Each fluid particle carries an angular velocity ω. Once per step, in the non-pressure stage:
  a_i += ν_t (1/ρ_i) [Σ_F m_j (ω_i − ω_j) × ∇W_ij + Σ_B ρ0 V_b ω_i × ∇W_ib]       (= ν_t ∇×ω)
  ω̇_i  = Θ⁻¹ ν_t [(∇×v)_i − 2 ω_i] − (Θ⁻¹ ζ / Δt) Σ_F V_j (ω_i − ω_j) W_ij
  (∇×v)_i = (1/ρ_i) [Σ_F m_j v_ij × ∇W_ij + Σ_B ρ0 V_b (v_i − v_b) × ∇W_ib]       (eq. 6)
  ω_i += Δt ω̇_i, for all particles after every ω̇ is known (explicit Euler).
Boundary particles have ω_b = 0 (the 2019–2022 reference code). Δt is st.dt when the stage
runs, i.e. the previous step's Δt (CFL is evaluated after the non-pressure stage), exactly as
in the reference library, which reads its time-step size before updating it.
"""
from ..fields import Field
from ..jit import pnjit, prange
from ..neighbors import pair_gradient, pair_w
from ..operators import difference_curl
from ..solvers.forces import particle_volumes
from ..schema import Key
from .base import TurbulenceModel


@pnjit
def micropolar_rates(n, mass, rho, vol, omega, curl_v, transfer_coefficient, angular_viscosity,
                     inverse_inertia, dt, ff_start, ff_index, support, ff_grad, with_boundary,
                     density0, vol_b, fb_start, fb_index, fb_grad, a, omega_dot):
    """a_i += ν_t ∇×ω (back-coupling, ω_b = 0); omega_dot_i = ω̇_i (angular acceleration);
    vol_i = m/ρ_i."""
    c_zeta = inverse_inertia * angular_viscosity / dt
    ff_f, ff_xq, ff_xs, ff_periodic, ff_period, ff_wrap = ff_grad
    fb_f, fb_xq, fb_xs, fb_periodic, fb_period, fb_wrap = fb_grad
    for i in prange(n):
        wix = omega[i, 0]
        wiy = omega[i, 1]
        wiz = omega[i, 2]
        cx = 0.0
        cy = 0.0
        cz = 0.0
        lx = 0.0
        ly = 0.0
        lz = 0.0
        for k in range(ff_start[i], ff_start[i + 1]):
            j = ff_index[k]
            dx = wix - omega[j, 0]
            dy = wiy - omega[j, 1]
            dz = wiz - omega[j, 2]
            gx, gy, gz = pair_gradient(ff_f, ff_xq, ff_xs, i, j, k, ff_wrap,
                                       ff_periodic, ff_period)
            cx += mass * (dy * gz - dz * gy)         # Σ_F m_j (ω_i − ω_j) × ∇W_ij
            cy += mass * (dz * gx - dx * gz)
            cz += mass * (dx * gy - dy * gx)
            s = vol[j] * pair_w(ff_xq, ff_xs, i, j, support, ff_wrap, ff_periodic,
                                ff_period)           # V_j W_ij
            lx += s * dx                             # Σ_F V_j (ω_i − ω_j) W_ij
            ly += s * dy
            lz += s * dz
        if with_boundary:
            for k in range(fb_start[i], fb_start[i + 1]):
                b = fb_index[k]
                mb = density0 * vol_b[b]
                gx, gy, gz = pair_gradient(fb_f, fb_xq, fb_xs, i, b, k, fb_wrap,
                                           fb_periodic, fb_period)
                cx += mb * (wiy * gz - wiz * gy)     # Σ_B ρ0 V_b (ω_i − 0) × ∇W_ib
                cy += mb * (wiz * gx - wix * gz)
                cz += mb * (wix * gy - wiy * gx)
        inv = 1.0 / rho[i]
        a[i, 0] += transfer_coefficient * (cx * inv)   # a += ν_t ∇×ω
        a[i, 1] += transfer_coefficient * (cy * inv)
        a[i, 2] += transfer_coefficient * (cz * inv)
        # ω̇ = Θ⁻¹ ν_t (∇×v − 2ω) − (Θ⁻¹ ζ/Δt) Σ V_j (ω_i − ω_j) W_ij
        omega_dot[i, 0] = inverse_inertia * transfer_coefficient * (curl_v[i, 0] - 2.0 * wix) \
            - c_zeta * lx
        omega_dot[i, 1] = inverse_inertia * transfer_coefficient * (curl_v[i, 1] - 2.0 * wiy) \
            - c_zeta * ly
        omega_dot[i, 2] = inverse_inertia * transfer_coefficient * (curl_v[i, 2] - 2.0 * wiz) \
            - c_zeta * lz


@pnjit
def euler_angular_velocity(n, dt, omega_dot, omega):
    """ω_i += Δt ω̇_i (explicit Euler, after all ω̇ are computed)."""
    for i in prange(n):
        omega[i, 0] += dt * omega_dot[i, 0]
        omega[i, 1] += dt * omega_dot[i, 1]
        omega[i, 2] += dt * omega_dot[i, 2]


class Micropolar(TurbulenceModel):
    name = "micropolar"
    aliases = ("mp",)
    label = "MP"
    primary = "transfer_coefficient"
    symbol = "ν_t"
    color = "#1f77b4"
    PARAMS = {
        "transfer_coefficient": Key("float", 0.2, "MP transfer coefficient ν_t (0: SSPH)", "m²/s",
                                    lo=0.0),
        "angular_viscosity": Key("float", 0.1, "MP angular viscosity ζ", lo=0.0),
        "inverse_inertia": Key("float", 0.5, "MP inverse micro-inertia Θ⁻¹", lo=0.0,
                               lo_open=True),
        "boundary_terms": Key("bool", True, "MP's curl and ν_t∇×ω include the walls as no-slip "
                              "(v_b, ω_b = 0), as the 2019–2022 reference code; false: fluid "
                              "neighbours only (the reference since 2023)"),
    }

    FIELDS = [
        Field("omega", 3, persistent=True),        # ω_i, 0 for an emitted particle
        Field("curl", 3),                          # (∇×v)^diff with boundary terms (eq. 6)
        Field("omega_dot", 3),                     # ω̇
        Field("volume"),                           # V_i = m/ρ_i
    ]

    def __init__(self, params, capacity):
        super().__init__(params, capacity)
        p = self.params
        self.transfer_coefficient = float(p["transfer_coefficient"])
        self.angular_viscosity = float(p["angular_viscosity"])
        self.inverse_inertia = float(p["inverse_inertia"])
        self.with_boundary = bool(p["boundary_terms"])

    def rotational_inertia(self, st):
        """MP's own micro-inertia Θ = 1/Θ⁻¹: rotational_energy = Σ ½ m Θ |ω|²."""
        return 1.0 / self.inverse_inertia

    def apply(self, st):
        n = st.n
        ff, fb = st.ff, st.fb
        wb = self.with_boundary and len(st.xb) > 0
        difference_curl(n, st.mass, st.rho, st.v, ff.start, ff.index, ff.grad, wb, st.density0,
                        st.vol_b, st.v_b, fb.start, fb.index, fb.grad, self.curl)   # eq. 6
        particle_volumes(n, st.mass, st.rho, self.volume)
        micropolar_rates(n, st.mass, st.rho, self.volume, self.omega, self.curl,
                         self.transfer_coefficient, self.angular_viscosity, self.inverse_inertia,
                         st.dt, ff.start, ff.index, st.support, ff.grad, wb, st.density0,
                         st.vol_b, fb.start, fb.index, fb.grad, st.a, self.omega_dot)
        euler_angular_velocity(n, st.dt, self.omega_dot, self.omega)


MODEL = Micropolar
