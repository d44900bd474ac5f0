//! The HTML document: header, overview table, one section per group with
//! its tables and figures. All text that comes from the input (file, group,
//! station and column names, messages quoting them) goes through [`escape`].

use super::data::ReportInput;
use super::error::ReportError;
use super::extract::{Extract, GroupReport, Run, fmt_g};
use super::svg::{self, Figure, fmt_sig};
use super::text::{escape, user_text};
use magfix::{GroupSummary, Method, QcCounts, Warning};
use std::fmt::Write as _;

const CSS: &str = r#"
:root { color-scheme: light; }
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; color: #1d1d1d;
       background: #fff; max-width: 980px; margin: 0 auto; padding: 1rem 1.5rem 3rem; line-height: 1.45; }
h1 { font-size: 1.7rem; margin: .4rem 0; }
h2 { font-size: 1.35rem; border-bottom: 2px solid #0072b2; padding-bottom: .2rem; margin-top: 2.2rem; }
h3 { font-size: 1.1rem; margin: 1.4rem 0 .4rem; }
p.meta { margin: .2rem 0; color: #333; }
table { border-collapse: collapse; font-size: .88rem; margin: .4rem 0 .8rem; }
th, td { border: 1px solid #c8c8c8; padding: .18rem .5rem; text-align: left; vertical-align: top; }
th { background: #eef3f8; }
td.n { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
tr.refused td { color: #8a3a00; }
figure { margin: 1.2rem 0 1.6rem; break-inside: avoid; page-break-inside: avoid; }
figure svg { display: block; width: 100%; max-width: 880px; height: auto; border: 1px solid #e2e2e2; }
figcaption { font-size: .86rem; color: #383838; margin-top: .35rem; max-width: 880px; }
figcaption b { color: #1d1d1d; }
div.missing { max-width: 880px; border: 1px dashed #9a9a9a; background: #fafafa; padding: .8rem 1rem; font-size: .9rem; }
ul.warnings li { color: #7a4100; }
nav ol { columns: 2; font-size: .9rem; }
.small { font-size: .85rem; color: #444; }
@media print {
  @page { size: A4; margin: 14mm 15mm; }
  body { max-width: none; padding: 0; font-size: 9.5pt; }
  h2 { margin-top: 0; }
  section.group { break-before: page; page-break-before: always; }
  figure svg { max-width: 180mm; border: none; }
  figcaption, div.missing { max-width: 180mm; }
  table { font-size: 8pt; }
  nav { display: none; }
  a { color: inherit; text-decoration: none; }
}
"#;

fn group_title(g: &GroupReport) -> String {
    if g.label.is_empty() {
        "All rows (one group)".to_string()
    } else {
        format!("Group {}", user_text(&g.label))
    }
}

fn pm(v: f64, s: Option<f64>, digits: usize) -> String {
    match s {
        Some(s) if s.is_finite() => format!("{v:.digits$} ± {s:.digits$}"),
        _ => format!("{v:.digits$}"),
    }
}

fn noise_text(e: &Extract) -> String {
    if e.noise_by_kind.is_empty() {
        return e.n_noise.to_string();
    }
    let kinds: Vec<String> = e
        .noise_by_kind
        .iter()
        .map(|(k, n)| format!("{k} {n}"))
        .collect();
    format!("{} ({})", e.n_noise, kinds.join(", "))
}

fn qc_text(q: Option<&QcCounts>) -> String {
    match q {
        Some(q) => format!("{} of {}", q.n_fail, q.n_checked),
        None => "–".into(),
    }
}

/// Parameters ± σ of a summary, one short line (overview and method tables).
fn params_short(s: &GroupSummary) -> String {
    let mut parts = Vec::new();
    if let Some(r) = &s.radial {
        parts.push(format!(
            "radial ({}, {}) nT",
            pm(r.centre_nt[0], r.centre_sigma_nt.map(|v| v[0]), 1),
            pm(r.centre_nt[1], r.centre_sigma_nt.map(|v| v[1]), 1)
        ));
    }
    if let Some(a) = &s.axial {
        parts.push(format!("ΔBz {} nT", pm(a.delta_bz_nt, Some(a.sigma_nt), 1)));
    }
    if let Some(m) = &s.msa {
        for e in &m.estimates {
            if let Some(v) = e.value {
                let d = if e.name.is_bias() { 1 } else { 5 };
                parts.push(format!("{} {}", e.name, pm(v, e.sigma, d)));
            }
        }
        if let Some(rc) = &m.reference_correction {
            parts.push(format!(
                "ΔF {} nT, ΔD {}°",
                pm(rc.delta_total_nt.value, rc.delta_total_nt.sigma, 1),
                pm(rc.delta_dip_deg.value, rc.delta_dip_deg.sigma, 3)
            ));
        }
    }
    if let Some(sc) = &s.short_collar {
        parts.push(format!(
            "short-collar: {} corrected, {} caution, {} forbidden",
            sc.n_corrected, sc.n_caution, sc.n_forbidden
        ));
    }
    if parts.is_empty() {
        "–".into()
    } else {
        parts.join("; ")
    }
}

/// One group of the page, rendered: its row of the summary table (when it
/// is listed), its section (when it is drawn in full), and what the tail of
/// the table counts.
#[derive(Debug, Clone, Default)]
pub(crate) struct GroupItem {
    /// Heading of the group ("Group A"), for the navigation (full groups).
    pub title: String,
    pub n_samples: usize,
    /// The row of the summary table, for the first
    /// [`ReportInput::max_table_groups`] groups.
    pub row: Option<String>,
    /// The section with tables and figures, for the first
    /// [`ReportInput::figure_groups`] groups.
    pub section: Option<String>,
    /// The requested method refused the group.
    pub refused: bool,
    /// Warnings of the requested method.
    pub n_warnings: usize,
}

impl GroupItem {
    /// Renders group `i` (0-based): the section when `full`, the table row
    /// when `listed`.
    pub(crate) fn new(
        input: &ReportInput,
        i: usize,
        g: &GroupReport,
        full: bool,
        listed: bool,
    ) -> Result<Self, ReportError> {
        let primary = g.primary().outcome.as_ref().ok();
        let n_warnings = primary.map_or(0, |e| e.summary.warnings.len());
        Ok(GroupItem {
            title: if full { group_title(g) } else { String::new() },
            n_samples: g.n_samples,
            row: listed.then(|| overview_row(i, g, full, n_warnings)),
            section: if full {
                let mut out = String::new();
                group_section(&mut out, input, i, g)?;
                Some(out)
            } else {
                None
            },
            refused: primary.is_none(),
            n_warnings,
        })
    }
}

/// What a group's azimuth σ rests on besides the fit's own uncertainty,
/// from its typed warnings (issue 15): the x–y scale prior (the scale held
/// or weakly determined: `qc` says `scale_prior` on its rows), the share
/// of a possible earth-frame field, and with shared interference the share
/// of a group that rejects it (`qc` says `external_disturbance`).
fn sigma_basis(s: &GroupSummary) -> Vec<String> {
    s.warnings
        .iter()
        .filter_map(|w| match w {
            Warning::ScaleNotObservable { scale_sigma, .. } => Some(format!(
                "x–y scale held (not observable here): rests on the {:.1} % scale prior",
                100.0 * scale_sigma
            )),
            Warning::ScaleWeaklyObservable { scale_sigma, .. } => Some(format!(
                "x–y scale weakly determined: from the held-scale fit and the {:.1} % scale prior",
                100.0 * scale_sigma
            )),
            Warning::EarthFrameDisturbancePossible { sigma_deg, .. } => Some(format!(
                "includes {sigma_deg:.3}° for a possible earth-frame field"
            )),
            Warning::ExternalDisturbance {
                sigma_deg,
                excluded,
                ..
            } => Some(format!(
                "rejects the shared interference (external disturbance?{}): includes {sigma_deg:.3}° for \
                 the field left unexplained",
                if *excluded { ", left out of the shared fit" } else { "" }
            )),
            _ => None,
        })
        .collect()
}

fn overview_row(i: usize, g: &GroupReport, linked: bool, n_warn: usize) -> String {
    let on_prior = g.primary().outcome.as_ref().is_ok_and(|e| {
        e.summary.warnings.iter().any(|w| {
            matches!(
                w,
                Warning::ScaleNotObservable { .. } | Warning::ScaleWeaklyObservable { .. }
            )
        })
    });
    let layout = match (g.layout.rotation, on_prior) {
        (true, true) => "rotation test (σ on the scale prior)",
        (true, false) => "rotation test",
        (false, _) => "well",
    };
    let name = if linked {
        format!("<a href=\"#g{}\">{}</a>", i + 1, escape(&group_title(g)))
    } else {
        escape(&group_title(g))
    };
    match &g.primary().outcome {
        Ok(e) => {
            let s = &e.summary;
            let eps = s.screening.as_ref().map_or("–".to_string(), |sc| {
                format!("{:.1} nT / {}", sc.eps_nt, sc.min_samples)
            });
            let qc = match (&s.qc_before, &s.qc_after) {
                (Some(b), Some(a)) => format!("{} → {} of {}", b.n_fail, a.n_fail, a.n_checked),
                _ => "no reference".into(),
            };
            format!(
                "<tr><td>{name}</td><td>{layout}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td>\
                 <td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td></tr>\n",
                g.n_samples,
                escape(&noise_text(e)),
                escape(&eps),
                escape(&params_short(s)),
                escape(&qc),
                n_warn
            )
        }
        Err(why) => format!(
            "<tr class=\"refused\"><td>{name}</td><td>{layout}</td><td class=\"n\">{}</td><td colspan=\"5\">method {} refused: {}</td></tr>\n",
            g.n_samples,
            escape(&g.primary().method.to_string()),
            escape(why)
        ),
    }
}

fn overview(out: &mut String, input: &ReportInput, items: &[GroupItem]) {
    out.push_str("<section class=\"overview\"><h2>Summary</h2>\n");
    let _ = writeln!(
        out,
        "<p class=\"small\">One row per group, for the requested method <b>{}</b>. Noise: samples screened out, by kind. \
         QC: rows failing a check against the reference (before → after the correction). Warnings: of the requested method.</p>",
        escape(&input.options.method.to_string())
    );
    out.push_str(
        "<table><thead><tr><th>group</th><th>layout</th><th>samples</th><th>noise</th><th>DBSCAN eps / min_samples</th>\
         <th>parameters ± 1σ</th><th>QC fails before → after</th><th>warnings</th></tr></thead><tbody>\n",
    );
    for row in items.iter().filter_map(|it| it.row.as_deref()) {
        out.push_str(row);
    }
    let rest: Vec<&GroupItem> = items.iter().filter(|it| it.row.is_none()).collect();
    if !rest.is_empty() {
        let samples: usize = rest.iter().map(|it| it.n_samples).sum();
        let refused = rest.iter().filter(|it| it.refused).count();
        let warned = rest.iter().filter(|it| it.n_warnings > 0).count();
        let _ = writeln!(
            out,
            "<tr class=\"rest\"><td colspan=\"8\">and {} more groups, not listed (the table lists the first {}): \
             {samples} samples; method {} refused {refused} of them; {warned} have warnings. \
             <code>magfix correct --summary</code> gives every group's numbers.</td></tr>",
            rest.len(),
            items.len() - rest.len(),
            escape(&input.options.method.to_string()),
        );
    }
    out.push_str("</tbody></table></section>\n");
}

fn kv(out: &mut String, k: &str, v: &str) {
    let _ = writeln!(out, "<tr><th>{}</th><td>{}</td></tr>", escape(k), escape(v));
}

fn parameters(out: &mut String, g: &GroupReport, run: &Run) {
    let _ = writeln!(
        out,
        "<h3>Parameters of method {}</h3>",
        escape(&run.method.to_string())
    );
    let e = match &run.outcome {
        Ok(e) => e,
        Err(why) => {
            let _ = writeln!(
                out,
                "<div class=\"missing\">Method {} refused this group: {}</div>",
                escape(&run.method.to_string()),
                escape(why)
            );
            return;
        }
    };
    let s = &e.summary;
    out.push_str("<table><tbody>\n");
    kv(
        out,
        "samples",
        &format!("{} ({} stations)", g.n_samples, g.n_stations),
    );
    kv(out, "unit of G", &s.g_unit.to_string());
    kv(out, "unit of B (converted to nT)", &s.b_unit.to_string());
    kv(
        out,
        "reference",
        &match &s.reference {
            Some(r) => format!(
                "F = {:.1} nT, dip = {:.3}°{} ({})",
                r.total_nt(),
                r.dip_deg(),
                r.declination_deg()
                    .map_or(String::new(), |d| format!(", declination {d:.3}°")),
                s.reference_source
            ),
            None => format!("none ({})", s.reference_source),
        },
    );
    kv(
        out,
        "screened out",
        &format!(
            "{}; by residual after the fit: {}",
            noise_text(e),
            s.n_residual_rejected
        ),
    );
    if let Some(sc) = &s.screening {
        kv(
            out,
            "DBSCAN eps",
            &format!("{:.2} nT — {}", sc.eps_nt, sc.eps_rule),
        );
        kv(
            out,
            "DBSCAN min_samples",
            &format!("{} — {}", sc.min_samples, sc.min_samples_rule),
        );
        kv(
            out,
            "DBSCAN result",
            &format!("{} clusters, {} noise", sc.n_clusters, sc.n_noise),
        );
    }
    if let Some(el) = &s.ellipse {
        kv(
            out,
            "ellipse",
            &format!(
                "centre ({:.1}, {:.1}) nT, semi-axes {:.1} / {:.1} nT, angle {:.2}°, RMS {:.2} nT, {} points, largest toolface gap {:.1}°",
                el.centre_nt[0],
                el.centre_nt[1],
                el.semi_major_nt,
                el.semi_minor_nt,
                el.angle_deg,
                el.rms_nt,
                el.n_points,
                el.largest_toolface_gap_deg
            ),
        );
    }
    if let Some(r) = &s.radial {
        kv(
            out,
            "radial offset",
            &format!(
                "({}, {}) nT, x–y scale {:.5}",
                pm(r.centre_nt[0], r.centre_sigma_nt.map(|v| v[0]), 1),
                pm(r.centre_nt[1], r.centre_sigma_nt.map(|v| v[1]), 1),
                r.xy_scale
            ),
        );
    }
    if let Some(a) = &s.axial {
        kv(
            out,
            "axial ΔBz",
            &format!(
                "{} nT (1σ); V {} → {} nT²; conditioning {}; {}",
                pm(a.delta_bz_nt, Some(a.sigma_nt), 1),
                fmt_sig(a.v_before),
                fmt_sig(a.v_after),
                fmt_sig(a.conditioning),
                if a.self_referenced {
                    "self-referenced"
                } else {
                    "external reference"
                }
            ),
        );
    }
    if let Some(sa) = s.azimuth_sigma_deg {
        let basis = sigma_basis(s);
        kv(
            out,
            "azimuth σ of the correction",
            &if basis.is_empty() {
                format!("{sa:.4}° (1σ)")
            } else {
                format!("{sa:.4}° (1σ): {}", basis.join("; "))
            },
        );
    }
    if let Some(m) = &s.msa {
        for est in &m.estimates {
            let val = match est.value {
                Some(v) => {
                    let d = if est.name.is_bias() { 1 } else { 6 };
                    let unit = if est.name.is_bias() { " nT" } else { "" };
                    format!("{}{unit}", pm(v, est.sigma, d))
                }
                None => "not estimated".into(),
            };
            kv(
                out,
                &format!("MSA {}", est.name),
                &format!("{val} — estimable: {}", est.estimable),
            );
        }
        if let Some(rc) = &m.reference_correction {
            kv(
                out,
                "MSA reference correction",
                &format!(
                    "ΔF {} nT ({}), ΔD {}° ({}); corrected reference F {:.1} nT, dip {:.3}°; prior 1σ {:.1} nT, {:.3}° ({})",
                    pm(rc.delta_total_nt.value, rc.delta_total_nt.sigma, 1),
                    rc.delta_total_nt.estimable,
                    pm(rc.delta_dip_deg.value, rc.delta_dip_deg.sigma, 3),
                    rc.delta_dip_deg.estimable,
                    rc.total_nt,
                    rc.dip_deg,
                    rc.prior_sigma_total_nt,
                    rc.prior_sigma_dip_deg,
                    rc.prior
                ),
            );
        }
        kv(
            out,
            "MSA fit",
            &format!(
                "{} stations used, {} excluded; RMS B {:.1} → {:.1} nT, RMS dip {:.3} → {:.3}°; {}",
                m.n_stations_used,
                m.excluded_stations.len(),
                m.rms_b_before_nt,
                m.rms_b_after_nt,
                m.rms_dip_before_deg,
                m.rms_dip_after_deg,
                m.termination
            ),
        );
        if !m.excluded_stations.is_empty() {
            let list: Vec<String> = m
                .excluded_stations
                .iter()
                .take(20)
                .map(|x| {
                    // The station as the file names it (the summary holds
                    // the reader's id) and its first data row as in the
                    // summary (0-based, header excluded).
                    let st = x
                        .station
                        .and_then(|id| g.station_labels.get(id as usize))
                        .map_or(String::new(), |l| format!(" '{}'", user_text(l)));
                    format!(
                        "station{st} from data row {} ({})",
                        x.first_data_row, x.reason
                    )
                })
                .collect();
            let more = m.excluded_stations.len().saturating_sub(20);
            kv(
                out,
                "MSA excluded",
                &format!(
                    "{}{}",
                    list.join("; "),
                    if more > 0 {
                        format!("; and {more} more")
                    } else {
                        String::new()
                    }
                ),
            );
        }
    }
    if let Some(sc) = &s.short_collar {
        kv(
            out,
            "short-collar",
            &format!(
                "{} corrected, {} in the caution band, {} forbidden (left uncorrected)",
                sc.n_corrected, sc.n_caution, sc.n_forbidden
            ),
        );
    }
    for (name, q) in [("QC before", &s.qc_before), ("QC after", &s.qc_after)] {
        if let Some(q) = q {
            kv(
                out,
                name,
                &format!(
                    "{} of {} rows fail (G {}, B {}, dip {}); worst |G−1 g| {:.2} mg, |B−F| {:.1} nT, |dip−D| {:.3}°",
                    q.n_fail,
                    q.n_checked,
                    q.n_g_total,
                    q.n_b_total,
                    q.n_dip,
                    q.worst_g_mg,
                    q.worst_b_nt,
                    q.worst_dip_deg
                ),
            );
        }
    }
    if e.n_azi_undefined > 0 {
        kv(
            out,
            "azimuth undefined",
            &format!(
                "{} rows (inclination below the threshold)",
                e.n_azi_undefined
            ),
        );
    }
    out.push_str("</tbody></table>\n");
}

fn methods_table(out: &mut String, g: &GroupReport) {
    out.push_str("<h3>Methods compared</h3>\n");
    let truth_azi = g.truth.azi_column.is_some();
    let truth_kind = g.truth.kind_column.is_some();
    out.push_str("<table><thead><tr><th>method</th><th>status</th><th>screened out</th><th>parameters ± 1σ</th><th>QC fails after</th>");
    if truth_azi {
        out.push_str("<th>azimuth error vs truth: RMS / max / mean (°)</th>");
    }
    if truth_kind {
        out.push_str("<th>truth outliers flagged / missed; clean rows flagged</th>");
    }
    out.push_str("</tr></thead><tbody>\n");
    for r in &g.runs {
        let name = if r.method == Method::None {
            "none (raw)".to_string()
        } else {
            r.method.to_string()
        };
        let mark = if std::ptr::eq(r, g.primary()) {
            " (requested)"
        } else {
            ""
        };
        match &r.outcome {
            Ok(e) => {
                let _ = write!(
                    out,
                    "<tr><td>{}{mark}</td><td>ran</td><td class=\"n\">{}</td><td>{}</td><td class=\"n\">{}</td>",
                    escape(&name),
                    escape(&noise_text(e)),
                    escape(&params_short(&e.summary)),
                    escape(&qc_text(e.summary.qc_after.as_ref()))
                );
                if truth_azi {
                    let t = e.azi_error.map_or("–".into(), |a| {
                        format!(
                            "{:.3} / {:.3} / {:+.3} (n = {})",
                            a.rms, a.max_abs, a.mean, a.n
                        )
                    });
                    let _ = write!(out, "<td class=\"n\">{}</td>", escape(&t));
                }
                if truth_kind {
                    let t = e.confusion.map_or("–".into(), |c| {
                        format!("{} / {}; {}", c.hit, c.missed, c.false_flags)
                    });
                    let _ = write!(out, "<td class=\"n\">{}</td>", escape(&t));
                }
                out.push_str("</tr>\n");
            }
            Err(why) => {
                let span = 3 + usize::from(truth_azi) + usize::from(truth_kind);
                let _ = writeln!(
                    out,
                    "<tr class=\"refused\"><td>{}{mark}</td><td>refused</td><td colspan=\"{span}\">{}</td></tr>",
                    escape(&name),
                    escape(why)
                );
            }
        }
    }
    if let (Some((col, fe)), true) = (&g.truth.floor_error, truth_azi) {
        let _ = write!(
            out,
            "<tr><td>noise floor</td><td>truth file</td><td colspan=\"3\">azimuth from the same noisy readings without \
             interference or outliers (column {})</td><td class=\"n\">{:.3} / {:.3} / {:+.3} (n = {})</td>",
            escape(&user_text(col)),
            fe.rms,
            fe.max_abs,
            fe.mean,
            fe.n
        );
        if truth_kind {
            out.push_str("<td class=\"n\">–</td>");
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody></table>\n");
    if truth_azi {
        out.push_str(
            "<p class=\"small\">Azimuth errors are over every row with a true azimuth that the truth calls clean (the same rows \
             for every method), wrapped to ±180°.</p>\n",
        );
    }
}

fn warnings(out: &mut String, g: &GroupReport) {
    let list: Vec<String> = g
        .runs
        .iter()
        .filter_map(|r| r.outcome.as_ref().ok().map(|e| (r.method, e)))
        .flat_map(|(m, e)| {
            e.summary
                .warnings
                .iter()
                .map(move |w| format!("[{m}] {}", user_warning(w)))
        })
        .collect();
    out.push_str("<h3>Warnings</h3>\n");
    if !g.notes.is_empty() {
        out.push_str("<ul class=\"warnings notes\">\n");
        for n in &g.notes {
            let _ = writeln!(out, "<li>[report] {}</li>", escape(n));
        }
        out.push_str("</ul>\n");
    }
    if list.is_empty() {
        out.push_str("<p class=\"small\">No method raised a warning for this group.</p>\n");
        return;
    }
    out.push_str("<ul class=\"warnings\">\n");
    for w in list {
        let _ = writeln!(out, "<li>{}</li>", escape(&w));
    }
    out.push_str("</ul>\n");
}

/// A warning with the group names it holds as [`user_text`].
fn user_warning(w: &Warning) -> Warning {
    let names = |v: &[String]| v.iter().map(|n| user_text(n).into_owned()).collect();
    let mut w = w.clone();
    match &mut w {
        Warning::SplitRun { parent, .. } => *parent = user_text(parent).into_owned(),
        Warning::SharedInterferenceSuggested { agreeing, .. } => *agreeing = names(agreeing),
        Warning::SharedInterferenceRejected { groups, .. } => *groups = names(groups),
        _ => {}
    }
    w
}

fn figure_html(out: &mut String, group_index: usize, number: usize, f: &Figure) {
    let _ = writeln!(
        out,
        "<figure id=\"g{}-{}\" class=\"fig-{}\">",
        group_index + 1,
        f.id,
        f.id
    );
    match &f.svg {
        Ok(svg) => {
            out.push_str(svg);
            let _ = writeln!(
                out,
                "<figcaption><b>Figure {}.{number} — {}.</b> {}</figcaption>",
                group_index + 1,
                escape(&f.title),
                escape(&f.caption)
            );
        }
        Err(why) => {
            let _ = writeln!(
                out,
                "<div class=\"missing\"><b>Figure {}.{number} — {}:</b> not drawn. {}</div>",
                group_index + 1,
                escape(&f.title),
                escape(why)
            );
        }
    }
    out.push_str("</figure>\n");
}

fn group_section(
    out: &mut String,
    input: &ReportInput,
    i: usize,
    g: &GroupReport,
) -> Result<(), ReportError> {
    let _ = writeln!(out, "<section class=\"group\" id=\"g{}\">", i + 1);
    let _ = writeln!(out, "<h2>{}</h2>", escape(&group_title(g)));
    let _ = writeln!(
        out,
        "<p class=\"meta\">Layout: {}.</p>",
        escape(&g.layout.why)
    );
    parameters(out, g, g.primary());
    methods_table(out, g);
    warnings(out, g);
    let mut figures = vec![
        svg::kdist(g)?,
        svg::raw_xy(g)?,
        svg::radial(g)?,
        svg::variance(g)?,
        svg::azimuth(g)?,
        svg::qc(
            g,
            input.options.reference.as_ref(),
            &input.options.tolerances,
        )?,
    ];
    // A well also gets its trajectory and the MSA residuals per station.
    if !g.layout.rotation {
        figures.push(svg::trajectory(g)?);
        figures.push(svg::msa_residuals(g)?);
    }
    for (k, f) in figures.iter().enumerate() {
        figure_html(out, i, k + 1, f);
    }
    out.push_str("</section>\n");
    Ok(())
}

/// The whole document, from the rendered groups (in file order).
pub(crate) fn page(input: &ReportInput, methods: &[Method], items: &[GroupItem]) -> String {
    let n_full = items.iter().filter(|it| it.section.is_some()).count();
    let n_listed = items.iter().filter(|it| it.row.is_some()).count();
    let size: usize = items
        .iter()
        .map(|it| {
            it.section.as_ref().map_or(0, String::len) + it.row.as_ref().map_or(0, String::len)
        })
        .sum();
    let mut out = String::with_capacity(size + (1 << 16));
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>magfix report — {}</title>\n<style>{CSS}</style>\n</head>\n<body>\n",
        escape(&user_text(&input.source_name))
    );
    let _ = writeln!(out, "<header><h1>magfix report</h1>");
    let n_rows: usize = items.iter().map(|g| g.n_samples).sum();
    let _ = writeln!(
        out,
        "<p class=\"meta\">Input: <b>{}</b> — {} rows in {} group(s).</p>",
        escape(&user_text(&input.source_name)),
        n_rows,
        items.len()
    );
    let names: Vec<String> = methods.iter().map(|m| m.to_string()).collect();
    let _ = writeln!(
        out,
        "<p class=\"meta\">Requested method: <b>{}</b>; methods run: {}.</p>",
        escape(&input.options.method.to_string()),
        escape(&names.join(", "))
    );
    if n_full < items.len() {
        let listed = if n_listed < items.len() {
            format!(
                "; the summary table lists the first {n_listed} groups and counts the other {}",
                items.len() - n_listed
            )
        } else {
            String::new()
        };
        let _ = writeln!(
            out,
            "<p class=\"meta\" id=\"groups-shown\">Shown in full (tables and figures): the first {n_full} of {} groups \
             (--figure-groups {}). The other {} groups were run with the requested method and none only, and have a row \
             in the summary table{listed}. This keeps the report's size and memory bounded.</p>",
            items.len(),
            input.figure_groups,
            items.len() - n_full,
        );
    }
    let reference = match &input.options.reference {
        Some(r) => format!(
            "F = {:.1} nT, dip = {:.3}°{}{}",
            r.total_nt(),
            r.dip_deg(),
            r.declination_deg()
                .map_or(String::new(), |d| format!(", declination {d:.3}°")),
            if input.reference_note.is_empty() {
                String::new()
            } else {
                format!(" (from {})", input.reference_note)
            }
        ),
        None => "none given".to_string(),
    };
    let t = &input.options.tolerances;
    let _ = writeln!(
        out,
        "<p class=\"meta\">Reference field: {}. QC tolerances: G ±{} mg, B ±{} nT, dip ±{}°.</p>",
        escape(&reference),
        fmt_g(t.g_mg),
        fmt_g(t.b_nt),
        t.dip_deg
    );
    if let Some(ts) = &input.truth_source {
        let _ = writeln!(
            out,
            "<p class=\"meta\">Truth joined from: {}.</p>",
            escape(&user_text(ts))
        );
    }
    let _ = writeln!(
        out,
        "<p class=\"small\">magfix {} — every number is from the correction pipeline; figures draw at most {} points per layer \
         (an even subset in file order; screened-out samples kept up to half that), as each caption says.</p></header>",
        env!("CARGO_PKG_VERSION"),
        input.max_points.max(100)
    );
    overview(&mut out, input, items);
    if n_full > 1 {
        out.push_str("<nav><h2>Groups</h2><ol>\n");
        for (i, g) in items
            .iter()
            .enumerate()
            .filter(|(_, g)| g.section.is_some())
        {
            let _ = writeln!(
                out,
                "<li><a href=\"#g{}\">{}</a></li>",
                i + 1,
                escape(&g.title)
            );
        }
        out.push_str("</ol></nav>\n");
    }
    for section in items.iter().filter_map(|g| g.section.as_deref()) {
        out.push_str(section);
    }
    out.push_str("</body>\n</html>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A caption holding a non-finite number the report formatted reaches
    /// the page visibly (its escaping once wrote it `&#78;aN`, out of the
    /// guard's sight); the user's text in it does not trip the guard.
    #[test]
    fn a_non_finite_caption_value_is_visible_to_the_guard() {
        for (x, token) in [(f64::NAN, "NaN"), (f64::NEG_INFINITY, "-inf")] {
            let f = Figure {
                id: "radial",
                title: "Radial correction".into(),
                svg: Ok("<svg></svg>\n".into()),
                caption: format!(
                    "Group {}: offset removed ({x:.1}, 2.0) nT.",
                    user_text("NaN")
                ),
            };
            let mut out = String::new();
            figure_html(&mut out, 0, 3, &f);
            let t = crate::output::find_non_finite_text(&out).expect("the guard sees it");
            assert_eq!(t.token, token, "{out}");
            assert!(out.contains("Group &#78;aN: offset removed ("), "{out}");
            // The same figure without the number passes.
            let f = Figure {
                caption: format!("Group {}: offset removed.", user_text("NaN")),
                ..f
            };
            let mut out = String::new();
            figure_html(&mut out, 0, 3, &f);
            assert_eq!(crate::output::find_non_finite_text(&out), None, "{out}");
        }
    }
}
