"""The navigation components of the registry (:mod:`t2nav.core.registry`): loop responses.

A loop response is what the navigator does when TSLC detects a loop
(:meth:`t2nav.navigation.navigator.Navigator.on_loop`). A new one is a class implementing
:class:`t2nav.navigation.loop_responses.LoopResponse` with a ``(NavigatorConfig)``
constructor, and one line here; ``NavigatorConfig.loop_response`` then selects it.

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
