"""The scene schema: every key with its unit, default and range."""
from ..schema import Key, ListOf
from .. import turbulence

V0 = [0.0, 0.0, 0.0]
_motion = {
    "motion": Key("str", "static", "static, or fall: y(t) = y0 − ½gt² until the floor",
                  choices=["static", "fall"]),
    "floor": Key("float", 0.0, "floor height: a falling solid's bottom stops 2 d above it "
                 "(one layer of water at rest density)", "m"),
}

SOLVER = {
    "density_tolerance": Key("float", 1e-4, "average compression allowed (fraction of ρ0)", "",
                             lo=0, hi=1, lo_open=True, hi_open=True),
    "density_min_iterations": Key("int", 2, "minimum density-solve iterations", lo=1, hi=10000),
    "density_max_iterations": Key("int", 100, "maximum density-solve iterations", lo=1, hi=10000),
    "divergence_tolerance": Key("float", 1e-3, "average density change per step allowed (fraction)",
                                "", lo=0, hi=1, lo_open=True, hi_open=True),
    "divergence_min_iterations": Key("int", 1, "minimum divergence-solve iterations", lo=1, hi=10000),
    "divergence_max_iterations": Key("int", 100, "maximum divergence-solve iterations", lo=1,
                                     hi=10000),
    "divergence_solve": Key("bool", True, "run the divergence-free solve"),
    "chebyshev_rho": Key("float", 0.85, "Chebyshev acceleration of both Jacobi solves: the "
                         "estimate ρ of the relaxed Jacobi iteration's spectral radius (0: plain "
                         "relaxed Jacobi, as SPlisHSPlasH; results change with it)", "", lo=0,
                         hi=1, hi_open=True),
    "allow_tension": Key("bool", False, "let pressure go negative (no clamps): for fully "
                         "confined or periodic fluid such as Taylor–Green"),
    "density_solve": Key("bool", True, "run the constant-density solve; false leaves the "
                         "divergence-free solve alone, as in divergence-free ISPH, and needs "
                         "shifting to keep the particles spread (docs/methods.md §1.11)"),
    "shifting": Key("bool", False, "particle shifting against the tensile instability of "
                    "vortical flow under tension (docs/methods.md §1.11); needs allow_tension "
                    "(no free surface to shift particles through)"),
    "shifting_coefficient": Key("float", 0.2, "C of the shifting diffusivity D = C d² (a "
                                "perturbed lattice relaxes at 0.2 and clumps at 0.35)", "",
                                lo=0, lo_open=True, hi=0.3),
    "shifting_tensile": Key("float", 0.2, "R of the shifting's anti-clumping term "
                            "1 + R (W_ij/W(d))^p", "", lo=0, hi=10),
    "shifting_power": Key("int", 4, "p of that term", lo=1, hi=16),
    "shifting_max": Key("float", 0.2, "largest shift per step, a fraction of the spacing d", "",
                        lo=0, lo_open=True, hi=1),
}


