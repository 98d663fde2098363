"""Code hashes: which source files a rule's outputs depend on, by what they compute.

Contract: ``source_hash(root, *paths)`` hashes the names and the *normalised* contents of source
files (``normalised_source``: a Python module's syntax tree without docstrings and comments, a YAML
file's parsed data without comments); ``module_closure(root, module)`` lists a library module and
every project module it imports (read with ``ast``, nothing executed); ``rule_code_hash(root,
module, script)`` is a rule's ``params.code``. An edit that can change a result (one token of a
kernel) reruns the dependent jobs; a touch, a fresh clone, or an edit of a docstring or a comment
does not. Each file's digest and imports are kept by the sha256 of its bytes in
``.snakemake/ringshear-code-digests.json`` (``DIGEST_CACHE``), so that parsing the DAG does not parse
every module again; an entry cannot go stale, and a missing or unreadable cache only costs time.
"""
from __future__ import annotations

import ast
import hashlib
import json
import os
import sys
from pathlib import Path

import yaml


#: what a cached digest was made with: the layout of ``_tree_text`` and the grammar that parsed the tree
NORMALISER = f"tree-1-py{sys.version_info[0]}.{sys.version_info[1]}"
#: the digests of earlier parses, by the sha256 of a file's bytes (so an entry can never be stale), under
#: the project's .snakemake/: a parse of the DAG reads each unchanged file's digest instead of its syntax tree
DIGEST_CACHE = Path(".snakemake") / "ringshear-code-digests.json"
PROJECT_PACKAGES = ("simcore", "analysis")


def _is_docstring(node: ast.AST) -> bool:
    """A statement that is a bare string literal: a docstring, or a string used as a comment; it computes nothing."""
    return isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and isinstance(node.value.value, str)


def _tree_text(node) -> str:
    """A syntax tree written out field by field: node types, field names and constants, no line numbers.

    Written here rather than with ``ast.dump``, whose layout changed between Python versions (3.13 drops
    empty fields), so that the hash is the same on every supported Python whose grammar gives the same tree.
    """
    if isinstance(node, ast.AST):
        fields = ",".join(f"{name}={_tree_text(value)}" for name, value in ast.iter_fields(node)
                          if name != "type_comment")
        return f"{type(node).__name__}({fields})"
    if isinstance(node, list):
        return "[" + ",".join(_tree_text(item) for item in node if not _is_docstring(item)) + "]"
    return repr(node)


def _imports(tree: ast.AST) -> list[list]:
    """The import statements of a module as data: [level, module or None, [names]] (``import a.b``: level -1)."""
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            out.append([node.level, node.module, [a.name for a in node.names]])
        elif isinstance(node, ast.Import):
            out.append([-1, None, [a.name for a in node.names]])
    return out


def normalised_source(path: Path) -> bytes:
    """What a source file computes, as bytes to hash.

    - ``.py``: the syntax tree without docstrings, string statements and comments (``_tree_text``);
    - ``.yaml``/``.yml``: the parsed data as canonical JSON (comments and layout dropped);
    - anything else: the raw bytes.
    A file that does not parse is hashed raw, so that it still counts as changed (its job fails later).
    """
    return _normalised(path.read_bytes(), path)


def _normalised(text: bytes, path: Path) -> bytes:
    try:
        if path.suffix == ".py":
            return _tree_text(ast.parse(text, filename=str(path))).encode()
        if path.suffix in (".yaml", ".yml"):
            return json.dumps(yaml.safe_load(text), sort_keys=True, separators=(",", ":"), default=str).encode()
    except (SyntaxError, ValueError, yaml.YAMLError):
        pass
    return text


