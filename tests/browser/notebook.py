"""Drive one notebook in JupyterLab: open, Run > Run All Cells, wait, inspect, screenshot."""

from __future__ import annotations

import io
import time
from dataclasses import dataclass, field
from pathlib import Path

# The notebook panel, read through the app JupyterLab exposes in the page. Each test opens one
# notebook in a reset workspace, so the first main-area widget with a session is it
# (``shell.currentWidget`` follows keyboard focus, and headless Chromium's window has none
# since JupyterLab 4.7).
_PANEL = (
    "const app = window.jupyterapp;"
    "const w = app ? (Array.from(app.shell.widgets('main')).find(x => x && x.sessionContext)"
    " || app.shell.currentWidget) : null;"
)

_STATE = (
    _PANEL
    + """
if (!w || !w.content || !w.sessionContext) return null;
const s = w.sessionContext.session, k = s && s.kernel;
const cells = w.content.widgets.filter(c => c.model.type === 'code');
const pending = cells.filter(c => c.model.sharedModel.getSource().trim() !== '' &&
  (c.model.executionCount === null || c.model.executionState === 'running')).length;
const failed = cells.some(c => c.model.outputs.toJSON().some(o => o.output_type === 'error'));
return {kernel: k ? k.status : 'none', pending: pending, failed: failed,
        ready: w.context.isReady && w.sessionContext.isReady};
"""
)

_OUTPUTS = (
    _PANEL
    + """
const found = [];
w.content.widgets.forEach((c, i) => {
  if (c.model.type !== 'code') return;
  for (const o of c.model.outputs.toJSON()) {
    if (o.output_type === 'error') found.push([i, 'error', o.ename + ': ' + o.evalue]);
    if (o.output_type === 'stream' && o.name === 'stderr') {
      const text = Array.isArray(o.text) ? o.text.join('') : o.text;
      found.push([i, 'stderr', text.slice(0, 400)]);
    }
  }
});
const root = w.node;
const stderr = '.jp-OutputArea-output[data-mime-type="application/vnd.jupyter.stderr"]';
const dom = root.querySelectorAll(stderr).length;
const sliders = '.jp-OutputArea-output .widget-slider, .jupyter-widgets.widget-slider';
const imgs = Array.from(root.querySelectorAll('.jp-OutputArea-output img'));
const area = root.querySelector('.jp-OutputArea-output');
return {problems: found, stderr_blocks: dom,
        images: imgs.map(im => [im.complete, im.naturalWidth, im.naturalHeight, im.clientWidth]),
        widgets: root.querySelectorAll(sliders).length,
        output_width: area ? area.clientWidth : 0};
"""
)

_SCROLLER = (
    _PANEL
    + """
const el = w.node.querySelector('.jp-WindowedPanel-outer') || w.content.node;
const r = el.getBoundingClientRect();
return [r.left, r.top, r.width, r.height, el.scrollHeight];
"""
)


_TRIM = 6  # px


@dataclass
class RunReport:
    """What one notebook showed after Run All."""

    seconds: float
    finished: bool
    problems: list = field(default_factory=list)  # [cell index, "error"|"stderr", text]
    stderr_blocks: int = 0
    images: list = field(default_factory=list)  # [complete, naturalW, naturalH, shownW]
    widgets: int = 0
    output_width: int = 0


def _wait(driver, predicate, timeout_s: float, poll_s: float = 0.5):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(poll_s)
    return None


def _click_menu(driver, menu: str, item: str) -> None:
    from selenium.webdriver.common.by import By

    bar = f"//div[contains(@class,'lm-MenuBar-itemLabel') and normalize-space()='{menu}']"
    driver.find_element(By.XPATH, bar).click()
    entry = f"//div[contains(@class,'lm-Menu-itemLabel') and normalize-space()='{item}']"
    _wait(driver, lambda: driver.find_elements(By.XPATH, entry), 10)
    driver.find_element(By.XPATH, entry).click()


def run_all(driver, url: str, timeout_s: float) -> RunReport:
    """Open ``url``, wait for an idle kernel, Run > Run All Cells, wait for it to finish."""
    start = time.monotonic()
    driver.get(url)

    def ready():
        state = driver.execute_script(_STATE)
        return state if state and state["ready"] and state["kernel"] == "idle" else None

    if not _wait(driver, ready, 120):
        raise RuntimeError(f"notebook or kernel not ready in 120 s: {url.split('?')[0]}")
    _click_menu(driver, "Run", "Run All Cells")
    time.sleep(1.0)

    def done():
        state = driver.execute_script(_STATE)
        if state and state["kernel"] == "idle" and (state["pending"] == 0 or state["failed"]):
            return state
        return None

    finished = bool(_wait(driver, done, timeout_s, poll_s=1.0))
    _wait(driver, lambda: driver.execute_script(_PANEL + "return true;"), 5)
    time.sleep(1.0)  # let the last images decode
    out = driver.execute_script(_OUTPUTS)
    return RunReport(
        seconds=time.monotonic() - start,
        finished=finished,
        problems=out["problems"],
        stderr_blocks=out["stderr_blocks"],
        images=out["images"],
        widgets=out["widgets"],
        output_width=out["output_width"],
    )


def screenshot_notebook(driver, path: Path, max_shots: int = 60) -> Path:
    """Scroll the active notebook a viewport at a time and stitch the shots into one PNG."""
    from PIL import Image

    left, top, width, height, total = driver.execute_script(_SCROLLER)
    left, top, width, height = (int(round(v)) for v in (left, top, width, height))
    total = int(min(total, height * max_shots))
    canvas = Image.new("RGB", (width, max(total, height)), "white")
    offset = 0
    while offset < total:
        actual = driver.execute_script(
            _PANEL + "const el = w.node.querySelector('.jp-WindowedPanel-outer') || w.content.node;"
            "el.scrollTop = arguments[0]; return el.scrollTop;",
            offset,
        )
        time.sleep(0.3)
        shot = Image.open(io.BytesIO(driver.get_screenshot_as_png())).convert("RGB")
        scale = shot.width / driver.execute_script("return window.innerWidth;")
        box = tuple(int(round(v * scale)) for v in (left, top, left + width, top + height))
        tile = shot.crop(box)
        if scale != 1:
            tile = tile.resize((width, height))
        # drop the top rows, where the toolbar's shadow falls, and overlap the next shot
        canvas.paste(tile.crop((0, _TRIM, width, height)), (0, int(actual) + _TRIM))
        if actual + height >= total:
            break
        offset = int(actual) + height - 2 * _TRIM
    path.parent.mkdir(parents=True, exist_ok=True)
    canvas.save(path, optimize=True)
    return path


def notebook_height(driver) -> int:
    """Height of the active notebook's scrolled content in CSS px (after a screenshot has
    scrolled through it, so every cell has been laid out)."""
    return int(round(driver.execute_script(_SCROLLER)[4]))


def save_and_close(driver) -> None:
    """Shut the notebook's kernel down and save the (temporary) copy, so leaving is quiet."""
    driver.execute_script(
        _PANEL + "if (w && w.sessionContext) { w.sessionContext.shutdown(); }"
        "if (w && w.context) { return w.context.save(); }"
    )
    time.sleep(0.5)
