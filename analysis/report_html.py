"""The report's HTML page: Markdown rendered by markdown-it-py (CommonMark with GFM tables) as one standalone file.

Contract: ``markdown_to_html(text, title=None, images=None)`` returns a complete HTML5 document: a ``<head>`` with
charset, viewport, the title (``title``, else the plain text of the first level-1 heading, else
``DEFAULT_TITLE``) and a small stylesheet (bordered, padded tables; images at most the page's width) and the body.
Raw HTML in ``text`` is not passed through: it is escaped and shown as text, as is every ``<`` and ``&`` (the
report writes paths such as ``results/benchmarks/<stage>/``, which a browser would otherwise take for a tag).
Every heading gets an ``id``: its GitHub anchor (``slugify``, ``-1``, ``-2``, … for repeats), so that a Markdown
list of ``#anchor`` links (``contents_lines``) works the same on GitHub and in the page.

Figures: ``images`` maps an image source as parsed (``image_sources``) to the file's bytes. Given a mapping, each
local image (a source without a URL scheme) whose bytes are a PNG or an SVG is embedded as a ``data:`` URI
(``data_uri``), its file named in ``data-source``, so that the page stands alone; a local image without usable
bytes is written as a link to its file, named in the page, instead of an image that would not load. Without
a mapping (``images=None``) image sources are kept as written. ``read_images(text, base_dir)`` reads the bytes
of a text's local images beside the page; every other function here is pure: text in, text out.
"""
from __future__ import annotations

import base64
import html
import re
import unicodedata
from pathlib import Path
from urllib.parse import unquote

from markdown_it import MarkdownIt
from markdown_it.token import Token

#: CommonMark, raw HTML off, with the GFM table rule (a bar escaped as \| stays in its cell, code spans too)
_MARKDOWN = MarkdownIt("commonmark", {"html": False}).enable("table")

DEFAULT_TITLE = "ringshear report"
#: the heading of the report's table of contents (``contents_lines``); its own anchor is not listed
CONTENTS_TITLE = "Contents"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

#: the page's style: readable width, bordered and padded tables, figures at most the page's width
STYLE = """\
body { font-family: system-ui, sans-serif; line-height: 1.4; max-width: 80em; margin: 1em auto; padding: 0 1em; }
table { border-collapse: collapse; margin: 0.5em 0 1em; }
th, td { border: 1px solid #999; padding: 2px 6px; text-align: left; vertical-align: top; }
th { background: #eee; }
img { width: 800px; max-width: 100%; height: auto; }
code { background: #f4f4f4; padding: 0 2px; }
a.figure-missing { color: #a00; }
"""


def _plain(inline: Token) -> str:
    """The text of an inline token without its markup (for the title and the anchors)."""
    return "".join(t.content for t in inline.children or [] if t.type in ("text", "code_inline"))


def first_heading(tokens: list[Token]) -> str | None:
    """The plain text of the first level-1 heading of parsed ``tokens``, or None."""
    for i, tok in enumerate(tokens[:-1]):
        if tok.type == "heading_open" and tok.tag == "h1":
            return _plain(tokens[i + 1]) or None
    return None


# ----------------------------------------------------------------------------- anchors and contents

def slugify(text: str) -> str:
    """GitHub's anchor of a heading's plain ``text``: lower case; letters, marks, digits, '_', '-' and spaces
    kept, every other character (punctuation, symbols such as '=' or '≤') dropped; each space a '-'.
    'μ = 0.4 (reference)' -> 'μ--04-reference'."""
    kept = "".join(ch for ch in text.strip().lower()
                   if ch in "_- " or unicodedata.category(ch)[0] in "LMN")
    return kept.replace(" ", "-")


def headings(tokens: list[Token]) -> list[tuple[int, str, str]]:
    """(level, plain text, anchor) of every heading of parsed ``tokens`` in order; a repeated anchor gets
    '-1', '-2', … as on GitHub. Sets each heading's ``id`` to its anchor (the page's targets)."""
    seen: dict[str, int] = {}
    out = []
    for i, tok in enumerate(tokens[:-1]):
        if tok.type != "heading_open":
            continue
        text = _plain(tokens[i + 1])
        base = slugify(text)
        anchor = base
        while anchor in seen:          # 'a', 'a-1', 'a-2': GitHub's numbering of repeated headings
            seen[base] += 1
            anchor = f"{base}-{seen[base]}"
        seen[anchor] = 0
        tok.attrSet("id", anchor)
        out.append((int(tok.tag[1:]), text, anchor))
    return out


