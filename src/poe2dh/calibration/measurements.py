"""Measured tool poses: the CSV format, simulated measurements and perturbed robots."""

from __future__ import annotations

from dataclasses import dataclass
import math
import re

import numpy as np

from poe2dh.calibration.jacobians import chart_point, poe_chart, unit_scales
from poe2dh.core import lie
from poe2dh.core.joints import MAX_MAGNITUDE, PRISMATIC
from poe2dh.core.poe import POEModel, fk, length_scale
from poe2dh.core.units import check_unit
from poe2dh.errors import InputError
from poe2dh.textio.escape import visible
from poe2dh.textio.files import is_number

__all__ = ['Measurements', 'in_unit', 'in_radians', 'ANGLE_UNITS', 'quaternion_to_matrix', 'matrix_to_quaternion', 'measurements_csv', 'parse_measurements', 'read_measurements', 'perturb', 'simulate']


#: A measured quaternion may be off unit length by this much (rounding of a printed file); it is normalised.
QUATERNION_TOLERANCE = 1e-4


POSE_COLUMNS = ("x", "y", "z")


QUAT_COLUMNS = ("qw", "qx", "qy", "qz")


@dataclass(frozen=True, eq=False)
class Measurements:
    """Joint values q (N, n), measured tool positions p (N, 3) and rotations R (N, 3, 3) or None (position only)."""

    q: np.ndarray
    p: np.ndarray
    R: np.ndarray | None = None
    length_unit: str = ""
    source: str = ""
    angle_unit: str = ""  # of the revolute and helical joint values: rad, deg, or "" (the file does not say)

    @property
    def position_only(self) -> bool:
        return self.R is None

    def __len__(self) -> int:
        return self.q.shape[0]


def quaternion_to_matrix(qwxyz: np.ndarray) -> np.ndarray:
    """(..., 4) unit quaternions (w, x, y, z) -> (..., 3, 3) rotation matrices (Hamilton convention)."""
    w, x, y, z = np.moveaxis(np.asarray(qwxyz, dtype=float), -1, 0)
    R = np.empty(w.shape + (3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)
    R[..., 1, 0], R[..., 1, 1], R[..., 1, 2] = 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)
    R[..., 2, 0], R[..., 2, 1], R[..., 2, 2] = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)
    return R


