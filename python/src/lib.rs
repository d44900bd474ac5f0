//! `magfix._magfix`: the extension module under the `magfix` Python
//! package (`python/magfix/`), which is the public API.
//!
//! A thin layer with no numerics of its own: arguments are checked against
//! the command line's ranges (`magfix_cli::opts`) and turned into the
//! facade's options; the survey's columns are read by
//! `magfix_cli::frame` with the file reader's rules and corrected by the
//! facade; the added columns come back as NumPy arrays and the summaries
//! as the JSON `magfix correct --summary` writes. The GIL is released
//! while Rust works, and a panic is caught and raised as an exception.

use magfix::core::{AxisMap, BUnit, GUnit};
use magfix::geomag::Model;
use magfix::simulate::{
    Disturbance, EarthField, EarthFrame, ErrorSpec, HardIronSpec, RotationSpec, WellSpec,
    simulate_rotation, simulate_well,
};
use magfix::{CorrectOptions, EpsChoice, Method};
use magfix_cli::frame::{
    FrameError, FrameInput, LabelColumn, NumberColumn, correct_frame, header_names, read_frame,
};
use magfix_cli::input::{InputError, ReadOptions, resolve_names};
use magfix_cli::opts::{self, Words};
use magfix_cli::output::to_json_checked;
use magfix_cli::refspec::{RefSpecError, ReferenceReport, ReferenceSpec};
use magfix_cli::run::{RunError, check_no_clash};
use magfix_cli::sim_spec;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::error::Error as StdError;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// An error and its causes, joined by ": " as the command line prints them.
fn chain(e: &dyn StdError) -> String {
    let mut m = e.to_string();
    let mut s = e.source();
    while let Some(c) = s {
        m.push_str(": ");
        m.push_str(&c.to_string());
        s = c.source();
    }
    m
}

/// `magfix.MagfixError(message, row=, line=, column=)`. `row` is the
/// 0-based data row of `line` (the header is line 1).
fn magfix_error(
    py: Python<'_>,
    message: String,
    line: Option<u64>,
    column: Option<String>,
) -> PyErr {
    let row = line.and_then(|l| l.checked_sub(magfix_cli::frame::FIRST_DATA_LINE));
    let make = || -> PyResult<PyErr> {
        let cls = py.import("magfix._errors")?.getattr("MagfixError")?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("row", row)?;
        kwargs.set_item("line", line)?;
        kwargs.set_item("column", column)?;
        Ok(PyErr::from_value(cls.call((message,), Some(&kwargs))?))
    };
    make().unwrap_or_else(|e| e)
}

/// Line and column of a reading error.
fn input_location(e: &InputError) -> (Option<u64>, Option<String>) {
    match e {
        InputError::NotUtf8 { line, column } => (Some(*line), column.clone()),
        InputError::MissingColumn { line, column, .. }
        | InputError::EmptyCell { line, column, .. }
        | InputError::NotNumber { line, column, .. }
        | InputError::NonFinite { line, column, .. }
        | InputError::TooManyStations { line, column, .. }
        | InputError::UnclosedQuote { line, column, .. }
        | InputError::GroupReappears { line, column, .. } => (Some(*line), Some(column.clone())),
        InputError::DuplicateColumn { line, name, .. } => (Some(*line), Some(name.clone())),
        InputError::ZeroGravity { line, columns } | InputError::ZeroField { line, columns } => {
            (Some(*line), Some(columns.clone()))
        }
        InputError::Ragged { line, .. } => (Some(*line), None),
        _ => (None, None),
    }
}

/// The Python binding's words for what to give to get past an error: the
/// command line's hints name its flags.
fn python_hint(e: &magfix::PipelineError) -> &'static str {
    match e {
        magfix::PipelineError::UnknownGUnit { .. } => "give g_unit='g', 'mps2' or 'mg'",
        magfix::PipelineError::UnknownBUnit { .. } => "give b_unit='nt', 'ut' or 'gauss'",
        _ => {
            "give a reference: field_nt=F, dip_deg=D, or lat=, lon=, date= for a geomagnetic model"
        }
    }
}

/// A run's error as `MagfixError`, with its line and column.
fn run_error(py: Python<'_>, e: RunError) -> PyErr {
    let e = match e {
        RunError::Pipeline {
            line,
            column,
            hint: Some(_),
            error,
        } => RunError::Pipeline {
            line,
            column,
            hint: Some(python_hint(&error)),
            error,
        },
        e => e,
    };
    if let RunError::Pipeline {
        error: error @ magfix::PipelineError::SharedNotApplicable { .. },
        ..
    } = &e
    {
        return magfix_error(
            py,
            format!(
                "{error} ({})",
                Words::Python.suggestion(magfix::OptionName::SharedInterference)
            ),
            None,
            None,
        );
    }
    let (line, column) = match &e {
        RunError::Input(i) => input_location(i),
        RunError::Pipeline { line, column, .. } => (*line, column.as_ref().map(|c| c.0.clone())),
        RunError::ColumnClash { name, .. } => (Some(1), Some(name.clone())),
        RunError::NonFinite { line, cell, .. } => (Some(*line), Some(cell.column.to_string())),
        _ => (None, None),
    };
    magfix_error(py, chain(&e), line, column)
}

/// `ValueError("<argument>: <message>")`.
fn bad_argument(name: &str, message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{name}: {message}"))
}

/// A value of `name` checked against the command line's range.
fn real(name: &str, v: Option<f64>, range: opts::Real) -> PyResult<Option<f64>> {
    v.map(|v| range.check(v).map_err(|e| bad_argument(name, e)))
        .transpose()
}

/// A whole number of `name` checked against the command line's range.
fn count<T: TryFrom<u64>>(
    name: &str,
    v: Option<i64>,
    range: opts::Count<T>,
) -> PyResult<Option<T>> {
    v.map(|v| {
        range
            .parse(&v.to_string())
            .map_err(|e| bad_argument(name, e))
    })
    .transpose()
}

/// A name parsed by the type's `FromStr` (the command line's parser).
fn parsed<T: std::str::FromStr>(name: &str, v: Option<&str>) -> PyResult<Option<T>>
where
    T::Err: std::fmt::Display,
{
    v.map(|s| s.parse::<T>().map_err(|e| bad_argument(name, e)))
        .transpose()
}

/// A name parsed by the command line's parser `parse`.
fn parsed_with<T>(
    name: &str,
    v: Option<&str>,
    parse: impl Fn(&str) -> Result<T, String>,
) -> PyResult<Option<T>> {
    v.map(|s| parse(s).map_err(|e| bad_argument(name, e)))
        .transpose()
}

