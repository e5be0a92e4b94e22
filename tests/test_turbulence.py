"""Turbulence models: micropolar (MP, docs/methods.md §2) and velocity correction (VC, §3).

Physics assertions on small particle sets: the difference curl of a rigid rotation, the MP/VC
relaxation identity, the gather form of eqs. 9–10 against a naive scatter, SSPH recovered bit
for bit at α = 0 and ν_t = 0, thread-count independence, and the rotating cylinder's energy.
"""
import math

import numba
import numpy as np
import pytest

from sph import turbulence
from sph.outputs import ENERGY_COLUMNS
from sph.jit import set_threads
from sph.operators import difference_curl
from sph.runner import run_to_dir
from sph.scenes import load_scene
from sph.runner import run
from sph.simulate import Simulation
from sph.turbulence.micropolar import Micropolar
from sph.turbulence.velocity_correction import VelocityCorrection, gather_velocity_correction

OMEGA = np.array([0.3, 2.0, -0.7])      # a rigid rotation in a general direction, rad/s


@pytest.fixture(autouse=True)
def one_thread():
    """Small particle sets run fastest (and least disturbed on a shared machine) on 1 thread."""
    set_threads(1)
    yield
    set_threads(numba.config.NUMBA_NUM_THREADS)


# --- naive references (O(N²), NumPy) ---------------------------------------------------------
def naive_half_curl(x, v, mass, rho, h):
    """½ (1/ρ_i) Σ_j m_j v_ij × ∇W_ij with the cubic spline, all pairs (eq. 6)."""
    k = 48.0 / (math.pi * h ** 3)
    out = np.zeros_like(x)
    for i in range(len(x)):
        d = x[i] - x
        r = np.linalg.norm(d, axis=1)
        q = r / h
        sel = (r > 1e-9) & (q < 1.0)
        q, dd, rr = q[sel], d[sel], r[sel]
        f = np.where(q <= 0.5, k * q * (3 * q - 2), -k * (1 - q) ** 2) / (rr * h)
        grad = f[:, None] * dd
        out[i] = 0.5 * mass / rho[i] * np.cross(v[i] - v[sel], grad).sum(axis=0)
    return out


def naive_scatter(x, delta_omega, r, h, free_vortex, period=None):
    """Eqs. 9–10 as printed: every fluid neighbour j of i receives g(|x_ji|) δω_i × x_ji."""
    dv = np.zeros_like(x)
    for i in range(len(x)):
        xji = x - x[i]
        if period is not None:
            xji -= period * np.rint(xji / period)          # minimum image
        d = np.linalg.norm(xji, axis=1)
        sel = (d < h * (1 - 1e-9)) & (np.arange(len(x)) != i)   # |x| < h, as the gather
        g = np.ones(sel.sum())
        if free_vortex:
            g = np.where(d[sel] <= r, 1.0, r * r / d[sel] ** 2)
        dv[sel] += g[:, None] * np.cross(delta_omega[i], xji[sel])
    return dv


# --- small particle sets ---------------------------------------------------------------------
def block(r=0.02, L=0.6, velocity="rigid_rotation", periodic=False, turbulence=None):
    """A free cube of fluid (no walls, no gravity), lattice centred in [0, L]³."""
    c = 0.5 * L
    scene = {
        "periodic": {"axes": [periodic] * 3, "min": [0.0] * 3, "max": [L] * 3},
        "name": "block", "particle_radius": r, "gravity": [0.0, 0.0, 0.0], "end_time": 0.1,
        "fluid_blocks": [{"type": "box", "min": [0.0] * 3, "max": [L] * 3,
                          "placement": "centered"}],
        "initial_velocity": {"type": velocity, "angular_velocity": OMEGA.tolist(),
                             "center": [c, c, c]},
    }
    if turbulence:
        scene["turbulence"] = turbulence
    return Simulation(load_scene(scene))


def interior(st, L=0.6):
    """Particles at least one support h from every face of the cube."""
    x = st.x[:st.n]
    return np.all((x > st.support) & (x < L - st.support), axis=1)


