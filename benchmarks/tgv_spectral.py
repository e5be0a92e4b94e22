"""A pseudo-spectral reference for the 3-D Taylor–Green vortex at Re = 1600, computed here.

    python benchmarks/tgv_spectral.py [--n 64 128] [--end-time 10] [--cfl 0.4]

Solves the incompressible Navier–Stokes equations in [0, 2π]³ (U = 1, k = 1, ν = 1/1600) in
rotational form, ∂û/∂t = P(u × ω)^ − ν|κ|² û, with the 2/3 rule against aliasing and
classical Runge–Kutta 4 at a CFL step. Every 0.05 s it records E = ½⟨|u|²⟩ and the
enstrophy dissipation ν⟨|ω|²⟩ (both per unit mass and volume). Each resolution's curve goes
to reports/reference/taylor_green_3d/spectral_re1600_<n>.csv (time, kinetic_energy,
dissipation_rate, enstrophy_dissipation; dissipation_rate is −dE/dt of the recorded rows),
its energy spectra at t = 5 and 9 s to spectral_re1600_<n>_spectra.csv (k, E_t5, E_t9). The
figures (each dissipation measure's peak and its time, E at stated times, the resolutions'
difference, the peak against the 512³ DNS's) go to benchmarks/results/tgv_spectral.md.
"""
import argparse
import math
import time
from pathlib import Path

import numpy as np

from sph.outputs import atomic_write_text, results_header
from sph.study.spectra import dissipation_rate

ROOT = Path(__file__).resolve().parents[1]
REFERENCE_DIR = ROOT / "reports" / "reference" / "taylor_green_3d"
NU = 1.0 / 1600.0
DNS_PEAK = (0.0127, 9.0)      # m²/s³, s: the 512³ DNS's peak of −dE/dt (docs/methods.md §8)
EVERY = 0.05
SPECTRUM_TIMES = (5.0, 9.0)


class Spectral:
    """The n³ periodic grid: wave numbers, the 2/3-rule mask and the transforms."""

    def __init__(self, n):
        self.n = n
        k = np.fft.fftfreq(n, 1.0 / n)
        kz = np.fft.rfftfreq(n, 1.0 / n)
        self.k = np.array(np.meshgrid(k, k, kz, indexing="ij"))
        self.k2 = (self.k ** 2).sum(0)
        self.k2_safe = np.where(self.k2 == 0, 1.0, self.k2)
        cut = n / 3.0
        self.mask = ((np.abs(self.k[0]) < cut) & (np.abs(self.k[1]) < cut)
                     & (np.abs(self.k[2]) < cut))
        # rfft's half axis: modes 1..n/2−1 stand for themselves and their conjugates
        self.weight = np.full(self.k2.shape, 2.0)
        self.weight[..., 0] = 1.0
        if n % 2 == 0:
            self.weight[..., -1] = 1.0

    def forward(self, f):
        return np.fft.rfftn(f, axes=(1, 2, 3))

    def inverse(self, f):
        return np.fft.irfftn(f, s=(self.n,) * 3, axes=(1, 2, 3))

    def project(self, f):
        """The divergence-free part of f̂ (κ·f̂ removed), masked."""
        div = (self.k * f).sum(0) / self.k2_safe
        return (f - self.k * div) * self.mask

    def mean_square(self, f):
        """⟨|f|²⟩ over the box from f̂ (Parseval)."""
        return float((self.weight * (np.abs(f) ** 2).sum(0)).sum()) / self.n ** 6

    def shell_spectrum(self, f):
        """E(k) in shells k = round(|κ|), every shell the 2/3 rule keeps: Σ_shell ½|f̂|²/n⁶,
        so Σ E Δk = ½⟨|u|²⟩ (Δk = 1/m), as sph.study.spectra.energy_spectrum."""
        shell = np.rint(np.sqrt(self.k2)).astype(np.int64)
        power = 0.5 * self.weight * (np.abs(f) ** 2).sum(0) / self.n ** 6
        return np.bincount(shell.ravel(), weights=power.ravel())

    def curl(self, f):
        k = self.k
        return 1j * np.array([k[1] * f[2] - k[2] * f[1], k[2] * f[0] - k[0] * f[2],
                              k[0] * f[1] - k[1] * f[0]])

    def rate(self, u_hat):
        """∂û/∂t: the projected, masked u × ω less ν|κ|² û."""
        u = self.inverse(u_hat)
        w = self.inverse(self.curl(u_hat))
        nonlinear = self.forward(np.array([u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                                           u[0] * w[1] - u[1] * w[0]]))
        return self.project(nonlinear) - NU * self.k2 * u_hat


def taylor_green(n):
    x = 2 * math.pi * np.arange(n) / n
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    return np.array([np.sin(X) * np.cos(Y) * np.cos(Z), -np.cos(X) * np.sin(Y) * np.cos(Z),
                     np.zeros_like(X)])


