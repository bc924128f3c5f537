"""JupyterLab on loopback and a headless Chromium driving it, for tests/test_course_browser.py."""

from __future__ import annotations

import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
WINDOW = (1280, 900)  # CSS px: a laptop browser window

#: Chromium flags for a closed network, as root, without a screen
CHROMIUM_FLAGS = [
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-dev-shm-usage",
    "--disable-quic",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-default-apps",
    "--disable-extensions",
    "--no-first-run",
    "--no-default-browser-check",
    "--hide-scrollbars",
    f"--window-size={WINDOW[0]},{WINDOW[1]}",
]


def free_port() -> int:
    """An unused TCP port on 127.0.0.1."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Lab:
    """A JupyterLab server on 127.0.0.1 serving ``root`` with a random token.

    Settings, workspaces and user config live in a temporary folder, so the user's own are
    neither read nor written; the environment's config (``.venv/etc/jupyter``) is read as a
    student's JupyterLab would. ``kernel_env`` is added to the kernels' environment.
    """

    def __init__(self, jupyter: Path, root: Path, kernel_env: dict[str, str]) -> None:
        self.jupyter, self.root = jupyter, root
        self.port, self.token = free_port(), secrets.token_hex(16)
        self.home = Path(tempfile.mkdtemp(prefix="t2nav-lab-"))
        self.log_path = self.home / "server.log"
        self.kernel_env = kernel_env
        self.proc: subprocess.Popen | None = None

    @property
    def base(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def _write_settings(self) -> dict[str, str]:
        cfg, settings = self.home / "config", self.home / "settings"
        (cfg / "labconfig").mkdir(parents=True)
        off = {"@jupyterlab/apputils-extension:announcements": True}
        (cfg / "labconfig" / "page_config.json").write_text(json.dumps({"disabledExtensions": off}))
        tracker = settings / "@jupyterlab" / "notebook-extension"
        tracker.mkdir(parents=True)
        # every cell in the DOM, so the screenshot and the figure checks see all of them
        (tracker / "tracker.jupyterlab-settings").write_text(json.dumps({"windowingMode": "none"}))
        return {
            "JUPYTER_CONFIG_DIR": str(cfg),
            "JUPYTERLAB_SETTINGS_DIR": str(settings),
            "JUPYTERLAB_WORKSPACES_DIR": str(self.home / "workspaces"),
            "JUPYTER_RUNTIME_DIR": str(self.home / "runtime"),
        }

    def start(self, timeout_s: float = 90.0) -> None:
        env = {**os.environ, **self._write_settings(), **self.kernel_env}
        env.pop("MPLBACKEND", None)  # the kernels' inline backend must draw the figures
        args = [
            str(self.jupyter),
            "lab",
            "--no-browser",
            "--ServerApp.ip=127.0.0.1",
            f"--ServerApp.port={self.port}",
            "--ServerApp.port_retries=0",
            f"--IdentityProvider.token={self.token}",
            f"--ServerApp.root_dir={self.root}",
            "--LabApp.expose_app_in_browser=True",
            "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
        ]
        if hasattr(os, "geteuid") and os.geteuid() == 0:
            args.append("--allow-root")  # CI runs as root
        log = self.log_path.open("w")
        out = {"stdout": log, "stderr": subprocess.STDOUT}
        self.proc = subprocess.Popen(args, cwd=self.root, env=env, start_new_session=True, **out)
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"jupyter lab exited: {self.log_path.read_text()[-2000:]}")
            try:
                with urllib.request.urlopen(self.api("status"), timeout=2) as r:
                    if r.status == 200:
                        return
            except OSError:
                time.sleep(0.5)
        raise RuntimeError(f"jupyter lab did not answer in {timeout_s} s")

    def api(self, path: str) -> str:
        return f"{self.base}/api/{path}?token={self.token}"

    def url(self, notebook: str) -> str:
        return f"{self.base}/lab/tree/{notebook}?reset&token={self.token}"

    def shutdown_kernels(self) -> None:
        with urllib.request.urlopen(self.api("kernels"), timeout=5) as r:
            kernels = json.load(r)
        for k in kernels:
            req = urllib.request.Request(self.api(f"kernels/{k['id']}"), method="DELETE")
            urllib.request.urlopen(req, timeout=10).close()

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)  # the group this test started
                self.proc.wait(timeout=10)
        shutil.rmtree(self.home, ignore_errors=True)


def chromium_driver(profile: Path):
    """A selenium Chrome driver running Debian's chromium through chromium-driver."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = str(CHROMIUM)
    for flag in [*CHROMIUM_FLAGS, f"--user-data-dir={profile}"]:
        opts.add_argument(flag)
    service = Service(executable_path=str(CHROMEDRIVER), log_output=subprocess.DEVNULL)
    driver = webdriver.Chrome(service=service, options=opts)
    driver.set_window_size(*WINDOW)
    return driver


def missing_prerequisite(jupyter: Path) -> str:
    """Why the browser test cannot run here, or ``""`` when it can."""
    for path, package in ((CHROMIUM, "chromium"), (CHROMEDRIVER, "chromium-driver")):
        if not path.exists():
            return f"{path} not found: apt-get install -y {package}"
    try:
        import selenium  # noqa: F401
    except ImportError:
        return f"selenium not installed: {sys.executable} -m pip install selenium"
    if not jupyter.exists():
        return f"{jupyter} not found: ./setup.sh installs JupyterLab (notebooks extra)"
    return ""
