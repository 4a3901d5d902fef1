"""Drake's own forward kinematics of an SDFormat model, as the verification oracle of SDF input."""

from __future__ import annotations

import numpy as np

from poe2dh.errors import InputError
from poe2dh.formats.sdf.reader import SDFChain, drake_plant

__all__ = ['ORACLE', 'drake_fk']

#: How verify names this oracle.
ORACLE = "drake (Drake's own parse of the SDFormat file: CalcRelativeTransform of the tip frame in the base frame)"


def drake_fk(chain: SDFChain, Q) -> np.ndarray:
    """Drake's FK: Q (N, n) = positions of the chain's joints -> (N, 4, 4) pose of the tip frame in the base frame.

    Drake parses again what the reader gave it (meshes never read) and computes
    ``CalcRelativeTransform(context, base frame, tip frame)`` at each configuration, the joints found
    by their names in its own plant and every other joint at its default: our reader's twists are
    not used (it read the plant at q = 0 only).
    """
    plant, _ = drake_plant(chain.path, chain.sdf_text, dict(chain.files), dict(chain.names), notes=False)
    frames = []
    for instance, name in chain.frames:
        if not (plant.HasModelInstanceNamed(instance) and
                plant.HasFrameNamed(name, plant.GetModelInstanceByName(instance))):
            raise InputError(f"{chain.path}: Drake's model has no frame {name!r} in {instance!r}")
        frames.append(plant.GetFrameByName(name, plant.GetModelInstanceByName(instance)))
    slots = []
    for instance, name in chain.joints:
        joint = plant.GetJointByName(name, plant.GetModelInstanceByName(instance))
        if joint.num_positions() != 1:
            raise InputError(f"{chain.path}: Drake's joint {name!r} has {joint.num_positions()} positions, expected 1")
        slots.append(joint.position_start())
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    if Q.shape[1] != len(slots):
        raise InputError(f"{chain.path}: Drake's chain has {len(slots)} joints, Q has {Q.shape[1]}")
    context = plant.CreateDefaultContext()
    q0 = plant.GetPositions(context)
    out = np.empty((Q.shape[0], 4, 4))
    for k in range(Q.shape[0]):
        q = q0.copy()
        q[slots] = Q[k]
        plant.SetPositions(context, q)
        out[k] = plant.CalcRelativeTransform(context, frames[0], frames[1]).GetAsMatrix4()
    return out
