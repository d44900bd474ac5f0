//! The WITSML 1.4.1 `trajectorys` reader: one group per `trajectory`, one
//! station per `trajectoryStation`, `md` / `incl` / `azi` with their `uom`.
//!
//! Elements are matched by their local name, so any namespace prefix (or
//! none) is read. Lengths are `m` or `ft`; angles `rad` or `dega`. An
//! element the reader needs and cannot use is an error naming the file's
//! line and column (as an editor counts them), the element and the
//! station's `uid`.
//!
//! ```
//! use magfix_cli::survey::witsml::read_witsml;
//! let xml = r#"<trajectorys xmlns="http://www.witsml.org/schemas/1series" version="1.4.1.1">
//!   <trajectory uid="t1"><name>MWD run 1</name><aziRef>true north</aziRef>
//!     <trajectoryStation uid="s1"><md uom="ft">1000</md><incl uom="dega">10</incl><azi uom="rad">1.5707963267948966</azi></trajectoryStation>
//!   </trajectory></trajectorys>"#;
//! let t = read_witsml(xml)?;
//! assert_eq!(t.len(), 1);
//! assert_eq!(t[0].name, "MWD run 1");
//! let s = &t[0].stations[0];
//! assert_eq!((s.md, s.md_unit.as_str()), (1000.0, "ft"));
//! assert!((s.azi_deg - 90.0).abs() < 1e-12 && s.inc_deg == 10.0);
//! # Ok::<(), magfix_cli::survey::witsml::WitsmlError>(())
//! ```

pub use super::place::XmlPlace;
use super::types::{AziRef, MdUnit};

/// Errors of [`read_witsml`].
///
/// ```
/// use magfix_cli::survey::witsml::{read_witsml, WitsmlError};
/// let e = read_witsml("<trajectorys><trajectory><trajectoryStation uid=\"a\"><md uom=\"m\">1</md>\
///     <incl uom=\"deg\">1</incl><azi uom=\"rad\">0</azi></trajectoryStation></trajectory></trajectorys>").unwrap_err();
/// assert!(matches!(e, WitsmlError::UnknownUnit { .. }));
/// assert!(e.to_string().contains("element <incl>"), "{e}");
/// assert!(e.to_string().contains("unit 'deg'"), "{e}");
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WitsmlError {
    /// Not well-formed XML.
    #[error("not well-formed XML: {0}")]
    Xml(String),
    /// The root is not `trajectorys` (or a single `trajectory`).
    #[error(
        "{place}: the document is not a WITSML trajectory (its root element is <{}>, expected <trajectorys>)",
        place.element
    )]
    NotTrajectory {
        /// The root element.
        place: XmlPlace,
    },
    /// No `trajectory` element, or one with no station.
    #[error("{0}: no trajectoryStation in the trajectory: an empty survey")]
    Empty(XmlPlace),
    /// A station lacks a required element.
    #[error("{place}: no <{missing}> element (a station needs md, incl and azi)")]
    Missing {
        /// The station.
        place: XmlPlace,
        /// The element looked for.
        missing: &'static str,
    },
    /// An element's text is not a number.
    #[error("{place}: '{text}' is not a finite number")]
    NotNumber {
        /// The element.
        place: XmlPlace,
        /// Its text (shortened).
        text: String,
    },
    /// A `uom` attribute the reader does not know (or none).
    #[error("{place}: unit '{uom}' (attribute uom) is not known; known units: {known}")]
    UnknownUnit {
        /// The element.
        place: XmlPlace,
        /// Its `uom` (empty when absent).
        uom: String,
        /// The units accepted for this element.
        known: &'static str,
    },
    /// Stations of one trajectory with two length units.
    #[error("{place}: unit '{uom}' differs from the trajectory's first md unit '{first}'")]
    MixedUnits {
        /// The element.
        place: XmlPlace,
        /// Its unit.
        uom: String,
        /// The first md unit.
        first: &'static str,
    },
    /// An `aziRef` that is not true, grid or magnetic north.
    #[error(
        "{place}: azimuth reference '{text}' is not known (true north, grid north or magnetic north)"
    )]
    UnknownAziRef {
        /// The element.
        place: XmlPlace,
        /// Its text.
        text: String,
    },
}

