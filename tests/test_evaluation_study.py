"""The readings study's protocol, subset and selection rule (issue 27)."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from t2nav.evaluation.study import protocol as P
from t2nav.evaluation.study.select import choose, summarise
from t2nav.evaluation.study.subset import spanning


def _ep(scene, i, cat="chair", lookalike=False):
    return SimpleNamespace(
        scene_id=scene, episode_id=str(i), object_category=cat, info={"lookalike": lookalike}
    )


def test_spanning_takes_both_flags_in_every_house():
    eps = [_ep("a", i, lookalike=i < 4) for i in range(10)] + [_ep("b", i) for i in range(2)]
    out = spanning(eps, 3)
    a = [e for e in out if e.scene_id == "a"]
    assert len(a) == 3 and len([e for e in out if e.scene_id == "b"]) == 2
    # order (flag, category, id): non-look-alike 4..9 first, then look-alike 0..3
    assert [e.episode_id for e in a] == ["3", "4", "8"]  # positions 9, 0, 4 of 10, by id
    assert {e.info["lookalike"] for e in a} == {False, True}


def test_spanning_rejects_zero():
    with pytest.raises(ValueError, match="per_house"):
        spanning([_ep("a", 0)], 0)


def test_choose_ties_within_one_episode_go_to_spl():
    rows = [
        {"sr": 0.50, "spl": 0.20, "n": 100},
        {"sr": 0.51, "spl": 0.10, "n": 100},  # best SR, one episode ahead: ties
        {"sr": 0.495, "spl": 0.30, "n": 100},  # within 1/100 of 0.51? 0.015 behind: no
    ]
    assert choose(rows) == 0
    rows[0]["spl"] = 0.05
    assert choose(rows) == 1
    rows.append({"sr": 0.53, "spl": 0.0, "n": 100})  # two episodes ahead of all
    assert choose(rows) == 3


def test_choose_exact_tie_goes_to_first_and_counts_must_match():
    assert choose([{"sr": 0.5, "spl": 0.2, "n": 10}, {"sr": 0.5, "spl": 0.2, "n": 10}]) == 0
    with pytest.raises(ValueError, match="different episode counts"):
        choose([{"sr": 0.5, "spl": 0.2, "n": 10}, {"sr": 0.5, "spl": 0.2, "n": 11}])


def test_summarise_counts():
    lines = [
        {"scene_id": "a", "success_1m": True, "spl_1m": 0.5, "steps": 10, "stop_kind": "verified"},
        {
            "scene_id": "b",
            "success_1m": False,
            "spl_1m": 0.0,
            "steps": 30,
            "stop_kind": "none",
            "failure": "stopped_at_lookalike",
        },
    ]
    s = summarise(lines)
    assert (s["n"], s["houses"], s["sr"], s["spl"], s["twin_stops"], s["steps"]) == (
        2,
        2,
        0.5,
        0.25,
        1,
        40,
    )


def test_wave_two_inherits_the_parent_winner_and_the_explorer():
    parent = {"term.lam": 9.0, "term.sigma_p_m": 2.0, "term.view_move_m": 0.5, "term.reading": "x"}
    runs = P.candidates("term.twin_aware", parent)
    assert len(runs) == 3
    for _, over in runs:
        assert over["navigator.explorer"] == "unigoal"
        assert (over["term.lam"], over["term.sigma_p_m"], over["term.view_move_m"]) == (
            9.0,
            2.0,
            0.5,
        )
        assert over["term.reading"] == "twin_aware"
    with pytest.raises(ValueError, match="inherits"):
        P.candidates("term.twin_aware")
    with pytest.raises(ValueError, match="study group"):
        P.candidates("nope")


def test_every_candidate_builds_a_valid_configuration():
    from t2nav.evaluation.runs.job import build_job

    parent = P.candidates("term.view_evidence")[0][1]
    for group, spec in P.STAGE1.items():
        inherited = parent if spec["inherits"] else None
        for _, over in P.candidates(group, inherited):
            job = build_job(spec["config"], "embedded", "ci", 0, {}, over, perception="oracle")
            assert job.agent_config.navigator.explorer == "unigoal"
    assert P.VERIFY_GRID[0] == 0.3 and P.VERIFY_GRID[-1] == 0.8 and len(P.VERIFY_GRID) == 21


def _replay_line(checks, path, d0=4.0, reached=None):
    return {"replay": {"checks": checks, "path": path, "d0": d0, "reached_t": reached}}


def test_threshold_rows_replay_sr_and_spl_by_hand():
    from t2nav.evaluation.study.thresholds import choose_threshold, threshold_rows

    path = [0.5 * t for t in range(21)]  # 0.5 m per step
    a = _replay_line([(4, 0.6, False, 3.0), (10, 0.45, False, 0.5)], path)  # goal at t=10
    b = _replay_line([(6, 0.5, False, 0.4), (20, 0.2, True, 5.0)], path)  # goal at t=6
    rows = threshold_rows([a, b], (0.4, 0.5, 0.55, 0.7))
    by = {r["verify_score"]: r for r in rows}
    # 0.4: a stops at t=4 (wrong), b at t=6 (right, path 3.0 m < d0 4.0 -> SPL 1)
    assert (by[0.4]["sr"], by[0.4]["spl"]) == (0.5, 0.5)
    # 0.5: a still stops at 4 (0.6 >= 0.5); b at 6 (0.5 >= 0.5)
    assert by[0.5]["sr"] == 0.5
    # 0.7: a passes nothing and ends without a stop; b takes its final guess at t=20 (wrong)
    assert by[0.7]["sr"] == 0.0 and by[0.7]["stop_kinds"] == {"final_guess": 1, "none": 1}
    # 0.55: a stops at 4 (wrong), b rejects 0.5 and fails its final guess
    assert by[0.55]["sr"] == 0.0
    assert (
        choose_threshold(rows)["verify_score"] == 0.4
    )  # SR tie at 0.5 of 0.4/0.5: SPL, then lower
    b2 = _replay_line([(6, 0.5, False, 0.4)], [0.5 * t for t in range(21)], d0=1.0)
    assert threshold_rows([b2], (0.5,))[0]["spl"] == 1.0 / 3.0  # 1.0 / max(1.0, 3.0)


def test_headline_overrides_need_both_modules():
    from t2nav.evaluation.study.stage2 import headline_overrides

    rec = {"chosen": {"term": {"overrides": {"navigator.explorer": "unigoal", "term.lam": 1.0}}}}
    with pytest.raises(ValueError, match="chosen"):
        headline_overrides(rec)
    rec["chosen"]["tslc"] = {
        "overrides": {"navigator.explorer": "unigoal", "tslc.mode": "segments"}
    }
    h = headline_overrides(rec)
    assert h["baseline"] == {"navigator.explorer": "unigoal"}
    assert h["full"] == {"navigator.explorer": "unigoal", "term.lam": 1.0, "tslc.mode": "segments"}


def test_a_stage1_record_reads_as_a_selection(tmp_path):
    import json

    from t2nav.evaluation.runs.study import load_selection

    rec = {
        "chosen": {
            "term": {"group": "term.view_evidence", "overrides": {"term.reading": "view_evidence"}},
            "tslc": {"overrides": {"tslc.mode": "segments", "navigator.loop_response": "redirect"}},
        }
    }
    p = tmp_path / "s1.json"
    p.write_text(json.dumps(rec))
    assert load_selection(p) == {
        "term.reading": "view_evidence",
        "tslc.mode": "segments",
        "navigator.loop_response": "redirect",
    }


def _stage1_record(frame_mean_winner="default"):
    groups = {}
    parent = P.candidates("term.view_evidence")[0][1]
    for g, spec in P.STAGE1.items():
        cands = [
            {"name": n, "overrides": o}
            for n, o in P.candidates(g, parent if spec["inherits"] else None)
        ]
        win = [c["name"] for c in cands].index(frame_mean_winner) if g == "term.frame_mean" else 0
        groups[g] = {"module": spec["module"], "candidates": cands, "winner": win}
    chosen = {
        "term": groups["term.twin_aware"]["candidates"][0],
        "tslc": groups["tslc.redirect"]["candidates"][0],
    }
    return {"groups": groups, "chosen": chosen}


def test_val_plan_holds_the_pre_registered_set():
    from t2nav.evaluation.study.val import ordered, val_plan

    s2 = {
        "chosen": {
            f"{p}/{c}": 0.5
            for p in ("learned", "oracle")
            for c in ("baseline", "term", "tslc", "full")
        }
    }
    plan = val_plan(_stage1_record(), s2)
    spec = [r for r in plan if r["root"] == "spec"]
    names = {e: sorted(r["name"] for r in spec if r["explorer"] == e) for e in ("unigoal", "kit")}
    # frame_mean's winner is today's default point: no separate today row for TeRM
    assert "term.frame_mean_today" not in names["unigoal"]
    assert "tslc.cumulative_blacklist" in names["unigoal"]
    assert len(names["unigoal"]) == 1 + len(P.STAGE1) + 1
    assert len(names["kit"]) == len(names["unigoal"]) + 3
    assert all(r["overrides"]["navigator.explorer"] == r["explorer"] for r in plan)
    head = [r for r in plan if r["root"] == "headline"]
    assert len(head) == 16 and {r["overrides"]["navigator.verify_score"] for r in head} == {0.5}
    full = next(r for r in head if r["name"] == "full")["overrides"]
    assert full["term.reading"] == "twin_aware" and full["navigator.loop_response"] == "redirect"
    assert [r["root"] for r in ordered(plan)][:4] == ["headline"] * 4
    loose = val_plan(_stage1_record("loose"), s2)
    assert "term.frame_mean_today" in {r["name"] for r in loose}
    del s2["chosen"]["oracle/full"]
    with pytest.raises(ValueError, match="oracle/full"):
        val_plan(_stage1_record(), s2)


def test_val_refuses_records_that_do_not_precede_head(tmp_path):
    import hashlib
    import json

    from t2nav.evaluation.study.val import check_records

    s1 = tmp_path / "s1.json"
    s1.write_text(json.dumps({"split": "train", "commits": ["0" * 40], "tree_clean": True}))
    sha = hashlib.sha256(s1.read_text().encode()).hexdigest()
    s2 = tmp_path / "s2.json"
    s2.write_text(json.dumps({"split": "train", "commits": [], "stage1_sha256": sha}))
    with pytest.raises(ValueError, match="does not precede HEAD"):
        check_records(s1, s2)
    s1.write_text(json.dumps({"split": "train", "commits": [], "tree_clean": True}))
    with pytest.raises(ValueError, match="stage1_sha256"):
        check_records(s1, s2)


def test_val_accepts_records_whose_runs_precede_head(tmp_path):
    import hashlib
    import json
    import subprocess

    from t2nav.evaluation.runs.gitinfo import repo_root
    from t2nav.evaluation.study.val import check_records

    root = repo_root()
    if root is None:
        pytest.skip("not a git checkout")
    done = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD~1"], capture_output=True)
    if done.returncode != 0:
        pytest.skip("a shallow clone without HEAD~1")
    parent = done.stdout.decode().strip()
    s1 = tmp_path / "s1.json"
    s1.write_text(json.dumps({"split": "train", "commits": [parent], "tree_clean": True}))
    sha = hashlib.sha256(s1.read_text().encode()).hexdigest()
    s2 = tmp_path / "s2.json"
    s2.write_text(json.dumps({"split": "train", "commits": [parent], "stage1_sha256": sha}))
    a, b = check_records(s1, s2)
    assert a["commits"] == [parent] and b["stage1_sha256"] == sha


def test_stage1_chooses_by_the_rule_and_wave_two_takes_the_winner(tmp_path, monkeypatch):
    """``t2nav study stage1`` on ci with the runner replaced: SR set per candidate by hand."""
    import json

    from fakes import fake_line

    from t2nav.evaluation.cli import study as cli

    # successes out of the 2 ci episodes (1 per house): view_evidence's "strict" wins, and the
    # second wave must run at its point; among TSLC, redirect wins.
    wins = {
        ("term", "frame_mean", 1.3862943611198906): 1,
        ("term", "view_evidence", 2.772588722239781): 2,
        ("term", "twin_aware", 2.772588722239781): 2,
        ("tslc", "redirect", None): 2,
    }
    seen = []

    def fake_evaluate(job, eps, path, **kw):
        a = job.agent_config
        key = (job.config, a.term.reading, a.term.lam) if a.use_term else (job.config, "", None)
        if job.config == "tslc":
            key = ("tslc", a.navigator.loop_response, None)
        seen.append((job.config, a.term.reading, a.term.lam, a.navigator.explorer))
        n = wins.get(key, 0)
        return [
            fake_line(episode_id=str(e.episode_id), scene_id=e.scene_id, success_1m=i < n,
                      spl_1m=0.5 if i < n else 0.0, git_commit="c" * 40, tree_clean=True)
            for i, e in enumerate(eps)
        ]  # fmt: skip

    monkeypatch.setattr(cli, "evaluate", fake_evaluate)
    out = tmp_path / "s1.json"
    args = ["stage1", "--split", "ci", "--per-house", "1", "--runs", str(tmp_path / "r")]
    assert cli.main([*args, "--out", str(out), "--no-progress"]) == 0
    rec = json.loads(out.read_text())
    assert rec["episodes"] == 2 and rec["commits"] == ["c" * 40]
    assert (
        all(explorer == "unigoal" for *_, explorer in seen) and len(seen) == 18
    )  # the reference and 17 candidates
    ve = rec["groups"]["term.view_evidence"]
    assert ve["candidates"][ve["winner"]]["name"] == "strict"
    wave2 = [s for s in seen if s[1] in ("multiview_gate", "twin_aware")]
    assert {lam for _, _, lam, _ in wave2} == {2.772588722239781}  # strict's lambda, inherited
    assert rec["chosen"]["term"]["group"] in ("term.view_evidence", "term.twin_aware")
    assert rec["chosen"]["term"]["sr"] == 1.0 and rec["chosen"]["term"]["spl"] == 0.5
    assert rec["chosen"]["term"]["group"] == "term.view_evidence"  # listed first among ties
    assert rec["chosen"]["tslc"]["group"] == "tslc.redirect"


def test_val_writes_the_plan_layout_and_refuses_smoke_flags_on_val(tmp_path, monkeypatch):
    import hashlib
    import json
    from pathlib import Path

    from fakes import fake_line

    from t2nav.evaluation.cli import study as cli

    s1 = _stage1_record()
    s1.update(split="ci", per_house=1, commits=[], tree_clean=True)
    p1 = tmp_path / "s1.json"
    p1.write_text(json.dumps(s1))
    chosen = {f"{p}/{c}": 0.45 for p in ("learned", "oracle") for c in P.STAGE2["configs"]}
    p2 = tmp_path / "s2.json"
    sha = hashlib.sha256(p1.read_text().encode()).hexdigest()
    p2.write_text(
        json.dumps({"split": "ci", "commits": [], "stage1_sha256": sha, "chosen": chosen})
    )
    ran = []

    def fake_evaluate(job, eps, path, **kw):
        ran.append((Path(path), job.agent_config))
        return [fake_line(episode_id=str(e.episode_id), scene_id=e.scene_id) for e in eps]

    monkeypatch.setattr(cli, "evaluate", fake_evaluate)
    base = ["val", "--stage1", str(p1), "--stage2", str(p2), "--out", str(tmp_path / "v")]
    assert cli.main([*base, "--split", "ci", "--limit", "1", "--no-progress"]) == 0
    rel = {str(p.relative_to(tmp_path / "v")): a for p, a in ran}
    assert len(rel) == 39  # frame_mean's winner is today's point: 11 + 12 spec, 16 headline
    kit = rel["spec/learned/kit/baseline.no_hysteresis.jsonl"].navigator
    assert (kit.explorer, kit.kit_hysteresis, kit.kit_skip_reached) == ("kit", False, True)
    head = rel["headline/oracle/kit/full.jsonl"]
    assert head.navigator.verify_score == 0.45 and head.navigator.explorer == "kit"
    assert head.term.reading == "twin_aware" and head.navigator.loop_response == "redirect"
    assert rel["spec/learned/unigoal/term.frame_mean.jsonl"].navigator.verify_score is None
    with pytest.raises(SystemExit, match="smoke runs"):
        cli.main([*base, "--limit", "1"])
