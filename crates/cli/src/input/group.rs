//! A group of rows and its station interning: each distinct station label
//! of the group gets a small id, in order of first appearance.

use magfix_core::SurveyRecord;
use std::collections::HashMap;

/// One correction group of a batch: its records in input order and its
/// station labels.
///
/// ```
/// use magfix_cli::input::{read_survey, ReadOptions};
/// let csv = "station,gx,gy,gz,bx,by,bz\n S1 ,0,0,1,1,0,1\nS2,0,0,1,1,0,1\nS1,0,0,1,1,0,1\n,0,0,1,1,0,1\n";
/// let s = read_survey(csv.as_bytes(), ReadOptions::default())?;
/// let g = &s.batch.groups[0];
/// assert_eq!(g.label, "");
/// assert_eq!(g.stations, ["S1", "S2"]);
/// let ids: Vec<_> = g.records.iter().map(|r| r.station).collect();
/// assert_eq!(ids, [Some(0), Some(1), Some(0), None]);
/// # Ok::<(), magfix_cli::input::InputError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// Group label (the `--group-by` cell, spaces trimmed; "" without one).
    pub label: String,
    /// The group's records, in input order. `row` is the 0-based data row
    /// index in the file; `station` a dense id into [`Group::stations`].
    pub records: Vec<SurveyRecord>,
    /// Station labels by id (spaces trimmed; an empty cell has no station).
    pub stations: Vec<String>,
    station_ids: HashMap<String, u32>,
    last_station: Option<u32>,
}

impl Group {
    pub(super) fn new(label: String) -> Self {
        Self {
            label,
            records: Vec::new(),
            stations: Vec::new(),
            station_ids: HashMap::new(),
            last_station: None,
        }
    }

    /// A group of records built elsewhere (from a data frame's columns):
    /// each record's `station` must be `None` or an index into `stations`.
    ///
    /// ```
    /// use magfix_cli::input::Group;
    /// let g = Group::from_parts("A".into(), Vec::new(), vec!["S1".into()]);
    /// assert_eq!((g.label.as_str(), g.stations.len()), ("A", 1));
    /// ```
    pub fn from_parts(label: String, records: Vec<SurveyRecord>, stations: Vec<String>) -> Self {
        Self {
            label,
            records,
            stations,
            station_ids: HashMap::new(),
            last_station: None,
        }
    }

    /// Interns a station label; `Ok(None)` for an empty one.
    #[inline]
    pub(super) fn station_id(&mut self, label: &[u8]) -> Option<Option<u32>> {
        if label.is_empty() {
            return Some(None);
        }
        // Consecutive rows usually repeat the station: compare bytes.
        if let Some(id) = self.last_station {
            if self
                .stations
                .get(id as usize)
                .is_some_and(|s| s.as_bytes() == label)
            {
                return Some(Some(id));
            }
        }
        // The record was checked to be UTF-8, so this borrows.
        let label = String::from_utf8_lossy(label);
        let label = label.as_ref();
        let id = match self.station_ids.get(label) {
            Some(&id) => id,
            None => {
                let id = u32::try_from(self.stations.len()).ok()?;
                self.stations.push(label.to_string());
                self.station_ids.insert(label.to_string(), id);
                id
            }
        };
        self.last_station = Some(id);
        Some(Some(id))
    }
}