def contents_lines(text: str, levels: tuple[int, ...] = (2, 3)) -> list[str]:
    """A Markdown list of links to the headings of ``text`` whose level is in ``levels`` (the deeper ones
    indented under the heading above them), by the anchors the page gives them; the heading
    ``CONTENTS_TITLE`` itself is left out. Empty when ``text`` has none."""
    found = [h for h in headings(_MARKDOWN.parse(text)) if h[0] in levels and h[1] != CONTENTS_TITLE]
    if not found:
        return []
    top = min(level for level, _, _ in found)
    return [f"{'  ' * (level - top)}- [{_link_text(name)}](#{anchor})" for level, name, anchor in found]


def _link_text(text: str) -> str:
    """``text`` safe inside a Markdown link's brackets."""
    return re.sub(r"([\\\[\]])", r"\\\1", text)


# ----------------------------------------------------------------------------- figures

def _is_local(src: str) -> bool:
    """Whether an image source names a file (no URL scheme such as https: or data:, no fragment-only link)."""
    return bool(src) and not re.match(r"^[A-Za-z][A-Za-z0-9+.-]*:", src) and not src.startswith(("#", "//"))


def image_sources(text: str) -> list[str]:
    """The sources of the images of Markdown ``text``, in order, as the parser normalises them (the keys of
    ``markdown_to_html``'s ``images``)."""
    out = []
    for tok in _MARKDOWN.parse(text):
        for child in tok.children or []:
            if child.type == "image":
                out.append(str(child.attrGet("src") or ""))
    return out


def data_uri(data: bytes | None, src: str = "") -> str | None:
    """``data`` as a data: URI: 'data:image/png;base64,…' for a PNG (by its signature), 'data:image/svg+xml;
    base64,…' for an SVG (``src`` ending in .svg and an ``<svg`` element in the bytes); None for anything else."""
    if not data:
        return None
    if data.startswith(PNG_SIGNATURE):
        kind = "image/png"
    elif src.lower().endswith(".svg") and b"<svg" in data[:4096]:
        kind = "image/svg+xml"
    else:
        return None
    return f"data:{kind};base64,{base64.b64encode(data).decode('ascii')}"


def read_images(text: str, base_dir) -> dict[str, bytes]:
    """Source -> bytes of every local image of ``text`` that is a file, relative sources resolved against
    ``base_dir`` (the page's folder); missing files are left out (the page then links them)."""
    out = {}
    for src in image_sources(text):
        if not _is_local(src) or src in out:
            continue
        path = Path(unquote(src))
        path = path if path.is_absolute() else Path(base_dir) / path
        if path.is_file():
            out[src] = path.read_bytes()
    return out


def _render_image(self, tokens, idx, options, env):
    """markdown-it's image rule with the figures of ``env['images']`` embedded (module docstring)."""
    tok = tokens[idx]
    src = str(tok.attrGet("src") or "")
    images = env.get("images")
    if images is None or not _is_local(src):
        return self.image(tokens, idx, options, env)
    uri = data_uri(images.get(src), src)
    if uri is None:
        alt = self.renderInlineAsText(tok.children or [], options, env)
        why = "not a PNG or SVG" if images.get(src) else "not found beside the page when it was written"
        return (f'<a class="figure-missing" href="{html.escape(src)}">{html.escape(alt or src, quote=False)}: '
                f'figure {html.escape(src, quote=False)} ({why})</a>')
    tok.attrSet("src", uri)
    tok.attrSet("data-source", src)
    return self.image(tokens, idx, options, env)


_MARKDOWN.add_render_rule("image", _render_image)


# ----------------------------------------------------------------------------- page

def markdown_to_html(text: str, title: str | None = None, images: dict[str, bytes] | None = None) -> str:
    """``text`` (Markdown) as a standalone HTML document, its headings with anchors, the local figures of
    ``images`` embedded (module docstring)."""
    tokens = _MARKDOWN.parse(text)
    headings(tokens)
    title = title or first_heading(tokens) or DEFAULT_TITLE
    body = _MARKDOWN.renderer.render(tokens, _MARKDOWN.options, {"images": images})
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
            f"<title>{html.escape(title, quote=False)}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n"
            f"{body}</body>\n</html>\n")


__all__ = ["CONTENTS_TITLE", "DEFAULT_TITLE", "PNG_SIGNATURE", "STYLE", "contents_lines", "data_uri",
           "first_heading", "headings", "image_sources", "markdown_to_html", "read_images", "slugify"]
