"""Inflow emitter (a rectangular window emitting layers at speed U along +x) and outflow removal."""
import math

import numpy as np

from ..jit import pnjit, prange
from .build import perturbation


class Emitter:
    """Layers on a regular grid at spacing d over the window, one every d/U seconds."""

    def __init__(self, table, spacing, seed=0, amplitude=0.0):
        self.seed, self.amplitude = seed, amplitude
        self.origin = np.array(table["origin"])
        self.speed = table["speed"]
        self.d = spacing
        self.ny = max(1, int(round(table["height"] / spacing)))
        self.nz = max(1, int(round(table["width"] / spacing)))
        self.period = spacing / self.speed
        self.depth = table["kinematic_depth"] or 4 * spacing
        j, l = np.meshgrid(np.arange(self.ny), np.arange(self.nz), indexing="ij")
        self.layer = np.zeros((self.ny * self.nz, 3))
        self.layer[:, 0] = self.origin[0]
        self.layer[:, 1] = self.origin[1] + spacing * (j.ravel() + 0.5)
        self.layer[:, 2] = self.origin[2] + spacing * (l.ravel() + 0.5)
        self.emitted_layers = 0
        self.hi = self.origin + np.array([self.depth, self.ny * spacing, self.nz * spacing])

    @property
    def rate(self):
        """Particles per second."""
        return self.ny * self.nz / self.period

    def capacity(self, end_time):
        """Upper bound of particles emitted over the run."""
        return (int(math.floor(end_time / self.period)) + 2) * len(self.layer)

    def due(self, t):
        """[(k, emission time)] of the layers due by time t (layer k at k·d/U, k = 0, 1, ...)."""
        k_end = int(math.floor(t / self.period + 1e-9)) + 1
        due = [(k, k * self.period) for k in range(self.emitted_layers, k_end)]
        self.emitted_layers = max(self.emitted_layers, k_end)
        return due

    def positions(self, k):
        """Layer k's particles at emission: the window's grid, moved by the member's offsets."""
        return self.layer + perturbation(self.seed, k + 1, len(self.layer), self.amplitude, self.d)


@pnjit
def kinematic_inflow(n, x, v, warm_div, warm_density, lo, hi, speed):
    """Particles inside the emitter zone move at the inflow velocity (U, 0, 0); their pressure
    warm starts are cleared, so no pressure built up while driven leaves the zone with them."""
    for i in prange(n):
        if (lo[0] - 1e-12 <= x[i, 0] < hi[0] and lo[1] <= x[i, 1] <= hi[1]
                and lo[2] <= x[i, 2] <= hi[2]):
            v[i, 0] = speed
            v[i, 1] = 0.0
            v[i, 2] = 0.0
            warm_div[i] = 0.0
            warm_density[i] = 0.0
