"""Malformed workflow configs give a one-line ConfigError, never a traceback (property-based).

The entry point is the one workflows/rules/common.smk calls before any job starts:
sph.study.plan.validate_config (sph.study.config_schema, the scene files' schema system, with
its defaults, then build_plan, which loads every run's scene). Each case takes the
default config/config.yaml and applies 1-3 random mutations at random keys (nested keys, the
α / ν_t grid entries, unknown keys, wrong types, NaN/inf, negatives, empty lists, deletions).
"""
import copy
import functools
import math
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st

from sph.schema import ConfigError
from sph.scenes import loader
from sph.study.plan import validate_config

ROOT = Path(__file__).resolve().parents[1]
BASE = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


def _paths(node, prefix=()):
    """Every key path of the config: tables' keys and list entries, at every depth."""
    out = []
    items = node.items() if isinstance(node, dict) else enumerate(node) \
        if isinstance(node, list) else ()
    for k, v in items:
        out.append(prefix + (k,))
        out += _paths(v, prefix + (k,))
    return out


PATHS = _paths(BASE)
ALPHA = [p for p in PATHS if p[:1] == ("grid",) and "relax_factor" in p]
NU_T = [p for p in PATHS if p[:1] == ("grid",) and "transfer_coefficient" in p]
TABLES = [()] + [p for p in PATHS if isinstance(functools.reduce(lambda n, k: n[k], p, BASE), dict)]
LISTS = [p for p in PATHS if isinstance(functools.reduce(lambda n, k: n[k], p, BASE), list)]
assert len(ALPHA) == 4 and len(NU_T) == 4   # the list and its 3 entries, each

# text that must come back escaped in a message (tests/test_messages.py checks each site)
HOSTILE = ["\n", "a\tb", "x\x00", "\u2028", "k" * 10_000, "Ωmega_é→"]
values = st.one_of(
    st.none(), st.booleans(), st.integers(-5, 5), st.integers(-2**70, 2**70),
    st.sampled_from([1.5, -0.1, -1.0, 0.0, 1.0, 1e400, -1e400, float("nan"), 1e-300, 2.0]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8), st.sampled_from(HOSTILE), st.sampled_from(["ci", "paper", "dam_break", "vc", "mp", "none", "skip",
                                          "literal", "free_vortex", "a b", "x/y"]),
    st.lists(st.floats(-2, 2), max_size=3), st.just([]), st.just({}),
    st.dictionaries(st.one_of(st.text(max_size=4), st.integers(0, 3)), st.integers(-1, 3),
                    max_size=2))
unknown_key = st.one_of(st.sampled_from(["bogus", "Threads", "end_tme", "relax_factor", "0"]),
                        st.text(min_size=1, max_size=6), st.integers(0, 3), st.sampled_from(HOSTILE))
mutation = st.one_of(
    st.tuples(st.just("set"), st.sampled_from(PATHS), values),
    st.tuples(st.just("set"), st.sampled_from(ALPHA + NU_T), values),   # the grids, weighted up
    st.tuples(st.just("set"), st.sampled_from([p for p in ALPHA + NU_T if len(p) == 5]),
              st.floats(-0.5, 1.5)),                                  # near the ranges' ends
    st.tuples(st.just("delete"), st.sampled_from(PATHS), st.none()),
    st.tuples(st.just("add"), st.sampled_from(TABLES), st.tuples(unknown_key, values)),
    st.tuples(st.just("append"), st.sampled_from(LISTS), values),
    st.tuples(st.just("empty"), st.sampled_from(LISTS), st.none()),
)


def _mutate(cfg, op, path, arg):
    """Apply one mutation; a path an earlier mutation removed is skipped."""
    node = cfg
    try:
        for k in path[:-1] if op in ("set", "delete") else path:
            node = node[k]
    except (KeyError, IndexError, TypeError):
        return
    if op in ("set", "delete"):
        k = path[-1]
        if isinstance(node, dict) or (isinstance(node, list) and isinstance(k, int)
                                      and k < len(node)):
            if op == "set":
                node[k] = copy.deepcopy(arg)
            elif isinstance(node, dict):
                node.pop(k, None)
            else:
                del node[k]
    elif op == "add" and isinstance(node, dict):
        node[arg[0]] = copy.deepcopy(arg[1])
    elif op == "append" and isinstance(node, list):
        node.append(copy.deepcopy(arg))
    elif op == "empty" and isinstance(node, list):
        node.clear()


def _finite(node):
    if isinstance(node, dict):
        return all(_finite(v) for v in node.values())
    if isinstance(node, list):
        return all(_finite(v) for v in node)
    return not isinstance(node, float) or math.isfinite(node)


