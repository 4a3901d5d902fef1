"""URDF: the reader (a chain as a local POE model), the D-H writer, and the calibrated-URDF writer."""

from poe2dh.formats.urdf.reader import URDFChain, load_chain, rpy_of
from poe2dh.formats.urdf.writer import urdf_limits, urdf_text

__all__ = ["URDFChain", "load_chain", "rpy_of", "urdf_limits", "urdf_text"]
