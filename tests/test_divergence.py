"""A run that blows up is a finished run: exit 0, run.json status "diverged" with the reason
and the time reached, the energy curve up to it, and a last frame at that time.

`python -m sph run` in a subprocess (as tests/test_cli.py) on the ci dam break (4096
particles): with a huge fixed time step (0.2 s or 0.05 s: the fluid jumps through the floor
and leaves the domain the solids bound, after 1 or 4 steps), and with a speed bound the
falling water passes within 0.05 s. Each takes a few seconds.
"""
import csv
import json

import pytest

CASES = {
    "huge_fixed_time_step": ["--set", "fixed_time_step=0.2", "--set", "end_time=10",
                             "--set", "frames.fps=5"],
    "through_the_floor": ["--set", "fixed_time_step=0.05", "--set", "end_time=2",
                          "--set", "frames.fps=20"],
    "speed_bound": ["--set", "speed_limit=0.5", "--set", "end_time=1", "--set", "frames.fps=50"],
}


@pytest.mark.parametrize("case", list(CASES))
def test_diverged_run_is_recorded(cli, tmp_path, case):
    out = tmp_path / "out"
    r = cli(["run", "dam_break", "--set", "scale=ci", *CASES[case], "--out", str(out),
             "--threads", "1", "--quiet"])
    assert r.returncode == 0, r.stderr
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "diverged"
    assert isinstance(meta["reason"], str) and meta["reason"].strip()
    t = meta["end_time_reached"]
    end = meta["config"]["end_time"]
    assert 0 < t < end
    if case == "through_the_floor":
        assert "fluid left the domain" in meta["reason"]

    with open(out / "energy.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) >= 1
    times = [float(row["time"]) for row in rows]
    assert times[0] == 0.0 and max(times) <= t + 1e-12
    assert times == sorted(set(times))                 # no row written twice

    assert meta["config"]["frames"]["fps"] > 0
    frames = json.loads((out / "frames" / "frames.json").read_text())
    assert frames, "no frame written"
    assert len({f["time"] for f in frames}) == len(frames)
    last = frames[-1]
    assert last["time"] == pytest.approx(t, rel=0, abs=1e-12)
    assert (out / "frames" / last["fluid"]).is_file()
    # the frame carries the velocity vector; its magnitude is the speed array, and at the
    # speed-bound stop the fastest particle is past the bound
    import numpy as np
    import pyvista as pv
    mesh = pv.read(str(out / "frames" / last["fluid"]))
    v = np.asarray(mesh.point_data["velocity"])
    assert v.shape == (mesh.n_points, 3)
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), mesh.point_data["speed"], rtol=1e-6)
    if case == "speed_bound":
        assert np.linalg.norm(v, axis=1).max() > 0.5
