"""Verification against Pinocchio: FK of the D-H table and of the POE model vs an independent oracle.

Oracles, in order of independence:

* ``pinocchio-urdf``: Pinocchio parses the URDF itself (buildModelFromUrdf /
  buildModelFromXML), so our loader's reading of the file is checked too; the
  tip link's placement relative to the base link is compared.
* ``pinocchio-from-poe``: for inputs Pinocchio cannot parse (POE and D-H files,
  URDFs with Drake screw joints), a Pinocchio model is built in code from the
  POE model's normalised twists (RevoluteUnaligned, PrismaticUnaligned,
  HelicalUnaligned on frames at each axis' foot point), independent of the
  D-H conversion.

Errors are reported as max and RMS position error (length and relative to
the model's reach, i.e. its length scale) and max rotation error (rad, from
the rotation log, accurate near 0).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
import contextlib
import json
import math
import os

import numpy as np

from poe2dh.core import dh as dh_mod, lie, poe as poe_mod
from poe2dh.core.joints import HELICAL, PRISMATIC
from poe2dh.core.poe import POEModel, length_scale, normalised, sample_configurations
from poe2dh.errors import InputError, VerificationError
from poe2dh.formats._escape import visible


DEFAULT_TOLERANCE = 1e-9


@dataclass(frozen=True)
class FKErrors:
    """Position errors in the model's length unit and relative to reach; rotation error in rad."""

    max_position: float
    rms_position: float
    max_position_relative: float
    max_rotation: float


@dataclass
class Report:
    input: str
    oracle: str
    robot: str
    base_link: str
    tip_link: str
    joint_types: str
    samples: int
    seed: int
    reach: float
    length_unit: str
    tolerance: float
    dh: FKErrors
    poe: FKErrors
    error_bound_relative: float
    warnings: list = field(default_factory=list)
    rotation_bound: float = 0.0
    limits: list = field(default_factory=list)  # what keeps the bound above the tolerance

    @property
    def ok(self) -> bool:
        """POE within tolerance of the oracle; the D-H table within tolerance or its documented bound."""
        tol = self.tolerance
        poe_ok = self.poe.max_position_relative <= tol and self.poe.max_rotation <= tol
        # A near-parallel pair may make the best possible table miss the tolerance: the
        # documented bound (rounding + snaps) is then what the table is held to.
        pos_tol, rot_tol = (max(tol, self.error_bound_relative), max(tol, self.rotation_bound)) \
            if self.limits else (tol, tol)
        dh_ok = self.dh.max_position_relative <= pos_tol and self.dh.max_rotation <= rot_tol
        return poe_ok and dh_ok

    @property
    def within_bound_only(self) -> bool:
        """OK, but the D-H table exceeds the tolerance (it is within its documented bound)."""
        tol = self.tolerance
        return self.ok and (self.dh.max_position_relative > tol or self.dh.max_rotation > tol)

    def summary(self) -> str:
        return (f"D-H max position error {self.dh.max_position_relative:.3g} x reach, rotation "
                f"{self.dh.max_rotation:.3g} rad; POE {self.poe.max_position_relative:.3g} x reach, "
                f"{self.poe.max_rotation:.3g} rad; tolerance {self.tolerance:g} (oracle {self.oracle})")

    def to_json(self) -> str:
        d = asdict(self)
        d["ok"] = self.ok
        return json.dumps(d, indent=2) + "\n"

    def to_text(self) -> str:
        u = self.length_unit or "length"
        lines = [
            f"verify {self.input}: {self.base_link} -> {self.tip_link}, {len(self.joint_types)} joints "
            f"({self.joint_types}), {self.samples} random configurations within the joint limits (seed {self.seed})",
            f"oracle: {self.oracle}",
            f"reach (length scale): {self.reach:.6g} {u}",
            f"{'model':<10}{'max pos error':>16}{'rms pos error':>16}{'max pos / reach':>18}{'max rot error':>16}",
        ]
        for name, e in (("D-H table", self.dh), ("POE model", self.poe)):
            lines.append(f"{name:<10}{e.max_position:>13.3g} {u:<2}{e.rms_position:>13.3g} {u:<2}"
                         f"{e.max_position_relative:>18.3g}{e.max_rotation:>12.3g} rad")
        lines.append(f"documented conversion error bound: {self.error_bound_relative:.3g} x reach, "
                     f"{self.rotation_bound:.3g} rad")
        for w in self.warnings:
            lines.append(f"warning: {w}")
        verdict = "OK" if self.ok else "FAILED"
        if self.within_bound_only:
            verdict = "OK within the documented bound (the tolerance is out of reach of any standard D-H table)"
        lines += [f"limit: {x}" for x in self.limits]
        lines.append(f"tolerance {self.tolerance:g} x reach (and rad): {verdict}")
        return "\n".join(map(visible, lines)) + "\n"


