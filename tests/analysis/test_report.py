"""Report numbers of Luding, 'The effect of friction on wide shear bands', recovered from synthetic outputs."""
import math
import re
from pathlib import Path

import numpy as np
import pytest

from analysis import claims as CL, report as R, report_rows as RR
from analysis import number_format as N, paper_measures as M, report_sections as RS, timings as T, verdicts as V

from analysis.ensemble import ensemble_dataset

from .figure_data import make_bands, make_ensemble, make_fields, make_scaling

ROOT = Path(__file__).resolve().parents[2]


def test_band_friction_tau_over_p_0_3_gives_psi_17_46_degrees():
    bf = M.band_friction(make_fields(tau_over_p=0.3), 0.02)
    assert bf.n_cells > 10
    assert bf.tau_over_p == pytest.approx(0.3, abs=1e-12)
    assert bf.psi_deg == pytest.approx(17.4576, abs=1e-3)
    assert bf.mu_eff == pytest.approx(0.3, abs=1e-12)


def test_band_friction_uses_only_cells_above_threshold():
    ds = make_fields(tau_over_p=0.14)
    tau = ds["tau"].values.copy()
    tau[ds["gamma_dot"].values <= 0.02] = 0.9 * ds["p"].values[ds["gamma_dot"].values <= 0.02]
    ds["tau"] = (("r", "z"), tau)
    bf = M.band_friction(ds, 0.02)
    assert bf.tau_over_p == pytest.approx(0.14, abs=1e-12)
    assert bf.psi_deg == pytest.approx(math.degrees(math.asin(0.14)), abs=1e-9)  # paper: about 8 degrees


def test_window_stats_recover_g2_and_ranges():
    ds = make_fields(g2=1.1)
    ws = M.paper_window_stats(ds)
    assert ws.g2 == pytest.approx(1.1, rel=1e-12)
    assert ws.scale == pytest.approx(1.0)
    sel = M.window_mask(ds)
    assert ws.n_cells == int(sel.sum()) > 0
    assert ws.nu_min == pytest.approx(float(ds["nu"].values[sel].min()))
    assert ws.C_max == pytest.approx(float(ds["C"].values[sel].max()))


def test_window_is_scaled_with_R_o():
    ds = make_fields()
    ds.attrs["R_o"] = 0.055
    m = M.window_mask(ds)
    r = ds["r"].values[m.any(axis=1)]
    assert r.min() >= 0.015 and r.max() <= 0.05


def test_window_stays_7_mm_below_the_local_free_surface():
    ds = make_fields()
    r, z = ds["r"].values, ds["z"].values
    assert z.max() > 0.03  # the synthetic grid reaches above the paper's window top
    full = M.window_mask(ds)
    surface = np.full(r.size, 0.025)
    surface[r > 0.06] = 0.020  # lower surface further out, as where the band dilates
    ds["surface_height"] = ("r", surface)
    m = M.window_mask(ds)
    assert (m <= full).all() and m.sum() < full.sum()
    top = np.array([z[row].max() if row.any() else np.nan for row in m])
    inner, outer = (r >= 0.03) & (r <= 0.06), (r > 0.06) & (r <= 0.10)
    assert np.nanmax(top[inner]) <= 0.018 + 1e-12 and np.nanmax(top[outer]) <= 0.013 + 1e-12
    dz = z[1] - z[0]
    assert np.nanmax(top[inner]) > 0.018 - dz - 1e-12  # nothing more than the 7 mm is cut


def test_window_keeps_10_mm_from_a_larger_inner_cylinder():
    ds = make_fields()
    r = ds["r"].values
    assert M.window_mask(ds)[r < 0.03].sum() == 0
    ds.attrs["R_i"] = 0.0314
    m = M.window_mask(ds)
    assert m[r < 0.0414].sum() == 0 and m[(r >= 0.0414) & (r <= 0.10)].any()


def test_fit_through_origin_se_and_nan():
    k, se, n = M.fit_through_origin([1, 2, 3, np.nan], [2, 4, 6, 1])
    assert (k, se, n) == (2.0, 0.0, 3)
    assert math.isnan(M.fit_through_origin([np.nan], [np.nan])[0])


