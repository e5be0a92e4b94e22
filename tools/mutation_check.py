"""Plant realistic bugs one at a time in a scratch copy of the repository and report which
test (other than the stored energy curves) catches each. Run on demand, not in CI:

    .venv/bin/python tools/mutation_check.py                 # every mutation (~1 h on 2 cores)
    .venv/bin/python tools/mutation_check.py --only vc_sign,enstrophy_doubled
    .venv/bin/python tools/mutation_check.py --list

Each mutation is an exact text replacement in one source file of the committed tree (HEAD:
commit what you want checked). It must match as often as stated, so a refactor that moves the
code makes the tool fail loudly rather than test nothing. The scratch copy gets its own
Numba cache, so no compiled code of the unmutated sources is reused. pytest runs with -x over the suite minus tests/test_regression_energy.py
(the stored curves), the expected catcher first: the first failing test is the one reported. The table is printed and
written to benchmarks/results/mutations.md.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

# name, file, old text, new text, how often old occurs, what the bug is
MUTATIONS = [
    ("divergence_solve_skipped", "sph/solvers/dfsph.py",
     '    div_current: st.div already holds Dρ̂/Dt of this v (compute_factors with_divergence)."""\n',
     '    div_current: st.div already holds Dρ̂/Dt of this v (compute_factors with_divergence)."""\n'
     '    return 0, 0.0, 0.0\n', 1, "the divergence-free solve returns at once",
     "tests/test_solvers.py::test_divergence_solve_removes_the_velocity_divergence"),
    ("enstrophy_doubled", "sph/diagnostics.py",
     "ens[i] = 0.5 * mass *", "ens[i] = 1.0 * mass *", 1, "enstrophy doubled in the diagnostics",
     "tests/test_diagnostics.py"),
    ("viscosity_x0.8", "sph/solvers/forces.py",
     "c = 10.0 * nu", "c = 8.0 * nu", 1, "viscosity × 0.8",
     "tests/test_validation.py::test_taylor_green_viscous_decay_is_pinned"),
    ("viscosity_x1.2", "sph/solvers/forces.py",
     "c = 10.0 * nu", "c = 12.0 * nu", 1, "viscosity × 1.2",
     "tests/test_validation.py::test_taylor_green_viscous_decay_is_pinned"),
    ("mp_zeta_sign", "sph/turbulence/micropolar.py",
     "c_zeta = inverse_inertia * angular_viscosity / dt",
     "c_zeta = -inverse_inertia * angular_viscosity / dt", 1,
     "MP's angular-viscosity term with its sign flipped (ω anti-diffuses)",
     "tests/test_turbulence.py::test_mp_angular_viscosity_conserves_and_dissipates_spin"),
    ("solid_velocity_dropped", "sph/solvers/dfsph.py",
     "fb.source_weight, st.v_b, st.div)", "fb.source_weight, 0.0 * st.v_b, st.div)", 2,
     "moving solids' velocity dropped from the velocity divergence",
     "tests/test_solvers.py::test_uniform_motion_of_fluid_and_solid_has_no_divergence"),
    ("vc_curl_with_walls", "sph/turbulence/velocity_correction.py",
     "ff.grad, False,\n", "ff.grad, True,\n", 1,
     "VC's curl with boundary terms",
     "tests/test_turbulence.py::test_vc_curl_ignores_walls"),
    ("claim1_forced", "sph/study/claims.py",
     'parts.append(part(name, FAILS, f"energy.csv differs',
     'parts.append(part(name, HOLDS, f"energy.csv differs', 1, "claim 1 forced to holds",
     "tests/test_study_claims.py"),
    ("claim2_forced", "sph/study/claims.py",
     "parts.append(part(name, HOLDS if monotone(ens) else FAILS,",
     "parts.append(part(name, HOLDS,", 1,
     "claim 2 forced to holds",
     "tests/test_study_claims.py"),
    ("claim7_forced", "sph/study/claims.py",
     'parts = [part("loss vs radius", HOLDS if ok else FAILS, ev',
     'parts = [part("loss vs radius", HOLDS, ev', 1, "claim 7's rise with r forced to holds",
     "tests/test_study_claims.py"),
    ("density_without_boundary", "sph/solvers/dfsph.py",
     "rho[i] = mass * ff_w_sum[i] + density0 * fb_w_sum[i]", "rho[i] = mass * ff_w_sum[i]", 1,
     "density sum without its boundary term",
     "tests/test_solvers.py::test_density_and_factor_are_the_pairwise_sums"),
    ("factor_fluid_only", "sph/solvers/dfsph.py",
     "            c = fb_vol[k] * fb_f[k]\n", "            c = 0.0 * fb_vol[k] * fb_f[k]\n", 1,
     "DFSPH factor (and G_i) from fluid-only sums",
     "tests/test_solvers.py::test_density_and_factor_are_the_pairwise_sums"),
    ("vc_sign", "sph/turbulence/velocity_correction.py",
     "delta_omega[i, d] = sign * dw", "delta_omega[i, d] = -sign * dw", 1,
     "VC correction with its sign flipped",
     "tests/test_turbulence.py::test_vc_gives_the_spin_back_in_its_own_sense"),
    ("falling_solid_velocity_sign", "sph/boundary/motion.py",
     "st.v_b[sel, 1] = -g * t if", "st.v_b[sel, 1] = g * t if", 1,
     "falling solids' velocity with the wrong sign",
     "tests/test_scenes.py::test_block_positions_follow_free_fall_to_1e_9"),
    ("emitted_at_rest", "sph/boundary/openings.py",
     "st.v[lo:lo + k, 0] = e.speed", "st.v[lo:lo + k, 0] = 0.0", 1,
     "emitted particles start at rest instead of the inflow speed",
     "tests/test_scenes.py::test_emitted_layers_start_at_the_inflow_speed"),
    ("collect_diverged_as_completed", "sph/study/collect.py",
     '"status": meta.get("status"), "reason": meta.get("reason", ""),',
     '"status": "completed", "reason": meta.get("reason", ""),', 1,
     "collect records a diverged run as completed in runs.csv",
     "tests/test_study_claims.py::test_collect_keeps_a_diverged_run_diverged_all_the_way_to_the_verdict"),
    ("claims_average_diverged_runs", "sph/study/claims.py",
     'return "; ".join(why) + (" (a run that blew up is not averaged)" if why else "")',
     'return ""', 1, "the claims average runs that diverged (their blow-up included)",
     "tests/test_study_claims.py::test_a_diverged_grid_run_never_enters_claim2s_average"),
    ("claim4_margin_loosened", "sph/study/claims.py",
     "HOLDS if e > e0 else FAILS", "HOLDS if e > 0.9 * e0 else FAILS", 1,
     "claim 4's energy test loosened to 0.9 × SSPH's",
     "tests/test_study_claims.py::test_claim4_needs_more_energy_than_ssph_not_about_as_much"),
    ("emitter_layers_1.1_apart", "sph/scenes/emitter.py",
     "self.period = spacing / self.speed", "self.period = 1.1 * spacing / self.speed", 1,
     "the tunnel's emitter places its layers 1.1 spacings apart",
     "tests/test_scenes.py::test_emitter_rate_and_spacing"),
    ("claim2_window_ignored", "sph/study/claims.py",
     'start = start_frac * float(row.get("end_time") or t[-1])',
     'start = 0.0 * float(row.get("end_time") or t[-1])', 1,
     "claims 2-3 average the whole run instead of its window",
     "tests/test_study_claims.py::test_claim2_judges_the_window_not_the_whole_run"),
    ("claim3_one_sided", "sph/study/claims.py",
     "HOLDS if 1 / x <= ratio <= x else FAILS", "HOLDS if ratio <= x else FAILS", 1,
     "claim 3 accepts a VC far calmer than MP as about as violent",
     "tests/test_study_claims.py::test_claim3_fails_for_a_vc_far_calmer_than_mp"),
    ("claim5_slope_sign", "sph/study/claims.py",
     'lambda s: s >= c["equilibrium_slope"]', 'lambda s: s <= c["equilibrium_slope"]', 1,
     "claim 5 takes a decaying MP for an equilibrium",
     "tests/test_study_claims.py::test_claim5_mp_equilibrium_and_vc_decay"),
    ("claim5_late_window_75", "sph/study/claims.py",
     "start = t[-1] * (1 - frac)", "start = t[-1] * frac", 1,
     "claim 5's late window is the last 75 % instead of the last 25 %",
     "tests/test_study_claims.py::test_claim5_mp_equilibrium_and_vc_decay"),
    # the ensembles and the other resolution (docs/methods.md §6.1)
    ("ensemble_disagreement_holds", "sph/study/claims.py",
     "verdict = HOLDS if holds == len(measured) else FAILS if holds == 0 else INCONCLUSIVE",
     "verdict = HOLDS if holds > 0 else FAILS", 1,
     "members that disagree make a part hold instead of inconclusive",
     "tests/test_study_claims.py::test_a_spread_that_straddles_the_threshold_is_inconclusive"),
    ("ensemble_views_seed_0_only", "sph/study/plan.py",
     "if self.member == 0 or run is None:", "if True:", 1,
     "every member view reads the seed-0 runs (the ensemble judges one run five times)",
     "tests/test_study_claims.py::test_a_spread_that_straddles_the_threshold_is_inconclusive"),
    ("ensemble_counts_diverged_members", "sph/study/claims.py",
     'measured = [p for p in ps if p["verdict"] in (HOLDS, FAILS)]', "measured = ps", 1,
     "a diverged member counts as measured",
     "tests/test_study_claims.py::test_a_diverged_member_never_enters_the_spread"),
    ("ensemble_quorum_dropped", "sph/study/claims.py",
     "if len(measured) < (n + 1) // 2 or not measured:", "if not measured:", 1,
     "one measured member of five decides a part",
     "tests/test_study_claims.py::test_a_diverged_member_never_enters_the_spread"),
    ("other_resolution_reads_the_study", "sph/study/claims.py",
     "member=k, study_group=plan.study_group)", 'member=k, study_group="study")', 1,
     "the other resolution's verdict is judged on the study's own runs",
     "tests/test_study_claims.py::test_the_other_resolution_is_judged_and_a_flip_is_flagged"),
    ("claim6_whole_run_forced", "sph/study/claims.py",
     "return part(name, HOLDS if worst[0] <= limit else FAILS,", "return part(name, HOLDS,", 1,
     "claim 6's time to solution forced to holds",
     "tests/test_study_claims.py::test_claim6_whole_run_cpu_time_against_ssph"),
    ("claim5_vc_slope_flipped", "sph/study/claims.py",
     "lambda s: s <= s0 + tol", "lambda s: s >= s0 - tol", 1,
     "claim 5 takes a VC that keeps its energy for one that decays like SSPH",
     "tests/test_study_claims.py::test_claim5_mp_equilibrium_and_vc_decay"),
    ("members_without_seed", "sph/study/plan.py",
     'run.overrides + [("seed", k), ("perturbation", ens["perturbation"])]',
     'run.overrides + [("perturbation", ens["perturbation"])]', 1,
     "ensemble members run unperturbed (five copies of one run)",
     "tests/test_workflow.py::test_ensemble_members_start_perturbed_and_enter_the_claims"),
    ("claim7_spin_energy_forced", "sph/study/claims.py",
     "parts.append(part(\"loss is eq. 5's spin energy\", HOLDS if ok else FAILS,",
     "parts.append(part(\"loss is eq. 5's spin energy\", HOLDS,", 1,
     "claim 7 takes any loss that grows with r for eq. 5's",
     "tests/test_study_claims.py::test_claim7_loss_grows_with_radius"),
    ("cfl_factor_ignored", "sph/simulate.py",
     'dt = min(dt, sc["cfl_factor"] * 0.4 * st.spacing / vmax)',
     'dt = min(dt, 0.4 * st.spacing / vmax)', 1, "the CFL factor ignored",
     "tests/test_solvers.py::test_cfl_time_step_is_the_stated_formula"),
]

