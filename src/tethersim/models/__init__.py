"""Tether models: equations only. Each follows the contract in models/base.py and is
registered in models/registry.py."""
from .registry import build_model, model_kinds, register_model

__all__ = ["build_model", "model_kinds", "register_model"]
