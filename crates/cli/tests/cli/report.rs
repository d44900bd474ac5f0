//! `magfix report`: the HTML's SVGs parse as XML (roxmltree), every figure
//! is there with its title, axis labels (with units) and legend entries, for
//! a rotation test and a well simulated by `magfix simulate`; input text is
//! escaped; point clouds are decimated; refusals are shown; the command
//! line works end to end; and (ignored by default, `render` in the name)
//! headless Chromium draws a non-blank page:
//! `cargo test -p magfix-cli --test cli -- --ignored render`
//! (`MAGFIX_REQUIRE_CHROMIUM=1` makes a missing chromium a failure).
//!
//! Set `MAGFIX_REPORT_KEEP=DIR` to keep the generated reports (and the
//! screenshot) in DIR for a look in a browser.

use crate::util::{assert_clean_failure, run, run_ok, s as p_str};
use magfix::{CorrectOptions, Method};
use magfix_cli::input::ReadOptions;
use magfix_cli::report::{GroupData, ReportArgs, ReportInput, XAxis, render_report, run_report};
use magfix_cli::run::InputSource;
use magfix_core::{Reference, SurveyRecord, TrueAttitude, forward};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The simulator's default field (`magfix simulate`: F 50 000 nT, dip 65°).
fn sim_reference() -> Reference {
    Reference::new(50_000.0, 65.0).unwrap()
}

fn magfix() -> Command {
    Command::new(env!("CARGO_BIN_EXE_magfix"))
}

fn keep(path: &Path) {
    if let Ok(dir) = std::env::var("MAGFIX_REPORT_KEEP") {
        let dir = PathBuf::from(dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::copy(path, dir.join(path.file_name().unwrap())).unwrap();
    }
}

/// Runs `magfix simulate <args>` writing `name.csv` and `name_truth.csv`.
fn simulate(dir: &Path, name: &str, args: &[&str]) -> (PathBuf, PathBuf) {
    let csv = dir.join(format!("{name}.csv"));
    let truth = dir.join(format!("{name}_truth.csv"));
    let out = magfix()
        .arg("simulate")
        .args(args)
        .arg("-o")
        .arg(&csv)
        .arg("--truth")
        .arg(&truth)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "simulate failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    (csv, truth)
}

fn report_args(output: &Path, truth: Option<&Path>) -> ReportArgs {
    ReportArgs {
        output: Some(output.to_path_buf()),
        compare: vec![Method::Paper, Method::Auto],
        no_compare: false,
        truth: truth.map(Path::to_path_buf),
        x_axis: XAxis::Auto,
        max_points: 4000,
        figure_groups: magfix_cli::report::DEFAULT_FIGURE_GROUPS,
        sigma: magfix_cli::report::DEFAULT_SIGMA,
    }
}

fn options(method: Method, reference: Option<Reference>) -> CorrectOptions {
    CorrectOptions {
        method,
        reference,
        ..CorrectOptions::default()
    }
}

/// Writes the report of `csv` and returns its text.
fn report(
    csv: &Path,
    out: &Path,
    truth: Option<&Path>,
    method: Method,
    reference: Option<Reference>,
) -> String {
    run_report(
        &InputSource::Path(csv.to_path_buf()),
        ReadOptions::default(),
        &report_args(out, truth),
        options(method, reference),
        "test",
    )
    .unwrap();
    keep(out);
    std::fs::read_to_string(out).unwrap()
}

/// The `<svg>…</svg>` documents of the page.
fn svgs(html: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(i) = rest.find("<svg") {
        let end = rest[i..].find("</svg>").expect("unclosed svg") + i + "</svg>".len();
        out.push(&rest[i..end]);
        rest = &rest[end..];
    }
    out
}

/// The `<figure id=ID>` element's HTML.
fn figure<'a>(html: &'a str, id: &str) -> &'a str {
    let start = html
        .find(&format!("<figure id=\"{id}\""))
        .unwrap_or_else(|| panic!("no figure {id}"));
    let end = html[start..].find("</figure>").unwrap() + start;
    &html[start..end]
}

