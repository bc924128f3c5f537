"""The specification table, Table II on both explorers and the cited gains read both ways, on
hand-built study folders (lines + resolved YAMLs in tmp_path)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from fakes import fake_line

from t2nav.agent.config import AgentConfig
from t2nav.core.overrides import dump_yaml, to_dict
from t2nav.core.paths import DATA_DIR
from t2nav.evaluation.cli import tables as cli_tables
from t2nav.evaluation.reporting.cited import (
    TABLE2_PAPER,
    TEXT_GAINS,
    cited_readings,
    label_gains,
    readings_note,
)
from t2nav.evaluation.reporting.specification import (
    specification_csv,
    specification_curve,
    specification_rows,
    specification_table,
)
from t2nav.evaluation.reporting.study_tables import check_study_tables, table_two_explorers
from t2nav.evaluation.runs.files import read_results
from t2nav.evaluation.runs.lines import dumps_line
from t2nav.evaluation.runs.study import load_selection, load_study
from t2nav.worlds.config import WorldConfig

HOUSES = ["h0", "h0", "h1", "h1"]
CHOSEN = {
    "term.reading": "view_evidence",
    "navigator.loop_response": "visited_cost",
    "tslc.mode": "segments",
}


def _modules(term: str | None = None, response: str | None = None, mode: str = "segments"):
    """Agent values of a file running TeRM with ``term`` and / or TSLC with ``response``."""
    values = {"use_term": term is not None, "use_tslc": response is not None}
    if term is not None:
        values["term.reading"] = term
    if response is not None:
        values |= {"navigator.loop_response": response, "tslc.mode": mode}
    return values


#: name -> (agent values, success per episode of HOUSES); SPL is 0.5 per success.
FILES = {
    "baseline": (_modules(), [1, 0, 0, 1]),
    "term.view_evidence": (_modules("view_evidence"), [1, 1, 0, 1]),
    "term.frame_mean": (_modules("frame_mean"), [1, 0, 0, 0]),
    "tslc.visited_cost": (_modules(None, "visited_cost"), [0, 0, 0, 1]),
    "tslc.cumulative_blacklist": (_modules(None, "blacklist", "cumulative"), [1, 0, 1, 1]),
    "full": (_modules("view_evidence", "visited_cost"), [1, 1, 1, 1]),
}


def _write(folder: Path, name: str, values: dict, succ, perception="learned", keys=None):
    """``<folder>/<name>.jsonl`` and its resolved YAML; explorer from the folder's name."""
    folder.mkdir(parents=True, exist_ok=True)
    agent = AgentConfig().with_values({**values, "navigator.explorer": folder.name}).resolved()
    h = f"h_{folder.name}_{name}_{perception}"
    doc = {"config": name, "perception": perception, "split": "val", "seed": 0}
    doc |= {"config_hash": h, "config_hash_rule": 2}
    doc |= {"agent": to_dict(agent), "world": to_dict(WorldConfig())}
    (folder / f"{name}.config.yaml").write_text(dump_yaml(doc), encoding="utf-8")
    keys = keys if keys is not None else range(len(succ))
    lines = [
        fake_line(
            episode_id=str(i), scene_id=HOUSES[i], split="val", config=name,
            perception=perception, config_hash=h, success_1m=bool(succ[i]),
            spl_1m=0.5 * succ[i],
        )
        for i in keys
    ]  # fmt: skip
    text = "".join(dumps_line(ln) + "\n" for ln in lines)
    (folder / f"{name}.jsonl").write_text(text, encoding="utf-8")


@pytest.fixture()
def study(tmp_path) -> Path:
    root = tmp_path / "study"
    for name, (values, succ) in FILES.items():
        _write(root / "learned" / "unigoal", name, values, succ)
    for name in ("baseline", "term.view_evidence"):  # the stronger baseline, a smaller block
        values, succ = FILES[name]
        _write(root / "learned" / "kit", name, values, [1, 1, 1, 0] if name == "baseline" else succ)
    (root / "learned" / "unigoal" / "logs").mkdir()  # not an explorer: skipped
    return root