def matrix_to_quaternion(R: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotations -> (..., 4) unit quaternions (w, x, y, z) with w >= 0.

    Built from the largest of the four diagonal combinations (Shepperd), so
    no branch divides by a small number.
    """
    R = np.asarray(R, dtype=float)
    t = np.stack([1 + R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2], 1 + R[..., 0, 0] - R[..., 1, 1] - R[..., 2, 2],
                  1 - R[..., 0, 0] + R[..., 1, 1] - R[..., 2, 2], 1 - R[..., 0, 0] - R[..., 1, 1] + R[..., 2, 2]],
                 axis=-1)
    k = np.argmax(t, axis=-1)
    s = 0.5 / np.sqrt(np.take_along_axis(t, k[..., None], -1)[..., 0])
    d = [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]]
    o = [R[..., 0, 1] + R[..., 1, 0], R[..., 0, 2] + R[..., 2, 0], R[..., 1, 2] + R[..., 2, 1]]
    cand = np.stack([
        np.stack([0.25 / s, d[0] * s, d[1] * s, d[2] * s], -1),
        np.stack([d[0] * s, 0.25 / s, o[0] * s, o[1] * s], -1),
        np.stack([d[1] * s, o[0] * s, 0.25 / s, o[2] * s], -1),
        np.stack([d[2] * s, o[1] * s, o[2] * s, 0.25 / s], -1),
    ], axis=-2)
    q = np.take_along_axis(cand, k[..., None, None], -2)[..., 0, :]
    q = q * np.where(q[..., :1] < 0, -1.0, 1.0)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def measurements_csv(meas: Measurements, comment: str = "") -> str:
    """Measurements -> CSV text: comment lines, then header q1..qn,x,y,z[,qw,qx,qy,qz], full precision."""
    n = meas.q.shape[1]
    cols = [f"q{i + 1}" for i in range(n)] + list(POSE_COLUMNS) + ([] if meas.position_only else list(QUAT_COLUMNS))
    lines = [f"# {visible(c)}" for c in comment.split("\n")] if comment else []  # the caller's lines
    lines.append(f"# length_unit: {meas.length_unit}" if meas.length_unit else "# length_unit: (unspecified)")
    lines.append(f"# angle_unit: {meas.angle_unit or 'rad'}")
    lines.append(",".join(cols))
    data = [meas.q, meas.p] + ([] if meas.position_only else [matrix_to_quaternion(meas.R)])
    for row in np.hstack(data):
        lines.append(",".join(repr(float(v) + 0.0) for v in row))
    return "\n".join(lines) + "\n"


_UNIT_COMMENT = re.compile(r"^#\s*length_unit\s*[:=]\s*(.*?)\s*$", re.IGNORECASE)

_ANGLE_COMMENT = re.compile(r"^#\s*angle_unit\s*[:=]\s*(.*?)\s*$", re.IGNORECASE)

#: The joint-angle units a measurements file may state (``# angle_unit: deg``, or ``q1 [deg]`` in the header).
ANGLE_UNITS = ("rad", "deg")


_HEADER_CELL = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[\s*([^\]]*?)\s*\])?$")


def parse_measurements(text: str, where: str, n: int) -> Measurements:
    """CSV text (see :func:`measurements_csv`) for an n-joint model -> Measurements; InputError naming line/column."""
    unit = angle = None
    header, rows = None, []
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            m = _UNIT_COMMENT.match(line)
            if m and m.group(1) and m.group(1) != "(unspecified)":
                unit = _merge_unit(unit, m.group(1), f"{where}:{lineno}")
            m = _ANGLE_COMMENT.match(line)
            if m:
                angle = _merge_unit(angle, _angle_unit(m.group(1), f"{where}:{lineno}"), f"{where}:{lineno}")
            continue
        cells = [c.strip() for c in line.split(",")]
        if header is None:
            header = _parse_header(cells, f"{where}:{lineno}", n)
            for u in header[1]:
                unit = _merge_unit(unit, u, f"{where}:{lineno}")
            for u in header[2]:
                angle = _merge_unit(angle, _angle_unit(u, f"{where}:{lineno}"), f"{where}:{lineno}")
            continue
        if len(cells) != len(header[0]):
            raise InputError(f"{where}:{lineno}: {len(cells)} fields, the header has {len(header[0])}")
        vals = []
        for name, c in zip(header[0], cells):
            if not is_number(c):
                raise InputError(f"{where}:{lineno}: column {name!r}: not a number: {c!r}")
            v = float(c)
            if not math.isfinite(v):
                raise InputError(f"{where}:{lineno}: column {name!r}: {c} is not finite")
            # Squared in every residual: beyond this the fit's sums overflow (no pose or joint value is this big).
            if abs(v) > MAX_MAGNITUDE:
                raise InputError(f"{where}:{lineno}: column {name!r}: {c} is out of range (at most {MAX_MAGNITUDE:g})")
            vals.append(v)
        rows.append((lineno, vals))
    if header is None:
        raise InputError(f"{where}: no header row (expected q1..q{n},x,y,z[,qw,qx,qy,qz])")
    if not rows:
        raise InputError(f"{where}: no measurement rows after the header")
    cols = header[0]
    A = np.array([v for _, v in rows])
    idx = {c: k for k, c in enumerate(cols)}
    q = A[:, [idx[f"q{i + 1}"] for i in range(n)]]
    p = A[:, [idx[c] for c in POSE_COLUMNS]]
    R = None
    if "qw" in idx:
        quat = A[:, [idx[c] for c in QUAT_COLUMNS]]
        norms = np.linalg.norm(quat, axis=1)
        bad = np.flatnonzero(np.abs(norms - 1.0) > QUATERNION_TOLERANCE)
        if bad.size:
            k = int(bad[0])
            raise InputError(f"{where}:{rows[k][0]}: quaternion (qw, qx, qy, qz) has norm {norms[k]:.9g}, "
                             f"expected 1 (to {QUATERNION_TOLERANCE:g})")
        R = quaternion_to_matrix(quat / norms[:, None])
    return Measurements(q, p, R, unit or "", where, angle or "")


def _angle_unit(text: str, where: str) -> str:
    u = text.strip().lower()
    if u not in ANGLE_UNITS:
        raise InputError(f"{where}: angle unit {text!r}: expected rad or deg")
    return u


def in_radians(meas: Measurements, types, default: str = "rad") -> tuple[Measurements, str]:
    """The measurements with revolute and helical joint values in rad, and a one-line note when converted.

    The file's own angle unit wins; ``default`` (the command's --angles) is the unit of a file that states none.
    """
    from dataclasses import replace

    unit = meas.angle_unit or default
    if unit == "rad":
        return replace(meas, angle_unit="rad"), ""
    if unit != "deg":
        raise InputError(f"unknown angle unit {unit!r} (expected rad or deg)")
    q = meas.q.copy()
    turning = [i for i, t in enumerate(types) if t != PRISMATIC]
    q[:, turning] = np.radians(q[:, turning])
    how = "the file says so" if meas.angle_unit else "--angles deg"
    return replace(meas, q=q, angle_unit="rad"), (f"{meas.source or 'measurements'}: revolute and helical joint "
                                                   f"values read in degrees ({how}), converted to rad")


def in_unit(meas: Measurements, unit: str, types) -> tuple[Measurements, str]:
    """The measurements with lengths (x, y, z and prismatic joint values) in ``unit``, and a one-line note.

    Nothing changes when either unit is not stated (the lengths are taken as
    the model's) or both are equal.
    """
    from dataclasses import replace

    from poe2dh.core.units import length_factor

    if not meas.length_unit or not unit or meas.length_unit == unit:
        return meas, ""
    k = length_factor(meas.length_unit, unit, meas.source or "measurements")
    q = meas.q.copy()
    prismatic = [i for i, t in enumerate(types) if t == PRISMATIC]
    q[:, prismatic] *= k
    note = (f"{meas.source or 'measurements'}: lengths converted from {meas.length_unit} to {unit} "
            f"(the nominal model's unit), x {k:.12g}")
    return replace(meas, q=q, p=meas.p * k, length_unit=unit), note


def _merge_unit(old, new, where):
    check_unit(new, where)
    if old is not None and old != new:
        raise InputError(f"{where}: length unit {new!r} contradicts {old!r} stated before")
    return new


def _parse_header(cells, where, n):
    names, units, angles = [], [], []
    for c in cells:
        m = _HEADER_CELL.match(c)
        if not m:
            raise InputError(f"{where}: header cell {c!r} is not a column name (like x or x [mm])")
        name = m.group(1).lower()
        if m.group(2):
            if name in POSE_COLUMNS:
                units.append(m.group(2))
            elif re.fullmatch(r"q\d+", name) and m.group(2).lower() in ANGLE_UNITS:
                angles.append(m.group(2).lower())
            else:
                raise InputError(f"{where}: column {name!r}: only x, y, z carry a length unit, and q columns an "
                                 "angle unit (rad or deg)")
        names.append(name)
    dup = sorted({c for c in names if names.count(c) > 1})
    if dup:
        raise InputError(f"{where}: duplicate column {dup[0]!r}")
    expected_q = {f"q{i + 1}" for i in range(n)}
    for c in names:
        if re.fullmatch(r"q\d+", c) and c not in expected_q:
            raise InputError(f"{where}: column {c!r}, but the model has {n} joints (q1..q{n})")
        if not (c in expected_q or c in POSE_COLUMNS or c in QUAT_COLUMNS):
            raise InputError(f"{where}: unknown column {c!r} (expected q1..q{n}, x, y, z, qw, qx, qy, qz)")
    missing = [c for c in sorted(expected_q, key=lambda s: int(s[1:])) + list(POSE_COLUMNS) if c not in names]
    if missing:
        raise InputError(f"{where}: missing column {missing[0]!r}")
    quat = [c for c in QUAT_COLUMNS if c in names]
    if quat and len(quat) != 4:
        raise InputError(f"{where}: quaternion needs all of qw, qx, qy, qz (has {', '.join(quat)})")
    if len(set(units)) > 1:
        raise InputError(f"{where}: columns x, y, z state different units {sorted(set(units))}")
    if len(set(angles)) > 1:
        raise InputError(f"{where}: q columns state different angle units {sorted(set(angles))}")
    return names, units[:1], angles[:1]


#: How errors name measurements read from standard input (``--measurements -``).
STDIN_NAME = "<stdin>"


def read_measurements(path: str, n: int) -> Measurements:
    """The measurements CSV at path for an n-joint model; ``-`` reads standard input (same size bound and checks)."""
    from poe2dh.textio.files import read_text

    if path == "-":
        return parse_measurements(_read_stdin(), STDIN_NAME, n)
    return parse_measurements(read_text(path), path, n)


def _read_stdin() -> str:
    import sys

    from poe2dh.textio.files import MAX_BYTES, decode_text

    stream = sys.stdin
    if stream is None:
        raise InputError(f"{STDIN_NAME}: no standard input")
    try:
        if stream.isatty():  # waiting for someone to type a CSV is never what was meant
            raise InputError(f"{STDIN_NAME}: is a terminal; pipe the measurements in, or name a file")
        # Read one byte past the bound, so an oversized stream is refused without reading all of it.
        raw = getattr(stream, "buffer", None)
        data = raw.read(MAX_BYTES + 1) if raw is not None else stream.read(MAX_BYTES + 1).encode("utf-8")
    except (OSError, ValueError) as e:  # closed or unreadable stdin
        raise InputError(f"{STDIN_NAME}: cannot read: {getattr(e, 'strerror', None) or e}") from None
    except UnicodeDecodeError as e:  # a text-only stream that decodes itself
        raise InputError(f"{STDIN_NAME}: not UTF-8 text (byte {e.start})") from None
    return decode_text(data, STDIN_NAME)


def perturb(model: POEModel, sigma: float, rng: np.random.Generator, scale: bool = True) -> POEModel:
    """The model moved by a random chart step: each coordinate N(0, sigma) in rad, sigma * L for lengths
    and pitches (L the length scale), sigma for scales (relative to 1; kept when ``scale`` is False)."""
    if not (sigma >= 0 and math.isfinite(sigma)):
        raise InputError(f"--perturb must be a non-negative number, got {sigma}")
    chart = poe_chart(model, scale=scale)
    x = sigma * rng.standard_normal(chart.size) * unit_scales(chart.kinds, length_scale(model))
    return chart_point(chart, x)


def simulate(model: POEModel, q: np.ndarray, noise: float, rotation_noise: float | None = None,
             rng: np.random.Generator | None = None, position_only: bool = False) -> Measurements:
    """Measured poses of ``model`` at q (N, n): position + N(0, noise^2) per axis (length unit), rotation
    exp([n]) R with n ~ N(0, rotation_noise^2) per axis (rad, base frame; default noise / L)."""
    rng = np.random.default_rng() if rng is None else rng
    L = length_scale(model)
    rn = noise / L if rotation_noise is None else rotation_noise
    for label, v in (("--noise", noise), ("--rotation-noise", rn)):
        if not (v >= 0 and math.isfinite(v)):
            raise InputError(f"{label} must be a non-negative number, got {v}")
    T = fk(model, np.atleast_2d(q))
    p = T[:, :3, 3] + noise * rng.standard_normal((T.shape[0], 3))
    R = None
    if not position_only:
        R = lie.exp3(rn * rng.standard_normal((T.shape[0], 3))) @ T[:, :3, :3]
    return Measurements(np.array(q, dtype=float), p, R, model.length_unit)
