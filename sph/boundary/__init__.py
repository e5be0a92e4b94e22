"""Akinci et al. 2012 boundary particles: sampling of analytic shapes and volumes."""
from .sampling import sample_shape
from .volumes import boundary_volumes

__all__ = ["sample_shape", "boundary_volumes"]