/// `reference_kind`, `reference_sigma_nt`, `reference_dip_sigma_deg`.
struct ReferenceArgs<'a> {
    kind: Option<&'a str>,
    sigma_nt: Option<f64>,
    dip_sigma_deg: Option<f64>,
}

/// A date as `YYYY-MM-DD`.
fn date(v: Option<&str>) -> PyResult<Option<opts::Date>> {
    v.map(|s| opts::DATE.parse(s).map_err(|e| bad_argument("date", e)))
        .transpose()
}

/// The binding's words for a reference that cannot be resolved.
fn refspec_error(e: RefSpecError) -> PyErr {
    match e {
        RefSpecError::Ambiguous => PyValueError::new_err(
            "give the reference either as field_nt and dip_deg, or as lat, lon and date (not both, and not in part)",
        ),
        RefSpecError::OrientationWithoutField => PyValueError::new_err(
            "declination_deg and grid_convergence_deg need a reference field: give field_nt and dip_deg, or lat, lon and date",
        ),
        RefSpecError::DateOutsideModel {
            date,
            model,
            start,
            end,
        } => bad_argument(
            "date",
            format!(
                "{date}: outside the validity of {model} ({start} to {end}); give model='igrf14' or another date"
            ),
        ),
        RefSpecError::Field(e) => bad_argument("field_nt/dip_deg", chain(&e)),
        RefSpecError::Declination(e) => bad_argument("declination_deg", chain(&e)),
        RefSpecError::GridConvergence(e) => bad_argument("grid_convergence_deg", chain(&e)),
        e => PyValueError::new_err(chain(&e)),
    }
}

/// Runs `f` without the GIL, on a pool of `threads` workers (rayon's
/// global pool without), with a panic caught as a `RuntimeError`.
fn run_detached<T: Send>(
    py: Python<'_>,
    threads: Option<u16>,
    f: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    let out = py.detach(|| {
        catch_unwind(AssertUnwindSafe(|| match threads {
            None => Ok(f()),
            Some(n) => rayon::ThreadPoolBuilder::new()
                .num_threads(usize::from(n))
                .build()
                .map(|pool| pool.install(f))
                .map_err(|e| format!("cannot start the worker threads: {e}")),
        }))
    });
    match out {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(msg)) => Err(PyRuntimeError::new_err(msg)),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            Err(PyRuntimeError::new_err(format!(
                "internal error in magfix: {what} (please report this input)"
            )))
        }
    }
}

/// The columns of the header rules: `{"names": [...], "required": [6
/// indices], "station": i|None, "md": i|None, "group": i|None}` for the
/// data's column names, or `MagfixError` (missing or duplicate columns).
#[pyfunction]
#[pyo3(signature = (names, group_by=None))]
fn columns<'py>(
    py: Python<'py>,
    names: Vec<String>,
    group_by: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let names = header_names(&names);
    let c = resolve_names(&names, 1, group_by).map_err(|e| run_error(py, RunError::Input(e)))?;
    let d = PyDict::new(py);
    d.set_item("names", names)?;
    d.set_item("required", c.required.to_vec())?;
    d.set_item("station", c.station)?;
    d.set_item("md", c.md)?;
    d.set_item("group", c.group)?;
    Ok(d)
}

/// A numeric column as Python hands it over: float64 array or text cells.
#[derive(FromPyObject)]
enum NumberArg<'py> {
    Floats(PyReadonlyArray1<'py, f64>),
    Texts(Vec<String>),
}

/// A label column: codes (int64) and their texts.
#[derive(FromPyObject)]
struct LabelArg<'py>(PyReadonlyArray1<'py, i64>, Vec<String>);

/// Owned copies of the arrays that are not contiguous (read without
/// copying otherwise).
enum Held<'a> {
    Borrowed(NumberColumn<'a>),
    Copied(Vec<f64>),
    Texts(&'a [String]),
}

impl<'a> Held<'a> {
    fn new(a: &'a NumberArg<'_>) -> Self {
        match a {
            NumberArg::Floats(v) => match v.as_slice() {
                Ok(s) => Held::Borrowed(NumberColumn::Floats(s)),
                Err(_) => Held::Copied(v.as_array().to_vec()),
            },
            NumberArg::Texts(t) => Held::Texts(t),
        }
    }

    fn column(&self) -> NumberColumn<'_> {
        match self {
            Held::Borrowed(c) => *c,
            Held::Copied(v) => NumberColumn::Floats(v),
            Held::Texts(t) => NumberColumn::Texts(t),
        }
    }
}

/// The codes of a label column as a slice (copied when not contiguous).
fn codes<'a>(l: &'a LabelArg<'_>, copy: &'a mut Option<Vec<i64>>) -> &'a [i64] {
    match l.0.as_slice() {
        Ok(s) => s,
        Err(_) => copy.insert(l.0.as_array().to_vec()),
    }
}

/// Why a correction failed: the run's error (the command line's), or an
/// internal one (the package passed columns that do not fit the names).
enum Failure {
    Run(RunError),
    Internal(String),
}