/// One station as the file has it, converted to degrees; `md` in the
/// file's length unit (`md_unit`). The service company's own solution
/// (`tvd`, `dispNs`, `dispEw`, `dls`), when present, is kept beside it.
///
/// ```
/// use magfix_cli::survey::witsml::read_witsml;
/// let xml = "<trajectorys><trajectory><trajectoryStation uid='a'><md uom='m'>10</md>\
///   <tvd uom='m'>9.5</tvd><incl uom='rad'>0</incl><azi uom='rad'>0</azi>\
///   <dls uom='rad/m'>0.001</dls></trajectoryStation></trajectory></trajectorys>";
/// let s = &read_witsml(xml)?[0].stations[0];
/// assert_eq!(s.tvd, Some(9.5));
/// assert!((s.dls_deg_per_unit.unwrap() - 0.001f64.to_degrees()).abs() < 1e-15);
/// # Ok::<(), magfix_cli::survey::witsml::WitsmlError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct WitsmlStation {
    /// Measured depth in `md_unit`.
    pub md: f64,
    /// The length unit of the file's `md`.
    pub md_unit: MdUnit,
    /// Inclination, degrees.
    pub inc_deg: f64,
    /// Azimuth, degrees, against the trajectory's `aziRef`.
    pub azi_deg: f64,
    /// The station's `uid`.
    pub uid: Option<String>,
    /// Where its `md` element is.
    pub place: XmlPlace,
    /// `typeTrajStation` (e.g. "tie in point").
    pub kind: Option<String>,
    /// `typeSurveyTool` (e.g. "magnetic MWD").
    pub tool: Option<String>,
    /// `magXAxialCorUsed` (an axial magnetic correction was applied).
    pub axial_correction: Option<bool>,
    /// `magDrlstrCorUsed` (a drill-string magnetic correction, e.g. MSA).
    pub drillstring_correction: Option<bool>,
    /// `sagCorUsed`.
    pub sag_correction: Option<bool>,
    /// The file's TVD (same length unit as `md`).
    pub tvd: Option<f64>,
    /// The file's north displacement.
    pub north: Option<f64>,
    /// The file's east displacement.
    pub east: Option<f64>,
    /// The file's dogleg severity, degrees per length unit (`rad/m`,
    /// `dega/m`, `rad/ft`, `dega/ft`, `dega/30m`, `dega/100ft`).
    pub dls_deg_per_unit: Option<f64>,
}

/// One `trajectory`: a group of the survey.
///
/// ```
/// use magfix_cli::survey::AziRef;
/// use magfix_cli::survey::witsml::read_witsml;
/// let xml = r#"<trajectorys>
///   <trajectory uid="t1"><aziRef>grid north</aziRef>
///     <trajectoryStation uid="s1"><md uom="m">0</md><incl uom="dega">0</incl><azi uom="dega">0</azi></trajectoryStation>
///     <trajectoryStation uid="s2"><md uom="m">30</md><incl uom="dega">2</incl><azi uom="dega">45</azi></trajectoryStation>
///   </trajectory></trajectorys>"#;
/// let t = &read_witsml(xml)?[0];
/// assert_eq!(t.name, "t1"); // no <name>: the uid
/// assert_eq!(t.azi_ref, Some(AziRef::Grid));
/// assert_eq!(t.azi_ref_place.as_ref().map(|p| p.line), Some(2));
/// assert_eq!(t.stations.len(), 2);
/// # Ok::<(), magfix_cli::survey::witsml::WitsmlError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct WitsmlTrajectory {
    /// Its `name` (else its `uid`, else "trajectory N").
    pub name: String,
    /// Its `aziRef`, when given.
    pub azi_ref: Option<AziRef>,
    /// Where its `aziRef` element is.
    pub azi_ref_place: Option<XmlPlace>,
    /// The stations in file order.
    pub stations: Vec<WitsmlStation>,
}

