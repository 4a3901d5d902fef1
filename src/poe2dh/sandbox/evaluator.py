"""xacro without running the file's Python: a whitelist evaluator for ``${...}`` and ``$(eval ...)``.

xacro evaluates every ``${...}`` with Python's ``eval`` behind a check on
``__`` names, which a file can walk around (``().__class__`` spelt through
``getattr``-free attribute chains, format strings, ...); ``$(env VAR)`` and
``xacro.load_yaml`` put the environment and any readable file into the output.
A robot description needs none of that, so by default poe2dh evaluates
expressions itself from their syntax tree: numbers, strings, booleans,
properties, arithmetic, comparisons, ``a if c else b``, ``and``/``or``/``not``,
the ``math`` module, a few pure built-ins (abs, min, max, round, int, float,
str, bool, len, sum, sorted, list, dict, tuple), indexing, and lists, tuples
and dicts of those.  Anything else is refused, naming the expression.  ``$(env)``/``$(optenv)``
are refused; includes and ``load_yaml`` must stay inside the input's folder,
its package (the nearest folder above it holding package.xml) or a --package
folder.  ``trusted=True`` (the CLI's --trust-xacro) keeps xacro's own
evaluation and only guards included files against entities, as before.
"""

from __future__ import annotations

import ast
import math
import os
import re
from contextlib import contextmanager

from poe2dh.errors import InputError
from poe2dh.textio.files import read_text, refuse_entities
from poe2dh.textio.roots import inside
from poe2dh.sandbox.limits import (
    BOUNDED,
    Budget,
    MAX_BITS,
    MAX_EXPR,
    MAX_ITEMS,
    Refused,
    bounded_round,
    bounded_sum,
    check_value,
    size_of,
)

__all__ = ['guard', 'evaluate', 'Refused']


#: Macro calls one expansion may make: a macro calling another twice, 30 deep, is 2^30 calls from a 2 KB
#: file (minutes, then all memory); a real robot description makes hundreds (measured: 20000 calls of this
#: bomb take about a second, as long as expanding a small arm).
MAX_MACRO_CALLS = 20_000


_BUILTINS = (abs, min, max, round, int, float, str, bool, len, sorted, list, dict, tuple)


_METHODS = {
    str: {"lower", "upper", "strip", "lstrip", "rstrip", "split", "startswith", "endswith", "join"},
    dict: {"get", "keys", "values", "items"},
    list: {"index", "count"},
    tuple: {"index", "count"},
}


#: math functions whose integer arguments must stay small (their cost grows with them).
_MATH_SMALL = {"factorial": 1000, "comb": 10_000, "perm": 10_000}


_PCT_WIDTH = re.compile(r"%[-+ #0]*(\*|\d{4,})|%[-+ #0]*\d*\.(\*|\d{4,})")


class _Method:
    """A whitelisted method of a plain value, bound but not yet called."""

    def __init__(self, obj, name):
        self.obj, self.name = obj, name


