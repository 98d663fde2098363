"""The project's text speaks of the project only: no words about how it was built, no numbers of an outside
issue tracker, no absolute paths of one computer.

Every text file of the repository is read (``git ls-files``: the tracked files and the untracked ones that
git does not ignore, so that a new file is checked before it is committed; binary files are skipped by
their extension or a NUL byte; the rest must be UTF-8) and each line is matched against :data:`PATTERNS`.
A hit fails with ``path:line``, the kind and the line.

What fails, and what does not:

* **history**: "session 3", "sessions", "this/last/the session", "the session's"; "another helper", "the
  other helpers", "a/the helper" (a person: code helpers are named in the plural or as a "helper
  function"), "helper's"; "our tracker"; "issue 19", "issues 18 and 19", "issue #5", "(#5)", "see #5",
  "the issue's", "the issue asks/says/targets ...", "the house issue", "the closing note". The word
  "issue" in plain English ("issues a warning", "the issue is rounding") passes.
* **code names**: in Python files a ``session`` that is written as a name passes: an attribute
  (``session.config``, ``pytest.Session``), an annotated or bare parameter (``session: pytest.Session``,
  ``(session)``), an assignment (``session = ...``). pytest's hook ``pytest_sessionfinish(session, ...)``
  in tests/conftest.py is the case; its own name has no word boundary at "session" and never matches.
* **machine paths**: /work/..., /root/..., /home/<user>/..., /Users/..., /mnt/..., /scratch/...,
  /private/var/..., /var/folders/... and C:\\Users\\...: directories of one computer, which a reader
  cannot look up. A path that only contains one of these names (``results/work``, ``--work /tmp/x``,
  ``https://host/home/...``, ``$HOME/work``) passes.
* **/tmp passes**, for a reason: it is the POSIX scratch directory, the same on every computer, so a
  command that names it runs as written anywhere. It occurs as CI's log file (.ci/run), the default work
  directory and the example of benchmarks/validate_plan.py, the scratch work directory in the command that
  made the test fixtures (tests/data/README.md, tests/data/report_fixture/MANIFEST.json), and .gitignore's
  ``/tmp/`` (a pattern anchored at the repository's root, not an absolute path). The system paths of the
  SLURM that CI starts in its container (/var/log/slurm, /var/spool, /run/slurm in .ci/slurm-up.sh) are
  the same wherever CI runs and are not matched either.

:data:`SELF` is the one file not read: this one, which holds the patterns and the lines they must match.
"""
from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SELF = Path(__file__).resolve().relative_to(ROOT).as_posix()
#: extensions of binary files, never read
BINARY = {".nc", ".png", ".npz", ".npy", ".pdf", ".jpg", ".jpeg", ".gif", ".ico", ".webp", ".gz", ".zip",
          ".xz", ".bz2", ".tar", ".h5", ".hdf5", ".vtu", ".pvd", ".pkl", ".so", ".pyc", ".woff", ".woff2"}
#: files whose ``session`` names are read as code (see the module's docstring)
CODE_SUFFIXES = {".py"}

