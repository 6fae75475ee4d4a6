"""A short excerpt of a value for an error message: hostile input is quoted, never echoed whole.

A command with a 10 MB room name must not come back as a 10 MB error event, nor a file name of
a thousand characters fill a terminal, so every message that quotes what it was given goes
through :func:`excerpt`.
"""

from __future__ import annotations

import reprlib

__all__ = ["EXCERPT_CHARS", "excerpt", "shorten"]

EXCERPT_CHARS = 60
"""The longest excerpt, ellipsis included [characters]."""


def excerpt(value: object, limit: int = EXCERPT_CHARS) -> str:
    """``repr(value)`` on one line, cut to ``limit`` characters with an ellipsis and the full length.

    Strings and bytes are cut before ``repr`` runs, so a huge value is never copied whole.

    >>> excerpt("BUREAU 101")
    "'BUREAU 101'"
    >>> excerpt("x" * 10_000_000, 20)
    "'xxxxxxxxxxxx… (10000000 characters)"
    >>> excerpt(float("nan"))
    'nan'
    >>> excerpt({"to": "x" * 10_000_000})
    "{'to': 'xxxxxxxxxxxxxxxxxxxxxxxxxxx...xxxxxxxxxxxxxxxxxxxxx…"
    """
    if isinstance(value, str | bytes | bytearray) and len(value) > limit:
        unit = "characters" if isinstance(value, str) else "bytes"
        head = repr(value[:limit])
        return f"{head[: max(1, limit - 7)]}… ({len(value)} {unit})"
    shortener = reprlib.Repr()  # containers are cut while their repr is built, never copied whole
    shortener.maxlevel, shortener.maxstring, shortener.maxother = 2, limit, limit
    shortener.maxlist = shortener.maxtuple = shortener.maxdict = shortener.maxset = 4
    text = " ".join(shortener.repr(value).split())
    if len(text) > limit:
        return text[: limit - 1] + "…"
    return text


def shorten(text: str, limit: int = 2 * EXCERPT_CHARS) -> str:
    """Plain ``text`` (another library's message, a schema name) on one line, cut to ``limit``.

    >>> shorten("Unable to parse\\n IFC SPF header")
    'Unable to parse IFC SPF header'
    >>> shorten("a" * 200, 10)
    'aaaaaaaaa…'
    >>> shorten("IFCWALL\\udca7\\x1b[2J")
    'IFCWALL\\\\udca7\\\\x1b[2J'
    """
    flat = " ".join(text[: 4 * limit].split())
    if not flat.isprintable():  # escape only when there is something to escape: every event passes here
        flat = "".join(_printable(c) for c in flat)
    return flat if len(flat) <= limit else flat[: limit - 1] + "…"


def _printable(char: str) -> str:
    """``char``, or its escape when printing it could garble a terminal (controls, lone surrogates)."""
    return char if char.isprintable() else char.encode("unicode_escape", "backslashreplace").decode("ascii")
