"""The Snakemake pipeline end to end on the tiny CI study (tests/config/ci.yaml), plus the
study package's pieces that the tiny study cannot reach (renders from frames, the
placeholder path, the surface-roughness measure, config rejection).

The end-to-end run takes about a minute on 2 cores with a warm Numba cache (cold: add the
first compile); a second run must say "Nothing to be done".
"""
import json
import os
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from conftest import (CI_CONFIG, HANG_TIMEOUT, RESUME_CONFIG, RESUME_RUN, SNAKEMAKE, snakemake,
                      uninterrupted_resume_curve, wait_for_checkpoint)

ROOT = Path(__file__).resolve().parents[1]


# measured 2026-12-15: 1 byte-identical; 2 VC enstrophy 2.06 -> 1.33 (falls), MP 2.06 -> 2.06;
# 3 ratio 0.649 (outside [0.667, 1.5]); 4 MP x1.00, VC x0.988, peak window not reached;
# 5 run too short; 7 loss 5.77 % (r = 0.03 m) > 4.06 % (r = 0.04 m) by 0.2 s, the start-up
# settling of the cylinder's caps (before the wall density factor: 2.72 % < 2.76 %, holds)
CI_VERDICTS = {1: "holds", 2: "does not hold", 3: "does not hold", 4: "does not hold",
               5: "not measurable", 7: "does not hold"}


def test_report_is_self_contained_and_shows_figures(study):
    work, _, _ = study
    html = (work / "results" / "ci" / "report" / "index.html").read_text()
    images = re.findall(r'<img [^>]*src="([^"]+)"', html)
    # figures 1, 4, 5, energy and enstrophy grids, profiles, cost, radius
    assert len(images) >= 8
    assert all(src.startswith("data:image/png;base64,") for src in images)
    # links: to an anchor of the report, or to a run's files beside it (results/ci/...)
    ids = set(re.findall(r'id="([^"]+)"', html))
    report_dir = work / "results" / "ci" / "report"
    links = re.findall(r'href="([^"]+)"', html)
    assert [h for h in links if h.startswith("#") and h[1:] not in ids] == []
    outside = [h for h in links if not h.startswith("#")]
    assert outside and all(h.startswith("../") and (report_dir / h).resolve().exists()
                           and (report_dir / h).resolve().is_relative_to(report_dir.parent)
                           for h in outside), [h for h in outside if not (report_dir / h).exists()]
    assert 'href="#claims"' in html and 'href="#provenance"' in html     # the contents
    for claim in range(1, 8):
        assert re.search(rf'<td><a href="#claim-{claim}">{claim}</a></td>', html)
    for word in ("Figure 1", "Figure 4", "Figure 5", "Cost", "VC profile", "Provenance", "ParaView",
                 "missing_methods", "numba"):
        assert word in html


def test_every_figure_a_claim_cites_draws_each_reading_it_is_judged_under(study):
    """A claim that depends on VC's reading of eq. 8 is judged under each reading; every
    figure it cites says (its PNG metadata, or a render's status) that it draws them all, and
    every figure and section it cites is an anchor of the report."""
    from sph.study.figures import read_meta
    from sph.study.plan import RENDER_SCENE
    work = study[0]
    results = work / "results" / "ci"
    claims = json.loads((results / "tables" / "claims.json").read_text())
    html = (results / "report" / "index.html").read_text()
    files = {p.stem: p for p in (results / "figures").glob("*.png")}
    grid = {"grid_enstrophy_dam_break": "enstrophy_dam_break",
            "grid_energy_dam_break": "energy_dam_break"}
    checked = 0
    for c in claims:
        judged = [e["reading"] for e in c["readings"]]
        assert c["figures"] and c["explanation"]
        for key in c["figures"]:
            anchor = key if key == "checks" else f"fig-{key}"
            assert f'id="{anchor}"' in html, (c["id"], key)
            if key == "checks" or not c["by_reading"]:
                continue
            if key in RENDER_SCENE:
                status = json.loads((results / "figures" / f"{key}.json").read_text())
                assert status["readings"] == judged, (c["id"], key, status)
                assert status["status"] == "rendered" or status["reason"]
            else:
                meta = read_meta(files[grid.get(key, key)])
                assert meta["readings"] == judged, (c["id"], key, meta)
                checked += 1
    assert judged == ["restore", "increment"] and checked >= 4


def test_second_run_does_nothing(study):
    _, _, second = study
    assert second.returncode == 0
    assert "Nothing to be done" in second.stdout + second.stderr


