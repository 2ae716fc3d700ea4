"""Tether models: equations only. Each follows the contract in models/base.py."""


def build_model(scenario, control):
    """The model a scenario asks for (model.kind), driven by `control`."""
    kind = scenario.model.kind
    if kind == "bead":
        from .bead import build_bead_model
        return build_bead_model(scenario, control)
    if kind == "galerkin":
        from .galerkin import build_galerkin_model
        return build_galerkin_model(scenario, control)
    raise ValueError(f"model.kind: unknown model {kind!r}")
