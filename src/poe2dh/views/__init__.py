"""For people: how models print and show (``display``), text renderings of POE models, the side-by-side
``show``, and pictures of the frames.

:mod:`~poe2dh.views.plot` needs matplotlib (the ``plot`` extra) and imports it only when drawing.
"""

from poe2dh.views import display  # noqa: F401  (fills the core's renderer table: print(model))
from poe2dh.views.show import show_text
from poe2dh.views.text import poe_text

__all__ = ["poe_text", "show_text"]
