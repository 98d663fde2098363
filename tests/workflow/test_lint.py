"""``snakemake --lint`` finds nothing in the workflow, with and without the default profile.

The lint parses the Snakefile and every included rule file (and validates the config, as any
snakemake call does) but runs no job: about 7 s each on a 2-core machine.
"""
from __future__ import annotations

import pytest

from conftest import ROOT, snakemake

pytestmark = pytest.mark.workflow

CLEAN = "Congratulations, your workflow is in a good condition!"


def lint_findings(proc) -> str:
    """The lint's complaints ('' when it found none): each starts with 'Lints for ...'."""
    text = proc.stdout + proc.stderr
    if proc.returncode == 0 and CLEAN in text and "Lints for" not in text:
        return ""
    return f"snakemake --lint exited {proc.returncode}:\n{text[-6000:]}"


@pytest.mark.parametrize("profile", [("--workflow-profile", "none"), ()], ids=["no-profile", "default-profile"])
def test_snakemake_lint_is_clean(profile):
    # in the project itself (the lint writes nothing but an empty .snakemake/log/), default config/config.yaml
    findings = lint_findings(snakemake(ROOT, "--lint", *profile, check=False))
    assert not findings, findings
