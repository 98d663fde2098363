"""The report's HTML page as a browser draws it: the report of the fixture of a real tiny run
(tests/data/report_fixture), opened in headless Chromium. Every figure loads with its size, the tables are
laid out, the list of contents reaches its headings and the page is not blank.

Chromium is Debian's package (``./test.sh`` installs it where it is missing and it runs as root with apt-get);
without it the tests skip, saying so. A copy of the page carries a small script that, on load, writes what the
browser measured (each image's natural size, each table's row heights, each contents link's target) into a
``<pre id="probe">`` element, which ``--dump-dom`` returns.
"""
import html
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from analysis import figure_style as FS, figures as F, report as R

from .fixture_data import benchmark_paths, ensemble_paths, fields_paths, load, scaling_by_mu, scaling_paths
from .test_report_html import markdown_tables

#: figures drawn for the page: the headline figure (the others draw the same way, each a few seconds more)
DRAWN = (R.HEADLINE_FIGURE,)
#: a figure named but not drawn: the page must link it, not show an image that cannot load
NOT_DRAWN = "fig1_snapshots"
#: an SVG figure beside the PNGs, of this size / px (embedded as data:image/svg+xml)
SKETCH_SIZE = (120, 80)
SKETCH = (f'<svg xmlns="http://www.w3.org/2000/svg" width="{SKETCH_SIZE[0]}" height="{SKETCH_SIZE[1]}">'
          '<rect x="10" y="10" width="100" height="60" fill="#36c"/></svg>\n')
WINDOW = (1200, 2000)       # width, height of the screenshot / px

PROBE = """<script>
window.addEventListener("load", function () {
  var r = {images: [], tables: [], links: [], missing: document.querySelectorAll("a.figure-missing").length};
  document.querySelectorAll("img").forEach(function (img) {
    r.images.push({source: img.getAttribute("data-source") || img.getAttribute("src"), complete: img.complete,
                   width: img.naturalWidth, height: img.naturalHeight,
                   shown: img.getBoundingClientRect().height});
  });
  document.querySelectorAll("table").forEach(function (t) {
    var heights = Array.prototype.map.call(t.rows, function (row) { return row.getBoundingClientRect().height; });
    r.tables.push({rows: t.rows.length, cells: t.querySelectorAll("td").length,
                   min_row_height: Math.min.apply(null, heights), width: t.getBoundingClientRect().width});
  });
  document.querySelectorAll('a[href^="#"]').forEach(function (a) {
    var id = decodeURIComponent(a.getAttribute("href").slice(1));
    r.links.push({target: id, found: document.getElementById(id) !== null});
  });
  var pre = document.createElement("pre");
  pre.id = "probe";
  pre.textContent = JSON.stringify(r);
  document.body.appendChild(pre);
});
</script>
"""


def find_chromium() -> str | None:
    """The Chromium executable: /usr/bin/chromium, else chromium or chromium-browser on PATH; None if none."""
    for cand in ("/usr/bin/chromium", shutil.which("chromium"), shutil.which("chromium-browser")):
        if cand and Path(cand).is_file() and os.access(cand, os.X_OK):
            return cand
    return None


def run_chromium(exe: str, page: Path, profile: Path, *args: str) -> str:
    """Run headless Chromium on ``page`` with ``args``; its stdout (the DOM with --dump-dom)."""
    cmd = [exe, "--headless", "--disable-gpu", "--no-sandbox", "--no-first-run", "--disable-extensions",
           "--disable-dev-shm-usage", "--hide-scrollbars", f"--user-data-dir={profile}",
           "--virtual-time-budget=5000", *args, page.resolve().as_uri()]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=60, check=False)
    assert done.returncode == 0, (done.returncode, done.stderr[-2000:])
    return done.stdout


def probe(exe: str, page: Path, profile: Path) -> dict:
    """What the browser measured on ``page`` (module docstring), from a copy of it with the probe script."""
    copy = page.with_name(page.stem + ".probe.html")
    copy.write_text(page.read_text().replace("</body>", PROBE + "</body>"))
    dom = run_chromium(exe, copy, profile, "--dump-dom")
    found = re.search(r'<pre id="probe">(.*?)</pre>', dom, re.S)
    assert found, dom[-2000:]
    return json.loads(html.unescape(found.group(1)))