/// Every text of the figure's SVG (titles, axis labels, ticks, legend),
/// parsed as XML; panics when the figure has no SVG.
fn svg_texts(fig: &str) -> Vec<String> {
    let svg = svgs(fig);
    assert_eq!(
        svg.len(),
        1,
        "the figure has no drawing: {}",
        &fig[..fig.len().min(600)]
    );
    let doc = roxmltree::Document::parse(svg[0]).expect("SVG is well-formed XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect()
}

fn assert_texts(fig_id: &str, texts: &[String], wanted: &[&str]) {
    for w in wanted {
        assert!(
            texts.iter().any(|t| t.contains(w)),
            "figure {fig_id}: no text containing '{w}' among {texts:?}"
        );
    }
}

/// All SVGs of a page parse, and the page has the six figures of each group.
fn check_page(html: &str, n_groups: usize) {
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.trim_end().ends_with("</html>"));
    assert!(!html.contains("<script"), "the report needs no JavaScript");
    assert_eq!(
        html.matches("http://").count(),
        html.matches("xmlns=\"http://www.w3.org/2000/svg\"").count(),
        "no network references besides the SVG namespace"
    );
    assert!(!html.contains("https://"), "no network references");
    for s in svgs(html) {
        roxmltree::Document::parse(s).unwrap_or_else(|e| panic!("SVG does not parse: {e}"));
    }
    for g in 1..=n_groups {
        for id in ["kdist", "raw-xy", "radial", "variance", "azimuth", "qc"] {
            figure(html, &format!("g{g}-{id}"));
        }
    }
}

#[test]
fn rotation_report_has_every_figure_with_labels() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, truth) = simulate(
        dir.path(),
        "rotation",
        &[
            "rotation",
            "--azimuths-deg",
            "60,330",
            "--samples-per-station",
            "6",
            "--seed",
            "5",
        ],
    );
    let html = report(
        &csv,
        &dir.path().join("rotation.html"),
        Some(&truth),
        Method::Paper,
        Some(sim_reference()),
    );
    check_page(&html, 2);
    assert!(html.contains("Group azi060") && html.contains("Group azi330"));
    assert!(html.contains("rotation test"));

    let t = svg_texts(figure(&html, "g1-kdist"));
    assert_texts(
        "kdist",
        &t,
        &[
            "k-distance curve (k = min_samples",
            "samples sorted by k-distance",
            "(nT)",
            "eps = ",
            "k-distance, ",
        ],
    );
    // The simulator puts one burst in the file: look for it in both groups.
    let mut t = svg_texts(figure(&html, "g1-raw-xy"));
    t.extend(svg_texts(figure(&html, "g2-raw-xy")));
    assert_texts(
        "raw-xy",
        &t,
        &[
            "Screening by method paper",
            "Bx (nT)",
            "By (nT)",
            "kept samples",
            "DBSCAN noise",
            "Truth outlier kinds (column kind)",
            "truth spike",
            "truth burst",
        ],
    );
    let t = svg_texts(figure(&html, "g1-radial"));
    assert_texts(
        "radial",
        &t,
        &[
            "Raw samples and the fitted ellipse",
            "Corrected (Bx, By), method paper",
            "Bx corrected (nT)",
            "ellipse a=",
            "centre (",
            "circle r = ",
        ],
    );
    let t = svg_texts(figure(&html, "g1-variance"));
    assert_texts(
        "variance",
        &t,
        &[
            "V(ΔBz)",
            "trial axial correction ΔBz (nT)",
            "V (nT²)",
            "minimum: ΔBz = ",
            "±1σ = ",
        ],
    );
    let t = svg_texts(figure(&html, "g1-azimuth"));
    assert_texts(
        "azimuth",
        &t,
        &[
            "gravity toolface",
            "(°)",
            "magnetic azimuth (°)",
            "raw (none)",
            "corrected: paper",
            "corrected: auto",
            "truth",
            "Azimuth error against the truth",
            "azimuth − true azimuth (°)",
        ],
    );
    let t = svg_texts(figure(&html, "g1-qc"));
    assert_texts(
        "qc",
        &t,
        &[
            "B-total (nT)",
            "dip (°)",
            "tolerance ±300 nT",
            "tolerance ±0.45°",
            "reference 50000 nT",
            "reference 65.00°",
            "corrected: paper",
        ],
    );
    // Captions say how much was drawn.
    assert!(figure(&html, "g1-raw-xy").contains("drawn"));
    assert!(figure(&html, "g1-azimuth").contains("Drawn: 72 of 72 stations"));
    // The comparison table has the truth columns.
    assert!(html.contains("azimuth error vs truth"));
    assert!(html.contains("truth outliers flagged / missed"));
    assert!(html.contains("noise floor") && html.contains("azi_noise_only_deg"));
}