/// The correction options from the keyword arguments; each is checked
/// against the command line's range and named when refused.
// The struct update keeps this compiling when the facade adds options.
#[allow(clippy::too_many_arguments, clippy::needless_update)]
fn correct_options(
    method: &str,
    reference: ReferenceSpec,
    g_unit: Option<&str>,
    b_unit: Option<&str>,
    eps_nt: Option<&Bound<'_, PyAny>>,
    min_samples: Option<i64>,
    msa_terms: Option<&str>,
    min_inc_deg: Option<f64>,
    tol_g_mg: Option<f64>,
    tol_b_nt: Option<f64>,
    tol_dip_deg: Option<f64>,
    xy_scale_sigma: Option<f64>,
    uncertainty: ReferenceArgs<'_>,
    split_runs: bool,
    shared_interference: bool,
) -> PyResult<CorrectOptions> {
    let method: Method = method.parse().map_err(|e| bad_argument("method", e))?;
    let resolved = reference.resolve().map_err(refspec_error)?;
    if matches!(method, Method::Msa | Method::ShortCollar) && resolved.is_none() {
        return Err(bad_argument(
            "method",
            format!(
                "'{method}' needs a reference field: give field_nt and dip_deg, or lat, lon and date"
            ),
        ));
    }
    opts::shared_applies(
        shared_interference,
        Some(method),
        resolved.is_some(),
        Words::Python,
    )
    .map_err(|e| PyValueError::new_err(e.0))?;
    let reference_uncertainty = opts::reference_uncertainty(
        parsed_with(
            "reference_kind",
            uncertainty.kind,
            opts::parse_reference_kind,
        )?,
        real(
            "reference_sigma_nt",
            uncertainty.sigma_nt,
            opts::REFERENCE_SIGMA_NT,
        )?,
        real(
            "reference_dip_sigma_deg",
            uncertainty.dip_sigma_deg,
            opts::REFERENCE_SIGMA_DIP_DEG,
        )?,
        Words::Python,
    )
    .map_err(|e| PyValueError::new_err(e.0))?;
    let eps = match eps_nt {
        None => EpsChoice::Auto,
        Some(v) => match v.extract::<&str>() {
            Ok(s) if s.trim().eq_ignore_ascii_case("auto") => EpsChoice::Auto,
            Ok(s) => {
                return Err(bad_argument(
                    "eps_nt",
                    format!("'{s}' is not 'auto' or a number"),
                ));
            }
            Err(_) => {
                let x: f64 = v.extract().map_err(|_| {
                    pyo3::exceptions::PyTypeError::new_err("eps_nt: expected a number or 'auto'")
                })?;
                EpsChoice::Fixed(
                    opts::EPS_FIXED_NT
                        .check(x)
                        .map_err(|e| bad_argument("eps_nt", e))?,
                )
            }
        },
    };
    let d = CorrectOptions::default();
    let o = CorrectOptions {
        method,
        reference: resolved.map(|r| r.reference),
        eps,
        min_samples: count("min_samples", min_samples, opts::MIN_SAMPLES)?,
        g_unit: parsed::<GUnit>("g_unit", g_unit)?,
        b_unit: parsed::<BUnit>("b_unit", b_unit)?,
        tolerances: magfix::core::QcTolerances {
            g_mg: real("tol_g_mg", tol_g_mg, opts::TOL_G_MG)?.unwrap_or(d.tolerances.g_mg),
            b_nt: real("tol_b_nt", tol_b_nt, opts::TOL_B_NT)?.unwrap_or(d.tolerances.b_nt),
            dip_deg: real("tol_dip_deg", tol_dip_deg, opts::TOL_DIP_DEG)?
                .unwrap_or(d.tolerances.dip_deg),
        },
        min_inc_deg: real("min_inc_deg", min_inc_deg, opts::MIN_INC_DEG)?.unwrap_or(d.min_inc_deg),
        msa_terms: msa_terms
            .map(|s| opts::parse_msa_terms(s).map_err(|e| bad_argument("msa_terms", e)))
            .transpose()?
            .unwrap_or_default(),
        xy_scale_sigma: real("xy_scale_sigma", xy_scale_sigma, opts::XY_SCALE_SIGMA)?
            .unwrap_or(d.xy_scale_sigma),
        reference_uncertainty,
        split_runs,
        shared_interference,
        ..d
    };
    // The library's own check, as a net under the ranges above.
    o.validate()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(o)
}

/// The reference field from the keyword arguments, each range-checked.
#[allow(clippy::too_many_arguments)]
fn reference_spec(
    field_nt: Option<f64>,
    dip_deg: Option<f64>,
    declination_deg: Option<f64>,
    grid_convergence_deg: Option<f64>,
    lat: Option<f64>,
    lon: Option<f64>,
    date_text: Option<&str>,
    altitude_m: Option<f64>,
    model: Option<&str>,
) -> PyResult<ReferenceSpec> {
    Ok(ReferenceSpec {
        field_nt: real("field_nt", field_nt, opts::FIELD_NT)?,
        dip_deg: real("dip_deg", dip_deg, opts::DIP_DEG)?,
        lat: real("lat", lat, opts::LAT_DEG)?,
        lon: real("lon", lon, opts::LON_DEG)?,
        date: date(date_text)?,
        altitude_m: real("altitude_m", altitude_m, opts::ALTITUDE_M)?,
        model: parsed::<Model>("model", model)?,
        declination_deg: real("declination_deg", declination_deg, opts::DECLINATION_DEG)?,
        grid_convergence_deg: real(
            "grid_convergence_deg",
            grid_convergence_deg,
            opts::GRID_CONVERGENCE_DEG,
        )?,
    })
}

