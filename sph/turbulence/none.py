"""No turbulence model: standard SPH (SSPH)."""
from .base import TurbulenceModel


class NoTurbulence(TurbulenceModel):
    name = "none"
    aliases = ("ssph",)
    label = "none"


MODEL = NoTurbulence