class Evaluator:
    """Evaluate one expression's syntax tree against lookup(name) -> value (KeyError if undefined)."""

    def __init__(self, lookup, functions=None, namespaces=(), budget: Budget | None = None):
        self.lookup = lookup
        self.budget = budget or Budget()
        # id -> replacement callable: the whitelist, by identity (a property named 'abs' is not abs).
        self.functions = {id(f): f for f in _BUILTINS}
        for k, v in vars(math).items():
            if not k.startswith("_") and callable(v):
                self.functions[id(v)] = v
        self.functions[id(sum)] = bounded_sum
        self.functions[id(round)] = bounded_round
        for f in (math.prod, math.lcm):
            self.functions[id(f)] = BOUNDED[f]
        for orig, repl in (functions or {}).items():
            self.functions[id(orig)] = repl
        for repl in list(self.functions.values()):
            self.functions[id(repl)] = repl
        self._keep = list(functions or {})  # keep the originals alive, so their ids stay theirs
        self.namespaces = tuple(namespaces)

    def __call__(self, expr: str):
        if len(expr) > MAX_EXPR:
            raise Refused(f"an expression of more than {MAX_EXPR} characters")
        tree = ast.parse(expr.strip(), mode="eval")
        v = self.eval(tree.body)
        if isinstance(v, _Method) or id(v) in self.functions:
            raise Refused("a function that is not called")
        v = self._value(v)
        self.budget.charge(v)
        return v

    def _value(self, v):
        return check_value(v, self.budget)

    def eval(self, node):
        meth = getattr(self, "_" + type(node).__name__, None)
        if meth is None:
            raise Refused(_describe(node))
        return meth(node)

    # -- leaves
    def _Constant(self, n):
        if isinstance(n.value, (bytes, complex)) or n.value is Ellipsis:
            raise Refused(f"a {type(n.value).__name__} literal")
        return self._value(n.value)

    def _Name(self, n):
        if n.id.startswith("_"):
            raise Refused(f"the name {n.id!r}")
        try:
            v = self.lookup(n.id)
        except KeyError:
            raise NameError(f"name '{n.id}' is not defined") from None
        return self._checked(v, n.id)

    def _checked(self, v, what):
        # A whitelisted function becomes its replacement here, not at the call: passed as an
        # argument (sorted(key=...)), the original must never be reachable.
        if id(v) in self.functions:
            return self.functions[id(v)]
        if isinstance(v, self.namespaces) or isinstance(v, _Method):
            return v
        if callable(v) and not isinstance(v, (str, list, tuple, dict)):
            raise Refused(f"the function {what!r}")
        try:
            return self._value(v)
        except Refused as e:
            raise Refused(f"{what!r} is {e}") from None

    def _Attribute(self, n):
        obj = self.eval(n.value)
        name = n.attr
        if name.startswith("_"):
            raise Refused(f"the attribute {name!r}")
        if isinstance(obj, self.namespaces):  # xacro namespaces: math.pi, xacro.arg, ns.property
            try:
                v = obj[name]
            except KeyError:
                raise NameError(f"name '{name}' is not defined") from None
            return self._checked(v, name)
        for base, names in _METHODS.items():
            if isinstance(obj, base) and name in names:
                return _Method(obj, name)
        if isinstance(obj, dict) and type(obj) is not dict:  # xacro's YAML dicts: dotted keys
            return self._checked(obj[name], name)
        raise Refused(f"the attribute {name!r} of a {type(obj).__name__}")

    def _Subscript(self, n):
        obj = self.eval(n.value)
        key = self.eval(n.slice)
        if not isinstance(obj, (str, list, tuple, dict)) and not isinstance(obj, self.namespaces):
            raise Refused(f"indexing a {type(obj).__name__}")
        if isinstance(key, str) and key.startswith("_") and not isinstance(obj, dict):
            raise Refused(f"the key {key!r}")
        return self._checked(obj[key], "an item")

    def _Slice(self, n):
        parts = [None if p is None else self.eval(p) for p in (n.lower, n.upper, n.step)]
        if not all(p is None or isinstance(p, int) for p in parts):
            raise Refused("a slice with non-integer bounds")
        return slice(*parts)

    # -- containers
    def _List(self, n):
        return self._value([self.eval(e) for e in n.elts])

    def _Tuple(self, n):
        return self._value(tuple(self.eval(e) for e in n.elts))

    def _Dict(self, n):
        if any(k is None for k in n.keys):
            raise Refused("'**' in a dict")
        return self._value({self.eval(k): self.eval(v) for k, v in zip(n.keys, n.values)})

    # -- operators
    def _UnaryOp(self, n):
        v = self.eval(n.operand)
        if isinstance(n.op, ast.Not):
            return not v
        if not isinstance(v, (int, float)):
            raise Refused(f"a unary operator on a {type(v).__name__}")
        return self._value({ast.UAdd: lambda x: +x, ast.USub: lambda x: -x, ast.Invert: lambda x: ~x}
                            [type(n.op)](v))

    def _BinOp(self, n):
        a, b = self.eval(n.left), self.eval(n.right)
        op = type(n.op)
        if op is ast.MatMult:
            raise Refused("the '@' operator")
        for v in (a, b):
            if not isinstance(v, (int, float, str, list, tuple)) or isinstance(v, dict):
                raise Refused(f"an operator on a {type(v).__name__}")
        # Bound what the operation would build before Python builds it.
        if op is ast.Mult and (isinstance(a, int) and size_of(b) or isinstance(b, int) and size_of(a)):
            if max(size_of(a), size_of(b)) * max(a if isinstance(a, int) else b, 0) > MAX_ITEMS:
                raise Refused(f"a value of more than {MAX_ITEMS} items")
        if op is ast.Add and size_of(a) + size_of(b) > MAX_ITEMS:
            raise Refused(f"a value of more than {MAX_ITEMS} items")
        if op is ast.Pow and isinstance(a, int) and isinstance(b, int) and b > 0 and abs(a) > 1:
            if b * abs(a).bit_length() > MAX_BITS:
                raise Refused(f"an integer of more than {MAX_BITS} bits")
        if op is ast.LShift and isinstance(b, int) and b > MAX_BITS:
            raise Refused(f"an integer of more than {MAX_BITS} bits")
        if op is ast.Mod and isinstance(a, str) and _PCT_WIDTH.search(a):
            raise Refused("a '%' format with a width or precision of 1000 or more")
        fn = {ast.Add: lambda x, y: x + y, ast.Sub: lambda x, y: x - y, ast.Mult: lambda x, y: x * y,
              ast.Div: lambda x, y: x / y, ast.FloorDiv: lambda x, y: x // y, ast.Mod: lambda x, y: x % y,
              ast.Pow: lambda x, y: x ** y, ast.LShift: lambda x, y: x << y, ast.RShift: lambda x, y: x >> y,
              ast.BitAnd: lambda x, y: x & y, ast.BitOr: lambda x, y: x | y, ast.BitXor: lambda x, y: x ^ y}[op]
        if isinstance(a, str) and op is ast.Mod:
            b = tuple(self._value(x) for x in b) if isinstance(b, tuple) else self._value(b)
        return self._value(fn(a, b))

    def _BoolOp(self, n):
        is_and = isinstance(n.op, ast.And)
        v = None
        for e in n.values:
            v = self.eval(e)
            if bool(v) != is_and:
                return v
        return v

    def _Compare(self, n):
        ops = {ast.Eq: lambda x, y: x == y, ast.NotEq: lambda x, y: x != y, ast.Lt: lambda x, y: x < y,
               ast.LtE: lambda x, y: x <= y, ast.Gt: lambda x, y: x > y, ast.GtE: lambda x, y: x >= y,
               ast.In: lambda x, y: x in y, ast.NotIn: lambda x, y: x not in y,
               ast.Is: lambda x, y: x is y, ast.IsNot: lambda x, y: x is not y}
        left = self.eval(n.left)
        for op, right_node in zip(n.ops, n.comparators):
            right = self.eval(right_node)
            if not ops[type(op)](left, right):
                return False
            left = right
        return True

    def _IfExp(self, n):
        return self.eval(n.body) if self.eval(n.test) else self.eval(n.orelse)

    def _Call(self, n):
        fn = self.eval(n.func)
        args = []
        for a in n.args:
            if isinstance(a, ast.Starred):
                raise Refused("'*' arguments")
            args.append(self.eval(a))
        kwargs = {}
        for k in n.keywords:
            if k.arg is None:
                raise Refused("'**' arguments")
            kwargs[k.arg] = self.eval(k.value)
        if isinstance(fn, _Method):
            if fn.name == "join" and sum(size_of(x) + len(fn.obj) for x in args[0] if isinstance(x, str)) > MAX_ITEMS:
                raise Refused(f"a value of more than {MAX_ITEMS} items")
            return self._value(getattr(fn.obj, fn.name)(*args, **kwargs))
        f = self.functions.get(id(fn))
        if f is None:
            raise Refused(f"calling a {type(fn).__name__}")
        name = getattr(fn, "__name__", "")
        if f is getattr(math, name, None) and name in _MATH_SMALL:
            if any(isinstance(x, int) and abs(x) > _MATH_SMALL[name] for x in args):
                raise Refused(f"math.{name} of more than {_MATH_SMALL[name]}")
        v = f(*args, **kwargs)
        if isinstance(v, (map, filter, zip, range)):
            v = list(v)
        return self._checked(v, name or "a call")


