"""The tables ``t2nav calibrate`` prints from the document it writes.

One row per variant (approach score, final-guess start; :mod:`.variants`) and verify
threshold: SR and SPL per configuration, the stops' verified precision and recall and the
final guesses' share of successes (:mod:`.stops`, pooled over the configurations), the
precision / recall / F1 of the checks, and the commit of the variant's runs. Then the choice
(best mean SPL) beside the SR-optimal row, and the TSLC sweep.

Introduced in notebook 06.
"""

from __future__ import annotations

from t2nav.evaluation.calibration.sweeps import PAPER_TSLC, setting

__all__ = ["print_tables", "row_label"]


def _fmt(v) -> str:
    return "  -  " if v is None else f"{v:5.3f}"


def row_label(r: dict) -> str:
    """``approach / guess start / tau`` of a verify row. Introduced in notebook 06."""
    return f"{r['approach_score']:.3f} {r['final_guess_frac']:.3f} {r['verify_score']:.3f}"


def _verify_line(r: dict, cfgs: list[str]) -> str:
    a = r["all"]
    cells = "".join(f"{r[c]['sr']:9.3f}{r[c]['spl']:9.3f}" for c in cfgs)
    stops = f"{_fmt(a['verified_precision'])} {_fmt(a['verified_recall'])} {_fmt(a['guess_share'])}"
    checks = f"{_fmt(a['precision'])} {_fmt(a['recall'])} {_fmt(a['f1'])}"
    kinds = f"{a.get('verified', 0)}/{a.get('final_guess', 0)}/{a.get('none', 0)}"
    return f"{row_label(r)}{cells}  {stops}  {checks} {kinds:>10} {r['commit']}"


def print_tables(doc: dict) -> None:
    """Print the verify and TSLC tables of a calibration ``doc`` (the JSON written).

    Introduced in notebook 06.
    """
    cfgs = doc["configs"]
    print(f"verify_score on {doc['split']} ({doc['perception']}, {doc['episodes']} episodes)")
    head = "".join(f"{'SR ' + c[:4]:>9}{'SPL ' + c[:4]:>9}" for c in cfgs)
    print(f"appr  guess tau{head}  vP    vR    guess  chkP  chkR  chkF1  v/fg/none commit")
    for r in doc["verify"]:
        print(_verify_line(r, cfgs))
    print("vP = successes / verified stops; vR = successful verified stops / episodes that came")
    print("within 1.0 m of the goal; guess = share of successes from final guesses (pooled)")
    for name, key in (("chosen (best mean SPL)", "chosen"), ("SR-optimal", "sr_optimal")):
        r = doc[key]
        srs = ", ".join(f"{c} SR {r[c]['sr']:.3f} SPL {r[c]['spl']:.3f}" for c in cfgs)
        where = f"approach_score {r['approach_score']}, final_guess_frac {r['final_guess_frac']}"
        print(f"{name}: {where}, verify_score {r['verify_score']}: {srs}")
    print()
    print(f"TSLC against the {doc.get('tslc_truth', 'lenient')} truth")
    print("TSLC (theta_w, min_features, exclude_recent): P R F1 detections episodes_fired")
    best = doc["tslc_chosen"]
    for r in doc["tslc"]:
        mark = " <- chosen" if setting(r) == setting(best) else ""
        mark += " <- paper" if setting(r) == PAPER_TSLC else ""
        if r["min_features"] in (0, 1, 2) or mark:
            prf = f"{_fmt(r['precision'])} {_fmt(r['recall'])} {_fmt(r['f1'])}"
            print(f"{setting(r)!s:<16} {prf} {r['detections']:5d} {r['episodes_fired']:.2f}{mark}")
    lc = doc.get("tslc_chosen_lenient")
    if lc is not None:
        f1 = _fmt(lc["f1"])
        print(f"lenient truth (any revisit in the window) chooses {setting(lc)}: F1 {f1}")