#[test]
fn well_report_uses_measured_depth() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, truth) = simulate(
        dir.path(),
        "well",
        &[
            "well",
            "--stations",
            "90",
            "--runs",
            "1",
            "--disturbed-stations",
            "6",
            "--disturbed-start",
            "40",
            "--seed",
            "2",
        ],
    );
    let html = report(
        &csv,
        &dir.path().join("well.html"),
        Some(&truth),
        Method::Auto,
        Some(sim_reference()),
    );
    check_page(&html, 1);
    assert!(html.contains("a well"));
    let fig = figure(&html, "g1-azimuth");
    assert!(fig.contains("Azimuth along the well"));
    let t = svg_texts(fig);
    assert_texts(
        "azimuth",
        &t,
        &[
            "measured depth, station mean (file units)",
            "magnetic azimuth (°)",
            "raw (none)",
            "corrected: auto",
            "truth",
        ],
    );
    let t = svg_texts(figure(&html, "g1-qc"));
    assert_texts(
        "qc",
        &t,
        &[
            "measured depth",
            "B-total (nT)",
            "dip (°)",
            "tolerance ±300 nT",
        ],
    );
    // A figure that the requested method does not produce is drawn from a
    // compared method, and explained.
    for id in ["g1-kdist", "g1-raw-xy", "g1-radial", "g1-variance"] {
        let f = figure(&html, id);
        // The default's MSA on a well has no screening, ellipse or ΔBz
        // curve: the figures come from the compared paper run and say so.
        assert!(f.contains("<svg"), "{id}: not drawn");
        // (The raw-xy caption names the method but not that the requested
        // one has none.)
        let note = match id {
            "g1-raw-xy" => "screened out by method paper",
            _ => "From method paper (the requested method auto has none).",
        };
        assert!(
            f.contains(note),
            "{id}: the caption does not say where the figure comes from"
        );
    }
}

fn rotation_records(n_stations: usize, per_station: usize) -> Vec<SurveyRecord> {
    let reference = sim_reference();
    let mut out = Vec::new();
    for s in 0..n_stations {
        for k in 0..per_station {
            let gtf = 360.0 * s as f64 / n_stations as f64;
            let mut sample = forward(
                &TrueAttitude {
                    inc_deg: 30.0,
                    azi_deg: 100.0,
                    gtf_deg: gtf,
                },
                &reference,
                1.0,
            );
            // A tool-frame hard iron and a deterministic ±10 nT wobble.
            let w = ((s * 31 + k * 17) % 21) as f64 - 10.0;
            sample.b += magfix_core::Vector3::new(150.0 + w, -90.0 - w, 500.0);
            out.push(SurveyRecord {
                row: out.len(),
                station: Some(s as u32),
                md: None,
                sample,
            });
        }
    }
    out
}

#[test]
fn input_text_is_escaped() {
    let label = "<b>A&B</b> \"q\" 'x'";
    let mut g = GroupData::new(label, rotation_records(24, 3));
    g.stations = (0..24).map(|i| format!("<st{i}>")).collect();
    let mut input = ReportInput::new("file<&>.csv", vec![g]);
    input.options = options(Method::None, Some(sim_reference()));
    input.compare.clear();
    let html = render_report(&input).unwrap();
    assert!(!html.contains(label) && !html.contains("file<&>"));
    assert!(html.contains("&lt;b&gt;A&amp;B&lt;/b&gt; &quot;q&quot; &#39;x&#39;"));
    assert!(html.contains("file&lt;&amp;&gt;.csv"));
    for s in svgs(&html) {
        roxmltree::Document::parse(s).unwrap();
    }
}

#[test]
fn degenerate_groups_render() {
    // An empty group, and a vertical tool (no azimuth at all): every figure
    // is drawn or explained, nothing panics, the SVGs parse.
    let reference = sim_reference();
    let vertical: Vec<SurveyRecord> = (0..40)
        .map(|i| SurveyRecord {
            row: i,
            station: None,
            md: Some(100.0 + i as f64),
            sample: forward(
                &TrueAttitude {
                    inc_deg: 0.0,
                    azi_deg: 0.0,
                    gtf_deg: 9.0 * i as f64,
                },
                &reference,
                1.0,
            ),
        })
        .collect();
    let mut input = ReportInput::new(
        "d.csv",
        vec![
            GroupData::new("empty", Vec::new()),
            GroupData::new("vertical", vertical),
        ],
    );
    input.options = options(Method::Auto, Some(reference));
    let html = render_report(&input).unwrap();
    check_page(&html, 2);
    assert!(figure(&html, "g1-raw-xy").contains("The group has no samples"));
    assert!(
        html.contains("azimuth undefined"),
        "the vertical group's rows have no azimuth"
    );
}

