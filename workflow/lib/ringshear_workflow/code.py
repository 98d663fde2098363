"""Code hashes: which source files a rule's outputs depend on, by what they compute.

Contract: ``source_hash(root, *paths)`` hashes the names and the *normalised* contents of source
files (``normalised_source``: a Python module's syntax tree without docstrings and comments, a YAML
file's parsed data without comments); ``module_closure(root, module)`` lists a library module and
every project module it imports (read with ``ast``, nothing executed); ``rule_code_hash(root,
module, script)`` is a rule's ``params.code``. An edit that can change a result (one token of a
kernel) reruns the dependent jobs; a touch, a fresh clone, or an edit of a docstring or a comment
does not.
"""
from __future__ import annotations

import ast
import hashlib
import json
from pathlib import Path

import yaml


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


def normalised_source(path: Path) -> bytes:
    """What a source file computes, as bytes to hash.

    - ``.py``: the syntax tree without docstrings, string statements and comments (``_tree_text``);
    - ``.yaml``/``.yml``: the parsed data as canonical JSON (comments and layout dropped);
    - anything else: the raw bytes.
    A file that does not parse is hashed raw, so that it still counts as changed (its job fails later).
    """
    text = path.read_bytes()
    try:
        if path.suffix == ".py":
            return _tree_text(ast.parse(text, filename=str(path))).encode()
        if path.suffix in (".yaml", ".yml"):
            return json.dumps(yaml.safe_load(text), sort_keys=True, separators=(",", ":"), default=str).encode()
    except (SyntaxError, ValueError, yaml.YAMLError):
        pass
    return text


def source_hash(root: str | Path, *paths: str, patterns: tuple[str, ...] = ("*.py", "*.yaml")) -> str:
    """sha256 (16 hex digits) of the names and normalised contents (``normalised_source``) of source files.

    Each of ``paths`` is a file or a folder under ``root`` (searched recursively for ``patterns``);
    __pycache__ is skipped and a missing path counts as empty. A touch, a fresh clone, or an edit of
    a docstring or a comment gives the same hash; an edit of what the code computes a new one.
    """
    root = Path(root)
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
        digest.update(hashlib.sha256(normalised_source(path)).digest())
    return digest.hexdigest()[:16]


def module_closure(root: str | Path, module: str) -> list[str]:
    """Source files (relative to ``root``) of ``module`` and of every project module it imports, recursively.

    Project modules are those of the packages ``simcore`` and ``analysis``; imports are read with
    ``ast`` (absolute ``simcore.x`` / ``analysis.x`` and relative ``.x``), so nothing is executed. The
    YAML files beside each module reached (schemas read at run time) are included too.
    """
    root = Path(root)
    seen: set[str] = set()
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
        seen.add(name)
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = ".".join(name.split(".")[: -node.level] if path.name != "__init__.py" else
                                    name.split(".")[: len(name.split(".")) - node.level + 1])
                    target = f"{base}.{node.module}" if node.module else base
                else:
                    target = node.module or ""
                if target.split(".")[0] in ("simcore", "analysis"):
                    todo.append(target)
                    todo += [f"{target}.{a.name}" for a in node.names]  # "from pkg import module"
            elif isinstance(node, ast.Import):
                todo += [a.name for a in node.names if a.name.split(".")[0] in ("simcore", "analysis")]
    files = set()
    for name in seen:
        rel = Path(*name.split("."))
        py = rel.with_suffix(".py")
        files.add(str(py if (root / py).is_file() else rel / "__init__.py"))
        module_dir = root / (py if (root / py).is_file() else rel / "__init__.py").parent
        files |= {str(p.relative_to(root)) for p in module_dir.glob("*.yaml")}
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
