"""CLI: bad input exits 2 with one line and writes nothing; run.json provenance."""
import json

import pytest

BAD = [
    (["run", "no_such_scene"], "unknown scene"),
    (["run", "dam_break", "--method", "nope"], "turbulence.method"),
    (["run", "dam_break", "--method", "mp", "--set", "turbulence.relax_factor=0.9"],
     "turbulence.relax_factor: a parameter of velocity_correction, not of the chosen method "
     "micropolar"),
    (["run", "dam_break", "--set", "particle_radius=0"], "particle_radius"),
    (["run", "dam_break", "--set", "particle_radius=-0.1"], "particle_radius"),
    (["run", "dam_break", "--set", "end_time=0"], "end_time"),
    (["run", "dam_break", "--set", "no_such_key=1"], "no_such_key"),
    (["run", "dam_break", "--set", "solver.density_tolerance=abc"], "solver.density_tolerance"),
    (["run", "dam_break", "--set", "fluid_blocks.0.max=[5,1,1]"], "outside its tank"),
    (["run", "dam_break", "--set", "fluid_blocks=[]"], "no fluid"),
    (["run", "dam_break", "--progress-every", "-1"], "--progress-every"),
    (["run", "dam_break", "--progress-every", "nan"], "--progress-every"),
]


@pytest.mark.parametrize("args,needle", BAD)
def test_bad_input_exits_2_and_writes_nothing(cli, tmp_path, args, needle):
    out = tmp_path / "out"
    r = cli(args + ["--out", str(out)])
    assert r.returncode == 2
    lines = [l for l in r.stderr.strip().splitlines() if l]
    assert len(lines) == 1 and needle in lines[0], r.stderr
    assert not out.exists()


def test_help_documents_keys_and_methods(cli):
    r = cli(["--help"])
    assert r.returncode == 0
    for word in ("particle_radius", "end_time", "--set", "none"):
        assert word in r.stdout
    r = cli(["run", "--help"])
    assert r.returncode == 0 and "--threads" in r.stdout and "solver.density_tolerance" in r.stdout


def test_run_json_records_provenance(cli, tmp_path):
    out = tmp_path / "o"
    r = cli(["run", "dam_break", "--set", "scale=ci", "--set", "end_time=0.02", "--out", str(out),
             "--quiet", "--threads", "1"])
    assert r.returncode == 0, r.stderr
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "completed"
    assert meta["config"]["particle_radius"] == 0.03
    assert meta["steps"] > 0 and meta["fluid_particle_steps_per_second"] > 0
    assert set(meta["phase_seconds"]) >= {"neighbors", "density_solve", "divergence_solve"}
    assert meta["versions"]["numba"] and meta["git_commit"] and meta["threads"] == 1
