"""The perception components of the registry (:mod:`t2nav.core.registry`): detectors, encoders.

A new detector is one module implementing :class:`t2nav.perception.types.Detector` with a
factory ``(DetectorConfig) -> Detector``, and one line here; ``AgentConfig.detector.name``
then selects it. :data:`PERCEPTIONS` (the evaluation's perception axis) are the registered
detectors, in the order tables list them.

Introduced in notebook 04.
"""

from __future__ import annotations

from t2nav.core.registry import register

__all__ = ["ID_READERS", "NETWORK_DETECTORS", "NETWORK_ENCODERS", "PERCEPTIONS"]

_DETECTORS = {
    # masks + labels from the world's id image (perfect detection; not an upper bound on the agent)
    "oracle": "t2nav.perception.detectors:oracle_detector",
    # the kit's trained network on RGB only (torch)
    "learned": "t2nav.perception.learned.detector:learned_detector",
}

_ENCODERS = {
    "efficientnet-lite0": "t2nav.perception.encoders:efficientnet_lite0_encoder",
    "openclip": "t2nav.perception.encoders:openclip_encoder",
    "histogram": "t2nav.perception.encoders:histogram_encoder",
}

for _name, _target in _DETECTORS.items():
    register("detector", _name, _target, owner=__name__)
for _name, _target in _ENCODERS.items():
    register("encoder", _name, _target, owner=__name__)

#: Components with a network, and whether its ``backend`` choice applies (OpenCLIP always
#: runs on torch); the others (oracle, histogram) run no network. Recorded per result line.
NETWORK_DETECTORS = {"learned": True}
NETWORK_ENCODERS = {"efficientnet-lite0": True, "openclip": False}

#: Detectors that read the world's id pass (``reads_ids = True``): the world renders it only
#: for these. A new detector that reads ids adds its name here.
ID_READERS = ("oracle",)

#: Kinds of perception the agent runs: the registered detectors (``DetectorConfig.name``).
PERCEPTIONS = tuple(_DETECTORS)
