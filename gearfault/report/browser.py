"""Open a report in headless Chromium and count the figures that decoded.

The report's inline script writes, once the page has loaded, ``data-loaded`` (images with
``naturalWidth > 0``) and ``data-total`` (all ``<img>``) into ``#figure-check``;
:func:`browser_figure_check` runs ``chromium --headless --dump-dom`` on the file (no network,
a throw-away profile) and reads them back.  Used by the test suite; handy to check a report
before sharing it.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

__all__ = ["BROWSER_NAMES", "FigureCheck", "browser_figure_check", "find_browser"]

BROWSER_NAMES: tuple[str, ...] = ("chromium", "chromium-browser", "google-chrome", "chrome")
"""Executables tried, in order."""

_CHECK = re.compile(
    r'<p id="figure-check"[^>]*?data-loaded="(\d*)"[^>]*?data-total="(\d*)"', re.DOTALL
)


@dataclass(frozen=True)
class FigureCheck:
    """What the browser saw.

    Attributes
    ----------
    loaded : int
        Images that decoded (``naturalWidth > 0``).
    total : int
        ``<img>`` elements on the page.
    dom : str
        The page's DOM after loading (``--dump-dom``).
    """

    loaded: int
    total: int
    dom: str

    @property
    def all_loaded(self) -> bool:
        """Every figure decoded (and there is at least one)."""
        return self.total > 0 and self.loaded == self.total


def find_browser() -> str | None:
    """Path of a Chromium-family executable, or None (``$GEARFAULT_BROWSER`` first)."""
    explicit = os.environ.get("GEARFAULT_BROWSER")
    if explicit:
        return shutil.which(explicit) or (explicit if Path(explicit).is_file() else None)
    for name in BROWSER_NAMES:
        found = shutil.which(name)
        if found:
            return found
    return None


def browser_figure_check(
    path: str | os.PathLike[str], *, timeout: float = 120.0, browser: str | None = None
) -> FigureCheck:
    """Load ``path`` in headless Chromium and return the figure counts its script wrote.

    Parameters
    ----------
    path : path
        The HTML report.
    timeout : float
        Seconds before the browser is abandoned [s].
    browser : str, optional
        Executable (default :func:`find_browser`).

    Raises
    ------
    FileNotFoundError
        No browser is installed, or ``path`` does not exist.
    ValueError
        The page did not report its figure counts (script did not run).
    """
    page = Path(path).resolve()
    if not page.is_file():
        raise FileNotFoundError(f"report {str(page)!r} does not exist")
    exe = browser or find_browser()
    if exe is None:
        raise FileNotFoundError(
            "no Chromium browser found (tried " + ", ".join(BROWSER_NAMES) + "); on Debian: "
            "apt-get install -y chromium"
        )
    with tempfile.TemporaryDirectory(prefix="gearfault-browser-") as profile:
        cmd = [
            exe,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-extensions",
            "--no-first-run",
            "--no-default-browser-check",
            f"--user-data-dir={profile}",
            "--virtual-time-budget=10000",
            "--dump-dom",
            page.as_uri(),
        ]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=False)
    match = _CHECK.search(proc.stdout)
    if match is None or not match.group(1) or not match.group(2):
        tail = " ".join(proc.stderr.split()[-40:])
        raise ValueError(
            f"{page.name}: the page did not report its figures (exit {proc.returncode}); "
            f"browser said: {tail}"
        )
    return FigureCheck(int(match.group(1)), int(match.group(2)), proc.stdout)