# fast, targeted tests first: with -x the first failure ends the run
ORDER = ["tests/test_kernels.py", "tests/test_diagnostics.py", "tests/test_solvers.py",
         "tests/test_turbulence.py", "tests/test_study_claims.py", "tests/test_validation.py",
         "tests/test_scenes.py", "tests/test_neighbors.py", "tests/test_schema.py",
         "tests/test_cli.py", "tests/test_divergence.py", "tests/test_study_config.py",
         "tests/test_checkpoint.py", "tests/test_workflow.py"]


def committed_tree():
    """A tar of the committed tree (HEAD), taken once: commits or edits made while the tool
    runs cannot leak into later mutations."""
    return subprocess.run(["git", "archive", "--format=tar", "HEAD"], cwd=ROOT,
                          capture_output=True, check=True).stdout


def scratch_copy(dest, tree):
    subprocess.run(["tar", "-x", "-C", str(dest)], input=tree, check=True)


def plant(dest, path, old, new, count):
    p = dest / path
    text = p.read_text()
    found = text.count(old)
    if found != count:
        raise SystemExit(f"{path}: {old!r} found {found} times, expected {count}: update "
                         f"tools/mutation_check.py")
    p.write_text(text.replace(old, new))


def run_suite(dest, timeout, first=None):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(dest / ".numba-cache"), CI="true",
               PYTHONPATH=str(dest))
    where = subprocess.run([sys.executable, "-c", "import sph; print(sph.__file__)"], cwd=dest,
                           env=env, capture_output=True, text=True).stdout.strip()
    if not where.startswith(str(dest)):
        raise SystemExit(f"the scratch copy's tests would import sph from {where}, not {dest}")
    tests = [t for t in ORDER if (dest / t).exists()]
    tests += sorted(str(p.relative_to(dest)) for p in (dest / "tests").glob("test_*.py")
                    if str(p.relative_to(dest)) not in tests
                    and p.name != "test_regression_energy.py")
    t0 = time.monotonic()
    r = None
    if first:                         # the expected catcher alone first: minutes, not an hour
        r = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
                            first], cwd=dest, env=env, capture_output=True, text=True,
                           timeout=timeout)
    if r is None or r.returncode == 0:
        r = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
                            *tests], cwd=dest, env=env, capture_output=True, text=True,
                           timeout=timeout)
    failed = re.findall(r"^FAILED (\S+)", r.stdout, flags=re.M)
    errors = re.findall(r"^ERROR (\S+)", r.stdout, flags=re.M)
    return (failed + errors)[:1], r.returncode, time.monotonic() - t0, r.stdout[-1500:]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", default="", help="comma list of mutation names")
    ap.add_argument("--list", action="store_true", help="list the mutations and exit")
    ap.add_argument("--timeout", type=float, default=3600, help="s per suite run")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "mutations.md"))
    args = ap.parse_args(argv)
    chosen = [m for m in MUTATIONS if not args.only or m[0] in args.only.split(",")]
    if args.list:
        for m in MUTATIONS:
            print(f"{m[0]:30s} {m[1]:40s} {m[5]}")
        return 0
    from sph.outputs import atomic_write_text
    for name, path, old, new, count, what, _ in chosen:       # every anchor before any run
        found = (ROOT / path).read_text().count(old)
        if found != count:
            raise SystemExit(f"{name}: {path} holds its text {found} times, expected {count}: "
                             f"update tools/mutation_check.py")
    tree = committed_tree()
    lines = ["| planted bug | file | caught by | s |", "|---|---|---|---|"]
    missed = 0
    for name, path, old, new, count, what, first in chosen:
        with tempfile.TemporaryDirectory(prefix=f"mut-{name}-") as tmp:
            dest = Path(tmp)
            scratch_copy(dest, tree)
            plant(dest, path, old, new, count)
            caught, rc, secs, tail = run_suite(dest, args.timeout, first)
        if rc == 0:
            missed += 1
        by = caught[0] if caught else ("**none**" if rc == 0 else f"pytest exit {rc}")
        lines.append(f"| {what} (`{name}`) | `{path}` | `{by}` | {secs:.0f} |")
        print(lines[-1], flush=True)
        if rc not in (0, 1):
            print(tail)
    table = "\n".join(lines) + "\n"
    print(table)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(Path(args.out), table)
    print(f"{len(chosen) - missed} of {len(chosen)} caught; table in {args.out}")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
