//! Experiment outputs: per-episode records, their CSV file, the summary
//! statistics (`summary.json`), learning-curve figures and `REPORT.md`.

#[cfg(feature = "render")]
pub mod plot;
pub mod records;
pub mod rulestats;

#[cfg(feature = "render")]
pub use plot::{Figure, PlotError, Series, draw_png};
pub use records::{EpisodeRecord, LearnerSummary, mean_sd, summarize, write_csv};
pub use rulestats::{RuleSetStats, rule_set_stats};