OTHER_STUDY = """\
study: other                  # merged over ci.yaml: a second, smaller study in the same folder
scenes:
  - name: dam_break
    overrides: {end_time: 0.1, output_interval: 0.02}
ensemble: {members: 0}
checks:
  resolution: {enabled: false}
  radius: {enabled: false}
tradeoff: {small: {enabled: false}}
extremes: {small: {enabled: false}}
renders: {enabled: false}
"""


def test_two_studies_in_one_folder_leave_each_other_alone(study, tmp_path):
    """A second study (another `study` name, other runs) in the tiny study's folder writes
    only under results/other/ and logs/other/: not one byte or timestamp of the tiny study's
    outputs changes, and the tiny study has still nothing to do afterwards."""
    import hashlib
    work = study[0]

    def snapshot(root):
        return {str(p.relative_to(root)): (hashlib.sha256(p.read_bytes()).hexdigest(),
                                           p.stat().st_mtime_ns)
                for p in sorted(root.rglob("*")) if p.is_file()}

    before = {d: snapshot(work / d / "ci") for d in ("results", "logs")}
    cfg = tmp_path / "other.yaml"
    cfg.write_text(OTHER_STUDY)
    other = snakemake(work, "--cores", "2", "--configfile", str(CI_CONFIG), str(cfg))
    assert other.returncode == 0, other.stdout[-3000:] + other.stderr[-5000:]
    energy = work / "results" / "other" / "runs" / "dam_break" / "none" / "baseline"
    assert (energy / "energy.csv").read_bytes() != \
        (work / "results" / "ci" / "runs" / "dam_break" / "none" / "baseline" /
         "energy.csv").read_bytes()                     # its own run (0.1 s, not 0.2 s)
    assert (work / "results" / "other" / "report" / "index.html").exists()
    assert {d: snapshot(work / d / "ci") for d in ("results", "logs")} == before
    again = snakemake(work, "--cores", "2", "-n", "--configfile", str(CI_CONFIG))
    assert again.returncode == 0 and "Nothing to be done" in again.stdout + again.stderr, \
        again.stdout[-3000:]


def test_tables_and_statuses(study):
    import pandas as pd
    work, _, _ = study
    runs = pd.read_csv(work / "results" / "ci" / "tables" / "runs.csv")
    study_runs = runs[runs["group"] == "study"]
    assert set(study_runs["status"]) <= {"completed", "diverged", "not_run"}
    assert (study_runs["method"] == "none").sum() == 1
    energy = pd.read_csv(work / "results" / "ci" / "tables" / "energy.csv")
    for col in ("scene", "method", "label", "time", "kinetic_energy", "enstrophy"):
        assert col in energy.columns
    claims = json.loads((work / "results" / "ci" / "tables" / "claims.json").read_text())
    assert [c["id"] for c in claims] == list(range(1, 8))
    assert all(c["verdict"] in ("holds", "does not hold", "inconclusive", "not measurable")
               for c in claims)
    # The tiny study's verdicts, pinned: they rest on energy curves that are bitwise
    # reproducible, so only a change of the physics or of a claim's logic moves them (then
    # update this table on purpose). Claim 6 rests on wall-clock timings: not pinned.
    verdicts = {c["id"]: c["verdict"] for c in claims}
    assert {k: v for k, v in verdicts.items() if k != 6} == CI_VERDICTS, \
        {c["id"]: c["evidence"] for c in claims}
    # claim 6 rests on the engine's own turbulence timer: measurable, from that column
    vc = study_runs[study_runs["method"] == "velocity_correction"]
    assert "phase_turbulence_us" in runs.columns and (vc["phase_turbulence_us"] > 0).all()
    assert verdicts[6] in ("holds", "does not hold", "inconclusive") and \
        "turbulence phase" in claims[5]["evidence"] and "CPU time" in claims[5]["evidence"]
    # every claim judged under each reading of eq. 8 the study ran
    assert all([e["reading"] for e in c["readings"]] == ["restore", "increment"] for c in claims)
    # the render rules degraded to placeholders (dam_break writes no frames) or rendered
    for fig in ("figure1", "figure4"):
        status = json.loads((work / "results" / "ci" / "figures" / f"{fig}.json").read_text())
        assert status["status"] in ("rendered", "placeholder")
        assert status["status"] == "rendered" or status["reason"]