def cylinder(r, overrides=(), method="none"):
    """The rotating_cylinder scene at radius r; checks that its fill starts near ρ0."""
    scene = load_scene("rotating_cylinder", [("particle_radius", r), *overrides], method=method)
    sim = Simulation(scene)
    st = sim.st
    assert st.rho[:st.n].max() < 1.05 * st.density0, \
        "the cylinder's lattice overlaps its walls (needs the wall-fitted cylinder fill)"
    return scene, sim


# --- registry and validation -----------------------------------------------------------------
def test_registry_names_and_aliases():
    assert list(turbulence.REGISTRY)[:3] == ["none", "micropolar", "velocity_correction"]
    assert turbulence.canonical("mp") == "micropolar"
    assert turbulence.canonical("vc") == "velocity_correction"
    scene = load_scene("dam_break", [("scale", "ci"), ("turbulence.relax_factor", 0.6),
                                     ("turbulence.profile", "literal")], method="vc")
    model = turbulence.create(scene["turbulence"], 10)
    assert isinstance(model, VelocityCorrection)
    assert model.relax_factor == 0.6 and model.profile == "literal"
    assert model.omega.shape == (10, 3)
    assert [f.name for f in model.FIELDS if f.persistent] == ["omega"]


@pytest.mark.parametrize("key,value,allowed", [
    ("turbulence.relax_factor", "1.2", "[0.0, 1.0]"),
    ("turbulence.relax_factor", "-0.1", "[0.0, 1.0]"),
    ("turbulence.transfer_coefficient", "-0.1", "[0.0, inf]"),
    ("turbulence.angular_viscosity", "-1", "[0.0, inf]"),
    ("turbulence.inverse_inertia", "0", "(0.0, inf]"),
    ("turbulence.profile", "vortex", "free_vortex, literal"),
])
def test_bad_parameters_exit_2_and_write_nothing(cli, tmp_path, key, value, allowed):
    out = tmp_path / "run"
    method = "vc" if key in ("turbulence.relax_factor", "turbulence.profile") else "mp"
    p = cli(["run", "dam_break", "--method", method, "--set", f"{key}={value}", "--out", str(out)])
    assert p.returncode == 2
    assert key in p.stderr and allowed in p.stderr
    assert not out.exists()


# --- operators -------------------------------------------------------------------------------
def test_half_difference_curl_of_rigid_rotation_is_omega():
    """Eq. 6 on v = Ω × x: ½(∇×v)^diff = Ω within 5 % for interior particles (docs/methods.md
    §2's check)."""
    sim = block()
    st = sim.st
    n = st.n
    v0 = st.v[:n].copy()
    curl = np.zeros((n, 3))
    difference_curl(n, st.mass, st.rho, st.v, st.ff.start, st.ff.index, st.ff.grad, False,
                    st.density0, st.vol_b, st.v_b, st.fb.start, st.fb.index, st.fb.grad, curl)
    inner = interior(st)
    assert inner.sum() > 1000
    err = np.linalg.norm(0.5 * curl[inner] - OMEGA, axis=1) / np.linalg.norm(OMEGA)
    assert err.max() < 0.05
    # +∇×v, not −∇×v: the sign the MP and VC relaxations rely on
    assert np.all(curl[inner] @ OMEGA > 0)
    # VC at α = 1 stores exactly that spin: ω = ½∇×v (eq. 7)
    vc = VelocityCorrection({"relax_factor": 1.0, "profile": "free_vortex"}, st.capacity)
    vc.apply(st)
    np.testing.assert_allclose(vc.omega[:n], 0.5 * curl, rtol=0, atol=1e-13)
    # and the kernel agrees with an all-pairs reference on a subset
    idx = np.flatnonzero(inner)[:50]
    ref = naive_half_curl(st.x[:n], v0, st.mass, st.rho[:n], st.support)
    np.testing.assert_allclose(0.5 * curl[idx], ref[idx], rtol=1e-10, atol=1e-12)


