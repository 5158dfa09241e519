"""The documentation site in a real browser: built with ``mkdocs build --strict``, served on 127.0.0.1, opened
in headless Chromium with every other host unreachable.

Skips with the reason without Chromium (``.ci/browser`` installs Debian's package) or without MkDocs (the
``docs`` extra).
"""

from __future__ import annotations

import functools
import html
import importlib.util
import json
import re
import shutil
import subprocess
import sys
import threading
from collections.abc import Iterator
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
BROWSER = shutil.which("chromium") or shutil.which("chromium-headless-shell")
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--proxy-server=127.0.0.1:9",  # any request that is not to the local server fails
    "--proxy-bypass-list=127.0.0.1",
    "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
    "--virtual-time-budget=20000",  # let the probe's frames load before the DOM is dumped
    "--window-size=1200,900",
]
# A page of the built site that opens two others in frames and writes, once they have loaded, what the test
# checks: the API reference's signature of solve, and each image's natural width.
PROBE = """<!doctype html><html><body data-done="0">
<iframe id="api" src="api/baloco.html"></iframe><iframe id="home" src="index.html"></iframe>
<pre id="result"></pre>
<script>
let loaded = 0;
function report() {
  if (++loaded < 2) return;
  const api = document.getElementById("api").contentDocument;
  const home = document.getElementById("home").contentDocument;
  const heading = api.getElementById("baloco.solve");
  const block = heading ? heading.closest(".doc-object") || heading.parentElement : null;
  const signature = block ? block.querySelector(".doc-signature") : null;
  const images = Array.from(home.images).map((img) => img.getAttribute("src") + "=" + img.naturalWidth);
  document.getElementById("result").textContent = JSON.stringify({
    signature: signature ? signature.textContent : "",
    images: images,
  });
  document.body.dataset.done = "1";
}
// a frame's load event comes after its images have loaded or failed
for (const id of ["api", "home"]) document.getElementById(id).addEventListener("load", report);
</script></body></html>
"""

if BROWSER is None:
    pytest.skip("chromium is not installed (run .ci/browser to install Debian's package)", allow_module_level=True)
for extra in ("mkdocs", "mkdocstrings"):  # found, not imported (the build runs in a subprocess)
    if importlib.util.find_spec(extra) is None:
        pytest.skip(f"the docs extra ({extra}) is not installed", allow_module_level=True)


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The site built from this tree with warnings as errors."""
    out = tmp_path_factory.mktemp("site")
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(ROOT / "mkdocs.yml"), "-d", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=ROOT,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return out


@pytest.fixture(scope="module")
def server(site: Path) -> Iterator[str]:
    """The built site served on a free port of 127.0.0.1."""
    (site / "probe.html").write_text(PROBE, encoding="utf-8")
    handler = functools.partial(QuietHandler, directory=str(site))
    httpd = ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    httpd.server_close()


class QuietHandler(SimpleHTTPRequestHandler):
    """A static file handler that keeps the request log off the test output."""

    def log_message(self, format: str, *args: object) -> None:
        pass


def dump(tmp: Path, url: str) -> str:
    """The DOM of ``url`` after its scripts ran, from headless Chromium."""
    assert BROWSER is not None
    profile = tmp / "profile"
    profile.mkdir(exist_ok=True)
    done = subprocess.run(
        [BROWSER, *FLAGS, f"--user-data-dir={profile}", "--dump-dom", url], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout


def test_site_needs_no_other_host(site: Path) -> None:
    """No page of the built site loads a script, style sheet, font or image from another host."""
    remote = re.compile(r"<(?:script|link|img|iframe)\b[^>]*\b(?:src|href)=\"(?:https?:)?//[^\"]*\"", re.I)
    offenders = [
        f"{page.relative_to(site)}: {m.group(0)}"
        for page in site.rglob("*.html")
        for m in remote.finditer(page.read_text(encoding="utf-8"))
    ]
    assert offenders == []


def test_api_reference_and_figure_render(server: str, tmp_path: Path) -> None:
    """The API reference shows ``solve`` with its signature (its parameters and return type, as in the source),
    and the home page's figure of docs/img/ loads (a natural width above zero) with no network."""
    dom = dump(tmp_path, f"{server}/probe.html")
    assert re.search(r"<body[^>]*data-done=\"1\"", dom), dom[-2000:]
    result = re.search(r'<pre id="result">(.*?)</pre>', dom, re.S)
    assert result is not None
    found = json.loads(html.unescape(result.group(1)))
    signature = " ".join(found["signature"].split())
    assert signature.startswith("solve(")
    for parameter in ("scenario: Scenario", "method: str | None = None", "robot:", "**options: Any"):
        assert parameter in signature
    assert signature.endswith("-> Trajectory")
    widths = dict(entry.rsplit("=", 1) for entry in found["images"])
    assert "img/fig2_walk.png" in widths
    assert int(widths["img/fig2_walk.png"]) > 0
