"""Integrators: step a right-hand side, locate events, return trajectory segments.

integrate_segment (dispatch.py) runs one segment by the method named: scipy's
OdeSolvers (scipy_loop.py) or the compiled methods (compiled.py).
"""
from .dispatch import integrate_segment
from .segment import Segment
from .status import SegmentStatus, Status

__all__ = ["Segment", "SegmentStatus", "Status", "integrate_segment"]
