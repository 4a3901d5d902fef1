"""The xacro sandbox: ``${...}`` and ``$(eval ...)`` evaluated from their syntax tree, never by Python's eval.

* :mod:`~poe2dh.sandbox.evaluator` -- the whitelist evaluator, and the guard that confines a xacro
  expansion's file access to the model's folders;
* :mod:`~poe2dh.sandbox.limits` -- what one operation and one whole expansion may cost.
"""
