"""tethersim: flexible tethered satellite systems."""