def test_ensemble_members_start_perturbed_and_enter_the_claims(study):
    """Each member ran with its own seed and the configured perturbation, its curve differs
    from its seed-0 run's (bytes) by little (the perturbation is 10⁻⁴ d), and the claims
    read it: claim 3's parts span the tiny study's 3 members."""
    import pandas as pd
    work, _, _ = study
    results = work / "results" / "ci"
    runs = pd.read_csv(results / "tables" / "runs.csv")
    members = runs[runs["group"] == "members"]
    assert len(members) == 3 * 3                              # seeds 1-3 × 3 settings
    for row in members.itertuples():
        meta = json.loads((results / row.path / "run.json").read_text())
        seed = int(row.path.rsplit("seed=", 1)[1])
        assert meta["config"]["seed"] == seed > 0 and meta["config"]["perturbation"] == 1e-4
        base = row.path.rsplit("__seed=", 1)[0] if "__seed=" in row.path else \
            row.path.rsplit("/", 1)[0] + "/baseline"
        a = pd.read_csv(results / row.path / "energy.csv")["kinetic_energy"].to_numpy()
        b = pd.read_csv(results / base / "energy.csv")["kinetic_energy"].to_numpy()
        assert len(a) == len(b) and not np.array_equal(a, b), row.path
        assert np.max(np.abs(a - b)) <= 0.05 * np.max(np.abs(b)), row.path
    claims = {c["id"]: c for c in json.loads((results / "tables" / "claims.json").read_text())}
    assert all(p["members"] == 3 for p in claims[3]["parts"]), claims[3]["parts"]
    # Figure 5 draws each compared run's band over its 3 members, from the collected tables;
    # VC's increment reading, which has no members (ensemble.readings), is drawn without one
    import yaml
    from snakemake.utils import update_config
    from sph.study.figures import make_all
    from sph.study.plan import validate_config
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    update_config(cfg, yaml.safe_load(CI_CONFIG.read_text()))
    plan = validate_config(cfg, check=False)
    drawn = make_all(plan, results / "tables" / "energy.csv", results / "tables" / "runs.csv",
                     {"figure5": work / "figure5.png"})["figure5"]
    assert {k: v for k, v in drawn.items() if "increment" not in k} == \
        {"none": 3, "MP ν_t=0.2": 3, "VC α=0.4 (free_vortex, restore)": 3}, drawn
    assert drawn["VC α=0.4 (free_vortex, increment)"] == 0


def test_no_partial_outputs_left(study):
    work, _, _ = study
    left = [p for p in (work / "results" / "ci").rglob("*") if p.name == ".partial"
            or p.name.endswith(".tmp")]
    assert not left


def test_every_run_declares_its_frames(study):
    """frames/ is an output of every simulation job: a run whose scene writes frames (the
    trade-off's Taylor–Green) indexes files that exist, up to its end time; the others (the
    dam break: the renders fall back to placeholders) hold an empty index."""
    work, _, _ = study
    metas = list((work / "results" / "ci").glob("*/**/run.json"))
    assert metas
    with_frames = 0
    for meta in metas:
        index = meta.with_name("frames") / "frames.json"
        frames = json.loads(index.read_text())
        m = json.loads(meta.read_text())
        if m["config"]["frames"]["fps"] > 0:
            with_frames += 1
            assert frames[-1]["time"] == pytest.approx(m["end_time_reached"], abs=1e-12)
            assert all((index.parent / f["fluid"]).is_file() for f in frames)
        else:
            assert frames == [], index
    assert with_frames == 6