def test_mp_omega_update_equals_vc_relaxation():
    """MP with ζ = 0: ω ← ω − 2Θ⁻¹ν_tΔt(ω − ½∇×v), i.e. VC's eq. 7 with α = 2Θ⁻¹ν_tΔt."""
    sim = block(velocity="taylor_green")
    st = sim.st
    n = st.n
    rng = np.random.default_rng(3)
    omega0 = rng.normal(size=(n, 3))
    nu_t, inv_inertia, dt = 0.6, 0.5, 0.25
    alpha = 2 * inv_inertia * nu_t * dt
    st.dt = dt
    mp = Micropolar({"transfer_coefficient": nu_t, "angular_viscosity": 0.0,
                     "inverse_inertia": inv_inertia}, st.capacity)
    vc = VelocityCorrection({"relax_factor": alpha, "profile": "free_vortex"}, st.capacity)
    mp.omega[:n] = omega0
    vc.omega[:n] = omega0
    a0 = st.a.copy()
    mp.apply(st)                      # the back-coupling writes only st.a: undo it
    assert not np.array_equal(st.a, a0)
    st.a[:] = a0
    vc.apply(st)
    change = vc.omega[:n] - omega0
    assert np.abs(change).max() > 0.1
    np.testing.assert_allclose(mp.omega[:n] - omega0, change, rtol=1e-9, atol=1e-12)
    # with ζ > 0 the update differs (the angular viscosity smooths ω)
    mp2 = Micropolar({"transfer_coefficient": nu_t, "angular_viscosity": 0.1,
                      "inverse_inertia": inv_inertia}, st.capacity)
    mp2.omega[:n] = omega0
    mp2.apply(st)
    assert np.abs(mp2.omega[:n] - mp.omega[:n]).max() > 1e-3


def test_mp_back_coupling_is_nu_t_curl_omega():
    """a_i += ν_t (1/ρ_i) Σ_j m_j (ω_i − ω_j) × ∇W_ij (= ν_t ∇×ω): zero for a uniform ω
    among fluid particles, ν_t·2Ω for ω = Ω × x inside the fluid."""
    sim = block()
    st = sim.st
    n = st.n
    mp = Micropolar({"transfer_coefficient": 0.4, "angular_viscosity": 0.1,
                     "inverse_inertia": 0.5}, st.capacity)
    mp.omega[:n] = OMEGA
    st.a[:] = 0.0
    mp.apply(st)
    assert np.all(st.a[:n] == 0.0)
    mp.omega[:n] = np.cross(OMEGA, st.x[:n])           # ∇×(Ω × x) = 2Ω
    st.a[:] = 0.0
    mp.apply(st)
    inner = interior(st)
    err = np.linalg.norm(st.a[:n][inner] / 0.4 - 2 * OMEGA, axis=1) / np.linalg.norm(2 * OMEGA)
    assert err.max() < 0.05


def test_mp_wall_term_drives_a_rigid_rotation():
    """With ω_b = 0 (docs/methods.md §2) a uniform ω = Ω beside the cylinder's side wall gives
    ν_t ω_i × Σ_B ρ0 V_b ∇W_ib along the flow: the wall does work on the fluid."""
    _, sim = cylinder(0.04, method="mp")
    st = sim.st
    n = st.n
    omega = np.array([0.0, 2.0, 0.0])                  # the scene's Ω
    sim.model.omega[:n] = omega
    st.a[:] = 0.0
    sim.model.apply(st)
    power = np.einsum("ij,ij->i", st.a[:n], st.v[:n])
    near_side = np.hypot(st.x[:n, 0], st.x[:n, 2]) > 0.5 - st.support
    assert near_side.sum() > 20 and np.all(power[near_side] > 0.0)
    # the caps (ω ∥ their normal) give only the small tangential part of a ring sampling
    assert power.min() > -0.01 * power.max()


@pytest.mark.parametrize("profile,periodic", [("free_vortex", False), ("literal", False),
                                              ("free_vortex", True)])
def test_vc_gather_equals_naive_scatter(profile, periodic):
    """v_j += Σ_{i∈N(j)} g δω_i × x_ji (gather) equals eqs. 9–10's 'i gives to every j'."""
    L = 0.64 if periodic else 0.48
    sim = block(r=0.04, L=L, periodic=periodic)
    st = sim.st
    n = st.n
    rng = np.random.default_rng(7)
    st.x[:n] += rng.uniform(-0.3, 0.3, size=(n, 3)) * st.radius     # break the lattice symmetry
    sim.neighbor_search()
    delta_omega = rng.normal(size=(n, 3))
    dv = np.zeros((n, 3))
    v = np.zeros((n, 3))
    gather_velocity_correction(n, st.x, delta_omega, st.radius, st.support,
                               profile == "free_vortex", st.ff.start, st.ff.index, st.periodic,
                               st.period, dv, v)
    ref = naive_scatter(st.x[:n], delta_omega, st.radius, st.support, profile == "free_vortex",
                        L if periodic else None)
    np.testing.assert_allclose(dv, ref, rtol=1e-12, atol=1e-13)
    np.testing.assert_array_equal(v, dv)


