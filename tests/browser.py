"""Headless Chromium for tests: a screenshot of a page, and what its images and videos loaded.

The page is loaded as a sibling copy with a probe script appended, so relative links resolve as
they do for the page itself. Nothing is installed here: `chromium()` is None where it is missing.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

PROBE = """<script>
window.addEventListener('load', () => {
  const imgs = [...document.images], vids = [...document.querySelectorAll('video')];
  const ready = v => (v.readyState >= 1 || v.error) ? Promise.resolve() : new Promise(r => {
    v.addEventListener('loadedmetadata', r); v.addEventListener('error', r); v.load(); });
  Promise.all(vids.map(ready)).then(() => {
    const out = {images: imgs.length, videos: vids.length,
      bad_images: imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.alt || i.src.slice(0, 80)),
      bad_videos: vids.filter(v => v.readyState < 1 || v.error).map(v => v.getAttribute('src')),
      video_sizes: vids.map(v => [v.videoWidth, v.videoHeight])};
    const pre = document.createElement('pre'); pre.id = 'kinegen-probe'; pre.textContent = JSON.stringify(out);
    document.body.appendChild(pre);
  });
});
</script>"""
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--mute-audio"]


def chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


def screenshot(page: Path, out: Path, size: tuple[int, int] = (1280, 1000), timeout: int = 120) -> Path:
    subprocess.run([chromium(), *FLAGS, f"--window-size={size[0]},{size[1]}", f"--screenshot={out}",
                    page.resolve().as_uri()], capture_output=True, timeout=timeout, check=True)
    return out


def loaded_media(page: Path, timeout: int = 120) -> dict:
    """Counts of <img> and <video> elements and the ones that did not load."""
    probe = page.with_name(f".probe-{page.name}")
    probe.write_text(page.read_text().replace("</body>", PROBE + "</body>"))
    try:
        res = subprocess.run([chromium(), *FLAGS, "--dump-dom", "--virtual-time-budget=30000", probe.resolve().as_uri()],
                             capture_output=True, text=True, timeout=timeout)
    finally:
        probe.unlink(missing_ok=True)
    found = re.search(r'<pre id="kinegen-probe">(.*?)</pre>', res.stdout, re.S)
    if not found:
        raise AssertionError(f"the probe did not report (chromium exit {res.returncode}): {res.stderr[-1500:]}")
    return json.loads(found.group(1))
