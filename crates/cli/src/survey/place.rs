//! Where a station or a problem is in the survey's input: a CSV line or
//! a WITSML element. Imports nothing from `survey/`.

/// Where in the XML text a problem is: 1-based line and column, the
/// element's name and the `uid` of the station (or trajectory) it belongs to.
///
/// ```
/// use magfix_cli::survey::witsml::XmlPlace;
/// let p = XmlPlace { line: 3, column: 7, element: "incl".into(), uid: Some("s1".into()) };
/// assert_eq!(p.to_string(), "line 3, column 7, element <incl> of trajectoryStation uid 's1'");
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct XmlPlace {
    /// 1-based line of the element's start tag.
    pub line: u32,
    /// 1-based column of the element's start tag.
    pub column: u32,
    /// The element's local name.
    pub element: String,
    /// The `uid` attribute of the enclosing `trajectoryStation`, if any.
    pub uid: Option<String>,
}

impl std::fmt::Display for XmlPlace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "line {}, column {}, element <{}>",
            self.line, self.column, self.element
        )?;
        if let Some(u) = &self.uid {
            write!(f, " of trajectoryStation uid '{u}'")?;
        }
        Ok(())
    }
}

/// Where a station is in its input.
///
/// ```
/// use magfix_cli::survey::Place;
/// assert_eq!(Place::Line(5).to_string(), "line 5");
/// let p = Place::Reading { line: 7, station: "12".into() };
/// assert_eq!((p.to_string(), p.line()), ("line 7 (station 12)".to_string(), 7));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Place {
    /// A line of a station CSV (1-based; the header is line 1).
    Line(u64),
    /// A station of a `magfix correct` output: the line of its first
    /// reading, and its id.
    Reading {
        /// The line.
        line: u64,
        /// The station's id (its `station` cell, or `md M`).
        station: String,
    },
    /// An element of a WITSML trajectory.
    Xml(XmlPlace),
}

impl Place {
    /// The 1-based line.
    ///
    /// ```
    /// use magfix_cli::survey::{Place, witsml::XmlPlace};
    /// let p = Place::Xml(XmlPlace { line: 3, column: 7, element: "md".into(), uid: None });
    /// assert_eq!(p.line(), 3);
    /// ```
    pub fn line(&self) -> u64 {
        match self {
            Place::Line(l) | Place::Reading { line: l, .. } => *l,
            Place::Xml(p) => u64::from(p.line),
        }
    }
}

impl std::fmt::Display for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Place::Line(l) => write!(f, "line {l}"),
            Place::Reading { line, station } => write!(f, "line {line} (station {station})"),
            Place::Xml(p) => p.fmt(f),
        }
    }
}
