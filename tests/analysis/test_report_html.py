"""The report's HTML page (analysis.report_html): a standalone, well-formed document whose tables, cells, inline
markup, anchors and embedded figures say what the Markdown says. Read back with the standard library's
html.parser."""
import base64
import io
import re
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote

import numpy as np
import pytest

from analysis import report as R
from analysis import report_html as RH
from analysis.report_html import markdown_to_html
from analysis.report_rows import table_lines

from .figure_data import make_ensemble, make_scaling

ROOT = Path(__file__).resolve().parents[2]
#: elements without an end tag
VOID = {"area", "br", "col", "hr", "img", "input", "link", "meta", "wbr"}


class Page(HTMLParser):
    """Tags opened and closed (``errors``: every end tag that does not close the innermost open element, and
    what is left open), tables, image and link attributes, ids (``anchors``: with their tag), and each table
    cell as (tag, text, tags inside it)."""

    def __init__(self, text: str):
        super().__init__(convert_charrefs=True)
        self.stack, self.errors, self.counts = [], [], {}
        self.images, self.cells, self.title = [], [], None
        self.ids, self.links, self.anchors = [], [], []
        self._cell = None
        self.feed(text)
        self.close()
        self.errors += [f"<{t}> never closed" for t in self.stack]

    def handle_starttag(self, tag, attrs):
        self.counts[tag] = self.counts.get(tag, 0) + 1
        if tag == "img":
            self.images.append(dict(attrs))
        if "id" in dict(attrs):
            self.ids.append(dict(attrs)["id"])
            self.anchors.append((tag, dict(attrs)["id"]))
        if tag == "a":
            self.links.append(dict(attrs))
        if self._cell is not None:
            self._cell[2].add(tag)
        if tag in ("td", "th"):
            self._cell = [tag, "", set()]
        if tag not in VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag, attrs):   # <img ... />
        self.handle_starttag(tag, attrs)
        if tag not in VOID:
            self.handle_endtag(tag)

    def handle_endtag(self, tag):
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"</{tag}> closes {self.stack[-1:] or 'nothing'}")
            return
        self.stack.pop()
        if tag in ("td", "th") and self._cell is not None:
            self.cells.append((self._cell[0], self._cell[1].strip(), self._cell[2]))
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell[1] += data
        if self.stack and self.stack[-1] == "title":
            self.title = data


def markdown_tables(text: str) -> int:
    """Tables of a Markdown text: GFM delimiter rows under a header row."""
    lines = text.splitlines()
    return sum(1 for prev, line in zip(lines, lines[1:], strict=False)
               if prev.startswith("|") and re.fullmatch(r"\|(\s*:?-+:?\s*\|)+", line.strip()))


def check_page(page: Page, md: str) -> None:
    assert not page.errors, page.errors[:5]
    assert page.counts.get("table", 0) == markdown_tables(md) > 0
    for tag in ("table", "tr", "td", "th"):        # every one opened was closed (no error above), and some exist
        assert page.counts.get(tag, 0) > 0, tag


def test_the_page_is_a_standalone_document_titled_by_its_first_heading():
    text = markdown_to_html("# ringshear: *reduced-scale* run & more\n\nSome text.\n")
    assert text.startswith("<!DOCTYPE html>\n")
    assert '<meta charset="utf-8">' in text and "<style>" in text and "</html>" in text
    style = text.split("<style>")[1].split("</style>")[0]
    assert "max-width: 100%" in style.split("img {")[1].split("}")[0]      # figures fit the page
    assert "border" in style and "padding" in style                         # tables are ruled
    page = Page(text)
    assert not page.errors and page.title == "ringshear: reduced-scale run & more"
    assert Page(markdown_to_html("no heading")).title == "ringshear report"


def test_pipes_in_code_spans_and_escaped_bars_stay_in_their_cell():
    rows = [("|τ|/p in the band", "≈ 0.33", "0.3 ± 0.01", "+1 %", "± 10 %", "agrees"),
            ("`a | b` as code", "x", "y", "z", "t", "v")]
    md = "\n".join(table_lines(rows)) + "\n"
    page = Page(markdown_to_html(md))
    check_page(page, md)
    body = [c for c in page.cells if c[0] == "td"]
    assert len(body) == 14                               # 2 rows of 7 cells: no bar split a cell
    assert body[1][1] == "|τ|/p in the band"
    assert body[8][1] == "a | b as code" and "code" in body[8][2]