/// Corrects a survey given as columns. `readings` are gx, gy, gz, bx, by,
/// bz (float64 arrays or lists of text cells), `md` likewise, `station`
/// and `group` as (codes, texts); which columns they are comes from
/// [`columns`] on the same `names`. Returns `{"columns": {name: array},
/// "qc_codes": int32 array, "qc_texts": [str], "summaries": JSON text}`.
/// With `check_clash` (correct, not qc) an input column named like an
/// added column is refused.
#[pyfunction]
#[pyo3(signature = (
    names, readings, md=None, station=None, group=None, *, group_by=None, check_clash=true,
    method="auto", field_nt=None, dip_deg=None, declination_deg=None, grid_convergence_deg=None,
    lat=None, lon=None, date=None, altitude_m=None, model=None, g_unit=None, b_unit=None,
    axes=None, g_axes=None, b_axes=None, eps_nt=None, min_samples=None, msa_terms=None,
    threads=None, min_inc_deg=None, tol_g_mg=None, tol_b_nt=None, tol_dip_deg=None,
    xy_scale_sigma=None, reference_kind=None, reference_sigma_nt=None,
    reference_dip_sigma_deg=None, split_runs=false, shared_interference=false
))]
#[allow(clippy::too_many_arguments)]
fn correct<'py>(
    py: Python<'py>,
    names: Vec<String>,
    readings: Vec<NumberArg<'py>>,
    md: Option<NumberArg<'py>>,
    station: Option<LabelArg<'py>>,
    group: Option<LabelArg<'py>>,
    group_by: Option<&str>,
    check_clash: bool,
    method: &str,
    field_nt: Option<f64>,
    dip_deg: Option<f64>,
    declination_deg: Option<f64>,
    grid_convergence_deg: Option<f64>,
    lat: Option<f64>,
    lon: Option<f64>,
    date: Option<&str>,
    altitude_m: Option<f64>,
    model: Option<&str>,
    g_unit: Option<&str>,
    b_unit: Option<&str>,
    axes: Option<&str>,
    g_axes: Option<&str>,
    b_axes: Option<&str>,
    eps_nt: Option<Bound<'py, PyAny>>,
    min_samples: Option<i64>,
    msa_terms: Option<&str>,
    threads: Option<i64>,
    min_inc_deg: Option<f64>,
    tol_g_mg: Option<f64>,
    tol_b_nt: Option<f64>,
    tol_dip_deg: Option<f64>,
    xy_scale_sigma: Option<f64>,
    reference_kind: Option<&str>,
    reference_sigma_nt: Option<f64>,
    reference_dip_sigma_deg: Option<f64>,
    split_runs: bool,
    shared_interference: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let reference = reference_spec(
        field_nt,
        dip_deg,
        declination_deg,
        grid_convergence_deg,
        lat,
        lon,
        date,
        altitude_m,
        model,
    )?;
    let opts = correct_options(
        method,
        reference,
        g_unit,
        b_unit,
        eps_nt.as_ref(),
        min_samples,
        msa_terms,
        min_inc_deg,
        tol_g_mg,
        tol_b_nt,
        tol_dip_deg,
        xy_scale_sigma,
        ReferenceArgs {
            kind: reference_kind,
            sigma_nt: reference_sigma_nt,
            dip_sigma_deg: reference_dip_sigma_deg,
        },
        split_runs,
        shared_interference,
    )?;
    let threads = count("threads", threads, opts::THREADS)?;
    if axes.is_some() && (g_axes.is_some() || b_axes.is_some()) {
        return Err(PyValueError::new_err(
            "axes: cannot be combined with g_axes or b_axes",
        ));
    }
    let axis = |name: &str, v: Option<&str>| -> PyResult<AxisMap> {
        Ok(parsed::<AxisMap>(name, v)?.unwrap_or_default())
    };
    let read = ReadOptions {
        g_axes: axis("axes", axes).and_then(|a| {
            if axes.is_some() {
                Ok(a)
            } else {
                axis("g_axes", g_axes)
            }
        })?,
        b_axes: axis("axes", axes).and_then(|a| {
            if axes.is_some() {
                Ok(a)
            } else {
                axis("b_axes", b_axes)
            }
        })?,
        ..ReadOptions::default()
    };
    let [r0, r1, r2, r3, r4, r5]: [NumberArg<'py>; 6] = readings
        .try_into()
        .map_err(|_| PyValueError::new_err("readings: six columns are required"))?;
    let readings = [&r0, &r1, &r2, &r3, &r4, &r5];
    let held = readings.map(Held::new);
    let md_held = md.as_ref().map(Held::new);
    let (mut station_copy, mut group_copy) = (None, None);
    let station_col = station.as_ref().map(|l| LabelColumn {
        codes: codes(l, &mut station_copy),
        labels: &l.1,
    });
    let group_col = group.as_ref().map(|l| LabelColumn {
        codes: codes(l, &mut group_copy),
        labels: &l.1,
    });
    let names = header_names(&names);
    let input = FrameInput {
        names: &names,
        group_by,
        readings: [0, 1, 2, 3, 4, 5].map(|i| held[i].column()),
        md: md_held.as_ref().map(Held::column),
        station: station_col,
        group: group_col,
    };
    let result = run_detached(py, threads, || -> Result<_, Failure> {
        if check_clash {
            resolve_names(&names, 1, group_by).map_err(|e| Failure::Run(e.into()))?;
            check_no_clash(&names).map_err(Failure::Run)?;
        }
        let survey = read_frame(&input, &read).map_err(|e| match e {
            FrameError::Input(i) => Failure::Run(i.into()),
            e => Failure::Internal(e.to_string()),
        })?;
        correct_frame(&survey, &opts).map_err(Failure::Run)
    })?;
    let (cols, summaries) = match result {
        Ok(v) => v,
        Err(Failure::Run(e)) => return Err(run_error(py, e)),
        Err(Failure::Internal(e)) => return Err(PyRuntimeError::new_err(e)),
    };
    let json = to_json_checked(&summaries).map_err(|e| {
        magfix_error(
            py,
            format!(
                "internal error: the summary cannot be written: {}",
                chain(&e)
            ),
            None,
            None,
        )
    })?;
    // The warnings as the command prints them (group, text), with the
    // arguments' names for the options they name (the summaries keep the
    // command's text).
    let warnings = PyList::empty(py);
    for s in &summaries {
        for w in &s.warnings {
            warnings.append(Words::Python.warning(&s.group, w))?;
        }
    }
    let magfix_cli::output::AddedColumns {
        inc_deg,
        azi_raw_deg,
        azi_deg,
        azi_true_deg,
        azi_grid_deg,
        azi_sigma_deg,
        gtf_deg,
        bx_corr,
        by_corr,
        bz_corr,
        g_total,
        b_total,
        dip_deg,
        noise,
        cluster,
        qc_codes,
        qc_texts,
        ..
    } = cols;
    let out = PyDict::new(py);
    let c = PyDict::new(py);
    for (name, v) in [
        ("inc_deg", inc_deg),
        ("azi_raw_deg", azi_raw_deg),
        ("azi_deg", azi_deg),
        ("azi_true_deg", azi_true_deg),
        ("azi_grid_deg", azi_grid_deg),
        ("azi_sigma_deg", azi_sigma_deg),
        ("gtf_deg", gtf_deg),
        ("bx_corr", bx_corr),
        ("by_corr", by_corr),
        ("bz_corr", bz_corr),
        ("g_total", g_total),
        ("b_total", b_total),
        ("dip_deg", dip_deg),
    ] {
        c.set_item(name, PyArray1::from_vec(py, v))?;
    }
    c.set_item("noise", PyArray1::from_vec(py, noise))?;
    // An empty cluster cell is NaN, as pandas reads the CSV's empty cell.
    let cluster: Vec<f64> = cluster
        .into_iter()
        .map(|c| c.map_or(f64::NAN, f64::from))
        .collect();
    c.set_item("cluster", PyArray1::from_vec(py, cluster))?;
    out.set_item("columns", c)?;
    out.set_item("qc_codes", PyArray1::from_vec(py, qc_codes))?;
    out.set_item("qc_texts", PyList::new(py, qc_texts)?)?;
    out.set_item("summaries", String::from_utf8_lossy(&json).into_owned())?;
    out.set_item("warnings", warnings)?;
    Ok(out)
}

/// The field of a geomagnetic model as `magfix reference --format json`
/// writes it (JSON text).
#[pyfunction]
#[pyo3(signature = (lat, lon, date, altitude_m=0.0, model=None))]
fn reference(
    py: Python<'_>,
    lat: f64,
    lon: f64,
    date: &str,
    altitude_m: f64,
    model: Option<&str>,
) -> PyResult<String> {
    let lat = opts::LAT_DEG
        .check(lat)
        .map_err(|e| bad_argument("lat", e))?;
    let lon = opts::LON_DEG
        .check(lon)
        .map_err(|e| bad_argument("lon", e))?;
    let altitude_m = opts::ALTITUDE_M
        .check(altitude_m)
        .map_err(|e| bad_argument("altitude_m", e))?;
    let date = opts::DATE
        .parse(date)
        .map_err(|e| bad_argument("date", e))?;
    let model = parsed::<Model>("model", model)?;
    let report = run_detached(py, None, || {
        ReferenceReport::new(lat, lon, &date, altitude_m, model)
    })?
    .map_err(refspec_error)?;
    let json = to_json_checked(&report).map_err(|e| PyRuntimeError::new_err(chain(&e)))?;
    Ok(String::from_utf8_lossy(&json).into_owned())
}

