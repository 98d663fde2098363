"""Reproduction report: the paper's numbers next to the ones ringshear measures.

Contract: ``write_report`` lays out, as one Markdown table per friction
coefficient (and a plain HTML copy), quantity | paper | ringshear (± SE) |
deviation | tolerance | verdict, under a header with the run's configuration,
scenes and stage wall times. The pieces live one concept per module:
``analysis.paper_measures`` measures the paper's quantities from the fields,
bands and scaling files (each with a standard error; the paper's values are
its ``PAPER``), ``analysis.verdicts`` judges each against the paper under its
tolerance, ``analysis.timings`` reads the Snakemake benchmark files. Nothing
here reads a simulation result that was not passed in.
"""
from __future__ import annotations
from __future__ import annotations

import html
import math
import re
from pathlib import Path

import numpy as np
import xarray as xr


from .scaling import AGREEMENT_DEFINITION, BETA_EXPERIMENT
from .paper_measures import (
    GAMMA_DOT_BAND, PAPER, PAPER_MU, PAPER_N_MOBILE, PLATEAU_ONSET_DEFINITION, band_friction, band_shape,
    fill_height_of, measured_height, mu_of, open_output, paper_window_stats, plateau_onset,
    rate_scale, reference_scenes, scene_of, viscosity_exponent, viscosity_pressure_exponent,
)
from .timings import timing_lines
from .verdicts import (
    VERDICT_RULE, fmt_number, fmt_pm, deviation, judge, not_comparable, range_agreement, reduced_scale_notes,
    reduction_kinds, tolerance_notes,
)


# ----------------------------------------------------------------------------- report


Row = tuple[str, str, str, str, str, str]  # quantity, paper, ringshear ± SE, deviation, tolerance, verdict
TABLE_HEADER = ("quantity", "paper", "ringshear (± SE)", "deviation", "tolerance", "verdict")