def test_cell_text_is_escaped_and_inline_markup_renders():
    md = ("| what | how |\n|---|---|\n"
          "| a < b & c, results/benchmarks/<stage>/ | **bold**, *emphasis*, `code`, [a link](https://example.org) |\n")
    text = markdown_to_html(md)
    assert "a &lt; b &amp; c, results/benchmarks/&lt;stage&gt;/" in text      # text, not a tag
    page = Page(text)
    check_page(page, md)
    assert "stage" not in page.counts
    (_, plain, _), (_, marked, inner) = [c for c in page.cells if c[0] == "td"]
    assert plain == "a < b & c, results/benchmarks/<stage>/"
    assert marked == "bold, emphasis, code, a link" and {"strong", "em", "code", "a"} <= inner
    assert '<a href="https://example.org">' in text


def tiny_png(height: int = 3, width: int = 2) -> bytes:
    """A real PNG of ``height`` x ``width`` pixels (matplotlib's writer)."""
    from matplotlib import image

    buf = io.BytesIO()
    image.imsave(buf, np.linspace(0, 1, height * width).reshape(height, width), format="png")
    return buf.getvalue()


def embedded(img: dict) -> bytes:
    """The bytes of an image embedded as a base64 data: URI."""
    head, _, data = img["src"].partition(",")
    assert head.startswith("data:image/") and head.endswith(";base64"), head
    return base64.b64decode(data)


def resolves(page: Page, folder: Path) -> bool:
    """Every image of the page is embedded or a file beside it."""
    return all(i["src"].startswith("data:image/") or (folder / i["src"]).is_file() for i in page.images)


@pytest.mark.parametrize("heading, anchor", [
    ("Run configuration", "run-configuration"),
    ("μ = 0 (reference ensemble H0.038_mu0)", "μ--0-reference-ensemble-h0038_mu0"),
    ("Friction: μ = 0.4 against μ = 0", "friction-μ--04-against-μ--0"),
    ("The 5/2-law fits per height", "the-52-law-fits-per-height"),
    ("Claims this profile cannot resolve", "claims-this-profile-cannot-resolve"),
    ("ν ≤ 0.68 — `code` and *emphasis*", "ν--068--code-and-emphasis"),
])
def test_headings_get_github_s_anchors(heading, anchor):
    """GitHub's anchors (lower case, punctuation and symbols dropped, spaces as '-'), so that the report's list of
    contents works on GitHub and in the page alike."""
    assert RH.slugify(re.sub(r"[`*]", "", heading)) == anchor
    page = Page(markdown_to_html(f"## {heading}\n"))
    assert page.ids == [anchor]


def test_repeated_headings_get_numbered_anchors_and_the_contents_link_every_one():
    text = "# Title\n\n## Contents\n\n## Results\n\n### a\n\n## Methods\n\n### a\n\n#### deep\n\n## Results\n"
    contents = RH.contents_lines(text)
    assert contents == ["- [Results](#results)", "  - [a](#a)", "- [Methods](#methods)", "  - [a](#a-1)",
                        "- [Results](#results-1)"]
    page = Page(markdown_to_html(text.replace("## Contents\n", "## Contents\n\n" + "\n".join(contents) + "\n")))
    assert not page.errors
    assert page.ids == ["title", "contents", "results", "a", "methods", "a-1", "deep", "results-1"]
    targets = [unquote(a["href"][1:]) for a in page.links if a["href"].startswith("#")]
    assert targets == ["results", "a", "methods", "a-1", "results-1"] and set(targets) <= set(page.ids)
    assert RH.contents_lines("no heading") == []