@pytest.fixture(scope="module", autouse=True)
def cached_scene_files():
    """Read each scene file once (each case loads ~30 scenes): only the I/O is cached."""
    read = functools.lru_cache(maxsize=None)(loader._read)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(loader, "_read", lambda name: copy.deepcopy(read(name)))
        yield


def test_default_config_is_valid():
    plan = validate_config(copy.deepcopy(BASE))
    # 2 scenes × (none + VC 3 α × 2 readings + MP 3 ν_t) + 2 extra runs
    assert len(plan.study()) == 22 and not plan.skipped


@settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(mutation, min_size=1, max_size=3))
# failures found so far (each was a traceback), kept so that CI's fixed examples cover them
@example([("add", ("grid", 0, "params"), (0, [0.0]))])          # TypeError in plan._product
@example([("add", ("extra_runs", 0, "params"), (1, 0.0))])       # its siblings: every table
@example([("add", ("scenes", 0, "overrides"), (2, 0.0))])        # whose keys a user writes
@example([("add", ("checks", "identity", "overrides"), (True, 0.0))])
@example([("add", ("figures", "compare", "micropolar"), (3, 0.2))])
@example([("set", ("checks", "identity", "scene"), "x/y")])
@example([("add", (), ("\n", 0))])                                # a raw newline in the message
@example([("set", ("scenes", 0, "name"), "k" * 10_000)])         # OSError: file name too long
def test_random_config_mutations_validate_or_raise_config_error(mutations):
    cfg = copy.deepcopy(BASE)
    for op, path, arg in mutations:
        _mutate(cfg, op, path, arg)
    try:
        plan = validate_config(cfg)
    except ConfigError as e:
        msg = str(e)
        assert msg.strip() and len(msg.splitlines()) == 1 and msg.isprintable(), repr(msg)
        event("rejected: " + msg.split(":")[0].split(" ")[0])
        return
    event("accepted")
    # accepted means valid
    assert isinstance(cfg["threads"], int) and not isinstance(cfg["threads"], bool)
    assert 1 <= cfg["threads"] <= 1024
    assert cfg["missing_methods"] in ("error", "skip")
    assert _finite(cfg)
    assert cfg["scenes"] and plan.study()
    for entry in cfg["grid"]:
        assert all(isinstance(v, list) and v for v in entry["params"].values())
    for run in plan.runs.values():
        if run.method == "velocity_correction" and "relax_factor" in run.params:
            assert 0.0 <= run.params["relax_factor"] <= 1.0
        if run.method == "micropolar" and "transfer_coefficient" in run.params:
            assert run.params["transfer_coefficient"] >= 0.0
        if run.group == "radius":
            assert dict(run.overrides)["particle_radius"] > 0


@pytest.mark.parametrize("mutate, needle", [
    (lambda c: c["grid"][0]["params"].__setitem__("relax_factor", [0.2, 1.5]), "relax_factor"),
    (lambda c: c["grid"][0]["params"].__setitem__("relax_factor", []), "grid.0.params.relax_factor"),
    (lambda c: c["grid"][1]["params"].__setitem__("transfer_coefficient", [-0.2]),
     "transfer_coefficient"),
    (lambda c: c["grid"][1]["params"].__setitem__("transfer_coefficient", [float("nan")]),
     "transfer_coefficient"),
    (lambda c: c.__setitem__("bogus_key", 1), "bogus_key"),
    (lambda c: c.__setitem__("threads", 0), "threads"),
    (lambda c: c["claims"].__setitem__("window_start", float("inf")), "claims.window_start"),
    (lambda c: c["scenes"][0].__setitem__("overrides", {"end_tme": 1.0}), "end_tme"),
    (lambda c: c["grid"][0]["params"].__setitem__(0, [0.0]), "grid.0.params: invalid key 0"),
    (lambda c: c["scenes"][0].__setitem__("overrides", {1.5: 1.0}),
     "scenes.0.overrides: invalid key 1.5"),
    (lambda c: c["figures"]["compare"].__setitem__("micropolar", {True: 0.2}),
     "figures.compare.micropolar: invalid key True"),
    (lambda c: c["checks"]["radius"].__setitem__("scene", "../dam_break"), "checks.radius.scene"),
])
def test_message_names_the_key(mutate, needle):
    cfg = copy.deepcopy(BASE)
    mutate(cfg)
    with pytest.raises(ConfigError) as e:
        validate_config(cfg)
    assert needle in str(e.value) and len(str(e.value).splitlines()) == 1
