"""Figures and report of Luding, 'The effect of friction on wide shear bands', built from the fixture of a real
tiny run (tests/data/report_fixture, made by tests/data/make_fixtures.py), and the report's verdicts following
the fixture's values across the tolerances."""
import csv
import hashlib
import re

import numpy as np
import pytest

from analysis import figure_style as FS, figures as F
from analysis import paper as P, paper_measures as M, report as R, report_rows as RR
from analysis import number_format as N, timings as T

from analysis.ensemble import ensemble_dataset

from .fixture_data import (FIXTURE, MANIFEST, REFERENCE, SCENES, bands_paths, benchmark_paths, ensemble_paths,
                           fields_paths, load, scaling_by_mu, scaling_paths, snapshot_paths)

VERDICTS = {"agrees", "disagrees", "inconclusive", "not measured"}


@pytest.fixture(autouse=True)
def low_dpi(monkeypatch):
    """Same drawing code, fewer pixels: keeps the suite fast (every figure reads analysis.figure_style.STYLE)."""
    monkeypatch.setattr(FS, "STYLE", dict(FS.STYLE, **{"figure.dpi": 40, "savefig.dpi": 40}))


@pytest.fixture(scope="module")
def ref_fields():
    return {mu: load(FIXTURE / name / "fields.nc", "fields") for mu, name in REFERENCE.items()}


@pytest.fixture(scope="module")
def ref_bands():
    return {mu: load(FIXTURE / name / "bands.nc", "bands") for mu, name in REFERENCE.items()}


@pytest.fixture(scope="module")
def scaling():
    return {mu: load(path, "scaling") for mu, path in scaling_by_mu().items()}


def verdict_of(rows, prefix: str) -> str:
    hits = [row for row in rows if row[0].startswith(prefix)]
    assert len(hits) == 1, (prefix, [row[0] for row in rows])
    return hits[0][5].removesuffix(" †")


# ----------------------------------------------------------------------------- the fixture itself

def test_fixture_is_small_complete_and_unchanged():
    files = {p.relative_to(FIXTURE).as_posix(): p for p in FIXTURE.rglob("*") if p.is_file()}
    assert sum(p.stat().st_size for p in files.values()) < 1.5e6
    assert set(MANIFEST["files"]) == set(files) - {"MANIFEST.json"}
    for rel, meta in MANIFEST["files"].items():   # regenerate with make_fixtures.py, never edit by hand
        assert hashlib.sha256(files[rel].read_bytes()).hexdigest() == meta["sha256"], rel
    assert set(REFERENCE) == {0.0, 0.4} and len(SCENES) == 6
    for name in SCENES:
        assert load(FIXTURE / name / "bands.nc", "bands").attrs["schema_name"] == "ringshear.bands"
    for path in snapshot_paths().values():
        snaps = load(path, "shear")
        assert snaps.sizes["time"] >= 2 and "fixture_reduction" in snaps.attrs


def test_reference_scenes_of_the_fixture_are_its_tallest_scenes():
    """The workflow passes every scene's fields; the fixture keeps only the reference scenes' fields, so the
    choice must come out the same from the bands alone (fill height nearest 0.037 m x R_o/0.110)."""
    bands = {n: load(p, "bands") for n, p in bands_paths().items()}
    assert M.reference_scenes({}, bands) == REFERENCE
    fields = {n: load(p, "fields") for n, p in fields_paths().items()}
    assert M.reference_scenes(fields, bands) == REFERENCE


# ----------------------------------------------------------------------------- figures

def test_every_figure_builds_from_the_fixture(tmp_path, ref_fields):
    done = F.make_figures(ensemble_paths(), scaling_paths(), snapshot_paths(), tmp_path)
    assert tuple(done) == F.WORKFLOW_FIGURES
    caps = {}
    for name, paths in done.items():
        assert [p.suffix for p in paths] == [".png", ".pdf", ".rst"], name
        assert all(p.stat().st_size > 0 for p in paths), name
        assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        caps[name] = paths[2].read_text()
        assert "Not drawn" not in caps[name], (name, caps[name])   # both mu drawn in every figure
    for mu, f in ref_fields.items():
        thr = P.band_threshold(f)
        bf = M.band_friction(f, thr)
        assert (f"μ = {mu:g}: μ_eff = {bf.mu_eff:.3g} ± {bf.mu_eff_se:.2g} from {bf.n_cells} cells"
                in caps["fig4_stress"])
        ws = M.paper_window_stats(f)
        assert f"μ = {mu:g}: {ws.n_cells} cells, window ×{ws.scale:.3g}, g2 = {ws.g2:.3f}" in caps["fig2_fabric"]
        assert f"μ = {mu:g}: {M.mobile_count(f)} mobile particles" in caps["fig1_snapshots"]
    for name in ("fig2_fabric", "fig3_strain_rate", "fig4_stress", "fig5_stress_ratio", "fig6_viscosity"):
        assert "averaged cell by cell over the seeds" in caps[name] and "1 seed [1]" in caps[name], name
    for mu, s in ((float(g.removeprefix("mu")), load(p, "scaling")) for g, p in scaling_paths().items()):
        assert f"prefactor a = {float(s['prefactor']):.3g} [" in caps["fig7_scaling"]
        assert f"μ = {mu:g}: β with a free prefactor = {float(s['beta_free']):.3g} [" in caps["fig7_scaling"]