const LENGTH_UNITS: &str = "m, ft";
const ANGLE_UNITS: &str = "rad, dega";
const DLS_UNITS: &str = "rad/m, rad/ft, dega/m, dega/ft, dega/30m, dega/100ft";

fn place_of(doc: &roxmltree::Document, n: roxmltree::Node, uid: Option<&str>) -> XmlPlace {
    let p = doc.text_pos_at(n.range().start);
    XmlPlace {
        line: p.row,
        column: p.col,
        element: n.tag_name().name().to_string(),
        uid: uid.map(str::to_string),
    }
}

fn child<'a, 'i>(n: roxmltree::Node<'a, 'i>, name: &str) -> Option<roxmltree::Node<'a, 'i>> {
    n.children()
        .find(|c| c.is_element() && c.tag_name().name() == name)
}

fn shorten(s: &str) -> String {
    let s = s.trim();
    match s.char_indices().nth(40) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
    }
}

fn number(
    doc: &roxmltree::Document,
    n: roxmltree::Node,
    uid: Option<&str>,
) -> Result<f64, WitsmlError> {
    let text = n.text().unwrap_or("");
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(WitsmlError::NotNumber {
            place: place_of(doc, n, uid),
            text: shorten(text),
        }),
    }
}

fn unit_error(
    doc: &roxmltree::Document,
    n: roxmltree::Node,
    uid: Option<&str>,
    known: &'static str,
) -> WitsmlError {
    WitsmlError::UnknownUnit {
        place: place_of(doc, n, uid),
        uom: n.attribute("uom").unwrap_or("").to_string(),
        known,
    }
}

fn length(
    doc: &roxmltree::Document,
    n: roxmltree::Node,
    uid: Option<&str>,
) -> Result<(f64, MdUnit), WitsmlError> {
    let unit = match n.attribute("uom").map(str::trim) {
        Some("m") => MdUnit::Metre,
        Some("ft") => MdUnit::Foot,
        _ => return Err(unit_error(doc, n, uid, LENGTH_UNITS)),
    };
    Ok((number(doc, n, uid)?, unit))
}

fn angle_deg(
    doc: &roxmltree::Document,
    n: roxmltree::Node,
    uid: Option<&str>,
) -> Result<f64, WitsmlError> {
    let v = number(doc, n, uid)?;
    match n.attribute("uom").map(str::trim) {
        Some("rad") => Ok(v.to_degrees()),
        Some("dega") => Ok(v),
        _ => Err(unit_error(doc, n, uid, ANGLE_UNITS)),
    }
}

/// Degrees per `unit` from a WITSML dogleg-severity element.
fn dls(
    doc: &roxmltree::Document,
    n: roxmltree::Node,
    uid: Option<&str>,
    unit: MdUnit,
) -> Result<f64, WitsmlError> {
    let v = number(doc, n, uid)?;
    let ft = MdUnit::Foot.metres();
    let (deg, per_m) = match n.attribute("uom").map(str::trim) {
        Some("rad/m") => (v.to_degrees(), 1.0),
        Some("rad/ft") => (v.to_degrees(), 1.0 / ft),
        Some("dega/m") => (v, 1.0),
        Some("dega/ft") => (v, 1.0 / ft),
        Some("dega/30m") => (v, 1.0 / 30.0),
        Some("dega/100ft") => (v, 1.0 / (100.0 * ft)),
        _ => return Err(unit_error(doc, n, uid, DLS_UNITS)),
    };
    // Degrees per metre, then per the station's length unit.
    Ok(deg * per_m * unit.metres())
}

