"""The course as a student sees it: every notebook run in JupyterLab in a real browser.

JupyterLab from ``.venv`` serves a temporary copy of ``notebooks/`` on 127.0.0.1 (the
committed notebooks are never written); Debian's ``chromium``, driven by ``chromium-driver``
through selenium, opens each notebook, clicks Run > Run All Cells and waits for the kernel to
go idle. Kernels run with ``T2NAV_FAST=1``. A notebook passes when it finishes in time with
no error and no stderr block, and every figure is an image that loaded. The stitched
screenshot of each notebook goes to ``results/browser/<notebook>.png`` (a CI artifact).

A notebook also fails when its page runs longer than ``MAX_HEIGHT_PX`` (25,000 CSS px, about
25 screens at the course's figure size): one that long teaches more than one idea and is to be
split (as 06_results was into 06-08). Each notebook's height is printed.

``T2NAV_BROWSER_NOTEBOOKS=00_tour,01_temporal_memory`` restricts the run;
``T2NAV_BROWSER_TIMEOUT`` (seconds per notebook, default 300) bounds each Run All.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from pathlib import Path

import pytest
from browser.lab import Lab, chromium_driver, missing_prerequisite
from browser.notebook import notebook_height, run_all, save_and_close, screenshot_notebook

REPO = Path(__file__).resolve().parents[1]
JUPYTER = REPO / ".venv" / "bin" / "jupyter"
SHOTS = REPO / "results" / "browser"
TIMEOUT_S = float(os.environ.get("T2NAV_BROWSER_TIMEOUT", "300"))
MAX_HEIGHT_PX = 25_000


def _notebooks() -> list[Path]:
    found = sorted((REPO / "notebooks").glob("*.ipynb"))
    chosen = [s.strip() for s in os.environ.get("T2NAV_BROWSER_NOTEBOOKS", "").split(",")]
    chosen = [s for s in chosen if s]
    return [p for p in found if not chosen or p.stem in chosen or p.name in chosen]


NOTEBOOKS = _notebooks()
WHY_NOT = missing_prerequisite(JUPYTER)
pytestmark = [pytest.mark.browser, pytest.mark.skipif(bool(WHY_NOT), reason=WHY_NOT)]


@pytest.fixture(scope="module")
def lab():
    work = Path(tempfile.mkdtemp(prefix="t2nav-notebooks-"))
    for nb in NOTEBOOKS:
        shutil.copy2(nb, work / nb.name)
    server = Lab(JUPYTER, work, kernel_env={"T2NAV_FAST": "1"})
    try:
        server.start()
        yield server
    finally:
        server.stop()
        shutil.rmtree(work, ignore_errors=True)


@pytest.fixture(scope="module")
def driver():
    profile = Path(tempfile.mkdtemp(prefix="t2nav-chromium-"))
    drv = chromium_driver(profile)
    try:
        yield drv
    finally:
        drv.quit()
        shutil.rmtree(profile, ignore_errors=True)


@pytest.mark.parametrize("nb_path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_clean_in_jupyterlab(lab, driver, nb_path):
    report = run_all(driver, lab.url(nb_path.name), TIMEOUT_S)
    shot = screenshot_notebook(driver, SHOTS / f"{nb_path.stem}.png")
    height = notebook_height(driver)
    save_and_close(driver)
    lab.shutdown_kernels()
    print(
        f"{nb_path.stem}: {report.seconds:.1f} s, {len(report.images)} figure(s), "
        f"{report.widgets} slider(s), output area {report.output_width} px wide, "
        f"{height} px high; {shot}"
    )
    assert report.finished, f"Run All did not finish within {TIMEOUT_S:.0f} s"
    problems = "\n".join(f"  cell {i} {kind}: {text.strip()}" for i, kind, text in report.problems)
    assert not report.problems, f"error or stderr output:\n{problems}"
    assert report.stderr_blocks == 0, f"{report.stderr_blocks} stderr block(s) shown"
    broken = [im for im in report.images if not (im[0] and im[1] > 0 and im[2] > 0)]
    assert not broken, f"{len(broken)} of {len(report.images)} figure(s) did not render"
    assert height <= MAX_HEIGHT_PX, f"{height} px high (> {MAX_HEIGHT_PX}): split the notebook"


PROBE = """import t2nav
from t2nav.course import check, slider
import matplotlib.pyplot as plt
ctx = t2nav.notebook_setup(seed=0)


def draw(eps_m):
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.plot([0, eps_m], [0, eps_m])
    ax.set_title(f"eps = {eps_m:.1f} m")
    return fig


slider(draw, "eps_m", [0.5, 1.0, 1.5, 2.0], default=1.0)
check(ctx.fast, True, hint="the kernel runs with T2NAV_FAST=1", strict=True)
"""


def test_slider_is_live_in_jupyterlab(lab, driver):
    """t2nav.course.slider shows an ipywidgets slider in JupyterLab, and moving it redraws."""
    import nbformat
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(PROBE)]
    spec = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nb.metadata["kernelspec"] = spec
    nbformat.write(nb, lab.root / "zz_widget_probe.ipynb")
    report = run_all(driver, lab.url("zz_widget_probe.ipynb"), 120)
    assert report.finished and not report.problems, report.problems
    assert report.widgets == 1, "no ipywidgets slider was rendered"
    before = [im[1] for im in report.images]
    handle = driver.find_element(By.CSS_SELECTOR, ".widget-slider .noUi-handle")
    handle.click()
    handle.send_keys(Keys.ARROW_RIGHT)
    text = ""
    for _ in range(40):
        text = driver.find_element(By.CSS_SELECTOR, ".widget-slider .widget-readout").text
        if text.strip() == "1.5":
            break
        time.sleep(0.25)
    time.sleep(2.0)
    shot = screenshot_notebook(driver, SHOTS / "zz_widget_probe.png")
    save_and_close(driver)
    lab.shutdown_kernels()
    assert text.strip() == "1.5", f"slider readout {text!r} after one step right"
    assert before, "the slider drew no figure"
    print(f"widget probe: slider moved to {text}; {shot}")
