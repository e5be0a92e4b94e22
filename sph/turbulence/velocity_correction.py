"""Velocity correction (VC; Wang, Liu, Ban, Xu, Zhou, Wang, SIGGRAPH Asia 2019 Briefs, eqs. 6–10).

Once per step, in the non-pressure stage (docs/methods.md §3):
  c_i  = ½ (1/ρ_i) Σ_j m_j v_ij × ∇W_ij                      (eq. 6, fluid neighbours only)
  ω_i ← ω_i − α (ω_i − c_i)                                    (eq. 7)
  δω_i = α (ω_i,old − c_i)  (reading restore: eq. 8's right-hand side), or
  δω_i = ω_i,new − ω_i,old = α (c_i − ω_i,old)  (reading increment: eq. 8's left-hand side)
  v_j += Σ_{i∈N(j)} g(|x_ji|) δω_i × x_ji                      (eqs. 9–10, as a gather)
with g = 1 for |x| ≤ r and r²/|x|² beyond (profile free_vortex), or g = 1 (profile literal).
No kernel or volume weight in eq. 10 (ambiguity C: as printed). The velocity change is made
to v directly (it does not depend on Δt); the density solve then removes its divergence.
"""
from ..fields import Field
from ..jit import pnjit, prange
from ..neighbors import pair_offset
from ..operators import difference_curl
from ..schema import Key
from .base import TurbulenceModel

PROFILES = ["free_vortex", "literal"]
READINGS = {"restore": 1.0, "increment": -1.0}     # sign of δω relative to α(ω_old − c)
INITIAL_OMEGA = ["zero", "vorticity"]


@pnjit
def relax_angular_velocity(n, relax_factor, sign, curl, omega, delta_omega):
    """ω_i ← ω_i − α(ω_i − ½(∇×v)_i) (eq. 7) and δω_i = sign·α(ω_i,old − ½(∇×v)_i) (eq. 8:
    sign +1 reads its right-hand side, −1 its left-hand side ω_new − ω_old); curl is the full
    difference curl."""
    for i in prange(n):
        for d in range(3):
            dw = relax_factor * (omega[i, d] - 0.5 * curl[i, d])
            delta_omega[i, d] = sign * dw
            omega[i, d] -= dw


@pnjit
def half_curl(n, curl, omega):
    """ω_i = ½(∇×v)_i: the field's own angular velocity."""
    for i in prange(n):
        for d in range(3):
            omega[i, d] = 0.5 * curl[i, d]


@pnjit
def gather_velocity_correction(n, x, delta_omega, radius, support, free_vortex, ff_start,
                               ff_index, periodic, period, dv, v):
    """dv_j = Σ_{i∈N(j)} g(|x_ji|) δω_i × x_ji (eqs. 9–10); v_j += dv_j. Each j writes only itself.

    Eq. 10 has no kernel weight, so a pair at |x| = h (W = 0) would still count; on a lattice
    rounding decides which of a ±2d pair the search lists. Pairs within 1e-9 h of h are skipped.
    """
    r2 = radius * radius
    cut = support * (1.0 - 1e-9)
    cut2 = cut * cut
    wrap = periodic[0] or periodic[1] or periodic[2]
    for j in prange(n):
        sx = 0.0
        sy = 0.0
        sz = 0.0
        for k in range(ff_start[j], ff_start[j + 1]):
            i = ff_index[k]
            dx, dy, dz = pair_offset(x, j, x, i, wrap, periodic, period)
            q2 = dx * dx + dy * dy + dz * dz
            if q2 >= cut2:
                continue
            g = 1.0
            if free_vortex:
                if q2 > r2:
                    g = r2 / q2                      # eq. 10, free vortex: |δv| = |δω| r²/|x|
            wx = delta_omega[i, 0]
            wy = delta_omega[i, 1]
            wz = delta_omega[i, 2]
            sx += g * (wy * dz - wz * dy)            # eq. 9: δω_i × x_ji
            sy += g * (wz * dx - wx * dz)
            sz += g * (wx * dy - wy * dx)
        dv[j, 0] = sx
        dv[j, 1] = sy
        dv[j, 2] = sz
        v[j, 0] += sx
        v[j, 1] += sy
        v[j, 2] += sz


class VelocityCorrection(TurbulenceModel):
    name = "velocity_correction"
    aliases = ("vc",)
    label = "VC"
    primary = "relax_factor"
    symbol = "α"
    color = "#d62728"
    PARAMS = {
        "relax_factor": Key("float", 0.4, "VC relax factor α of eq. 7 (0: SSPH; 1: ω = ½∇×v)",
                            lo=0.0, hi=1.0),
        "profile": Key("str", "free_vortex", "VC eq. 10 profile g(|x|): free_vortex (1 inside r, "
                       "r²/|x|² beyond) or literal (g = 1, as printed)", choices=PROFILES),
        "reading": Key("str", "restore", "VC eq. 8's sign: restore (δω = α(ω_old − c), its "
                       "right-hand side: hands back the spin the flow lost, damps changes of "
                       "vorticity) or increment (δω = ω_new − ω_old, its left-hand side: "
                       "amplifies them)", choices=list(READINGS)),
        "initial_omega": Key("str", "zero", "VC's ω at t = 0: zero (the paper's scenes start at "
                             "rest, where both agree) or vorticity (ω = ½∇×v of the initial "
                             "field, after the first neighbour search)", choices=INITIAL_OMEGA),
    }

    FIELDS = [
        Field("omega", 3, persistent=True),          # ω_i, 0 for an emitted particle
        Field("curl", 3),                            # (∇×v)^diff, eq. 6 (twice c_i)
        Field("delta_omega", 3),                     # δω_i, eq. 8
        Field("delta_v", 3),                         # Σ_i δv_{i→j}, eq. 10
    ]

    def __init__(self, params, capacity):
        super().__init__(params, capacity)
        p = self.params
        self.relax_factor = float(p["relax_factor"])
        self.profile = p["profile"]
        self.sign = READINGS[p["reading"]]
        self.initial_omega = p["initial_omega"]

    def curl_of(self, st):
        """(∇×v)^diff into self.curl (eq. 6, fluid neighbours only: VC's declared wall choice)."""
        ff, fb = st.ff, st.fb
        difference_curl(st.n, st.mass, st.rho, st.v, ff.start, ff.index, ff.grad, False,
                        st.density0, st.vol_b, st.v_b, fb.start, fb.index, fb.grad, self.curl)

    def start(self, st):
        if self.initial_omega == "vorticity":
            self.curl_of(st)
            half_curl(st.n, self.curl, self.omega)

    def apply(self, st):
        n = st.n
        ff = st.ff
        self.curl_of(st)                                                          # eq. 6
        relax_angular_velocity(n, self.relax_factor, self.sign, self.curl, self.omega,
                               self.delta_omega)
        gather_velocity_correction(n, st.x, self.delta_omega, st.radius, st.support,
                                   self.profile == "free_vortex", ff.start, ff.index,
                                   st.periodic, st.period, self.delta_v, st.v)


MODEL = VelocityCorrection