def report_rows(mu: float, fields: xr.Dataset | None, bands: xr.Dataset | None,
                scaling: xr.Dataset | None, config_summary: dict | None = None) -> list[Row]:
    """Rows (quantity, paper, ringshear ± SE, deviation, tolerance, verdict) for one friction coefficient;
    tolerances of TOLERANCES, verdicts of ``verdict``; a trailing † on the verdict marks a number that the reduced
    scale of the run (``reduced_scale_notes``) makes not comparable."""
    paper = PAPER.get(float(mu), PAPER[0.4 if mu > 0.2 else 0.0])
    kinds = reduction_kinds(config_summary)
    rows: list[Row] = []

    def add(key, q, p, v, dev, value, se, ref, tol_key=None):
        tol, ver = judge(tol_key or key, value, se, ref)
        rows.append((q, p, v, dev, tol, ver + (" †" if not_comparable(key, kinds) else "")))

    if fields is not None:
        ws = paper_window_stats(fields)
        win = f" (window ×{ws.scale:.3g}, {ws.n_cells} cells)"
        add("nu", "ν range" + win, f"{paper['nu'][0]}–{paper['nu'][1]}",
            f"{fmt_number(ws.nu_min)}–{fmt_number(ws.nu_max)} (cell SE ~{fmt_number(ws.nu_se, 2)})",
            range_agreement(ws.nu_min, ws.nu_max, *paper["nu"]), (ws.nu_min, ws.nu_max), ws.nu_se, paper["nu"])
        add("C", "C range" + win, f"{paper['C'][0]}–{paper['C'][1]}",
            f"{fmt_number(ws.C_min)}–{fmt_number(ws.C_max)} (cell SE ~{fmt_number(ws.C_se, 2)})",
            range_agreement(ws.C_min, ws.C_max, *paper["C"]), (ws.C_min, ws.C_max), ws.C_se, paper["C"])
        add("g2", "g2 = trF/(νC), fit through 0", f"≈ {paper['g2']}", fmt_pm(ws.g2, ws.g2_se),
            deviation(ws.g2, ws.g2_se, paper["g2"]), ws.g2, ws.g2_se, paper["g2"])
        s = rate_scale(fields)
        po = plateau_onset(fields)
        g_run = f"run: {fmt_number(po.gamma_dot_c)} s-1; " if s != 1 else ""
        add("gamma_dot_c", "γ̇_c, onset of the |τ|/p plateau / s-1" + (" (÷ f_o/0.01 s-1)" if s != 1 else ""),
            f"≈ {GAMMA_DOT_BAND}",
            ("≤ " if po.bound else "") + fmt_pm(po.gamma_dot_c_paper, po.gamma_dot_c_paper * po.se_log)
            + f" ({g_run}plateau |τ|/p = {fmt_number(po.plateau)} from {po.n_plateau} cells)",
            deviation(po.gamma_dot_c_paper, po.gamma_dot_c_paper * po.se_log, GAMMA_DOT_BAND)
            + ("; upper bound: the plateau reaches the slowest class" if po.bound else ""),
            po.gamma_dot_c_paper, po.se_log, GAMMA_DOT_BAND)
        thr = GAMMA_DOT_BAND * s
        bf = band_friction(fields, thr)
        band = f" (γ̇ > {thr:.3g} s-1, {bf.n_cells} cells)"
        add("tau_over_p", "|τ|/p in the band" + band, f"≈ {paper['tau_over_p']}",
            fmt_pm(bf.tau_over_p, bf.tau_over_p_se),
            deviation(bf.tau_over_p, bf.tau_over_p_se, paper["tau_over_p"]), bf.tau_over_p, bf.tau_over_p_se,
            paper["tau_over_p"])
        add("psi", "ψ = arcsin(|τ|/p) / °", f"≈ {paper['psi_deg']:g}", fmt_pm(bf.psi_deg, bf.psi_deg_se),
            deviation(bf.psi_deg, bf.psi_deg_se, paper["psi_deg"]), bf.psi_deg, bf.psi_deg_se, paper["psi_deg"])
        add("mu_eff", "μ_eff, |τ| = μ_eff p fit (Fig. 4)", f"{paper['tau_over_p']}", fmt_pm(bf.mu_eff, bf.mu_eff_se),
            deviation(bf.mu_eff, bf.mu_eff_se, paper["tau_over_p"]), bf.mu_eff, bf.mu_eff_se, paper["tau_over_p"])
        ve, ve_se, n = viscosity_exponent(fields, thr)
        add("viscosity", f"exponent of |τ|/γ̇ against I in the band ({n} cells)", "≈ −1 (∝ I^-1)", fmt_pm(ve, ve_se),
            deviation(ve, ve_se, paper["viscosity_exponent"]), ve, ve_se, paper["viscosity_exponent"])
        vp, vp_se, n = viscosity_pressure_exponent(fields, thr)
        add("viscosity_p", f"exponent of |τ|/γ̇ against p in the band ({n} cells)", "1 (∝ p)", fmt_pm(vp, vp_se),
            deviation(vp, vp_se, paper["viscosity_p_exponent"]), vp, vp_se, paper["viscosity_p_exponent"])
    if bands is not None:
        bs = band_shape(bands)
        note = "" if bs.surface_usable else " (surface fit not usable)"
        for name, v, se in (("A", bs.A, bs.A_se), ("B", bs.B, bs.B_se)):
            # an unusable surface fit (band at a wall, not converged) shows its numbers but gets no verdict
            add(name, f"{name} of eq. (2), surface{note}", "0.51 ± 0.01", fmt_pm(v, se), deviation(v, se, 0.51, 0.01),
                v if bs.surface_usable else math.nan, se, paper[name][0])
        worst = max((bs.A_median_z, bs.B_median_z), key=lambda x: abs(x - paper["A"][0]) if np.isfinite(x) else -1)
        add("AB", "A, B median over usable heights", "0.51 ± 0.01",
            f"{fmt_number(bs.A_median_z)}, {fmt_number(bs.B_median_z)} ({bs.n_usable_z} heights)",
            deviation(worst, math.nan, paper["A"][0]) + " (the farther of the two)", worst, math.nan, paper["A"][0])
    if fields is not None or bands is not None:
        H, H_se = measured_height(fields, bands)
        add("H", "H measured", f"{paper['H']} m", fmt_pm(H, H_se) + " m", deviation(H, H_se, paper["H"]), H, H_se,
            paper["H"])
    if scaling is not None:
        beta, lo, hi = (float(scaling[k]) for k in ("beta", "beta_ci_low", "beta_ci_high"))
        beta_se = float(scaling["beta_se"]) if "beta_se" in scaling else math.nan
        inside = ("5/2 inside the 95 % CI" if lo <= BETA_EXPERIMENT <= hi else "5/2 outside the 95 % CI") \
            if np.isfinite(lo) and np.isfinite(hi) else "CI n/a"
        n_used = int(scaling["n_used"]) if "n_used" in scaling else 0
        n_H = int(scaling.sizes.get("H", n_used))
        add("beta", f"β of (R_s−R_c)/R_s = (H/R_s)^β ({n_used} of {n_H} heights)", "5/2 (experiment)",
            f"{fmt_number(beta)} [95 % CI {fmt_number(lo)}, {fmt_number(hi)}]",
            inside if np.isfinite(beta) else "not measured",
            beta, beta_se, paper["beta"])
        a, alo, ahi = (float(scaling[k]) for k in ("alpha", "alpha_ci_low", "alpha_ci_high"))
        a_se = float(scaling["alpha_se"]) if "alpha_se" in scaling else math.nan
        add("alpha", "α of W ∝ H^α", "≈ 1 (almost linear)",
            f"{fmt_number(a)} [95 % CI {fmt_number(alo)}, {fmt_number(ahi)}]",
            deviation(a, a_se, paper["alpha"]), a, a_se, paper["alpha"])
        ag = float(scaling["agreement"])
        add("agreement", "agreement with (H/R_s)^(5/2)", f"{paper['agreement'] * 100:.0f} %",
            "n/a" if not np.isfinite(ag) else f"{ag * 100:.0f} %",
            "not measured" if not np.isfinite(ag) else f"{(ag - paper['agreement']) * 100:+.0f} points",
            ag, math.nan, paper["agreement"])
    return rows