def test_rows_read_the_yaml_and_pair_against_the_baseline(study):
    rows = specification_rows(study, CHOSEN, n_resamples=2000, seed=0)
    got = [(r.file.explorer, r.file.name, r.file.module, r.file.reading, r.file.detection)
           for r in rows]  # fmt: skip
    assert got == [
        ("unigoal", "term.frame_mean", "TeRM", "frame_mean", "–"),
        ("unigoal", "term.view_evidence", "TeRM", "view_evidence", "–"),
        ("unigoal", "tslc.cumulative_blacklist", "TSLC", "blacklist", "cumulative"),
        ("unigoal", "tslc.visited_cost", "TSLC", "visited_cost", "segments"),
        ("unigoal", "full", "both", "view_evidence + visited_cost", "segments"),
        ("kit", "term.view_evidence", "TeRM", "view_evidence", "–"),
    ]
    by = {(r.file.explorer, r.file.name): r for r in rows}
    ve = by["unigoal", "term.view_evidence"]
    # baseline 1,0,0,1 (SR 50, SPL 25); view_evidence 1,1,0,1: SR 75, SPL 37.5, Δ +25 / +12.5
    assert (ve.n, ve.houses, ve.sr, ve.spl) == (4, 2, 75.0, 37.5)
    assert ve.d_sr.houses.mean == pytest.approx(25.0) and ve.d_spl.houses.mean == 12.5
    # d = (0, 100 | 0, 0): house means 50 and 0; resampled two houses give 0, 25 or 50, each
    # extreme with probability 1/4, so the 2.5th / 97.5th percentiles are exactly 0 and 50
    assert (ve.d_sr.houses.low, ve.d_sr.houses.high) == (0.0, 50.0)
    assert by["unigoal", "full"].d_sr.houses.mean == pytest.approx(50.0)
    assert by["unigoal", "tslc.visited_cost"].d_sr.houses.mean == pytest.approx(-25.0)
    # kit's baseline is 1,1,1,0: view_evidence 1,1,0,1 there is Δ 0
    assert by["kit", "term.view_evidence"].d_sr.houses.mean == pytest.approx(0.0)
    marked = {k for k, r in by.items() if r.chosen}
    assert marked == {("unigoal", "term.view_evidence"), ("unigoal", "tslc.visited_cost"),
                      ("unigoal", "full"), ("kit", "term.view_evidence")}  # fmt: skip
    assert not any(r.chosen for r in specification_rows(study, None, n_resamples=50))


def test_table_csv_and_caption(study):
    table = specification_table(study, CHOSEN, n_resamples=2000, seed=0)
    md = table.to_markdown()
    assert "| unigoal | learned | term.view_evidence | TeRM | view_evidence | – | 4 | 2 | 75.0 |" \
        " 37.5 | +25.0 [+0.0, +50.0] | +12.5 [+0.0, +25.0] | ✓ |" in md  # fmt: skip
    assert "| unigoal | learned | term.frame_mean | TeRM | frame_mean | – | 4 | 2 | 25.0 |" in md
    assert (
        "Source: val, 8 runs (learned: unigoal/baseline, unigoal/term.frame_mean," in md
        and "house-clustered percentile bootstrap" in md
    )
    assert table.midrules == [0, 5]  # a rule before each explorer / perception block
    assert "unigoal / learned (baseline): N 4, SR 50.0, SPL 25.0" in " ".join(table.notes)
    csv = specification_csv(specification_rows(study, CHOSEN, n_resamples=2000)).splitlines()
    assert csv[0].startswith("explorer,perception,file,module,reading,detection,n,houses,sr")
    assert csv[2] == (
        "unigoal,learned,term.view_evidence,TeRM,view_evidence,–,4,2,75.0000,"
        "37.5000,25.0000,0.0000,50.0000,12.5000,0.0000,25.0000,baseline,1"
    )


def test_different_episodes_name_both_files(study):
    folder = study / "learned" / "unigoal"
    values, succ = FILES["term.view_evidence"]
    _write(folder, "term.view_evidence", values, succ, keys=[0, 1, 2])
    said = "term.view_evidence.jsonl and its baseline .*baseline.jsonl hold different episodes"
    with pytest.raises(ValueError, match=said + " \\(0 only in the first, 1 only in the"):
        specification_rows(study, None, n_resamples=10)


