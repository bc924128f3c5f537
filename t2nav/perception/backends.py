"""Inference backends of the kit's networks: torch or ONNX Runtime, and the graph cache.

Training stays in torch. For inference, the detector
(:class:`~t2nav.perception.learned.detector.LearnedDetector`) and the EfficientNet-Lite0 crop
encoder (:class:`~t2nav.perception.encoders.EfficientNetLite0Encoder`) can run their network on
ONNX Runtime (PyPI ``onnxruntime``), which on this machine's CPUs takes about a third of the
frozen TorchScript copy's CPU time (detector) and a sixth (encoder).

Backends
--------
- ``"torch"``: the frozen TorchScript copies (the kit's behaviour before ONNX Runtime).
- ``"onnxruntime"``: ONNX graphs exported by the kit (:mod:`t2nav.perception.onnx_export`) on
  first use into :func:`cache_dir`, then run by one ``InferenceSession`` per graph and thread
  count, shared by a process's detectors / encoders.
- ``"auto"``: ``"onnxruntime"`` when it imports, else ``"torch"`` (``t2nav doctor`` reports
  which).

The cache
---------
A graph's file name holds the sha256 of everything its bytes depend on (:func:`graph_key`):
the weights file's sha256, :data:`EXPORT_VERSION` (the export code), the ONNX opset, the
torch and onnxruntime versions and the network's input description. A stale graph is
therefore never used: it is simply not found. Files are written to a temporary name in the
cache folder and renamed (atomic on POSIX), so a crashed or concurrent export never leaves
a partial graph under a valid name; concurrent workers may both export, the last rename
wins and both files are equal in content.

Sessions are deterministic: sequential execution, ``inter_op_num_threads = 1``,
``intra_op_num_threads = threads`` (no spin-waiting on the shared cores) and ONNX Runtime's
deterministic-compute switch.

Introduced in notebook 04.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import json
import os
import tempfile
from pathlib import Path
from typing import Callable

import numpy as np

__all__ = [
    "BACKENDS",
    "BATCH_SIZES",
    "CACHE_ENV",
    "EXPORT_VERSION",
    "OPSET",
    "cache_dir",
    "cached_graph",
    "cached_graphs",
    "file_sha256",
    "graph_key",
    "onnxruntime_version",
    "padded_chunks",
    "resolve_backend",
    "run_padded",
    "session",
]

#: Names a ``backend=`` argument accepts.
BACKENDS = ("torch", "onnxruntime", "auto")
#: Environment variable naming the graph cache folder.
CACHE_ENV = "T2NAV_ONNX_CACHE"
#: Version of the export code (:mod:`t2nav.perception.onnx_export`); bump on any change to it.
EXPORT_VERSION = 1
#: ONNX opset of the exported graphs (onnxruntime >= 1.14 runs it).
OPSET = 17
#: Batch sizes :func:`run_padded` pads a call's rows to (larger calls run in chunks).
BATCH_SIZES = (1, 2, 4, 8, 16)
#: Sessions of a process: (graph path, threads) -> InferenceSession.
_SESSIONS: dict[tuple[str, int], object] = {}


def onnxruntime_version() -> str:
    """The importable onnxruntime's version, or "" when it is missing or broken.

    Introduced in notebook 04.
    """
    if importlib.util.find_spec("onnxruntime") is None:
        return ""
    try:
        return str(importlib.import_module("onnxruntime").__version__)
    except Exception:  # a broken binary wheel raises ImportError, OSError, ...
        return ""


def exporter_available() -> bool:
    """Whether ``onnx`` is installed: torch's exporter writes the kit's graphs with it.

    Introduced in notebook 04.
    """
    return importlib.util.find_spec("onnx") is not None


def resolve_backend(name: str) -> str:
    """The backend that runs for ``name``: ``"torch"`` or ``"onnxruntime"``.

    ``"auto"`` is ``"onnxruntime"`` when it imports and ``onnx`` (which the kit's export
    writes with) is installed, else ``"torch"``.

    Raises
    ------
    ValueError
        For a name not in :data:`BACKENDS`, or ``"onnxruntime"`` when it or ``onnx`` is
        missing.

    Introduced in notebook 04.
    """
    if name not in BACKENDS:
        raise ValueError(f"inference backend {name!r} is unknown; expected one of {BACKENDS}")
    if name == "torch":
        return "torch"
    if onnxruntime_version() and exporter_available():
        return "onnxruntime"
    if name == "auto":
        return "torch"
    raise ValueError(
        "inference backend 'onnxruntime' was asked for but onnxruntime or onnx (the graph "
        "export) does not import here; pip install onnxruntime onnx, or use backend 'torch' "
        "or 'auto'"
    )


def backend_of(name: str, backend: str, network_names) -> str:
    """The backend a component ``name`` runs on: ``"none"`` when it has no network (not in
    ``network_names``, a mapping of name -> whether the backend choice applies), ``"torch"``
    when its network always runs on torch, else :func:`resolve_backend` of ``backend``.

    Introduced in notebook 04.
    """
    if name not in network_names:
        return "none"
    return resolve_backend(backend) if network_names[name] else "torch"


def cache_dir() -> Path:
    """The graph cache folder: ``$T2NAV_ONNX_CACHE``, else ``$XDG_CACHE_HOME/t2nav/onnx``
    (default ``~/.cache/t2nav/onnx``). Not created here.

    Introduced in notebook 04.
    """
    env = os.environ.get(CACHE_ENV)
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "t2nav" / "onnx"


def file_sha256(path) -> str:
    """Hex sha256 of a file's bytes. Introduced in notebook 04."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def graph_key(kind: str, weights_sha256: str, spec: dict) -> dict:
    """Everything a graph's bytes depend on, as a JSON-able dict (its sha256 names the file).

    Parameters
    ----------
    kind : str, the network (``"detector"``, ``"lite0-encoder"``)
    weights_sha256 : str, sha256 of the weights file
    spec : dict, the network's input description (e.g. crop side in pixels)

    Introduced in notebook 04.
    """
    import torch

    return {
        "kind": str(kind),
        "weights_sha256": str(weights_sha256),
        "spec": dict(spec),
        "export_version": EXPORT_VERSION,
        "opset": OPSET,
        "torch": str(torch.__version__),
        "onnxruntime": onnxruntime_version(),
    }