/// The keyword arguments of `magfix.simulate`, taken one by one and
/// checked against the command line's ranges; what is left is refused.
struct SimArgs<'py> {
    d: Bound<'py, PyDict>,
}

impl<'py> SimArgs<'py> {
    fn take(&self, name: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        let v = self.d.get_item(name)?;
        if v.is_some() {
            self.d.del_item(name)?;
        }
        Ok(v.filter(|v| !v.is_none()))
    }

    fn number(name: &str, v: &Bound<'py, PyAny>) -> PyResult<f64> {
        if v.is_instance_of::<pyo3::types::PyBool>() {
            return Err(type_error(name, "a number", v));
        }
        v.extract::<f64>()
            .map_err(|_| type_error(name, "a number", v))
    }

    fn real(&self, name: &str, range: opts::Real) -> PyResult<Option<f64>> {
        self.take(name)?
            .map(|v| {
                range
                    .check(Self::number(name, &v)?)
                    .map_err(|e| bad_argument(name, e))
            })
            .transpose()
    }

    fn count<T: TryFrom<u64>>(&self, name: &str, range: opts::Count<T>) -> PyResult<Option<T>> {
        self.take(name)?
            .map(|v| {
                if v.is_instance_of::<pyo3::types::PyBool>()
                    || !v.is_instance_of::<pyo3::types::PyInt>()
                {
                    return Err(type_error(name, "a whole number", &v));
                }
                range
                    .parse(&v.str()?.to_string())
                    .map_err(|e| bad_argument(name, e))
            })
            .transpose()
    }

    fn numbers(&self, name: &str) -> PyResult<Option<Vec<f64>>> {
        self.take(name)?
            .map(|v| {
                if v.is_instance_of::<pyo3::types::PyString>() {
                    return Err(type_error(name, "a sequence of numbers", &v));
                }
                let items: Vec<Bound<'py, PyAny>> = v
                    .try_iter()
                    .map_err(|_| type_error(name, "a sequence of numbers", &v))?
                    .collect::<PyResult<_>>()?;
                items.iter().map(|x| Self::number(name, x)).collect()
            })
            .transpose()
    }

    fn list<const N: usize>(
        &self,
        name: &str,
        range: opts::RealList<N>,
    ) -> PyResult<Option<[f64; N]>> {
        self.numbers(name)?
            .map(|v| {
                let a: [f64; N] = v.try_into().map_err(|v: Vec<f64>| {
                    bad_argument(
                        name,
                        format!("expected {N} numbers, got {}; valid: {range}", v.len()),
                    )
                })?;
                range.check(a).map_err(|e| bad_argument(name, e))
            })
            .transpose()
    }

    fn flag(&self, name: &str) -> PyResult<bool> {
        match self.take(name)? {
            None => Ok(false),
            Some(v) if v.is_instance_of::<pyo3::types::PyBool>() => v.extract(),
            Some(v) => Err(type_error(name, "True or False", &v)),
        }
    }

    fn text(&self, name: &str) -> PyResult<Option<String>> {
        self.take(name)?
            .map(|v| {
                v.extract::<String>()
                    .map_err(|_| type_error(name, "a str", &v))
            })
            .transpose()
    }

    /// `TypeError` for an argument `simulate` does not take.
    fn finish(self, kind: &str) -> PyResult<()> {
        match self.d.keys().iter().next() {
            None => Ok(()),
            Some(k) => Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "simulate('{kind}') got an unexpected keyword argument {}",
                k.repr()?
            ))),
        }
    }
}

/// `TypeError("<argument>: expected <what>, got <type>")`.
fn type_error(name: &str, what: &str, v: &Bound<'_, PyAny>) -> PyErr {
    let t = v
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_default();
    pyo3::exceptions::PyTypeError::new_err(format!("{name}: expected {what}, got {t}"))
}

/// The errors of `magfix simulate`'s options (shared by both geometries),
/// over `defaults` (the geometry's).
fn sim_errors(a: &SimArgs<'_>, defaults: &ErrorSpec) -> PyResult<ErrorSpec> {
    let random = a.flag("hard_iron_random")?;
    let fixed = a.list("hard_iron_nt", opts::HARD_IRON_NT)?;
    if random && fixed.is_some() {
        return Err(PyValueError::new_err(
            "hard_iron_nt: cannot be combined with hard_iron_random=True",
        ));
    }
    let default_fixed = match defaults.hard_iron {
        HardIronSpec::Fixed(v) => v,
        HardIronSpec::Random { .. } => [0.0; 3],
    };
    let d = defaults;
    Ok(ErrorSpec {
        hard_iron: sim_spec::hard_iron(
            random,
            fixed.unwrap_or(default_fixed),
            a.real("hard_iron_radial_max_nt", opts::HARD_IRON_RADIAL_MAX_NT)?
                .unwrap_or(sim_spec::DEFAULT_HARD_IRON_RADIAL_MAX_NT),
            a.list("hard_iron_axial_range_nt", opts::HARD_IRON_AXIAL_RANGE_NT)?
                .unwrap_or(sim_spec::DEFAULT_HARD_IRON_AXIAL_RANGE_NT),
        ),
        soft_iron_scale: a
            .list("soft_iron_scale", opts::SOFT_IRON_SCALE)?
            .unwrap_or(d.soft_iron_scale),
        soft_iron_cross: a
            .real("soft_iron_cross", opts::SOFT_IRON_CROSS)?
            .unwrap_or(d.soft_iron_cross),
        noise_nt: a.real("noise_nt", opts::NOISE_NT)?.unwrap_or(d.noise_nt),
        noise_g: a.real("noise_g", opts::NOISE_G)?.unwrap_or(d.noise_g),
        spike_fraction: a
            .real("spike_fraction", opts::SPIKE_FRACTION)?
            .unwrap_or(d.spike_fraction),
        spike_nt: a.list("spike_nt", opts::SPIKE_NT)?.unwrap_or(d.spike_nt),
        bursts: a.count("bursts", opts::BURSTS)?.unwrap_or(d.bursts),
        burst_len: a
            .count("burst_len", opts::BURST_LEN)?
            .unwrap_or(d.burst_len),
        burst_nt: a.list("burst_nt", opts::BURST_NT)?.unwrap_or(d.burst_nt),
    })
}