def test_a_second_baseline_is_refused(study):
    _write(study / "learned" / "kit", "baseline2", FILES["baseline"][0], [1, 1, 1, 1])
    with pytest.raises(ValueError, match="learned/kit: needs exactly one baseline"):
        specification_rows(study, None, n_resamples=10)


def test_a_yaml_without_the_explorer_reads_as_kit(tmp_path):
    """A shipped v3 YAML (no navigator.explorer, no term.reading) copied into a study."""
    shipped = DATA_DIR / "results" / "embedded_val" / "learned"
    text = (shipped / "baseline.config.yaml").read_text(encoding="utf-8")
    assert "explorer" not in text and "reading" not in text
    for explorer in ("kit", "unigoal"):
        folder = tmp_path / explorer / "learned" / explorer
        folder.mkdir(parents=True)
        shutil.copy(shipped / "baseline.config.yaml", folder / "baseline.config.yaml")
        lines = read_results(shipped / "baseline.jsonl")[:3]
        (folder / "baseline.jsonl").write_text("".join(dumps_line(ln) + "\n" for ln in lines))
    (f,) = load_study(tmp_path / "kit")
    assert (f.explorer, f.module, f.agent.term.reading) == ("kit", "baseline", "frame_mean")
    assert f.agent.navigator.loop_response == "blacklist" and len(f.lines) == 3
    with pytest.raises(ValueError, match="explorer is 'kit' \\(kit when absent\\), but the file"):
        load_study(tmp_path / "unigoal")


def test_cited_gains_both_ways():
    by = {r.config: r for r in TABLE2_PAPER}
    assert (by["full"].sr, by["term"].sr, by["tslc"].sr) == (75.62, 74.99, 72.22)
    assert by["term"].label_short == "w/o TeRM" and by["tslc"].label_short == "w/o TSLC"
    g = label_gains()  # T²-Nav minus each printed "w/o" row
    assert g["term"] == pytest.approx((75.62 - 74.99, 28.38 - 28.28))
    assert g["term"] == pytest.approx((0.63, 0.10)) and g["tslc"] == pytest.approx((3.40, 2.90))
    assert cited_readings() == {"text": TEXT_GAINS, "labels": g}
    assert TEXT_GAINS == {"term": (8.8, 3.5), "tslc": (6.1, 0.7)}
    note = readings_note()
    assert "75.62 − 74.99 = +0.6 SR" in note and "75.62 − 72.22 = +3.4 SR" in note
    assert "text +8.8 / +3.5" in note and "text +6.1 / +0.7" in note


def test_table_two_on_both_explorers(study):
    table = table_two_explorers(study, CHOSEN, n_resamples=500, seed=0)
    head = [(r[0], r[1], r[2], r[3:7]) for r in table.rows]
    assert head == [
        ("unigoal (headline)", "Baseline", "–", ["66.16", "24.83", "66.16", "24.83"]),
        ("unigoal (headline)", "+ TeRM", "view_evidence", ["+8.8", "+3.5", "+0.6", "+0.1"]),
        ("unigoal (headline)", "+ TSLC", "visited_cost (segments)",
         ["+6.1", "+0.7", "+3.4", "+2.9"]),
        ("unigoal (headline)", "T²-Nav (TeRM + TSLC)", "view_evidence + visited_cost (segments)",
         ["75.62", "28.38", "75.62", "28.38"]),
        ("unigoal (headline)", "+ TeRM, today's reading", "frame_mean", ["–"] * 4),
        ("unigoal (headline)", "+ TSLC, today's reading", "blacklist (cumulative)", ["–"] * 4),
        ("kit (stronger baseline)", "Baseline", "–", ["66.16", "24.83", "66.16", "24.83"]),
        ("kit (stronger baseline)", "+ TeRM", "view_evidence", ["+8.8", "+3.5", "+0.6", "+0.1"]),
    ]  # fmt: skip
    assert table.midrules == [0, 6]
    n, houses, sr, _, dsr = table.rows[1][7:12]
    assert (n, houses, sr.split()[0], dsr.split()[0]) == ("4", "2", "75.0", "+25.0")
    assert table.rows[4][11].split()[0] == "-25.0"  # frame_mean 1,0,0,0 against 1,0,0,1
    assert "N (oracle)" not in table.columns
    without = table_two_explorers(study, None, n_resamples=50)
    assert [r[1] for r in without.rows][:3] == ["Baseline", "+ TeRM, today's reading",
                                                "+ TSLC, today's reading"]  # fmt: skip


