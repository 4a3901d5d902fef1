"""The serial chain a robot file (URDF, MJCF) is read into: what every reader fills in the same way."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from poe2dh.core.poe import LocalPOE, POEModel

__all__ = ['Chain']


@dataclass(frozen=True, eq=False)
class Chain:
    """From base_link to tip_link: the local form (the file's own joint origins and axes), the base-form model,
    and per joint the limits (radians / length units, in q's sign) and whether it is continuous."""

    path: str
    robot: str
    base_link: str
    tip_link: str
    local: LocalPOE
    model: POEModel
    lower: np.ndarray
    upper: np.ndarray
    continuous: tuple
