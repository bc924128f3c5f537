"""t2nav.course: check(), the slider helper, the exercise shape, the HTML build, the style."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import importlib.util  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import t2nav  # noqa: E402
from t2nav._setup import FIGURE_STYLE, MIN_FONT_PT, smallest_text_pt  # noqa: E402
from t2nav.core.paths import REPO_ROOT  # noqa: E402
from t2nav.course import Slider, check, frontend_has_widgets, slider  # noqa: E402
from t2nav.course import notebooks as cn  # noqa: E402

#: The exercise-shape tests read notebooks with nbformat (the notebooks extra); the core suite
#: under Python 3.9 runs without it.
needs_nbformat = pytest.mark.skipif(
    importlib.util.find_spec("nbformat") is None,
    reason="nbformat is not installed: pip install 't2nav[notebooks]'",
)

NOTEBOOKS = sorted((REPO_ROOT / "notebooks").glob("*.ipynb"))


# ---------------------------------------------------------------- check()


def test_check_numbers_within_tolerance(capsys):
    assert check(np.sqrt(2.0), 1.41421356, rtol=1e-6)
    assert "Correct" in capsys.readouterr().out
    assert not check(1.5, np.sqrt(2.0), hint="the diagonal of the unit square")
    out = capsys.readouterr().out
    assert out.startswith("Not yet: the diagonal of the unit square")
    assert "too large" in out and "1.414" not in out  # the answer is never printed
    assert not check(1.0, np.sqrt(2.0))
    assert "too small" in capsys.readouterr().out
    assert check(1.0 + 1e-10, 1.0) and check(np.float32(0.5), 0.5)
    assert not check("1.0", 1.0)
    assert check(float("nan"), float("nan"))


def test_check_arrays_shape_then_entries(capsys):
    h1 = np.array([[1.0, np.sqrt(3.0)]])
    assert check([[1.0, 1.7320508]], h1)
    assert not check([1.0, 1.7320508], h1)
    assert "shape (2,)" in capsys.readouterr().out
    assert not check([[1.0, 2.0], [0.5, 0.6]], [[1.0, 2.0], [0.5, 0.7]])
    assert "1 of 4 entries differ (the first at index (1, 1))" in capsys.readouterr().out
    rows = np.array([[2.0, 3.0], [0.0, 1.0]])
    assert not check(rows, rows[::-1])
    assert check(rows, rows[::-1], ordered=False)
    assert check(np.array([True, False]), [True, False])


def test_check_sets_dicts_strings_and_predicates(capsys):
    assert check({"box", "vase"}, {"vase", "box"})
    assert check(["box", "vase"], {"vase", "box"})
    assert not check({"box"}, {"vase", "box"})
    assert "1 item(s) missing and 0 item(s)" in capsys.readouterr().out
    assert check({"a": 1.0, "b": [1, 2]}, {"a": 1.0 + 1e-12, "b": [1, 2]})
    assert not check({"a": 1.0, "b": [1, 3]}, {"a": 1.0, "b": [1, 2]})
    assert "['b']" in capsys.readouterr().out
    assert not check({"a": 1.0}, {"a": 1.0, "b": 2})
    assert "missing ['b']" in capsys.readouterr().out
    assert check("chair", "chair") and not check("Chair", "chair")
    assert check(7, lambda n: n > 5) and not check(3, lambda n: n > 5)
    assert check(None, None) and check(True, True) and not check(1, True)
    assert check([1, "a"], [1, "a"]) and not check([1], [1, "a"])


def test_check_looks_a_name_up_in_the_caller():
    answer_radius = 0.25  # noqa: F841 - read by check() from this frame
    assert check("answer_radius", 0.25)
    assert not check("not_defined_anywhere", 0.25)


def test_check_strict_raises_and_env_makes_it_strict(monkeypatch, capsys):
    with pytest.raises(AssertionError, match="Not yet: try the hint"):
        check(1.0, 2.0, hint="try the hint", strict=True)
    assert check(2.0, 2.0, strict=True)
    monkeypatch.setenv("T2NAV_CHECK_STRICT", "1")
    with pytest.raises(AssertionError):
        check(1.0, 2.0)
    assert not check(1.0, 2.0, strict=False)
    with pytest.raises(AssertionError, match="is not defined yet"):
        check("missing_name", 2.0)


def test_check_survives_odd_values(capsys):
    class Weird:
        def __eq__(self, other):
            raise RuntimeError("no")

    assert not check(Weird(), object())
    assert "could not compare Weird" in capsys.readouterr().out


# ---------------------------------------------------------------- widgets


def _draw(eps_m):
    fig, ax = plt.subplots()
    ax.plot([0, eps_m], [0, 1])
    ax.set_title(f"eps = {eps_m:.2f} m")
    return ax


def test_frontend_has_widgets_follows_env(monkeypatch):
    monkeypatch.delenv("JPY_SESSION_NAME", raising=False)
    monkeypatch.delenv("T2NAV_WIDGETS", raising=False)
    assert not frontend_has_widgets()  # no Jupyter server session: nbmake, scripts
    monkeypatch.setenv("JPY_SESSION_NAME", "notebooks/02.ipynb")
    assert not frontend_has_widgets()  # ... and no IPython kernel in this process
    monkeypatch.setenv("T2NAV_WIDGETS", "1")
    assert frontend_has_widgets()
    monkeypatch.setenv("T2NAV_WIDGETS", "0")
    assert not frontend_has_widgets()


def test_slider_static_draws_once_at_the_default(capsys):
    s = Slider(_draw, "eps_m", np.linspace(0.0, 3.0, 31), default=1.0, fmt="{:.1f}")
    s.show(interactive=False)
    assert s.drawn == [1.0]
    caption = "eps_m = 1.0 (in JupyterLab a slider moves it from 0.0 to 3.0)"
    assert caption in capsys.readouterr().out
    assert plt.get_fignums() == []  # the figure was closed after display
    slider(_draw, "eps_m", [0.5, 1.0, 2.0], interactive=False)  # default: the middle stop
    assert "eps_m = 1" in capsys.readouterr().out


def test_slider_widget_redraws_when_moved():
    pytest.importorskip("ipywidgets")
    s = Slider(_draw, "eps_m", [0.5, 1.0, 2.0], default=0.5)
    box = s.build_widget()
    control, out = box.children
    assert control.value == 0.5 and [label for label, _ in control.options] == ["0.5", "1", "2"]
    control.value = 2.0
    assert s.drawn == [0.5, 2.0]
    assert plt.get_fignums() == []


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"fn": 3}, "fn must be callable"),
        ({"name": "eps m"}, "name must be"),
        ({"values": []}, "values must hold"),
        ({"default": 0.7}, "default must be one of values"),
    ],
)
def test_slider_rejects_bad_input(kwargs, match):
    args = {"fn": _draw, "name": "eps_m", "values": [0.5, 1.0], **kwargs}
    with pytest.raises(ValueError, match=match):
        Slider(**args)


# ---------------------------------------------------------------- exercise shape


def _nb(*cells):
    import nbformat

    nb = nbformat.v4.new_notebook()
    nb.cells = list(cells)
    return nb


@needs_nbformat
def test_exercise_shape_rules():
    import nbformat.v4 as v4

    good = _nb(
        v4.new_markdown_cell("## Exercises\n\n1. Compute the radius."),
        *cn.exercise_cells("r = 0.5\ncheck(r, 0.5, strict=True)"),
    )
    assert cn.exercise_problems(good) == []
    shown = _nb(v4.new_code_cell("# Exercise 1: checked answer\nassert 1 + 1 == 2"))
    assert cn.exercise_problems(shown) == [
        "cell 0: looks like a worked answer but is not tagged 'solution'"
    ]
    bare = _nb(v4.new_markdown_cell("## Exercises"), cn.solution_cell("x = 1"))
    problems = cn.exercise_problems(bare)
    assert "cell 1: solution checks nothing (no assert / strict=True)" in problems
    assert "cell 1: solution does not follow an empty student cell" in problems
    assert cn.exercise_problems(_nb(v4.new_markdown_cell("### Exercise"))) == [
        "the notebook has an Exercises section but no cell tagged 'solution'"
    ]
    with pytest.raises(ValueError, match="student must hold only comments"):
        cn.exercise_cells("assert True", student="x = 1")


@needs_nbformat
def test_prepare_exercises_hides_and_inserts(tmp_path):
    import nbformat
    import nbformat.v4 as v4

    sol = v4.new_code_cell("assert 2 > 1", metadata={"tags": ["solution"]})
    sol2 = v4.new_code_cell("assert 3 > 1", metadata={"tags": ["solution"]})
    nb = _nb(v4.new_markdown_cell("## Exercises"), sol, sol2)
    path = tmp_path / "nb.ipynb"
    nbformat.write(nb, path)
    assert len(cn.convert(path, write=False)) == 3
    assert cn.convert(path) == [
        "cell 1: solution source hidden",
        "cell 1: empty student cell inserted",
        "cell 3: solution source hidden",
    ]
    fixed = nbformat.read(path, as_version=4)
    assert [cn.is_blank(c) for c in fixed.cells] == [False, True, False, False]
    assert fixed.cells[2].metadata["jupyter"] == {"source_hidden": True}
    assert cn.exercise_problems(fixed) == [] and cn.convert(path) == []
    with pytest.raises(ValueError, match="path must be an existing .ipynb"):
        cn.convert(tmp_path / "missing.ipynb")


@needs_nbformat
@pytest.mark.parametrize("nb_path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_exercises_have_an_empty_cell_and_a_hidden_solution(nb_path):
    import nbformat

    problems = cn.exercise_problems(nbformat.read(nb_path, as_version=4))
    assert problems == [], f"{nb_path.name}:\n" + "\n".join(problems)


# ---------------------------------------------------------------- figure style


def test_notebook_setup_sets_the_one_legible_style():
    t2nav.notebook_setup(seed=0)
    assert matplotlib.rcParams["figure.dpi"] == FIGURE_STYLE["figure.dpi"] == 100
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1], label="line")
    ax.set(xlabel="x (m)", ylabel="y (m)", title="title")
    ax.legend()
    assert smallest_text_pt(fig) == pytest.approx(10 * 100 / 72 * 0.75)
    assert smallest_text_pt(fig) >= MIN_FONT_PT
    fig.set_figwidth(18.0)  # 1800 px, shown at under half size in an 850 px output area
    assert smallest_text_pt(fig) < MIN_FONT_PT
    plt.close("all")
    with pytest.raises(ValueError, match="width_px must be positive"):
        smallest_text_pt(plt.figure(), width_px=0)
    plt.close("all")


# ---------------------------------------------------------------- t2nav course build


def test_course_cli_help_and_unknown_action(capsys):
    from t2nav.cli import main

    with pytest.raises(SystemExit) as exc:
        main(["course", "build", "--help"])
    assert exc.value.code == 0
    assert "--fast" in capsys.readouterr().out


def test_course_build_renders_the_tour_with_outputs(tmp_path):
    pytest.importorskip("nbclient")
    pytest.importorskip("nbconvert")
    pytest.importorskip("ipykernel")
    from t2nav.course.build import build_course

    tour = REPO_ROOT / "notebooks" / "00_tour.ipynb"
    before = tour.read_bytes()
    (page,) = build_course([tour], tmp_path, fast=True)
    assert page.error == "", page.error
    text = page.html.read_text(encoding="utf-8")
    assert "<img" in text  # figures were drawn into the page
    assert 'data-mime-type="application/vnd.jupyter.stderr"' not in text
    assert 'class="jp-OutputArea-child' in text and "Traceback" not in text
    assert (tmp_path / "index.html").read_text(encoding="utf-8").count("<li>") == 1
    assert tour.read_bytes() == before  # the committed notebook is never written