def test_viscosity_exponent_of_a_power_law():
    ds = make_fields()
    I = ds["I"].values
    ds["tau"] = (("r", "z"), 3.0 * ds["gamma_dot"].values * I ** -1.0)
    slope, se, n = M.viscosity_exponent(ds, 0.02)
    assert slope == pytest.approx(-1.0, abs=1e-9) and n > 3


def test_band_shape_and_height():
    bs = M.band_shape(make_bands(A=0.51, B=0.49))
    assert (bs.A, bs.B, bs.n_usable_z, bs.surface_usable) == (0.51, 0.49, 5, True)
    H, _ = M.measured_height(make_fields(fill_height=0.039))
    assert H == pytest.approx(0.039)


def test_all_nan_inputs_give_nan_not_errors():
    f, b = make_fields(all_nan=True), make_bands(all_nan=True)
    assert math.isnan(M.band_friction(f).psi_deg)
    assert M.paper_window_stats(f).n_cells == 0
    assert math.isnan(M.band_shape(b).A)
    rows = RR.report_rows(0.4, make_ensemble(all_nan=True, seeds=(1,)), make_scaling(all_nan=True))
    assert any("not measured" in row[3] for row in rows)
    assert all(row[5] == "not measured" for row in rows)      # no verdict without a number
    assert math.isnan(M.plateau_onset(f).gamma_dot_c)


def test_reduced_scale_notes_and_daggers():
    small = {"geometry": {"R_i": 0.01, "R_s": 0.03, "R_o": 0.04}, "N": 1395, "duration": 0.5, "f_o": 0.2,
             "dt": 5e-6, "wedge_angle_deg": 90.0}
    kinds = V.reduction_kinds(small)
    assert set(kinds) == {"geometry", "N", "duration", "rate"}
    assert V.reduced_scale_notes({"geometry": {"R_o": 0.110}, "N": 34518, "duration": 60, "f_o": 0.01}) == []
    assert V.not_comparable("prefactor", {"geometry"}) and not V.not_comparable("g2", {"geometry"})
    ens = make_ensemble(seeds=(1,))
    rows = RR.report_rows(0.4, ens, make_scaling(), {"geometry": {"R_o": 0.04}})
    assert all(row[5].endswith("†") for row in rows if row.claim in ("prefactor", "experimental_law"))
    assert not any(row[5].endswith("†") for row in rows if row.claim == "g2")
    rows = RR.report_rows(0.4, ens, None, {"f_o": 0.1})
    rate_rows = ("γ̇_c", "slope of ln(|τ|/γ̇) against ln", "exponent of I at fixed p", "exponent of p at fixed I",
                 "median slope along the columns", "|rank corr. of |τ|/p with I|")
    assert all(row[5].endswith("†") == row[0].startswith(rate_rows) for row in rows)


def test_scaling_rows_beta_and_agreement():
    """On the exact law (a = 1): β with a free prefactor agrees with 5/2 and a with the experimental law; the paper's
    own reading (a ≈ 0.9 at μ = 0.4, 90 % agreement) then disagrees, and the friction's prefactor row follows the
    sign of a(0.4) − a(0)."""
    heights = (0.02, 0.025, 0.03, 0.035, 0.04, 0.045)
    rows = RR.report_rows(0.4, None, make_scaling(beta=2.5, heights=heights, seeds=(1, 2, 3), se_fraction=1e-3))
    by = {row[0].split(",")[0]: row for row in rows}
    beta_row = next(row for row in rows if row.claim == "experimental_law")
    assert beta_row[2].startswith("2.5") and "with a fixed at 1: 2.5" in beta_row[2]
    assert beta_row[5] == "agrees"
    law = next(row for row in rows if row.claim == "experiment_prefactor")
    assert law[2].startswith("1 [95 % CI") and "(n = 3" in law[2] and law[5] == "agrees"
    paper = [row for row in rows if row.claim == "prefactor"]
    assert [row[1] for row in paper][:2] == ["≈ 0.9 (“90 % agreement”)", "≈ 0.9"]
    assert paper[0][5] == "disagrees"                       # a = 1 is not the paper's 0.9
    agreement = paper[2]
    assert agreement[2].startswith("100") and "H = 25, 30, 35, 40, 45 mm" in agreement[0]
    assert agreement[5] == "disagrees"
    assert by                                               # every row has a reading
    steep = make_scaling(0.4, beta=2.4, heights=heights, seeds=(1, 2, 3), se_fraction=1e-3)  # a(0.4) > a(0)
    e0, e4 = make_ensemble(0.0, seeds=(1, 2)), make_ensemble(0.4, seeds=(1, 2))
    flat = make_scaling(0.0, heights=heights, seeds=(1, 2, 3), se_fraction=1e-3)
    rows = RR.friction_rows({0.0: e0, 0.4: e4}, {0.0: flat, 0.4: steep})
    (row,) = [r for r in rows if r[0].startswith("a(0.4) − a(0)")]
    assert row[5] == "agrees" and row.claim == "inward"


