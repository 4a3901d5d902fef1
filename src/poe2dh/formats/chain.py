"""The serial chain a robot file (URDF, MJCF) is read into: what every reader fills in the same way."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from poe2dh.core.poe import LocalPOE, POEModel

__all__ = ['Chain', 'chain_limits']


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


def chain_limits(chain) -> dict:
    """{joint name: (lower, upper, effort, velocity)} of a URDF, MJCF or SDF chain, for the writers that keep limits
    (None where the chain has none)."""
    if hasattr(chain, "urdf_text"):
        from poe2dh.formats.urdf.writer import urdf_limits

        return urdf_limits(chain.urdf_text)
    if hasattr(chain, "joint_limits"):  # an SDF chain: Drake's limits, efforts and velocities
        return dict(chain.joint_limits)
    return {name: (float(lo), float(up), None, None)
            for name, lo, up, on in zip(chain.model.names, chain.lower, chain.upper, chain.limited) if on}