_I = re.IGNORECASE
_MACHINE_DIRS = r"/(?:work|root|home|Users|mnt|scratch|private/var|var/folders)"
#: (kind, trigger, regex) of what fails: ``regex`` runs only on a text whose lower-case form holds ``trigger``
#: (a cheap search first: most files hold none of these words)
PATTERNS: list[tuple[str, re.Pattern, re.Pattern]] = [
    ("history", re.compile("session"), re.compile(r"\bsessions?\b", _I)),
    ("history", re.compile("helper"),
     re.compile(r"\b(?:another|other|a|one|each|every|the)\s+helpers?\b"
                r"(?!\s+(?:functions?|methods?|modules?|class(?:es)?|scripts?|routines?)\b)", _I)),
    ("history", re.compile("helper"), re.compile(r"\bhelper(?:'s|s')|\bhelper\s+(?:sessions?|agents?)\b", _I)),
    ("history", re.compile("tracker"),
     re.compile(r"\b(?:our|the|an?|outside|external|issue|bug)\s+(?:issue\s+)?trackers?\b|\btracker's", _I)),
    ("history", re.compile("issue"), re.compile(r"\bissues?\s*#?\d+", _I)),
    ("history", re.compile(r"#\d"),
     re.compile(r"\(#\d+\)|\b(?:see|in|from|per|cf\.?|closes|fixes|fixed|resolves|resolved|refs?)\s+#\d+\b", _I)),
    ("history", re.compile("issue"), re.compile(r"\bissue(?:'s|s')", _I)),
    ("history", re.compile("issue"),
     re.compile(r"\b(?:the|this|that|an?|our|each)\s+issue\s+(?:asks?|asked|says|said|requires?|required|"
                r"wants?|wanted|specifie[sd]|targets?|lists?|listed|names?|named|calls\s+for|filed)\b", _I)),
    ("history", re.compile("issue|closing"),
     re.compile(r"\b(?:house|parent|closing|linked|open|filed)\s+issues?\b|\bclosing\s+note\b", _I)),
    ("machine path", re.compile(_MACHINE_DIRS.lower()), re.compile(r"(?<![\w.~$}/-])" + _MACHINE_DIRS + r"\b")),
    ("machine path", re.compile(r"users\\"), re.compile(r"\b[A-Za-z]:\\\\?Users\\", _I)),
]


def _is_code_name(line: str, start: int, end: int) -> bool:
    """Whether ``line[start:end]`` (a "session") is written as a Python name: an attribute or attribute access,
    a parameter annotated with a class (``session: pytest.Session``) or bare (``(session)``), or an
    assignment's target."""
    before, after = line[:start], line[end:]
    if before.endswith(".") or re.match(r"\.[A-Za-z_]", after):
        return True
    if re.match(r"\s*:\s*\"?(?:[A-Za-z_]\w*\.)*[A-Z]\w*(?:\[[^\]]*\])?\"?\s*(?:[,)=]|$)", after):
        return True
    if re.search(r"[(,]\s*$", before) and re.match(r"\s*[,)=]", after):
        return True
    return bool(re.match(r"\s*=(?!=)", after) and re.search(r"(?:^|[\s(,])$", before))


def _matches(text: str, code: bool) -> list[tuple[int, str, str]]:
    """(offset, kind, matched text) of each hit in ``text``, in order; words wrapped over a line break match."""
    hits, lower = [], text.lower()
    for kind, trigger, rx in PATTERNS:
        if not trigger.search(lower):
            continue
        for m in rx.finditer(text):
            if code and m.group().lower().startswith("session"):
                start = text.rfind("\n", 0, m.start()) + 1
                end = text.find("\n", m.end())
                line = text[start:len(text) if end < 0 else end]
                if _is_code_name(line, m.start() - start, m.end() - start):
                    continue
            hits.append((m.start(), kind, m.group()))
    return sorted(hits)


def line_hits(line: str, code: bool = False) -> list[tuple[str, str]]:
    """(kind, matched text) of each forbidden word or path in one line; ``code``: a "session" written as a
    Python name passes."""
    return [(kind, match) for _, kind, match in _matches(line, code)]


def text_hits(path: str, text: str) -> list[str]:
    """``path:line: kind 'match': line`` for each hit in the text of the file ``path`` (repository-relative);
    in a Python file a "session" written as a name passes."""
    code = Path(path).suffix in CODE_SUFFIXES
    lines = text.split("\n")
    out = []
    for offset, kind, match in _matches(text, code):
        n = text.count("\n", 0, offset) + 1
        out.append(f"{path}:{n}: {kind} {match!r}: {lines[n - 1].strip()[:160]}")
    return out


def project_files() -> list[str]:
    """The repository's files as git lists them (tracked, and untracked but not ignored), regular files only."""
    try:
        listed = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                                capture_output=True, check=True).stdout.decode().split("\0")
    except (OSError, subprocess.CalledProcessError) as exc:
        pytest.skip(f"not a git checkout, or no git: {exc}")
    return sorted({p for p in listed if p and (ROOT / p).is_file() and not (ROOT / p).is_symlink()})


