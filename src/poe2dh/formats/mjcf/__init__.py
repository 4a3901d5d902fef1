"""MuJoCo MJCF: the reader (a chain of hinge/slide joints as a local POE model) and the D-H writer."""

from poe2dh.formats.mjcf.reader import MJCFChain, is_mjcf, load_chain
from poe2dh.formats.mjcf.writer import mjcf_text

__all__ = ["MJCFChain", "is_mjcf", "load_chain", "mjcf_text"]
