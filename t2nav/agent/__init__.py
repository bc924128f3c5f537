"""The T²-Nav instance-image-navigation agent (notebook 05).

Modules, one idea each:

- :mod:`~t2nav.perception.types`: the detector interface; :mod:`~t2nav.perception.detectors`:
  oracle masks + labels (never ids) and the registry lookup of ``AgentConfig.detector``;
- :mod:`~t2nav.perception.encoders`: EfficientNet-Lite0 / OpenCLIP crop features;
- :mod:`~t2nav.mapping.occupancy`: depth + pose to the top-down occupancy grid;
- :mod:`~t2nav.graphs.scene_graph`, :mod:`~t2nav.graphs.goal_graph`: the two graphs, with
  :mod:`~t2nav.graphs.relations` (their shared spatial relations);
- :mod:`~t2nav.graphs.scores`: candidate scores; :mod:`~t2nav.graphs.matching`: UniGoal's
  three stages;
- :mod:`~t2nav.memory.beliefs`: TeRM in the loop; :mod:`~t2nav.mapping.frontiers`: frontiers
  and the TSLC blacklist;
- :mod:`~t2nav.navigation.navigator`: :class:`~t2nav.navigation.navigator.Navigator` (target,
  verification, final guess), :mod:`~t2nav.navigation.exploration` (frontier choice),
  :mod:`~t2nav.navigation.planner` and :mod:`~t2nav.navigation.distance_field` (distance
  fields and the local policy), :mod:`~t2nav.navigation.loop_responses` (TSLC's response);
- each box's frozen config beside its code: :mod:`~t2nav.perception.config`,
  :mod:`~t2nav.mapping.config`, :mod:`~t2nav.graphs.config`, :mod:`~t2nav.navigation.config`
  (and TeRM's :mod:`~t2nav.memory.config`, TSLC's :mod:`~t2nav.topology.config`);
- :mod:`~t2nav.agent.config`: :class:`AgentConfig`, composing the boxes' configs
  (:mod:`~t2nav.agent.canonical`: its canonical form for ``config_hash``);
- :mod:`~t2nav.agent.agent`: :class:`T2NavAgent`, composing them; :mod:`~t2nav.agent.log`:
  its typed log entries (:mod:`t2nav.core.record`); :mod:`~t2nav.agent.episode`:
  :func:`run_episode` (one :class:`~t2nav.core.record.EpisodeRecord`); :mod:`~t2nav.agent.plot`:
  the figures of notebook 05.

torch is imported only when a learned encoder is built; the rest needs the core stack.
"""

from __future__ import annotations

from t2nav.agent.agent import T2NavAgent
from t2nav.agent.config import ABLATIONS, AgentConfig
from t2nav.agent.episode import run_episode
from t2nav.core.contracts import Agent

__all__ = ["ABLATIONS", "Agent", "AgentConfig", "T2NavAgent", "run_episode"]
