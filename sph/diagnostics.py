"""Per-particle energies and their serial sums (docs/methods.md §4)."""
import numpy as np

from .jit import njit, pnjit, prange
from .operators import difference_curl, serial_sum


@pnjit
def particle_energies(n, mass, x, v, curl, omega, has_omega, radius, gravity, ke, pe, ens, rot):
    """½m|v|², −m g·x, ½m|∇×v|², ½m r²|ω|² per particle."""
    for i in prange(n):
        ke[i] = 0.5 * mass * (v[i, 0] ** 2 + v[i, 1] ** 2 + v[i, 2] ** 2)
        pe[i] = -mass * (gravity[0] * x[i, 0] + gravity[1] * x[i, 1] + gravity[2] * x[i, 2])
        ens[i] = 0.5 * mass * (curl[i, 0] ** 2 + curl[i, 1] ** 2 + curl[i, 2] ** 2)
        if has_omega:
            rot[i] = 0.5 * mass * radius * radius * (omega[i, 0] ** 2 + omega[i, 1] ** 2
                                                     + omega[i, 2] ** 2)
        else:
            rot[i] = 0.0


@njit
def serial_max_speed(n, v):
    m = 0.0
    for i in range(n):
        s = v[i, 0] ** 2 + v[i, 1] ** 2 + v[i, 2] ** 2
        if s > m or s != s:
            m = s
    return np.sqrt(m)


def energies(st, omega):
    """Dict of the energy columns of energy.csv for the current state."""
    n = st.n
    ff, fb = st.ff, st.fb
    difference_curl(n, st.mass, st.rho, st.v, ff.start, ff.index, ff.grad, False, st.density0,
                    st.vol_b, st.v_b, fb.start, fb.index, fb.grad, st.curl)
    has = omega is not None
    om = omega if has else st.curl
    particle_energies(n, st.mass, st.x, st.v, st.curl, om, has, st.radius, st.gravity,
                      st.tmp[0], st.tmp[1], st.tmp[2], st.tmp[3])
    return {
        "kinetic_energy": serial_sum(st.tmp[0], n),
        "potential_energy": serial_sum(st.tmp[1], n),
        "enstrophy": serial_sum(st.tmp[2], n),
        "rotational_energy": serial_sum(st.tmp[3], n),
        "max_speed": float(serial_max_speed(n, st.v)),
        "mean_neighbors": serial_sum(st.n_neighbors.astype(np.float64), n) / max(n, 1),
    }
