"""The report's HTML page (analysis.report_html): a standalone, well-formed document whose tables, cells, inline
markup and figure links say what the Markdown says. Read back with the standard library's html.parser."""
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest

from analysis import report as R
from analysis.report_html import markdown_to_html
from analysis.report_rows import table_lines

from .figure_data import make_ensemble, make_scaling

ROOT = Path(__file__).resolve().parents[2]
#: elements without an end tag
VOID = {"area", "br", "col", "hr", "img", "input", "link", "meta", "wbr"}


class Page(HTMLParser):
    """Tags opened and closed (``errors``: every end tag that does not close the innermost open element, and
    what is left open), tables, image sources, and each table cell as (tag, text, tags inside it)."""

    def __init__(self, text: str):
        super().__init__(convert_charrefs=True)
        self.stack, self.errors, self.counts = [], [], {}
        self.images, self.cells, self.title = [], [], None
        self._cell = None
        self.feed(text)
        self.close()
        self.errors += [f"<{t}> never closed" for t in self.stack]

    def handle_starttag(self, tag, attrs):
        self.counts[tag] = self.counts.get(tag, 0) + 1
        if tag == "img":
            self.images.append(dict(attrs))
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


def test_a_written_report_is_well_formed_and_its_figures_resolve(tmp_path):
    ens = {"H0.037_mu0": make_ensemble(0.0, W=0.014, R_c=0.072, fields_kw={"tau_over_p": 0.14}, seeds=(1, 2)),
           "H0.037_mu0.4": make_ensemble(0.4, fields_kw={"tau_over_p": 0.3}, seeds=(1, 2))}
    figs = [tmp_path / "figures" / f"{name}.png" for name in ("fig2_fabric", "fig7_scaling")]
    figs[0].parent.mkdir()
    for fig in figs:
        fig.write_bytes(b"png")
        fig.with_suffix(".rst").write_text(f"caption of {fig.stem}: |τ|/p < 0.4 & *emphasis*")
    md, html = R.write_report(tmp_path / "report.md", ens, {0.0: make_scaling(0.0), 0.4: make_scaling(0.4)}, figs,
                              {"geometry": {"R_i": 0.0147, "R_s": 0.085, "R_o": 0.110}, "N": 34518})
    page = Page(html.read_text())
    check_page(page, md.read_text())
    assert page.title == md.read_text().splitlines()[0].removeprefix("# ")
    assert [i["src"] for i in page.images] == ["figures/fig2_fabric.png", "figures/fig7_scaling.png"]
    assert all((html.parent / i["src"]).is_file() for i in page.images)
    assert "caption of fig2_fabric: |τ|/p &lt; 0.4 &amp; <em>emphasis</em>" in html.read_text()


@pytest.mark.parametrize("name", sorted(p.parent.name for p in (ROOT / "reports").glob("*/report.html")))
def test_the_committed_reports_html_is_well_formed_and_its_figures_resolve(name):
    md, html = ROOT / "reports" / name / "report.md", ROOT / "reports" / name / "report.html"
    page = Page(html.read_text())
    check_page(page, md.read_text())
    assert page.images and all((html.parent / i["src"]).is_file() for i in page.images)
    assert len(page.images) == md.read_text().count("\n![")
