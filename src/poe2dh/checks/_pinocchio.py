"""Pinocchio helpers shared by the oracles: a quiet C++ stderr while it parses, a link's frame id."""

from __future__ import annotations

import contextlib
import os

from poe2dh.errors import VerificationError


@contextlib.contextmanager
def quiet_stderr():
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


def link_frame(pm, link: str, where: str) -> int:
    """Pinocchio frame id of a URDF link: its BODY frame (a joint may share the link's name)."""
    import pinocchio as pin

    if pm.existFrame(link, pin.FrameType.BODY):
        return pm.getFrameId(link, pin.FrameType.BODY)
    ids = [i for i, f in enumerate(pm.frames) if f.name == link]
    if len(ids) != 1:
        raise VerificationError(f"{where}: Pinocchio's model has no unique frame for link {link!r}")
    return ids[0]
