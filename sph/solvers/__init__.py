"""Pressure solvers and non-pressure forces."""
