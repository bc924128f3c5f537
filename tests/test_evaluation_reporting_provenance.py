"""Tables that say where they come from: the provenance caption, params.json, its check."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from t2nav.core.paths import DATA_DIR
from t2nav.evaluation.cli import tables as cli_tables
from t2nav.evaluation.reporting.appendix import table_two_appendix
from t2nav.evaluation.reporting.headroom import headroom_table
from t2nav.evaluation.reporting.paper_tables import check_tables, write_tables
from t2nav.evaluation.reporting.provenance_caption import (
    Interval,
    bootstrap_intervals,
    provenance_of,
)
from t2nav.evaluation.reporting.table_format import Table
from t2nav.evaluation.reporting.targets import targets
from t2nav.evaluation.runs import files as RF
from t2nav.evaluation.runs import lines as R
from t2nav.evaluation.runs.gitinfo import RunProvenance

A, B = "a" * 40, "b" * 40


def _lines(cfg, succ, perception="oracle", houses=None, commit=A, **extra):
    """One line per entry of ``succ``; ``houses`` gives each line's scene (default: one house)."""
    houses = houses or ["h0"] * len(succ)
    axes = {"recognition": "detector", "loops": "tslc" if cfg.startswith("full") else "off"}
    fields = dict(
        object_category="chair", split="embedded/val", config=cfg, perception=perception,
        config_hash="h_" + cfg + perception, seed=0, success_0p2m=False, spl_0p2m=0.0,
        success_0p1m=False, spl_0p1m=0.0, distance_to_goal_m=0.5, path_length_m=3.0,
        d0_m=2.0, steps=20, stop_called=True, stop_kind="verified", goal_frames_seen=3,
        loop_detections=0, loop_detections_true=0, loop_true_events=0, loop_events_detected=0,
        loop_true_events_exploring=0, loop_events_detected_exploring=0,
        loop_detections_true_strict=0, loop_true_events_by_mode={}, distractors=1,
        lookalike=False, data_hash="", git_commit=commit, tree_clean=True, wall_time_s=1.0,
        versions={},
        redundant_share_30=None, revisit_steps_exploring=None, area_seen_m2_at=None,
        new_area_per_m=None, coverage_curve_m2=None,
        loop_detections_previous=0, loop_detections_zero=0,
    )  # fmt: skip
    return [
        R.make_line(
            episode_id=str(i), scene_id=h, success_1m=bool(s), spl_1m=0.5 * s,
            failure="verified" if s else "stopped_elsewhere", goal_reached=bool(s),
            **(fields | axes | extra),
        )
        for i, (s, h) in enumerate(zip(succ, houses))
    ]  # fmt: skip


def test_caption_names_split_counts_commit_and_intervals():
    houses = ["h0", "h0", "h1"]
    runs = {
        "learned": {"baseline": _lines("baseline", [1, 0, 1], "learned", houses)},
        "oracle": {"baseline": _lines("baseline", [1, 1, 1], "oracle", houses),
                   "full": _lines("full", [1, 1, 0], "oracle", houses)},
    }  # fmt: skip
    prov = provenance_of(runs, ("baseline", "full"), bootstrap_intervals(200, 3))
    assert prov.text() == (
        "Source: embedded/val, 3 runs (learned: baseline; oracle: baseline, full), each of the"
        f" same 3 episodes in 2 houses; all 9 lines of commit {A}, from a clean tree."
        " Intervals: SR / SPL: 95% episode-level percentile bootstrap (episodes resampled;"
        " B = 200, seed 3); Δ: 95% house-clustered percentile bootstrap (whole houses"
        " resampled; B = 200, seed 3); Δ 'ep.': 95% episode-level percentile bootstrap"
        " (episodes resampled; B = 200, seed 3)."
    )
    doc = prov.to_dict()
    assert doc["git_commits"] == {A: 9} and (doc["episodes"], doc["houses"]) == (3, 2)
    assert [i["resamples"] for i in doc["intervals"]] == ["episodes", "houses", "episodes"]
    assert provenance_of(runs, ("term",)) is None  # nothing to trace


def test_caption_lists_disagreeing_commits_and_unequal_runs():
    base = _lines("baseline", [1, 0, 1, 1], commit=A)
    base[3].update(git_commit=B, tree_clean=False)
    full = _lines("full", [1, 0], commit=A)
    text = provenance_of({"baseline": base, "full": full}).text()
    assert text == (
        "Source: embedded/val, 2 runs (oracle: baseline, full) of 2-4 episodes, not all the"
        f" same (4 episodes in 1 house over all runs); 6 lines of 2 different commits: {A}"
        f" (5 lines), {B} (1 lines), 1 of them from a dirty tree. Intervals: none."
    )
    unknown = _lines("full", [1], commit=None, tree_clean=None)
    assert "all 1 lines of no recorded commit, tree state not recorded on 1 of them" in (
        provenance_of({"full": unknown}).text()
    )
    with pytest.raises(ValueError, match="Interval.kind"):
        Interval("SR", "scenes", 10, 0)


def test_table_prints_its_provenance_in_all_three_formats():
    prov = provenance_of({"full": _lines("full", [1])}, intervals=[Interval("SR", "houses", 9, 1)])
    t = Table(["a", "b"], [["1", "2"]], "Cap", ["note"], provenance=prov)
    said = prov.text()
    assert t.to_markdown().startswith(f"**Cap**\n\n{said}\n\n| a | b |")
    assert "\\caption{Cap. Source: embedded/val, 1 run (oracle: full), the same 1 episode" in (
        t.to_latex()
    )
    assert "95\\% house-clustered" in t.to_latex() and t.to_latex().count("note.") == 1
    doc = json.loads(t.to_json())
    assert list(doc) == ["caption", "provenance", "columns", "rows", "notes"]
    assert doc["provenance"]["text"] == said
    assert "provenance" not in json.loads(Table(["a"], [["1"]], "c").to_json())


