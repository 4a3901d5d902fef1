"""Verification against Pinocchio: FK of the D-H table and of the POE model vs an independent oracle.

Oracles, in order of independence:

* ``pinocchio-urdf``: Pinocchio parses the URDF itself (buildModelFromUrdf /
  buildModelFromXML), so our loader's reading of the file is checked too; the
  tip link's placement relative to the base link is compared.
* ``mujoco``: for MJCF input, MuJoCo compiles the model (what the reader
  read, meshes left out) and its mj_kinematics gives the tip body's pose in
  the base body; Pinocchio's own MJCF parse of the file is checked
  against MuJoCo beside it (a cross-check line: where Pinocchio cannot read
  or misreads a file, MuJoCo stays the reference and verify does not fail).
* ``drake``: for SDFormat input, Drake parses the model (what the reader read,
  meshes never opened) and ``CalcRelativeTransform`` gives the tip frame's
  pose in the base frame at each configuration (the reader used Drake's plant
  at q = 0 only).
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
import json
import math

import numpy as np

from poe2dh.core import dh as dh_mod, lie, poe as poe_mod
from poe2dh.core.joints import HELICAL, PRISMATIC
from poe2dh.core.poe import POEModel, length_scale, normalised, sample_configurations
from poe2dh.errors import InputError, VerificationError
from poe2dh.checks._pinocchio import link_frame, quiet_stderr
from poe2dh.textio.escape import visible
from poe2dh.formats.mjcf.reader import MJCFChain
from poe2dh.formats.sdf.reader import SDFChain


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
    hayati: FKErrors | None = None  # the parallel-safe (hayati) table of the same model
    near_parallel: list = field(default_factory=list)  # "joints i, i+1" whose standard D-H step is ill-conditioned
    cross_checks: list = field(default_factory=list)  # a second oracle against the first (MJCF: Pinocchio)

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
        hayati_ok = self.hayati is None or (self.hayati.max_position_relative <= tol and self.hayati.max_rotation <= tol)
        return poe_ok and dh_ok and hayati_ok

    def tables_line(self) -> str:
        """'standard D-H limited to X by joints i, i+1; hayati exact' where near-parallel axes cost the D-H table."""
        if not self.near_parallel or self.hayati is None:
            return ""
        h = self.hayati
        verdict = "exact" if h.max_position_relative <= self.tolerance and h.max_rotation <= self.tolerance \
            else "NOT exact"
        return (f"standard D-H limited to {self.dh.max_position_relative:.3g} x reach by "
                f"{'; '.join(self.near_parallel)}; hayati {verdict} ({h.max_position_relative:.3g} x reach)")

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
        d["tables"] = self.tables_line()
        return json.dumps(d, indent=2) + "\n"

    def __str__(self) -> str:
        return self.to_text().rstrip("\n")

    def to_text(self) -> str:
        u = self.length_unit or "length"
        lines = [
            f"verify {self.input}: {self.base_link} -> {self.tip_link}, {len(self.joint_types)} joints "
            f"({self.joint_types}), {self.samples} random configurations within the joint limits (seed {self.seed})",
            f"oracle: {self.oracle}",
            f"reach (length scale): {self.reach:.6g} {u}",
            f"{'model':<10}{'max pos error':>16}{'rms pos error':>16}{'max pos / reach':>18}{'max rot error':>16}",
        ]
        rows = [("D-H table", self.dh), ("hayati", self.hayati), ("POE model", self.poe)]
        for name, e in ((n, e) for n, e in rows if e is not None):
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
        if self.tables_line():
            lines.append(self.tables_line())
        lines += [f"cross-check: {x}" for x in self.cross_checks]
        lines.append(f"tolerance {self.tolerance:g} x reach (and rad): {verdict}")
        return "\n".join(map(visible, lines)) + "\n"


#: Configurations per chunk in verify: memory is O(CHUNK x joints), not O(samples x joints).
CHUNK = 1024


def _pose_errors(T: np.ndarray, T_ref: np.ndarray):
    """(N, 4, 4) vs (N, 4, 4) -> (position errors (N,), rotation errors (N,) rad)."""
    dp = np.linalg.norm(T[:, :3, 3] - T_ref[:, :3, 3], axis=1)
    R_err = np.einsum("nji,njk->nik", T_ref[:, :3, :3], T[:, :3, :3])
    return dp, np.linalg.norm(lie.log3(R_err), axis=1)


def fk_errors(T: np.ndarray, T_ref: np.ndarray, reach: float) -> FKErrors:
    """(N, 4, 4) vs (N, 4, 4) -> FKErrors."""
    dp, rot = _pose_errors(T, T_ref)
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
        parent = pm.addJoint(parent, joint, placement, _utf8_name(model.names[i]))
        prev = frame
    pm.addFrame(pin.Frame("tool", parent, pin.SE3(lie.inv(prev) @ model.M), pin.FrameType.OP_FRAME))
    return pm, s


def _utf8_name(name: str) -> str:
    """name as Pinocchio (a C++ std::string of UTF-8) can hold it: itself, or escaped if it holds a lone surrogate."""
    try:
        name.encode("utf-8")
        return name
    except UnicodeEncodeError:
        return visible(name)


def _oracle_from_poe(model: POEModel):
    """A function (N, n) -> (N, 4, 4): the tool pose by Pinocchio's model built from the twists."""
    pm, s = pinocchio_from_poe(model)
    fid = pm.getFrameId("tool")
    return lambda Q: _placements(pm, [fid], s * Q, None)[0]