def test_the_small_sweeps_answer_in_the_report(study):
    """The tiny trade-off and extremes sweeps (tests/config/ci.yaml): their tables, the
    measures bounded, a diverged run in the stability table, map and sentences."""
    import pandas as pd
    work, _, _ = study
    tables = work / "results" / "ci" / "tables"
    trade = pd.read_csv(tables / "tradeoff_small.csv")
    assert len(trade) == 10 and set(trade["status"]) == {"completed"}
    tg = trade[trade["entry"] == "taylor_green"]
    # an SPH field is neither exact nor unrelated to the exact one
    assert ((tg["velocity_error"] > 0) & (tg["velocity_error"] < 1)).all()
    assert (tg["energy_error"] < 1).all()
    # the turbulent answer over its first 2 s: scored on the 1 s windows centred in [0.5, 1.5] s,
    # far from the DNS (SSPH and VC at 16³: 0.62 and 1.2 of the DNS's peak, measured)
    box = trade[trade["entry"] == "taylor_green_3d"]
    assert len(box) == 2 and (box["dissipation_error"] > 0.1).all()
    assert box["peak_time"].between(0.5 - 1e-9, 1.5 + 1e-9).all()
    assert box["spectral_slope"].notna().all()
    # every frame's spectrum (0, 1 and 2 s) of both runs, each holding the box's energy
    spectra = pd.read_csv(tables / "tradeoff_small_spectra.csv")
    assert set(spectra["path"]) == set(box["path"])
    times = {path: sorted(rows["time"].unique()) for path, rows in spectra.groupby("path")}
    assert all(np.allclose(t, [0.0, 1.0, 2.0], rtol=0, atol=1e-9) for t in times.values()), times
    # Σ E Δk (Δk = 1 1/m): U²/8 on the start's lattice, then decaying frame by frame
    total = spectra.groupby(["path", "time"])["energy"].sum().unstack("time")
    first, mid, last = (total[c] for c in total.columns)
    assert ((first - 0.125).abs() < 1.25e-4).all(), total
    assert ((mid < first) & (last < mid)).all(), total
    db = trade[trade["entry"] == "dam_break"]
    assert (db["reference"] == "(this run)").sum() == 1       # the finest none run
    assert db["energy_error"].notna().sum() == 3
    ext = pd.read_csv(tables / "extremes_small.csv")
    assert len(ext) == 4
    big = ext["fixed_time_step"] == 0.05
    assert (ext[big]["status"] == "diverged").all() and ext[big]["reason"].str.len().min() > 0
    assert (ext[~big]["status"] == "completed").all()
    assert (ext[~big & (ext["method"] == "none")]["late_energy_ratio"] == 1.0).all()
    # the CFL rule held the finished runs near their factor (0.5); within a step the speed
    # may still rise (measured on the full sweep at 0.5: 0.51)
    assert ((ext[~big]["max_cfl"] > 0.1) & (ext[~big]["max_cfl"] <= 1.0)).all()
    mp = json.loads((tables / "mp_step_limit.json").read_text())
    assert 0.4 < mp["curl_max_r"] < 0.7
    html = (work / "results" / "ci" / "report" / "index.html").read_text()
    for section in ("Speed and accuracy", "Stability", "Pareto front", "linear estimate"):
        assert section in html
    assert html.count('alt="tradeoff_small') == 3 and html.count('alt="extremes_small') == 1
    assert "No none run reaches the DNS peak of −dE/dt (value and time within 10%)" in html
    assert "fixed_time_step = 0.05 (at" in html           # the diverged settings are named


def test_stopped_simulation_job_resumes_from_its_checkpoint(tmp_path):
    """Ctrl-C (SIGINT to Snakemake's process group) midway through a simulation job; the next
    `snakemake` continues that job from its checkpoint and writes the uninterrupted curve."""
    import signal
    cfg = tmp_path / "resume.yaml"
    cfg.write_text(RESUME_CONFIG)
    run = RESUME_RUN
    target = f"results/ci/{run}/energy.csv"
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    cfgs = ["--configfile", str(CI_CONFIG), str(cfg)]
    cmd = SNAKEMAKE + ["--directory", str(tmp_path), target, "--cores", "1", *cfgs]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
                            start_new_session=True)
    ckpt = tmp_path / "results" / "ci" / run / ".partial" / "checkpoint.npz"
    # stopped as soon as its first checkpoint (after step 1) is on disk
    assert wait_for_checkpoint(proc, ckpt), "the job ended before it could be stopped"
    os.killpg(proc.pid, signal.SIGINT)
    proc.wait(timeout=HANG_TIMEOUT)
    assert ckpt.exists() and not (tmp_path / target).exists()
    again = snakemake(tmp_path, target, "--cores", "1", *cfgs)
    assert again.returncode == 0, again.stderr[-3000:]
    log = (tmp_path / "logs" / "ci" / "simulate" / f"{run}.log").read_text()
    assert "resuming from its checkpoint" in log
    meta = json.loads((tmp_path / "results" / "ci" / run / "run.json").read_text())
    assert meta["resumed"] == 1 and meta["status"] == "completed"
    assert (tmp_path / target).read_bytes() == uninterrupted_resume_curve(tmp_path / "ref")


@pytest.mark.parametrize("args, key", [
    (["--config", "bogus_key=1"], "bogus_key"),
    (["--config", "threads=0"], "threads"),
    (["--config", "missing_methods=maybe"], "missing_methods"),
])
def test_bad_config_stops_before_any_job(tmp_path, args, key):
    res = snakemake(tmp_path, "--cores", "1", "-n", "--configfile", str(CI_CONFIG), *args,
                    timeout=HANG_TIMEOUT)
    assert res.returncode != 0
    assert key in res.stdout + res.stderr
    assert not (tmp_path / "results").exists()


