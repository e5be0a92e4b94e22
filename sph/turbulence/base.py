"""Interface every turbulence treatment implements (one module each, one registry line)."""
import numpy as np

from ..neighbors import permute_rows


class TurbulenceModel:
    """A method owns its per-particle state (e.g. angular velocity ω) and parameters."""

    name = "none"
    PARAMS = {}          # key -> sph.schema.Key, validated as scene keys under `turbulence.`
    has_omega = False

    def __init__(self, params, capacity):
        self.params = params
        self.omega = None

    def apply(self, st):
        """Non-pressure stage, before viscosity: may add to st.a and change st.v / own state."""

    def reset(self, lo, hi):
        """Particles lo..hi-1 were just emitted: their state starts at rest."""
        if self.omega is not None:
            self.omega[lo:hi] = 0.0

    def permute(self, order, n):
        """Reorder per-particle state: new i <- old order[i] for i < n (no allocation)."""
        if self.omega is not None:
            if getattr(self, "_scratch", None) is None:
                self._scratch = np.empty_like(self.omega)
            permute_rows(self.omega, order, n, self._scratch)

    def state_arrays(self):
        """Arrays to checkpoint."""
        return {} if self.omega is None else {"omega": self.omega}