def _two_houses(cfg, with_succ, perception="learned", **extra):
    # house h0: 5 episodes the run with the module wins, the run without loses; h1: both lose
    return _lines(cfg, with_succ, perception, ["h0"] * 5 + ["h1"] * 5, **extra)


def test_appendix_delta_resamples_houses_with_the_episode_interval_beside():
    runs = {
        "full": _two_houses("full", [0] * 10),
        "full-noguess": _two_houses("full-noguess", [1] * 5 + [0] * 5),
    }
    t = table_two_appendix(runs, n_resamples=2000, seed=0)
    assert t.columns[5:9] == ["ΔSR", "ΔSR ep.", "ΔSPL", "ΔSPL ep."]
    off = t.rows[1]
    # two houses of Δ 100 and 0: a quarter of the resamples draw h0 twice (100), a quarter h1
    # twice (0), so the clustered 95% interval is [0, 100]; episodes resampled are narrower
    assert off[5] == "+50.0 [+0.0, +100.0]" and off[7] == "+25.0 [+0.0, +50.0]"
    assert off[6] != "[+0.0, +100.0]" and off[6].startswith("[+")
    assert t.rows[0][5:9] == ["–"] * 4
    assert "Δ: 95% house-clustered" in t.to_markdown()
    assert "'ep.' is the episode-level interval" in t.to_markdown()


def test_headroom_delta_resamples_houses_with_the_episode_interval_beside():
    runs = {
        "baseline": _two_houses("baseline", [0] * 10),
        "baseline+rec_oracle": _two_houses("baseline+rec_oracle", [1] * 5 + [0] * 5,
                                           recognition="oracle"),
    }  # fmt: skip
    t = headroom_table(runs, n_resamples=2000, seed=0)
    rows = {r[0]: r for r in t.rows}
    assert rows["baseline+rec_oracle"][6] == "+50.0 [+0.0, +100.0]"
    assert rows["baseline+rec_oracle"][7] != "[+0.0, +100.0]"
    assert rows["baseline"][6:10] == ["–"] * 4
    assert "2 runs (learned: baseline, baseline+rec_oracle)" in t.provenance.text()


def test_targets_say_the_split_they_report():
    t = targets({"full": _lines("full", [1, 0])})
    assert "Values measured on embedded/val, the split of these lines." in t.notes[-1]
    assert "measured on train" not in t.to_markdown()


def _run(tmp_path) -> Path:
    for cfg in ("baseline", "full"):
        with RF.ResultWriter(tmp_path / "run" / "oracle" / f"{cfg}.jsonl") as w:
            for ln in _lines(cfg, [1, 0, 1], houses=["h0", "h1", "h1"]):
                w.write(ln)
    return tmp_path / "run"


def test_params_record_commit_tree_and_command_and_regenerate(tmp_path):
    run = _run(tmp_path)
    state = RunProvenance(B, True)
    command = ["t2nav", "tables", "--results", str(run)]
    write_tables(run, run / "tables", n_resamples=50, command=command, generated_at=state)
    params = json.loads((run / "tables" / "params.json").read_text())
    assert params == {"dataset": "embedded", "n_resamples": 50, "perceptions": None, "seed": 0,
                      "git_commit": B, "tree_clean": True, "command": command}  # fmt: skip
    # the captions name the lines' commit, not the commit the tables were generated at
    assert f"commit {A}" in (run / "tables" / "table2.md").read_text()
    assert B not in (run / "tables" / "table2.md").read_text()
    assert check_tables(run) == []  # regenerated with the recorded state: the same bytes
    del params["command"]
    (run / "tables" / "params.json").write_text(json.dumps(params, sort_keys=True) + "\n")
    assert check_tables(run) == [
        f"{run / 'tables' / 'params.json'}: no command (where the tables come from):"
        " rerun t2nav tables"
    ]


def test_tables_command_records_itself_and_refuses_to_ship_from_a_dirty_tree(tmp_path, monkeypatch):
    run = _run(tmp_path)
    dirty = RunProvenance(B, False, ("t2nav/x.py",))
    monkeypatch.setattr(cli_tables, "run_provenance", lambda exclude: dirty)
    argv = ["--results", str(run), "--resamples", "20"]
    assert cli_tables.main(argv) == 0  # outside data/: any tree, and params.json says which
    params = json.loads((run / "tables" / "params.json").read_text())
    assert params["command"] == ["t2nav", "tables", *argv] and params["tree_clean"] is False
    shipped = DATA_DIR / "results" / "never_written" / "tables"
    with pytest.raises(ValueError, match="dirty tree .*t2nav/x.py"):
        cli_tables.shipping_state(run, shipped)
    assert not shipped.exists()
    clean = RunProvenance(B, True)
    monkeypatch.setattr(cli_tables, "run_provenance", lambda exclude: clean)
    assert cli_tables.shipping_state(run, shipped) == clean
    monkeypatch.setattr(cli_tables, "run_provenance", lambda exclude: RunProvenance(None, None))
    with pytest.raises(ValueError, match="not a git checkout"):
        cli_tables.shipping_state(run, shipped)
