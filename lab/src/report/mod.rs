//! Experiment outputs: per-episode records, their CSV file, the summary
//! statistics (`summary.json`), learning-curve figures and `REPORT.md`.

pub mod plot;
pub mod records;
pub mod rulestats;

pub use plot::{Figure, Series};
#[cfg(feature = "render")]
pub use plot::{PlotError, draw_panels_png, draw_png};
pub use records::{EpisodeRecord, LearnerSummary, mean_sd, summarize, write_csv};
pub use rulestats::{RuleSetStats, rule_set_stats};