class _Digests:
    """Per project root: file bytes' sha256 -> {"digest": sha256 of the normalised source, "imports": ...}."""

    _by_root: dict[Path, "_Digests"] = {}

    def __init__(self, root: Path):
        self.path = root / DIGEST_CACHE
        self.entries: dict[str, dict] = {}
        self.used: set[str] = set()
        self.dirty = False
        try:
            data = json.loads(self.path.read_text())
            if data.get("normaliser") == NORMALISER:
                self.entries = data["entries"]
        except (OSError, ValueError, KeyError, AttributeError):
            pass

    @classmethod
    def of(cls, root: Path) -> "_Digests":
        root = root.resolve()
        if root not in cls._by_root:
            cls._by_root[root] = cls(root)
        return cls._by_root[root]

    def facts(self, path: Path) -> dict:
        raw = path.read_bytes()
        key = hashlib.sha256(raw).hexdigest()
        self.used.add(key)
        entry = self.entries.get(key)
        if entry is None:
            entry = {"digest": hashlib.sha256(_normalised(raw, path)).hexdigest(), "imports": []}
            if path.suffix == ".py":
                try:
                    entry["imports"] = _imports(ast.parse(raw, filename=str(path)))
                except (SyntaxError, ValueError):
                    pass
            self.entries[key] = entry
            self.dirty = True
        return entry

    def save(self) -> None:
        """Write the cache whole (atomically; a read-only checkout just keeps it in memory)."""
        if not self.dirty:
            return
        if len(self.entries) > 4 * len(self.used) + 200:  # old versions of the files: keep what is in use
            self.entries = {k: v for k, v in self.entries.items() if k in self.used}
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            tmp = self.path.with_name(f"{self.path.name}.{os.getpid()}.tmp")
            tmp.write_text(json.dumps({"normaliser": NORMALISER, "entries": self.entries}))
            os.replace(tmp, self.path)
            self.dirty = False
        except OSError:
            pass


def source_hash(root: str | Path, *paths: str, patterns: tuple[str, ...] = ("*.py", "*.yaml")) -> str:
    """sha256 (16 hex digits) of the names and normalised contents (``normalised_source``) of source files.

    Each of ``paths`` is a file or a folder under ``root`` (searched recursively for ``patterns``);
    __pycache__ is skipped and a missing path counts as empty. A touch, a fresh clone, or an edit of
    a docstring or a comment gives the same hash; an edit of what the code computes a new one.
    """
    root = Path(root)
    cache = _Digests.of(root)
    files: set[Path] = set()
    for rel in paths:
        base = root / rel
        if base.is_file():
            files.add(base)
        elif base.is_dir():
            files |= {p for pat in patterns for p in base.rglob(pat) if "__pycache__" not in p.parts}
    digest = hashlib.sha256()
    for path in sorted(files):
        digest.update(path.relative_to(root).as_posix().encode() + b"\0")
        digest.update(bytes.fromhex(cache.facts(path)["digest"]))
    cache.save()
    return digest.hexdigest()[:16]


def module_closure(root: str | Path, module: str) -> list[str]:
    """Source files (relative to ``root``) of ``module`` and of every project module it imports, recursively.

    Project modules are those of the packages ``simcore`` and ``analysis``; imports are read with
    ``ast`` (absolute ``simcore.x`` / ``analysis.x`` and relative ``.x``), so nothing is executed. The
    YAML files beside each module reached (schemas read at run time) are included too.
    """
    root = Path(root)
    cache = _Digests.of(root)
    seen: dict[str, Path] = {}
    todo = [module]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        rel = Path(*name.split("."))
        path = root / rel.with_suffix(".py")
        if not path.is_file():
            path = root / rel / "__init__.py"
        if not path.is_file():
            continue
        seen[name] = path
        for level, target_module, names in cache.facts(path)["imports"]:
            if level == -1:  # import a.b
                todo += [n for n in names if n.split(".")[0] in PROJECT_PACKAGES]
                continue
            if level:
                parts = name.split(".")
                base = ".".join(parts[:-level] if path.name != "__init__.py" else parts[:len(parts) - level + 1])
                target = f"{base}.{target_module}" if target_module else base
            else:
                target = target_module or ""
            if target.split(".")[0] in PROJECT_PACKAGES:
                todo.append(target)
                todo += [f"{target}.{n}" for n in names]  # "from pkg import module"
    cache.save()
    files = set()
    for path in seen.values():
        files.add(path.relative_to(root).as_posix())
        files |= {p.relative_to(root).as_posix() for p in path.parent.glob("*.yaml")}
    return sorted(files)


def rule_code_hash(root: str | Path, module: str, script: str) -> str:
    """Code a rule's outputs depend on, by content: the library module the rule's script calls, every
    project module that one imports (``module_closure``), and the script itself.

    ``module`` is a dotted name (``"analysis.fields"``); a bare package name (``"simcore"``) means the
    whole package. Used as ``params.code`` together with ``rerun-triggers`` without ``code`` (the
    profiles): Snakemake's own code trigger reruns on a mere touch of a script. An edit of a module a
    rule does not import (say ``analysis/study/`` for the fields rule) reruns nothing of it.
    """
    paths = [module] if "." not in module else module_closure(root, module)
    return source_hash(root, *paths, f"workflow/scripts/{script}")