#: Chains longer than this are refused: Pinocchio's URDF parser recurses once per link (measured: it
#: overflows an 8 MiB stack between 3000 and 4000 links; the parse runs on a 64 MiB stack here, so the
#: limit keeps an 8x margin), and the oracle's time grows as joints x samples.
MAX_ORACLE_JOINTS = 2000

#: Up to this many joints Pinocchio's own Data and framesForwardKinematics are used; its Data grows as
#: the cube of the joint count (measured: 200 joints 0.5 GB, 400 joints 4 GB), so longer chains compose
#: Pinocchio's joint placements and joint transforms (JointModel.calc) along the chain, linear in n.
DATA_JOINTS = 64

_PARSE_STACK = 64 * 1024 * 1024


def _placements(pm, fids, Qp, slots):
    """(Pinocchio model, frame ids, (N, n) joint values) -> (len(fids), N, 4, 4) frame placements in the world.

    slots: (idx_q, nq) of each of our joints in Pinocchio's q (None: Qp is Pinocchio's q itself)."""
    import pinocchio as pin

    q0 = pin.neutral(pm)
    out = np.empty((len(fids), Qp.shape[0], 4, 4))

    def full(row):
        if slots is None:
            return row
        qp = q0.copy()
        for (iq, nq), x in zip(slots, row):
            if nq == 2:  # continuous joints are (cos, sin) pairs in Pinocchio
                qp[iq], qp[iq + 1] = math.cos(x), math.sin(x)
            else:
                qp[iq] = x
        return qp

    if pm.njoints - 1 <= DATA_JOINTS:
        data = pm.createData()
        for k in range(Qp.shape[0]):
            pin.framesForwardKinematics(pm, data, full(Qp[k]))
            for j, f in enumerate(fids):
                out[j, k] = data.oMf[f].homogeneous
        return out
    jdata = [jm.createData() for jm in pm.joints]
    for k in range(Qp.shape[0]):
        qp = full(Qp[k])
        oMi = [pin.SE3.Identity()]
        for i in range(1, pm.njoints):
            pm.joints[i].calc(jdata[i], qp)
            oMi.append(oMi[pm.parents[i]] * pm.jointPlacements[i] * jdata[i].M)
        for j, f in enumerate(fids):
            fr = pm.frames[f]
            out[j, k] = (oMi[fr.parentJoint] * fr.placement).homogeneous
    return out


def _parse_urdf(text: str):
    """Pinocchio's parse of the URDF on a thread with a large stack (its parser recurses once per link)."""
    import threading

    import pinocchio as pin

    result = {}

    def run():
        try:
            with quiet_stderr():
                result["model"] = pin.buildModelFromXML(text)
        except Exception as e:  # Pinocchio raises ValueError/RuntimeError on what it cannot parse
            result["error"] = e

    old = threading.stack_size(_PARSE_STACK)
    try:
        t = threading.Thread(target=run, name="pinocchio-parse")
        t.start()
    finally:
        threading.stack_size(old)
    t.join()
    return result


