"""Every relative link and image of the project's documentation leads to a file or folder of the repository.

The pages: README.md, docs/*.md, reports/README.md, reports/*/README.md and the other README.md files
(:func:`pages`). The links: Markdown's ``[text](target)`` and ``![alt](target)`` (a title after the target
and ``<target>`` in angle brackets allowed), reference definitions ``[name]: target``, and HTML's
``src="..."`` / ``href="..."``; none inside fenced code blocks, inline code or HTML comments
(:func:`link_targets`). A target with a scheme (``https:``, ``mailto:``) and an in-page ``#anchor`` are not
checked; of the others the ``#anchor`` and ``?query`` are dropped and the path, relative to the page's
folder (or to the repository's root where it starts with ``/``, as GitHub reads it), must be a file that
git lists (tracked, or untracked and not ignored: a new page is checked before it is committed) or a folder
that holds one (:func:`broken_links`).
"""
from __future__ import annotations

import os
import re
from pathlib import Path
from urllib.parse import unquote

from tests.test_project_text import project_files

ROOT = Path(__file__).resolve().parents[1]

_FENCE = re.compile(r"^[ \t]*(```|~~~).*?^[ \t]*\1[^\n]*$", re.MULTILINE | re.DOTALL)
_COMMENT = re.compile(r"<!--.*?-->", re.DOTALL)
_CODE_SPAN = re.compile(r"(`+)(?!`).+?(?<!`)\1(?!`)", re.DOTALL)
_INLINE = re.compile(r"\]\(\s*(<[^>\n]*>|[^)\s]+)(?:\s+(?:\"[^\"]*\"|'[^']*'|\([^)]*\)))?\s*\)")
_REFERENCE = re.compile(r"^[ ]{0,3}\[[^\]\n]+\]:[ \t]*(<[^>\n]*>|\S+)", re.MULTILINE)
_HTML = re.compile(r"<(?:img|a|source|video|audio|link|script|iframe)\b[^>]*?\b(?:src|href)\s*=\s*[\"']([^\"']+)[\"']",
                   re.IGNORECASE)
_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:|^//")


def _blank(match: re.Match) -> str:
    """The match with every character but its line breaks replaced by spaces: offsets and line numbers kept."""
    return re.sub(r"[^\n]", " ", match.group())


def link_targets(markdown: str) -> list[tuple[int, str]]:
    """(line number, target as written) of each link and image of a Markdown text, in order; code blocks,
    inline code and HTML comments hold none."""
    text = _COMMENT.sub(_blank, markdown)
    text = _FENCE.sub(_blank, text)
    text = _CODE_SPAN.sub(_blank, text)
    found = []
    for rx in (_INLINE, _REFERENCE, _HTML):
        for m in rx.finditer(text):
            target = m.group(1)
            if target.startswith("<") and target.endswith(">"):
                target = target[1:-1]
            found.append((m.start(1), target))
    return [(text.count("\n", 0, offset) + 1, target) for offset, target in sorted(found)]


def resolve(page: str, target: str) -> str | None:
    """The repository-relative path (POSIX, normalised) that ``target`` on ``page`` (repository-relative) names,
    or None when it is not checked (a scheme, an in-page anchor, empty); ``..`` above the root stays in the
    path, which then names no file."""
    target = target.strip()
    if not target or target.startswith("#") or _SCHEME.match(target):
        return None
    path = unquote(re.split(r"[#?]", target, maxsplit=1)[0])
    if not path:
        return None
    joined = path.lstrip("/") if path.startswith("/") else os.path.join(os.path.dirname(page), path)
    return os.path.normpath(joined).replace(os.sep, "/")


def known_paths(files: set[str]) -> set[str]:
    """``files`` (repository-relative) and every folder that holds one of them, the root ``.`` included."""
    return {"."} | set(files) | {parent.as_posix() for f in files for parent in Path(f).parents}


def broken_links(page: str, markdown: str, known: set[str]) -> list[str]:
    """``page:line: target`` for each checked link of ``page`` that names no path of ``known`` (repository-relative
    files and folders, :func:`known_paths`)."""
    out = []
    for line, target in link_targets(markdown):
        path = resolve(page, target)
        if path is not None and path not in known:
            out.append(f"{page}:{line}: {target}")
    return out


def pages(files: set[str]) -> list[str]:
    """The documentation pages among ``files``: README.md, docs/*.md, and every README.md of a folder."""
    return sorted(f for f in files if f == "README.md" or re.fullmatch(r"docs/[^/]+\.md", f)
                  or f.endswith("/README.md"))


SNIPPET = """\
# A page
See [the engine](docs/engine.md#the-model) and ![Fig. 2](figures/fig2.png "Fig. 2").
[![badge](ci/badge.svg)](https://ci.example.org/x) and [mail](mailto:a@b.org), [top](#a-page),
[space](<my file.md>) [up](../LICENSE) [root](/config/README.md) [q](data/x.json?raw=1)
<img src="figures/fig3.png" width="300"> <a href='docs/'>docs</a>

```sh
[not a link](nowhere.md)
```
Inline `[code](nowhere.md)` and <!-- [hidden](nowhere.md) --> hold no links.

[ref]: docs/outputs.md
"""


def test_the_extractor_finds_every_link_and_image_outside_code():
    assert link_targets(SNIPPET) == [
        (2, "docs/engine.md#the-model"), (2, "figures/fig2.png"), (3, "ci/badge.svg"), (3, "https://ci.example.org/x"),
        (3, "mailto:a@b.org"), (3, "#a-page"), (4, "my file.md"), (4, "../LICENSE"), (4, "/config/README.md"),
        (4, "data/x.json?raw=1"), (5, "figures/fig3.png"), (5, "docs/"), (12, "docs/outputs.md")]


def test_resolve_drops_anchors_and_skips_schemes():
    assert resolve("reports/default/README.md", "figures/fig2.png") == "reports/default/figures/fig2.png"
    assert resolve("docs/a.md", "../README.md#quick-start") == "README.md"
    assert resolve("docs/a.md", "/config/README.md") == "config/README.md"
    assert resolve("docs/a.md", "my%20file.md?raw=1") == "docs/my file.md"
    assert resolve("README.md", "../outside.md") == "../outside.md"
    for skipped in ("https://example.org/x.md", "mailto:a@b.org", "#anchor", "//host/x", ""):
        assert resolve("README.md", skipped) is None


def test_broken_links_names_the_page_line_and_target():
    files = {"docs/engine.md", "docs/outputs.md", "docs/my file.md", "figures/fig2.png", "config/README.md",
             "data/x.json", "LICENSE"}
    # docs/ is a folder that holds files; ../LICENSE from the root leaves the repository
    assert broken_links("README.md", SNIPPET, known_paths(files)) == [
        "README.md:3: ci/badge.svg", "README.md:4: my file.md", "README.md:4: ../LICENSE",
        "README.md:5: figures/fig3.png"]


def test_every_relative_link_of_the_documentation_resolves():
    files = set(project_files())
    docs = pages(files)
    assert "README.md" in docs
    known = known_paths(files)
    broken = [b for page in docs for b in broken_links(page, (ROOT / page).read_text(encoding="utf-8"), known)]
    assert not broken, "links to no file of the repository:\n" + "\n".join(broken)
