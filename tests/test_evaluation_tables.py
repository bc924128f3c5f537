"""Table writers against expected text; Table I/II content from synthetic result lines."""

from __future__ import annotations

import json

import pytest

from t2nav.evaluation.reporting.appendix import table_two_appendix
from t2nav.evaluation.reporting.cited import TABLE1_CITED, TABLE2_PAPER, TEXT_GAINS
from t2nav.evaluation.reporting.module_effects import module_effects
from t2nav.evaluation.reporting.paper_tables import load_runs, table_one, table_two, write_tables
from t2nav.evaluation.reporting.stops_loops import (
    loop_scores,
    stop_counts,
    stop_scores,
    stops_and_loops,
)
from t2nav.evaluation.reporting.table_format import Table, latex_escape
from t2nav.evaluation.reporting.targets import target_rows, targets
from t2nav.evaluation.runs import files as RF
from t2nav.evaluation.runs import lines as R
from t2nav.evaluation.runs.folders import load_perceptions


def test_markdown_expected_text():
    t = Table(["Method", "SR ↑"], [["a_b", "1.0"], ["T²-Nav", "2.0"]], "Cap", ["note 1"], [1])
    assert t.to_markdown() == (
        "**Cap**\n\n| Method | SR ↑ |\n|:---|---:|\n| a_b | 1.0 |\n| T²-Nav | 2.0 |\n\n- note 1\n"
    )


def test_latex_booktabs_expected_text():
    t = Table(["Method", "SR ↑"], [["a_b", "1.0"], ["T²-Nav", "50%"]], "Cap", ["note 1"], [1])
    assert t.to_latex() == (
        "\\begin{table}[t]\n\\centering\n\\small\n\\begin{tabular}{lr}\n\\toprule\n"
        "Method & SR $\\uparrow$ \\\\\n\\midrule\na\\_b & 1.0 \\\\\n\\midrule\n"
        "T$^2$-Nav & 50\\% \\\\\n\\bottomrule\n\\end{tabular}\n\\caption{Cap. note 1.}\n"
        "\\end{table}\n"
    )


def test_table_validates_shapes():
    with pytest.raises(ValueError, match="rows\\[0\\]"):
        Table(["a", "b"], [["1"]], "c")
    with pytest.raises(ValueError, match="align"):
        Table(["a", "b"], [["1", "2"]], "c", align="lx")


def test_latex_escape_specials():
    assert latex_escape("100% & a_b #1 Δ") == "100\\% \\& a\\_b \\#1 $\\Delta$"


def test_paper_rows_resolve_the_label_problem():
    by = {r.config: r for r in TABLE2_PAPER}
    for cfg, (dsr, dspl) in TEXT_GAINS.items():
        # the text's gains over the baseline land on the row the kit maps to cfg (rounding)
        assert by[cfg].sr - by["baseline"].sr == pytest.approx(dsr, abs=0.06)
        assert by[cfg].spl - by["baseline"].spl == pytest.approx(dspl, abs=0.06)
    assert by["term"].printed_label.startswith("w/o Temporal")
    assert [r.method for r in TABLE1_CITED][-1] == "T²-Nav"


def _lines(cfg, succ, spl, perception="oracle", **extra):
    return [
        R.make_line(
            episode_id=str(i),
            scene_id="h0",
            object_category="chair",
            split="val",
            config=cfg,
            perception=perception,
            config_hash="h_" + cfg + perception,
            seed=0,
            success_1m=bool(s),
            spl_1m=p,
            success_0p2m=False,
            spl_0p2m=0.0,
            success_0p1m=False,
            spl_0p1m=0.0,
            distance_to_goal_m=0.5,
            path_length_m=3.0,
            d0_m=2.0,
            steps=20,
            stop_called=True,
            stop_kind="verified",
            failure="verified" if s else "stopped_elsewhere",
            goal_frames_seen=3,
            goal_reached=bool(s),
            loop_detections=0,
            loop_detections_true=0,
            loop_true_events=0,
            loop_events_detected=0,
            loop_true_events_exploring=0,
            loop_events_detected_exploring=0,
            loop_detections_true_strict=0,
            loop_true_events_by_mode={},
            redundant_share_30=None,
            revisit_steps_exploring=None,
            area_seen_m2_at=None,
            new_area_per_m=None,
            coverage_curve_m2=None,
            loop_detections_previous=0,
            loop_detections_zero=0,
            recognition="detector",
            loops="off",
            distractors=1,
            lookalike=False,
            data_hash="",
            git_commit=None,
            tree_clean=None,
            wall_time_s=1.0,
            versions={},
        )
        | extra
        for i, (s, p) in enumerate(zip(succ, spl))
    ]


