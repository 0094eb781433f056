"""The campaign report: one self-contained HTML page, every figure in it a PNG that decodes, nothing fetched."""

from __future__ import annotations

import base64
import io
import os
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

BAGS = Path(__file__).resolve().parents[1] / "bags"
SECTIONS = ["Campaign", "Parameters", "Joints", "Residuals", "Validation", "ISO 9283 pose test"]


class _Page(HTMLParser):
    """The page's headings, and every attribute that can point somewhere (src, href)."""

    def __init__(self) -> None:
        super().__init__()
        self.headings: list[str] = []
        self.references: list[tuple[str, str]] = []
        self.images: list[str] = []
        self._in_heading = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self._in_heading = tag in ("h1", "h2")
        for name, value in attrs:
            if name in ("src", "href", "action", "srcset", "poster", "data"):
                self.references.append((tag, value or ""))
            if tag == "img" and name == "src":
                self.images.append(value or "")

    def handle_data(self, data: str) -> None:
        if self._in_heading:
            self.headings.append(data.strip())
            self._in_heading = False


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> tuple[str, str]:
    from scara_cpa_ros.cli.main import main

    out = tmp_path_factory.mktemp("report") / "campaign.html"
    code = main(["report", str(BAGS / "paper_plan_campaign"), "-o", str(out)])
    assert code in (0, None)
    return out.read_text(encoding="utf-8"), str(out)


def test_the_report_has_every_section_and_every_figure_decodes(report):
    text, _ = report
    page = _Page()
    page.feed(text)
    assert page.headings[0] == "Calibration report: paper_plan_campaign"
    assert [h for h in page.headings[1:]] == SECTIONS
    # Two joints, the residuals, the validation errors, the attained positions, the stabilisation curves.
    assert len(page.images) == 6
    for src in page.images:
        assert src.startswith("data:image/png;base64,")
        image = Image.open(io.BytesIO(base64.b64decode(src.split(",", 1)[1], validate=True)))
        image.load()
        assert image.format == "PNG" and image.width > 300 and image.height > 150
        assert np.asarray(image.convert("L")).std() > 5  # drawn on, not blank
    needed = ("95 % interval", "Condition number", "flatness", "roundness", "ap_mm before", "Table 6",
              "simulated laser tracker (Leica AT901-class noise) (/tracker_sim)")  # fmt: skip
    for text_needed in needed:
        assert text_needed in text


def test_the_report_fetches_nothing(report):
    text, _ = report
    page = _Page()
    page.feed(text)
    assert all(value.startswith("data:image/png;base64,") for _, value in page.references)
    assert not re.search(r"<script|<link|<iframe|<object|@import|url\(", text, re.IGNORECASE)


def test_the_report_of_a_campaign_without_pose_test_says_so(tmp_path, scara_cpa):
    bag = tmp_path / "paper_appendix_a"
    shutil.copytree(BAGS / "paper_appendix_a", bag)
    run = scara_cpa("report", bag)
    assert run.code == 2
    assert run.err.strip() == (
        f"scara-cpa: error: {bag}: no calibration on /calibration/result and no paper_appendix_a.calibration.yaml "
        f"beside it: identify it first (scara-cpa identify {bag} --output {tmp_path}/paper_appendix_a.calibration.yaml)"
    )
    assert scara_cpa("identify", bag, "--output", tmp_path / "paper_appendix_a.calibration.yaml").code == 0
    run = scara_cpa("report", bag)
    assert run.code == 0 and run.out.startswith(f"report: {tmp_path}/paper_appendix_a.report.html (")
    text = (tmp_path / "paper_appendix_a.report.html").read_text()
    assert "This campaign ran no pose test" in text and "No validation points" in text
    again = scara_cpa("report", bag)
    assert again.code == 2 and "exists" in again.err and "--force" in again.err
    assert scara_cpa("report", bag, "--force").code == 0


def _browser() -> str | None:
    return next((b for b in ("chromium", "chromium-browser", "google-chrome") if shutil.which(b)), None)


