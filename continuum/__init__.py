"""Continuum track model of the paper: span element, circuit eigenanalysis, forced response."""
from .shared.errors import TrackvibError

__all__ = ["TrackvibError"]