@pytest.mark.parametrize("r,L", [(0.02, 0.6), (1.0 / 64, 0.5)])
def test_uniform_delta_omega_corrects_only_the_surface(r, L):
    """docs/methods.md §3: a uniform δω cancels inside a symmetric neighbourhood; VC acts at
    surfaces.

    Eq. 10 has no kernel weight, so a neighbour at exactly |x| = h = 2d (W = 0) would get
    g = 1/16; at r = 0.02 m rounding lists only one of some ±2d pairs, which the gather's
    cut at h(1 − 1e-9) must neutralise; at r = 1/64 m every difference is exact.
    """
    sim = block(r=r, L=L)
    st = sim.st
    n = st.n
    delta_omega = np.repeat(OMEGA[None, :], n, axis=0)
    inner = interior(st, L)
    assert inner.sum() > 1000
    for free_vortex in (True, False):
        dv = np.zeros((n, 3))
        gather_velocity_correction(n, st.x, delta_omega, st.radius, st.support, free_vortex,
                                   st.ff.start, st.ff.index, st.periodic, st.period, dv,
                                   np.zeros((n, 3)))
        surface = np.linalg.norm(dv[~inner], axis=1).max()
        assert np.linalg.norm(dv[inner], axis=1).max() < 1e-12 * surface
        assert surface > 0.1 * np.linalg.norm(OMEGA) * st.radius


def test_engine_sorts_and_emits_the_methods_angular_velocity():
    """ω is a persistent field of VC and MP (FIELDS): the engine's sort moves it with the
    particles and an emitted layer starts at ω = 0."""
    from sph.boundary.openings import emit
    from sph.simulate import Simulation
    for method in ("micropolar", "velocity_correction"):
        sim = Simulation(load_scene("hemisphere_tunnel", [("scale", "ci")], method=method))
        st, n = sim.st, sim.st.n
        sim.model.omega[:n] = np.arange(3.0 * n).reshape(n, 3)
        x = st.x[:n].copy()
        order = np.arange(n)[::-1].copy()
        sim.permute_fluid(order, n)
        assert np.array_equal(sim.model.omega[:n, 0], 3.0 * order)
        assert np.array_equal(st.x[:n], x[order])
        st.time += 5 * sim.emitter.period                # five layers due
        emit(sim)
        assert st.n > n
        assert np.all(sim.model.omega[n:st.n] == 0.0) and sim.model.omega[n - 1, 0] == 0.0
        assert sim.model.omega[0, 0] == 3.0 * (n - 1)


# --- whole runs ------------------------------------------------------------------------------
DAM = [("scale", "ci"), ("end_time", 0.1)]


def energy_bytes(tmp_path, name, method, overrides, threads):
    scene = load_scene("dam_break", DAM + overrides, method=method)
    out = tmp_path / name
    run_to_dir(scene, out, threads=threads)
    return (out / "energy.csv").read_bytes()


def test_zero_parameters_reproduce_ssph_bitwise(tmp_path):
    """Paper claim 1: α = 0 and ν_t = 0 give energy.csv byte-identical to --method none."""
    none = energy_bytes(tmp_path, "none", "none", [], 1)
    vc0 = energy_bytes(tmp_path, "vc0", "vc", [("turbulence.relax_factor", 0.0)], 1)
    lit0 = energy_bytes(tmp_path, "lit0", "vc", [("turbulence.relax_factor", 0.0),
                                                 ("turbulence.profile", "literal")], 1)
    mp0 = energy_bytes(tmp_path, "mp0", "mp", [("turbulence.transfer_coefficient", 0.0)], 1)
    assert vc0 == none and lit0 == none and mp0 == none
    vc = energy_bytes(tmp_path, "vc", "vc", [], 1)         # and a non-zero α does change it
    assert vc != none


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 Numba threads")
@pytest.mark.parametrize("method", ["vc", "mp"])
def test_one_and_two_threads_bitwise(tmp_path, method):
    one = energy_bytes(tmp_path, "t1", method, [], 1)
    two = energy_bytes(tmp_path, "t2", method, [], 2)
    assert one == two
    rot = [float(line.split(b",")[ENERGY_COLUMNS.index("rotational_energy")])
           for line in one.splitlines()[1:]]
    assert max(rot) > 0.0                                   # the model's ω was exercised