# ----------------------------------------------------------------------------- report

@pytest.fixture(scope="module")
def report_text(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "report.md"
    first = load(next(iter(fields_paths().values())), "fields")
    md, html = R.write_report(out, ensemble_paths(), scaling_by_mu(), [], R.config_summary_from(first),
                              benchmarks=benchmark_paths())
    return md.read_text(), html.read_text()


def _tables(text):
    """Rows (as cell lists) of the claim tables: those with the seven-column header."""
    rows, inside = [], False
    for line in text.splitlines():
        if line.startswith("| the paper says | reading |"):
            inside = True
            continue
        if inside and line.startswith("|---"):
            continue
        if inside and line.startswith("| "):
            rows.append([c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]])
        else:
            inside = False
    return rows


def test_report_first_line_says_reduced_scale(report_text):
    md, _ = report_text
    assert md.splitlines()[0].startswith("# ringshear: reduced-scale reproduction")
    assert "**Seeds per (H, μ): 1**" in md
    assert "N mobile (reference ensembles) | " + str(max(M.mobile_count(load(p, "fields"))
                                                      for p in fields_paths().values())) in md


def test_report_table_has_tolerance_and_verdict_in_every_row(report_text):
    md, html = report_text
    rows = _tables(md)
    assert len(rows) == 36 + 36 + 10                        # the readings of μ = 0, μ = 0.4 and the friction rows
    for row in rows:
        assert len(row) == 7, row
        assert row[0], row                                  # the paper's sentence, or ″ below its first reading
        assert row[5], row                                  # a tolerance in every row
        assert RR.bare_verdict(row[6]) in VERDICTS, row
    names = [row[1] for row in rows]
    for prefix in ("γ̇_c, onset of the \\|τ\\|/p plateau", "slope of ln(\\|τ\\|/γ̇) against ln p",
                   "exponent of I at fixed p", "slope of ln(\\|τ\\|/γ̇) against ln I"):
        hits = [row for row in rows if row[1].startswith(prefix)]
        assert len(hits) == 2, (prefix, names)              # one per mu
        assert all(RR.bare_verdict(row[6]) != "not measured" for row in hits)   # the fixture has a band
    assert "<table>" in html and "tolerance</th>" in html


def test_report_numbers_are_the_fixture_s(report_text, ref_fields):
    md, _ = report_text
    for f in ref_fields.values():
        thr = P.band_threshold(f)
        vp, vp_se, n = M.viscosity_pressure_exponent(f, thr)
        assert (f"against ln p over the band | 1 (∝ p) | {vp:.3g} ± {vp_se:.2g} (n = 1: within-run SE"
                .replace("|τ|", "\\|τ\\|") in md)
        vj = M.viscosity_joint(f, thr)
        assert f"| {vj.I_exponent:.3g} ± {vj.I_exponent_se:.2g} (n = 1: within-run SE" in md
        po = M.plateau_onset(f)
        plateau_rows = [line for line in md.splitlines() if "| median \\|τ\\|/p of the interior cells" in line]
        assert any(f"| {po.plateau:.3g}" in line for line in plateau_rows), plateau_rows


def test_report_header_has_the_wall_time_of_every_stage(report_text):
    md, _ = report_text
    expected = {}
    for path in benchmark_paths():
        with open(path) as fh:
            row = next(csv.DictReader(fh, delimiter="\t"))
        stage = path.parent.name
        n, total, longest = expected.get(stage, (0, 0.0, 0.0))
        expected[stage] = (n + 1, total + float(row["s"]), max(longest, float(row["s"])))
    assert set(expected) == {"prepare", "shear", "fields", "bands", "scaling", "figures"}   # the fixture's run
    lines = {line.split("|")[1].strip(): line for line in md.splitlines() if line.startswith("| ")}
    for stage, (n, total, longest) in expected.items():
        cells = [c.strip() for c in lines[stage].split("|")[1:-1]]
        assert cells[1] == str(n) and cells[2] == N.fmt_duration(total), cells
        assert cells[3] == N.fmt_duration(longest), cells
    assert N.fmt_duration(sum(t for _, t, _ in expected.values())) in lines["all stages"]


