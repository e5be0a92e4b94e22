"""Incompressible SPH (DFSPH) with pluggable turbulence models."""
__version__ = "0.1.0"
