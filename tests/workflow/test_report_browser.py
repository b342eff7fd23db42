"""The HTML report (``snakemake --report``) of the small campaign in a real browser: every PNG
the campaign makes is in it with a caption, and headless Chromium (Debian's package chromium,
.ci/install_chromium.sh) opens every entry as a reader does and finds its figure loaded (no
broken image, no empty panel) and its caption shown. A copy with one image broken and one
blank shows that the check sees both."""

import base64
import html
import json
import os
import re
import shutil
import subprocess
import zlib
from pathlib import Path

import pytest
from workflow_helpers import snakemake

CHECK_JS = Path(__file__).with_name("report_check.js")
CHROMIUM = shutil.which("chromium") or (
    "/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None
)


def _report_data(text: str, name: str):
    """A variable of the report's embedded data (``var results = {...};``)."""
    m = re.search(rf'<script id="{name}">\s*var \w+ = (.*?);\s*</script>', text, re.S)
    assert m, f"no {name} in the report"
    return json.loads(m.group(1))


def _in_chromium(report_html: str, page: Path) -> dict:
    """The record of report_check.js on ``report_html`` rendered by headless Chromium."""
    i = report_html.rindex("</body>")
    page.write_text(
        report_html[:i] + "<script>\n" + CHECK_JS.read_text() + "\n</script>\n" + report_html[i:]
    )
    res = subprocess.run(
        [
            CHROMIUM,
            "--headless",
            "--no-sandbox",  # as root (CI)
            "--disable-gpu",
            f"--user-data-dir={page.parent / 'chromium-profile'}",
            "--virtual-time-budget=120000",
            "--dump-dom",
            page.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    found = re.findall(r'<pre id="lvae-report-check">(\{.*?\})</pre>', res.stdout, re.S)
    assert found, f"chromium rendered no check (rc {res.returncode}):\n{res.stderr[-2000:]}"
    return json.loads(html.unescape(found[-1]))


def _png(width: int, height: int) -> bytes:
    """A valid, uniformly white RGB PNG (a blank panel)."""

    def chunk(kind, data):
        return (
            len(data).to_bytes(4, "big") + kind + data + zlib.crc32(kind + data).to_bytes(4, "big")
        )

    rows = b"".join(b"\x00" + b"\xff" * 3 * width for _ in range(height))
    header = width.to_bytes(4, "big") + height.to_bytes(4, "big") + b"\x08\x02\x00\x00\x00"
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(rows))
        + chunk(b"IEND", b"")
    )


def test_the_report_holds_every_figure_and_chromium_shows_each(small_run, tmp_path):
    if CHROMIUM is None:
        if os.environ.get("CI"):
            pytest.fail("no chromium in CI: .ci/run installs it (.ci/install_chromium.sh)")
        pytest.skip("no chromium here: run .ci/install_chromium.sh (Debian's package chromium)")
    report = tmp_path / "report.html"
    snakemake(
        "--directory",
        str(small_run),
        "--configfile",
        str(small_run / "small.yaml"),
        "--report",
        str(report),
    )
    text = report.read_text()
    results = _report_data(text, "results")
    pngs = sorted(str(p.relative_to(small_run)) for p in (small_run / "results").rglob("*.png"))
    assert pngs and sorted(results) == pngs, set(pngs) ^ set(results)
    assert all(results[p]["caption"].strip() for p in pngs), [
        p for p in pngs if not results[p]["caption"].strip()
    ]

    seen = _in_chromium(text, tmp_path / "page.html")
    assert seen["errors"] == [] and seen["categories"] == len(_report_data(text, "categories"))
    assert sorted(seen["opened"]) == pngs, set(pngs) ^ set(seen["opened"])
    bad = {
        p: r
        for p, r in seen["opened"].items()
        if not (r["loaded"] and r["shows_entry"] and r["nonuniform_pixels"] > 0)
    }
    assert not bad, bad
    assert all(seen["captions"][p] > 100 for p in pngs), seen["captions"]

    # the same report with one figure broken (truncated data) and one blank: both are seen
    broken, blank = pngs[0], pngs[-1]
    uri = {p: results[p]["data_uri"] for p in (broken, blank)}
    spoilt = text.replace(uri[broken], uri[broken][: len("data:image/png;base64,") + 200]).replace(
        uri[blank], "data:image/png;base64," + base64.b64encode(_png(320, 240)).decode()
    )
    seen = _in_chromium(spoilt, tmp_path / "spoilt.html")
    assert seen["opened"][broken]["loaded"] is False
    assert seen["opened"][blank]["loaded"] and seen["opened"][blank]["nonuniform_pixels"] == 0
    assert all(
        r["loaded"] and r["nonuniform_pixels"] > 0
        for p, r in seen["opened"].items()
        if p not in (broken, blank)
    )