#[test]
fn point_clouds_are_decimated_and_captioned() {
    // 72 stations × 40 samples = 2880 samples, at most 300 drawn per layer.
    let mut input = ReportInput::new(
        "big.csv",
        vec![GroupData::new("big", rotation_records(72, 40))],
    );
    input.options = options(Method::Paper, Some(sim_reference()));
    input.compare = vec![Method::Auto];
    input.max_points = 300;
    let html = render_report(&input).unwrap();
    let fig = figure(&html, "g1-raw-xy");
    // Dots are circles or zero-length path segments (see svg::compact_dots).
    let circles = svgs(fig)[0].matches("<circle").count() + svgs(fig)[0].matches("h0").count();
    // 300 kept samples at most plus the noise (≤ 150) plus the legend marks.
    assert!(circles <= 300 + 150 + 10, "{circles} circles");
    // The caption says what was drawn: "Drawn: K of N kept samples, M of
    // Q screened-out." with N + Q the group's 2880 samples, K the 300 cap
    // and M at most the noise cap; the dots in the SVG are those K + M.
    let caption = &fig[fig.find("Drawn: ").expect("caption says what was drawn")..];
    let nums: Vec<usize> = caption["Drawn: ".len()..]
        .split(|c: char| !c.is_ascii_digit())
        .filter(|w| !w.is_empty())
        .take(4)
        .map(|w| w.parse().unwrap())
        .collect();
    let [kept_drawn, kept, noise_drawn, noise] = nums[..] else {
        panic!("caption: {}", &caption[..caption.len().min(120)])
    };
    assert!(
        caption.starts_with(&format!(
            "Drawn: {kept_drawn} of {kept} kept samples, {noise_drawn} of {noise} screened-out."
        )),
        "{}",
        &caption[..caption.len().min(120)]
    );
    assert_eq!(kept + noise, 2880, "{kept} kept + {noise} screened out");
    assert_eq!(kept_drawn, 300.min(kept), "kept samples drawn");
    assert!(
        noise_drawn <= noise && noise_drawn <= 150,
        "{noise_drawn} of {noise}"
    );
    assert!(
        circles >= kept_drawn + noise_drawn,
        "{circles} dots for {kept_drawn} + {noise_drawn} drawn"
    );
    // Decimation is deterministic: the same input gives the same page.
    assert_eq!(render_report(&input).unwrap(), html);
}

#[test]
fn refusing_method_is_listed_not_fatal() {
    // Brooks MSA needs a reference; without one it refuses, the report says
    // why and still draws the raw data.
    let mut input = ReportInput::new(
        "r.csv",
        vec![GroupData::new("rot", rotation_records(36, 4))],
    );
    input.options = options(Method::Msa, None);
    let html = render_report(&input).unwrap();
    check_page(&html, 1);
    assert!(html.contains("refused"), "a refusal is shown");
    assert!(figure(&html, "g1-azimuth").contains("<svg"));
    assert!(figure(&html, "g1-qc").contains("No reference field was given"));
}

/// Mean and standard deviation of the grey level, and the fraction of
/// pixels that are not white, of a PNG.
fn png_stats(path: &Path) -> (f64, f64, f64, u32, u32) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let px = &buf[..info.buffer_size()];
    let (mut s, mut s2, mut non_white, mut n) = (0.0, 0.0, 0usize, 0usize);
    for p in px.chunks(channels) {
        let grey = f64::from(
            p[..channels.min(3)]
                .iter()
                .map(|&c| u32::from(c))
                .sum::<u32>(),
        ) / channels.min(3) as f64;
        s += grey;
        s2 += grey * grey;
        non_white += usize::from(grey < 245.0);
        n += 1;
    }
    let mean = s / n as f64;
    (
        mean,
        (s2 / n as f64 - mean * mean).max(0.0).sqrt(),
        non_white as f64 / n as f64,
        info.width,
        info.height,
    )
}

/// Chromium for the render tests: `None` (and a note) when it is not
/// installed, unless `MAGFIX_REQUIRE_CHROMIUM=1`.
fn chromium() -> Option<&'static Path> {
    let chromium = ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
        .into_iter()
        .map(Path::new)
        .find(|p| p.exists());
    if chromium.is_none() {
        assert!(
            std::env::var("MAGFIX_REQUIRE_CHROMIUM").as_deref() != Ok("1"),
            "MAGFIX_REQUIRE_CHROMIUM=1 but chromium is not installed at /usr/bin/chromium"
        );
        eprintln!("skipped: chromium is not installed (apt-get install chromium)");
    }
    chromium
}

/// Screenshots `page` with headless Chromium at `w` × `h` and returns the
/// PNG's statistics ([`png_stats`]).
fn screenshot(chromium: &Path, page: &Path, w: u32, h: u32) -> (f64, f64, f64, u32, u32) {
    let shot = page.with_extension("png");
    let profile = tempfile::tempdir().unwrap();
    let out = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("--window-size={w},{h}"))
        .arg(format!("file://{}", page.display()))
        .output()
        .unwrap();
    assert!(
        shot.exists(),
        "no screenshot; chromium said: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    keep(&shot);
    png_stats(&shot)
}

