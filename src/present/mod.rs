//! Presentation: the formats every front end writes (the JSON envelope, streamed numeric CSV,
//! the comment lines beside a table), figures as SVG and the self-contained HTML report.
//!
//! [`envelope`], [`rows`], [`report_document`], [`stream`] and [`text`] are plain text and JSON,
//! built with the numerical core alone (as the Python package builds the library); the figures
//! and the HTML report need the `present` feature (plotters, resvg).

pub mod envelope;
#[cfg(feature = "present")]
pub mod figures;
#[cfg(feature = "present")]
pub mod plot;
#[cfg(feature = "present")]
pub mod report;
pub mod report_document;
pub mod rows;
pub mod stream;
#[cfg(feature = "present")]
pub mod sweep_figure;
pub mod text;