def test_table_two_cells():
    runs = {
        "baseline": _lines("baseline", [1, 1, 1, 1], [0.5] * 4),
        "full": _lines("full", [1, 1, 1, 1], [0.75] * 4),
    }
    t = table_two(runs, n_resamples=200)
    assert t.columns[3:11] == [
        "N (oracle)",
        "Houses (oracle)",
        "SR (oracle)",
        "SPL (oracle)",
        "ΔSR (oracle)",
        "ΔSR ep. (oracle)",
        "ΔSPL (oracle)",
        "ΔSPL ep. (oracle)",
    ]
    md = t.to_markdown()
    rows = {r[0]: r for r in t.rows}
    assert rows["Baseline (UniGoal)"][1:] == [
        "66.16",
        "24.83",
        "4",
        "1",
        "100.0 [100.0, 100.0]",
        "50.0 [50.0, 50.0]",
        "–",
        "–",
        "–",
        "–",
    ]
    assert rows["T²-Nav (TeRM + TSLC)"][3:] == [
        "4",
        "1",
        "100.0 [100.0, 100.0]",
        "75.0 [75.0, 75.0]",
        "+0.0 [+0.0, +0.0]",
        "[+0.0, +0.0]",
        "+25.0 [+25.0, +25.0]",
        "[+25.0, +25.0]",
    ]
    assert rows["Baseline + TeRM (printed 'w/o TeRM')"][3:6] == ["0", "–", "not run"]
    assert "resamples houses (scene_id)" in md
    assert "baseline + TeRM and baseline + TSLC" in md


def test_table_two_puts_both_perceptions_side_by_side():
    runs = {
        "oracle": {"baseline": _lines("baseline", [1, 1, 0, 0], [0.5, 0.5, 0, 0]),
                   "full": _lines("full", [1, 1, 1, 0], [0.5, 0.5, 0.5, 0])},
        "learned": {"baseline": _lines("baseline", [1, 0, 0, 0], [0.5, 0, 0, 0], "learned"),
                    "full": _lines("full", [0, 0, 0, 0], [0.0] * 4, "learned")},
    }  # fmt: skip
    t = table_two(runs, n_resamples=200)
    assert t.columns[3] == "N (learned)" and t.columns[11] == "N (oracle)"  # learned first
    full = next(r for r in t.rows if r[0].startswith("T²-Nav"))
    assert full[5] == "0.0 [0.0, 0.0]" and full[13] == "75.0 [25.0, 100.0]"
    assert full[7].startswith("-25.0 [") and full[15].startswith("+25.0 [")
    with pytest.raises(ValueError, match="differ in perception"):
        table_two({"baseline": runs["oracle"]["baseline"], "full": runs["learned"]["full"]})