def test_today_row_left_out_when_it_is_the_chosen_file(study):
    table = table_two_explorers(study, {"term.reading": "frame_mean"}, n_resamples=50)
    labels = [r[1] for r in table.rows if r[0].startswith("unigoal")]
    assert labels == ["Baseline", "+ TeRM", "+ TSLC, today's reading"]


def test_selection_record_and_cli(study, tmp_path):
    record = tmp_path / "selection.json"
    record.write_text(json.dumps({"commit": "c" * 40, "chosen": CHOSEN}), encoding="utf-8")
    assert load_selection(record) == CHOSEN
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"chosen": {"term.reading": "no_such"}}), encoding="utf-8")
    with pytest.raises(ValueError, match="bad.json: chosen term.reading = 'no_such'"):
        load_selection(bad)
    out = tmp_path / "tables"
    argv = ["--study", str(study), "--selection", str(record), "--out", str(out)]
    assert cli_tables.main(argv + ["--resamples", "200"]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "specification.csv", "specification.json", "specification.md", "specification.tex",
        "study_params.json", "table2_explorers.json", "table2_explorers.md",
        "table2_explorers.tex",
    ]  # fmt: skip
    params = json.loads((out / "study_params.json").read_text())
    assert params["selection"] == CHOSEN and params["n_resamples"] == 200
    assert check_study_tables(study, out) == []
    (out / "table2_explorers.md").write_text("edited\n")
    assert check_study_tables(study, out) == [f"{out / 'table2_explorers.md'}: differs from the"
                                              " table regenerated from the lines"]  # fmt: skip
    assert cli_tables.main(["--selection", str(record), "--out", str(out)]) == 2


def test_specification_curve_one_marker_per_row(study):
    import matplotlib

    matplotlib.use("Agg")
    rows = specification_rows(study, CHOSEN, n_resamples=200)
    ax = specification_curve(rows)
    labels = [t.get_text() for t in ax.get_yticklabels()]
    assert len(labels) == len(rows) == 6
    # the smallest effects at the bottom, ties (-25) by name
    assert labels[:2] == ["unigoal/learned term.frame_mean", "unigoal/learned tslc.visited_cost"]
    assert labels[-1] == "unigoal/learned full"
    stars = [ln for ln in ax.lines if ln.get_marker() == "*" and ln.get_xdata().size == 1]
    assert len(stars) == 4  # the chosen rows
    with pytest.raises(ValueError, match="metric"):
        specification_curve(rows, metric="steps")


def test_a_kit_rule_switched_off_is_its_own_row_not_a_second_baseline(study):
    off = {**FILES["baseline"][0], "navigator.kit_hysteresis": False}
    _write(study / "learned" / "kit", "baseline.no_hysteresis", off, [0, 1, 1, 0])
    files = {f.name: f for f in load_study(study)}
    row = files["baseline.no_hysteresis"]
    assert (row.module, row.reading, row.rules_off) == (
        "kit rule",
        "hysteresis off",
        ("kit_hysteresis",),
    )
    assert files["baseline"].module == "baseline"
    rows = {r.file.name: r for r in specification_rows(study, None, n_resamples=10)}
    assert "baseline.no_hysteresis" in rows  # paired against kit's baseline [1, 1, 1, 0]
    # under unigoal the kit's switches do nothing, so the file stays a baseline
    _write(study / "learned" / "unigoal", "baseline.no_hysteresis", off, [1, 0, 0, 1])
    with pytest.raises(ValueError, match="learned/unigoal: needs exactly one baseline"):
        specification_rows(study, None, n_resamples=10)
