"""Registry of per-particle fluid fields: one line per field says how the engine treats it.

A persistent field carries state from one step to the next: it is permuted when particles
are sorted into cell order, compacted when the outflow removes particles, set to its
emission value for emitted particles, and written to / restored from checkpoints. Scratch
fields are recomputed every step and only allocated. Methods declare their own fields the
same way (TurbulenceModel.FIELDS).
"""
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Field:
    name: str
    columns: int = 1            # 1: shape (capacity,); k > 1: (capacity, k)
    persistent: bool = False    # sorted, compacted, emitted, checkpointed
    emitted: object = 0.0       # value for an emitted particle; None: the emitter sets it
    dtype: type = np.float64

    def allocate(self, capacity):
        shape = (capacity,) if self.columns == 1 else (capacity, self.columns)
        return np.zeros(shape, dtype=self.dtype)


FLUID_FIELDS = [
    Field("x", 3, persistent=True, emitted=None),            # position (m)
    Field("v", 3, persistent=True, emitted=None),            # velocity (m/s)
    Field("warm_div", persistent=True),                      # last κ_v·Δt: warm start
    Field("warm_density", persistent=True),                  # last κ·Δt²: warm start
    Field("pressure_sum", persistent=True),                  # Σ density-solve p since the
    Field("pressure_steps", persistent=True),                # last frame (Pa), and its steps
    Field("a", 3),                                           # non-pressure acceleration
    Field("dv", 3),                                          # pressure velocity change
    Field("curl", 3),                                        # ∇×v (diagnostics)
    Field("grad_sum", 3),                                    # G_i = Σ V_j ∇W_ij (+ walls)
    Field("rho"), Field("factor"), Field("div"), Field("source"), Field("error"), Field("k"),
    Field("k_prev"),                                         # k one iteration back (Chebyshev)
    Field("speed2"),                                         # |v|² or |v + Δt a|²
    Field("volume"),                                         # V_i = m/ρ_i (viscosity)
    Field("n_neighbors", dtype=np.int64),
]