CYLINDER_CASES = [
    ("none", []),
    ("vc", [("turbulence.relax_factor", 0.4)]),
    ("vc", [("turbulence.relax_factor", 1.0)]),
    ("vc", [("turbulence.relax_factor", 0.2), ("turbulence.profile", "literal")]),
    pytest.param("vc", [("turbulence.relax_factor", 0.4), ("turbulence.reading", "increment")],
                 marks=pytest.mark.xfail(strict=True, reason="the increment reading of eq. 8 "
                 "reinforces every change of vorticity (docs/methods.md §3), so it does work on "
                 "the rotation: measured max E/E0 = 1.25 over 2 s at α = 0.4")),
    pytest.param("mp", [("turbulence.transfer_coefficient", 0.2)], marks=pytest.mark.xfail(
        strict=True, reason="MP (docs/methods.md §2) has no ν_t∇²v term, so it injects energy: in "
        "the "
        "continuum dE/dt = ν_t∫(½|∇×v|² − 2|ω − ½∇×v|²) plus a wall term (ω_b = 0) that is "
        "positive for a rigid rotation; measured E(2 s)/E0 ≈ 1.5 at ν_t = 0.2")),
]


@pytest.mark.parametrize("method,overrides", CYLINDER_CASES)
def test_rotating_cylinder_energy_never_exceeds_its_start(method, overrides):
    """Frictionless closed cylinder, no gravity: nothing does work on the fluid, so E_kin may
    only fall (1 % slack for the pressure solve); and every value stays finite."""
    scene, _ = cylinder(0.04, overrides, method)
    rows, _, summary, sim = run(scene)
    assert summary["status"] == "completed", summary["reason"]
    assert math.isclose(rows[-1]["time"], scene["end_time"], rel_tol=1e-6)
    for col in ("kinetic_energy", "rotational_energy", "enstrophy", "max_speed"):
        assert all(math.isfinite(r[col]) for r in rows), col
    assert np.all(np.isfinite(sim.st.v[:sim.st.n]))
    if sim.model.omega is not None:
        assert np.all(np.isfinite(sim.model.omega[:sim.st.n]))
    e0 = rows[0]["kinetic_energy"]
    assert max(r["kinetic_energy"] for r in rows) <= 1.01 * e0


def test_vc_keeps_more_rotation_than_ssph_only_from_its_own_start():
    """The other side of the bound above: the cylinder's rigid rotation over 2 s at r = 0.04 m.
    VC (restore, α = 0.4) started from ω = ½∇×v keeps more of the energy than SSPH, which is
    what it is for; started from ω = 0 (the default, right for flows that start at rest) it
    keeps less, since ω first charges up while the correction works against the rotation
    (docs/methods.md §3). Measured E(2 s)/E0: SSPH 0.717, from ½∇×v 0.768, from 0 0.642."""
    kept = {}
    for name, method, overrides in (("none", "none", []),
                                    ("zero", "vc", [("turbulence.relax_factor", 0.4)]),
                                    ("vorticity", "vc", [("turbulence.relax_factor", 0.4),
                                                         ("turbulence.initial_omega",
                                                          "vorticity")])):
        scene, _ = cylinder(0.04, overrides, method)
        rows, _, summary, _ = run(scene)
        assert summary["status"] == "completed", summary["reason"]
        kept[name] = rows[-1]["kinetic_energy"] / rows[0]["kinetic_energy"]
    assert kept["vorticity"] > 1.03 * kept["none"] and kept["zero"] < 0.97 * kept["none"], kept