#[test]
#[ignore = "needs chromium; CI runs it with --ignored render"]
fn report_render_in_headless_chromium() {
    let Some(chromium) = chromium() else { return };
    let dir = tempfile::tempdir().unwrap();
    let (csv, truth) = simulate(
        dir.path(),
        "render",
        &[
            "rotation",
            "--azimuths-deg",
            "330",
            "--samples-per-station",
            "6",
            "--seed",
            "9",
        ],
    );
    let page = dir.path().join("render.html");
    report(
        &csv,
        &page,
        Some(&truth),
        Method::Paper,
        Some(sim_reference()),
    );
    let (mean, sd, non_white, w, h) = screenshot(chromium, &page, 1280, 2000);
    assert_eq!((w, h), (1280, 2000));
    // A blank page is uniformly white (sd 0, nothing non-white). The report's
    // first screen holds tables and the first figures: text and plot lines
    // cover well over 1 % of the pixels and make the grey level vary.
    assert!(
        non_white > 0.01,
        "only {:.3} % non-white pixels",
        non_white * 100.0
    );
    assert!(
        sd > 10.0,
        "grey level sd {sd:.1} (mean {mean:.1}): the page looks blank"
    );
}

/// A well's trajectory figure with its ellipses renders: the page's head
/// and that one figure, screenshotted on their own.
#[test]
#[ignore = "needs chromium; CI runs it with --ignored render"]
fn report_well_trajectory_render_in_headless_chromium() {
    let Some(chromium) = chromium() else { return };
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("well.html");
    let reference = Reference::new(50_000.0, 65.0)
        .unwrap()
        .with_declination(0.0)
        .unwrap();
    let html = report(
        &root.join("fixtures/well.csv"),
        &full,
        None,
        Method::Auto,
        Some(reference),
    );
    let fig = figure(&html, "g1-trajectory");
    assert!(
        fig.contains("2σ ellipses, MWD+IFR1+MS"),
        "no ellipses drawn"
    );
    let head_end = html.find("</head>").unwrap() + "</head>".len();
    let page = dir.path().join("trajectory.html");
    std::fs::write(
        &page,
        format!("{}<body>{fig}</figure></body></html>", &html[..head_end]),
    )
    .unwrap();
    let (mean, sd, non_white, w, h) = screenshot(chromium, &page, 1280, 1300);
    assert_eq!((w, h), (1280, 1300));
    assert!(
        non_white > 0.01 && sd > 10.0,
        "{:.3} % non-white, grey sd {sd:.1} (mean {mean:.1}): the figure looks blank",
        non_white * 100.0
    );
}

#[test]
fn report_command_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, truth) = simulate(
        dir.path(),
        "e2e",
        &[
            "rotation",
            "--azimuths-deg",
            "150",
            "--samples-per-station",
            "4",
            "--seed",
            "3",
        ],
    );
    let out = dir.path().join("e2e.html");
    let o = run_ok(
        &[
            "report",
            p_str(&csv),
            "-o",
            p_str(&out),
            "--truth",
            p_str(&truth),
            "--field-nt",
            "50000",
            "--dip-deg",
            "65",
            "--method",
            "paper",
        ],
        None,
    );
    // Progress goes to a terminal only; with stderr piped there is none.
    assert_eq!(o.stderr, "", "nothing on stderr when it is not a terminal");
    assert!(o.stdout.is_empty());
    let html = std::fs::read_to_string(&out).unwrap();
    check_page(&html, 1);
    assert!(html.contains("Truth joined from:"));
    assert!(
        html.contains("given: F 50000 nT, dip 65°"),
        "the reference note of the command line"
    );
    // Without -o the page goes to standard output.
    let o = run_ok(
        &["report", p_str(&csv), "--method", "none", "--no-compare"],
        None,
    );
    let page = o.stdout_str();
    check_page(&page, 1);
    assert!(page.contains("methods run: none."));
}

#[test]
fn report_command_rejects_a_truth_file_of_other_rows() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, _) = simulate(
        dir.path(),
        "a",
        &[
            "rotation",
            "--azimuths-deg",
            "150",
            "--samples-per-station",
            "2",
        ],
    );
    let (_, other) = simulate(
        dir.path(),
        "b",
        &[
            "rotation",
            "--azimuths-deg",
            "150",
            "--samples-per-station",
            "3",
        ],
    );
    let out = dir.path().join("bad.html");
    let o = run(
        &[
            "report",
            p_str(&csv),
            "-o",
            p_str(&out),
            "--truth",
            p_str(&other),
        ],
        None,
    );
    assert_clean_failure(&o);
    assert!(
        o.stderr.contains("216 data rows but the survey has 144"),
        "{}",
        o.stderr
    );
    assert!(!out.exists(), "no partial report");
}