def test_missing_benchmark_files_are_named_not_hidden(tmp_path):
    paths = benchmark_paths() + [tmp_path / "benchmarks" / "shear" / "H9_mu9.tsv"]
    timing = {t.stage: t for t in T.stage_timings(paths)}
    assert timing["shear"].n_jobs == 7 and timing["shear"].n_missing == 1
    assert "| shear | 7 (1 not recorded) |" in "\n".join(T.timing_lines(paths))


# ----------------------------------------------------------------------------- verdicts move with the values

def _rows(mu, fields=None, bands=None, scaling=None):
    """The report's rows of mu from a one-seed ensemble of the (moved) fields and bands of the reference scene."""
    ens = None
    if fields is not None or bands is not None:
        b = bands if bands is not None else load(FIXTURE / REFERENCE[mu] / "bands.nc", "bands")
        ens = ensemble_dataset([b], [fields])
    return RR.report_rows(mu, ens, scaling, {})


@pytest.mark.parametrize("mu", [0.0, 0.4])
def test_tau_over_p_verdict_changes_when_the_band_stress_leaves_the_tolerance(ref_fields, mu):
    f = ref_fields[mu]
    paper = P.PAPER[mu]["tau_over_p"]
    bf = M.band_friction(f, P.band_threshold(f))
    on = f.copy(deep=True)
    on["tau"] = f["tau"] * (paper / bf.tau_over_p)        # band mean exactly the paper's 0.14 / 0.33
    assert verdict_of(_rows(mu, on), "mean |τ|/p over the band") == "agrees"
    off = f.copy(deep=True)
    off["tau"] = on["tau"] * 1.5                          # 50 % above: far outside the 10 % tolerance
    for prefix in ("mean |τ|/p over the band", "μ_eff of |τ| = μ_eff p"):
        assert verdict_of(_rows(mu, off), prefix) == "disagrees", prefix


def test_g2_verdict_changes_with_the_fabric(ref_fields):
    f = ref_fields[0.4]
    g2 = M.paper_window_stats(f).g2
    on = f.copy(deep=True)
    on["trF"] = f["trF"] * (1.1 / g2)
    assert verdict_of(_rows(0.4, on), "g2") == "agrees"
    on["trF"] = on["trF"] * 1.3
    assert verdict_of(_rows(0.4, on), "g2") == "disagrees"


@pytest.mark.parametrize("variable, prefix, target", [("p", "slope of ln(|τ|/γ̇) against ln p", 1.0),
                                                      ("I", "exponent of I at fixed p", -1.0),
                                                      ("I", "slope of ln(|τ|/γ̇) against ln I", -1.0)])
def test_viscosity_exponent_verdicts_change_with_the_slope(ref_fields, variable, prefix, target):
    """The fixture's own scatter (SE ~ 0.1) leaves these rows inconclusive at best; on the fixture's cells with
    |τ|/γ̇ made an exact power law of p (or I) the verdict agrees at the paper's exponent and disagrees 0.6 off."""
    f = ref_fields[0.0]
    thr = P.band_threshold(f)
    slope_fn = M.viscosity_pressure_exponent if variable == "p" else M.viscosity_exponent
    assert verdict_of(_rows(0.0, f), prefix) in VERDICTS - {"not measured"}
    out = {}
    for exponent in (target, target + 0.6):
        moved = f.copy(deep=True)
        moved["tau"] = 1e-3 * f["gamma_dot"] * f[variable] ** exponent
        slope, se, n = slope_fn(moved, thr)
        assert slope == pytest.approx(exponent, abs=1e-9) and se < 1e-6 and n > 10
        out[exponent] = verdict_of(_rows(0.0, moved), prefix)
    assert out == {target: "agrees", target + 0.6: "disagrees"}


