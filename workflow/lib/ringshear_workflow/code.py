"""Code hashes: which source files a rule's outputs depend on, by content.

Contract: ``source_hash(root, *paths)`` hashes the names and contents of source
files; ``module_closure(root, module)`` lists a library module and every project
module it imports (read with ``ast``, nothing executed); ``rule_code_hash(root,
module, script)`` is a rule's ``params.code``: an edit reruns the dependent jobs,
a touch or a fresh clone does not.
"""
from __future__ import annotations

import hashlib
from pathlib import Path


def source_hash(root: str | Path, *paths: str, patterns: tuple[str, ...] = ("*.py", "*.yaml")) -> str:
    """sha256 (16 hex digits) of the names and contents of source files under ``root``.

    Each of ``paths`` is a file or a folder (searched recursively for ``patterns``);
    __pycache__ is skipped and a missing path counts as empty. Depends on contents
    only: a touch or a fresh clone gives the same hash, an edit a new one.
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
        digest.update(hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()[:16]


def module_closure(root: str | Path, module: str) -> list[str]:
    """Source files (relative to ``root``) of ``module`` and of every project module it imports, recursively.

    Project modules are those of the packages ``simcore`` and ``analysis``; imports are read with
    ``ast`` (absolute ``simcore.x`` / ``analysis.x`` and relative ``.x``), so nothing is executed. The
    YAML files of each package reached (schemas read at run time) are included too.
    """
    import ast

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
        pkg_dir = root / name.split(".")[0]
        files |= {str(p.relative_to(root)) for p in pkg_dir.glob("*.yaml")}
    return sorted(files)


def rule_code_hash(root: str | Path, module: str, script: str) -> str:
    """Code a rule's outputs depend on, by content: the library module the rule's script calls, every
    project module that one imports (``module_closure``), and the script itself.

    ``module`` is a dotted name (``"analysis.fields"``); a bare package name (``"simcore"``) means the
    whole package. Used as ``params.code`` together with ``rerun-triggers`` without ``code`` (the
    profiles): Snakemake's own code trigger reruns on a mere touch of a script. An edit of a module a
    rule does not import (say ``analysis/accuracy/`` for the fields rule) reruns nothing of it.
    """
    paths = [module] if "." not in module else module_closure(root, module)
    return source_hash(root, *paths, f"workflow/scripts/{script}")