@contextlib.contextmanager
def _quiet_stderr():
    """Silence C++ stderr (urdfdom prints to fd 2) while Pinocchio parses."""
    try:
        fd = os.dup(2)
    except OSError:
        yield
        return
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 2)
            try:
                yield
            finally:
                os.dup2(fd, 2)
    finally:
        os.close(fd)


def fk_errors(T: np.ndarray, T_ref: np.ndarray, reach: float) -> FKErrors:
    """(N, 4, 4) vs (N, 4, 4) -> FKErrors."""
    dp = np.linalg.norm(T[:, :3, 3] - T_ref[:, :3, 3], axis=1)
    R_err = np.einsum("nji,njk->nik", T_ref[:, :3, :3], T[:, :3, :3])
    rot = np.linalg.norm(lie.log3(R_err), axis=1)
    return FKErrors(float(dp.max()), float(np.sqrt(np.mean(dp**2))), float(dp.max() / reach), float(rot.max()))


def pinocchio_from_poe(model: POEModel):
    """A Pinocchio model (joint i named as ours, frame 'tool') built from the POE model's normalised twists.

    Returns (pin_model, scale): Pinocchio's joint i variable is scale[i] * q_i.
    """
    import pinocchio as pin

    xb, s, h = normalised(model)
    pm = pin.Model()
    parent, prev = 0, np.eye(4)
    for i in range(model.n):
        w, v = xb[i, :3], xb[i, 3:]
        frame = np.eye(4)
        if model.types[i] == PRISMATIC:
            joint = pin.JointModelPrismaticUnaligned(v.copy())
        else:
            frame[:3, 3] = np.cross(w, v)  # foot point of the axis
            joint = (pin.JointModelHelicalUnaligned(w.copy(), float(h[i])) if model.types[i] == HELICAL
                     else pin.JointModelRevoluteUnaligned(w.copy()))
        placement = pin.SE3(lie.inv(prev) @ frame)
        parent = pm.addJoint(parent, joint, placement, model.names[i])
        prev = frame
    pm.addFrame(pin.Frame("tool", parent, pin.SE3(lie.inv(prev) @ model.M), pin.FrameType.OP_FRAME))
    return pm, s


#: Configurations between two progress calls of the Pinocchio loops.
PROGRESS_STEP = 256


def _tick(progress, k: int, total: int) -> None:
    if progress is not None and ((k + 1) % PROGRESS_STEP == 0 or k + 1 == total):
        progress((k % PROGRESS_STEP) + 1)


def _oracle_from_poe(model: POEModel, Q: np.ndarray, progress=None) -> np.ndarray:
    import pinocchio as pin

    pm, s = pinocchio_from_poe(model)
    data = pm.createData()
    fid = pm.getFrameId("tool")
    out = np.empty((Q.shape[0], 4, 4))
    for k in range(Q.shape[0]):
        pin.framesForwardKinematics(pm, data, s * Q[k])
        out[k] = data.oMf[fid].homogeneous
        _tick(progress, k, Q.shape[0])
    return out