def test_bad_scene_key_names_the_config_entry(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("scenes:\n  - name: dam_break\n    overrides: {end_tme: 0.1}\n")
    res = snakemake(tmp_path, "--cores", "1", "-n", "--configfile", str(CI_CONFIG),
                    "--configfile", str(bad), timeout=HANG_TIMEOUT)
    out = res.stdout + res.stderr
    assert res.returncode != 0
    assert "end_tme" in out and "scenes.0" in out


# --- pieces, in process ----------------------------------------------------------------------

def _plan():
    import yaml
    from snakemake.utils import update_config
    from sph.study.plan import validate_config
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    update_config(cfg, yaml.safe_load(CI_CONFIG.read_text()))     # as snakemake merges them
    return validate_config(cfg, check=False)                       # as the workflow validates


def _fake_run(run_dir, times, status="completed"):
    """A finished run directory with synthetic frames (fluid points + a solid cube)."""
    import pyvista as pv
    rng = np.random.default_rng(len(str(run_dir)))
    frames = Path(run_dir) / "frames"
    frames.mkdir(parents=True)
    index = []
    for k, t in enumerate(times):
        pts = rng.random((500, 3)) * [2.0, 0.6, 1.0]
        fluid = pv.PolyData(pts)
        fluid.point_data["speed"] = pts[:, 0] * (1 + t)
        fluid.save(frames / f"fluid_{k}.vtp")
        pv.Cube(center=(1.0, 0.8, 0.5), x_length=0.3, y_length=0.3,
                z_length=0.3).save(frames / f"solids_{k}.vtp")
        index.append({"time": t, "fluid": f"fluid_{k}.vtp", "solids": f"solids_{k}.vtp"})
    (frames / "frames.json").write_text(json.dumps(index))
    (Path(run_dir) / "run.json").write_text(json.dumps({"status": status}))


def _render_fake_runs(tmp_path, which, meta=None):
    """(plan, status): render `which` from fake runs of the ci plan (meta: their run.json)."""
    from sph.study import render
    ok, reason = render.probe()
    if not ok:
        pytest.skip(f"off-screen rendering unavailable here: {reason}")
    plan = _plan()
    for run in plan.study("dam_break"):
        _fake_run(tmp_path / run.path, [0.0, 0.1, 0.2])
        if meta:
            (tmp_path / run.path / "run.json").write_text(json.dumps(meta))
    status = render.render_figure(which, plan, tmp_path, tmp_path / f"{which}.png",
                                  tmp_path / f"{which}.json", theme=ROOT / "reports" /
                                  "pyvista_theme.yaml")
    assert status["status"] == "rendered", status
    return plan, status


def test_render_from_frames(tmp_path):
    plan, status = _render_fake_runs(tmp_path, "figure4")
    # SSPH, MP and VC under each of the ci study's two readings of eq. 8
    assert status["readings"] == ["restore", "increment"]
    assert status["panels"] == 4 * len(plan.config["renders"]["figure4_times"])
    import matplotlib.image as mpimg
    img = mpimg.imread(tmp_path / "figure4.png")
    assert img.shape[0] > 200 and img.std() > 0.05   # not a blank page


def test_fluid_surface_encloses_the_water_and_drops_lone_droplets():
    """The surface of a block of lattice particles (spacing d, one particle per d³) encloses
    the block's volume to within a tenth, and a droplet far from it adds no surface."""
    from sph.study.render import fluid_surface
    d = 0.1
    g = (np.arange(12) + 0.5) * d
    block = np.array([[x, y, z] for x in g for y in g[:8] for z in g])
    drop = np.array([[0.6, 2.5, 0.6]])
    surf = fluid_surface(np.concatenate([block, drop]), d)
    assert surf is not None and surf.n_cells > 0
    assert surf.volume == pytest.approx(1.2 * 0.8 * 1.2, rel=0.1)
    assert surf.bounds[3] < 0.8 + 2 * d                       # nothing near the droplet
    assert fluid_surface(drop, d) is None


def test_surface_figure_from_frames(tmp_path):
    """The surface and vorticity figure: one row per compared run, two panels each."""
    _, status = _render_fake_runs(tmp_path, "surface_blocks",
                                  {"status": "completed", "config": {"particle_radius": 0.05}})
    assert status["panels"] == 2 * 4 and status["readings"] == ["restore", "increment"]
    import matplotlib.image as mpimg
    img = mpimg.imread(tmp_path / "surface_blocks.png")
    assert img.shape[0] > 300 and img.std() > 0.05


def test_render_degrades_when_vtk_crashes(tmp_path, monkeypatch):
    from sph.study import render
    plan = _plan()
    for run in plan.study("dam_break"):
        _fake_run(tmp_path / run.path, [0.1])
    # what a missing EGL/Mesa does to VTK: the process dies with SIGSEGV
    monkeypatch.setattr(render, "PROBE_CODE", "import os, signal; os.kill(os.getpid(), "
                                              "signal.SIGSEGV)")
    status = render.render_figure("figure1", plan, tmp_path, tmp_path / "f1.png",
                                  tmp_path / "f1.json")
    assert status["status"] == "placeholder"
    assert "SIGSEGV" in status["reason"]
    assert (tmp_path / "f1.png").stat().st_size > 1000
    assert json.loads((tmp_path / "f1.json").read_text())["reason"] == status["reason"]


def test_render_placeholder_without_frames(tmp_path):
    from sph.study import render
    plan = _plan()
    status = render.render_figure("figure1", plan, tmp_path, tmp_path / "f1.png",
                                  tmp_path / "f1.json")
    assert status["status"] == "placeholder" and "did not finish" in status["reason"]


def naive_roughness(points, cell):
    """Column tops by a Python loop; RMS about the 8-neighbour mean where all 8 exist."""
    ij = np.floor((points[:, [0, 2]] - points[:, [0, 2]].min(axis=0)) / cell).astype(int)
    top = {}
    for (i, j), y in zip(map(tuple, ij), points[:, 1]):
        top[(i, j)] = max(top.get((i, j), -np.inf), y)
    dev = []
    for (i, j), y in top.items():
        nb = [top.get((i + a, j + b)) for a in (-1, 0, 1) for b in (-1, 0, 1) if (a, b) != (0, 0)]
        if all(v is not None for v in nb):
            dev.append(y - np.mean(nb))
    return float(np.sqrt(np.mean(np.square(dev)))) if dev else float("nan"), len(dev)


def test_surface_roughness_matches_naive():
    from sph.study.collect import surface_roughness
    rng = np.random.default_rng(3)
    x = rng.random((4000, 3)) * [1.0, 0.3, 1.0]
    x[:, 1] += 0.05 * np.sin(12 * x[:, 0])
    r, n = surface_roughness(x, 0.08, up=1)
    r0, n0 = naive_roughness(x, 0.08)
    assert n == n0 and n > 0
    assert r == pytest.approx(r0, rel=1e-12)
    flat = np.array([[i * 0.1, 0.5, j * 0.1] for i in range(10) for j in range(10)])
    assert surface_roughness(flat, 0.1)[0] == pytest.approx(0.0, abs=1e-15)


def test_surface_roughness_ignores_spray_and_the_fluid_on_the_walls():
    """A flat pool (5 layers, spacing 0.1 m, 2 × 2 particles per column) is smooth, however
    much spray flies above it and however high the fluid climbs the walls, once the measure
    skips stacks of fewer than 4 particles above a gap and the columns next to the walls;
    without those options the same points read as rough."""
    from sph.study.collect import surface_region, surface_roughness
    d = 0.1
    g = np.arange(0.05, 2.0, d)
    pool = np.array([[x, y, z] for x in g for z in g for y in np.arange(5) * d])
    spray = np.array([[0.55, 1.5, 0.55], [1.05, 1.2, 1.45], [1.35, 2.0, 0.75]])
    sheet = np.array([[x, y, z] for x in g for z in (0.05, 0.15) for y in np.arange(5, 15) * d])
    pts = np.concatenate([pool, spray, sheet])
    cfg = {"boundaries": [{"type": "box_walls", "min": [0.0, 0.0, 0.0], "max": [2.0, 3.0, 2.0]}]}
    region = surface_region(cfg, 1, 2 * d)
    r, n = surface_roughness(pts, 2 * d, up=1, gap=2 * d, min_stack=4, inside=region)
    assert n > 0 and r == pytest.approx(0.0, abs=1e-12)
    assert surface_roughness(pts, 2 * d, up=1)[0] > 0.05
    bumpy = pool + np.where(pool[:, [1]] == 4 * d, [0, 1, 0], 0) * \
        0.03 * np.sin(7 * pool[:, [0]])             # a wavy top layer reads as rough again
    assert surface_roughness(bumpy, 2 * d, up=1, gap=2 * d, min_stack=4, inside=region)[0] > 0.001


# default: 2 scenes × (none + 3 VC × 2 readings + 3 MP) + the literal profile + MP without
# wall terms = 22 study runs; 5 ensemble members of each setting the claims read under the
# restore reading (tunnel: none + 3 VC + 3 MP; blocks: none + VC + MP) = 50; those settings
# under both readings at the other resolution (tunnel 10, blocks 4) = 14; + 3 identity + 3
# radius runs = 92. paper: the paper's experiments, 2 scenes × (none + 3 VC in one reading +
# 3 MP) + the literal profile = 15, no members, 7 + 3 at the default scale, + 3 + 3 = 31.
# Both add the small trade-off sweep, (none + 2 VC × 2 starts of ω + MP) × (2 + 1) settings
# on Taylor–Green and on the cylinder, (none + 2 VC + MP) × (1 + 1) on the column at rest,
# (none + 2 VC starts of ω + MP) × (2 + 1) on the 3-D Taylor–Green vortex = 56, and the small
# extremes, (none + 8 VC + 2 MP) × 2 CFL factors = 22.
@pytest.mark.parametrize("configfile, simulations", [(None, 170), ("config/paper.yaml", 109)])
def test_default_and_paper_studies_plan(tmp_path, configfile, simulations):
    args = ["--cores", "2", "-n"] + (["--configfile", str(ROOT / configfile)] if configfile else [])
    res = snakemake(tmp_path, *args)
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-3000:]
    assert re.search(rf"simulate\s+{simulations}\b", out)