/// The reference field and G unit of a simulation.
fn sim_field(
    a: &SimArgs<'_>,
    d: &magfix::core::Reference,
    g: GUnit,
) -> PyResult<(magfix::core::Reference, GUnit)> {
    let f = a
        .real("field_nt", opts::SIM_FIELD_NT)?
        .unwrap_or(d.total_nt());
    let dip = a.real("dip_deg", opts::SIM_DIP_DEG)?.unwrap_or(d.dip_deg());
    let r =
        magfix::core::Reference::new(f, dip).map_err(|e| bad_argument("field_nt/dip_deg", e))?;
    let g = parsed::<GUnit>("g_unit", a.text("g_unit")?.as_deref())?.unwrap_or(g);
    Ok((r, g))
}

/// `magfix simulate rotation|well` without files: `{"groups": [label],
/// "rows": {name: array}, "truth": {name: array}, "params": JSON text,
/// "g_unit": str}`. The arguments are the command's options (`params`,
/// keyword names), with its defaults and ranges.
#[pyfunction]
fn simulate<'py>(
    py: Python<'py>,
    kind: &str,
    params: Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    let a = SimArgs { d: params.copy()? };
    let seed = a
        .count("seed", opts::SEED)?
        .unwrap_or(sim_spec::DEFAULT_SEED);
    let (spec, well) = match kind {
        "rotation" => {
            let d = RotationSpec::default();
            let (reference, g_unit) = sim_field(&a, &d.reference, d.g_unit)?;
            let errors = sim_errors(&a, &d.errors)?;
            let earth = a.list("earth_field_nt", opts::EARTH_FIELD_NT)?;
            let frame = a.text("earth_field_frame")?;
            let frame = match (frame.as_deref().map(str::trim), earth) {
                (Some(_), None) => {
                    return Err(PyValueError::new_err(
                        "earth_field_frame: needs earth_field_nt",
                    ));
                }
                (None | Some("bearing"), _) => EarthFrame::Bearing,
                (Some("ned"), _) => EarthFrame::Ned,
                (Some(o), _) => {
                    return Err(bad_argument(
                        "earth_field_frame",
                        format!("'{o}' is not 'bearing' or 'ned'"),
                    ));
                }
            };
            let azimuths = a
                .numbers("azimuths_deg")?
                .map(|v| {
                    v.into_iter()
                        .map(|x| {
                            opts::SIM_AZIMUTH_DEG
                                .check(x)
                                .map_err(|e| bad_argument("azimuths_deg", e))
                        })
                        .collect::<PyResult<Vec<f64>>>()
                })
                .transpose()?;
            let spec = RotationSpec {
                reference,
                g_unit,
                inc_deg: a.real("inc_deg", opts::SIM_INC_DEG)?.unwrap_or(d.inc_deg),
                azimuths_deg: azimuths.unwrap_or(d.azimuths_deg),
                toolface_step_deg: a
                    .real("toolface_step_deg", opts::TOOLFACE_STEP_DEG)?
                    .unwrap_or(d.toolface_step_deg),
                toolface_start_deg: a
                    .real("toolface_start_deg", opts::TOOLFACE_START_DEG)?
                    .unwrap_or(d.toolface_start_deg),
                samples_per_station: a
                    .count("samples_per_station", opts::SAMPLES_PER_STATION)?
                    .unwrap_or(d.samples_per_station),
                errors,
                earth_field: earth.map(|nt| EarthField { nt, frame }),
            };
            (Spec::Rotation(spec), false)
        }
        "well" => {
            let d = WellSpec::default();
            let (reference, g_unit) = sim_field(&a, &d.reference, d.g_unit)?;
            let errors = sim_errors(&a, &d.errors)?;
            let stations = a.count("stations", opts::STATIONS)?.unwrap_or(d.stations);
            let runs = a.count("runs", opts::RUNS)?.unwrap_or(d.runs);
            let disturbed_stations = a
                .count("disturbed_stations", opts::DISTURBED_STATIONS)?
                .unwrap_or(0);
            let disturbed_start = a
                .count("disturbed_start", opts::DISTURBED_STATIONS)?
                .unwrap_or(0);
            let ned = a
                .list("disturbed_ned_nt", opts::DISTURBED_NED_NT)?
                .unwrap_or(sim_spec::DEFAULT_DISTURBED_NED_NT);
            sim_spec::check_well(
                stations,
                runs,
                disturbed_start,
                disturbed_stations,
                Words::Python,
            )
            .map_err(|e| PyValueError::new_err(e.0))?;
            let spec = WellSpec {
                reference,
                g_unit,
                stations,
                runs,
                md_start_m: a
                    .real("md_start_m", opts::MD_START_M)?
                    .unwrap_or(d.md_start_m),
                md_step_m: a.real("md_step_m", opts::MD_STEP_M)?.unwrap_or(d.md_step_m),
                start_inc_deg: a
                    .real("start_inc_deg", opts::WELL_INC_DEG)?
                    .unwrap_or(d.start_inc_deg),
                build_deg_per_30m: a
                    .real("build_deg_per_30m", opts::RATE_DEG_PER_30M)?
                    .unwrap_or(d.build_deg_per_30m),
                max_inc_deg: a
                    .real("max_inc_deg", opts::WELL_INC_DEG)?
                    .unwrap_or(d.max_inc_deg),
                start_azi_deg: a
                    .real("start_azi_deg", opts::WELL_AZIMUTH_DEG)?
                    .unwrap_or(d.start_azi_deg),
                turn_deg_per_30m: a
                    .real("turn_deg_per_30m", opts::RATE_DEG_PER_30M)?
                    .unwrap_or(d.turn_deg_per_30m),
                disturbance: (disturbed_stations > 0).then_some(Disturbance {
                    start: disturbed_start,
                    count: disturbed_stations,
                    ned_nt: ned,
                }),
                errors,
                ..d
            };
            (Spec::Well(spec), true)
        }
        other => {
            return Err(bad_argument(
                "kind",
                format!("'{other}' is not 'rotation' or 'well'"),
            ));
        }
    };
    a.finish(kind)?;
    let sim = run_detached(py, None, || match &spec {
        Spec::Rotation(s) => simulate_rotation(s, seed)
            .map_err(|e| sim_spec::refused(e, sim_spec::ROTATION_ROWS_FROM, Words::Python)),
        Spec::Well(s) => simulate_well(s, seed)
            .map_err(|e| sim_spec::refused(e, sim_spec::WELL_ROWS_FROM, Words::Python)),
    })?
    .map_err(|e| PyValueError::new_err(e.0))?;
    // The command's files refuse a non-finite value through their
    // formatter; the arrays are not formatted, so they are checked here.
    if let Some(e) = sim_spec::non_finite(&sim) {
        return Err(PyRuntimeError::new_err(e.to_string()));
    }
    let n = sim.rows.len();
    let rows = PyDict::new(py);
    let group: Vec<i64> = sim.rows.iter().map(|r| r.group as i64).collect();
    let station: Vec<i64> = sim.rows.iter().map(|r| r.station as i64).collect();
    rows.set_item("group", PyArray1::from_vec(py, group.clone()))?;
    rows.set_item("station", PyArray1::from_vec(py, station.clone()))?;
    let third = if well {
        let md: Vec<f64> = sim.rows.iter().map(|r| r.md.unwrap_or(f64::NAN)).collect();
        ("md", PyArray1::from_vec(py, md).into_any())
    } else {
        let s: Vec<i64> = sim.rows.iter().map(|r| r.sample as i64).collect();
        ("sample", PyArray1::from_vec(py, s).into_any())
    };
    rows.set_item(third.0, &third.1)?;
    for (k, name) in ["gx", "gy", "gz"].iter().enumerate() {
        let v: Vec<f64> = sim.rows.iter().map(|r| r.reading.g[k]).collect();
        rows.set_item(*name, PyArray1::from_vec(py, v))?;
    }
    for (k, name) in ["bx", "by", "bz"].iter().enumerate() {
        let v: Vec<f64> = sim.rows.iter().map(|r| r.reading.b[k]).collect();
        rows.set_item(*name, PyArray1::from_vec(py, v))?;
    }
    let truth = PyDict::new(py);
    truth.set_item("group", PyArray1::from_vec(py, group))?;
    truth.set_item("station", PyArray1::from_vec(py, station))?;
    truth.set_item(third.0, third.1)?;
    let t = &sim.truth;
    let col =
        |f: &dyn Fn(&magfix::simulate::TruthRow) -> f64| -> Vec<f64> { t.iter().map(f).collect() };
    truth.set_item(
        "inc_deg",
        PyArray1::from_vec(py, col(&|r| r.attitude.inc_deg)),
    )?;
    truth.set_item(
        "azi_deg",
        PyArray1::from_vec(py, col(&|r| r.attitude.azi_deg)),
    )?;
    truth.set_item(
        "gtf_deg",
        PyArray1::from_vec(py, col(&|r| r.attitude.gtf_deg)),
    )?;
    let outlier: Vec<bool> = t
        .iter()
        .map(|r| r.kind != magfix::simulate::OutlierKind::None)
        .collect();
    truth.set_item("outlier", PyArray1::from_vec(py, outlier))?;
    let kinds: Vec<&str> = t.iter().map(|r| r.kind.as_str()).collect();
    truth.set_item("kind", PyList::new(py, kinds)?)?;
    truth.set_item(
        "azi_noise_only_deg",
        PyArray1::from_vec(py, col(&|r| r.azi_noise_only_deg.unwrap_or(f64::NAN))),
    )?;
    for (k, name) in ["offset_x_nt", "offset_y_nt", "offset_z_nt"]
        .iter()
        .enumerate()
    {
        truth.set_item(*name, PyArray1::from_vec(py, col(&|r| r.offset_nt[k])))?;
    }
    let json = to_json_checked(&sim.params).map_err(|e| PyRuntimeError::new_err(chain(&e)))?;
    let out = PyDict::new(py);
    out.set_item("groups", PyList::new(py, &sim.groups)?)?;
    out.set_item("rows", rows)?;
    out.set_item("truth", truth)?;
    out.set_item("params", String::from_utf8_lossy(&json).into_owned())?;
    out.set_item("n", n)?;
    Ok(out)
}