def _link_frame(pm, link: str, where: str) -> int:
    """Pinocchio frame id of a URDF link: its BODY frame (a joint may share the link's name)."""
    import pinocchio as pin

    if pm.existFrame(link, pin.FrameType.BODY):
        return pm.getFrameId(link, pin.FrameType.BODY)
    ids = [i for i, f in enumerate(pm.frames) if f.name == link]
    if len(ids) != 1:
        raise VerificationError(f"{where}: Pinocchio's model has no unique frame for link {link!r}")
    return ids[0]


def _oracle_urdf(chain, Q: np.ndarray, progress=None) -> np.ndarray:
    import pinocchio as pin

    try:
        with _quiet_stderr():
            pm = pin.buildModelFromXML(chain.urdf_text)
    except Exception as e:  # Pinocchio raises ValueError/RuntimeError on what it cannot parse
        raise VerificationError(f"{chain.path}: Pinocchio cannot parse this URDF: {str(e).splitlines()[0]}") from None
    data = pm.createData()
    fb, ft = (_link_frame(pm, link, chain.path) for link in (chain.base_link, chain.tip_link))
    slots = []
    for name in chain.model.names:
        if not pm.existJointName(name):
            raise VerificationError(f"{chain.path}: Pinocchio's model has no joint {name!r}")
        jm = pm.joints[pm.getJointId(name)]
        slots.append((jm.idx_q, jm.nq))
    q0 = pin.neutral(pm)
    out = np.empty((Q.shape[0], 4, 4))
    for k in range(Q.shape[0]):
        qp = q0.copy()
        for (iq, nq), x in zip(slots, Q[k]):
            if nq == 2:  # continuous joints are (cos, sin) pairs in Pinocchio
                qp[iq], qp[iq + 1] = math.cos(x), math.sin(x)
            else:
                qp[iq] = x
        pin.framesForwardKinematics(pm, data, qp)
        out[k] = (data.oMf[fb].actInv(data.oMf[ft])).homogeneous
        _tick(progress, k, Q.shape[0])
    return out


def verify_source(src, conv, samples: int = 1000, seed: int = 0, tolerance: float | None = None,
                  progress=None) -> Report:
    """FK of conv.dh and of src.model vs the most independent Pinocchio oracle available.

    ``progress``, if given, is called with the number of configurations done since its last call.
    """
    from poe2dh.conversion.standard import error_bound, limiting_steps, rotation_bound

    if samples < 1:
        raise InputError(f"--samples must be a positive integer, got {samples}")
    tol = DEFAULT_TOLERANCE if tolerance is None else float(tolerance)
    if not (tol > 0 and math.isfinite(tol)):
        raise InputError(f"--tolerance must be a positive number, got {tolerance}")
    model = src.model
    chain = src.chain
    Q = sample_configurations(model, samples, np.random.default_rng(seed), *src.limits)
    if chain is not None and HELICAL not in model.types:
        T_ref = _oracle_urdf(chain, Q, progress)
        oracle = "pinocchio-urdf (Pinocchio's own parse of the URDF)"
    else:
        T_ref = _oracle_from_poe(model, Q, progress)
        oracle = "pinocchio-from-poe (Pinocchio model built from the POE twists" + (
            "; Pinocchio cannot parse URDF screw joints)" if chain is not None else ")")
    reach = length_scale(model)
    e_dh = fk_errors(dh_mod.fk(conv.dh, Q), T_ref, reach)
    e_poe = fk_errors(poe_mod.fk(model, Q), T_ref, reach)
    return Report(src.path, oracle, model.robot, model.base_link, model.tip_link, "".join(model.types),
                  samples, seed, reach, model.length_unit, tol, e_dh, e_poe,
                  error_bound(conv) / reach, conv.warnings(), rotation_bound(conv), limiting_steps(conv, tol))
