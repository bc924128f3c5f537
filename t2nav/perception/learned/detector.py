"""``LearnedDetector``: the trained network behind the :class:`~t2nav.perception.types.Detector`
interface.

It reads RGB only: ``depth`` and ``instance_ids`` are accepted for the interface and ignored
(the world need not render the id pass at all). Any frame size works (the goal image may
come from another camera); frames are padded to multiples of 32.

Speed (CPU time per 160 x 120 frame on one thread, measured with ``bench/perception_bench.py``
and ``time.process_time``, which a loaded machine does not inflate): the eager network about
19 ms, its traced and frozen TorchScript copy about 12-13 ms, the ONNX Runtime graph
(``backend="onnxruntime"``, :mod:`t2nav.perception.backends`) about a third of that, the
grouping (:mod:`.decode`, torch in both backends) about 2 ms.

With ``backend="torch"`` every input shape gets its TorchScript copy on its first frame
(tracing without the trace check, about 0.5 s CPU once per shape and process), so a frame's
detections do not depend on which frames the process saw before (eager and traced outputs
differ by about 1e-5); benchmark v2 has 4 padded shapes (the agent's 160 x 128, the goal
images' 128, 160 and 192 px squares). With ``"onnxruntime"`` one graph with dynamic batch,
height and width serves every shape; it is exported on first use into the graph cache, keyed
by the weights file's sha256. One thread is the default: on this 2-core machine shared with
other jobs, 2 threads were 3-4x slower than 1 (spin-waiting). torch's ``threads`` is set
around each call and restored afterwards, as the encoders do.

Introduced in notebook 04.
"""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import torch

from t2nav.core.paths import DATA_DIR
from t2nav.perception.backends import resolve_backend, session
from t2nav.perception.config import LEARNED_WEIGHTS, DetectorConfig
from t2nav.perception.learned.decode import decode
from t2nav.perception.learned.model import load_model, preprocess
from t2nav.perception.onnx_export import onnx_graph
from t2nav.perception.types import Detection

__all__ = [
    "DEFAULT_WEIGHTS",
    "MAX_SCRIPTED_SHAPES",
    "OUTPUTS",
    "LearnedDetector",
    "learned_detector",
]

#: Where the shipped weights live (written by ``t2nav perception train --preset full``).
DEFAULT_WEIGHTS = Path(DATA_DIR) / LEARNED_WEIGHTS
#: At most this many (weights, input shape) pairs per process get a TorchScript copy.
MAX_SCRIPTED_SHAPES = 8
#: The network's outputs, in the order of the ONNX graph's outputs.
OUTPUTS = ("sem", "centre", "offset")
#: The TorchScript copies, shared by the detectors of a process (tracing costs about 0.5 s
#: CPU): (weights file, size, mtime, input shape) -> frozen module.
_SCRIPTED: dict[tuple, torch.jit.ScriptModule] = {}


