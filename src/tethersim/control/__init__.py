"""Control laws for deployment and retrieval, shared by every model."""
from .base import ControlInput, ControlLaw, NoControl
from .program import ProgramLaw


def build_control(scenario) -> ControlLaw:
    """The control law a validated scenario asks for (control.law)."""
    c = scenario.control
    if c.law == "none":
        return NoControl()
    if c.law == "program":
        return ProgramLaw(c.length_rate, c.time_constant, c.final_length)
    from .feedback import build_feedback_law
    return build_feedback_law(scenario)


__all__ = ["ControlInput", "ControlLaw", "NoControl", "ProgramLaw", "build_control"]