/// Groups beyond `figure_groups` get a table row, groups beyond
/// `max_table_groups` one counting row: the page does not grow with them.
#[test]
fn groups_beyond_the_caps_are_listed_then_counted() {
    let reference = sim_reference();
    let page = |n: usize| {
        let groups = (0..n)
            .map(|i| {
                let mut recs = rotation_records(1, 4);
                for r in &mut recs {
                    r.station = None;
                }
                GroupData::new(format!("G{i}"), recs)
            })
            .collect();
        let mut input = ReportInput::new("many.csv", groups);
        input.options = options(Method::None, Some(reference));
        input.compare.clear();
        input.figure_groups = 2;
        input.max_table_groups = 5;
        render_report(&input).unwrap()
    };
    let (small, large) = (page(12), page(40));
    for (html, n) in [(&small, 12), (&large, 40)] {
        check_page(html, 2);
        assert_eq!(html.matches("<section class=\"group\"").count(), 2);
        assert_eq!(
            html.matches("<td>Group G").count(),
            3,
            "rows 3 to 5 unlinked"
        );
        assert!(html.contains(&format!("the first 2 of {n} groups (--figure-groups 2)")));
        assert!(html.contains(&format!(
            "and {} more groups, not listed (the table lists the first 5): {} samples",
            n - 5,
            4 * (n - 5)
        )));
    }
    // Only the counts differ (and the group count in the header).
    assert!(
        large.len().abs_diff(small.len()) < 64,
        "{} vs {}",
        large.len(),
        small.len()
    );
}

/// Sections and table rows are rendered in parallel, one group per task:
/// the page is the same bytes with one thread or two.
#[test]
fn many_group_report_is_the_same_with_one_or_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("group,gx,gy,gz,bx,by,bz\n");
    for i in 0..40 {
        for k in 0..3 {
            text.push_str(&format!(
                "g{i},0,-0.5,0.8660254,{},{},40000\n",
                20000 + 10 * k,
                i
            ));
        }
    }
    let inp = dir.path().join("in.csv");
    std::fs::write(&inp, text).unwrap();
    let pages: Vec<Vec<u8>> = ["1", "2"]
        .iter()
        .map(|t| {
            let out = dir.path().join(format!("r{t}.html"));
            run_ok(
                &[
                    "report",
                    p_str(&inp),
                    "-o",
                    p_str(&out),
                    "--threads",
                    t,
                    "--figure-groups",
                    "7",
                ],
                None,
            );
            std::fs::read(&out).unwrap()
        })
        .collect();
    assert!(pages[0] == pages[1], "threads 1 and 2 differ");
    let html = String::from_utf8_lossy(&pages[0]);
    assert_eq!(html.matches("<section class=\"group\"").count(), 7);
    assert!(html.contains("the first 7 of 40 groups (--figure-groups 7)"));
}

/// The report shows MSA's estimate of the reference's own error (issue 14:
/// "the estimated reference correction reported in the summary and the
/// report"): the same ΔF and ΔD, with their σ, as `correct --summary` gives
/// for the same file, in the group's parameters and the summary table.
#[test]
fn well_report_shows_the_reference_correction() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let well = root.join("fixtures/well.csv");
    let dir = crate::util::tempdir();
    let (html, out, sum) = (
        dir.path().join("r.html"),
        dir.path().join("o.csv"),
        dir.path().join("s.json"),
    );
    let reference = ["--field-nt", "50000", "--dip-deg", "65", "--method", "msa"];
    let mut a = vec!["report", p_str(&well), "-o", p_str(&html)];
    a.extend(reference);
    run_ok(&a, None);
    let mut a = vec![
        "correct",
        p_str(&well),
        "-o",
        p_str(&out),
        "--summary",
        p_str(&sum),
    ];
    a.extend(reference);
    run_ok(&a, None);
    let s = crate::util::read_json(&sum);
    let rc = &s[0]["msa"]["reference_correction"];
    let num = |v: &serde_json::Value| v.as_f64().expect("a number");
    let df = format!(
        "ΔF {:.1} ± {:.1} nT",
        num(&rc["delta_total_nt"]["value"]),
        num(&rc["delta_total_nt"]["sigma"])
    );
    let dd = format!(
        "ΔD {:.3} ± {:.3}°",
        num(&rc["delta_dip_deg"]["value"]),
        num(&rc["delta_dip_deg"]["sigma"])
    );
    let page = std::fs::read_to_string(&html).unwrap();
    let row = page
        .lines()
        .find(|l| l.contains("MSA reference correction"))
        .expect("a reference-correction row");
    assert!(
        row.contains(&df) && row.contains(&dd),
        "{row}\nwanted {df}, {dd}"
    );
    // The prior is the OWSG standard-model 1σ (88 nT, 0.14°) by default.
    assert!(row.contains("prior 1σ 88.0 nT, 0.140°"), "{row}");
    // And in the summary table's parameter list.
    assert!(page.matches(&df).count() >= 2, "table and section");
}

