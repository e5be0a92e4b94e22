"""Malformed inputs and what the engine says about them (each refused in one line).

Each scene/CLI case runs through the CLI entry point in process, `sph.cli.main([...])`,
with stderr captured and `--out` pointing into a fresh temporary directory; a case passes
when it exits 2 with one non-empty line on stderr and leaves that directory empty (nothing
written). Each workflow-config case runs through `sph.study.plan.validate_config` (the
Snakefile's check before any job: config schema, NaN/inf, every run's scene) on the default
config/config.yaml with the case merged over it as `--configfile` would; it passes when it
raises a one-line ConfigError. With `--snakemake` the config cases also run as
`snakemake -n --configfile CASE` in a temporary directory, to show the real exit status.

    python benchmarks/malformed_inputs.py [--snakemake]

prints a Markdown table | input | exit status | message | and writes it to
benchmarks/results/malformed_inputs.md. Exit status 1 if any case did not pass.
"""
import argparse
import contextlib
import copy
import io
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from sph.outputs import atomic_write_text, results_header  # noqa: E402

# (label, CLI arguments after `run`; --out DIR is appended)
CLI_CASES = [
    ("unknown method", ["dam_break", "--method", "nope"]),
    ("α = 1.5", ["dam_break", "--method", "vc", "--set", "turbulence.relax_factor=1.5"]),
    ("α = -0.1", ["dam_break", "--method", "vc", "--set", "turbulence.relax_factor=-0.1"]),
    ("VC's α given to MP", ["dam_break", "--method", "mp", "--set", "turbulence.relax_factor=0.9"]),
    ("negative ν_t", ["dam_break", "--method", "mp",
                      "--set", "turbulence.transfer_coefficient=-0.2"]),
    ("particle_radius = 0", ["dam_break", "--set", "particle_radius=0"]),
    ("particle_radius = -0.01", ["dam_break", "--set", "particle_radius=-0.01"]),
    ("particle_radius = 0.0005 (a typo: ~10⁹ particles)",
     ["dam_break", "--set", "particle_radius=0.0005"]),
    ("fluid block outside its tank", ["dam_break", "--set", "fluid_blocks.0.max=[5,1,1]"]),
    ("end_time = 0", ["dam_break", "--set", "end_time=0"]),
    ("end_time = .inf", ["dam_break", "--set", "end_time=.inf"]),
    ("output_interval = 0", ["dam_break", "--set", "output_interval=0"]),
    ("unknown scene key", ["dam_break", "--set", "no_such_key=1"]),
    ("unknown nested key", ["dam_break", "--set", "solver.no_such_key=1"]),
    ("wrong type (string for a float)", ["dam_break", "--set", "viscosity=abc"]),
    ("wrong type (gravity of 2 numbers)", ["dam_break", "--set", "gravity=[0,-9.81]"]),
    ("unknown scene name", ["no_such_scene"]),
    ("emitter capacity exceeded (end_time = 1e5 s on the tunnel)",
     ["hemisphere_tunnel", "--set", "end_time=1e5"]),
    ("scene with no fluid (fluid_blocks = [])", ["dam_break", "--set", "fluid_blocks=[]"]),
    ("scene whose fluid is all removed (removal box elsewhere)",
     ["dam_break", "--set", "removal_box.enabled=true", "--set", "removal_box.min=[5,5,5]",
      "--set", "removal_box.max=[6,6,6]"]),
    ("min_time_step > max_time_step", ["dam_break", "--set", "min_time_step=0.01"]),
    ("unknown scale preset", ["dam_break", "--set", "scale=huge"]),
    ("--set without =", ["dam_break", "--set", "end_time"]),
    ("--threads 0", ["dam_break", "--threads", "0"]),
    ("--threads abc", ["dam_break", "--threads", "abc"]),
    ("--checkpoint-every -1", ["dam_break", "--checkpoint-every", "-1"]),
    ("--progress-every nan", ["dam_break", "--progress-every", "nan"]),
    ("negative fixed_time_step", ["dam_break", "--set", "fixed_time_step=-0.001"]),
]

# (label, overlay merged over config/config.yaml as a --configfile would be)
_VC = {"method": "velocity_correction", "params": {"relax_factor": [0.2, 0.4, 0.6],
                                                    "profile": ["free_vortex"]}}
_MP = {"method": "micropolar", "params": {"transfer_coefficient": [0.2, 0.4, 0.6]}}


def _grid(vc=None, mp=None):
    out = [copy.deepcopy(_VC), copy.deepcopy(_MP)]
    if vc is not None:
        out[0]["params"]["relax_factor"] = vc
    if mp is not None:
        out[1]["params"]["transfer_coefficient"] = mp
    return {"grid": out}