def _describe(node) -> str:
    kinds = {"Lambda": "lambda", "ListComp": "a comprehension", "SetComp": "a comprehension",
             "DictComp": "a comprehension", "GeneratorExp": "a generator", "NamedExpr": "':='",
             "JoinedStr": "an f-string", "Set": "a set", "Starred": "'*'", "Await": "await",
             "Yield": "yield", "YieldFrom": "yield"}
    return kinds.get(type(node).__name__, f"a {type(node).__name__} expression")


class _Namespace(dict):
    """A read-only table of names reached with a dot (math.cos)."""


_MATH = _Namespace({k: v for k, v in vars(math).items() if not k.startswith("_")})


_BASE_NAMES = {"true": True, "True": True, "false": False, "False": False, "math": _MATH, **_MATH,
               **{f.__name__: f for f in _BUILTINS}, "sum": sum}


def evaluate(expr: str, names: dict | None = None, functions: dict | None = None):
    """Value of a Python-syntax expression over names, the math module and the whitelisted built-ins."""
    names = names or {}

    def lookup(k):
        return names[k] if k in names else _BASE_NAMES[k]

    return Evaluator(lookup, functions, namespaces=(_Namespace,))(expr)


def _package_root(folder: str) -> str | None:
    """The nearest folder at or above folder holding a package.xml (the input's own package), if any."""
    d = folder
    while True:
        if os.path.isfile(os.path.join(d, "package.xml")):
            return d
        parent = os.path.dirname(d)
        if parent == d:
            return None
        d = parent


