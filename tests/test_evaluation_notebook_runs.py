"""notebook_runs: the shipped run when current, else a small own run (notebooks 06-08)."""

from __future__ import annotations

import importlib.util
from types import SimpleNamespace

import pytest

from t2nav.core.paths import DATA_DIR
from t2nav.evaluation.runs.notebook_runs import notebook_runs, per_house

SHIPPED_BASELINE = DATA_DIR / "results" / "embedded_val" / "oracle" / "baseline.jsonl"


def _lines(n: int) -> list[str]:
    return SHIPPED_BASELINE.read_text(encoding="utf-8").splitlines()[:n]


def test_per_house_takes_as_many_from_each_house_in_order():
    eps = [SimpleNamespace(scene_id=h, episode_id=i) for h, i in
           [("a", 0), ("a", 1), ("b", 2), ("a", 3), ("b", 4), ("c", 5)]]  # fmt: skip
    chosen, houses = per_house(eps, 7)  # 7 // 3 houses = 2 per house, as many as there are
    assert houses == 3
    assert [e.episode_id for e in chosen] == [0, 1, 2, 4, 5]
    chosen, _ = per_house(eps, 3)
    assert [e.episode_id for e in chosen] == [0, 2, 5]
    with pytest.raises(ValueError, match=r"at least the number of houses \(3\), got 2"):
        per_house(eps, 2)


def test_current_shipped_lines_are_read_not_rerun(tmp_path):
    shipped = tmp_path / "shipped"
    (shipped / "oracle").mkdir(parents=True)
    (shipped / "oracle" / "baseline.jsonl").write_text("\n".join(_lines(3)) + "\n")
    got = notebook_runs(shipped, tmp_path / "work")
    assert got.shipped and got.split == "val" and got.folder == shipped and got.main == "oracle"
    assert {c: len(v) for c, v in got.runs_by["oracle"].items()} == {"baseline": 3}
    assert got.note == f"Everything below uses the shipped run in `{shipped}`."
    assert not (tmp_path / "work").exists()


@pytest.mark.skipif(
    importlib.util.find_spec("torch") is None,
    reason="an own ci run needs torch (the default crop encoder, Lite0)",
)
def test_lines_of_an_older_schema_fall_back_to_an_own_ci_run(tmp_path):
    shipped = tmp_path / "shipped"
    (shipped / "oracle").mkdir(parents=True)
    old = _lines(1)[0].replace('"schema":4', '"schema":2', 1)
    assert old != _lines(1)[0]
    (shipped / "oracle" / "baseline.jsonl").write_text(old + "\n")
    got = notebook_runs(
        shipped,
        tmp_path / "work",
        perceptions=("oracle",),
        configs=("baseline",),
        extra=(("learned", "baseline+rec_oracle"),),  # its perception is absent: skipped
        n_episodes=2,
        max_steps=6,
    )
    assert not got.shipped and got.split == "ci"
    assert got.folder == tmp_path / "work" / "embedded_ci"
    lines = got.runs_by["oracle"]["baseline"]
    assert list(got.runs_by) == ["oracle"] and list(got.runs_by["oracle"]) == ["baseline"]
    assert [ln["scene_id"] for ln in lines] == ["minihouse_1000", "minihouse_1001"]
    assert all(ln["split"] == "embedded/ci" and ln["steps"] <= 6 for ln in lines)
    assert (got.folder / "oracle" / "logs" / "baseline").is_dir()
    assert got.note.startswith(f"**No shipped results of the current schema** in `{shipped}`")
    assert "'schema' is 2" in got.note
    assert "own run: 2 `ci` episodes from 2 houses, 6-step budget, perception oracle" in got.note