def test_write_report_markdown_and_html(tmp_path):
    ens = {"H0.037_mu0": make_ensemble(0.0, W=0.014, R_c=0.072, fields_kw={"tau_over_p": 0.14}, seeds=(1, 2)),
           "H0.037_mu0.4": make_ensemble(0.4, fields_kw={"tau_over_p": 0.3}, seeds=(1, 2))}
    scaling = {0.0: make_scaling(0.0, beta=2.2), 0.4: make_scaling(0.4)}
    fig = tmp_path / "fig2.png"
    fig.write_bytes(b"png")
    fig.with_suffix(".rst").write_text("caption of fig 2")
    md, html = R.write_report(tmp_path / "report.md", ens, scaling, [fig],
                              {"geometry": {"R_i": 0.0147, "R_s": 0.085, "R_o": 0.110}, "N": 34518,
                               "duration": 60.0, "f_o": 0.01, "dt": 1e-5, "wedge_angle_deg": 90})
    text = md.read_text()
    assert "17.5" in text and "8.05" in text          # psi of 0.3 and of 0.14
    assert "every row is comparable" in text and "†" not in text
    assert "caption of fig 2" in text and "![fig2](fig2.png)" in text
    assert "| ″ | W(0.4) − W(0), surface, equal particle number | < 0 |" not in text   # its own claim, quoted
    assert "*“The shear band with friction moves inwards slightly more rapidly and is also somewhat narrower. [Fig. " \
        "1:] with friction the shear band is narrower than without.”* (Fig. 3; Fig. 1) | W(0.4) − W(0), surface, " \
        "equal particle number | < 0 |" in text
    assert text.splitlines()[0] == "# ringshear: reproduction of Luding, “The effect of friction on wide shear bands”"
    g2_row = next(line for line in text.splitlines()          # μ = 0's claim row, not the findings' summary row
                  if "| g2 = trF/(νC), least squares through 0" in line and "| ≈ 1.1 |" in line)
    assert "| ≈ 1.1 | 1.1 ± " in g2_row and "(n = 2) |" in g2_row and "no SE count" in g2_row
    assert g2_row.endswith("| ± 10 % | agrees |")
    assert re.search(r"\*\*\d+ claims \(each claim once per μ", text)
    assert "## Statements of the paper that no row tests" in text and "## Convergence" in text
    assert "**Seeds per (H, μ): 2** (packing seeds 1, 2)" in text
    shift = next(line for line in text.splitlines() if line.startswith("| 0.037 | 72 ± "))
    assert "| -2 ± " in shift and shift.endswith("| 2, 2 |")                   # friction shift of R_c at each H
    assert "<table>" in html.read_text()


def test_write_report_missing_mu(tmp_path):
    md, _ = R.write_report(tmp_path / "r.md", {"H0.039_mu0.4": make_ensemble(0.4, seeds=(1,))}, {}, [], None)
    assert "No ringshear output for μ = 0" in md.read_text()