class LearnedDetector:
    """Instance masks, labels and scores predicted from RGB by the kit's trained network.

    Parameters
    ----------
    weights : path of an exported ``detector.pt``; default :data:`DEFAULT_WEIGHTS`
    threads : int, torch threads during a call
    score_threshold, centre_threshold : float or None, override the checkpoint's values
    script : bool, run a traced, frozen TorchScript copy of the network for every input shape
        (up to :data:`MAX_SCRIPTED_SHAPES` per process; the copy is shared by every detector
        of the same weights file in the process); False: always the eager module (torch
        backend only)
    backend : ``"torch"``, ``"onnxruntime"`` or ``"auto"``
        (:func:`~t2nav.perception.backends.resolve_backend`)

    Attributes
    ----------
    categories : tuple of str, the vocabulary the network was trained on
    operating_threshold : float, the checkpoint's score threshold (precision / recall are
        reported there even when ``score_threshold`` is lowered for AP)

    Introduced in notebook 04.
    """

    #: RGB only: the agent gives it no world id (:class:`~t2nav.perception.types.Detector`).
    reads_ids = False

    def __init__(
        self,
        weights=None,
        threads: int = 1,
        score_threshold=None,
        centre_threshold=None,
        script: bool = True,
        backend: str = "torch",
    ) -> None:
        self.backend = resolve_backend(backend)
        path = Path(weights) if weights is not None else DEFAULT_WEIGHTS
        if not path.is_file():
            raise ValueError(
                f"LearnedDetector: weights {str(path)!r} not found; train them with "
                "'t2nav perception train --preset full' or pass weights=<detector.pt>"
            )
        self.model, self.categories, ck = load_model(path)
        self.weights = path
        self.info = ck.get("info", {})
        mcfg = self.model.cfg
        self.operating_threshold = float(mcfg.score_threshold)
        if score_threshold is not None:
            mcfg = dataclasses.replace(mcfg, score_threshold=float(score_threshold))
        if centre_threshold is not None:
            mcfg = dataclasses.replace(mcfg, centre_threshold=float(centre_threshold))
        self.model_config = mcfg
        self.threads = int(threads)
        self.script = bool(script)
        st = path.stat()
        self._file_key = (str(path.resolve()), st.st_size, st.st_mtime_ns)
        self._session = None
        if self.backend == "onnxruntime":
            graph = onnx_graph(
                "detector",
                path,
                {"input": "preprocess(rgb): (B, 3, 32 m, 32 n)", "outputs": list(OUTPUTS)},
                lambda: self.model,
                (1, 3, 128, 160),
                OUTPUTS,
                {k: {0: "batch", 2: "height", 3: "width"} for k in ("x",) + OUTPUTS},
            )
            self._session = session(graph, self.threads)

    def set_categories(self, categories) -> None:
        """Accepted for the oracle's interface and ignored: the vocabulary is the network's."""

    def _network(self, shape: tuple):
        """The network for inputs of ``shape``: a traced and frozen TorchScript copy, built on
        the shape's first frame (batch-norms folded into the convolutions, weights prepacked:
        about 35% less CPU; outputs equal to 1e-5); eager beyond the cap."""
        if not self.script:
            return self.model
        key = self._file_key + (shape,)
        net = _SCRIPTED.get(key)
        if net is not None:
            return net
        if len(_SCRIPTED) >= MAX_SCRIPTED_SHAPES:
            return self.model
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # tracer warnings about dict outputs
            x0 = torch.zeros(shape)
            traced = torch.jit.trace(self.model, x0, strict=False, check_trace=False)
            net = torch.jit.freeze(traced.eval())
        _SCRIPTED[key] = net
        return net

    def raw_outputs(self, rgb: np.ndarray) -> dict:
        """The network's stride-4 maps for (B, H, W, 3) uint8 frames (see
        :meth:`~t2nav.perception.learned.model.LiteSegNet.forward`), as torch tensors; call
        under ``torch.inference_mode`` with the threads set (as :meth:`detect_batch` does)."""
        x = preprocess(rgb)
        if self._session is None:
            return self._network(tuple(x.shape))(x)
        maps = self._session.run(list(OUTPUTS), {"x": x.numpy()})
        return {k: torch.from_numpy(v) for k, v in zip(OUTPUTS, maps)}

    def decode_outputs(self, out: dict, size: tuple, n: int) -> list[list[Detection]]:
        """Detections of the ``n`` frames of size (H, W) in :meth:`raw_outputs`' maps."""
        return [decode(out, size, self.categories, self.model_config, i) for i in range(n)]

    def detect_batch(self, frames: list[np.ndarray]) -> list[list[Detection]]:
        """Detections of several same-size (H, W, 3) uint8 frames in one forward pass."""
        if not frames:
            return []
        rgb = np.stack([np.asarray(f) for f in frames])
        if rgb.ndim != 4 or rgb.shape[-1] != 3:
            raise ValueError(f"rgb must have shape (H, W, 3), got {rgb.shape[1:]}")
        prev = torch.get_num_threads()
        torch.set_num_threads(self.threads)
        try:
            with torch.inference_mode():
                out = self.raw_outputs(rgb)
                return self.decode_outputs(out, rgb.shape[1:3], len(rgb))
        finally:
            torch.set_num_threads(prev)

    def detect(self, rgb, depth=None, instance_ids=None) -> list[Detection]:
        """Detections in one frame (the :class:`~t2nav.perception.types.Detector` call).

        Parameters
        ----------
        rgb : (H, W, 3) uint8
        depth : ignored
        instance_ids : ignored (never read)

        Returns
        -------
        list of Detection, disjoint masks (H, W) bool ordered by first pixel
        """
        return self.detect_batch([rgb])[0]


def learned_detector(config: DetectorConfig) -> LearnedDetector:
    """The registered ``"learned"`` detector: ``config``'s weights, threads and backend.

    Introduced in notebook 04.
    """
    return LearnedDetector(
        config.learned_weights(), threads=int(config.threads), backend=config.backend
    )
