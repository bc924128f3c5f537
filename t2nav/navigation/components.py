"""The navigation components of the registry (:mod:`t2nav.core.registry`): loop responses and
explorers.

A loop response is what the navigator does when TSLC (or the loops oracle) detects a loop
(:meth:`t2nav.navigation.navigator.Navigator.on_loop`). A new one is a class implementing
:class:`t2nav.navigation.loop_responses.LoopResponse` with a ``(NavigatorConfig)``
constructor, and one line here; ``NavigatorConfig.loop_response`` then selects it.

An explorer chooses the exploration frontier (:class:`t2nav.navigation.explorers.Explorer`),
built from ``(NavigatorConfig, Planner)``; ``NavigatorConfig.explorer`` selects it.

Introduced in notebook 05.
"""

from __future__ import annotations

from t2nav.core.registry import register

__all__: list[str] = []

# blacklist the matched region in frontier scoring for a while, re-select the frontier now
register(
    "loop_response",
    "blacklist",
    "t2nav.navigation.loop_responses:BlacklistResponse",
    owner=__name__,
)
# every loop location stays a cost on the frontiers whose path crosses it
register(
    "loop_response",
    "visited_cost",
    "t2nav.navigation.loop_responses:VisitedCostResponse",
    owner=__name__,
)
# drop the current frontier, penalise frontiers near the cycle's centroid for a while
register(
    "loop_response", "redirect", "t2nav.navigation.loop_responses:RedirectResponse", owner=__name__
)
# the released code's: scores near the current pose times 0.3, confidence > 0.7
register(
    "loop_response", "authors", "t2nav.navigation.loop_responses:AuthorsResponse", owner=__name__
)

# the kit's frontier choice (path length, gain, evidence; three anti-loop rules)
register("explorer", "kit", "t2nav.navigation.exploration:kit_explorer", owner=__name__)
# UniGoal's get_goal: the nearest frontier cell at least 3 m away, re-chosen every 40 steps
register("explorer", "unigoal", "t2nav.navigation.unigoal:unigoal_explorer", owner=__name__)