fn flag(n: roxmltree::Node, name: &str) -> Option<bool> {
    match child(n, name)?.text()?.trim() {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

fn text_of(n: roxmltree::Node, name: &str) -> Option<String> {
    child(n, name)
        .and_then(|c| c.text())
        .map(|t| t.trim().to_string())
        .filter(|t| !t.is_empty())
}

/// Reads a WITSML 1.4.1 `trajectorys` document (or a bare `trajectory`).
/// Each trajectory must hold at least one station; each station an `md`,
/// `incl` and `azi` with a known `uom`, and one trajectory's `md` one
/// length unit. Stations are returned in file order; their order in md is
/// checked by the survey, which names the station.
///
/// ```
/// use magfix_cli::survey::witsml::{read_witsml, WitsmlError};
/// let station = |md: &str| format!(r#"<trajectoryStation uid="s"><md uom="{md}">1</md><incl uom="dega">0</incl><azi uom="dega">0</azi></trajectoryStation>"#);
/// let doc = |md: &str| format!("<trajectorys><trajectory>{}</trajectory></trajectorys>", station(md));
/// let t = read_witsml(&doc("ft"))?;
/// assert_eq!(t[0].stations[0].md, 1.0);
/// // A unit it does not know is an error naming the element.
/// let e = read_witsml(&doc("furlong")).unwrap_err();
/// assert!(e.to_string().contains("furlong"), "{e}");
/// assert!(matches!(read_witsml("<trajectorys>"), Err(WitsmlError::Xml(_))));
/// # Ok::<(), WitsmlError>(())
/// ```
pub fn read_witsml(text: &str) -> Result<Vec<WitsmlTrajectory>, WitsmlError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| WitsmlError::Xml(e.to_string()))?;
    let root = doc.root_element();
    let trajectories: Vec<roxmltree::Node> = match root.tag_name().name() {
        "trajectorys" => root
            .children()
            .filter(|c| c.is_element() && c.tag_name().name() == "trajectory")
            .collect(),
        "trajectory" => vec![root],
        _ => {
            return Err(WitsmlError::NotTrajectory {
                place: place_of(&doc, root, None),
            });
        }
    };
    if trajectories.is_empty() {
        return Err(WitsmlError::Empty(place_of(&doc, root, None)));
    }
    let mut out = Vec::with_capacity(trajectories.len());
    for (ti, t) in trajectories.iter().enumerate() {
        let name = text_of(*t, "name")
            .or_else(|| t.attribute("uid").map(str::to_string))
            .unwrap_or_else(|| format!("trajectory {}", ti + 1));
        let (azi_ref, azi_ref_place) = match child(*t, "aziRef") {
            Some(n) => {
                let text = n.text().unwrap_or("").trim().to_string();
                let r = match text.to_ascii_lowercase().as_str() {
                    "true north" => AziRef::True,
                    "grid north" => AziRef::Grid,
                    "magnetic north" => AziRef::Magnetic,
                    _ => {
                        return Err(WitsmlError::UnknownAziRef {
                            place: place_of(&doc, n, None),
                            text: shorten(&text),
                        });
                    }
                };
                (Some(r), Some(place_of(&doc, n, None)))
            }
            None => (None, None),
        };
        let mut stations = Vec::new();
        let mut first_unit: Option<MdUnit> = None;
        for s in t
            .children()
            .filter(|c| c.is_element() && c.tag_name().name() == "trajectoryStation")
        {
            let uid = s.attribute("uid");
            let get = |name: &'static str| {
                child(s, name).ok_or_else(|| WitsmlError::Missing {
                    place: place_of(&doc, s, uid),
                    missing: name,
                })
            };
            let md_node = get("md")?;
            let (md, md_unit) = length(&doc, md_node, uid)?;
            match first_unit {
                None => first_unit = Some(md_unit),
                Some(u) if u != md_unit => {
                    return Err(WitsmlError::MixedUnits {
                        place: place_of(&doc, md_node, uid),
                        uom: md_unit.as_str().to_string(),
                        first: u.as_str(),
                    });
                }
                Some(_) => {}
            }
            let inc_deg = angle_deg(&doc, get("incl")?, uid)?;
            let azi_deg = angle_deg(&doc, get("azi")?, uid)?;
            let opt_len = |name: &str| -> Result<Option<f64>, WitsmlError> {
                match child(s, name) {
                    None => Ok(None),
                    Some(n) => {
                        let (v, u) = length(&doc, n, uid)?;
                        // The reference solution in the md's unit.
                        Ok(Some(v * u.metres() / md_unit.metres()))
                    }
                }
            };
            let tvd = opt_len("tvd")?;
            let north = opt_len("dispNs")?;
            let east = opt_len("dispEw")?;
            let dls_deg_per_unit = match child(s, "dls") {
                None => None,
                Some(n) => Some(dls(&doc, n, uid, md_unit)?),
            };
            stations.push(WitsmlStation {
                md,
                md_unit,
                inc_deg,
                azi_deg,
                uid: uid.map(str::to_string),
                place: place_of(&doc, md_node, uid),
                kind: text_of(s, "typeTrajStation"),
                tool: text_of(s, "typeSurveyTool"),
                axial_correction: flag(s, "magXAxialCorUsed"),
                drillstring_correction: flag(s, "magDrlstrCorUsed"),
                sag_correction: flag(s, "sagCorUsed"),
                tvd,
                north,
                east,
                dls_deg_per_unit,
            });
        }
        if stations.is_empty() {
            return Err(WitsmlError::Empty(place_of(&doc, *t, None)));
        }
        out.push(WitsmlTrajectory {
            name,
            azi_ref,
            azi_ref_place,
            stations,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn station(md: &str, incl: &str, azi: &str) -> String {
        format!("<trajectoryStation uid=\"s\">{md}{incl}{azi}</trajectoryStation>")
    }

    fn doc(stations: &str) -> String {
        format!("<trajectorys><trajectory uid=\"t\">\n{stations}\n</trajectory></trajectorys>")
    }

    #[test]
    fn units_convert() {
        let d = doc(&station(
            "<md uom=\"ft\">100</md>",
            "<incl uom=\"rad\">3.141592653589793</incl>",
            "<azi uom=\"dega\">359.5</azi>",
        ));
        let t = read_witsml(&d).unwrap();
        let s = &t[0].stations[0];
        assert_eq!(s.md_unit, MdUnit::Foot);
        assert_eq!(s.inc_deg, 180.0);
        assert_eq!(s.azi_deg, 359.5);
        assert_eq!(t[0].name, "t");
    }

    #[test]
    fn errors_name_the_element_line_and_station() {
        let d = doc(&station(
            "<md uom=\"m\">100</md>",
            "<incl uom=\"rad\">abc</incl>",
            "<azi uom=\"dega\">1</azi>",
        ));
        let e = read_witsml(&d).unwrap_err().to_string();
        assert_eq!(
            e,
            "line 2, column 48, element <incl> of trajectoryStation uid 's': 'abc' is not a finite number"
        );
        let d = doc(&station(
            "<md uom=\"m\">100</md>",
            "<incl uom=\"rad\">1</incl>",
            "",
        ));
        let e = read_witsml(&d).unwrap_err().to_string();
        assert!(e.contains("no <azi> element"), "{e}");
        let d = doc(&station(
            "<md uom=\"km\">1</md>",
            "<incl uom=\"rad\">1</incl>",
            "<azi uom=\"rad\">1</azi>",
        ));
        let e = read_witsml(&d).unwrap_err().to_string();
        assert!(
            e.contains("element <md>") && e.contains("unit 'km'") && e.contains("m, ft"),
            "{e}"
        );
        let d = doc(&format!(
            "{}{}",
            station(
                "<md uom=\"m\">1</md>",
                "<incl uom=\"rad\">1</incl>",
                "<azi uom=\"rad\">1</azi>"
            ),
            station(
                "<md uom=\"ft\">2</md>",
                "<incl uom=\"rad\">1</incl>",
                "<azi uom=\"rad\">1</azi>"
            )
        ));
        assert!(matches!(
            read_witsml(&d),
            Err(WitsmlError::MixedUnits { .. })
        ));
        assert!(matches!(read_witsml(&doc("")), Err(WitsmlError::Empty(_))));
        assert!(matches!(
            read_witsml("<log/>"),
            Err(WitsmlError::NotTrajectory { .. })
        ));
        assert!(matches!(
            read_witsml("<trajectorys>"),
            Err(WitsmlError::Xml(_))
        ));
        let d = "<trajectorys><trajectory><aziRef>north</aziRef></trajectory></trajectorys>";
        assert!(matches!(
            read_witsml(d),
            Err(WitsmlError::UnknownAziRef { .. })
        ));
    }
}
