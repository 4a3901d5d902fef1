"""The file formats: one module per format, its reader and writer side by side.

* :mod:`~poe2dh.formats.urdf` (reader, D-H writer, calibrated URDF), :mod:`~poe2dh.formats.xacro` (read
  through the sandbox), :mod:`~poe2dh.formats.mjcf`, :mod:`~poe2dh.formats.sdf` (read by Drake);
* POE models: :mod:`~poe2dh.formats.poe_matrix`, :mod:`~poe2dh.formats.poe_json`;
* D-H tables, read back exactly: :mod:`~poe2dh.formats.dh_json`, :mod:`~poe2dh.formats.dh_csv`,
  :mod:`~poe2dh.formats.dh_yaml`;
* tables for people and scripts for other tools, written only: :mod:`~poe2dh.formats.text`,
  :mod:`~poe2dh.formats.markdown`, :mod:`~poe2dh.formats.latex`, :mod:`~poe2dh.formats.matlab`,
  :mod:`~poe2dh.formats.rtb`;
* shared by them: :mod:`~poe2dh.formats.table` (a table as rows, fields and units),
  :mod:`~poe2dh.formats.chain` (what a robot file's reader fills).

Which module reads a given file and which writes a ``--format`` name is :mod:`poe2dh.io`'s business.
"""
