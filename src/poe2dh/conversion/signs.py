"""Express a D-H table with the sign choices of a reference table of the same robot (``convert --like``).

A standard D-H table is not unique.  Two freedoms leave FK unchanged and keep
every joint variable's sign (the z-axes, hence q, are never flipped):

* **x-flip after row k** (k = base, joint 1 .. n): the row's frame is turned
  by Rz(pi) about its z-axis.  Since Rz(pi) Rx(b) = Rx(-b) Rz(pi) and
  Rz(pi) Tx(b) = Tx(-b) Rz(pi), and Rz(pi) commutes with Rz and Tz,

      Rz(theta) Tz(d) Rx(alpha) Tx(a) Rz(pi) = Rz(theta + pi) Tz(d) Rx(-alpha) Tx(-a),

  and the Rz(pi) passes through the next joint's Rz(j x) Tz(k x) into the next
  row's theta (or the tool's): row k gets (theta + pi, d, -alpha, -a), the next
  theta + pi.  Over n + 1 binary flips with a cost coupling neighbouring rows,
  the best combination is found exactly by dynamic programming;
* **coincident axes** at the base or the tool: when the base row has
  alpha = a = 0 it is Rz(theta) Tz(d) about joint 1's axis and only its sums
  with joint 1's theta and d matter; likewise the last row with alpha = a = 0 and
  the tool row.  Those splits are taken from the reference (its base or tool
  row kept, the rest in the joint row) -- e.g. a flange offset listed as a tool
  row rather than as the last joint's d.

The cost of a row is |wrapped theta difference| + |wrapped alpha difference|
+ |a difference| / L against the reference row (ties: fewer flips).  The
base and tool rows count like the others; where the robot's base or tool
frame is not the reference's (a URDF's base link turned against the
vendor's base), they keep the difference: nothing here changes FK, which
:func:`like` checks.
"""

from __future__ import annotations

from dataclasses import replace
import math

import numpy as np

from poe2dh.core.dh import DHModel, fk
from poe2dh.core.joints import EPS
from poe2dh.errors import InputError, VerificationError

__all__ = ['like', 'LIKE_TOLERANCE']


#: FK of the re-signed table must equal the original's to this (position / length scale, rotation rad).
LIKE_TOLERANCE = 1e-12


def _wrap(x: float) -> float:
    """Wrap to (-pi, pi]; a value within 8 eps of a multiple of pi/2 is set to it (flips add pi exactly)."""
    x = math.remainder(x, 2 * math.pi)
    k = round(x / (math.pi / 2))
    if abs(x - k * (math.pi / 2)) <= 8 * EPS:
        x = {-2: math.pi, -1: -math.pi / 2, 0: 0.0, 1: math.pi / 2, 2: math.pi}[k]
    return x + 0.0


def _ang(x: float, y: float) -> float:
    return abs(math.remainder(x - y, 2 * math.pi))


def _rows(dh: DHModel) -> np.ndarray:
    return np.vstack([dh.base, dh.joints])  # (n + 1, 4): base, then joint rows


def like(dh: DHModel, ref: DHModel, length_scale: float, where: str = "--like", samples: int = 200,
         seed: int = 0) -> DHModel:
    """dh with the x-flips and base/tool splits closest to ref (module docstring); FK checked unchanged."""
    if ref.n != dh.n:
        raise InputError(f"{where}: the reference has {ref.n} joints, the model {dh.n}")
    for i, (a, b) in enumerate(zip(dh.types, ref.types)):
        if a != b:
            raise InputError(f"{where}: joint {i + 1} ({dh.names[i]!r}) is {a}, the reference's is {b}")
    L = length_scale
    R, Rr = _rows(dh), _rows(ref)
    n = dh.n

    def row_cost(k, prev, cur):
        th, _, al, a = R[k]
        s = -1.0 if cur else 1.0
        return (_ang(th + math.pi * (prev + cur), Rr[k, 0]) + _ang(s * al, Rr[k, 2]) + abs(s * a - Rr[k, 3]) / L
                + 1e-9 * cur)

    # Viterbi over f_0 .. f_n (f_k: flip after row k); best[f] = (cost, choices so far).
    best = {f: (row_cost(0, 0, f), [f]) for f in (0, 1)}
    for k in range(1, n + 1):
        best = {f: min(((c + row_cost(k, p, f), ch + [f]) for p, (c, ch) in best.items()), key=lambda t: t[0])
                for f in (0, 1)}
    tool_cost = {f: _ang(dh.tool[0] + math.pi * f, ref.tool[0]) for f in (0, 1)}
    _, flips = min(((c + tool_cost[f], ch) for f, (c, ch) in best.items()), key=lambda t: t[0])
    out = R.copy()
    for k in range(n + 1):
        prev = flips[k - 1] if k else 0
        s = -1.0 if flips[k] else 1.0
        out[k] = [out[k, 0] + math.pi * (prev + flips[k]), out[k, 1], s * out[k, 2] + 0.0, s * out[k, 3] + 0.0]
    tool = np.array([dh.tool[0] + math.pi * flips[n], dh.tool[1]])
    # Coincident base / tool: only the sums with the neighbouring joint row matter; take the reference's split.
    if out[0, 2] == 0.0 and out[0, 3] == 0.0 and Rr[0, 2] == 0.0 and Rr[0, 3] == 0.0:
        out[1, 0] += out[0, 0] - Rr[0, 0]
        out[1, 1] += out[0, 1] - Rr[0, 1]
        out[0, 0], out[0, 1] = Rr[0, 0], Rr[0, 1]
    if out[n, 2] == 0.0 and out[n, 3] == 0.0 and Rr[n, 2] == 0.0 and Rr[n, 3] == 0.0:
        out[n, 0] += tool[0] - ref.tool[0]
        out[n, 1] += tool[1] - ref.tool[1]
        tool = ref.tool.copy()
    for k in range(n + 1):
        out[k, 0], out[k, 2] = _wrap(out[k, 0]), _wrap(out[k, 2])
        for j in (1, 3):  # a length that differs from the reference's by rounding is the reference's
            if abs(out[k, j] - Rr[k, j]) <= 64 * EPS * L:
                out[k, j] = Rr[k, j]
    tool = np.array([_wrap(tool[0]), tool[1]])
    new = replace(dh, base=out[0], joints=out[1:], tool=tool)
    _check_same(dh, new, L, samples, seed, where)
    return new


def _check_same(a: DHModel, b: DHModel, L: float, samples: int, seed: int, where: str) -> None:
    from poe2dh.core import lie

    rng = np.random.default_rng(seed)
    Q = rng.uniform(-math.pi, math.pi, (samples, a.n)) * np.where(np.array(a.types) == "P", L / math.pi, 1.0)
    Ta, Tb = fk(a, Q), fk(b, Q)
    dp = float(np.linalg.norm(Ta[:, :3, 3] - Tb[:, :3, 3], axis=1).max()) / L
    dr = float(np.linalg.norm(lie.log3(np.swapaxes(Ta[:, :3, :3], 1, 2) @ Tb[:, :3, :3]), axis=1).max())
    if dp > LIKE_TOLERANCE or dr > LIKE_TOLERANCE:
        raise VerificationError(f"{where}: the re-signed table's FK differs from the original's by {dp:.3g} of "
                                f"the length scale, {dr:.3g} rad")