def solve(n, end_time, cfl, spectrum_times=SPECTRUM_TIMES):
    """Rows (t, E, ν⟨|ω|²⟩) every EVERY seconds, and {t: E(k)} at spectrum_times; the step is
    cfl·Δx/max|u|, shortened to land on each recording time."""
    g = Spectral(n)
    u_hat = g.project(g.forward(taylor_green(n)))
    dx = 2 * math.pi / n
    rows = []
    spectra = {}
    t = 0.0
    t0 = time.perf_counter()
    steps = 0
    next_row = 0.0
    while True:
        if t >= next_row - 1e-12:
            rows.append((t, 0.5 * g.mean_square(u_hat), NU * g.mean_square(g.curl(u_hat))))
            for ts in spectrum_times:
                if abs(t - ts) < 1e-9:
                    spectra[ts] = g.shell_spectrum(u_hat)
            next_row += EVERY
            if t >= end_time - 1e-12:
                break
        umax = np.abs(g.inverse(u_hat)).max()
        dt = min(cfl * dx / max(umax, 1e-12), next_row - t)
        k1 = g.rate(u_hat)
        k2 = g.rate(u_hat + 0.5 * dt * k1)
        k3 = g.rate(u_hat + 0.5 * dt * k2)
        k4 = g.rate(u_hat + dt * k3)
        u_hat = u_hat + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += dt
        steps += 1
    return np.array(rows), spectra, steps, time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, nargs="+", default=[64, 128])
    ap.add_argument("--end-time", type=float, default=10.0)
    ap.add_argument("--cfl", type=float, default=0.4)
    a = ap.parse_args()
    header = results_header("3-D Taylor–Green vortex at Re = 1600: pseudo-spectral reference")
    lines = [f"Rows every {EVERY} s to t = {a.end_time} s; RK4 at CFL {a.cfl}; 2/3 dealiasing.", "",
             "| n³ | steps | wall s | peak −dE/dt | at t (s) | peak ν⟨|ω|²⟩ | at t (s) | "
             "E(5) | E(9) | E(10) |", "|---|---|---|---|---|---|---|---|---|---|"]
    curves = {}
    for n in a.n:
        rows, spectra, steps, wall = solve(n, a.end_time, a.cfl)
        t, e, zeta = rows.T
        eps = dissipation_rate(t, e)
        curves[n] = (t, eps, zeta)
        out = REFERENCE_DIR / f"spectral_re1600_{n}.csv"
        text = "time,kinetic_energy,dissipation_rate,enstrophy_dissipation\n" + "".join(
            f"{ti:.4f},{ei:.9g},{di:.9g},{zi:.9g}\n" for ti, ei, di, zi in zip(t, e, eps, zeta))
        atomic_write_text(out, text)
        if spectra:
            times = sorted(spectra)
            k = np.arange(len(spectra[times[0]]))
            atomic_write_text(out.with_name(f"spectral_re1600_{n}_spectra.csv"),
                              "k," + ",".join(f"E_t{ts:g}" for ts in times) + "\n" + "".join(
                                  f"{ki}," + ",".join(f"{spectra[ts][ki]:.9g}" for ts in times)
                                  + "\n" for ki in k))
        i, j = int(eps.argmax()), int(zeta.argmax())
        at = lambda s: f"{np.interp(s, t, e):.5f}"
        lines.append(f"| {n}³ | {steps} | {wall:.0f} | {eps[i]:.5f} | {t[i]:.2f} | "
                     f"{zeta[j]:.5f} | {t[j]:.2f} | {at(5)} | {at(9)} | {at(10)} |")
        print(lines[-1], flush=True)
    lines.append("")
    for n in sorted(curves):
        t, eps, zeta = curves[n]
        i = int(eps.argmax())
        lines.append(f"{n}³: peak −dE/dt {eps[i] / DNS_PEAK[0] - 1:+.1%} against the 512³ "
                     f"spectral DNS's {DNS_PEAK[0]} at t ≈ {DNS_PEAK[1]:g} s (van Rees et al. "
                     f"2011), {t[i] - DNS_PEAK[1]:+.2f} s in time.")
    if len(curves) > 1:
        ns = sorted(curves)
        fine = curves[ns[-1]]
        lines.append("")
        for n in ns[:-1]:
            c = curves[n]
            lines.append(f"{n}³ against {ns[-1]}³: RMS of −dE/dt's difference "
                         f"{np.sqrt(np.mean((c[1] - fine[1]) ** 2)):.2e}, of ν⟨|ω|²⟩'s "
                         f"{np.sqrt(np.mean((c[2] - fine[2]) ** 2)):.2e} m²/s³ over the rows.")
    atomic_write_text(ROOT / "benchmarks" / "results" / "tgv_spectral.md",
                      "\n".join(header + lines) + "\n")


if __name__ == "__main__":
    main()
