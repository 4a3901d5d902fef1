"""What text poe2dh reads: UTF-8 that no encoding declaration contradicts, and strings (names, units)
without a NUL or a lone surrogate."""

from __future__ import annotations

import re

from poe2dh.errors import InputError

__all__ = ['check_declared_encoding', 'check_strings', 'check_text']


#: An XML declaration's encoding (the declaration must open the document: XML 1.0, section 2.8).
_XML_ENCODING = re.compile(rb"\A(?:\xef\xbb\xbf)?<\?xml[ \t\r\n][^>]*?\bencoding[ \t\r\n]*=[ \t\r\n]*([\"'])"
                           rb"([^\"'>]{0,64})\1")


def check_declared_encoding(data: bytes, text: str, where: str) -> None:
    """InputError naming both encodings when an XML declaration names one the bytes are not in.

    poe2dh reads UTF-8; a parser that honours the declaration (lxml on the file, urdfdom, MuJoCo) would
    read other characters from the same bytes (UTF-8 'ö' declared ISO-8859-1 is 'Ã¶'), so the file
    means two things.  A declaration that reads the bytes as the same text (ASCII text declared
    ISO-8859-1) is fine."""
    m = _XML_ENCODING.match(data)
    if m is None:
        return
    import codecs

    name = m.group(2).decode("ascii", "replace")
    try:
        codec = codecs.lookup(name)
    except LookupError:
        raise InputError(f"{where}: declares encoding {name!r}, which poe2dh does not know; the file is UTF-8: "
                         "declare encoding=\"UTF-8\" (or none)") from None
    if codec.name == "utf-8":
        return
    body = data[3:] if data.startswith(codecs.BOM_UTF8) else data
    try:
        other = body.decode(codec.name)
    except (UnicodeDecodeError, ValueError):
        other = None
    if other == text:
        return
    at = next((i for i, (a, b) in enumerate(zip(text, other or "")) if a != b), min(len(text), len(other or "")))
    shown = f" (character {at}: {text[at:at + 1]!r} as UTF-8{f', {other[at:at + 1]!r} as {name}' if other else ''})"
    raise InputError(f"{where}: declares encoding {name!r} but its bytes are UTF-8 text that {name} reads "
                     f"{'differently' if other is not None else 'as invalid'}{shown if at < len(text) else ''}; "
                     "re-save it as UTF-8 with encoding=\"UTF-8\"")


def check_text(s: str, where: str) -> str:
    """s if it holds no NUL and no lone surrogate (JSON and YAML escapes can spell both, and no UTF-8
    file or XML parser can hold them); InputError naming where and the position otherwise."""
    if s.isprintable():
        return s
    for i, c in enumerate(s):
        if c == "\0" or "\ud800" <= c <= "\udfff":
            what = "a NUL character" if c == "\0" else f"a lone surrogate (\\u{ord(c):04x})"
            raise InputError(f"{where}: holds {what} at character {i}; names and units are text")
    return s


def check_strings(doc, where: str):
    """doc (parsed JSON or YAML) if no key or string in it holds a NUL or a lone surrogate (check_text)."""
    stack = [(doc, where)]
    while stack:
        x, at = stack.pop()
        if isinstance(x, str):
            check_text(x, at)
        elif isinstance(x, dict):
            for k, v in x.items():
                if isinstance(k, str):
                    check_text(k, f"{at}: key {k[:40]!r}")
                stack.append((v, f"{at}: {k!r}" if isinstance(k, str) and len(k) <= 40 else at))
        elif isinstance(x, list):
            stack.extend((v, f"{at}[{i}]") for i, v in enumerate(x))
    return doc
