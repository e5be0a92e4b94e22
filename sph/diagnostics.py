"""Per-particle energies and their serial sums (docs/methods.md §4)."""
import numpy as np

from .jit import njit, pnjit, prange
from .operators import difference_curl, serial_sum


@pnjit
def particle_energies(n, mass, x, v, curl, omega, has_omega, inertia, gravity, ke, pe, ens, rot):
    """½m|v|², −m g·x, ½m|∇×v|², ½m I|ω|² per particle (I: the method's rotational inertia
    per unit mass, m²)."""
    for i in prange(n):
        ke[i] = 0.5 * mass * (v[i, 0] ** 2 + v[i, 1] ** 2 + v[i, 2] ** 2)
        pe[i] = -mass * (gravity[0] * x[i, 0] + gravity[1] * x[i, 1] + gravity[2] * x[i, 2])
        ens[i] = 0.5 * mass * (curl[i, 0] ** 2 + curl[i, 1] ** 2 + curl[i, 2] ** 2)
        if has_omega:
            rot[i] = 0.5 * mass * inertia * (omega[i, 0] ** 2 + omega[i, 1] ** 2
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


def energies(st, omega, inertia=0.0):
    """Dict of the energy columns of energy.csv for the current state (neighbour lists and
    densities of the current positions); omega: the method's ω or None, inertia its
    rotational inertia per unit mass (m²)."""
    n = st.n
    ff, fb = st.ff, st.fb
    difference_curl(n, st.mass, st.rho, st.v, ff.start, ff.index, ff.grad, False, st.density0,
                    st.vol_b, st.v_b, fb.start, fb.index, fb.grad, st.curl)
    has = omega is not None
    om = omega if has else st.curl
    particle_energies(n, st.mass, st.x, st.v, st.curl, om, has, inertia, st.gravity,
                      st.tmp[0], st.tmp[1], st.tmp[2], st.tmp[3])
    return {
        "kinetic_energy": serial_sum(st.tmp[0], n),
        "potential_energy": serial_sum(st.tmp[1], n),
        "enstrophy": serial_sum(st.tmp[2], n),
        "rotational_energy": serial_sum(st.tmp[3], n),
        "max_speed": float(serial_max_speed(n, st.v)),
        "mean_neighbors": serial_sum(st.n_neighbors.astype(np.float64), n) / max(n, 1),
    }


@pnjit
def add_pressure(n, density0, warm_density, dt, pressure_sum, pressure_steps):
    """Add this step's density-solve pressure p = ρ0 κ (κ·Δt² stored) to each particle's sum."""
    for i in prange(n):
        pressure_sum[i] += density0 * warm_density[i] / dt ** 2
        pressure_steps[i] += 1.0


def mean_pressure(st):
    """Per particle, the mean density-solve pressure over the steps summed since the sums were
    last cleared (Pa); where none was summed, the last solve's. At rest the pressure of a
    single step swings by ±50 % around hydrostatic, its mean over many steps does not
    (docs/methods.md §4)."""
    n = st.n
    steps = st.pressure_steps[:n]
    return np.where(steps > 0, st.pressure_sum[:n] / np.maximum(steps, 1.0),
                    density_solve_pressure(st))


def density_solve_pressure(st):
    """Pressure of the last density solve per fluid particle (Pa): its acceleration
    −Σ_F V (κ_i + κ_j) ∇W_ij is SPH's −Σ_F m (p_i/ρ_i² + p_j/ρ_j²) ∇W_ij with p = ρ0 κ
    (ρ ≈ ρ0), and the solve stores κ·Δt² (docs/methods.md, appendix)."""
    return st.density0 * st.warm_density[:st.n] / st.dt ** 2


def hydrostatic_fit(x, p, box_min, box_max, radius, support, up=1):
    """Linear fit p = p_floor + slope·h over a resting column in the box [box_min, box_max]:
    h the height above the floor, the bulk more than two supports from the side walls and
    between 15 % and 70 % of the depth H (highest bulk particle + r). Returns (p_floor,
    slope, H); hydrostatics gives p_floor = ρ0|g|H and slope = −ρ0|g|."""
    side = [a for a in range(3) if a != up]
    lo, hi = np.asarray(box_min)[side], np.asarray(box_max)[side]
    core = np.all((x[:, side] > lo + 2 * support) & (x[:, side] < hi - 2 * support), axis=1)
    h = x[:, up] - box_min[up]
    depth = h[core].max() + radius
    bulk = core & (h > 0.15 * depth) & (h < 0.7 * depth)
    slope, p_floor = np.polyfit(h[bulk], p[bulk], 1)
    return float(p_floor), float(slope), float(depth)


def collapse_start(sim, box_min, box_max, end_time, early=0.005):
    """Step a column released in the tank [box_min, box_max] (open at the top) to end_time.
    Returns the largest rise of E_kin + E_pot over its start (a fraction of it), E_kin/E_pot
    at the first step at or after `early` s, and the most fluid particles outside the tank's
    floor and side walls at once."""
    st = sim.st
    lo, hi = np.asarray(box_min, float), np.asarray(box_max, float)
    e = energies(st, None)
    e0 = e["kinetic_energy"] + e["potential_energy"]
    rise, outside, start = -1.0, 0, None
    while st.time < end_time - 1e-12:
        sim.step()
        e = energies(st, None)
        rise = max(rise, (e["kinetic_energy"] + e["potential_energy"] - e0) / e0)
        if start is None and st.time >= early:
            start = e["kinetic_energy"] / e["potential_energy"]
        x = st.x[:st.n]
        outside = max(outside, int((np.any(x < lo, axis=1)
                                    | np.any(x[:, [0, 2]] > hi[[0, 2]], axis=1)).sum()))
    return {"energy_rise": rise, "start_ratio": start, "outside": outside}


def energy_budget(sim, steps):
    """Step sim `steps` times, phase by phase, and account for the change of the fluid's
    kinetic energy (J) per stage: the divergence-free solve; the turbulence method's direct
    change of v (VC); the prediction v* = v + Δt a, split into the work W = Σ m v·a Δt of
    gravity, of the method's force (MP) and of viscosity plus its quadratic rest Σ ½m|Δt a|²;
    and the density solve. For runs without emission or outflow. Returns the sums, the
    initial and final energies, and `unaccounted` = total change − the sum of the parts."""
    st = sim.st
    parts = ("divergence_solve", "turbulence_direct", "work_gravity", "work_turbulence",
             "work_viscosity", "prediction_rest", "density_solve")
    out = dict.fromkeys(parts, 0.0)

    def kinetic():
        return serial_sum(0.5 * st.mass * (st.v[:st.n] ** 2).sum(axis=1), st.n)

    def work(a):
        return serial_sum(st.mass * st.dt * (st.v[:st.n] * a).sum(axis=1), st.n)

    measured = {"divergence_solve": "divergence_solve", "turbulence": "turbulence_direct",
                "density_solve": "density_solve", "predict_velocity": "prediction_rest"}
    e0 = kinetic()
    for _ in range(steps):
        accel = {}
        for name, phase in sim.phase_list:
            before = kinetic() if name in measured else None
            a_before = st.a[:st.n].copy() if name in ("turbulence", "viscosity") else None
            if name == "predict_velocity":
                w = (work(np.broadcast_to(st.gravity, (st.n, 3))), work(accel["turbulence"]),
                     work(accel["viscosity"]))
                out["work_gravity"] += w[0]
                out["work_turbulence"] += w[1]
                out["work_viscosity"] += w[2]
                before += sum(w)             # the rest is what the works do not explain
            phase()
            if a_before is not None:
                accel[name] = st.a[:st.n] - a_before
            if before is not None:
                out[measured[name]] += kinetic() - before
        sim.step_count += 1
    out["initial"] = e0
    out["final"] = kinetic()
    out["total"] = out["final"] - e0
    out["unaccounted"] = out["total"] - sum(out[k] for k in parts)
    return out
