"""What a safe xacro expansion may cost: the bounds on each operation and on the whole expansion.

A file must not be able to exhaust memory or time, not only through the size of one value
(``"x" * 10**12``, ``9 ** 9 ** 9``) but through the cost of an operation whose result is small
(``round(1, -10**9)``, ``math.prod`` of many large integers), through checking the same large value
over and over (``[big, big, ...]``), or through copying a large property into the text many times.
"""

from __future__ import annotations

import math
import re

__all__ = ['Budget', 'Refused', 'MAX_ITEMS', 'MAX_BITS', 'MAX_EXPR', 'MAX_TOTAL_ITEMS', 'MAX_TEXT',
           'MAX_ROUND_DIGITS']


#: Largest string, list or dict an expression may build, and largest integer (bits): a file must not be
#: able to exhaust memory or time with '"x" * 10**12' or '9 ** 9 ** 9'.
MAX_ITEMS = 1_000_000


MAX_BITS = 4096


MAX_EXPR = 10_000

#: What one expansion's expressions may produce in all (items, as Budget.deep_size counts them), and the text its
#: substitutions may produce in all (characters; a model's text is at most MAX_BYTES): a 12 KB file
#: referencing a 1 MB property 2000 times is 2 GB of text otherwise (3 GB of memory when measured).
MAX_TOTAL_ITEMS = 16 * MAX_ITEMS


MAX_TEXT = 16 * 1024 * 1024

#: round()'s ndigits: its cost grows with 10**|ndigits| (round(1, -10**9) runs for minutes); a float has 17 digits.
MAX_ROUND_DIGITS = 400


_XML_INVALID = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


class Refused(Exception):
    """An expression uses something the safe evaluator does not allow."""


def size_of(v) -> int:
    return len(v) if isinstance(v, (str, list, tuple, dict)) else 0


def _kids(x) -> list:
    """The items of a container (a dict's keys and values), read through the base types (no user code)."""
    if isinstance(x, dict):
        return list(dict.keys(x)) + list(dict.values(x))
    return list(list.__iter__(x)) if isinstance(x, list) else list(tuple.__iter__(x))


class Budget:
    """The work of one expansion: what its expressions produce (MAX_TOTAL_ITEMS) and its substitutions'
    text (MAX_TEXT), and each container's size, counted once (a value holds only values; none is
    ever changed), so that checking [big, big, ...] costs its length, not its length times big's."""

    def __init__(self):
        self.items = self.text = 0
        self._sizes: dict = {}  # id -> (container, deep size); the container is kept so its id stays its own

    def deep_size(self, root) -> int:
        """Characters and items in root, nested containers counted each time they occur (what str(root)
        costs), capped at MAX_ITEMS + 1."""
        cap, sizes = MAX_ITEMS + 1, self._sizes
        if not isinstance(root, (list, tuple, dict)):
            return len(root) if isinstance(root, str) else 1
        stack = [(root, False)]
        while stack:  # post-order: a container's size once its containers' sizes are known
            x, ready = stack.pop()
            known = sizes.get(id(x))
            if known is not None and known[0] is x:
                continue
            kids = _kids(x)
            if not ready:
                stack.append((x, True))
                stack.extend((k, False) for k in kids if isinstance(k, (list, tuple, dict)))
                continue
            total = 1 + len(kids)
            for k in kids:
                total += (sizes[id(k)][1] if isinstance(k, (list, tuple, dict)) else
                          len(k) if isinstance(k, str) else 1)
                if total > cap:
                    total = cap
                    break
            sizes[id(x)] = (x, total)
        return sizes[id(root)][1]

    def charge(self, v) -> None:
        """Count an expression's result against MAX_TOTAL_ITEMS (each use: text substitution copies it); a
        string goes into the XML text, so it must not hold what XML cannot (a NUL, a lone surrogate)."""
        if isinstance(v, str) and not v.isprintable():
            bad = _XML_INVALID.search(v)
            if bad:
                c = bad.group()
                what = ("a NUL character" if c == "\0" else f"a lone surrogate ({c!r})" if "\ud800" <= c <= "\udfff"
                        else f"the control character {c!r}")
                raise Refused(f"a string holding {what}, which XML cannot hold")
        self.items += self.deep_size(v)
        if self.items > MAX_TOTAL_ITEMS:
            raise Refused(f"more than {MAX_TOTAL_ITEMS} items produced by the file's expressions in all "
                          "(a large property used many times?)")

    def charge_text(self, s) -> None:
        self.text += len(s) if isinstance(s, str) else 0
        if self.text > MAX_TEXT:
            raise Refused(f"more than {MAX_TEXT} characters of expanded text (a large property used many times?)")


def check_value(v, budget: Budget | None = None):
    """v if it is plain data poe2dh lets an expression produce, else Refused."""
    if isinstance(v, bool) or v is None or isinstance(v, float):
        return v
    if isinstance(v, int):
        if v.bit_length() > MAX_BITS:
            raise Refused(f"an integer of more than {MAX_BITS} bits")
        return v
    if isinstance(v, (str, list, tuple, dict)):
        if (budget or Budget()).deep_size(v) > MAX_ITEMS:
            raise Refused(f"a value of more than {MAX_ITEMS} items")
        return v
    raise Refused(f"a value of type {type(v).__name__}")


def bounded_round(x, ndigits=None):
    if isinstance(ndigits, int) and abs(ndigits) > MAX_ROUND_DIGITS:
        raise Refused(f"round() to more than {MAX_ROUND_DIGITS} digits")
    return round(x, ndigits) if ndigits is not None else round(x)


def _bits_bounded(f):
    """math.prod / math.lcm with their integer arguments' bits summed (a bound on the result's) checked first:
    math.prod([1 << 4000] * 499990) is a 2e9-bit integer, built one multiplication at a time."""
    def call(*args, **kwargs):
        values = list(args[0]) if f is math.prod and args else list(args)
        if sum(v.bit_length() for v in values + list(kwargs.values()) if isinstance(v, int)) > MAX_BITS:
            raise Refused(f"math.{f.__name__} of integers of more than {MAX_BITS} bits in all")
        return f(values, *args[1:], **kwargs) if f is math.prod else f(*values, **kwargs)
    return call


def bounded_sum(values, start=0):
    """sum() of numbers only (summing lists or strings is quadratic)."""
    if not isinstance(start, (int, float)):
        raise Refused("sum() of anything but numbers")
    return sum(values, start)


BOUNDED = {f: _bits_bounded(f) for f in (math.prod, math.lcm)}
