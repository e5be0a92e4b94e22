"""The workflow config's schema (config/config.yaml, config/paper.yaml, tests/config/ci.yaml).

The same sph.schema system as the scene files: unknown keys and bad values stop the
workflow before any job starts, one line naming the key; defaults fill the keys a config
leaves out. SI units (s, m, m/s). The scene keys under `overrides` are checked by the scene
schema when the runs are planned (`python -m sph --help`); `python -m sph config` lists
these keys.
"""
from ..schema import Items, Key, MapOf

SCENE_NAME = r"[A-Za-z0-9_-]+"
METHOD_NAME = r"[a-z_]+"
PARAM_NAME = r"[a-z_][a-z0-9_]*"
DOTTED_KEY = r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z0-9_]+)*"


def scene_name(default=None, doc="a scene in config/scenes/"):
    return Key("str", default, doc, pattern=SCENE_NAME, required=default is None)


def method_name():
    return Key("str", None, "a registered turbulence method's name or alias (none|ssph, "
               "micropolar|mp, velocity_correction|vc; `python -m sph run --help`)",
               pattern=METHOD_NAME, required=True)


def param_value():
    return Key("scalar", None, "one value of a turbulence key", pattern=r"[A-Za-z0-9_.+-]+",
               required=True)


def params(doc="turbulence keys of one method -> one value each"):
    return MapOf(param_value(), PARAM_NAME, "a turbulence key", doc=doc)


def overrides():
    return MapOf(Key("any", None, "a scene key's value"), DOTTED_KEY, "a dotted scene key",
                 doc="dotted scene keys -> values (as `--set key=value`), e.g. {end_time: 2.0}")


def scene_entry():
    return {"name": scene_name(), "overrides": overrides()}


def axes(doc):
    return MapOf(Items(Key("any", None, "a value of the scene key", required=True), min_items=1),
                 DOTTED_KEY, "a dotted scene key", doc=doc)


def sweep(doc):
    """One variant (small or full) of the trade-off or the extremes sweep."""
    return {
        "enabled": Key("bool", True, f"run {doc}"),
        "scale": Key("str", "ci", "scene preset of the sweep's runs"),
        "design": Key("str", "one_at_a_time", "one_at_a_time: the first value of every axis "
                      "is the base, each other value is varied alone; product: every "
                      "combination", choices=["one_at_a_time", "product"]),
        "scenes": Items({"name": scene_name(),
                         "id": Key("str", "", "the entry's name in the report (default: the "
                                   "scene's; two entries of one scene need distinct ids)",
                                   pattern=r"[A-Za-z0-9_-]*"),
                         "overrides": overrides(),
                         "axes": axes("this entry's axes (e.g. particle_radius, m), before "
                                      "the shared ones"),
                         "methods": Items({"method": method_name(), "params": MapOf(
                             Items(param_value(), min_items=1), PARAM_NAME, "a turbulence key",
                             doc="each key's values")}, doc="this entry's methods (default: "
                             "the sweep's)")},
                        doc=f"the scenes of {doc}"),
        "axes": axes("axes every scene shares: dotted scene key -> values (e.g. cfl_factor, "
                     "solver.density_tolerance, fixed_time_step in s)"),
        "methods": Items({"method": method_name(),
                          "params": MapOf(Items(param_value(), min_items=1), PARAM_NAME,
                                          "a turbulence key", doc="each key's values")},
                         doc="per method, the turbulence parameters' values (as `grid`)"),
    }


STUDY_NAME = r"[a-z0-9][a-z0-9_-]*"

