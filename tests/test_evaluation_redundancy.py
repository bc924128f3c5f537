"""Redundant exploration on hand-built paths, the agent map's known area, the schema-5 lines,
their provenance against schema-4 lines, and the ``redundancy`` table."""

from __future__ import annotations

import importlib.util
import json

import numpy as np
import pytest
from fakes import fake_line

from t2nav import cli
from t2nav.core.record import AgentLog, EpisodeRecord, RunTimings, StepRecord
from t2nav.evaluation.cli.provenance import current_runs, file_problems
from t2nav.evaluation.metrics.redundancy import (
    CoverageProbe,
    known_area_m2,
    redundancy_fields,
    redundant_steps,
)
from t2nav.evaluation.reporting.redundancy import (
    coverage_curves,
    mean_coverage,
    redundancy_table,
)
from t2nav.evaluation.reporting.stats import cluster_bootstrap_ci
from t2nav.evaluation.runs import files as RF
from t2nav.evaluation.runs import lines as R
from t2nav.evaluation.runs.provenance import compare_lines
from t2nav.mapping.occupancy import OccupancyMap


def _out_and_back() -> np.ndarray:
    """41 positions (y up): 20 steps of 0.25 m along +x, then 20 back to the start."""
    x = np.r_[0.25 * np.arange(21), 5.0 - 0.25 * np.arange(1, 21)]
    return np.c_[x, np.zeros_like(x), np.zeros_like(x)]


def _record(positions, modes=None) -> EpisodeRecord:
    n = len(positions) - 1
    steps = [
        StepRecord(t, (0.0, 0.0, 0.0), 1, "none", 0.0, None, None, {}, 0, {}, mode=m)
        for t, m in enumerate(modes or [])
    ]
    log = AgentLog(config={}, seed=0, goal_graph={}, steps=steps)
    return EpisodeRecord("e", [1] * n, positions, log, RunTimings(0.0, 0.0, 0.0, n, None))


def test_a_walk_out_and_back_revisits_its_first_cells_30_steps_later():
    # 0.5 m cells: step t <= 20 is in cell floor(t / 2), first entered at step 2 c; step 20 + k
    # on the way back is in cell 10 - ceil(k / 2), entered at 20 - 2 ceil(k / 2): the gap
    # k + 2 ceil(k / 2) reaches 30 at k = 15 (step 35: x = 1.25 m, cell 2, entered at step 4)
    red = redundant_steps(_out_and_back())
    assert np.flatnonzero(red).tolist() == [35, 36, 37, 38, 39, 40]
    assert np.flatnonzero(redundant_steps(_out_and_back(), min_gap=28)).tolist()[0] == 34
    xz = _out_and_back()[:, [0, 2]]
    assert np.array_equal(redundant_steps(xz), red)  # (T, 2) ground-plane positions alike


def test_height_is_ignored_and_a_straight_walk_never_revisits():
    p = _out_and_back()
    p[:, 1] = np.linspace(0.0, 3.0, len(p))  # y is up: not part of the ground plane
    assert np.flatnonzero(redundant_steps(p)).tolist() == [35, 36, 37, 38, 39, 40]
    line = np.c_[0.25 * np.arange(80), np.zeros(80), np.zeros(80)]
    assert not redundant_steps(line).any()
    assert redundancy_fields(_record(line, ["exploring"] * 79), None)["redundant_share_30"] == 0


def test_a_stay_in_one_cell_counts_from_its_30th_step():
    still = np.zeros((32, 3))
    assert np.flatnonzero(redundant_steps(still)).tolist() == [30, 31]
    with pytest.raises(ValueError, match="positions"):
        redundant_steps(np.zeros((4, 4)))


def test_fields_of_a_record_count_steps_not_the_final_position():
    # 40 actions act from positions 0..39: redundant steps 35..39; exploring before step 37
    modes = ["exploring"] * 37 + ["approaching"] * 3
    f = redundancy_fields(_record(_out_and_back(), modes), None)
    assert f["redundant_share_30"] == pytest.approx(5 / 40)
    assert f["revisit_steps_exploring"] == 2  # steps 35 and 36
    assert f["area_seen_m2_at"] is None and f["coverage_curve_m2"] is None
    assert redundancy_fields(_record(_out_and_back()), None)["revisit_steps_exploring"] is None


