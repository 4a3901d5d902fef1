"""Length units and their size in metres."""

from __future__ import annotations

__all__ = ['METRES_PER']


#: Length units the URDF writer can convert to metres.
METRES_PER = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "dm": 1e-1, "km": 1e3, "um": 1e-6, "µm": 1e-6,
              "in": 0.0254, "ft": 0.3048}