def cached_graph(key: dict, export: Callable[[Path], None]) -> Path:
    """The cached graph for ``key`` (:func:`graph_key`), exported by ``export(path)`` if absent.

    The file is ``<cache_dir>/<kind>-<sha256 of key>.onnx`` beside a ``.json`` copy of the key;
    both are written under temporary names and renamed into place.

    Introduced in notebook 04.
    """
    text = json.dumps(key, sort_keys=True)
    digest = hashlib.sha256(text.encode("utf-8")).hexdigest()
    folder = cache_dir()
    path = folder / f"{key['kind']}-{digest[:24]}.onnx"
    if path.is_file():
        return path
    folder.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}-", suffix=".tmp", dir=folder)
    os.close(fd)
    try:
        export(Path(tmp))
        os.chmod(tmp, 0o644)  # mkstemp makes it private; a cache is readable like any file
        _write_atomic(path.with_suffix(".json"), text + "\n")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def _write_atomic(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}-", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def cached_graphs() -> list[Path]:
    """The graphs in :func:`cache_dir` (sorted; empty when the folder does not exist).

    Introduced in notebook 04.
    """
    folder = cache_dir()
    return sorted(folder.glob("*.onnx")) if folder.is_dir() else []


def session(path, threads: int = 1):
    """A deterministic CPU ``InferenceSession`` of the graph at ``path``, shared per process.

    Parameters
    ----------
    path : graph file
    threads : int, ``intra_op_num_threads`` (``inter_op_num_threads`` is 1)

    Introduced in notebook 04.
    """
    key = (str(path), int(threads))
    sess = _SESSIONS.get(key)
    if sess is not None:
        return sess
    ort = importlib.import_module("onnxruntime")
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = int(threads)
    opts.inter_op_num_threads = 1
    opts.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    opts.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
    opts.use_deterministic_compute = True
    opts.log_severity_level = 3
    opts.add_session_config_entry("session.intra_op.allow_spinning", "0")
    sess = ort.InferenceSession(str(path), opts, providers=["CPUExecutionProvider"])
    _SESSIONS[key] = sess
    return sess


def padded_chunks(n: int) -> list[tuple[int, int, int]]:
    """How :func:`run_padded` runs ``n`` rows: ``[(start, stop, padded size), ...]``.

    Chunks of ``BATCH_SIZES[-1]`` rows, the last one padded up to the smallest size of
    :data:`BATCH_SIZES` that holds it. Introduced in notebook 04.
    """
    top = BATCH_SIZES[-1]
    out = []
    for start in range(0, int(n), top):
        stop = min(start + top, int(n))
        out.append((start, stop, next(b for b in BATCH_SIZES if b >= stop - start)))
    return out


def run_padded(sess, x):
    """The first output of ``sess`` (one input ``"x"``) for the rows of ``x`` (n >= 1, ...),
    run in :func:`padded_chunks` with zero rows as padding: a row's output depends only on how
    many rows share the call, never on the calls before. Introduced in notebook 04.
    """
    x = np.asarray(x, dtype=np.float32)
    if len(x) == 0:
        raise ValueError(f"run_padded: x of shape {x.shape} has no rows")
    rows = []
    for start, stop, size in padded_chunks(len(x)):
        batch = np.zeros((size,) + x.shape[1:], np.float32)
        batch[: stop - start] = x[start:stop]
        rows.append(sess.run(None, {"x": batch})[0][: stop - start])
    return np.concatenate(rows)