def test_stops_and_loop_precision_recall():
    lines = _lines("tslc", [1, 0, 0], [0.5, 0, 0])
    lines[0].update(loop_detections=4, loop_detections_true=3, loop_true_events=2,
                    loop_events_detected=1)  # fmt: skip
    lines[0].update(
        loop_detections_true_strict=1,
        loop_true_events_exploring=1,
        loop_events_detected_exploring=1,
    )
    lines[1].update(stop_kind="final_guess", loop_true_events=2)
    lines[2].update(stop_kind="none", stop_called=False)
    t = stops_and_loops({"tslc": lines, "baseline": _lines("baseline", [0], [0.0])})
    rows = {r[1]: r for r in t.rows}
    assert rows["tslc"][:6] == ["oracle", "tslc", "3", "1", "1", "1"]
    assert rows["tslc"][13:] == ["4", "0.25 (1/4)", "1.00 (1/1)", "0.75 (3/4)", "2", "0.25 (1/4)"]
    no = "– (no TSLC)"
    assert rows["baseline"][13:] == ["0", no, no, no, "0", no]  # no detector
    assert loop_scores(lines)["precision_strict"] == pytest.approx(0.25)
    old = [{k: v for k, v in ln.items() if k != "loop_detections_true_strict"} for ln in lines]
    assert loop_scores(old)["precision_strict"] is None  # lines before issue 18: not guessed
    assert loop_scores(lines)["precision"] == pytest.approx(0.75)
    assert stop_counts(lines) == {"verified": 1, "final_guess": 1, "none": 1}
    lines[0].update(loop_detections=0, loop_detections_true=0, loop_events_detected=0)
    lines[0].update(loop_detections_true_strict=0, loop_events_detected_exploring=0)
    t = stops_and_loops({"tslc": lines})
    assert t.rows[0][13:] == ["0", "–", "0.00 (0/1)", "–", "2", "0.00 (0/4)"]


def test_table_one_marks_cited_rows(tmp_path):
    runs = {
        "baseline": _lines("baseline", [1, 0], [0.5, 0.0]),
        "full": _lines("full", [1, 1], [0.5, 0.5]),
    }
    t = table_one(runs, n_resamples=200)
    cited = [r for r in t.rows if r[-1] == "reported by the paper (HM3D)"]
    assert len(cited) == len(TABLE1_CITED)
    kit = [r for r in t.rows if r[-1].startswith("run by this kit")]
    assert [r[0] for r in kit] == ["Baseline (UniGoal-like), this kit, oracle perception",
                                   "T²-Nav, this kit, oracle perception"]  # fmt: skip
    assert kit[0][3].startswith("50.0 [") and kit[1][3] == "100.0 [100.0, 100.0]"


def test_module_effects_subsets():
    base = _lines("baseline", [0, 0, 1, 1], [0.0, 0.0, 0.5, 0.5])
    tslc = _lines("tslc", [1, 0, 1, 1], [0.5, 0.0, 0.5, 0.5])
    base[0]["loop_true_events"] = 2  # the baseline revisited places in episode 0 ...
    tslc[0]["loop_true_events"] = 0  # ... TSLC did not, and succeeded
    for ln in (base[1], tslc[1]):
        ln["lookalike"] = True
    t = module_effects({"baseline": base, "tslc": tslc}, n_resamples=200)
    rows = {r[3]: r for r in t.rows}
    assert rows["true loop (run without)"][4:8] == [
        "1",
        "1",
        "+100.0 [+100.0, +100.0]",
        "[+100.0, +100.0]",
    ]
    assert rows["no true loop"][4:7] == ["3", "1", "+0.0 [+0.0, +0.0]"]
    assert rows["look-alike distractor"][4:7] == ["1", "1", "+0.0 [+0.0, +0.0]"]
    assert rows["no look-alike"][4] == "3" and rows["no look-alike"][0] == "oracle"
    tslc[0].update(loop_detections=2, loop_detections_true=1)
    base[2]["loop_true_events"] = 1
    tslc[2].update(loop_true_events=1, loop_events_detected=1)
    note = module_effects({"baseline": base, "tslc": tslc}, n_resamples=50).notes[-1]
    assert "oracle tslc: precision 0.50 (1/2), recall 1.00 (1/1)" in note


