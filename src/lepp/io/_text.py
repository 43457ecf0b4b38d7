"""Shared helpers of the 3D readers: tokenised lines with numbers, and the result dict."""
import os

import numpy as np

from ..errors import InputError


class Tokens:
    """The non-empty lines of a text file with `comment` stripped, as token lists with
    their line numbers; errors name the file and the line."""

    def __init__(self, path, comment="#", text=None):
        self.path = os.fspath(path)
        if text is None:
            try:
                with open(self.path, "r", encoding="utf-8", errors="replace") as fh:
                    text = fh.read()
            except OSError as exc:
                raise InputError(f"{self.path}: cannot read file ({exc.strerror})") from None
        self.lines = []
        for no, line in enumerate(text.splitlines(), 1):
            if comment:
                line = line.split(comment, 1)[0]
            tok = line.split()
            if tok:
                self.lines.append((no, tok))
        self.pos = 0

    def error(self, no, msg):
        return InputError(f"{self.path}, line {no}: {msg}" if no else f"{self.path}: {msg}")

    def next(self, what):
        if self.pos >= len(self.lines):
            last = self.lines[-1][0] if self.lines else 0
            raise self.error(last, f"unexpected end of file (expected {what})")
        item = self.lines[self.pos]
        self.pos += 1
        return item

    def at_end(self):
        return self.pos >= len(self.lines)

    def int(self, no, tok, what):
        try:
            return int(tok)
        except ValueError:
            raise self.error(no, f"{what}: {tok!r} is not an integer") from None

    def float(self, no, tok, what):
        try:
            v = float(tok)
        except ValueError:
            raise self.error(no, f"{what}: {tok!r} is not a number") from None
        if not np.isfinite(v):
            raise self.error(no, f"{what}: {tok!r} is not finite")
        return v


def result(vertices, facets, markers=None, holes=None, regions=None):
    """The dict lepp.read returns for a 3D input: keys vertices, facets and, when the
    file has them, facet_markers, holes, regions (usable as
    ``lepp.triangulate_surface(**d)`` and ``lepp.tetrahedralize(**d)``)."""
    d = {"vertices": np.asarray(vertices, np.float64).reshape(-1, 3)}
    if isinstance(facets, list) and facets and all(
            not isinstance(f, dict) and len(f) == 3 for f in facets):
        facets = np.array(facets, np.int64).reshape(-1, 3)
    d["facets"] = facets
    if markers is not None:
        d["facet_markers"] = np.asarray(markers, np.int64)
    if holes is not None and len(holes):
        d["holes"] = np.asarray(holes, np.float64).reshape(-1, 3)
    if regions is not None and len(regions):
        d["regions"] = np.asarray(regions, np.float64)
    return d
