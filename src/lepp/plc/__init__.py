"""The input of the surface and volume meshers: a validated piecewise linear complex.

``validate(vertices, facets, ...) -> PLC`` checks and cleans a PLC (DESIGN.md 2b) and
raises :class:`lepp.InputError` naming what is wrong; see :mod:`lepp.plc.validate`.
"""
from .validate import PLC, validate
from .facets import frame, lift

__all__ = ["PLC", "validate", "frame", "lift"]