def _excerpt(s: str, limit: int = 80) -> str:
    return repr(s if len(s) <= limit else s[:limit] + "...")


class _Confinement:
    """The hooks guard puts into xacro for one expansion: each refusal is remembered, the first one reported.

    Bounded whether trusted or not: macro calls and the text the substitutions produce (time and
    memory, not code).  Unless trusted: expressions through :class:`Evaluator`, no ``$(env)``, files
    only from the roots.
    """

    def __init__(self, xacro, sa, path: str, roots: list, trusted: bool):
        self.xacro, self.sa, self.path, self.roots, self.trusted = xacro, sa, path, roots, trusted
        self.refused: list[str] = []
        self.calls = 0
        self.budget = Budget()
        self.orig = {"safe_eval": xacro.safe_eval, "get_include_files": xacro.get_include_files,
                     "eval_extension": xacro.eval_extension, "_eval": sa._eval,
                     "handle_macro_call": xacro.handle_macro_call, "eval_text": xacro.eval_text,
                     "load_yaml": xacro.load_yaml}
        gsyms = xacro._global_symbols
        ns = dict.get(gsyms, "xacro")
        # What an expression may call: load_yaml (confined), and xacro's own pure helpers.
        self.swaps = {self.orig["load_yaml"]: self.load_yaml}
        for owner in (gsyms, ns):
            f = dict.get(owner, "load_yaml") if owner is not None else None
            if f is not None:
                self.swaps[f] = self.load_yaml
        for k in ("arg", "tokenize", "dotify", "fatal", "abs_filename"):
            f = dict.get(ns, k) if ns is not None else None
            if f is not None:
                self.swaps[f] = f

    def refuse(self, msg):
        stack = self.xacro.filestack
        where = stack[-1] if stack and stack[-1] else None
        if where and os.path.realpath(where) != os.path.realpath(self.path):
            msg = f"in {where}: {msg}"
        if not self.refused:
            self.refused.append(msg)
        raise Refused(msg)

    def confined(self, filename, what):
        if not self.trusted and not inside(filename, self.roots):
            self.refuse(f"{what} {_excerpt(filename)} is outside the model's folder and the --package and --root "
                        "folders (pass --root DIR or --package NAME=DIR for it, or --trust-xacro)")

    def eval_text(self, text, symbols):
        # Every attribute and text of the output passes here.
        out = self.orig["eval_text"](text, symbols)
        try:
            self.budget.charge_text(out)
        except Refused as e:
            self.refuse(str(e))
        return out

    def handle_macro_call(self, node, macros, symbols):
        self.calls += 1
        if self.calls > MAX_MACRO_CALLS:
            self.refuse(f"more than {MAX_MACRO_CALLS} macro calls (a macro expanding into copies of itself?)")
        return self.orig["handle_macro_call"](node, macros, symbols)

    def load_yaml(self, filename):
        full = self.xacro.abs_filename_spec(str(filename))
        self.confined(full, "load_yaml of")
        read_text(full)  # the size limit, UTF-8
        return self.orig["load_yaml"](full)

    def include_files(self, spec, symbols):
        for filename in self.orig["get_include_files"](spec, symbols):
            self.confined(filename, "include of")
            if os.path.isfile(filename):
                try:
                    refuse_entities(read_text(filename), filename)
                except InputError as e:
                    self.refused.append(f"in an included file: {e}")
                    raise
            yield filename

    def safe_eval(self, expr, globals, locals=None):
        def lookup(k):
            if locals is not None and k in locals:
                return locals[k]
            return globals[k]

        try:
            return Evaluator(lookup, self.swaps, namespaces=(self.xacro.NameSpace,), budget=self.budget)(expr)
        except Refused as e:
            if self.refused and str(e) == self.refused[-1]:
                raise
            self.refuse(f"xacro expression {_excerpt(expr)} uses {e}; poe2dh evaluates only numbers, strings, "
                        "properties, arithmetic, comparisons and math unless --trust-xacro")

    def eval_extension(self, s):
        for a in self.sa._collect_args(s):
            cmd = (a.split() or [""])[0]
            if cmd in ("env", "optenv"):
                self.refuse(f"xacro substitution {_excerpt(s)} reads the environment; refused unless --trust-xacro")
        return self.orig["eval_extension"](s)

    def eval_subst(self, s, context):
        sa = self.sa
        args = context.get("arg", {})

        def arg(name):
            return sa.convert_value(args[name], "auto")

        names = {k: sa.convert_value(v, "auto") for k, v in args.items()}
        names["arg"] = arg
        try:
            return str(evaluate(s, names, {arg: arg}))
        except Refused as e:
            self.refuse(f"xacro substitution '$(eval {s})' uses {e}; refused unless --trust-xacro")

    def install(self) -> None:
        x = self.xacro
        x.get_include_files, x.handle_macro_call, x.eval_text = self.include_files, self.handle_macro_call, \
            self.eval_text
        if not self.trusted:
            x.safe_eval, x.eval_extension, self.sa._eval = self.safe_eval, self.eval_extension, self.eval_subst

    def remove(self) -> None:
        x, orig = self.xacro, self.orig
        x.safe_eval, x.get_include_files = orig["safe_eval"], orig["get_include_files"]
        x.eval_extension, self.sa._eval = orig["eval_extension"], orig["_eval"]
        x.handle_macro_call, x.eval_text = orig["handle_macro_call"], orig["eval_text"]


@contextmanager
def guard(path: str, packages: dict | None = None, trusted: bool = False, label: str | None = None, roots=()):
    """While xacrodoc expands path: safe evaluation and confined file access (unless trusted).

    Files may come from path's folder, its package, the packages' folders and the roots (--root).

    A refusal surfaces as InputError naming label (default path; and the included file it happened
    in), whatever xacro wraps it in on the way out.
    """
    import xacro
    from xacro import substitution_args as sa

    folder = os.path.realpath(os.path.dirname(os.path.abspath(path)))
    allowed = [folder] + [os.path.realpath(d) for d in (packages or {}).values()]
    allowed += [os.path.realpath(d) for d in roots]
    pkg = _package_root(folder)
    if pkg:
        allowed.append(pkg)
    hooks = _Confinement(xacro, sa, path, allowed, trusted)
    hooks.install()
    try:
        yield
    except Exception:
        if hooks.refused:
            raise InputError(f"{label or path}: {hooks.refused[0]}") from None
        raise
    finally:
        hooks.remove()
