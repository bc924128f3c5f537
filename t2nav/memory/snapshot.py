"""Scene-graph snapshots: networkx graphs whose nodes carry p, f, l (paper section 4.1).

A snapshot ``G_t`` is a :class:`networkx.Graph`. Every node carries

- ``p`` : (3,) float64, position in metres,
- ``f`` : (d,) float array, visual feature (float32 is fine),
- ``l`` : semantic label (class name),
- ``det_id`` : whatever id the detector gave (never used for linking).

Edges carry spatial relations: ``relation`` (a string, default ``"near"``) and ``distance_m``.
:func:`make_snapshot` builds one from arrays (node keys 0..N-1); :func:`snapshot_arrays`
reads any such graph back into arrays and validates it, naming the offending node.

Introduced in notebook 01.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import networkx as nx
import numpy as np

__all__ = ["make_snapshot", "node_table", "snapshot_arrays"]


def make_snapshot(positions, features, labels, ids=None, relations=None) -> nx.Graph:
    """Build a scene-graph snapshot from per-node arrays.

    Parameters
    ----------
    positions : (N, 3) float array
        Node positions, metres.
    features : (N, d) float array
        Visual features; kept in their dtype (float32 stays float32).
    labels : (N,) sequence
        Semantic labels.
    ids : (N,) sequence, optional
        Detector ids stored as ``det_id``; default ``0..N-1``.
    relations : iterable of (i, j) or (i, j, relation), optional
        Spatial-relation edges between node indices.

    Returns
    -------
    networkx.Graph with nodes ``0..N-1``.

    Introduced in notebook 01.
    """
    p = np.asarray(positions, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"positions must have shape (N, 3), got {p.shape}")
    n = p.shape[0]
    f = np.asarray(features)
    if f.ndim != 2 or f.shape[0] != n:
        raise ValueError(f"features must have shape ({n}, d), got {f.shape}")
    if not np.issubdtype(f.dtype, np.floating):
        f = f.astype(np.float32)
    lab = list(labels)
    if len(lab) != n:
        raise ValueError(f"labels must have length {n}, got {len(lab)}")
    det = list(range(n)) if ids is None else list(ids)
    if len(det) != n:
        raise ValueError(f"ids must have length {n}, got {len(det)}")
    g = nx.Graph()
    for i in range(n):
        g.add_node(i, p=p[i].copy(), f=f[i], l=lab[i], det_id=det[i])
    for rel in relations or ():
        if len(rel) not in (2, 3):
            raise ValueError(f"relations entries must be (i, j) or (i, j, relation), got {rel!r}")
        i, j = int(rel[0]), int(rel[1])
        if not (0 <= i < n and 0 <= j < n):
            raise ValueError(f"relations entry {rel!r} refers to a node outside 0..{n - 1}")
        name = rel[2] if len(rel) == 3 else "near"
        g.add_edge(i, j, relation=name, distance_m=float(np.linalg.norm(p[i] - p[j])))
    return g


def snapshot_arrays(
    snapshot: nx.Graph, dim: int | None = None
) -> tuple[list[Any], np.ndarray, np.ndarray, np.ndarray]:
    """Read a snapshot's nodes into arrays, in ``snapshot.nodes`` order, and validate them.

    Parameters
    ----------
    snapshot : networkx.Graph
        Nodes with attributes ``p`` (3,), ``f`` (d,), ``l``.
    dim : int, optional
        Required feature dimension (the memory's), checked per node.

    Returns
    -------
    nodes : list of node keys, length N
    positions : (N, 3) float64, metres
    features : (N, d) float array (float32 input stays float32)
    labels : (N,) array

    Raises
    ------
    ValueError
        Naming the node whose attribute is missing, has the wrong shape, is not finite, or
        whose feature dimension differs from the others' (or from ``dim``).

    Introduced in notebook 01.
    """
    if not isinstance(snapshot, nx.Graph):
        raise ValueError(f"snapshot must be a networkx.Graph, got {type(snapshot).__name__}")
    nodes, ps, fs, ls = [], [], [], []
    for node, data in snapshot.nodes(data=True):
        for key in ("p", "f", "l"):
            if key not in data:
                raise ValueError(f"snapshot node {node!r} has no attribute {key!r}")
        nodes.append(node)
        ps.append(data["p"])
        fs.append(data["f"])
        ls.append(data["l"])
    n = len(nodes)
    if n == 0:
        return [], np.zeros((0, 3)), np.zeros((0, dim or 0), np.float32), np.array([])
    try:
        pos = np.array(ps, dtype=np.float64)
    except (ValueError, TypeError):
        pos = None
    if pos is None or pos.shape != (n, 3):
        for node, p in zip(nodes, ps):
            if np.shape(p) != (3,):
                raise ValueError(
                    f"snapshot node {node!r}: p must have shape (3,), got {np.shape(p)}"
                )
        raise ValueError("snapshot positions could not be read as floats")  # pragma: no cover
    bad = ~np.isfinite(pos).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"snapshot node {nodes[i]!r}: position p is not finite ({pos[i]})")
    want = dim if dim is not None else np.shape(fs[0])
    want = (want,) if isinstance(want, int) else want
    for node, f in zip(nodes, fs):
        if np.shape(f) != want or len(want) != 1:
            where = "the memory's" if dim is not None else "the first node's"
            raise ValueError(
                f"snapshot node {node!r}: feature f has shape {np.shape(f)}, "
                f"expected {want} ({where} feature dimension)"
            )
    feats = np.stack(fs)
    if not np.issubdtype(feats.dtype, np.floating):
        feats = feats.astype(np.float32)
    bad = ~np.isfinite(feats).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"snapshot node {nodes[i]!r}: feature f is not finite")
    labels = np.empty(n, dtype=object)
    labels[:] = ls
    if all(isinstance(x, str) for x in ls):
        labels = labels.astype(str)
    return nodes, pos, feats, labels


def node_table(snapshot: nx.Graph, n_features: int = 3, extra: Iterable[str] = ()) -> str:
    """A plain-text table of a snapshot's nodes (key, det_id, label, p, first features).

    Parameters
    ----------
    snapshot : networkx.Graph
    n_features : int
        How many leading feature components to print.
    extra : iterable of str
        Further node attributes to print as columns.

    Returns
    -------
    str, one line per node.

    Introduced in notebook 01.
    """
    extra = list(extra)
    head = ["node", "det_id", "label", "x_m", "y_m", "z_m"]
    head += [f"f[{k}]" for k in range(n_features)] + extra
    rows = [head]
    for node, d in snapshot.nodes(data=True):
        p = np.asarray(d["p"], dtype=float)
        f = np.asarray(d["f"], dtype=float)[:n_features]
        row = [str(node), str(d.get("det_id", "")), str(d["l"])]
        row += [f"{v:.3f}" for v in p] + [f"{v:.3f}" for v in f]
        row += [str(d.get(k, "")) for k in extra]
        rows.append(row)
    widths = [max(len(r[c]) for r in rows) for c in range(len(head))]
    return "\n".join("  ".join(v.rjust(w) for v, w in zip(r, widths)) for r in rows)
