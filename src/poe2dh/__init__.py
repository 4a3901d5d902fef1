"""poe2dh: exact conversion between POE and general D-H robot models, verified against Pinocchio.

The model core (:mod:`poe2dh.core`) is plain data; conversions (:mod:`poe2dh.conversion`), file
formats (:mod:`poe2dh.formats`), checks, calibration and views are free functions over it.
"""

from poe2dh.conversion import Conversion, convert, dh_to_poe, error_bound, poe_to_dh
from poe2dh.core.dh import DHModel, ModifiedDHModel, to_modified, to_standard
from poe2dh.core.poe import LocalPOE, POEModel, ToolPOE, from_local, from_tool, to_local, to_tool
from poe2dh.errors import ConditioningWarning, InputError, ModelError, Poe2dhError, VerificationError
from poe2dh.formats import export, load

__version__ = "0.1.0"