def test_png_and_svg_figures_are_embedded_and_a_missing_one_is_a_named_link(tmp_path):
    png, svg = tiny_png(), b'<svg xmlns="http://www.w3.org/2000/svg" width="4" height="2"></svg>'
    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "a.png").write_bytes(png)
    (tmp_path / "figures" / "c.svg").write_bytes(svg)
    (tmp_path / "figures" / "d.png").write_bytes(b"not a png")
    text = ("![fig a](figures/a.png)\n\n![fig b](figures/b.png)\n\n![fig c](figures/c.svg)\n\n"
            "![fig d](figures/d.png)\n\n![remote](https://example.org/e.png)\n")
    assert RH.image_sources(text) == ["figures/a.png", "figures/b.png", "figures/c.svg", "figures/d.png",
                                      "https://example.org/e.png"]
    images = RH.read_images(text, tmp_path)
    assert set(images) == {"figures/a.png", "figures/c.svg", "figures/d.png"}       # b.png is missing
    html = markdown_to_html(text, images=images)
    page = Page(html)
    assert not page.errors
    a, c, e = page.images                                   # b and d are not drawn as images that cannot load
    assert embedded(a) == png and a["src"].startswith("data:image/png;base64,") and a["data-source"] == "figures/a.png"
    assert embedded(c) == svg and c["src"].startswith("data:image/svg+xml;base64,") and a["alt"] == "fig a"
    assert e["src"] == "https://example.org/e.png" and "data-source" not in e
    missing = {x["href"]: x for x in page.links if x.get("class") == "figure-missing"}
    assert set(missing) == {"figures/b.png", "figures/d.png"}
    assert "fig b: figure figures/b.png (not found beside the page when it was written)" in html
    assert "fig d: figure figures/d.png (not a PNG or SVG)" in html
    kept = Page(markdown_to_html(text))                     # no images given: the sources as written
    assert [i["src"] for i in kept.images] == RH.image_sources(text)
    assert RH.data_uri(png) == "data:image/png;base64," + base64.b64encode(png).decode()
    assert RH.data_uri(svg, "x.png") is None and RH.data_uri(b"", "x.svg") is None


def test_a_written_report_opens_with_its_findings_and_embeds_its_figures(tmp_path):
    ens = {"H0.037_mu0": make_ensemble(0.0, W=0.014, R_c=0.072, fields_kw={"tau_over_p": 0.14}, seeds=(1, 2)),
           "H0.037_mu0.4": make_ensemble(0.4, fields_kw={"tau_over_p": 0.3}, seeds=(1, 2))}
    figs = [tmp_path / "figures" / f"{name}.png" for name in ("fig2_fabric", R.HEADLINE_FIGURE)]
    figs[0].parent.mkdir()
    for k, fig in enumerate(figs):
        fig.write_bytes(tiny_png(3 + k))
        fig.with_suffix(".rst").write_text(f"caption of {fig.stem}: |τ|/p < 0.4 & *emphasis*")
    md, html = R.write_report(tmp_path / "report.md", ens, {0.0: make_scaling(0.0), 0.4: make_scaling(0.4)}, figs,
                              {"geometry": {"R_i": 0.0147, "R_s": 0.085, "R_o": 0.110}, "N": 34518})
    text = md.read_text()
    page = Page(html.read_text())
    check_page(page, text)
    assert page.title == text.splitlines()[0].removeprefix("# ")
    # the findings first, the headline figure among them; then the friction, the claim tables; the methods last
    order = ["## Contents", "## Findings", "| claim (its primary reading) |", f"![{R.HEADLINE_FIGURE}]",
             "## Friction: μ = 0.4 against μ = 0", "## μ = 0 ", "## μ = 0.4 ", "## Figures", "![fig2_fabric]",
             "## Methods", "### Definitions", "### Verdicts and tolerances", "### Run configuration"]
    at = [text.index(mark) for mark in order]
    assert at == sorted(at), [m for m, i in zip(order, at, strict=True)]
    assert text.index("## Findings") < text.index("| the paper says |")        # no claim table before them
    assert [i["data-source"] for i in page.images] == [f"figures/{R.HEADLINE_FIGURE}.png", "figures/fig2_fabric.png"]
    assert [embedded(i) for i in page.images] == [figs[1].read_bytes(), figs[0].read_bytes()]
    assert text.count("\n![") == len(page.images) == 2                         # each figure once
    assert "caption of fig2_fabric: |τ|/p &lt; 0.4 &amp; <em>emphasis</em>" in html.read_text()
    targets = [unquote(a["href"][1:]) for a in page.links if a["href"].startswith("#")]
    sections = [anchor for tag, anchor in page.anchors if tag in ("h2", "h3") and anchor != "contents"]
    assert targets[:len(sections)] == sections                      # the contents list every section, in order
    assert sections[:2] == ["findings", "friction-μ--04-against-μ--0"] and set(targets) <= set(page.ids)


@pytest.mark.parametrize("name", sorted(p.parent.name for p in (ROOT / "reports").glob("*/report.html")))
def test_the_committed_reports_html_is_well_formed_and_its_figures_resolve(name):
    md, html = ROOT / "reports" / name / "report.md", ROOT / "reports" / name / "report.html"
    page = Page(html.read_text())
    check_page(page, md.read_text())
    assert page.images and resolves(page, html.parent)
    assert all(embedded(i).startswith(RH.PNG_SIGNATURE) for i in page.images if i["src"].startswith("data:"))
    assert len(page.images) == md.read_text().count("\n![")