def scene_schema(method=None):
    """The scene schema; method: a canonical turbulence method whose parameters alone the
    `turbulence` table takes (None: every method's, for listings)."""
    return {
        "name": Key("str", "scene", "scene name"),
        "description": Key("str", "", "what the scene shows"),
        "scale": Key("str", "default", "preset from `scales` (ci, default, paper)"),
        "scales": Key("any", {}, "presets: scale name -> {dotted key: value}"),
        "particle_radius": Key("float", 0.025, "particle radius r (spacing d = 2r, support h = 4r)",
                               "m", lo=0, lo_open=True, hi=10),
        "end_time": Key("float", 1.0, "simulated duration", "s", lo=0, lo_open=True, hi=1e6),
        "output_interval": Key("float", 0.02, "time between rows of energy.csv", "s", lo=0,
                               lo_open=True, hi=1e6),
        "boundary_spacing": Key("float", 1.0, "spacing of the solids' samples and of their "
                                "sheets, in particle radii r (1: r = d/2; 2: the fluid's "
                                "spacing d, about 4× fewer boundary particles: docs/methods.md "
                                "§1.3)", "", lo=1, hi=2),
        "density0": Key("float", 1000.0, "rest density ρ0", "kg/m³", lo=0, lo_open=True),
        "fluid_volume_factor": Key("float", 1.0, "fluid particle volume V = factor·d³ and mass "
                                   "m = ρ0·V (1: a cubic lattice at spacing d is at rest density; "
                                   "SPlisHSPlasH uses 0.8, so its blocks start 20 % under-dense "
                                   "and settle)", "", lo=0.5, hi=1.5),
        "gravity": Key("vec3", [0.0, -9.81, 0.0], "gravitational acceleration", "m/s²"),
        "viscosity": Key("float", 0.01, "kinematic viscosity ν (explicit)", "m²/s", lo=0, hi=10),
        "cfl_factor": Key("float", 0.5, "CFL factor c in Δt = c·0.4·d/max|v + Δt a|", "", lo=0,
                          lo_open=True, hi=5),
        "max_time_step": Key("float", 5e-3, "largest Δt", "s", lo=0, lo_open=True, hi=1),
        "min_time_step": Key("float", 1e-7, "Δt floor: a run forced below it stops", "s", lo=0,
                             lo_open=True, hi=1),
        "fixed_time_step": Key("float", 0.0, "if > 0, use this Δt and ignore CFL and limits", "s",
                               lo=0, hi=1),
        "speed_limit": Key("float", 0.0, "speed that counts as divergence (0: 3·v_ref, v_ref = √(v0² + 2|g|H) "
                             "of the scene: docs/methods.md §1.9)",
                           "m/s", lo=0),
        "seed": Key("int", 0, "ensemble member: > 0 moves every initial and every emitted fluid "
                    "particle by a seeded uniform draw of at most `perturbation`·d per axis "
                    "(0: the lattice as built)", lo=0, hi=2**31 - 1),
        "perturbation": Key("float", 1e-4, "the members' largest position offset per axis, as a "
                            "fraction of the spacing d (with seed > 0)", "", lo=0, hi=0.1),
        "solver": SOLVER,
        "frames": {
            "fps": Key("float", 0.0, "particle frames (.vtp) per simulated second (0: none)", "1/s",
                       lo=0, hi=10000),
        },
        "turbulence": turbulence.param_schema(method),
        "periodic": {
            "axes": Key("bools3", [False, False, False], "periodic axes x, y, z"),
            "min": Key("vec3", V0, "periodic box lower corner", "m"),
            "max": Key("vec3", V0, "periodic box upper corner", "m"),
        },
        "emitter": {
            "enabled": Key("bool", False, "inflow window emitting layers along +x"),
            "origin": Key("vec3", V0, "lower corner of the window (x: its plane)", "m"),
            "width": Key("float", 1.0, "window extent along z", "m", lo=0, lo_open=True),
            "height": Key("float", 1.0, "window extent along y", "m", lo=0, lo_open=True),
            "speed": Key("float", 1.0, "inflow speed U", "m/s", lo=0, lo_open=True),
            "kinematic_depth": Key("float", 0.0, "depth of the zone where emitted particles move "
                                   "at U (0: 2h)", "m", lo=0),
        },
        "removal_box": {
            "enabled": Key("bool", False, "remove fluid particles leaving the box"),
            "min": Key("vec3", V0, "lower corner", "m"),
            "max": Key("vec3", V0, "upper corner", "m"),
        },
        "fluid_blocks": ListOf({
            "box": {
                "min": Key("vec3", V0, "lower corner", "m", required=True),
                "max": Key("vec3", V0, "upper corner", "m", required=True),
                "velocity": Key("vec3", V0, "initial velocity", "m/s"),
                "placement": Key("str", "inset", "inset: round(L/d)−1 layers one spacing in "
                                 "(reference); centered: round(L/d) layers at (k+½)d (periodic "
                                 "boxes); wall_fitted: as many layers as fit one spacing from "
                                 "both faces, centred (a side of (n + 1)·d holds n layers d "
                                 "from each wall, at rest density)",
                                 choices=["inset", "centered", "wall_fitted"]),
            },
            "cylinder": {
                "center": Key("vec3", V0, "centre of the base", "m", required=True),
                "radius": Key("float", 1.0, "radius", "m", lo=0, lo_open=True, required=True),
                "height": Key("float", 1.0, "height along y", "m", lo=0, lo_open=True,
                              required=True),
                "velocity": Key("vec3", V0, "initial velocity", "m/s"),
            },
        }, "fluid regions filled with a cubic lattice at spacing d"),
        "initial_velocity": {
            "type": Key("str", "none", "velocity field added to the blocks' velocity",
                        choices=["none", "rigid_rotation", "taylor_green", "taylor_green_3d"]),
            "angular_velocity": Key("vec3", V0, "rigid rotation Ω", "rad/s"),
            "center": Key("vec3", V0, "rotation axis point", "m"),
            "amplitude": Key("float", 1.0, "Taylor–Green speed U", "m/s", lo=0),
            "period": Key("float", 1.0, "Taylor–Green period L (u = U sin kx cos ky, k = 2π/L; "
                          "taylor_green_3d: × cos kz, w = 0)", "m",
                          lo=0, lo_open=True),
        },
        "boundaries": ListOf({
            "box_walls": {
                "min": Key("vec3", V0, "inner lower corner of the container", "m", required=True),
                "max": Key("vec3", V0, "inner upper corner", "m", required=True),
                "open_top": Key("bool", False, "no lid"),
                "open_end": Key("bool", False, "no wall at x = max (an outflow)"),
            },
            "box": dict({
                "min": Key("vec3", V0, "lower corner of the solid", "m", required=True),
                "max": Key("vec3", V0, "upper corner", "m", required=True),
            }, **_motion),
            "sphere": {
                "center": Key("vec3", V0, "centre", "m", required=True),
                "radius": Key("float", 1.0, "radius", "m", lo=0, lo_open=True, required=True),
            },
            "hemisphere": {
                "center": Key("vec3", V0, "centre of the flat base (dome points +y)", "m",
                              required=True),
                "radius": Key("float", 1.0, "radius", "m", lo=0, lo_open=True, required=True),
            },
            "cylinder_walls": {
                "center": Key("vec3", V0, "centre of the base", "m", required=True),
                "radius": Key("float", 1.0, "inner radius", "m", lo=0, lo_open=True, required=True),
                "height": Key("float", 1.0, "height along y", "m", lo=0, lo_open=True,
                              required=True),
            },
        }, "solids sampled with boundary particles at spacing r"),
    }
