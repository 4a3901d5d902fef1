"""Conversions between the models of :mod:`poe2dh.core`, exact to rounding.

* :mod:`~poe2dh.conversion.standard` -- POE <-> general D-H (the walk of Lemmas 1-4), with its error bound.
* :mod:`~poe2dh.conversion.hayati` -- POE <-> the parallel-safe table.
* :mod:`~poe2dh.conversion.signs` -- the same table with a reference table's sign choices.
* :mod:`~poe2dh.conversion.nearest` -- the nearest model without helical joints or scales.
"""

from poe2dh.conversion.hayati import hayati_from_dh, hayati_to_dh, hayati_to_poe, poe_to_hayati
from poe2dh.conversion.standard import (Conversion, dh_to_poe, error_bound, joint_frames, poe_conversion,
                                        poe_to_dh, rotation_bound)

__all__ = ["Conversion", "dh_to_poe", "error_bound", "hayati_from_dh", "hayati_to_dh", "hayati_to_poe",
           "joint_frames", "poe_conversion", "poe_to_dh", "poe_to_hayati", "rotation_bound"]
