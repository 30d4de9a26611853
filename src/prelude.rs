//! What a researcher needs to rank a catalogue, design a cushion or simulate a ride, in one
//! import: `use cushionopt::prelude::*;`.
//!
//! The scenario (model, catalogue, cushion, what-if changes), the question (objectives, band,
//! surface, speed), the study functions that answer it, the ground profile of a simulation, the
//! parsers of quantities written with their unit (`parse_length("-50mm")` is −0.05 m), and the
//! library's error. examples/rank_clinic.rs, examples/design_cushion.rs and examples/curb_drop.rs
//! use it:
//!
//! ```text
//! use cushionopt::prelude::*;
//!
//! let model = Model::built_in("weerapong2021").expect("built in");
//! let scenario = Scenario::new(model, Catalog::built_in(), None, &[])?;
//! let question = ObjectiveQuestion {
//!     names: vec!["head-weighted".into(), "static-sag".into()],
//!     band_hz: Setting::DEFAULT_BAND_HZ,
//!     surface: Surface::Iso8608(RoadClass::C),
//!     speed_m_s: parse_speed("1m/s")?,
//!     route: None,
//! };
//! let study = rank(&scenario, &question)?;
//! ```

pub use crate::design::catalog::{Catalog, Cushion};
pub use crate::design::constraint::ConstraintSpec;
pub use crate::design::optimize::Bounds;
// Not the library's one-parameter `Result`: a glob import would hide the standard `Result<T, E>`.
pub use crate::error::Error;
pub use crate::load::profile::Segment;
pub use crate::load::road::{RoadClass, Surface};
pub use crate::model::{BodyScaling, Change, Model, Parameter};
pub use crate::objective::Setting;
pub use crate::response::Quantity;
pub use crate::study::optimize::{optimize, OptimizeStudy, SearchSpec};
pub use crate::study::rank::{rank, rank_constrained, rank_weighted, RankStudy};
pub use crate::study::simulate::{simulate, simulate_cushions, SimulateOptions, TimeResponse};
pub use crate::study::{ObjectiveQuestion, Scenario};
pub use crate::units::{
    parse_acceleration, parse_damping, parse_duration, parse_length, parse_mass, parse_speed,
    parse_stiffness,
};