@pytest.mark.parametrize("mu", [0.0, 0.4])
def test_gamma_dot_c_verdict_follows_the_onset_of_the_plateau(ref_fields, mu):
    """|τ|/p made to rise linearly up to g* and stay constant above (times f_o/0.01 s-1): the measured γ̇_c
    follows g*; within a factor 2 of the paper's 0.02 s-1 it agrees, at 3 times it does not."""
    f = ref_fields[mu]
    s = P.rate_scale(f)
    out = {}
    for g_star in (0.04, 0.1):
        moved = f.copy(deep=True)
        moved["tau"] = 0.3 * f["p"] * np.minimum(1.0, f["gamma_dot"] / (g_star * s))
        po = M.plateau_onset(moved)
        assert 0.5 * g_star <= po.gamma_dot_c_paper <= g_star
        assert po.plateau == pytest.approx(0.3)
        out[g_star] = verdict_of(_rows(mu, moved), "γ̇_c")
    assert out == {0.04: "agrees", 0.1: "disagrees"}


def _claim_verdict(rows, claim: str, reading: int = 0) -> str:
    """The verdict of reading ``reading`` (0: the primary) of ``claim`` among ``rows``."""
    return RR.bare_verdict([row for row in rows if row.claim == claim][reading][5])


def test_band_shape_and_scaling_verdicts_change(ref_bands, scaling):
    b = ref_bands[0.0].copy(deep=True)
    assert int(b["surface_usable"]) == 1
    b["surface_A"] = b["surface_A"] * 0 + 0.51
    assert verdict_of(_rows(0.0, bands=b), "A of eq. (2)") == "agrees"
    b["surface_A"] = b["surface_A"] * 0 + 0.60
    assert verdict_of(_rows(0.0, bands=b), "A of eq. (2)") == "disagrees"
    s = scaling[0.0].copy(deep=True)
    s["beta_free"], s["beta_free_se"] = s["beta_free"] * 0 + 2.5, s["beta_free_se"] * 0 + 0.05
    assert _claim_verdict(_rows(0.0, scaling=s), "experimental_law") == "agrees"
    s["beta_free"] = s["beta_free"] * 0 + 3.5
    assert _claim_verdict(_rows(0.0, scaling=s), "experimental_law") == "disagrees"
    s["agreement_above_bin"] = s["agreement_above_bin"] * 0 + 0.82
    s["agreement_above_bin_se"] = s["agreement_above_bin_se"] * 0 + 1e-3
    assert _claim_verdict(_rows(0.0, scaling=s), "prefactor", 2) == "agrees"
    s["agreement_above_bin_se"] = s["agreement_above_bin_se"] * 0 + 0.05
    assert _claim_verdict(_rows(0.0, scaling=s), "prefactor", 2) == "inconclusive"
    s["agreement_above_bin"] = s["agreement_above_bin"] * 0 + 0.5
    s["agreement_above_bin_se"] = s["agreement_above_bin_se"] * 0 + 1e-3
    assert _claim_verdict(_rows(0.0, scaling=s), "prefactor", 2) == "disagrees"
    s["prefactor"], s["prefactor_se"] = s["prefactor"] * 0 + 0.82, s["prefactor_se"] * 0 + 0.01
    rows = _rows(0.0, scaling=s)
    assert _claim_verdict(rows, "prefactor") == "agrees"                 # the paper's 80 %
    assert _claim_verdict(rows, "experiment_prefactor") == "disagrees"   # not the experimental law's 1
    s["prefactor_se"] = s["prefactor_se"] * 0 + 0.03                     # 2 SE reach past the edge of ± 0.05
    assert _claim_verdict(_rows(0.0, scaling=s), "prefactor") == "inconclusive"


def test_friction_findings_follow_the_widths_and_centres(ref_bands):
    """'With friction narrower and further inward': the sign of W(0.4) - W(0) (and of R_c) beyond 2 SE."""
    w0 = float(ref_bands[0.0]["surface_W"])
    r0 = float(ref_bands[0.0]["surface_R_c"])
    verdicts = {}
    for factor in (0.7, 1.3):
        b4 = ref_bands[0.4].copy(deep=True)
        b4["surface_W"] = b4["surface_W"] * 0 + factor * w0
        b4["surface_R_c"] = b4["surface_R_c"] * 0 + r0 - (1 - factor) * 0.01
        rows = RR.friction_rows({0.0: ensemble_dataset([ref_bands[0.0]], [None]),
                                 0.4: ensemble_dataset([b4], [None])})
        rows = [next(row for row in rows if row.claim == claim) for claim in ("narrower", "inward")]
        verdicts[factor] = [row[5] for row in rows]
        assert all(row[4] == "sign" for row in rows)
    assert verdicts == {0.7: ["agrees", "agrees"], 1.3: ["disagrees", "disagrees"]}
