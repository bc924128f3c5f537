"""HM3D-Semantics annotation files: ``<scene>.semantic.txt`` and the instance colours.

Format (as habitat-sim's HM3D semantic scene reader parses it)
-------------------------------------------------------------
The first line holds ``HM3D Semantic Annotations``; every other non-empty line is one object
instance ``<id>,<hex colour>,"<category>",<region id>``, e.g. ``12,A03C5E,"chair",3``: a
unique positive integer id, the six-digit RGB colour (hex, no ``#``) with which the object's
faces are painted in ``<scene>.semantic.glb``, the category name in double quotes (it may hold
commas) and the region (room) id, an integer (-1 for none). Faces painted black (``000000``)
or in a colour that is not listed are unannotated: id 0.

Introduced in notebook 05.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["HEADER", "SemanticObject", "id_color", "read_semantic_txt", "write_semantic_txt"]

HEADER = "HM3D Semantic Annotations"
_LINE = re.compile(r'^\s*(-?\d+)\s*,\s*(?:0x)?([0-9A-Fa-f]{6})\s*,\s*"(.*)"\s*,\s*(-?\d+)\s*$')


@dataclass(frozen=True)
class SemanticObject:
    """One annotated instance: ``id`` (>= 1), ``color`` (r, g, b) uint8, ``category``,
    ``region`` (room id, -1 for none). Introduced in notebook 05."""

    id: int
    color: tuple[int, int, int]
    category: str
    region: int


def id_color(object_id: int) -> tuple[int, int, int]:
    """A distinct, never black RGB colour (uint8 triple) for instance id ``object_id`` >= 1.

    Knuth's multiplicative hash spreads neighbouring ids over the colour cube (HM3D's colours
    look random too); ids below 2**24 map to distinct colours. Introduced in notebook 05.
    """
    i = int(object_id)
    if not 1 <= i < 1 << 24:
        raise ValueError(f"object_id must be in [1, 2**24), got {object_id!r}")
    c = (i * 0x9E3779B1) & 0xFFFFFF  # odd multiplier: a bijection of the 24-bit ids
    c = c if c else 0x010101
    return ((c >> 16) & 255, (c >> 8) & 255, c & 255)


def write_semantic_txt(path: str | Path, objects: list[SemanticObject]) -> Path:
    """Write ``objects`` as an HM3D ``semantic.txt`` (uppercase hex, sorted by id).

    Introduced in notebook 05.
    """
    path = Path(path)
    lines = [HEADER]
    for o in sorted(objects, key=lambda o: o.id):
        if '"' in o.category or "\n" in o.category:
            raise ValueError(f"{path}: object {o.id}: category {o.category!r} has a quote")
        r, g, b = o.color
        lines.append(f'{o.id},{r:02X}{g:02X}{b:02X},"{o.category}",{int(o.region)}')
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def read_semantic_txt(path: str | Path) -> dict[int, SemanticObject]:
    """Parse and validate an HM3D ``semantic.txt``.

    Returns
    -------
    dict id -> :class:`SemanticObject`

    Raises
    ------
    ValueError naming the file, the line number and its content for a missing header, a
    malformed line, a repeated id or a repeated colour. Introduced in notebook 05.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: semantic annotation file not found")
    lines = path.read_text(encoding="utf-8-sig").splitlines()
    if not lines or HEADER not in lines[0]:
        first = lines[0] if lines else ""
        raise ValueError(f"{path}: line 1: expected header {HEADER!r}, got {first!r:.80}")
    out: dict[int, SemanticObject] = {}
    colors: dict[tuple, int] = {}
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        m = _LINE.match(line)
        if m is None:
            raise ValueError(
                f"{path}: line {n}: {line!r:.100} is not '<id>,<RRGGBB>,\"<category>\",<region id>'"
            )
        oid, hexc, cat, region = int(m.group(1)), m.group(2), m.group(3), int(m.group(4))
        if oid < 1 or oid in out:
            why = "repeats an earlier id" if oid in out else "is not an id >= 1"
            raise ValueError(f"{path}: line {n}: {line!r:.100}: id {oid} {why}")
        color = (int(hexc[0:2], 16), int(hexc[2:4], 16), int(hexc[4:6], 16))
        if color in colors:
            raise ValueError(
                f"{path}: line {n}: {line!r:.100}: colour {hexc} already used by id {colors[color]}"
            )
        if not cat.strip():
            raise ValueError(f"{path}: line {n}: {line!r:.100}: empty category")
        colors[color] = oid
        out[oid] = SemanticObject(oid, color, cat, region)
    if not out:
        raise ValueError(f"{path}: no annotated object after the header")
    return out


def color_lookup(objects: dict[int, SemanticObject]):
    """``f(rgb (..., 3) uint8) -> ids (...) int32``: colour to instance id, 0 if unlisted.

    Introduced in notebook 05.
    """
    keys = np.array(
        sorted((r << 16) | (g << 8) | b for r, g, b in (o.color for o in objects.values())),
        dtype=np.int64,
    )
    by_key = {(o.color[0] << 16) | (o.color[1] << 8) | o.color[2]: o.id for o in objects.values()}
    vals = np.array([by_key[k] for k in keys], dtype=np.int32)

    def lookup(rgb: np.ndarray) -> np.ndarray:
        rgb = np.asarray(rgb).astype(np.int64)
        k = (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]
        pos = np.clip(np.searchsorted(keys, k), 0, len(keys) - 1)
        return np.where(keys[pos] == k, vals[pos], 0).astype(np.int32)

    return lookup
