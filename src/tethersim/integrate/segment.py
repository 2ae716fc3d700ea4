"""One trajectory segment: what integrate_segment returns, whichever method ran."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .status import SegmentStatus


@dataclass
class Segment:
    t: np.ndarray  # output times inside the segment
    y: list  # states at those times
    t_end: float
    y_end: np.ndarray
    status: str  # a SegmentStatus value: "completed", "event", "diverged", "interrupted"
    event: str | None = None
    message: str = ""
    n_steps: int = 0
    n_rhs: int = 0
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        # kept a plain str (it ends up in dataset attributes); unknown values are refused
        self.status = SegmentStatus(self.status).value