/// Issue 11: a well's trajectory figure draws the ellipses of uncertainty
/// of the raw and the corrected survey's tool codes at `--sigma` (default
/// 2), in the plan view and the vertical section, and its caption gives the
/// bottom hole's ellipses, which are `magfix survey`'s for the same file
/// (correct, then survey: a separate path through the same library).
#[test]
fn well_report_draws_the_ellipses_of_its_tool_codes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let well = root.join("fixtures/well.csv");
    let dir = crate::util::tempdir();
    let p = |n: &str| dir.path().join(n);
    let reference = [
        "--field-nt",
        "50000",
        "--dip-deg",
        "65",
        "--declination-deg",
        "0",
    ];
    let (out, sum, survey, ssum) = (p("o.csv"), p("s.json"), p("v.csv"), p("v.json"));
    let mut a = vec![
        "correct",
        p_str(&well),
        "-o",
        p_str(&out),
        "--summary",
        p_str(&sum),
    ];
    a.extend(reference);
    run_ok(&a, None);
    let mut a = vec![
        "survey",
        p_str(&out),
        "--correct-summary",
        p_str(&sum),
        "-o",
        p_str(&survey),
        "--summary",
        p_str(&ssum),
    ];
    a.extend(reference);
    run_ok(&a, None);
    let s = crate::util::read_json(&ssum);
    let e = &s[0]["ellipse"];
    let num = |v: &serde_json::Value| v.as_f64().expect("a number");
    let axes = |t: &serde_json::Value| {
        format!(
            "2σ at the bottom hole {:.2} × {:.2} (semi-axes), major axis at {:.1}°",
            num(&t["semi_major"]),
            num(&t["semi_minor"]),
            num(&t["azimuth_deg"])
        )
    };
    let (raw_code, corr_code) = (
        e["raw"]["code"].as_str().unwrap(),
        e["corrected"]["code"].as_str().unwrap(),
    );
    assert_eq!((raw_code, corr_code), ("MWD+SRGM", "MWD+IFR1+MS"));
    for (sigma, k) in [(None, "2"), (Some("3"), "3")] {
        let html = p(&format!("r{k}.html"));
        let mut a = vec!["report", p_str(&well), "-o", p_str(&html)];
        a.extend(reference);
        if let Some(s) = sigma {
            a.extend(["--sigma", s]);
        }
        run_ok(&a, None);
        let page = std::fs::read_to_string(&html).unwrap();
        let fig = figure(&page, "g1-trajectory");
        let t = svg_texts(fig);
        let raw_label = format!("raw (none): {k}σ ellipses, MWD+SRGM");
        let corr_label = format!("corrected: auto: {k}σ ellipses, MWD+IFR1+MS");
        // Legend entries in both panels.
        for label in [&raw_label, &corr_label] {
            assert_eq!(
                t.iter().filter(|x| *x == label).count(),
                2,
                "{label} in {t:?}"
            );
        }
        if k == "2" {
            assert!(
                fig.contains(&format!("raw: MWD+SRGM, {}", axes(&e["raw"]))),
                "{fig}"
            );
            // The corrected code's substitution note comes between.
            assert!(fig.contains(&format!("which is used although the reference is SRGM, so its reference terms are smaller than this survey&#39;s), {}", axes(&e["corrected"]))), "{fig}");
            assert!(
                fig.contains("Codes for a reference of a standard-resolution geomagnetic model")
            );
        }
    }
}

/// A library caller's `ReportArgs::sigma` outside `--sigma`'s range (NaN,
/// huge) draws no ellipses and says so; nothing non-finite is printed.
#[test]
fn well_report_with_an_invalid_sigma_draws_no_ellipses() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = crate::util::tempdir();
    for (i, sigma) in [f64::NAN, 1e308].into_iter().enumerate() {
        let out = dir.path().join(format!("r{i}.html"));
        let mut args = report_args(&out, None);
        args.sigma = sigma;
        args.no_compare = true;
        run_report(
            &InputSource::Path(root.join("fixtures/well.csv")),
            ReadOptions::default(),
            &args,
            options(Method::Msa, Some(sim_reference())),
            "test",
        )
        .unwrap();
        let html = std::fs::read_to_string(&out).unwrap();
        let fig = figure(&html, "g1-trajectory");
        assert!(
            fig.contains("No ellipses: their number of standard deviations is outside (0, 10]."),
            "{sigma}"
        );
        assert!(!fig.contains("σ ellipses"), "{sigma}");
    }
}

