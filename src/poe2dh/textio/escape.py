"""Names (robot, link, joint) rendered safely into each output language.

A name comes from the input file and may hold anything: line breaks, quotes,
comment markers, ANSI escapes, bidirectional overrides.  Each writer passes
every name through the function for its target, so a name can never end a
comment or string, start a statement, forge a line of a table or drive a
terminal.  Where the target can hold the name exactly (XML attributes, MATLAB
and Python strings, JSON/YAML scalars) it does; elsewhere non-printable
characters are shown as Python-style escapes (``\n``, ``\x1b``, ``\u202e``).
"""

from __future__ import annotations

import re

from poe2dh.errors import InputError

__all__ = ['visible', 'unvisible', 'terminal', 'matlab_str', 'xml_comment', 'xml_attr', 'xml_attr_text', 'latex',
           'xml_text', 'markdown', 'yaml_str', 'py_str', 'csv_name', 'csv_name_read']


_TEX_SPECIAL = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
                "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}",
                "<": r"\textless{}", ">": r"\textgreater{}", "|": r"\textbar{}", '"': r"\textquotedbl{}"}


#: Characters XML 1.0 cannot hold at all, not even as character references.
_XML_INVALID = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def _esc(c: str) -> str:
    o = ord(c)
    return f"\\x{o:02x}" if o < 0x100 else f"\\u{o:04x}" if o < 0x10000 else f"\\U{o:08x}"


#: What visible() writes for a non-printable character, and unvisible() reads back.
_ESCAPE = re.compile(r"\\(?:x([0-9a-f]{2})|u([0-9a-f]{4})|U([0-9a-f]{8}))")


def _escaped_char(m) -> str | None:
    """The character an _ESCAPE match stands for, if visible() could have written it (else None: literal text)."""
    o = int(m.group(1) or m.group(2) or m.group(3), 16)
    if o > 0x10FFFF:
        return None
    c = chr(o)
    shortest = m.group(1) is not None if o < 0x100 else m.group(2) is not None if o < 0x10000 else True
    return c if shortest and (c == "\\" or not c.isprintable()) else None


def visible(s) -> str:
    """s on one line with every non-printable character (controls, line separators, bidi overrides, NUL,
    lone surrogates) escaped as ``\\xNN``, ``\\uNNNN`` or ``\\UNNNNNNNN``.

    Reversible (:func:`unvisible`): a backslash that would read as such an escape is itself written
    ``\\x5c``; every other backslash stays as it is.
    """
    s = str(s)
    if s.isprintable() and "\\" not in s:
        return s
    out, k = [], 0
    for m in _ESCAPE.finditer(s):  # literal text that looks like an escape: its backslash is escaped
        if _escaped_char(m) is not None:
            out.append(_visible_run(s[k:m.start()]) + "\\x5c")
            k = m.start() + 1
    out.append(_visible_run(s[k:]))
    return "".join(out)


def _visible_run(s: str) -> str:
    return "".join(c if c.isprintable() else _esc(c) for c in s)


def unvisible(s: str) -> str:
    """The text visible() was given: its escapes read back, any other backslash kept."""
    if "\\" not in s:
        return s
    return _ESCAPE.sub(lambda m: _escaped_char(m) or m.group(), s)


#: A spreadsheet cell starting with one of these is a formula (=, +, -, @) or starts one after a tab/CR.
_FORMULA_START = ("=", "+", "-", "@", "\t", "\r", "'")


def csv_name(s) -> str:
    """A name cell a spreadsheet shows as text: visible(s), with a leading ' where s starts a formula.

    The quote is OWASP's remedy for CSV injection; ' itself is in the list so
    that csv_name_read (strip one leading ') reads back every name unchanged.
    """
    s = visible(s)
    return "'" + s if s.startswith(_FORMULA_START) else s


def csv_name_read(s: str) -> str:
    """The name a csv_name cell holds (its escapes read back)."""
    return unvisible(s[1:] if s.startswith("'") else s)