# --- each method's coupling: its sign and what it conserves ---------------------------------
@pytest.mark.parametrize("profile", ["free_vortex", "literal"])
def test_vc_gives_the_spin_back_in_its_own_sense(profile):
    """A block at rest whose particles carry ω = Ω: VC takes δω = α(Ω − 0) from ω (eq. 7-8) and
    hands it to the velocity field (eqs. 9–10); the angular momentum it creates about the
    block's centre points along Ω, and ω shrinks to (1 − α)Ω."""
    sim = block(velocity="none")
    st = sim.st
    n = st.n
    st.v[:n] = 0.0
    alpha = 0.4
    vc = VelocityCorrection({"relax_factor": alpha, "profile": profile}, st.capacity)
    vc.omega[:n] = OMEGA
    vc.apply(st)
    np.testing.assert_allclose(vc.omega[:n], np.broadcast_to((1 - alpha) * OMEGA, (n, 3)), rtol=1e-12)
    r = st.x[:n] - st.x[:n].mean(axis=0)
    L = st.mass * np.cross(r, st.v[:n]).sum(axis=0)
    assert L @ OMEGA > 0
    assert L @ OMEGA / (np.linalg.norm(L) * np.linalg.norm(OMEGA)) > 0.99


def test_mp_angular_viscosity_conserves_and_dissipates_spin():
    """MP's ζ term alone (ν_t = 0): Σ V_i ω̇_i = 0 (an exchange between neighbours, symmetric in
    i and j), and Σ V_i |ω_i|² strictly falls after the Euler update (it smooths ω)."""
    sim = block(velocity="taylor_green")
    st = sim.st
    n = st.n
    st.dt = 1e-3
    rng = np.random.default_rng(11)
    omega0 = rng.normal(size=(n, 3))
    mp = Micropolar({"transfer_coefficient": 0.0, "angular_viscosity": 0.1,
                     "inverse_inertia": 0.5}, st.capacity)
    mp.omega[:n] = omega0
    st.a[:] = 0.0
    mp.apply(st)
    vol = st.mass / st.rho[:n]
    rate = (vol[:, None] * mp.omega_dot[:n]).sum(axis=0)
    scale = (vol[:, None] * np.abs(mp.omega_dot[:n])).sum(axis=0)
    assert np.all(np.abs(rate) <= 1e-12 * scale)
    spin0 = (vol * (omega0 ** 2).sum(axis=1)).sum()
    spin1 = (vol * (mp.omega[:n] ** 2).sum(axis=1)).sum()
    assert spin1 < spin0 * (1 - 1e-3), (spin0, spin1)
    assert np.all(st.a[:n] == 0.0)                      # ν_t = 0: no back-coupling


def test_vc_curl_ignores_walls():
    """VC's curl is the fluid-only difference curl (walls are not in eq. 6's sum): fluid in
    uniform translation beside static walls has c = 0, so with ω = 0 VC changes nothing. (With
    the walls' terms the particles beside them would see v_i − v_b = U and be spun.)"""
    sim = Simulation(load_scene("hydrostatic"))
    st = sim.st
    n = st.n
    u = np.array([0.4, 0.0, -0.3])
    st.v[:n] = u
    vc = VelocityCorrection({"relax_factor": 0.5, "profile": "free_vortex"}, st.capacity)
    vc.apply(st)
    assert np.abs(vc.curl[:n]).max() <= 1e-12 * np.linalg.norm(u) / st.spacing
    assert np.abs(st.v[:n] - u).max() <= 1e-12


