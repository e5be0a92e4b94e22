"""A message that quotes user input shows it escaped, on exactly one line.

A key or a value with a newline, a tab, a NUL, a line separator, 10,000 characters or
non-ASCII text, given to the scene schema (scene files, `--set`), the workflow config's
schema and the command line: the message is one line of printable characters, quotes the
input escaped (its repr, cut after sph.schema.SHOWN_MAX characters with the length given),
and nothing of the input reaches the terminal raw.
"""
import copy
from pathlib import Path

import pytest
import yaml

from sph.cli import main
from sph.scenes import load_scene
from sph.scenes.loader import _read, parse_override
from sph.schema import SHOWN_MAX, ConfigError, shown
from sph.study.plan import validate_config

ROOT = Path(__file__).resolve().parents[1]
CONFIG = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
SCENE = _read("dam_break")

HOSTILE = {"newline": "a\nb", "tab": "a\tb", "nul": "a\x00b", "line_separator": "a\u2028b",
           "carriage_return": "a\rb", "long": "k" * 10_000, "non_ascii": "Ωmega_é→"}
MESSAGE_MAX = 1000 + 2 * SHOWN_MAX     # the longest fixed text of a message, plus two quotes


def assert_one_clean_line(msg, text):
    """msg is one printable line that quotes text escaped (or its cut start) and not raw."""
    assert msg.strip() and len(msg.splitlines()) == 1, repr(msg)
    assert msg.isprintable(), repr(msg)
    assert len(msg) <= MESSAGE_MAX, len(msg)
    quoted = shown(text)
    assert quoted[:SHOWN_MAX] in msg, (quoted[:60], msg[:300])
    if len(text) > SHOWN_MAX:
        assert f"({len(text)} characters)" in msg


def _config_error(fn):
    with pytest.raises(ConfigError) as e:
        fn()
    return str(e.value)


SCENE_CASES = {
    "top-level key": lambda t: load_scene(copy.deepcopy(SCENE), [(t, 1.0)]),
    "nested key": lambda t: load_scene(copy.deepcopy(SCENE), [(f"solver.{t}", 1.0)]),
    "value": lambda t: load_scene(copy.deepcopy(SCENE), [("end_time", t)]),
    "choice": lambda t: load_scene(copy.deepcopy(SCENE), [("turbulence.profile", t)], method="vc"),
    "method": lambda t: load_scene(copy.deepcopy(SCENE), method=t),
    "scale": lambda t: load_scene(copy.deepcopy(SCENE), [("scale", t)]),
    "list index": lambda t: load_scene(copy.deepcopy(SCENE), [(f"fluid_blocks.{t}.min", 1.0)]),
    "preset key": lambda t: load_scene({**copy.deepcopy(SCENE), "scales": {t: 1}}),
    "scene name": lambda t: load_scene(t),
    "--set text": lambda t: parse_override(t),
}


@pytest.mark.parametrize("kind", HOSTILE)
@pytest.mark.parametrize("site", SCENE_CASES)
def test_scene_schema_quotes_input_escaped(site, kind):
    text = HOSTILE[kind]
    assert_one_clean_line(_config_error(lambda: SCENE_CASES[site](text)), text)


def _config_with(mutate):
    cfg = copy.deepcopy(CONFIG)
    mutate(cfg)
    return cfg


CONFIG_CASES = {
    "top-level key": lambda c, t: c.__setitem__(t, 1),
    "nested key": lambda c, t: c["claims"].__setitem__(t, 1),
    "value": lambda c, t: c.__setitem__("scale", t) or c["scenes"][0].__setitem__("name", t),
    "choice": lambda c, t: c.__setitem__("missing_methods", t),
    "grid key": lambda c, t: c["grid"][0]["params"].__setitem__(t, [0.1]),
    "grid value": lambda c, t: c["grid"][0]["params"].__setitem__("relax_factor", [t]),
    "override key": lambda c, t: c["scenes"][0].__setitem__("overrides", {t: 1.0}),
    "override value": lambda c, t: c["scenes"][0].__setitem__("overrides", {"end_time": t}),
    "method": lambda c, t: c["grid"][0].__setitem__("method", t),
}


@pytest.mark.parametrize("kind", HOSTILE)
@pytest.mark.parametrize("site", CONFIG_CASES)
def test_workflow_config_quotes_input_escaped(site, kind):
    text = HOSTILE[kind]
    cfg = _config_with(lambda c: CONFIG_CASES[site](c, text))
    assert_one_clean_line(_config_error(lambda: validate_config(cfg)), text)


CLI_CASES = {
    "scene": lambda t: ["run", t],
    "method": lambda t: ["run", "dam_break", "--method", t],
    "--set key": lambda t: ["run", "dam_break", "--set", f"{t}=1"],
    "--set value": lambda t: ["run", "dam_break", "--set", f"turbulence.profile={t}",
                              "--method", "vc"],
    "--set without =": lambda t: ["run", "dam_break", "--set", t],
    "--threads": lambda t: ["run", "dam_break", "--threads", t],
    "unknown argument": lambda t: ["run", "dam_break", t],
    "command": lambda t: [t],
}


@pytest.mark.parametrize("kind", HOSTILE)
@pytest.mark.parametrize("site", CLI_CASES)
def test_cli_quotes_input_escaped(site, kind, tmp_path, capsys):
    text = HOSTILE[kind]
    out = tmp_path / "out"
    code = main(CLI_CASES[site](text) + ["--out", str(out)])
    captured = capsys.readouterr()
    assert code == 2 and not out.exists() and captured.out == ""
    msg = captured.err.rstrip("\n")
    assert msg.startswith("error: ")
    # argparse quotes some values itself (repr) and lists others bare: either way escaped
    assert msg.isprintable() and len(msg.splitlines()) == 1, repr(msg[:300])
    assert text[:40] not in msg or text[:40].isprintable()
    if text.isprintable() and len(text) <= SHOWN_MAX:
        assert text in msg


def test_cli_message_reaches_a_terminal_as_one_line(cli, tmp_path):
    """The same through a real process: a newline in a --set key."""
    r = cli(["run", "dam_break", "--set", "end_time\nparticle_radius=1", "--out",
             str(tmp_path / "o")])
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "'end_time\\nparticle_radius'" in r.stderr
