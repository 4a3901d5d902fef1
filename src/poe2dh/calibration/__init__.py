"""Identifiability and calibration: the paper's loop nominal -> POE -> calibrate -> actual POE -> actual D-H.

* :mod:`~poe2dh.calibration.jacobians` -- POE charts and identification Jacobians.
* :mod:`~poe2dh.calibration.identifiability` -- numerical ranks against the parameter count.
* :mod:`~poe2dh.calibration.measurements` -- measured tool poses (CSV), simulation, perturbed robots.
* :mod:`~poe2dh.calibration.fit` -- the least-squares fit and its report.
* :mod:`~poe2dh.calibration.uncertainty` -- 1-sigma and fragile flags of the actual D-H and hayati tables.
"""

from poe2dh.calibration.fit import Calibration, calibrate
from poe2dh.calibration.identifiability import IdentifiabilityReport, identifiability
from poe2dh.calibration.measurements import Measurements, perturb, read_measurements, simulate

__all__ = ["Calibration", "IdentifiabilityReport", "Measurements", "calibrate", "identifiability", "perturb",
           "read_measurements", "simulate"]