def _table(rows) -> list[str]:
    out = ["| " + " | ".join(TABLE_HEADER) + " |", "|" + "---|" * len(TABLE_HEADER)]
    out += ["| " + " | ".join(c.replace("|", "\\|") for c in row) + " |" for row in rows]
    return out


def _qualitative_rows(ref_bands: dict[float, xr.Dataset]) -> list[Row]:
    """'Frictional band narrower and further inward' from the surface fits of the two reference scenes:
    the difference (μ = 0.4 minus μ = 0) must be negative; its SE combines the fits' SEs."""
    b0, b4 = ref_bands.get(0.0), ref_bands.get(0.4)
    if b0 is None or b4 is None:
        return []
    rows = []
    for key, name, what in (("narrower", "W", "band with friction narrower (surface W)"),
                            ("inward", "R_c", "band with friction further inward (surface R_c)")):
        v0, v4 = float(b0[f"surface_{name}"]), float(b4[f"surface_{name}"])
        se = math.hypot(*(float(b[f"surface_{name}_se"]) if f"surface_{name}_se" in b else math.nan
                          for b in (b0, b4)))
        diff = v4 - v0
        tol, ver = judge(key, diff, se, None)
        rows.append((what, "yes", f"{name}(0.4) = {fmt_number(v4)} m, {name}(0) = {fmt_number(v0)} m",
                     "not measured" if not np.isfinite(diff) else f"{name}(0.4) − {name}(0) = {fmt_pm(diff, se)} m",
                     tol, ver))
    return rows