def test_plateau_onset_follows_a_kink_in_tau_over_p():
    """|τ|/p = 0.3 min(1, γ̇/g*): the plateau is 0.3 and γ̇_c (median of a class within 20 % of it) lies between
    g*/2 and g*; constant |τ|/p: every class passes and γ̇_c is an upper bound."""
    ds = make_fields(nr=60, nz=20)
    gd = ds["gamma_dot"].values
    for g_star in (0.01, 0.03):
        ds["tau"] = (("r", "z"), 0.3 * ds["p"].values * np.minimum(1.0, gd / g_star))
        po = M.plateau_onset(ds)
        assert po.plateau == pytest.approx(0.3)
        assert 0.5 * g_star <= po.gamma_dot_c <= g_star and not po.bound
        assert po.gamma_dot_c_paper == po.gamma_dot_c           # the paper's f_o: no rescaling
    ds["tau"] = (("r", "z"), 0.3 * ds["p"].values)
    po = M.plateau_onset(ds)
    assert po.bound and po.gamma_dot_c <= np.sort(gd.ravel())[M.MIN_CLASS_CELLS - 1] * 2
    ds["gamma_dot"] = ds["gamma_dot"] * 0 + 0.05              # no cell at the plateau's 0.08 s-1
    assert math.isnan(M.plateau_onset(ds).gamma_dot_c)


def test_plateau_onset_scales_with_the_driving():
    ds = make_fields(nr=60, nz=20)
    ds["tau"] = (("r", "z"), 0.3 * ds["p"].values * np.minimum(1.0, ds["gamma_dot"].values / 0.03))
    base = M.plateau_onset(ds)
    fast = ds.copy()
    fast["gamma_dot"] = ds["gamma_dot"] * 10
    fast.attrs["Omega_o"] = ds.attrs["Omega_o"] * 10
    po = M.plateau_onset(fast)
    assert po.gamma_dot_c == pytest.approx(10 * base.gamma_dot_c) and po.gamma_dot_c_paper == pytest.approx(
        base.gamma_dot_c)


def test_viscosity_pressure_exponent_of_a_power_law():
    ds = make_fields()
    ds["tau"] = (("r", "z"), 2.0 * ds["gamma_dot"].values * ds["p"].values ** 1.3)
    slope, se, n = M.viscosity_pressure_exponent(ds, 0.02)
    assert slope == pytest.approx(1.3, abs=1e-9) and se < 1e-9 and n > 3


@pytest.mark.parametrize("tol, value, se, paper, expected", [
    (V.Tolerance("rel", 0.1, ""), 1.25, 0.0, 1.1, "disagrees"),
    (V.Tolerance("rel", 0.1, ""), 1.15, 0.01, 1.1, "agrees"),
    (V.Tolerance("rel", 0.1, ""), 1.2, 0.01, 1.1, "inconclusive"),     # 0.1 off, tolerance 0.11: within 2 SE
    (V.Tolerance("abs", 0.25, ""), -1.5, 0.1, -1.0, "disagrees"),
    (V.Tolerance("factor", 2.0, ""), 0.039, 0.0, 0.02, "agrees"),
    (V.Tolerance("factor", 2.0, ""), 0.0099, 0.0, 0.02, "disagrees"),
    (V.Tolerance("range", 0.25, ""), (0.63, 0.69), 0.0, (0.64, 0.68), "agrees"),
    (V.Tolerance("range", 0.25, ""), (0.50, 0.69), 0.0, (0.64, 0.68), "disagrees"),
    (V.Tolerance("sign", 0.0, ""), -0.002, 0.0005, None, "agrees"),
    (V.Tolerance("sign", 0.0, ""), 0.0002, 0.0005, None, "inconclusive"),
])
def test_verdict_rule(tol, value, se, paper, expected):
    assert V.verdict(*tol.excess(value, se, paper)) == expected


def test_every_row_key_has_a_tolerance():
    rows = RR.report_rows(0.4, make_ensemble(seeds=(1,)), make_scaling(), {})
    assert len(rows) == 36 and all(row[4] for row in rows) and all(row.claim in CL.CLAIMS for row in rows)
    assert V.TOLERANCES["gamma_dot_c"].text() == "× or ÷ 2" and V.TOLERANCES["agreement"].text() == "± 5 points"