def read_text(path: str) -> str | None:
    """The file's text, or None for a binary file (by extension or a NUL byte); raises for a text file that is
    not UTF-8."""
    if Path(path).suffix.lower() in BINARY:
        return None
    data = (ROOT / path).read_bytes()
    if b"\0" in data[:8192]:
        return None
    return data.decode("utf-8")


POSITIVES = [
    "Both trees have it (true since session 3).",
    "README mentions Session 7 and the session's changes.",
    "as in the last session, measured on this session's machine",
    "the sessions' diary of benchmarks",
    "Another helper rewrites the docs; the other helpers wait.",
    "A helper measured it; the helper's note",
    "cite our tracker",
    "about 10 s slower (issue 19, item 4).",
    "see issues 18 and 19",
    "fixed in Issue #12",
    "the loop was split (#27)",
    "see #27 for the plan",
    "the issue's 1 mm target",
    "as the issue asks, the README is short",
    "the house issue replaces the converter",
    "The closing note gives the length",
    '"command": "plan -o /work/notes/loose.yaml"',
    "cache in /root/.cache/numba",
    "checked out at /home/alice/ringshear",
    "see /Users/bob/src",
    "data on /mnt/data/runs and /scratch/x",
    r"C:\Users\bob\ringshear",
]
NEGATIVES = [
    "def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:",
    '    if hasattr(session.config, "workerinput") or not _tests:',
    "    args = [str(a) for a in session.config.invocation_params.args]",
    "def pytest_sessionstart(session):",
    "    session = make_session(config)",
    "The solver issues a warning when dt is too large.",
    "the issue is rounding: two sums in a different order",
    "no issues found; issue-free",
    "Helpers for engine tests: small scenes and hand-placed particles.",
    "the small dict helpers of the workflow; a helper function of the figures",
    "SLURM_LOG=/tmp/ringshear-slurm-up.log",
    "install -d /var/spool/slurmd /var/log/slurm /run/slurm",
    "make_fixtures.py --work /tmp/fx/work",
    "results/work/H0.01 and docs/home.md and $HOME/work and ${ROOT}/work",
    "https://github.com/home/work and ../work/x",
    "color: #333; item #2 of the list",
]


@pytest.mark.parametrize("line", POSITIVES)
def test_the_matcher_finds_history_words_and_machine_paths(line):
    assert line_hits(line), line
    assert line_hits(line, code=True), line          # prose in a code file fails as well


@pytest.mark.parametrize("line", NEGATIVES)
def test_the_matcher_passes_code_names_plain_english_and_scratch_paths(line):
    assert line_hits(line, code=True) == []


def test_code_names_pass_only_in_code_files():
    line = "def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:"
    assert [m for _, m in line_hits(line)] == ["session", "Session"]
    assert text_hits("tests/conftest.py", "x = 1\n" + line) == []
    assert text_hits("docs/x.md", "x = 1\n" + line)[0].startswith("docs/x.md:2: history 'session'")


def test_the_project_text_speaks_of_the_project_only():
    hits, not_utf8 = [], []
    files = project_files()
    for path in files:
        if path == SELF:
            continue
        try:
            text = read_text(path)
        except UnicodeDecodeError as exc:
            not_utf8.append(f"{path}: not UTF-8 ({exc})")
            continue
        if text is not None:
            hits += text_hits(path, text)
    assert len(files) > 100, "git listed too few files"
    assert not not_utf8 and not hits, "\n".join(not_utf8 + hits)


def test_a_file_reports_each_hit_with_its_line():
    text = "x = 1\nas another\nhelper did in a session (#4)\n"
    assert text_hits("a.md", text) == ["a.md:2: history 'another\\nhelper': as another",
                                       "a.md:3: history 'session': helper did in a session (#4)",
                                       "a.md:3: history '(#4)': helper did in a session (#4)"]