def config_summary_from(ds: xr.Dataset) -> dict:
    """A config summary (geometry, wedge, duration, dt, f_o; N if stored) from a dataset's scene attribute."""
    s = scene_of(ds)
    g = s.get("geometry", {})
    out = {"geometry": {k: g[k] for k in ("R_i", "R_s", "R_o") if k in g}}
    if "wedge_angle_deg" in g:
        out["wedge_angle_deg"] = g["wedge_angle_deg"]
    for key, (sec, name) in {"duration": ("shear", "duration"), "f_o": ("shear", "f_o"),
                             "dt": ("numerics", "dt"), "N": ("filling", "n_mobile")}.items():
        value = s.get(sec, {}).get(name)
        if value is not None:
            out[key] = value
    if "n_mobile" in ds.attrs:
        out["N"] = int(ds.attrs["n_mobile"])
    return out


def mobile_count(fields: xr.Dataset | None) -> int | None:
    """Mobile particles of a run from its fields: attribute ``n_mobile``, else the sum over the grid of the mean
    particle count per cell (every mobile particle lies on the grid, kernel rows sum to 1); None if unknown."""
    if fields is None:
        return None
    if "n_mobile" in fields.attrs:
        return int(fields.attrs["n_mobile"])
    if "n_particles" not in fields:
        return None
    total = float(np.nansum(fields["n_particles"].values))
    return int(round(total)) if total > 0 else None


def _scene_lines(fields: dict, bands: dict, refs: dict[float, str]) -> list[str]:
    """Table of the scenes: mu, configured and measured fill height, mobile particles, role."""
    names = sorted(set(fields) | set(bands), key=lambda n: (mu_of((fields.get(n) or bands.get(n))),
                                                            fill_height_of((fields.get(n) or bands.get(n)))))
    if not names:
        return []
    out = ["| scene | μ | H set / m | H measured / m | N mobile | used for |", "|---|---|---|---|---|---|"]
    for n in names:
        f, b = fields.get(n), bands.get(n)
        ds = f if f is not None else b
        H, _ = measured_height(f, b)
        N = mobile_count(f)
        role = "tables, Figs. 1–6, scaling" if n in refs.values() else "scaling"
        out.append(f"| {n} | {mu_of(ds):g} | {fmt_number(fill_height_of(ds))} | {fmt_number(H)} | "
                   f"{N if N is not None else 'n/a'} | {role} |")
    return out


def _averaging(fields: dict, refs: dict[float, str]) -> str:
    """'t = a–b s, n snapshots' of the reference scenes' fields (their window_start/end, n_snapshots attributes)."""
    parts = []
    for name in dict.fromkeys(refs.values()):
        f = fields.get(name)
        if f is not None and "window_start" in f.attrs:
            parts.append(f"{float(f.attrs['window_start']):.3g}–{float(f.attrs['window_end']):.3g} "
                         f"({int(f.attrs.get('n_snapshots', 0))} snapshots)")
    parts = list(dict.fromkeys(parts))
    return "; ".join(parts) if parts else "n/a"


def _verdict_counts(rows) -> str:
    counts: dict[str, int] = {}
    for row in rows:
        key = row[-1].removesuffix(" †")
        counts[key] = counts.get(key, 0) + 1
    plural = {"agrees": "agree", "disagrees": "disagree", "inconclusive": "inconclusive",
              "not measured": "not measured"}
    daggers = sum(row[-1].endswith("†") for row in rows)
    text = ", ".join(f"{counts[k]} {k if counts[k] == 1 else v}" for k, v in plural.items() if counts.get(k))
    return text + (f"; {daggers} of them marked † (not comparable at this scale)" if daggers else "")


