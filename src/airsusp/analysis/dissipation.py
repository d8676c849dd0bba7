"""The orifice's throttling power: :func:`airsusp.physics.dissipation.throttling_power`.

It moved to :mod:`airsusp.physics.dissipation` (a model's conduit power is
computed with it, and a model does not import the analysis: tests/test_layers.py);
the name stays importable from here.
"""

from airsusp.physics.dissipation import throttling_power

__all__ = ["throttling_power"]