def test_read_benchmark_means_repeats_and_reads_NA(tmp_path):
    head = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
    one = tmp_path / "shear" / "a.tsv"
    one.parent.mkdir()
    one.write_text(head + "10.00\t0:00:10\t100.0\t1\t1\t1\t0\t0\t90\t9.0\n"
                   + "20.00\t0:00:20\t300.0\t1\t1\t1\t0\t0\t90\t19.0\n")
    fast = tmp_path / "shear" / "b.tsv"
    fast.write_text(head + "0.50\t0:00:00\tNA\tNA\tNA\tNA\tNA\tNA\tNA\tNA\n")
    assert T.read_benchmark(one) == {"s": 15.0, "cpu_time": 14.0, "max_rss": 200.0}
    rec = T.read_benchmark(fast)
    assert rec["s"] == 0.5 and math.isnan(rec["cpu_time"]) and math.isnan(rec["max_rss"])
    assert T.read_benchmark(tmp_path / "missing.tsv") is None
    (t,) = T.stage_timings([one, fast, tmp_path / "shear" / "c.tsv"])
    assert (t.stage, t.n_jobs, t.n_missing, t.wall_s, t.max_wall_s, t.max_rss_mb) == ("shear", 3, 1, 15.5, 15.0,
                                                                                        200.0)
    assert math.isnan(t.cpu_s)                                # one job without a CPU record: no sum
    assert N.fmt_duration(1598.3) == "26 min 38 s" and N.fmt_duration(7300) == "2 h 01 min"


def test_joint_viscosity_fit_recovers_the_I_exponent_at_fixed_p():
    """Cells with ln p and ln I correlated (r = -0.65) and |tau|/gamma_dot = k I^-0.85 p^0.5 (noise 0.05): the joint
    fit recovers -0.85 within its SE, the one-variable slope against ln I absorbs 0.5 x (-0.65) and is biased."""
    rng = np.random.default_rng(3)
    ds = make_fields(nr=30, nz=14)
    shape = ds["p"].shape
    lp = rng.standard_normal(shape)
    li = -3.0 - 0.65 * lp + math.sqrt(1 - 0.65 ** 2) * rng.standard_normal(shape)
    ds["p"] = (("r", "z"), 500.0 * np.exp(lp))
    ds["I"] = (("r", "z"), np.exp(li))
    ds["gamma_dot"] = ds["gamma_dot"] * 0 + 0.05
    visc = 2.0 * ds["I"].values ** -0.85 * ds["p"].values ** 0.5 * np.exp(0.05 * rng.standard_normal(shape))
    ds["tau"] = (("r", "z"), visc * 0.05)
    vj = M.viscosity_joint(ds, 0.02)
    assert vj.n_cells == int(M.interior_mask(ds).sum()) and vj.corr_logI_logp == pytest.approx(-0.65, abs=0.06)
    assert abs(vj.I_exponent + 0.85) < 3 * vj.I_exponent_se and vj.I_exponent_se < 0.01
    assert abs(vj.p_exponent - 0.5) < 3 * vj.p_exponent_se
    slope, _, _ = M.viscosity_exponent(ds, 0.02)
    assert slope == pytest.approx(-0.85 + 0.5 * -0.65, abs=0.08) and abs(slope + 0.85) > 0.2   # cov/var = -0.65


def test_row_flips_from_agrees_to_inconclusive_when_the_across_seed_se_grows():
    """|τ|/p of three seeds around the paper's 0.33 (tolerance ± 0.033): a spread of 0.002 agrees; a spread of
    0.04 gives an across-seed SE of 0.023, 2 SE > 0.033, inconclusive, and the row is listed with the seeds that
    would resolve it, n' = ceil(3 (2 SE / 0.033)^2)."""
    def rows(spread, unresolved=None):
        fields = [make_fields(0.4, tau_over_p=0.33 + spread * k, packing_seed=s) for k, s in ((-1, 1), (0, 2), (1, 3))]
        bands = [make_bands(0.4, packing_seed=s, z=fields[0]["z"].values) for s in (1, 2, 3)]
        ens = ensemble_dataset(bands, fields)
        out = [row for row in RR.report_rows(0.4, ens, None, {}, unresolved) if row[0].startswith("mean |τ|/p")]
        return out[0], ens

    row, _ = rows(0.002)
    assert row[5] == "agrees" and "(n = 3)" in row[2]
    unresolved = []
    row, ens = rows(0.04, unresolved)
    se = float(ens["tau_over_p_se"])
    assert se == pytest.approx(0.04 / math.sqrt(3), rel=1e-6) and row[5] == "inconclusive"
    (item,) = [u for u in unresolved if u[1].startswith("mean |τ|/p")]
    assert item[2] == 3 and item[3] == math.ceil(3 * (2 * se / (0.1 * 0.33)) ** 2)
    single = [r for r in RR.report_rows(0.4, make_ensemble(seeds=(1,), fields_kw={"tau_over_p": 0.33}), None, {})
              if r[0].startswith("mean |τ|/p")]
    assert "within-run SE, understates the scatter" in single[0][2]