def matlab_str(s) -> str:
    """A MATLAB char vector equal to s: '...' with '' for ', non-printables as char(N) pieces."""
    s = str(s)
    if s.isprintable():
        return "'" + s.replace("'", "''") + "'"
    parts, run = [], ""
    for c in s:
        if c.isprintable():
            run += c
        else:
            if run:
                parts.append("'" + run.replace("'", "''") + "'")
                run = ""
            parts.append(f"char({ord(c)})")
    if run:
        parts.append("'" + run.replace("'", "''") + "'")
    return "[" + " ".join(parts) + "]"


def xml_comment(s) -> str:
    """Text safe inside <!-- ... -->: one line, no '--' (which XML forbids there), not ending in '-'."""
    t = visible(s)
    while "--" in t:
        t = t.replace("--", "- -")
    return t + " " if t.endswith("-") else t


def xml_attr(s, what: str) -> str:
    """s as a quoted XML attribute value that parses back to s exactly: quoteattr's quoting, and every
    non-printable character (tab, line breaks, U+0085, U+2028, bidi overrides) as a character reference,
    which attribute-value normalisation leaves alone; InputError naming what if XML 1.0 cannot hold s."""
    from xml.sax.saxutils import quoteattr  # imports urllib.request: ~0.1 s of start-up, XML writers only

    return "".join(c if c.isprintable() else f"&#{ord(c)};" for c in quoteattr(xml_attr_text(s, what)))


def xml_text(s, what: str) -> str:
    """s as XML element text that parses back to s exactly: &, < and > escaped, every non-printable character
    (tab, line breaks, U+0085, U+2028, bidi overrides) as a character reference; InputError naming what if
    XML 1.0 cannot hold s."""
    from xml.sax.saxutils import escape

    return "".join(c if c.isprintable() else f"&#{ord(c)};" for c in escape(xml_attr_text(s, what)))


def xml_attr_text(s, what: str) -> str:
    """s itself if XML 1.0 can hold it (quoteattr does the quoting); InputError naming what otherwise."""
    s = str(s)
    m = _XML_INVALID.search(s)
    if m:
        raise InputError(f"{what} {visible(s)!r} holds {_esc(m.group())}, which XML 1.0 cannot represent; "
                         "rename it to write an XML format (URDF, MJCF, SDFormat)")
    return s


def latex(s) -> str:
    """Text for LaTeX text mode: specials escaped, non-printables shown as escapes."""
    return "".join(_TEX_SPECIAL.get(c, c) for c in visible(s))


def markdown(s, code: bool = False) -> str:
    """Text for a GFM table cell: one line, '|' escaped; outside code spans, markup and HTML escaped too."""
    t = visible(s)
    if code:  # inside `...`: only the table's '|' matters, and a backtick would end the span
        return t.replace("|", "\\|").replace("`", "'")
    # Not at a line start (the caption starts with '**'): emphasis, links, strikethrough and '|' matter.
    t = re.sub(r"([\\`*\[\]|~])", r"\\\1", t)
    return t.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def yaml_str(s) -> str:
    """A YAML double-quoted scalar equal to s (non-printables escaped: YAML treats U+0085/U+2028 as line breaks)."""
    out = ['"']
    for c in str(s):
        if c == '"' or c == "\\":
            out.append("\\" + c)
        elif c.isprintable() and c not in "\ufeff":
            out.append(c)
        else:
            o = ord(c)
            out.append(f"\\x{o:02x}" if o < 0x100 else f"\\u{o:04x}" if o < 0x10000 else f"\\U{o:08x}")
    out.append('"')
    return "".join(out)


def py_str(s) -> str:
    """A Python string literal equal to s (repr escapes every non-printable character)."""
    return repr(str(s))


def terminal(text: str) -> str:
    """Text for stdout: line breaks and tabs kept, every other non-printable character escaped.

    The last line of defence for reports that echo names (verify, calibrate, identifiability, compare);
    the machine formats hold no raw non-printable character, and an escape inside a JSON or YAML
    string reads back as the same character (hence \\uXXXX, which both spell the same way).
    """
    def u(c):
        o = ord(c)
        if o < 0x10000:
            return f"\\u{o:04x}"
        o -= 0x10000  # a surrogate pair, as JSON spells a character beyond the BMP
        return f"\\u{0xd800 + (o >> 10):04x}\\u{0xdc00 + (o & 0x3ff):04x}"

    return "".join(c if c.isprintable() or c in "\n\t" else u(c) for c in text)
