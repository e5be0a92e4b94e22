"""Malformed scenes give a ConfigError naming the key, never a traceback (property-based)."""
import copy

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from sph.schema import ConfigError
from sph.scenes import load_scene
from sph.scenes.loader import _read

BASE = _read("dam_break")
KEYS = ["particle_radius", "end_time", "output_interval", "viscosity", "cfl_factor", "gravity",
        "solver.density_tolerance", "solver.density_max_iterations", "turbulence.method",
        "turbulence.relax_factor", "turbulence.transfer_coefficient", "turbulence.profile",
        "fluid_blocks", "fluid_blocks.0.min", "fluid_blocks.0.type", "boundaries.0.type",
        "boundaries", "periodic.axes", "scale", "frames.fps", "emitter.speed", "no_such_key",
        "solver.no_such_key", "emitter.enabled", "removal_box"]
# text that must come back escaped in a message (tests/test_messages.py checks each site)
HOSTILE = ["\n", "a\tb", "x\x00", "\u2028", "k" * 10_000, "Ωmega_é→"]
keys = st.one_of(st.sampled_from(KEYS), st.sampled_from(HOSTILE), st.text(min_size=1, max_size=6),
                 st.builds(lambda k, t: f"{k}.{t}", st.sampled_from(KEYS), st.sampled_from(HOSTILE)))
values = st.one_of(st.none(), st.booleans(), st.integers(-10, 10),
                   st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
                   st.sampled_from(HOSTILE),
                   st.lists(st.floats(-5, 5), max_size=4), st.dictionaries(st.text(max_size=4),
                                                                          st.integers(), max_size=2))


@settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(keys, values), min_size=1, max_size=3))
@example([("\n", 1.0)])                                         # a raw newline in the message
@example([("solver.k" + "k" * 9_999, 1.0)])                      # a 10,000-character key
def test_random_overrides_validate_or_raise_config_error(overrides):
    try:
        scene = load_scene(copy.deepcopy(BASE), overrides)
    except ConfigError as e:
        msg = str(e)
        assert msg.strip() and len(msg.splitlines()) == 1 and msg.isprintable(), repr(msg)
        return
    assert scene["particle_radius"] > 0 and scene["end_time"] > 0   # accepted means valid


@pytest.mark.parametrize("key,value,needle,method", [
    ("turbulence.relax_factor", 1.2, "[0.0, 1.0]", "vc"),
    ("turbulence.transfer_coefficient", -0.1, "turbulence.transfer_coefficient", "mp"),
    ("turbulence.profile", "spiral", "free_vortex", "velocity_correction"),
    ("output_interval", 0, "output_interval", None),
    ("particle_radius", "big", "particle_radius", None),
    ("solver.chebyshev_rho", 1.0, "solver.chebyshev_rho", None),
    ("solver.chebyshev_rho", -0.1, "solver.chebyshev_rho", None),
])
def test_message_names_key_value_and_range(key, value, needle, method):
    with pytest.raises(ConfigError) as e:
        load_scene(copy.deepcopy(BASE), [(key, value)], method=method)
    assert key.split(".")[-1] in str(e.value) and needle in str(e.value)


@pytest.mark.parametrize("method,key,owner", [
    ("mp", "relax_factor", "velocity_correction"),
    ("none", "profile", "velocity_correction"),
    ("vc", "transfer_coefficient", "micropolar"),
])
def test_a_key_of_another_method_is_an_error_naming_both(method, key, owner):
    with pytest.raises(ConfigError) as e:
        load_scene(copy.deepcopy(BASE), [(f"turbulence.{key}", 0.1)], method=method)
    msg = str(e.value)
    chosen = {"mp": "micropolar", "vc": "velocity_correction"}.get(method, method)
    assert f"turbulence.{key}" in msg and owner in msg and chosen in msg and "\n" not in msg


def test_a_scene_keeps_only_its_methods_parameters():
    from sph import turbulence
    for method, cls in turbulence.REGISTRY.items():
        table = load_scene(copy.deepcopy(BASE), method=method)["turbulence"]
        assert table == {"method": method, **{k: s.default for k, s in cls.PARAMS.items()}}


@pytest.mark.parametrize("scene,overrides,needle", [
    ("dam_break", [("particle_radius", 0.0005)], "particle_radius: 0.0005 m fills fluid_blocks"),
    ("hemisphere_tunnel", [("end_time", 1e5)], "emitter: would emit up to"),
    ("hemisphere_tunnel", [("emitter.speed", 1e308)], "emitter: would emit up to inf"),
    ("dam_break", [("removal_box.enabled", True), ("removal_box.min", [5, 5, 5]),
                   ("removal_box.max", [6, 6, 6])], "removal_box: fluid_blocks.0"),
    ("dam_break", [(0, 1.0)], "invalid key"),
])
def test_inputs_that_would_fail_at_run_time_are_rejected(scene, overrides, needle):
    """Caught before any allocation: these died in np.zeros (MemoryError) or ran a scene
    whose fluid vanished at the first step."""
    with pytest.raises(ConfigError) as e:
        load_scene(scene, overrides)
    assert needle in str(e.value) and "\n" not in str(e.value)


def test_set_parses_exponent_numbers_yaml_leaves_as_strings():
    from sph.scenes.loader import parse_override
    assert parse_override("end_time=1e5") == ("end_time", 1e5)
    assert parse_override("solver.density_tolerance=-1e-3") == ("solver.density_tolerance", -1e-3)
    assert parse_override("scale=ci") == ("scale", "ci")
    assert parse_override("name=nan") == ("name", "nan")


def test_every_preset_is_validated_not_only_the_chosen_one():
    raw = copy.deepcopy(BASE)
    raw["scales"]["paper"] = {"particle_radius": -0.01}
    with pytest.raises(ConfigError) as e:
        load_scene(raw, [("scale", "ci")])
    assert str(e.value).startswith("scales.paper: particle_radius")


def test_a_key_two_methods_share_is_validated_by_the_chosen_methods_own_spec():
    """A method registered beside VC with its own `profile` (a number): each method's table is
    validated against its own parameters only."""
    from sph import turbulence
    from sph.schema import Key
    from sph.turbulence.base import TurbulenceModel

    class SharedKey(TurbulenceModel):
        name = "shared_key_method"
        PARAMS = {"profile": Key("float", 0.5, "a number this time", lo=0.0, hi=1.0)}

    turbulence.register(SharedKey)
    try:
        table = load_scene(copy.deepcopy(BASE), [("turbulence.profile", 0.7)],
                           method="shared_key_method")["turbulence"]
        assert table == {"method": "shared_key_method", "profile": 0.7}
        with pytest.raises(ConfigError):
            load_scene(copy.deepcopy(BASE), [("turbulence.profile", 0.7)], method="vc")
        vc = load_scene(copy.deepcopy(BASE), method="vc")["turbulence"]
        assert vc["profile"] == "free_vortex"
    finally:
        turbulence.REGISTRY.pop("shared_key_method")
