"""torch networks to cached ONNX graphs (the export behind the ``"onnxruntime"`` backend).

:func:`onnx_graph` traces a module in eval mode with torch's TorchScript-based exporter
(``dynamo=False``: about 1 s CPU per network, no onnxscript needed), constant-folding the
weights, at opset :data:`~t2nav.perception.backends.OPSET`, into the cache of
:mod:`t2nav.perception.backends`. Dict outputs become one graph output per key, in the
module's key order. Any change to this module's export code must bump
:data:`~t2nav.perception.backends.EXPORT_VERSION`, which invalidates every cached graph.

Introduced in notebook 04.
"""

from __future__ import annotations

import inspect
import warnings
from pathlib import Path

from t2nav.perception.backends import OPSET, cached_graph, file_sha256, graph_key

__all__ = ["export_graph", "onnx_graph"]


def export_graph(module, example, path, output_names, dynamic_axes: dict) -> None:
    """Write ``module`` traced on ``example`` as an ONNX graph with input ``"x"``.

    Parameters
    ----------
    module : torch.nn.Module in eval mode; returns a tensor or a dict of tensors
    example : (B, 3, H, W) float tensor
    path : file to write
    output_names : sequence of str, the outputs (the dict's keys, in order)
    dynamic_axes : dict, ONNX dynamic axes of ``"x"`` and the outputs

    Introduced in notebook 04.
    """
    import torch

    names = tuple(output_names)

    class _Tuple(torch.nn.Module):
        def __init__(self, inner) -> None:
            super().__init__()
            self.inner = inner

        def forward(self, x):
            out = self.inner(x)
            return tuple(out[k] for k in names) if isinstance(out, dict) else out

    kwargs = {}
    if "dynamo" in inspect.signature(torch.onnx.export).parameters:
        kwargs["dynamo"] = False
    wrapped = _Tuple(module).eval()
    with torch.inference_mode(False), torch.no_grad(), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # tracer and deprecation warnings
        torch.onnx.export(
            wrapped,
            (example,),
            str(path),
            input_names=["x"],
            output_names=list(names),
            dynamic_axes=dynamic_axes,
            opset_version=OPSET,
            do_constant_folding=True,
            **kwargs,
        )


def onnx_graph(
    kind: str, weights, spec: dict, build, example_shape, output_names, dynamic_axes: dict
) -> Path:
    """The cached graph of a network, exported on first use.

    Parameters
    ----------
    kind : str, the network's name in the cache
    weights : path of the weights file the network is built from (its sha256 keys the cache)
    spec : dict, anything else the graph depends on (e.g. the input side)
    build : callable ``() -> torch.nn.Module`` in eval mode, called only when exporting
    example_shape : (B, 3, H, W) of the tracing input
    output_names, dynamic_axes : as in :func:`export_graph`

    Returns
    -------
    Path of the graph (see :func:`t2nav.perception.backends.cached_graph`)

    Introduced in notebook 04.
    """
    key = graph_key(kind, file_sha256(weights), spec)

    def export(path: Path) -> None:
        import torch

        example = torch.zeros(tuple(int(s) for s in example_shape))
        export_graph(build(), example, path, output_names, dynamic_axes)

    return cached_graph(key, export)