# --- the readings of eq. 8, ω(0), MP's energy ------------------------------------------------
def test_vc_readings_on_a_periodic_shear_mode_follow_the_linear_prediction():
    """A steady force on the longest shear mode of a periodic lattice, VC after it each step:
    ½∇×v grows by 1/(1 + β) of the force's own growth under restore (it damps) and 1/(1 − β)
    under increment (it amplifies), β the mode's curl response to eqs. 9–10 measured on the
    same lattice; independent of α (docs/methods.md §3). Measured: β = 0.0421 (free vortex,
    32 spacings per period), 0.9596 and 1.0439, equal to the prediction to 5 digits."""
    from sph.study.readings import _lattice, curl_response, shear_response
    st = _lattice()
    # the literal profile is unstable under both readings at any α (the full-zone scan below),
    # but the longest shear mode alone follows the prediction
    for profile, alphas, readings in (("free_vortex", (0.2, 0.6), ("restore", "increment")),
                                      ("literal", (0.15,), ("restore",))):
        beta = curl_response(st, profile, 1)
        assert 0.0 < beta < 1.0
        for reading in readings:
            sign = 1.0 if reading == "restore" else -1.0
            for a in alphas:
                measured = shear_response(st, profile, reading, a)
                assert measured == pytest.approx(1.0 / (1.0 + sign * beta), rel=1e-4), \
                    (profile, reading, a)
    none = shear_response(st, "free_vortex", "restore", 0.0)
    assert none == pytest.approx(1.0, rel=1e-12)                  # α = 0: the force alone