@pytest.mark.timeout(120)
@pytest.mark.skipif(_browser() is None, reason="no chromium here: see the README to install one")
def test_a_headless_browser_renders_the_report(report, tmp_path):
    _, path = report
    shot = tmp_path / "page.png"
    command = [_browser(), "--headless", "--disable-gpu", f"--screenshot={shot}", "--window-size=1280,2400",
               "--no-first-run", f"file://{path}"]  # fmt: skip
    if os.geteuid() == 0:
        command.insert(1, "--no-sandbox")
    subprocess.run(command, capture_output=True, timeout=90, check=False, stdin=subprocess.DEVNULL)
    pixels = np.asarray(Image.open(shot).convert("L"))
    assert pixels.std() > 10 and (pixels < 128).mean() > 0.01  # text and figures on the page


_WIDTHS = """<script>window.addEventListener("load", () => {
  const iso = document.querySelector("table.iso");
  document.title = [document.documentElement.scrollWidth, document.documentElement.clientWidth,
                    Math.ceil(iso.getBoundingClientRect().right)].join(" ");
});</script>"""
"""Put into a copy of the report (the report itself has no script): the page's width, the window's, and where
the ISO 9283 table ends, as the page's title."""


@pytest.mark.timeout(120)
@pytest.mark.skipif(_browser() is None, reason="no chromium here: see the README to install one")
def test_the_iso_9283_table_fits_a_1280_pixel_window(report, tmp_path):
    text, _ = report
    probe = tmp_path / "probe.html"
    probe.write_text(text.replace("</body>", _WIDTHS + "</body>"), encoding="utf-8")
    command = [_browser(), "--headless", "--disable-gpu", "--no-first-run", "--disable-background-networking",
               "--disable-component-update", "--disable-sync", "--window-size=1280,800", "--dump-dom",
               f"file://{probe}"]  # fmt: skip
    if os.geteuid() == 0:
        command.insert(1, "--no-sandbox")
    run = subprocess.run(command, capture_output=True, text=True, timeout=90, check=False, stdin=subprocess.DEVNULL)
    page, window, table = (int(v) for v in re.search(r"<title>(\d+) (\d+) (\d+)</title>", run.stdout).groups())
    assert table <= window and page <= window  # no horizontal scroll bar


@pytest.mark.parametrize(
    ("change", "problem"),
    [
        (lambda d: d.pop("positions"), "positions is no list of positions"),
        (lambda d: d.update(cycles="30"), "cycles is '30', not a whole number of 2 or more"),
        (lambda d: d.update(plane="z"), "plane is 'z', neither xy nor xyz"),
        (lambda d: d["positions"][1].pop("name"), "positions[2] has no name"),
        (
            lambda d: d["positions"][0].update(commanded_base_m=[0.3, 0.0]),
            "positions[1].commanded_base_m is not 3 numbers",
        ),
        (
            lambda d: d["positions"][2]["after"].update(ap_mm=None),
            "positions[3].after.ap_mm is None, not a finite number",
        ),
        (
            lambda d: d["positions"][3]["before"]["attained_base_m"].pop(),
            "positions[4].before.attained_base_m is not 30 positions",
        ),
        (
            lambda d: d["positions"][4]["after"].update(overshoot_mm="big"),
            "positions[5].after.overshoot_mm is 'big', not a finite number",
        ),
        (lambda d: d["approaches"][5].update(cycle=99), "approaches[6] is not a pass, a position, a cycle"),
        (lambda d: d.clear() or d.update(x=1), "standard is missing or not text"),
    ],
)
def test_a_broken_verification_document_beside_the_bag_is_refused_in_one_line(change, problem, tmp_path, scara_cpa):
    import json

    bag = tmp_path / "paper_appendix_a"
    shutil.copytree(BAGS / "paper_appendix_a", bag)
    assert scara_cpa("identify", bag, "--output", tmp_path / "paper_appendix_a.calibration.yaml").code == 0
    document = json.loads((BAGS / "paper_plan_campaign.verification.json").read_text())
    change(document)
    (tmp_path / "paper_appendix_a.verification.json").write_text(json.dumps(document))
    run = scara_cpa("report", bag)
    assert run.code == 2 and len(run.err.strip().splitlines()) == 1, run.err
    assert run.err.startswith(f"scara-cpa: error: {tmp_path}/paper_appendix_a.verification.json: ")
    assert problem in run.err and "see msg_docs/verification.md" in run.err
    assert not (tmp_path / "paper_appendix_a.report.html").exists()