CONFIG_SCHEMA = {
    "study": Key("str", "default", "the study's name: every output goes under "
                 "results/<study>/ and logs/<study>/, so two studies never overwrite each "
                 "other", pattern=STUDY_NAME),
    "scale": Key("str", "default", "scene preset of every study run (each scene file's "
                 "`scales`: ci, default, paper)"),
    "threads": Key("int", 1, "Numba threads per simulation job (capped by --cores)", lo=1,
                   hi=1024),
    "checkpoint_minutes": Key("float", 5, "wall-clock minutes between checkpoints of a "
                              "simulation job (0 = every step); a killed job resumes from it",
                              "min", lo=0, hi=1440),
    "missing_methods": Key("str", "error", "a method the engine does not register stops the "
                           "run (error) or is listed as not run (skip)", choices=["error", "skip"]),
    "scenes": Items(scene_entry(), doc="the study's scenes; each gets the none run and the "
                    "whole grid", min_items=1, required=True),
    "grid": Items({"method": method_name(),
                   "params": MapOf(Items(param_value(), min_items=1), PARAM_NAME,
                                   "a turbulence key", doc="each key's values", min_keys=1)},
                  doc="per method, the turbulence parameters' values; runs = their product"),
    "extra_runs": Items({"scene": scene_name(doc="one of the study's scenes"),
                         "method": method_name(), "params": params()},
                        doc="single runs beyond the grid (e.g. the literal VC profile)"),
    "figures": {
        "tunnel_scene": scene_name("hemisphere_tunnel", "scene of Figure 1 and claims 2-3"),
        "blocks_scene": scene_name("falling_blocks", "scene of Figures 4-5 and claims 4-5"),
        "compare": MapOf(params(), METHOD_NAME, "a method's full name", doc=(
            "per method, the params that select the run Figures 4-5 and claim 3 compare with "
            "none (a method not listed: its first run)"), default={
            "velocity_correction": {"relax_factor": 0.4, "profile": "free_vortex",
                                    "reading": "restore"},
            "micropolar": {"transfer_coefficient": 0.2, "boundary_terms": True}}),
        "profiles_relax_factor": Key("float", 0.4, "α of the VC profile comparison "
                                     "(free_vortex vs literal, blocks scene)", lo=0, hi=1),
        "dpi": Key("int", 110, "dots per inch of the matplotlib figures", lo=50, hi=600),
    },
    "renders": {
        "enabled": Key("bool", True, "false: the render rules write placeholders"),
        "figure1_time": Key("float", None, "time of Figure 1; null = the last frame", "s",
                            lo=0),
        "figure4_times": Items(Key("float", 0.0, "", "s", lo=0), [0.8, 1.6, 3.2],
                               "times of Figure 4's panels (the nearest frame is drawn)", "s",
                               min_items=1),
        "window_size": Items(Key("int", 0, "", "px", lo=64, hi=4096), [480, 320],
                             "pixels per panel", "px", min_items=2, max_items=2),
        "surface_tunnel_time": Key("float", None, "time of the tunnel's surface and vorticity "
                                   "figure; null = the last frame", "s", lo=0),
        "surface_blocks_time": Key("float", 1.6, "time of the falling blocks' surface and "
                                   "vorticity figure (the nearest frame)", "s", lo=0),
        "surface_zoom": Key("float", 1.5, "camera zoom of the surface figures", lo=0,
                            lo_open=True),
        "surface_window_size": Items(Key("int", 0, "", "px", lo=64, hi=4096), [560, 360],
                                     "pixels per panel of the surface figures", "px",
                                     min_items=2, max_items=2),
        "point_size": Key("float", 4.0, "sphere size", "px", lo=0, lo_open=True),
        "speed_max": Key("float", None, "top of the colour map; null = 99th percentile over "
                         "the panels", "m/s", lo=0, lo_open=True),
        "view": Items(Key("float", 0.0), [1.0, 0.9, 1.6], "camera direction (towards the "
                      "camera)", min_items=3, max_items=3),
        "zoom": Key("float", 1.3, "camera zoom after fitting the walls (or the fluid) into "
                    "the panel", lo=0, lo_open=True),
        "timeout": Key("float", 600, "allowed to the render subprocess", "s", lo=0,
                       lo_open=True),
    },
    "ensemble": {          # the claims' uncertainty (docs/methods.md §6.1)
        "members": Key("int", 5, "ensemble members per setting the claims read: copies of the "
                       "run whose initial and emitted fluid positions are moved by a seeded "
                       "draw (seeds 1 .. members), beside the run as built (seed 0); 0 = no "
                       "ensemble", lo=0, hi=100),
        "perturbation": Key("float", 1e-4, "the members' largest position offset per axis, as "
                            "a fraction of the spacing d", "", lo=0, lo_open=True, hi=0.1),
        "readings": Items(Key("str", "", "a reading of eq. 8", choices=["restore", "increment"]),
                          ["restore"], "the readings of eq. 8 whose VC runs get members (a claim "
                          "judged under another reading rests on one run per setting, and says "
                          "so)"),
    },
    "checks": {
        "resolution": {    # claims 2-6 judged again at another particle radius
            "enabled": Key("bool", True, "run the study's scenes and grid once more at `scale`"),
            "scale": Key("str", "ci", "scene preset of the other resolution's runs"),
            "overrides": overrides(),
        },
        "identity": {      # claim 1: α = 0 and ν_t = 0 runs against none, on a small scene
            "enabled": Key("bool", True, "run claim 1's check"),
            "scene": scene_name("dam_break"),
            "scale": Key("str", "ci", "scene preset of the check's runs"),
            "overrides": overrides(),
        },
        "radius": {        # claim 7: SSPH's loss of rigid-rotation energy against the radius
            "enabled": Key("bool", True, "run claim 7's check"),
            "scene": scene_name("rotating_cylinder"),
            "scale": Key("str", "default", "scene preset of the check's runs"),
            "radii": Items(Key("float", 0.0, "", "m", lo=0, lo_open=True), [0.04, 0.03, 0.02],
                           "particle radii", "m", min_items=2),
            "overrides": overrides(),
        },
    },
    "claims": {            # the thresholds that turn the measurements into hold / does not hold
        "window_start": Key("float", 0.5, "claims 2-3: averages over the run after this "
                            "fraction of its duration", lo=0, hi=1),
        "similar_ratio": Key("float", 1.5, "claim 3: 'about as violent' = enstrophy ratio "
                             "within [1/x, x]", lo=1),
        "peak_time": Items(Key("float", 0.0, "", "s"), [1.3, 1.9], "claim 4: window of VC's "
                           "kinetic-energy maximum", "s", min_items=2, max_items=2),
        "late_fraction": Key("float", 0.25, "claim 5: last fraction of the run that counts "
                             "as late time", lo=0, lo_open=True, hi=1),
        "min_late_start": Key("float", 2.5, "claim 5: the late window must start after "
                              "this, else not measurable", "s", lo=0),
        "rest_ratio": Key("float", 3.0, "claim 5: VC 'decays like SSPH' if its late mean "
                          "E_kin <= this x SSPH's", lo=1),
        "equilibrium_ratio": Key("float", 3.0, "claim 5: MP 'does not decay' needs late mean "
                                 "E_kin >= this x SSPH's ...", lo=1),
        "equilibrium_slope": Key("float", -0.1, "claim 5: ... and a late relative slope "
                                 "d(ln E)/dt >= this", "1/s"),
        "spin_energy_factor": Key("float", 2.0, "claim 7: eq. 5 explains SSPH's loss if the "
                                  "energy lost is within this factor of the particles' missing "
                                  "spin energy Σ½J_iΩ² at every radius", lo=1),
        "negligible_cost": Key("float", 0.1, "claim 6: VC's extra time per fluid-particle "
                               "step, as a fraction of SSPH's", lo=0, lo_open=True),
    },
    "tradeoff": {          # accuracy against cost on scenes with a known answer
        "small": sweep("the trade-off sweep inside the default study"),
        "full": sweep("the trade-off sweep of `snakemake --cores 2 tradeoff`"),
    },
    "extremes": {          # where each method stops being stable
        "small": sweep("the stability sweep inside the default study"),
        "full": sweep("the stability sweep of `snakemake --cores 2 extremes`"),
    },
    "references": {        # the ci-scale curves `snakemake --cores 2 update_references` makes
        "scale": Key("str", "ci", "scene preset of the reference runs"),
        "dir": Key("str", "reports/reference", "where update_references writes (relative "
                   "to the repository)"),
        "scenes": Items(scene_entry(), doc="the reference scenes"),
        "methods": Items({"method": method_name(), "params": params()},
                         doc="the methods run on every reference scene"),
    },
}
