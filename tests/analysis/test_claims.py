"""The claims of the paper: every row quotes its sentence, a claim's readings make one verdict, γ̇_c is a range."""
import math
import re
from pathlib import Path

import numpy as np
import pytest

from analysis import claims as CL, report_rows as RR, verdicts as V

PAPER_TEXT = Path(__file__).resolve().parents[2].parent / "shared" / "seed" / \
    "luding-effect-of-friction-on-wide-shear-bands.txt"


def _word_runs(piece: str, least: int = 4):
    """Runs of at least ``least`` consecutive plain words (a formula, a number or a Greek letter ends a run)."""
    runs, run = [], []
    for token in re.findall(r"[A-Za-z]+|[^A-Za-z\s,.;:'’\"“”()–-]+", piece):
        if token.isalpha() and token.isascii():
            run.append(token)
        else:
            runs.append(run)
            run = []
    runs.append(run)
    return [r for r in runs if len(r) >= least]


def test_every_quote_is_the_papers_own_words():
    """Each run of plain words of every quote (the pieces between the [...] markers) occurs in the paper's text,
    compared letter by letter: formulas are typeset differently in the text and end a run."""
    if not PAPER_TEXT.exists():
        pytest.skip("the paper's text is not beside the repository")
    paper = re.sub(r"[^a-z]", "", PAPER_TEXT.read_text().lower())
    checked = 0
    for key, claim in CL.CLAIMS.items():
        if not claim.counted:
            continue
        for piece in re.split(r"\[[^\]]*\]", claim.quote):
            for run in _word_runs(piece):
                assert "".join(run).lower() in paper, (key, " ".join(run))
                checked += 1
    assert checked >= len(CL.CLAIMS)


def test_every_reading_key_has_a_tolerance_and_every_claim_a_quote():
    for key in V.TOLERANCES:
        assert V.TOLERANCES[key].why
    for claim in CL.CLAIMS.values():
        assert claim.quote and claim.where and claim.scope in ("mu", "friction", "frictional")


@pytest.mark.parametrize("verdicts, expected", [
    (["agrees"], "agrees"),
    (["agrees", "inconclusive"], "agrees"),
    (["inconclusive", "agrees"], "inconclusive"),
    (["agrees", "disagrees"], CL.DEPENDS),
    (["disagrees", "inconclusive", "agrees"], CL.DEPENDS),
    (["not measured"], "not measured"),
    ([], "not measured"),
])
def test_a_claims_verdict_is_its_primary_readings_unless_another_contradicts_it(verdicts, expected):
    assert CL.claim_verdict(verdicts) == expected


@pytest.mark.parametrize("kind, bound, value, se, expected", [
    ("below", 30.0, 10.0, 5.0, "agrees"), ("below", 30.0, 25.0, 5.0, "inconclusive"),
    ("below", 30.0, 45.0, 5.0, "disagrees"), ("above", 0.5, 0.8, 0.1, "agrees"),
    ("above", 0.5, 0.3, 0.05, "disagrees"), ("sign", 0.0, -3.0, 1.0, "agrees"), ("sign", 0.0, 1.0, 1.0,
                                                                               "inconclusive"),
])
def test_bounds_and_signs(kind, bound, value, se, expected):
    tol = V.Tolerance(kind, bound, "test")
    excess, s = tol.excess(value, se, None)
    assert V.verdict(excess, s) == expected


def test_table_quotes_the_sentence_once_per_claim():
    rows = [RR.Row("a", "p", "v", "d", "t", "agrees", "tau_over_p"),
            RR.Row("b", "p", "v", "d", "t", "disagrees †", "tau_over_p"),
            RR.Row("c", "p", "v", "d", "t", "agrees", "g2")]
    lines = RR.table_lines(rows)
    assert lines[0].startswith("| the paper says | reading |")
    assert "Remarkably, the shear stress intensity" in lines[2] and lines[3].startswith("| ″ | b |")
    assert "g2 = 1.1" in lines[4]
    assert RR.claim_verdicts(rows) == [("tau_over_p", CL.DEPENDS), ("g2", "agrees")]


def _ensemble_with(per_seed: dict[str, list[float]]):
    import xarray as xr

    n = len(next(iter(per_seed.values())))
    data = {f"{k}_per_seed": (("seed",), np.asarray(v, float)) for k, v in per_seed.items()}
    return xr.Dataset(data, coords={"seed": np.arange(1, n + 1)}, attrs={"Omega_o": 2 * math.pi * 0.05})


def _gamma_row(per_seed):
    out = RR._Rows(0.0, {}, [], [], {})
    RR._gamma_dot_c_row(out, _ensemble_with(per_seed), out.add)
    (row,) = out.rows
    return row


def test_gamma_dot_c_is_a_range_with_a_verdict_only_where_criteria_and_seeds_agree():
    close = {"gamma_dot_c_paper_dev10": [0.015, 0.016, 0.017], "gamma_dot_c_paper_dev20": [0.02, 0.021, 0.019],
             "gamma_dot_c_paper_dev30": [0.025, 0.024, 0.026]}
    row = _gamma_row(close)
    assert row.verdict == "agrees" and row.value.startswith("0.016–0.025 over the criteria 0.1–0.3")
    split = dict(close, gamma_dot_c_paper_dev30=[0.002, 0.0021, 0.0019])    # the criterion decides
    row = _gamma_row(split)
    assert row.verdict == "inconclusive" and "the criterion decides" in row.deviation
    missing = dict(close, gamma_dot_c_paper_dev10=[0.015, math.nan, 0.017])  # a seed without an onset
    row = _gamma_row(missing)
    assert row.verdict == "inconclusive" and "1 of 3 seeds without an onset" in row.deviation
    assert "(n = 2 of 3)" in row.value


def test_seed_stat_of_a_derived_quantity():
    st = RR.seed_stat([1.0, 2.0, 3.0])
    assert (st.mean, st.n, st.across_seeds) == (2.0, 3, True)
    assert st.se == pytest.approx(1.0 / math.sqrt(3))