/// Issue 15 §1: a rotation test on the joint fit's singular curve (I = 70°,
/// F 50 050 nT, dip 45.2°: A = 68.8°) holds the x–y scale. Its rows say
/// `scale_prior` in `qc`, and the report states the azimuth σ with what it
/// rests on, and marks the group in the summary table; a group off the
/// curve (A = 150°) has neither.
#[test]
fn a_group_on_the_scale_prior_is_marked() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, _) = simulate(
        dir.path(),
        "sing",
        &[
            "rotation",
            "--inc-deg",
            "70",
            "--azimuths-deg",
            "68.8,150",
            "--field-nt",
            "50050",
            "--dip-deg",
            "45.2",
            "--samples-per-station",
            "3",
            "--spike-fraction",
            "0",
            "--bursts",
            "0",
        ],
    );
    let reference = Reference::new(50_050.0, 45.2).unwrap();
    let html = report(
        &csv,
        &dir.path().join("r.html"),
        None,
        Method::Auto,
        Some(reference),
    );
    assert!(
        html.contains("rotation test (σ on the scale prior)"),
        "the summary table marks the group"
    );
    assert_eq!(
        html.matches("(σ on the scale prior)").count(),
        1,
        "only the held group"
    );
    assert!(html.contains("x–y scale held (not observable here): rests on the 3.0 % scale prior"));
    assert!(html.contains("azimuth σ of the correction"));
    let out = dir.path().join("c.csv");
    let o = magfix()
        .args([
            "correct",
            p_str(&csv),
            "-o",
            p_str(&out),
            "--field-nt",
            "50050",
            "--dip-deg",
            "45.2",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let (mut held, mut off) = (0, 0);
    for l in text.lines().skip(1) {
        // qc, then the (empty) azi_sigma_deg cell.
        let qc = l.rsplit(',').nth(1).unwrap();
        if l.starts_with("azi68.8,") {
            assert!(qc.split(';').any(|n| n == "scale_prior"), "{l}");
            held += 1;
        } else {
            assert!(!qc.contains("scale_prior"), "{l}");
            off += 1;
        }
    }
    assert_eq!((held, off), (216, 216));
}

/// Issue 15 §3(3): `magfix report --shared-interference` corrects the groups
/// together (it was a usage error) and marks a group next to a casing: the
/// shared-iron bench (`fixtures/bench.csv`) and one more group simulated with
/// a field of 1 500 nT fixed in the earth frame. Only that group's section
/// says its σ includes the unexplained field and that it was left out; the
/// bench's singular bearings, determined by the shared fit, are not on the
/// scale prior.
#[test]
fn report_with_shared_interference_marks_an_externally_disturbed_group() {
    let dir = tempfile::tempdir().unwrap();
    let (one, _) = simulate(dir.path(), "one", crate::util::CASING_ROTATION);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut csv = std::fs::read_to_string(root.join("fixtures/bench.csv")).unwrap();
    for l in std::fs::read_to_string(&one).unwrap().lines().skip(1) {
        csv.push_str(&l.replacen("azi150,", "casing150,", 1));
        csv.push('\n');
    }
    let input = dir.path().join("in.csv");
    std::fs::write(&input, csv).unwrap();
    let html_path = dir.path().join("r.html");
    let o = magfix()
        .args([
            "report",
            p_str(&input),
            "-o",
            p_str(&html_path),
            "--field-nt",
            "50050",
            "--dip-deg",
            "45.2",
            "--shared-interference",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(&html_path).unwrap();
    keep(&html_path);
    let mark =
        "rejects the shared interference (external disturbance?, left out of the shared fit)";
    assert_eq!(html.matches(mark).count(), 1, "only the casing group");
    let at = html.find(mark).unwrap();
    let section = &html[..at];
    let last = section.rfind("casing150").unwrap();
    assert!(
        section.rfind("azi330").is_none_or(|i| i < last),
        "the mark is in casing150's section"
    );
    assert!(!html.contains("(σ on the scale prior)"));
    // Without a reference the shared fit is refused as by `correct`.
    let o = magfix()
        .args([
            "report",
            p_str(&input),
            "-o",
            p_str(&dir.path().join("r2.html")),
            "--shared-interference",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}
