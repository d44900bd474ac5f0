//! `magfix survey` without its files ([`survey`], shared by the command
//! and the Python binding) and its inputs: a station CSV (`md`, `inc`,
//! `azi`), the output of `magfix correct` (recognised by its columns), or
//! a WITSML 1.4.1 trajectory ([`witsml`]). Reading, checking and
//! formatting only: positions, uncertainty and station reduction come
//! from `magfix::survey`.
//!
//! ```
//! use magfix_cli::survey::{read_survey_csv, CsvColumns, SurveyCsv};
//! let text = "MD,Inc_deg,Azi_deg\n100,0,0\n200,10.5,45\n";
//! let SurveyCsv::Stations(groups) = read_survey_csv(text.as_bytes(), &CsvColumns::default())? else { panic!() };
//! assert_eq!(groups[0].stations[1].inc_deg, 10.5);
//! assert_eq!(groups[0].stations[1].line, 3);
//! # Ok::<(), magfix_cli::survey::SurveyCsvError>(())
//! ```

pub mod witsml;

mod command;
mod csv_in;
mod error;
mod frame_in;
mod model;
mod place;
mod types;

pub use command::{ColumnValues, GroupSummaryOut, Survey, SurveyOutput, survey};
pub use error::{CorrectSummaryError, InputLocation, ModelError, StationColumn, SurveyRunError};
pub use frame_in::{
    FrameNeeds, FrameShapeError, SurveyFrame, SurveyFrameError, read_survey_frame,
    survey_frame_needs,
};
pub use model::tool_code_list;
pub use place::Place;

pub use csv_in::{
    CorrectedGroup, CorrectedSample, CsvColumns, InStation, StationGroup, SurveyCsv,
    SurveyCsvError, is_correct_output, read_survey_csv,
};

pub use types::{
    AziRef, CorrectionUnknown, DEFAULT_SIGMA, MdUnit, ReadError, ReferenceQuality, SurveyFile,
    SurveyOptions, TextSource, ToolCodeArg, parse_tool_code,
};
