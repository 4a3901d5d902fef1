"""MuJoCo's own forward kinematics of an MJCF file (and Pinocchio's parse of it), as verification oracles."""

from __future__ import annotations

import numpy as np

from poe2dh.core import lie
from poe2dh.errors import InputError
from poe2dh.formats.mjcf.reader import MJCFChain, WORLD, mujoco_model

__all__ = ['mujoco_fk', 'pinocchio_fk']


def mujoco_fk(path, base: str, tip: str, Q) -> np.ndarray:
    """MuJoCo's FK: Q (N, n) = qpos of the hinge/slide joints base -> tip -> (N, 4, 4) tip pose in the base body.

    ``path``: an MJCF file (read through the reader's guards), an MJCFChain (MuJoCo compiles what its
    reader was given, meshes left out) or a compiled MjModel.  Uses mj_kinematics (xpos, xmat); every other joint stays at
    qpos0.  The joints are found from MuJoCo's own body tree (body_parentid, jnt_bodyid), not from our
    reader's chain.
    """
    import mujoco

    m = mujoco_model(path)
    path = path.path if isinstance(path, MJCFChain) else path if isinstance(path, str) else "model"
    d = mujoco.MjData(m)
    ids = []
    for name in (base, tip):
        i = 0 if name == WORLD else mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
        if i < 0 and name.startswith("body#") and name[5:].isdigit() and int(name[5:]) < m.nbody:
            i = int(name[5:])  # our name of an unnamed body: its id, bodies numbered in document order
        if i < 0:
            raise InputError(f"{path}: MuJoCo's model has no body {name!r}")
        ids.append(i)
    ib, it = ids
    path_bodies = []
    b = it
    while b != ib:
        if b == 0:
            raise InputError(f"{path}: MuJoCo: body {tip!r} is not below {base!r}")
        path_bodies.append(b)
        b = int(m.body_parentid[b])
    adr = []
    for b in reversed(path_bodies):
        for j in range(m.body_jntadr[b], m.body_jntadr[b] + m.body_jntnum[b]):
            if int(m.jnt_type[j]) not in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
                raise InputError(f"{path}: MuJoCo: joint {j} on the chain is not hinge or slide")
            adr.append(int(m.jnt_qposadr[j]))
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    if Q.shape[1] != len(adr):
        raise InputError(f"{path}: MuJoCo's chain {base} -> {tip} has {len(adr)} joints, Q has {Q.shape[1]}")
    out = np.empty((Q.shape[0], 4, 4))
    for k in range(Q.shape[0]):
        d.qpos[:] = m.qpos0
        d.qpos[adr] = Q[k]
        mujoco.mj_kinematics(m, d)
        T = []
        for i in (ib, it):
            F = np.eye(4)
            F[:3, :3] = d.xmat[i].reshape(3, 3)
            F[:3, 3] = d.xpos[i]
            T.append(F)
        out[k] = lie.inv(T[0]) @ T[1]
    return out


def pinocchio_fk(path: str, base: str, tip: str, names, Q) -> np.ndarray:
    """Pinocchio's FK from its own MJCF parse (buildModelFromMJCF): tip body pose in the base body, q by joint name."""
    import pinocchio as pin

    from poe2dh.checks._pinocchio import link_frame, quiet_stderr

    try:
        with quiet_stderr():
            pm = pin.buildModelFromMJCF(path)
    except Exception as e:  # Pinocchio raises assorted types on what it cannot parse
        raise InputError(f"{path}: Pinocchio cannot parse this MJCF: {str(e).splitlines()[0]}") from None
    data = pm.createData()
    fb = None if base == WORLD else link_frame(pm, base, path)
    ft = link_frame(pm, tip, path)
    slots, nxt, left = [], 0, 0
    for name in names:
        # Pinocchio joins the joints of one body into "Composite_<first joint>", whose q is theirs in order.
        if pm.existJointName(name) or pm.existJointName("Composite_" + name):
            jm = pm.joints[pm.getJointId(name if pm.existJointName(name) else "Composite_" + name)]
            nxt, left = jm.idx_q, jm.nq
        elif left <= 0:
            raise InputError(f"{path}: Pinocchio's model has no joint {name!r}")
        slots.append(nxt)
        nxt, left = nxt + 1, left - 1
    q0 = pin.neutral(pm)
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    out = np.empty((Q.shape[0], 4, 4))
    for k in range(Q.shape[0]):
        qp = q0.copy()
        qp[slots] = Q[k]
        pin.framesForwardKinematics(pm, data, qp)
        Tt = data.oMf[ft]
        out[k] = (Tt if fb is None else data.oMf[fb].actInv(Tt)).homogeneous
    return out