class _MapAgent:
    """Knows 4 more cells of a 5 cm map after every act (0.01 m² each step)."""

    def __init__(self):
        self.occ = OccupancyMap(cell_m=0.05, size_m=2.0)

    def act(self, step):
        self.occ.explored.reshape(-1)[: 4 * (step + 1)] = True


def _probe_run(steps: int):
    agent = _MapAgent()
    probe = CoverageProbe(agent)
    for t in range(steps):
        agent.act(t)
        probe(t, None, 1)
    return probe.finish(steps)


def test_known_area_after_steps_and_an_early_end():
    occ = OccupancyMap(cell_m=0.05, size_m=2.0)
    occ.explored[:2, :5] = True
    assert known_area_m2(occ) == pytest.approx(10 * 0.0025)
    # 95 steps: areas after 10, ..., 90 steps, then the final 0.95 m², kept at 100, 250, 500
    line = np.c_[0.25 * np.arange(96), np.zeros(96), np.zeros(96)]  # 23.75 m walked
    f = redundancy_fields(_record(line, ["exploring"] * 95), _probe_run(95))
    assert f["area_seen_m2_at"] == pytest.approx({"100": 0.95, "250": 0.95, "500": 0.95})
    assert f["coverage_curve_m2"] == pytest.approx([0.1 * k for k in range(1, 10)] + [0.95])
    assert f["new_area_per_m"] == pytest.approx(0.95 / 23.75)
    # 120 steps: 1.0 m² after 100 steps, the final 1.2 m² after 250 and 500
    line = np.c_[0.25 * np.arange(121), np.zeros(121), np.zeros(121)]
    f = redundancy_fields(_record(line, ["exploring"] * 120), _probe_run(120))
    assert f["area_seen_m2_at"] == pytest.approx({"100": 1.0, "250": 1.2, "500": 1.2})
    assert len(f["coverage_curve_m2"]) == 12 and f["coverage_curve_m2"][-1] == pytest.approx(1.2)


def test_new_area_per_metre_is_none_for_a_path_of_zero():
    f = redundancy_fields(_record(np.zeros((21, 3)), ["exploring"] * 20), _probe_run(20))
    assert f["new_area_per_m"] is None and f["area_seen_m2_at"]["100"] == pytest.approx(0.2)


def test_the_probe_needs_a_map_and_one_call_per_action():
    assert CoverageProbe(object()).finish(0) is None  # an agent without a map: no coverage
    probe = CoverageProbe(_MapAgent())
    probe(0, None, 1)
    with pytest.raises(ValueError, match="called 1 times for 5 actions"):
        probe.finish(5)
    with pytest.raises(ValueError, match="step 3"):
        probe(3, None, 1)