def write_report(out_md, fields_by_scene: dict, bands_by_scene: dict, scaling_by_mu: dict,
                 figure_paths, config_summary: dict | None = None, benchmarks=None) -> tuple[Path, Path]:
    """Write the reproduction report ``out_md`` (Markdown) and ``out_md`` with suffix .html.

    ``fields_by_scene``/``bands_by_scene``: scene name -> ringshear.fields / .bands (Dataset or path);
    ``scaling_by_mu``: mu -> ringshear.scaling; ``figure_paths``: PNG paths to show; ``config_summary``:
    see ``reduced_scale_notes`` (N is filled in from the reference scenes' fields when absent);
    ``benchmarks``: Snakemake benchmark files results/benchmarks/<stage>/<job>.tsv (``stage_timings``).
    The numbers of figs. 2–6 come from the reference scene of each mu (``reference_scenes``).
    Returns (markdown path, html path).
    """
    out_md = Path(out_md)
    fields = {k: open_output(v, "fields") for k, v in (fields_by_scene or {}).items()}
    bands = {k: open_output(v, "bands") for k, v in (bands_by_scene or {}).items()}
    scaling = {float(k): open_output(v, "scaling") for k, v in (scaling_by_mu or {}).items()}
    refs = reference_scenes(fields, bands)
    c = dict(config_summary or {})
    ref_counts = [mobile_count(fields.get(name)) for name in refs.values()]
    if "N" not in c and any(n is not None for n in ref_counts):
        c["N"] = max(n for n in ref_counts if n is not None)
    notes = reduced_scale_notes(c)

    sections, all_rows = [], []
    mus = sorted(set(refs) | set(scaling) | set(PAPER_MU))
    for mu in mus:
        scene = refs.get(mu)
        f = fields.get(scene) if scene else None
        b = bands.get(scene) if scene else None
        s = scaling.get(mu)
        lines = [f"## μ = {mu:g}" + (f" (reference scene {scene})" if scene else ""), ""]
        if f is None and b is None and s is None:
            sections += lines + [f"No ringshear output for μ = {mu:g}: nothing to compare.", ""]
            continue
        rows = report_rows(mu, f, b, s, c)
        all_rows += rows
        lines += _table(rows) + [""]
        if s is not None and "H" in s.coords:
            excl = [f"H = {float(h):.4g} m: {str(r)}" for h, r, u in zip(s["H"].values, s["reason"].values,
                                                                         s["used"].values, strict=True) if not u]
            if excl:
                lines += ["Heights excluded from the scaling fits:", ""] + [f"- {e}" for e in excl] + [""]
        sections += lines
    qual = _qualitative_rows({mu: bands.get(name) for mu, name in refs.items() if bands.get(name) is not None})
    if qual:
        all_rows += qual
        sections += ["## Friction: qualitative findings", ""] + _table(qual) + [""]

    title = "reduced-scale reproduction" if notes else "reproduction"
    lines = [f"# ringshear: {title} of Luding, “The effect of friction on wide shear bands”", ""]
    if notes:
        lines += ["**This run is reduced-scale**: every number below is indicative; rows marked † are not "
                  "comparable with the paper (reasons below).", ""]
    geom = ", ".join(fmt_number(c.get("geometry", {}).get(k, math.nan)) for k in ("R_i", "R_s", "R_o"))
    lines += ["## Run configuration", "", "| setting | this run | paper |", "|---|---|---|",
              f"| geometry R_i, R_s, R_o / m | {geom} | 0.0147, 0.085, 0.110 |",
              f"| wedge / ° | {c.get('wedge_angle_deg', 'n/a')} | 90 |",
              f"| N mobile (reference scenes) | {c.get('N', 'n/a')} | {PAPER_N_MOBILE} |",
              f"| duration / s | {c.get('duration', 'n/a')} | > 50 |",
              f"| averaging window / s | {_averaging(fields, refs)} | larger times, typically 40–60 snapshots |",
              f"| dt / s | {c.get('dt', 'n/a')} | n/a |",
              f"| f_o / s-1 | {c.get('f_o', 'n/a')} | 0.01 |", ""]
    scenes = _scene_lines(fields, bands, refs)
    if scenes:
        lines += ["Scenes:", ""] + scenes + [""]
    timing = timing_lines(benchmarks)
    if timing:
        lines += ["Wall time of every stage, from the Snakemake benchmark files of the jobs that made these results "
                  "(results/benchmarks/<stage>/; a job shorter than Snakemake's sampling interval has no CPU or "
                  "memory record; the report job's own time is not known while it is written):", ""]
        lines += timing + [""]
    if notes:
        lines += ["Why this run is not comparable with the paper in every row (rows marked †):", ""]
        lines += [f"- {n}" for n in notes] + [""]
    else:
        lines += ["The run is at the paper's scale; every row is comparable.", ""]
    lines += ["Window of Fig. 2: 0.03 ≤ r ≤ 0.10 m, 0.005 ≤ z ≤ 0.030 m times R_o/0.110, and at least 7 mm "
              "(times R_o/0.110) below the local free surface and 10 mm from the inner cylinder (the paper's "
              "window ends 7 mm below its surface and 10 mm from its outer wall); "
              "band: γ̇ > 0.02 s-1 times f_o/0.01 s-1 (the paper's γ̇_c; γ̇ is the tensor norm of eq. (3)). "
              "SE of cell means treats cells as independent.",
              "", f"Definition of the measured {PLATEAU_ONSET_DEFINITION}.",
              "", f"Agreement definition (analysis/scaling.py): {AGREEMENT_DEFINITION}.", "",
              f"Verdicts ({VERDICT_RULE}); tolerances:", ""]
    lines += [f"- {t}" for t in tolerance_notes()] + [""]
    if all_rows:
        lines += [f"Verdicts over all rows: {_verdict_counts(all_rows)}.", ""]
    lines += sections
    figs = [Path(p) for p in (figure_paths or [])]
    if figs:
        lines += ["## Figures", ""]
        for p in figs:
            rel = _relative(p, out_md.parent)
            lines += [f"![{p.stem}]({rel})", ""]
            cap = p.with_suffix(".rst")
            if cap.exists():
                lines += [cap.read_text().strip().replace("\\|", "|"), ""]  # the .rst escapes bars
    out_md.parent.mkdir(parents=True, exist_ok=True)
    out_md.write_text("\n".join(lines) + "\n")
    out_html = out_md.with_suffix(".html")
    out_html.write_text(markdown_to_html("\n".join(lines)))
    return out_md, out_html