def test_write_and_load(tmp_path):
    for cfg in ("baseline", "full"):
        with RF.ResultWriter(tmp_path / f"{cfg}.jsonl") as w:
            for ln in _lines(cfg, [1, 0, 1], [0.4, 0.0, 0.9]):
                w.write(ln)
    paths = write_tables(tmp_path, tmp_path / "out", n_resamples=100)
    assert sorted(p.name for p in paths) == sorted(
        [f"{t}.{e}" for t in ("module_effects", "power", "stops_loops", "table1", "table2",
                              "failures", "failure_transitions", "targets", "redundancy")
         for e in ("md", "tex", "json")] + ["params.json"]
    )  # fmt: skip
    doc = json.loads((tmp_path / "out" / "table2.json").read_text())
    assert doc["columns"][3] == "N (oracle)" and len(doc["rows"]) == 4
    assert "\\toprule" in (tmp_path / "out" / "table2.tex").read_text()
    with open(tmp_path / "full.jsonl", "a") as fh:
        fh.write(R.dumps_line(_lines("full", [1], [1.0])[0] | {"config_hash": "other"}) + "\n")
    with pytest.raises(ValueError, match="configurations"):
        load_runs(tmp_path)
    (tmp_path / "full.jsonl").write_text(R.dumps_line(_lines("full", [1], [1.0])[0]) + "\n")
    with open(tmp_path / "full.jsonl", "a") as fh:
        fh.write(
            R.dumps_line(_lines("full", [1], [1.0], "learned")[0] | {"config_hash": "h_fulloracle"})
            + "\n"
        )
    with pytest.raises(ValueError, match="perception"):
        load_runs(tmp_path)
    with pytest.raises(ValueError, match="no <config>.jsonl"):
        write_tables(tmp_path / "empty", tmp_path / "o")


def test_run_folder_layout_by_perception(tmp_path):
    for p in ("oracle", "learned"):
        for cfg in ("baseline", "full"):
            with RF.ResultWriter(tmp_path / p / f"{cfg}.jsonl") as w:
                for ln in _lines(cfg, [1, 0], [0.4, 0.0], p):
                    w.write(ln)
    runs = load_perceptions(tmp_path)
    assert list(runs) == ["oracle", "learned"] and set(runs["learned"]) == {"baseline", "full"}
    write_tables(tmp_path, tmp_path / "tables", n_resamples=50)
    t1 = (tmp_path / "tables" / "table1.md").read_text()
    assert "T²-Nav, this kit, learned perception" in t1 and "oracle perception" in t1
    assert "N (learned)" in (tmp_path / "tables" / "table2.md").read_text()
    params = json.loads((tmp_path / "tables" / "params.json").read_text())
    assert {k: params[k] for k in ("dataset", "n_resamples", "perceptions", "seed", "command")} == {
        "dataset": "embedded", "n_resamples": 50, "perceptions": None, "seed": 0, "command": None
    }  # fmt: skip
    assert set(params) == {"dataset", "n_resamples", "perceptions", "seed", "command",
                           "git_commit", "tree_clean"}  # fmt: skip
    # lines of the other perception in a perception's folder are refused
    with RF.ResultWriter(tmp_path / "oracle" / "term.jsonl") as w:
        w.write(_lines("term", [1], [0.5], "learned")[0])
    with pytest.raises(ValueError, match="not 'oracle'"):
        load_perceptions(tmp_path)
    (tmp_path / "oracle" / "term.jsonl").unlink()
    with RF.ResultWriter(tmp_path / "full.jsonl") as w:  # the older flat layout beside it
        w.write(_lines("full", [1], [0.5])[0])
    with pytest.raises(ValueError, match="holds both"):
        load_perceptions(tmp_path)


def test_table_one_success_distance_and_pre_explored_columns():
    from t2nav.evaluation.reporting.cited import TABLE1_LATER, episodes_implied

    runs = {"baseline": _lines("baseline", [1, 0], [0.5, 0.0])}
    t = table_one(runs, n_resamples=50)
    assert t.columns[-3:] == ["Success at", "Pre-explored", "Source"]
    rows = {r[0]: r for r in t.rows}
    assert rows["MG-Nav"][3:5] == ["78.5", "59.3"] and rows["MG-Nav"][-3:-1] == ["1.0 m", "yes"]
    assert rows["MG-Nav"][-1].startswith("reported by MG-Nav")
    assert [(r.method, r.sr, r.spl) for r in TABLE1_LATER] == [
        ("BSC-Nav", 71.4, 57.2),
        ("GaussNav", 72.5, 57.8),
        ("MG-Nav", 78.5, 59.3),
    ]
    assert rows["IEVE"][3:5] == ["70.2", "25.2"] and rows["IEVE"][-3:-1] == ["0.2 m", "no"]
    assert rows["Mod-IIN"][-3] == "0.1 m" and rows["UniGoal"][-3:-1] == ["1.0 m", "no"]
    assert rows["GOAT"][-3:-1] == ["–", "–"]  # protocol not checked: said, not guessed
    kit = rows["Baseline (UniGoal-like), this kit, oracle perception"]
    assert kit[-3:-1] == ["1.0 m", "no"]
    assert sum(r[0] == "IEVE" for r in t.rows) == 1
    # the paper's Table II rates are not whole numbers of its 200 episodes
    assert episodes_implied(75.62) == pytest.approx(151.24)
    assert episodes_implied(66.16) == pytest.approx(132.32)


