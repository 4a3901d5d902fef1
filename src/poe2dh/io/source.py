"""What was read: :class:`Source` (the base-form POE model, the file's kind, its chain or table as read),
and the joint limits a source carries to the writers that keep them."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Source", "chain_limits", "hayati_source", "with_chain_limits"]


@dataclass(frozen=True)
class Source:
    """What :func:`poe2dh.io.load` read: the robot as a base-form POE model, and what the file holds besides.

    Parameters
    ----------
    model : POEModel
        The robot, n joints.
    kind : str
        The file's kind: ``"urdf"``, ``"xacro"``, ``"mjcf"``, ``"poe-json"``, ``"poe-yaml"``, ``"matrix"``,
        ``"dh-json"``, ``"dh-csv"``, ``"dh-yaml"``.
    path : str
        The file (``"<stdin>"``, or loads's name, for text).
    chain : URDFChain or MJCFChain, optional
        A URDF's or MJCF's chain: joint limits, the text the oracle parses.
    dh : DHModel, optional
        The D-H table as read (table input, or the table an MJCF written by poe2dh carries).
    hayati : HayatiModel, optional
        The parallel-safe table as read (``dh`` is then None).
    """

    model: object
    kind: str
    path: str
    chain: object = None  # URDFChain (URDF/xacro) or MJCFChain (MJCF): limits, the text for the oracle
    dh: object = None  # the D-H table as read: D-H table input, or the table an MJCF written by poe2dh carries
    hayati: object = None  # the HayatiModel as read, for a hayati table (same kinds; dh is then None)

    @property
    def _table(self):
        """The table as read (D-H or hayati), or None for a model file."""
        return self.dh if self.dh is not None else self.hayati

    @property
    def limits(self):
        """(lower, upper) joint limits for the samplers: a URDF or MJCF chain's, or a table's (an unbounded
        side at the samplers' default, pi or the length scale), else (None, None): the defaults."""
        if self.chain is not None:
            return self.chain.lower, self.chain.upper
        table = self._table
        if table is None or table.lower is None:
            return None, None
        from poe2dh.core.joints import PRISMATIC
        from poe2dh.core.poe import length_scale

        L = length_scale(self.model)
        default = np.array([L if t == PRISMATIC else math.pi for t in table.types])
        return (np.where(np.isfinite(table.lower), table.lower, -default),
                np.where(np.isfinite(table.upper), table.upper, default))

    def joint_limits(self) -> dict:
        """{joint name: (lower, upper)} of the joints the source bounds (chain or table), in q's unit: what a
        table of the same joints (a calibrated one) carries."""
        if self.chain is not None:
            return chain_limits(self.chain)
        table = self._table
        if table is None or table.lower is None:
            return {}
        return {nm: (float(lo), float(up)) for nm, lo, up in zip(table.names, table.lower, table.upper)
                if math.isfinite(lo) or math.isfinite(up)}

    def __repr__(self) -> str:  # the dataclass repr would dump the URDF chain and every array
        return f"<Source {self.kind} {self.path!r}: {self.model!r}>"


def chain_limits(chain) -> dict:
    """{joint name: (lower, upper, effort, velocity)} of a URDF or MJCF chain, for the writers that keep limits."""
    if hasattr(chain, "urdf_text"):
        from poe2dh.formats.urdf.writer import urdf_limits

        return urdf_limits(chain.urdf_text)
    return {name: (float(lo), float(up), None, None)
            for name, lo, up, on in zip(chain.model.names, chain.lower, chain.upper, chain.limited) if on}


def hayati_source(src: Source):
    """The hayati table of a source: the table as read (kept byte for byte), or the canonical one of its POE model."""
    if src.hayati is not None:
        return src.hayati
    from poe2dh.conversion.hayati import poe_to_hayati

    return with_chain_limits(poe_to_hayati(src.model), src)


def with_chain_limits(table, src: Source):
    """The table with the source chain's joint limits (URDF or MJCF), where every writer that can hold them finds them."""
    if src.chain is None:
        return table
    from poe2dh.formats.table import with_limits

    return with_limits(table, chain_limits(src.chain))
