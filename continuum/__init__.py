"""Continuum track model of the paper: span element, circuit eigenanalysis, forced response."""
from .errors import TrackvibError

__all__ = ["TrackvibError"]
