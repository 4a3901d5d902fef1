"""SDFormat: the reader (Drake's parse of the file, a chain read from its plant) and the D-H writer."""

from poe2dh.formats.sdf.reader import SDFChain, is_sdf, load_chain
from poe2dh.formats.sdf.writer import sdf_text

__all__ = ["SDFChain", "is_sdf", "load_chain", "sdf_text"]