CONFIG_CASES = [
    ("α grid value 1.5", _grid(vc=[0.2, 1.5])),
    ("α grid value NaN", _grid(vc=[float("nan")])),
    ("empty α grid", _grid(vc=[])),
    ("ν_t grid value -0.2", _grid(mp=[-0.2, 0.2])),
    ("unknown top-level key", {"bogus_key": 1}),
    ("threads 0", {"threads": 0}),
    ("threads 'two'", {"threads": "two"}),
    ("unknown scene in scenes", {"scenes": [{"name": "no_such_scene"}]}),
    ("unknown scene key in a scene's overrides",
     {"scenes": [{"name": "falling_blocks", "overrides": {"end_tme": 1.0}}]}),
    ("checks.radius.radii with a 0", {"checks": {"radius": {"radii": [0.04, 0.0]}}}),
    ("checkpoint_minutes -1", {"checkpoint_minutes": -1}),
]


def run_cli_case(args):
    """(exit status, stderr lines, files left in the temp dir) of `sph.cli.main`."""
    from sph.cli import main
    with tempfile.TemporaryDirectory() as tmp:
        err, out = io.StringIO(), io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            try:
                rc = main(["run", *args, "--out", str(Path(tmp) / "out"), "--quiet"])
            except SystemExit as e:
                rc = e.code
            except Exception as e:   # a traceback is a bug: show it as such
                rc = f"exception {e.__class__.__name__}"
                print(f"{e.__class__.__name__}: {e}", file=err)
        left = sorted(str(p.relative_to(tmp)) for p in Path(tmp).rglob("*"))
    lines = [l for l in err.getvalue().splitlines() if l.strip()]
    return rc, lines, left


def run_config_case(overlay):
    """('ConfigError' or the exception / 'accepted', message) of validate_config."""
    import yaml
    from snakemake.utils import update_config
    from sph.schema import ConfigError
    from sph.study.plan import validate_config
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    update_config(cfg, copy.deepcopy(overlay))
    try:
        validate_config(cfg)
    except ConfigError as e:
        return "ConfigError", str(e)
    except Exception as e:
        return f"exception {e.__class__.__name__}", str(e)
    return "accepted", ""


def run_snakemake_case(overlay):
    """Exit status and the `config: ...` line of `snakemake -n` with the overlay."""
    import yaml
    with tempfile.TemporaryDirectory() as tmp:
        cf = Path(tmp) / "case.yaml"
        cf.write_text(yaml.safe_dump(overlay))
        env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
        r = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"),
                            "--directory", tmp, "--cores", "1", "-n", "--configfile", str(cf)],
                           capture_output=True, text=True, env=env, timeout=300)
        wrote = (Path(tmp) / "results").exists()
    msg = next((l for l in (r.stdout + r.stderr).splitlines() if l.startswith("config: ")), "")
    return r.returncode, msg, wrote


def cell(text):
    return str(text).replace("|", "\\|")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--snakemake", action="store_true",
                   help="also run each config case as `snakemake -n` (a few seconds each)")
    p.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "malformed_inputs.md"))
    a = p.parse_args(argv)
    header = results_header("Malformed inputs and what the engine says about them",
                            [__file__] + (argv if argv is not None else sys.argv[1:]))
    rows, failed = [], []
    for label, args in CLI_CASES:
        rc, lines, left = run_cli_case(args)
        ok = rc == 2 and len(lines) == 1 and not left
        if not ok:
            failed.append(label)
        msg = " / ".join(lines) + ("" if not left else f" — WROTE {', '.join(left)}")
        shown = " ".join(args)
        rows.append((f"{label}: `run {shown}`", f"{rc}" + ("" if ok else " ✗"), msg))
        print(f"{label:60s} {rc}", file=sys.stderr, flush=True)
    for label, overlay in CONFIG_CASES:
        kind, msg = run_config_case(overlay)
        ok = kind == "ConfigError" and msg.strip() and "\n" not in msg
        status = kind
        if a.snakemake:
            rc, smk_msg, wrote = run_snakemake_case(overlay)
            status += f"; snakemake -n exit {rc}"
            ok = ok and rc != 0 and not wrote and smk_msg == f"config: {msg}"
        if not ok:
            failed.append(label)
        rows.append((f"workflow config: {label}", status + ("" if ok else " ✗"), msg))
        print(f"{label:60s} {status}", file=sys.stderr, flush=True)
    lines = header + [
        "Scene/CLI rows: `sph.cli.main` in "
        "process, `--out` in an empty temp dir; each must exit 2 with one line on stderr and "
        "leave the temp dir empty. Workflow-config rows: `sph.study.plan.validate_config` "
        "(what workflows/rules/common.smk runs before any job; snakemake reports it as "
        "`WorkflowError: config: <message>`), the case merged over config/config.yaml. "
        f"{len(rows) - len(failed)} of {len(rows)} cases pass"
        + (f"; failing (✗): {', '.join(failed)}" if failed else "") + ".", "",
        "| input | exit status | message |", "|---|---|---|"]
    lines += [f"| {cell(i)} | {cell(s)} | {cell(m)} |" for i, s, m in rows]
    text = "\n".join(lines) + "\n"
    print(text)
    atomic_write_text(a.out, text)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
