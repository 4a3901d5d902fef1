"""How text enters and leaves the process, for every layer above: nothing here knows a robot.

* :mod:`~poe2dh.textio.files` -- bounded reads of regular files, strict JSON and numbers, atomic writes, stdout;
* :mod:`~poe2dh.textio.encoding` -- UTF-8 that no encoding declaration contradicts, strings without NUL;
* :mod:`~poe2dh.textio.escape` -- one escaping rule per output language (XML, LaTeX, MATLAB, a terminal, ...);
* :mod:`~poe2dh.textio.roots` -- which folders a model's includes may come from, and the check each passes.
"""
