"""Is it the same robot?  Verification against independent oracles, and comparison of two models.

* :mod:`~poe2dh.checks.verify` -- FK of the table and of the POE model against Pinocchio's own parse.
* :mod:`~poe2dh.checks.compare` -- two models (any inputs) against each other.
* :mod:`~poe2dh.checks.mujoco` -- MuJoCo's own FK of an MJCF file, as an oracle.
"""

from poe2dh.checks.compare import Comparison, compare_models, compare_sources
from poe2dh.checks.verify import Report, verify_source

__all__ = ["Comparison", "Report", "compare_models", "compare_sources", "verify_source"]