# --- the claims, on synthetic curves ------------------------------------------------------

def _blocks_plan():
    import yaml
    from snakemake.utils import update_config
    from sph.study.plan import validate_config
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    update_config(cfg, {"scenes": [{"name": "falling_blocks"}], "extra_runs": [],
                        "ensemble": {"members": 0},
                        "checks": {"identity": {"enabled": False}, "resolution": {"enabled": False},
                                   "radius": {"enabled": False}}})
    return validate_config(cfg, check=False)


def _tables(plan, curves, phases=None):
    """energy/runs tables for the plan's study runs: curves[method](t) -> E_kin."""
    import pandas as pd
    t = np.arange(0.0, 4.0001, 0.02)
    energy, runs = [], []
    for run in plan.study():
        e = curves[run.method](t)
        energy.append(pd.DataFrame({"path": run.path, "time": t, "kinetic_energy": e,
                                    "enstrophy": e, "n_fluid": 1000}))
        ph = (phases or {}).get(run.method, {"phase_turbulence_us": 1.0,
                                              "phase_density_solve_us": 9.0})
        runs.append({"group": "study", "scene": run.scene, "method": run.method,
                     "path": run.path, "status": "completed", "particle_radius": 0.1,
                     "density0": 1000.0, "end_time": 4.0, "end_time_reached": 4.0,
                     "us_per_particle_step": sum(ph.values()), "steps": 1000,
                     "loop_cpu_seconds": 10.0, **ph})
    return pd.concat(energy, ignore_index=True), pd.DataFrame(runs)