def screenshot(exe: str, page: Path, profile: Path, out: Path, window=WINDOW) -> Path:
    """A PNG of the top of ``page`` as Chromium draws it in a window of ``window`` (width, height) pixels."""
    run_chromium(exe, page, profile, f"--screenshot={out}", f"--window-size={window[0]},{window[1]}")
    assert out.is_file(), out
    return out


def write_fixture_report(out: Path, names=DRAWN) -> tuple[Path, Path, list[Path]]:
    """The fixture's report (report.md, report.html) in ``out`` with the figures ``names`` drawn into
    ``out``/figures, an SVG sketch beside them and ``NOT_DRAWN`` named but absent; returns (md, html, the
    figures shown: PNGs, then the SVG)."""
    done = F.make_figures(ensemble_paths(), scaling_paths(), {}, out / "figures", names=names)
    shown = [done[name][0] for name in names] + [out / "figures" / "sketch.svg"]
    shown[-1].write_text(SKETCH)
    first = load(next(iter(fields_paths().values())), "fields")
    md, page = R.write_report(out / "report.md", ensemble_paths(), scaling_by_mu(),
                              [out / "figures" / f"{NOT_DRAWN}.png", *shown], R.config_summary_from(first),
                              benchmarks=benchmark_paths())
    return md, page, shown


@pytest.fixture(scope="module")
def chromium():
    exe = find_chromium()
    if exe is None:
        pytest.skip("headless Chromium not found (none of /usr/bin/chromium, chromium, chromium-browser): "
                    "./test.sh installs Debian's chromium where it runs as root with apt-get")
    return exe


@pytest.fixture(scope="module")
def fixture_page(chromium, tmp_path_factory):
    """The fixture's report and what Chromium measured on it (figures at a low dpi: same code, fewer pixels)."""
    out = tmp_path_factory.mktemp("browser")
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(FS, "STYLE", dict(FS.STYLE, **{"figure.dpi": 40, "savefig.dpi": 40}))
        md, page, shown = write_fixture_report(out)
    return md, page, shown, probe(chromium, page, out / "profile")


def test_every_figure_of_the_page_loads_at_its_size(fixture_page):
    from matplotlib import image

    md, page, shown, seen = fixture_page
    assert [i["source"] for i in seen["images"]] == [f"figures/{p.name}" for p in shown]   # the headline first
    for img, fig in zip(seen["images"], shown, strict=True):
        height, width = image.imread(fig).shape[:2] if fig.suffix == ".png" else SKETCH_SIZE[::-1]
        assert img["complete"] and (img["width"], img["height"]) == (width, height), (img, fig)
        assert img["shown"] > 0, img
    assert seen["missing"] == 1 and f"figures/{NOT_DRAWN}.png" in page.read_text()     # linked, named
    assert "figures/" not in "".join(re.findall(r'<img src="([^"]{0,40})', page.read_text()))  # embedded


def test_the_tables_are_laid_out_and_the_contents_reach_their_headings(fixture_page):
    md, _, _, seen = fixture_page
    assert len(seen["tables"]) == markdown_tables(md.read_text()) > 5
    for table in seen["tables"]:
        assert table["rows"] >= 2 and table["cells"] > 0, table
        assert table["min_row_height"] > 0 and table["width"] > 0, table
    assert len(seen["links"]) > 10 and all(link["found"] for link in seen["links"]), seen["links"]


def test_a_screenshot_of_the_page_is_not_blank(chromium, fixture_page, tmp_path):
    from matplotlib import image

    _, page, _, _ = fixture_page
    shot = image.imread(screenshot(chromium, page, tmp_path / "profile", tmp_path / "report.png"))
    assert shot.shape[:2] == (WINDOW[1], WINDOW[0])
    assert shot[..., :3].std() > 0.05                      # a blank page is one colour: std 0
    top = shot[: WINDOW[1] // 4, :, :3]
    assert top.std() > 0.02                                # the title and findings are drawn at the top
