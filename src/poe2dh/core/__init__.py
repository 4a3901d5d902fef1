"""The model core: plain-data robot models and the rigid-motion primitives under them.

* :mod:`~poe2dh.core.lie` -- SE(3) ``exp``, ``log``, ``Ad``, ``hat`` (twists angular part first).
* :mod:`~poe2dh.core.joints` -- joint types R/P/H and twist normalisation.
* :mod:`~poe2dh.core.poe` -- the POE model in base, tool and local form, and its FK.
* :mod:`~poe2dh.core.dh` -- the general D-H model, standard and modified, and its FK.
* :mod:`~poe2dh.core.hayati` -- the parallel-safe table (D-H and Hayati steps), and its FK.

Nothing here reads files or converts between models.
"""

from poe2dh.core.dh import DHModel, ModifiedDHModel
from poe2dh.core.hayati import HayatiModel
from poe2dh.core.poe import LocalPOE, POEModel, ToolPOE

__all__ = ["DHModel", "HayatiModel", "LocalPOE", "ModifiedDHModel", "POEModel", "ToolPOE"]