def _oracle_urdf(chain):
    """A function (N, n) -> (N, 4, 4): the tip link in the base link by Pinocchio's parse of the URDF."""
    parsed = _parse_urdf(chain.urdf_text)
    if "error" in parsed:
        e = parsed["error"]
        raise VerificationError(f"{chain.path}: Pinocchio cannot parse this URDF: {(str(e).splitlines() or [''])[0]}")
    pm = parsed["model"]
    fb, ft = (link_frame(pm, link, chain.path) for link in (chain.base_link, chain.tip_link))
    slots = []
    for name in chain.model.names:
        if not pm.existJointName(name):
            raise VerificationError(f"{chain.path}: Pinocchio's model has no joint {name!r}")
        jm = pm.joints[pm.getJointId(name)]
        slots.append((jm.idx_q, jm.nq))

    def oracle(Q):
        base, tip = _placements(pm, [fb, ft], Q, slots)
        return lie.inv(base) @ tip
    return oracle


def _near_parallel(conv) -> list[str]:
    """'joints i, i+1' of each near-parallel step whose D-H cost is beyond the conversion's target."""
    from poe2dh.conversion.standard import ANGLE_SNAP

    n = conv.dh.n
    out = []
    for s in conv.steps:
        if ANGLE_SNAP < s.sine < 0.5 and s.cost > conv.target * conv.length_scale:
            out.append("the base z-axis and joint 1" if s.index == 0 else
                       f"joint {n} and the tool z-axis" if s.index == n else f"joints {s.index}, {s.index + 1}")
    return out


def _oracle_mjcf(chain, Q: np.ndarray, reach: float, tol: float):
    """MuJoCo's FK of the chain -> (T_ref, [cross-check line]): Pinocchio's MJCF parse measured against it."""
    from poe2dh.checks.mujoco import mujoco_fk, pinocchio_fk

    T_ref = mujoco_fk(chain, chain.base_link, chain.tip_link, Q)
    if chain.path.startswith("<"):  # Pinocchio reads MJCF from a file only
        return T_ref, ["Pinocchio's parse cannot be compared: the model was not read from a file"]
    try:
        e = fk_errors(pinocchio_fk(chain.path, chain.base_link, chain.tip_link, chain.model.names, Q), T_ref, reach)
    except (InputError, VerificationError) as err:
        msg = str(err).removeprefix(f"{chain.path}: ")
        if msg.startswith("Pinocchio cannot parse this MJCF: "):
            return T_ref, [f"Pinocchio cannot parse this file: {msg.split(': ', 1)[1]}"]
        return T_ref, [f"Pinocchio's parse cannot be compared: {msg}"]
    if e.max_position_relative <= tol and e.max_rotation <= tol:
        return T_ref, [f"Pinocchio's MJCF parse agrees with MuJoCo to {e.max_position_relative:.3g} x reach, "
                       f"{e.max_rotation:.3g} rad"]
    return T_ref, [f"Pinocchio's MJCF parse disagrees with MuJoCo by {e.max_position_relative:.3g} x reach, "
                   f"{e.max_rotation:.3g} rad (MuJoCo is the reference; not counted against the table)"]


