"""Integrators: step a right-hand side, locate events, return trajectory segments."""
from .segment import Segment, integrate_segment

__all__ = ["Segment", "integrate_segment"]
