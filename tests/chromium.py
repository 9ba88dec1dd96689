"""Headless Chromium for tests: a screenshot of a local page with the network cut off.

Debian's `chromium` package (`.ci/run` installs it); tests using this skip, saying so, where
it is absent.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
MISSING = "headless Chromium not found (Debian: apt-get install chromium; .ci/run installs it)"

# Headless, software WebGL, and no network: every host name resolves to nothing and every
# connection goes to a proxy that is not there, so a page that needs the network fails.
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--use-gl=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--host-resolver-rules=MAP * ~NOTFOUND",
    "--proxy-server=http://127.0.0.1:9",
    "--proxy-bypass-list=<-loopback>",
]


def Screenshot(page: Path, png: Path, size=(900, 700), budget_ms: int = 8000) -> np.ndarray:
    """Renders `page` (a local HTML file) and returns the screenshot as an (H, W, 3) float
    array in [0, 1]; also writes it to `png`. A render that hangs (seen once in a while on a
    loaded machine: the same page renders in 10 s the next time) is tried again, twice."""
    for attempt in range(3):
        try:
            return _Screenshot(page, png, size, budget_ms)
        except subprocess.TimeoutExpired:
            if attempt == 2:
                raise
    raise AssertionError("unreachable")


def _Screenshot(page: Path, png: Path, size, budget_ms: int) -> np.ndarray:
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run(
            [
                CHROMIUM,
                *FLAGS,
                f"--user-data-dir={profile}",
                f"--screenshot={png}",
                f"--window-size={size[0]},{size[1]}",
                f"--virtual-time-budget={budget_ms}",
                Path(page).resolve().as_uri(),
            ],
            check=True,
            capture_output=True,
            timeout=90,
        )
    import matplotlib.image

    return matplotlib.image.imread(png)[:, :, :3]


def WithScript(page: Path, out: Path, script: str) -> Path:
    """A copy of `page` that runs `script` (JavaScript) 3 s after loading."""
    text = Path(page).read_text()
    injected = f"<script>setTimeout(function() {{ {script} }}, 3000);</script>\n</body>"
    head, tail = text.rsplit("</body>", 1)
    out.write_text(head + injected + tail)
    return out
