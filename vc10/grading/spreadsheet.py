"""A value as a spreadsheet cell that no spreadsheet runs: every CSV vc10 writes (summary.csv,
changes.csv, similarity.csv, the Moodle worksheet's feedback) goes through :func:`cell`."""

from __future__ import annotations

import re
from typing import Any

FORMULA_START = ("=", "+", "-", "@", "\t", "\r")


# A number as vc10 writes one (``-2.5``, ``1e-06``): what a spreadsheet reads as a number, never
# as a formula. Stricter than float(), which also reads ``-2_3``, ``-inf`` and `` -nan ``.
NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")


# Inside a text: a formula character after a separator some spreadsheet splits on (``;`` for
# German Excel, a tab, ``|``, ``,``), which would start a cell of its own there.
INNER_FORMULA = re.compile(r"([;,\t|][ ]*)([=+\-@])([^;,\t|\n]*)")


def _inner(m: re.Match) -> str:
    sep, sign, rest = m.groups()
    num = NUMBER.match(sign + rest) if sign in "+-" else None
    if num and (num.end() == len(sign + rest) or (sign + rest)[num.end()] in " )]"):
        return m.group(0)  # a negative number in a text ("(0.5, -0.2)"): no formula anywhere
    return f"{sep}'{sign}{rest}"


def cell(value: Any) -> str:
    """A value as a spreadsheet cell that can never run as a formula: a text that starts with
    ``=``, ``+``, ``-``, ``@``, a tab or a carriage return gets a leading ``'`` (OWASP's advice
    on CSV injection), and so does every such character after a ``;``, ``,``, tab or ``|`` inside
    it (a spreadsheet that splits on those would start a cell there), but a plain number's sign;
    a number stays a number. Every CSV vc10 writes goes through here."""
    text = value if isinstance(value, str) else f"{value:g}" if isinstance(value, float) else str(value)
    if isinstance(value, (int, float)) or NUMBER.fullmatch(text):
        return text
    text = INNER_FORMULA.sub(_inner, text)
    return "'" + text if text.startswith(FORMULA_START) else text
