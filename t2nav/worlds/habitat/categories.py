"""HM3D-Semantics object names mapped to the kit's goal categories.

HM3D-Semantics names objects freely (``semantic.txt``: "armchair", "couch", "potted plant",
"tv", ...). :func:`semantic_categories` maps each object's name through :data:`HM3D_TO_KIT`
to the six InstanceImageNav goal categories (``object_category`` of the v3 episodes), so the
goal instance and every same-category distractor share one name; any other name is kept,
lower-cased with single spaces. Id 0 (unannotated) is never in the table.

Introduced in notebook 05.
"""

from __future__ import annotations

__all__ = ["HM3D_TO_KIT", "kit_category", "semantic_categories"]

#: HM3D-Semantics object names -> InstanceImageNav goal categories (lower-case keys).
HM3D_TO_KIT: dict[str, str] = {
    **dict.fromkeys(
        (
            "chair",
            "armchair",
            "office chair",
            "dining chair",
            "desk chair",
            "rocking chair",
            "folding chair",
            "lounge chair",
        ),
        "chair",
    ),
    **dict.fromkeys(("sofa", "couch", "sectional sofa", "loveseat", "sofa set"), "sofa"),
    **dict.fromkeys(("bed", "double bed", "single bed", "bunk bed", "king bed"), "bed"),
    **dict.fromkeys(("toilet", "toilet bowl"), "toilet"),
    **dict.fromkeys(
        ("tv", "television", "tv monitor", "tv_monitor", "tv screen", "flat screen tv"),
        "tv_monitor",
    ),
    **dict.fromkeys(
        (
            "plant",
            "potted plant",
            "house plant",
            "indoor plant",
            "plant pot",
            "flower pot",
            "flowerpot",
        ),
        "plant",
    ),
}


def kit_category(name: str) -> str:
    """The kit's category of an HM3D-Semantics object name (:data:`HM3D_TO_KIT`, else the
    name lower-cased with single spaces).

    Introduced in notebook 05.
    """
    key = " ".join(str(name).strip().lower().split())
    return HM3D_TO_KIT.get(key, key)


def semantic_categories(sim) -> dict[int, str]:
    """The id -> category table of a simulator's semantic scene (HM3D-Semantics annotation).

    Keys are the semantic sensor's ids (``SemanticObject.semantic_id``, 0 excluded), values
    the kit's categories (:func:`kit_category`); empty when the scene has no annotation.

    Introduced in notebook 05 (shown, not run, without habitat-sim).
    """
    scene = getattr(sim, "semantic_scene", None)
    out: dict[int, str] = {}
    for obj in getattr(scene, "objects", None) or ():
        if obj is not None and obj.category is not None and int(obj.semantic_id) != 0:
            out[int(obj.semantic_id)] = kit_category(obj.category.name())
    return out