def check_sampling(samples, seed) -> None:
    """InputError unless samples is a positive integer and seed a non-negative one (booleans are neither)."""
    for name, value, low in (("samples", samples, 1), ("seed", seed, 0)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise InputError(f"--{name} must be an integer, got {type(value).__name__}")
        if value < low:
            raise InputError(f"--{name} must be {'a positive' if low else 'a non-negative'} integer, got {value}")


def verify_source(src, conv, samples: int = 1000, seed: int = 0, tolerance: float | None = None,
                  hayati=None, progress=None) -> Report:
    """FK of conv.dh, of the hayati table (given, or the source's) and of src.model vs the most independent oracle.

    ``progress``, if given, is called with the number of configurations done since its last call.
    """
    from poe2dh.conversion.standard import error_bound, limiting_steps, rotation_bound
    from poe2dh.core import hayati as hayati_mod
    from poe2dh.io import hayati_source

    check_sampling(samples, seed)
    if tolerance is not None and (isinstance(tolerance, bool) or not isinstance(tolerance, (int, float))):
        raise InputError(f"tolerance must be a positive number, got {type(tolerance).__name__}")
    tol = DEFAULT_TOLERANCE if tolerance is None else float(tolerance)
    if not (tol > 0 and math.isfinite(tol)):
        raise InputError(f"--tolerance must be a positive number, got {tolerance}")
    model = src.model
    chain = src.chain
    if model.n > MAX_ORACLE_JOINTS:
        raise InputError(f"{src.path}: {model.n} joints; verify handles chains of at most {MAX_ORACLE_JOINTS} "
                         "(Pinocchio's URDF parser recurses once per link)")
    reach = length_scale(model)
    cross = []
    if isinstance(chain, MJCFChain):
        def oracle_fk(Q):  # MuJoCo is the reference; Pinocchio's MJCF parse is cross-checked on the first chunk
            T_ref, lines = _oracle_mjcf(chain, Q, reach, tol)
            if not cross:
                cross.extend(lines)
            return T_ref

        oracle = "mujoco (MuJoCo's own compile of the MJCF: tip body pose in the base body)"
    elif isinstance(chain, SDFChain):
        from poe2dh.checks.drake import ORACLE, drake_fk

        def oracle_fk(Q):
            return drake_fk(chain, Q)

        oracle = ORACLE
    elif chain is not None and HELICAL not in model.types:
        oracle_fk = _oracle_urdf(chain)
        oracle = "pinocchio-urdf (Pinocchio's own parse of the URDF)"
    else:
        oracle_fk = _oracle_from_poe(model)
        oracle = "pinocchio-from-poe (Pinocchio model built from the POE twists" + (
            "; Pinocchio cannot parse URDF screw joints)" if chain is not None else ")")
    table = hayati_source(src) if hayati is None else hayati
    rng = np.random.default_rng(seed)
    acc = {k: [0.0, 0.0, 0.0] for k in ("dh", "poe", "hayati")}  # max position, sum of squares, max rotation
    # In chunks of configurations, so memory stays bounded whatever --samples is (the draws are the
    # same as one call: rng.random fills row by row).
    for start in range(0, samples, CHUNK):
        Q = sample_configurations(model, min(CHUNK, samples - start), rng, *src.limits)
        T_ref = oracle_fk(Q)
        for key, T in (("dh", dh_mod.fk(conv.dh, Q)), ("poe", poe_mod.fk(model, Q)), ("hayati", hayati_mod.fk(table, Q))):
            dp, rot = _pose_errors(T, T_ref)
            a_ = acc[key]
            a_[0], a_[1], a_[2] = max(a_[0], float(dp.max())), a_[1] + float(np.sum(dp**2)), max(a_[2], float(rot.max()))
        if progress is not None:
            progress(len(Q))
    e_dh, e_poe, e_hayati = (FKErrors(a_[0], math.sqrt(a_[1] / samples), a_[0] / reach, a_[2])
                             for a_ in (acc["dh"], acc["poe"], acc["hayati"]))
    return Report(src.path, oracle, model.robot, model.base_link, model.tip_link, "".join(model.types),
                  samples, seed, reach, model.length_unit, tol, e_dh, e_poe,
                  error_bound(conv) / reach, conv.warnings(), rotation_bound(conv), limiting_steps(conv, tol),
                  e_hayati, _near_parallel(conv), cross)


def verify(path, samples: int = 1000, seed: int = 0, tolerance: float | None = None, **load_options) -> Report:
    """Load a model file, convert it, and check its FK against the most independent oracle (``poe2dh verify``).

    Parameters
    ----------
    path : str, os.PathLike or Source
        A model file (as :func:`poe2dh.io.load` reads it), or a source already loaded.
    samples : int, default 1000
        Random configurations, uniform within the joint limits (default ``[-pi, pi]`` rad and ``[-L, L]``
        for prismatic joints, L the length scale).
    seed : int, default 0
        The random generator's seed: the same seed draws the same configurations.
    tolerance : float, optional
        The pass threshold on the position error, relative to the reach (default 1e-9).
    **load_options
        ``base``, ``tip``, ``types``, ``unit``, ``packages``, ``trust_xacro``, as for :func:`poe2dh.io.load`.

    Returns
    -------
    Report
        ``report.ok``: the POE model within tolerance of the oracle, and the D-H table within it or its
        documented bound; ``print(report)`` gives the text ``poe2dh verify`` prints.
    """
    from poe2dh.io import Source, convert, load

    check_sampling(samples, seed)
    unknown = sorted(set(load_options) - {"base", "tip", "types", "unit", "packages", "trust_xacro"})
    if unknown:
        raise InputError(f"verify: unknown option {unknown[0]!r} (load options: base, tip, types, unit, "
                         "packages, trust_xacro)")
    src = path if isinstance(path, Source) else load(path, **load_options)
    return verify_source(src, convert(src, warn=False), samples=samples, seed=seed, tolerance=tolerance)