def _relative(p: Path, base: Path) -> str:
    try:
        return str(p.resolve().relative_to(base.resolve()))
    except ValueError:
        return str(p)


def markdown_to_html(text: str) -> str:
    """The small Markdown subset of the report (headings, tables, lists, images, bold) as HTML."""
    out, in_table, in_list = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>ringshear report</title>"
                              "<style>table{border-collapse:collapse}td,th{border:1px solid #999;padding:2px 6px}"
                              "</style></head><body>"], False, False

    def inline(s):
        s = html.escape(s.replace("\\|", "|"))
        return re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", s)

    for line in text.splitlines():
        if in_table and not line.startswith("|"):
            out.append("</table>")
            in_table = False
        if in_list and not line.startswith("- "):
            out.append("</ul>")
            in_list = False
        if line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            out.append(f"<h{level}>{inline(line.lstrip('#').strip())}</h{level}>")
        elif line.startswith("|"):
            cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
            if all(set(c) <= set("-") and c for c in cells):
                continue
            tag = "th" if not in_table else "td"
            if not in_table:
                out.append("<table>")
                in_table = True
            out.append("<tr>" + "".join(f"<{tag}>{inline(c)}</{tag}>" for c in cells) + "</tr>")
        elif line.startswith("- "):
            if not in_list:
                out.append("<ul>")
                in_list = True
            out.append(f"<li>{inline(line[2:])}</li>")
        elif m := re.match(r"!\[(.*?)\]\((.*?)\)", line):
            out.append(f"<p><img src='{html.escape(m.group(2))}' alt='{html.escape(m.group(1))}' width='800'></p>")
        elif line.strip():
            out.append(f"<p>{inline(line)}</p>")
    out.append("</table>" if in_table else "")
    out.append("</ul>" if in_list else "")
    out.append("</body></html>")
    return "\n".join(out) + "\n"