/// The input of `survey`: a frame's names, rows and columns, or a file.
enum SurveyIn<'a> {
    Frame(&'a [String], usize, Vec<(usize, Held<'a>)>),
    File(magfix_cli::survey::TextSource),
}

/// A simulation's spec.
enum Spec {
    Rotation(RotationSpec),
    Well(WellSpec),
}

/// The columns of a survey frame `magfix.survey` reads, by the header
/// rules of the command's station CSV: `{"numbers": [indices], "texts":
/// [indices]}` (numbers: float64 arrays or text cells; texts: text
/// cells), or `None` when the header is refused (`survey` raises that
/// error, after the arguments' own).
#[pyfunction]
#[pyo3(signature = (names, md_column=None, inc_column=None, azi_column=None, group_by=None))]
fn survey_columns<'py>(
    py: Python<'py>,
    names: Vec<String>,
    md_column: Option<String>,
    inc_column: Option<String>,
    azi_column: Option<String>,
    group_by: Option<String>,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    let cols = magfix_cli::survey::CsvColumns {
        md: md_column,
        inc: inc_column,
        azi: azi_column,
        group_by,
        delimiter: None,
    };
    let Ok(needs) = magfix_cli::survey::survey_frame_needs(&names, &cols) else {
        return Ok(None);
    };
    let d = PyDict::new(py);
    d.set_item("numbers", needs.numbers)?;
    d.set_item("texts", needs.texts)?;
    Ok(Some(d))
}