def test_claims_4_5_hold_on_paper_like_curves(tmp_path):
    import pandas as pd
    from sph.study.claims import evaluate
    plan = _blocks_plan()
    bump = lambda t, h: h * np.exp(-((t - 1.6) / 0.3) ** 2)
    curves = {"none": lambda t: bump(t, 1.0) + 0.01,
              "velocity_correction": lambda t: bump(t, 2.0) + 0.012,
              "micropolar": lambda t: bump(t, 1.2) + 0.2 + 0.01 * t}
    energy, runs = _tables(plan, curves)
    claims = {c["id"]: c for c in evaluate(plan, energy, runs, pd.DataFrame(), tmp_path)}
    assert claims[4]["verdict"] == "holds", claims[4]["evidence"]
    assert claims[5]["verdict"] == "holds", claims[5]["evidence"]


def test_claims_4_5_fail_when_vc_keeps_moving(tmp_path):
    import pandas as pd
    from sph.study.claims import evaluate
    plan = _blocks_plan()
    curves = {"none": lambda t: np.exp(-t), "velocity_correction": lambda t: 0.5 + 0 * t,
              "micropolar": lambda t: 0.5 * np.exp(-t)}
    energy, runs = _tables(plan, curves)
    claims = {c["id"]: c for c in evaluate(plan, energy, runs, pd.DataFrame(), tmp_path)}
    assert claims[4]["verdict"] == "does not hold"   # MP below SSPH, VC peak at t = 0
    assert claims[5]["verdict"] == "does not hold"   # VC stays in motion
    # claim 6 cost: VC's turbulence phase 1.5 µs of a 10 µs step vs SSPH's 1.0 → ~6 %
    phases = {"none": {"phase_turbulence_us": 1.0, "phase_density_solve_us": 9.0},
              "velocity_correction": {"phase_turbulence_us": 1.5, "phase_density_solve_us": 9.0},
              "micropolar": {"phase_turbulence_us": 3.0, "phase_density_solve_us": 9.0}}
    energy, runs = _tables(plan, curves, phases)
    c6 = [c for c in evaluate(plan, energy, runs, pd.DataFrame(), tmp_path) if c["id"] == 6][0]
    assert c6["verdict"] == "holds", c6["evidence"]
    assert "5.56 %" in c6["evidence"]   # 1.5/9 − 1/9