def test_stops_columns_verified_precision_recall_and_guess_share():
    lines = _lines("full", [1, 1, 0, 1, 0], [0.5] * 5)
    lines[1].update(stop_kind="final_guess")
    lines[3].update(stop_kind="final_guess")
    lines[4].update(stop_kind="none", stop_called=False)
    # verified: 0 (win), 2 (loss); final guesses 1, 3 (wins)
    for ln in lines:
        ln.pop("goal_reached")  # a line without the field: recall is not known
    sc = stop_scores(lines)
    assert (sc["verified"], sc["verified_ok"], sc["successes"], sc["guess_successes"]) == (
        2, 1, 3, 2,
    )  # fmt: skip
    assert sc["precision"] == 0.5 and sc["guess_share"] == pytest.approx(2 / 3)
    assert sc["reached"] is None and sc["recall"] is None  # lines without goal_reached
    row = stops_and_loops({"full": lines}).rows[0]
    assert row[6:9] == ["0.50 (1/2)", "–", "0.67 (2/3)"]
    for ln, reached in zip(lines, (True, True, True, True, False)):
        ln["goal_reached"] = reached
    assert stop_scores(lines)["recall"] == 0.25  # one verified win among 4 that got there
    assert stops_and_loops({"full": lines}).rows[0][7] == "0.25 (1/4)"


def test_table_two_appendix_rows_per_perception():
    runs = {
        "oracle": {"full": _lines("full", [1, 1, 1, 0], [0.5] * 4),
                   "full-noguess": _lines("full-noguess", [1, 0, 0, 0], [0.75] * 4)},
        "learned": {"full": _lines("full", [1, 0, 0, 0], [0.5] * 4, "learned")},
    }  # fmt: skip
    runs["oracle"]["full-noguess"][1].update(stop_kind="none", stop_called=False)
    t = table_two_appendix(runs, n_resamples=100)
    rows = {(r[0], r[1]): r for r in t.rows}
    off = rows[("oracle", "T²-Nav, final guesses off")]
    assert off[2] == "4"
    assert off[3].startswith("25.0 [") and off[5].startswith("-50.0 [")
    assert off[9:] == ["3", "0", "1"]
    assert rows[("oracle", "T²-Nav")][5] == "–"
    assert rows[("learned", "T²-Nav, final guesses off")][3] == "not run"


def test_targets_met_and_not_met():
    oracle = _lines("full", [1, 1, 1, 0], [0.5] * 4)
    oracle[2].update(stop_kind="final_guess")  # 2 of 3 successes verified: 0.67 < 0.70
    learned = _lines("full", [1, 1, 0, 0], [0.5] * 4, "learned")
    learned[2].update(stop_kind="none")
    learned[3].update(stop_kind="none")
    rows = target_rows({"oracle": {"full": oracle}, "learned": {"full": learned}})
    got = {(r["target"], r["perception"]): (r["value"], r["met"]) for r in rows}
    assert got[("verified stops / successes", "oracle")] == ("0.67 (2/3)", False)
    assert got[("verified precision", "oracle")] == ("0.67 (2/3)", False)  # one verified loss
    assert got[("verified stops / successes", "learned")] == ("1.00 (2/2)", True)
    assert got[("verified precision", "learned")] == ("1.00 (2/2)", True)
    assert got[("oracle >= learned, SR", "both")] == ("75.0 vs 50.0", True)
    assert got[("oracle >= learned, SPL", "both")] == ("50.0 vs 50.0", True)
    assert targets({"oracle": {"full": oracle}}).rows[0][-1] == "not met"
    empty = target_rows({"full": _lines("full", [0, 0], [0.0, 0.0])})
    assert [r["met"] for r in empty] == [False, False]  # nothing supports them
