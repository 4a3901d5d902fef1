"""The nearest model without helical joints or joint scales (``convert --as-revolute``, ``--unit-scale``).

Pitch is geometry (a screw's advance per radian), scale is a reading scale
(joint i moves by s_i q_i): they are dropped by separate options.
``as_revolute`` keeps every helical joint's axis line and its scale and sets
its pitch to exactly 0 (twist (w, v - h w)); ``unit_scale`` divides every
twist by |w| (R, H) or |v| (P), keeping axes and pitches.  Either changes the
robot: :func:`fk_change` measures by how much over given configurations.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from poe2dh.core import lie
from poe2dh.core.joints import HELICAL, REVOLUTE
from poe2dh.core.poe import POEModel, fk, length_scale, normalised
from poe2dh.errors import InputError

__all__ = ['as_revolute', 'unit_scale', 'FKChange', 'fk_change']


def as_revolute(model: POEModel, max_pitch: float | None = None, where: str = "") -> POEModel:
    """Every helical joint made revolute about the same line, pitch dropped; InputError when some |pitch| > max_pitch."""
    if max_pitch is not None and not max_pitch >= 0:
        raise InputError(f"--max-pitch must be a non-negative number, got {max_pitch}")
    _, s, h = normalised(model)
    u = model.length_unit or "length unit"
    tw = model.twists.copy()
    for i, t in enumerate(model.types):
        if t != HELICAL:
            continue
        if max_pitch is not None and abs(h[i]) > max_pitch:
            raise InputError(f"{where + ': ' if where else ''}joint {i + 1} ({model.names[i]!r}) has pitch "
                             f"{h[i]:.6g} {u}/rad, above --max-pitch {max_pitch:g}; not a revolute joint")
        w = tw[i, :3]
        tw[i, 3:] = tw[i, 3:] - (float(w @ tw[i, 3:]) / float(w @ w)) * w  # v - h w (w scaled by s)
    return replace(model, twists=tw, types=tuple(REVOLUTE if t == HELICAL else t for t in model.types))


def unit_scale(model: POEModel) -> POEModel:
    """Every joint scale set to exactly 1 (axes and pitches kept): the twists normalised."""
    return replace(model, twists=normalised(model)[0])


@dataclass(frozen=True)
class FKChange:
    """Largest tool pose change between two models over sampled configurations: position (length), rotation (rad)."""

    position: float
    rotation: float
    samples: int
    length_scale: float
    length_unit: str

    def text(self) -> str:
        u = f" {self.length_unit}" if self.length_unit else ""
        return (f"max position {self.position:.3g}{u} ({self.position / self.length_scale:.2g} of the length "
                f"scale), max rotation {self.rotation:.3g} rad over {self.samples} configurations in the joint "
                "ranges")


def fk_change(a: POEModel, b: POEModel, Q: np.ndarray) -> FKChange:
    """:class:`FKChange` of b against a at configurations Q (N, n)."""
    Ta, Tb = fk(a, Q), fk(b, Q)
    dp = np.linalg.norm(Ta[:, :3, 3] - Tb[:, :3, 3], axis=1)
    dr = np.linalg.norm(lie.log3(np.swapaxes(Ta[:, :3, :3], 1, 2) @ Tb[:, :3, :3]), axis=1)
    return FKChange(float(dp.max()), float(dr.max()), int(Q.shape[0]), length_scale(a), a.length_unit)
