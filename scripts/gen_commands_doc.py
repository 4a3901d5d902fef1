"""Regenerate the usage line and option table of every section of docs/commands.md from the CLI parser.

Run after adding or changing an option:  python scripts/gen_commands_doc.py
The prose around each section's table is kept; only the ```text usage block and the table are rewritten.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from poe2dh.cli import build_parser  # noqa: E402


def cell(s: str) -> str:
    return s.replace("|", "\\|").replace("\n", " ")


def rows(parser: argparse.ArgumentParser) -> list[str]:
    out = ["| option | value | default | meaning |", "| --- | --- | --- | --- |"]
    for a in parser._actions:
        if isinstance(a, argparse._HelpAction):
            continue
        if not a.option_strings:
            out.append(f"| `{a.dest.upper()}` (positional) | {'files' if a.nargs in ('+', '*') else 'file'} | required | "
                       f"{cell(a.help or '')} |")
            continue
        names = ", ".join(f"`{o}`" for o in a.option_strings)
        if a.choices:
            value = " \\| ".join(f"`{c}`" for c in a.choices)
        elif a.nargs == 0:
            value = "flag"
        else:
            value = f"`{a.metavar or a.dest.upper()}`" + (" (repeatable)" if isinstance(a, argparse._AppendAction) else "")
        if a.nargs == 0:
            default = "off"
        elif a.default is None or a.default == argparse.SUPPRESS:
            default = "–"
        else:
            default = f"`{a.default}`"
        out.append(f"| {names} | {value} | {default} | {cell(a.help or '')} |")
    return out


def main() -> None:
    page = ROOT / "docs" / "commands.md"
    text = page.read_text(encoding="utf-8")
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    for name, parser in sub.choices.items():
        m = re.search(rf"^## {name}\n(.*?)(?=^## |\Z)", text, re.S | re.M)
        if m is None:
            sys.exit(f"docs/commands.md has no section '## {name}': add one (a line of prose), then run this again")
        body = m.group(1)
        usage = " ".join(parser.format_usage().split())[len("usage: "):]
        body = re.sub(r"```text\n.*?\n```", lambda _: f"```text\n{usage}\n```", body, count=1, flags=re.S)
        table = re.search(r"^\| option \| value \| default \| meaning \|\n(?:^\|.*\n?)*", body, re.M)
        new = "\n".join(rows(parser)) + "\n"
        body = body[:table.start()] + new + body[table.end():] if table else body.rstrip("\n") + "\n\n" + new + "\n"
        text = text[:m.start(1)] + body + text[m.end(1):]
    page.write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main()