def test_seeds_to_resolve_is_capped_and_refuses_the_edge():
    from analysis.verdicts import SEEDS_ESTIMATE_LIMIT, seeds_to_resolve

    assert seeds_to_resolve(0.05, 0.05, 3) == 12  # ceil(3 (2 x 0.05 / 0.05)^2)
    assert seeds_to_resolve(0.0044, 0.11, 3) == SEEDS_ESTIMATE_LIMIT + 1  # thousands: reported as "more than"
    assert seeds_to_resolve(4.4e-16, 0.56, 3) is None  # on the edge to rounding: no estimate
    assert seeds_to_resolve(0.1, 0.05, 1) is None  # one seed has no across-seed scatter


def _benchmark(path, wall_s):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
                    f"{wall_s:.2f}\t0:00:10\t100.0\t1\t1\t1\t0\t0\t90\t9.0\n")
    return path


def _total_row(lines):
    (row,) = [line for line in lines if line.startswith("| all stages |")]
    return [c.strip() for c in row.split("|")[1:-1]]


def test_stage_table_counts_every_job_as_snakemake_does(tmp_path):
    """Snakemake counts every job of the DAG: those with a benchmark file, the report job (whose benchmark the
    workflow's report cannot read while it writes it) and the target rule all (no code, no benchmark)."""
    paths = [_benchmark(tmp_path / stage / f"{stage}{i}.tsv", 10.0)
             for stage, n in (("prepare", 2), ("shear", 2), ("figures", 1)) for i in range(n)]
    lines = RS.stage_table_lines(paths)                    # as the workflow's report job sees them
    assert _total_row(lines)[1:3] == ["7", N.fmt_duration(50.0)]   # 5 recorded + the report job + all
    assert any(line.startswith("| report | 1 (this job") for line in lines)
    assert any(line.startswith(f"| `{RS.TARGET_RULE}`") for line in lines)
    paths.append(_benchmark(tmp_path / "report" / "report.tsv", 5.0))
    lines = RS.stage_table_lines(paths)                    # as a rebuild sees them: the report job recorded
    assert _total_row(lines)[1:3] == ["7", N.fmt_duration(55.0)]
    assert [line for line in lines if line.startswith("| report |")] == [
        f"| report | 1 | {N.fmt_duration(5.0)} | {N.fmt_duration(5.0)} | 9.0 s | 100 |"]
    assert RS.stage_table_lines([]) == []


def _run_records():
    import json

    return {p.parent.parent.name: json.loads(p.read_text()) for p in (ROOT / "reports").glob("*/data/run.json")}


def test_every_committed_run_record_is_a_whole_run_or_its_scenes():
    """A campaign's run.json records the whole run (its jobs); the paper-scale report's, each scene's cost."""
    records = _run_records()
    assert records and all("jobs" in r or "scenes" in r for r in records.values()), records.keys()


@pytest.mark.parametrize("name", sorted(n for n, r in _run_records().items() if "jobs" in r))
def test_the_committed_reports_stage_table_counts_the_jobs_of_their_run_record(name):
    from analysis.rebuild import data_files

    record = _run_records()[name]
    benchmarks = data_files(ROOT / "reports" / name)[2]
    assert _total_row(RS.stage_table_lines(benchmarks))[1] == str(record["jobs"])