def test_a_ci_line_carries_the_fields_and_the_probe_changes_no_action(tmp_path):
    if importlib.util.find_spec("miniworld") is None:
        pytest.skip("MiniWorld is not installed (pip install miniworld, or ./setup.sh)")
    from t2nav.evaluation.runs.episode import play
    from t2nav.evaluation.runs.job import build_job
    from t2nav.worlds.episodes import load_split

    out = tmp_path / "full.jsonl"
    argv = ["evaluate", "--split", "ci", "--config", "full", "--perception", "oracle"]
    argv += ["--limit", "1", "--max-steps", "40", "--out", str(out), "--no-progress"]
    assert cli.main(argv) == 0
    (ln,) = RF.read_results(out)
    assert ln["schema"] == R.SCHEMA_VERSION == 5 and list(ln) == list(R.FIELDS)
    assert 0.0 <= ln["redundant_share_30"] <= 1.0 and ln["revisit_steps_exploring"] >= 0
    curve = ln["coverage_curve_m2"]
    assert len(curve) == -(-ln["steps"] // 10) and curve == sorted(curve) and curve[0] > 0
    if ln["steps"] < 100:
        assert ln["area_seen_m2_at"]["100"] == pytest.approx(curve[-1], abs=0.01)
    assert (ln["new_area_per_m"] is None) == (ln["path_length_m"] == 0)
    job = build_job("full", "embedded", "ci", 0, {"max_steps": 30}, perception="oracle")
    ep = load_split(None, "ci").episodes[1]
    _, plain, _ = play(job, job.make_world(), ep)
    cov: list = []
    _, probed, _ = play(job, job.make_world(), ep, coverage=cov)
    assert probed.actions == plain.actions and np.array_equal(probed.positions, plain.positions)
    assert cov[0].steps == len(plain.actions) and cov[0].final > 0


def _line5(**kw):
    red = dict(
        redundant_share_30=0.25,
        revisit_steps_exploring=3,
        area_seen_m2_at={"100": 10.0, "250": 20.0, "500": 30.0},
        new_area_per_m=1.5,
        coverage_curve_m2=[1.0, 2.0],
    )
    return fake_line(**{**red, **kw})


def _as_schema4(line):
    return {k: v for k, v in line.items() if k not in R.ADDED_IN_SCHEMA[5]} | {"schema": 4}


def test_a_schema_4_shipped_line_passes_against_a_schema_5_rerun():
    new = _line5()
    assert compare_lines([_as_schema4(new)], [new], "w") == []
    moved = compare_lines([_as_schema4(new) | {"steps": 21}], [new], "w")
    assert moved == ["w house/0: field 'steps' is 21 shipped, 20 rerun"]


def test_a_changed_redundancy_value_in_a_schema_5_line_fails():
    new = _line5()
    got = compare_lines([new | {"redundant_share_30": 0.5}], [new], "w")
    assert got == ["w house/0: field 'redundant_share_30' is 0.5 shipped, 0.25 rerun"]
    short = {k: v for k, v in new.items() if k != "coverage_curve_m2"}
    assert "field 'coverage_curve_m2' is None shipped" in compare_lines([short], [new], "w")[0]


def test_schema_4_files_are_read_and_checked_by_their_own_fields(tmp_path):
    run = tmp_path / "embedded_v3" / "oracle"
    run.mkdir(parents=True)
    old = _as_schema4(_line5())
    (run / "baseline.jsonl").write_text(R.dumps_line(old) + "\n")
    assert RF.read_results(run / "baseline.jsonl") == [old]
    assert file_problems(run / "baseline.jsonl") == ({4}, [])
    assert current_runs(tmp_path) == ([tmp_path / "embedded_v3"], [])
    (run / "term.jsonl").write_text(R.dumps_line(old | {"new_area_per_m": 1.0}) + "\n")
    assert file_problems(run / "term.jsonl")[1] == [
        f"{run / 'term.jsonl'}: line 1: field 'new_area_per_m' is not of schema 4"
    ]
    short = {k: v for k, v in _line5().items() if k != "area_seen_m2_at"}
    (run / "tslc.jsonl").write_text(R.dumps_line(short) + "\n")
    assert file_problems(run / "tslc.jsonl")[1] == [
        f"{run / 'tslc.jsonl'}: line 1: field 'area_seen_m2_at' is missing"
    ]


def test_a_run_does_not_resume_a_file_of_schema_4(tmp_path):
    from fakes import fake_episodes, fake_job

    from t2nav.evaluation.runs.runner import evaluate

    out = tmp_path / "full.jsonl"
    lines = evaluate(fake_job(), fake_episodes(2), out, progress=False)
    assert all(ln["revisit_steps_exploring"] is None for ln in lines)  # no modes logged
    out.write_text(R.dumps_line(_as_schema4(lines[0])) + "\n")
    with pytest.raises(ValueError, match=r"holds lines of result schema \[4\], not 5"):
        evaluate(fake_job(), fake_episodes(2), out, progress=False)


def _runs():
    def lines(cfg, shares, areas, per_m):
        return [
            _line5(
                episode_id=str(i), scene_id=f"h{i % 2}", config=cfg, perception="oracle",
                redundant_share_30=s, area_seen_m2_at={"100": a, "250": a, "500": a},
                new_area_per_m=m,
            )
            for i, (s, a, m) in enumerate(zip(shares, areas, per_m))
        ]  # fmt: skip

    base = lines("baseline", [0.1, 0.2, 0.3, 0.4], [10, 10, 20, 20], [1.0, None, 2.0, 3.0])
    tslc = lines("tslc", [0.1, 0.1, 0.1, 0.1], [12, 12, 22, 22], [1.0, 1.0, 1.0, 1.0])
    term = [_as_schema4(ln) | {"config": "term"} for ln in base]
    return {"oracle": {"baseline": base, "term": term, "tslc": tslc}}


def test_the_redundancy_table_means_deltas_and_stale_runs():
    t = redundancy_table(_runs(), n_resamples=200, seed=0)
    rows = {r[1]: dict(zip(t.columns, r)) for r in t.rows}
    b, s = rows["baseline"], rows["tslc"]
    lo, hi = cluster_bootstrap_ci([10.0, 20.0, 30.0, 40.0], ["h0", "h1"] * 2, 0.95, 200, 0)
    assert b["Redundant steps %"] == f"25.0 [{lo:.1f}, {hi:.1f}]"
    assert b["Revisit steps (exploring)"] == "3.0 [3.0, 3.0]"
    assert b["New area m²/m"].startswith("2.00 [")  # over the three episodes with a path
    assert b["Δ Redundant steps %"] == "–" and s["Area@250 m²"] == "17.0 [17.0, 17.0]"
    d_lo, d_hi = cluster_bootstrap_ci([0.0, -10.0, -20.0, -30.0], ["h0", "h1"] * 2, 0.95, 200, 0)
    assert s["Δ Redundant steps %"] == f"-15.0 [{d_lo:+.1f}, {d_hi:+.1f}]"
    assert s["Δ Area@100 m²"] == "+2.0 [+2.0, +2.0]" and s["Δ Area@500 m²"] == "+2.0 [+2.0, +2.0]"
    assert s["Δ New area m²/m"].startswith("-1.00 [")  # paired on the 3 episodes both define
    assert all(rows["term"][c] == "–" for c in t.columns[4:])
    assert any("oracle/term predate the redundancy fields" in n for n in t.notes)
    assert t.provenance.intervals[0].kind == "houses"


def test_tables_write_redundancy_only_for_lines_that_carry_it(tmp_path):
    runs = _runs()["oracle"]
    for name, folder in (("new", ("baseline", "tslc")), ("old", ("term",))):
        for cfg in folder:
            with RF.ResultWriter(tmp_path / name / f"{cfg}.jsonl") as w:
                for ln in runs[cfg]:
                    w.write(ln)
    assert cli.main(["tables", "--results", str(tmp_path / "new"), "--resamples", "50"]) == 0
    doc = json.loads((tmp_path / "new" / "tables" / "redundancy.json").read_text())
    assert doc["provenance"]["text"].startswith("Source: val, 2 runs")
    assert cli.main(["tables", "--results", str(tmp_path / "old"), "--resamples", "50"]) == 0
    assert not (tmp_path / "old" / "tables" / "redundancy.md").exists()


def test_mean_coverage_keeps_an_ended_episodes_final_area():
    lines = [
        _line5(episode_id="0", scene_id="a", coverage_curve_m2=[1.0, 2.0, 3.0]),
        _line5(episode_id="1", scene_id="b", coverage_curve_m2=[2.0, 4.0]),
    ]
    steps, mean, lo, hi = mean_coverage(lines, n_resamples=100)
    assert steps.tolist() == [10, 20, 30] and mean.tolist() == [1.5, 3.0, 3.5]
    assert np.all(lo <= mean) and np.all(mean <= hi)
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    ax = coverage_curves({"a": lines, "b": lines[:1]}, n_resamples=50)
    assert [ln.get_label() for ln in ax.lines] == ["a", "b"]
    assert ax.lines[1].get_ydata().tolist() == [1.0, 2.0, 3.0]
    with pytest.raises(ValueError, match="'coverage_curve_m2' is None"):
        mean_coverage([_line5(coverage_curve_m2=None)])
