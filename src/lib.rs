//! cushionopt: choose and design wheelchair seat cushions from a lumped biodynamic model.
//!
//! Data flows one way: [`model`] description → validated [`model::Model`] → assembled
//! [`system::System`] (M, C, K, ground inputs) → [`frf`] frequency response → objectives →
//! ranking and optimisation. SI units inside; frequencies in Hz at every interface.

pub mod catalog;
pub mod error;
pub mod frf;
pub mod modal;
pub mod model;
pub mod system;

/// Standard acceleration of gravity, m/s² (ISO 80000-3).
pub const STANDARD_GRAVITY_M_S2: f64 = 9.80665;
pub mod cushion_sweep;
pub mod excitation;
pub mod figures;
pub mod objective;
pub mod optimize;
pub mod pareto;
pub mod plot;
pub mod quadrature;
pub mod rank;
pub mod report;
pub mod units;
pub mod validation;
pub mod weighting;