/// `magfix survey` on a frame (`frame`: `(names, rows, [(index, column)])`
/// with the columns `survey_columns` names, read as the command reads the
/// frame's CSV, named `input_name` in messages) or a file (`input_path`:
/// a station CSV, a `magfix correct` output or a WITSML file): `{"columns":
/// [(name, array | [str])], "summaries": JSON text}`. `correct_summary` is
/// the `--summary` JSON's text or a path; `error_model` a path.
#[pyfunction]
#[pyo3(signature = (
    input_name, frame=None, input_path=None, *, correct_summary_text=None,
    correct_summary_path=None, error_model_path=None, md_unit=None, azi_ref=None,
    md_column=None, inc_column=None, azi_column=None, group_by=None, delimiter=None,
    tool_code=None, reference_quality=None, gravity_mps2=None, sigma=None, tie_on=None,
    vs_azimuth_deg=None, field_nt=None, dip_deg=None, declination_deg=None,
    grid_convergence_deg=None, lat=None, lon=None, date=None, altitude_m=None, model=None
))]
#[allow(clippy::too_many_arguments)]
fn survey<'py>(
    py: Python<'py>,
    input_name: String,
    frame: Option<(Vec<String>, usize, Vec<(usize, NumberArg<'py>)>)>,
    input_path: Option<std::path::PathBuf>,
    correct_summary_text: Option<String>,
    correct_summary_path: Option<std::path::PathBuf>,
    error_model_path: Option<std::path::PathBuf>,
    md_unit: Option<&str>,
    azi_ref: Option<&str>,
    md_column: Option<String>,
    inc_column: Option<String>,
    azi_column: Option<String>,
    group_by: Option<String>,
    delimiter: Option<&str>,
    tool_code: Option<&str>,
    reference_quality: Option<&str>,
    gravity_mps2: Option<f64>,
    sigma: Option<f64>,
    tie_on: Option<Vec<f64>>,
    vs_azimuth_deg: Option<f64>,
    field_nt: Option<f64>,
    dip_deg: Option<f64>,
    declination_deg: Option<f64>,
    grid_convergence_deg: Option<f64>,
    lat: Option<f64>,
    lon: Option<f64>,
    date: Option<&str>,
    altitude_m: Option<f64>,
    model: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    use magfix_cli::survey::{
        ColumnValues, ReferenceQuality, Survey, SurveyFrame, SurveyOptions, SurveyRunError,
        TextSource, parse_tool_code,
    };
    let reference = reference_spec(
        field_nt,
        dip_deg,
        declination_deg,
        grid_convergence_deg,
        lat,
        lon,
        date,
        altitude_m,
        model,
    )?
    .resolve()
    .map_err(refspec_error)?
    .map(|r| r.reference);
    let delimiter = match delimiter {
        None => b',',
        Some("tab") | Some("\t") => b'\t',
        Some(d) if d.len() == 1 && d.is_ascii() && !matches!(d, "\"" | "\n" | "\r") => {
            d.as_bytes()[0]
        }
        Some(d) => {
            return Err(bad_argument(
                "delimiter",
                format!("'{d}' is not a single ASCII delimiter character (or 'tab')"),
            ));
        }
    };
    let tie_on = match tie_on {
        None => None,
        Some(v) => {
            let a: [f64; 4] = v.try_into().map_err(|v: Vec<f64>| {
                bad_argument(
                    "tie_on",
                    format!("expected 4 numbers (md, tvd, north, east), got {}", v.len()),
                )
            })?;
            Some(
                opts::TIE_ON
                    .check(a)
                    .map_err(|e| bad_argument("tie_on", e))?,
            )
        }
    };
    let o = SurveyOptions {
        md_unit: parsed("md_unit", md_unit)?,
        azi_ref: parsed("azi_ref", azi_ref)?,
        md_column,
        inc_column,
        azi_column,
        group_by,
        delimiter,
        correct_summary: match (correct_summary_text, correct_summary_path) {
            (Some(text), _) => Some(TextSource::Text {
                name: "correct_summary".to_string(),
                text,
            }),
            (None, Some(p)) => Some(TextSource::File(p)),
            (None, None) => None,
        },
        tool_code: parsed_with("tool_code", tool_code, parse_tool_code)?,
        error_model: error_model_path.map(TextSource::File),
        reference_quality: parsed::<ReferenceQuality>("reference_quality", reference_quality)?,
        gravity_mps2: real("gravity_mps2", gravity_mps2, opts::GRAVITY_MPS2)?,
        sigma: real("sigma", sigma, opts::SIGMA)?.unwrap_or(magfix_cli::survey::DEFAULT_SIGMA),
        tie_on,
        vs_azimuth_deg: real("vs_azimuth_deg", vs_azimuth_deg, opts::VS_AZIMUTH_DEG)?,
        reference,
    };
    // The frame's columns are read without copying where they are
    // contiguous float64.
    let input = match (frame.as_ref(), input_path) {
        (Some((names, rows, cols)), _) => SurveyIn::Frame(
            names,
            *rows,
            cols.iter().map(|(i, c)| (*i, Held::new(c))).collect(),
        ),
        (None, Some(p)) => SurveyIn::File(TextSource::File(p)),
        (None, None) => return Err(PyValueError::new_err("data: no survey given")),
    };
    let out = run_detached(py, None, || {
        let run = Survey::new(&o)?;
        match &input {
            SurveyIn::Frame(names, rows, cols) => {
                let frame = SurveyFrame {
                    names,
                    rows: *rows,
                    columns: cols.iter().map(|(i, c)| (*i, c.column())).collect(),
                };
                run.run_frame(&input_name, &frame)
            }
            SurveyIn::File(input) => run.run(input),
        }
    })?;
    let out = match out {
        Ok(v) => v,
        // The command's messages name its flags: here the arguments.
        Err(SurveyRunError::Usage(u)) => {
            return Err(PyValueError::new_err(Words::Python.translate(&u.0)));
        }
        Err(e @ SurveyRunError::Frame(_)) => return Err(PyRuntimeError::new_err(e.to_string())),
        Err(e) => {
            let at = e.input_location();
            return Err(magfix_error(
                py,
                Words::Python.translate(&chain(&e)),
                at.as_ref().map(|a| a.line),
                at.and_then(|a| a.column),
            ));
        }
    };
    let json = to_json_checked(&out.summaries).map_err(|e| {
        magfix_error(
            py,
            format!(
                "internal error: the summary cannot be written: {}",
                chain(&e)
            ),
            None,
            None,
        )
    })?;
    let cols = PyList::empty(py);
    for (name, v) in out.columns {
        let v = match v {
            ColumnValues::Numbers(x) => PyArray1::from_vec(py, x).into_any(),
            ColumnValues::Texts(t) => PyList::new(py, t)?.into_any(),
        };
        cols.append((name, v))?;
    }
    let d = PyDict::new(py);
    d.set_item("columns", cols)?;
    d.set_item("summaries", String::from_utf8_lossy(&json).into_owned())?;
    Ok(d)
}

/// The compiled part of the `magfix` package; use `magfix` itself.
#[pymodule]
fn _magfix(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(columns, m)?)?;
    m.add_function(wrap_pyfunction!(correct, m)?)?;
    m.add_function(wrap_pyfunction!(reference, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(survey, m)?)?;
    m.add_function(wrap_pyfunction!(survey_columns, m)?)?;
    // The CLI's own list, so the two cannot drift apart.
    m.add("ADDED_COLUMNS", magfix_cli::output::ADDED_COLUMNS.to_vec())?;
    // Every option a warning can name, as (field, flag, keyword): the
    // tests check each spelling is the command's flag and this package's
    // keyword.
    let options: Vec<(&str, &str, &str)> = magfix::OptionName::ALL
        .iter()
        .map(|&o| (o.field(), Words::Cli.option(o), Words::Python.option(o)))
        .collect();
    m.add("WARNING_OPTIONS", options)?;
    Ok(())
}