FOURTH_METHOD = '''\
"""A throwaway fourth method for the registry test: v -= beta*v once per step."""
from sph.schema import Key
from sph.turbulence import register
from sph.turbulence.base import TurbulenceModel


class VelocityDamping(TurbulenceModel):
    name = "velocity_damping"
    aliases = ("vd",)
    label = "VD"
    primary = "damping"
    symbol = "β"
    color = "#2ca02c"
    PARAMS = {"damping": Key("float", 0.0, "fraction of v removed per step", lo=0.0, hi=1.0)}

    def __init__(self, params, capacity):
        super().__init__(params, capacity)
        self.damping = float(params["damping"])

    def apply(self, st):
        st.v[:st.n] *= 1.0 - self.damping


register(VelocityDamping)
'''


def test_a_fourth_method_is_one_module_and_one_registration(tmp_path):
    """A method registered in a test-only module (and nowhere else) goes through the whole
    tiny study: planned with its identity run, simulated, in the tables, claims 1, 2 and 6,
    Figure 4's panels and the report, with its own label and symbol."""
    import pandas as pd
    import yaml
    (tmp_path / "vd_method.py").write_text(FOURTH_METHOD)
    cfg = yaml.safe_load(CI_CONFIG.read_text())
    cfg["grid"].append({"method": "velocity_damping", "params": {"damping": [0.02]}})
    cfg["figures"]["compare"] = {"velocity_damping": {"damping": 0.02}}
    cfg["extra_runs"] = []
    cfg["checks"]["radius"]["enabled"] = False
    cfg["tradeoff"]["small"]["enabled"] = False       # the sweeps do not read the method
    cfg["extremes"]["small"]["enabled"] = False
    (tmp_path / "vd.yaml").write_text(yaml.safe_dump(cfg))
    env = dict(os.environ, SPH_PLUGINS="vd_method",
               PYTHONPATH=os.pathsep.join([str(ROOT), str(tmp_path),
                                           os.environ.get("PYTHONPATH", "")]))
    work = tmp_path / "work"
    res = subprocess.run(SNAKEMAKE + ["--directory", str(work), "--cores", "2", "--configfile",
                                      str(CI_CONFIG), str(tmp_path / "vd.yaml")],
                         capture_output=True, text=True, env=env, timeout=HANG_TIMEOUT)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-5000:]
    runs = pd.read_csv(work / "results" / "ci" / "tables" / "runs.csv")
    vd = runs[runs["method"] == "velocity_damping"]
    assert set(vd["group"]) == {"study", "members", "coarse", "identity"}
    assert (vd["status"] == "completed").all()
    assert "VD β=0.02" in set(vd["label"])
    energy = pd.read_csv(work / "results" / "ci" / "tables" / "energy.csv")
    ke = energy[(energy["label"] == "VD β=0.02")
                & (energy["group"] == "study")]["kinetic_energy"].to_numpy()
    ke0 = energy[(energy["method"] == "none") & (energy["scene"] == "dam_break")
                 & (energy["group"] == "study")]["kinetic_energy"].to_numpy()
    assert len(ke) == len(ke0) and ke[-1] < ke0[-1]           # damping removes energy
    claims = json.loads((work / "results" / "ci" / "tables" / "claims.json").read_text())
    claims = {c["id"]: c for c in claims}
    assert any(p["name"] == "VD β = 0" and p["verdict"] == "holds" for p in claims[1]["parts"]), \
        claims[1]
    assert any(p["name"].startswith("VD") for p in claims[2]["parts"]), claims[2]
    assert "VD adds" in claims[6]["evidence"]
    html = (work / "results" / "ci" / "report" / "index.html").read_text()
    assert "VD β=0.02" in html and "VD β = 0" in html
    from PIL import Image                 # the grid figures have one panel per swept method
    for name in ("energy_dam_break.png", "enstrophy_dam_break.png"):
        width, _ = Image.open(work / "results" / "ci" / "figures" / name).size
        png = work / "results" / "ci" / "figures" / name
        assert width >= 3 * 3.8 * 60 * 0.95, (png.name, width)