def test_the_full_zone_scan_finds_the_literal_profiles_unstable_mode():
    """β over the whole Brillouin zone of the ci Taylor–Green lattice (32 × 32 × 8 spacings),
    not only the cos(ky) ẑ modes: the literal profile has a mode with β < −1 at
    k = (π/2d, 0, π/d) (measured −1.195), so restore is unstable at every α > 0; the free
    vortex's smallest β is −0.033, so restore is stable for α < 2/(1 + β_max) = 0.950. On the
    extreme modes of both profiles, VC stepped alone on the frozen lattice changes the lag
    ω − ½∇×v by |1 − α(1 ± β)| per step, both readings, as the limits assume."""
    from sph.study.readings import (_lattice, eigenmode, lag_growth, lattice_counts,
                                    linear_limits, zone_scan)
    st = _lattice()
    nx, _, nz = lattice_counts(st)
    literal = zone_scan(st, "literal")
    assert literal["beta_min"] < -1.1 and literal["m_min"] == (nx // 4, 0, nz // 2)
    assert linear_limits(literal["beta_min"], literal["beta_max"])["restore"] == 0.0
    free = zone_scan(st, "free_vortex")
    assert -0.1 < free["beta_min"] < 0 and 1.0 < free["beta_max"] < 1.2
    assert linear_limits(free["beta_min"], free["beta_max"])["restore"] == \
        pytest.approx(2 / (1 + free["beta_max"]))
    for profile, zone in (("literal", literal), ("free_vortex", free)):
        for which in ("min", "max"):
            beta, field = eigenmode(st, profile, zone[f"m_{which}"], which)
            assert beta == pytest.approx(zone[f"beta_{which}"], rel=1e-9)
            for reading, sign in (("restore", 1.0), ("increment", -1.0)):
                for a in (0.05, 0.4):
                    predicted = abs(1 - a * (1 + sign * beta))
                    assert lag_growth(st, profile, reading, a, field) == \
                        pytest.approx(predicted, rel=2e-3), (profile, which, reading, a)
    # the literal restore mode grows at the smallest α, as the limit says
    beta, field = eigenmode(st, "literal", literal["m_min"], "min")
    assert lag_growth(st, "literal", "restore", 0.05, field) > 1.005


def test_micropolar_step_limit_is_the_engine_update_on_the_damped_mode():
    """MP's explicit (v, ω) update on a periodic lattice, one step of the engine's kernels
    from the damped eigenmode of the lattice's largest curl eigenvalue μ_max: the mode is
    multiplied by 1 + Δt λ₋ (docs/methods.md §2; sph.study.readings), which passes −1 exactly
    at the step limit. ζ = 0 (its smoothing only damps). Measured: μ_max r = 0.546."""
    from sph.operators import difference_curl
    from sph.solvers.forces import particle_volumes
    from sph.study.readings import _lattice, curl_spectral_radius, micropolar_step_limit
    from sph.turbulence.micropolar import euler_angular_velocity, micropolar_rates
    st = _lattice()
    n, ff, fb = st.n, st.ff, st.fb
    mu, e = curl_spectral_radius(st)
    assert 0.4 < mu * st.radius < 0.7
    nu_t, inv = 2.0, 0.5
    limit = micropolar_step_limit(nu_t, inv, mu)
    lam = -2.0 / limit                                   # λ₋
    for factor in (0.9, 1.1):
        dt = factor * limit
        omega, v = e.copy(), nu_t * mu / lam * e          # (V, W) = (ν_t μ/λ₋, 1) on e
        curl, vol = np.zeros_like(v), np.zeros(len(v))
        a, omega_dot = np.zeros_like(v), np.zeros_like(v)
        difference_curl(n, st.mass, st.rho, v, ff.start, ff.index, ff.grad, False, st.density0,
                        st.vol_b, st.v_b, fb.start, fb.index, fb.grad, curl)
        particle_volumes(n, st.mass, st.rho, vol)
        micropolar_rates(n, st.mass, st.rho, vol, omega, curl, nu_t, 0.0, inv, dt, ff.start,
                         ff.index, st.support, ff.grad, False, st.density0, st.vol_b, fb.start,
                         fb.index, fb.grad, a, omega_dot)
        euler_angular_velocity(n, dt, omega_dot, omega)
        v[:n] += dt * a[:n]
        grown = float((omega[:n] * e[:n]).sum())          # e is normalised
        assert grown == pytest.approx(1.0 + dt * lam, rel=2e-3), factor
        assert np.linalg.norm(omega[:n] - grown * e[:n]) < 0.01 * abs(grown)
        assert (abs(grown) < 1.0) == (factor < 1.0)


def test_vc_initial_omega_vorticity_is_the_rigid_rotation():
    """initial_omega: vorticity starts ω at ½∇×v: Ω within 5 % inside a rigidly rotating
    block (general axis) and the rotating cylinder (away from its walls, which VC's curl
    ignores); zero (the default) starts at 0."""
    from sph.simulate import Simulation
    cyl = load_scene("rotating_cylinder", [("scale", "ci"), ("turbulence.initial_omega",
                                                             "vorticity")], method="vc")
    omega_cyl = np.array(cyl["initial_velocity"]["angular_velocity"])
    sim = Simulation(cyl)
    st = sim.st
    x = st.x[:st.n]
    inner = (np.hypot(x[:, 0], x[:, 2]) < 0.5 - st.support) & (x[:, 1] > st.support) & \
        (x[:, 1] < 0.3 - st.support)
    assert inner.sum() > 500
    err = np.linalg.norm(sim.model.omega[:st.n][inner] - omega_cyl, axis=1)
    assert err.max() <= 0.05 * np.linalg.norm(omega_cyl)
    for start, expect in (("vorticity", OMEGA), ("zero", 0.0 * OMEGA)):
        sim = block(turbulence={"method": "vc", "initial_omega": start})
        st = sim.st
        inner = interior(st)
        assert inner.sum() > 1000
        err = np.linalg.norm(sim.model.omega[:st.n][inner] - expect, axis=1)
        assert err.max() <= 0.05 * np.linalg.norm(OMEGA), start


def test_micropolar_energy_budget_closes_and_its_force_does_the_work():
    """The per-stage kinetic-energy budget of a rotating cylinder (0.5 s) closes to 1e-9 of
    E0, the prediction's change is the work of its accelerations to 10 %, and MP's gain over
    SSPH comes from the work of its ν_t∇×ω force (measured: +9.58 J on E0 = 34.6 J, MP's total
    +3.28 J against none's −5.27 J)."""
    from sph.diagnostics import energy_budget
    from sph.simulate import Simulation
    totals = {}
    for method, over in (("none", []), ("mp", [("turbulence.transfer_coefficient", 0.2)])):
        sim = Simulation(load_scene("rotating_cylinder", [("scale", "ci")] + over, method=method))
        b = energy_budget(sim, 100)
        works = abs(b["work_gravity"]) + abs(b["work_turbulence"]) + abs(b["work_viscosity"])
        assert abs(b["unaccounted"]) <= 1e-9 * b["initial"]
        # the rest is Σ ½m|Δt a|² ≥ 0, small beside the works (measured 6 % none, 1.2 % MP)
        assert -1e-12 * b["initial"] <= b["prediction_rest"] <= 0.1 * works
        totals[method] = b
    mp, none = totals["mp"], totals["none"]
    assert none["work_turbulence"] == 0.0
    gain = mp["total"] - none["total"]
    assert gain > 0 and mp["work_turbulence"] >= 0.8 * gain
