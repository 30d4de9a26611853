//! The time-domain study: a model with a cushion travelling over a profile at a speed.
//!
//! [`simulate`] lays the profile ([`crate::load::profile`]), meets it with every ground link at
//! its wheel's position and through its wheel's envelope ([`crate::model::wheel`]; without wheels
//! every ground link sees the same point input, as in the paper), and integrates exactly
//! ([`crate::response::time`]). The chair starts with its leading wheel at x = 0 and runs until
//! its last wheel has left the profile; the ground is level before and after.
//!
//! ## The sample rate
//! The input is a first-order hold of the sampled profile, so the step is set by the input and
//! the output, never by stability. Two needs set it:
//!
//! * **the band** (default 0.5–80 Hz, ISO 2631-1): linear interpolation between samples passes a
//!   sine of frequency f with the gain sinc²(f/fs) ≈ 1 − (πf/fs)²/3. At fs = 20·f_top that is
//!   0.8 % at the top of the band, at fs = 8·f_top 5 %. The default rate is at least 20·f_top
//!   (1600 Hz for 80 Hz); a rate below 8·f_top (640 Hz) is refused.
//! * **the shortest feature** of the profile (a bump's length, a gap's width, the ground
//!   between gaps), crossed in ℓ/v seconds: the default puts at least 10 samples across it, and
//!   fewer than 4 is refused.
//!
//! The default is the larger of the two needs rounded up to 1, 2 or 5 × 10^k Hz: 2000 Hz for
//! the 0.5–80 Hz band unless a short feature at speed asks for more. A refusal names the rate
//! that would do.

use super::Scenario;
use crate::design::catalog::Cushion;
use crate::error::{InputError, Location, Result};
use crate::load::course::{Course, WheelLayout};
use crate::load::profile::Segment;
use crate::model::system::System;
use crate::model::Model;
use crate::response::time::{GroundMotion, InitialState, TimeIntegrator};
use crate::response::unilateral::{self, UnilateralIntegrator, UnilateralRun};
use crate::response::Quantity;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::Arc;

// The sampling rules belong to the time response and the sample limit to the work model (the
// route objectives use them too); re-exported here, where front ends have always found them.
pub use crate::load::course::{
    sample_rate_rules, BAND_FACTOR_DEFAULT, BAND_FACTOR_MIN, FEATURE_SAMPLES_DEFAULT,
    FEATURE_SAMPLES_MIN,
};
pub use crate::work::MAX_SAMPLES;

/// Default band of the time domain, Hz: the nominal range of ISO 2631-1 (as the objectives').
pub const DEFAULT_BAND_HZ: (f64, f64) = (0.5, 80.0);

/// What a simulation is asked for, besides model, cushion, profile and speed.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateOptions {
    /// Sample rate, Hz; None for the default (module documentation).
    pub sample_rate_hz: Option<f64>,
    /// The band the sampling must carry and an ISO 8608 realisation covers, Hz.
    pub band_hz: (f64, f64),
    /// Seed of the ISO 8608 realisations.
    pub seed: u64,
    /// The state at t = 0; None: at rest in static equilibrium.
    pub initial: Option<InitialState>,
    /// DOF indices reported.
    pub outputs: Vec<usize>,
    /// The motion reported.
    pub quantity: Quantity,
    /// Also work out where the linear model stops being true ([`Contacts`]): the cushion's
    /// compression against its thickness, and each ground link's contact force. Two more runs
    /// of the integrator (in parallel with the outputs').
    pub contacts: bool,
    /// How the contacts that only push (tyres and cushion) are integrated.
    pub contact: Contact,
}

/// How a simulation treats the two contacts that only push in reality: each link to the ground
/// (a tyre) and the cushion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Contact {
    /// As the seed model has them: linear springs and dampers that pull as well as push
    /// ([`crate::response::time`], exact for the piecewise-linear ground).
    #[default]
    Linear,
    /// Unilateral: each pushes and never pulls, engaged while indented and pushing, and the
    /// chair (or the seat) is in flight while released ([`crate::response::unilateral`], exact
    /// piece by piece between the switches).
    Unilateral,
}

impl Contact {
    /// The name in inputs and outputs.
    pub fn name(self) -> &'static str {
        match self {
            Contact::Linear => "linear",
            Contact::Unilateral => "unilateral",
        }
    }
}

impl SimulateOptions {
    /// Head-less defaults: the given outputs, displacement, default rate and band, seed 0.
    pub fn new(outputs: Vec<usize>, quantity: Quantity) -> SimulateOptions {
        SimulateOptions {
            sample_rate_hz: None,
            band_hz: DEFAULT_BAND_HZ,
            seed: 0,
            initial: None,
            outputs,
            quantity,
            contacts: false,
            contact: Contact::Linear,
        }
    }
}

/// The profile under one ground link.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundTrace {
    /// The link's id.
    pub link: String,
    /// Position along the chair, m.
    pub position_m: f64,
    /// Wheel radius, m (0 for a point contact).
    pub radius_m: f64,
    /// The input the link sees at each sample (m): the profile height for a point contact, the
    /// hub's rise for a wheel. Links that meet the same ground (every link of a model without
    /// wheels) share one series.
    pub height_m: Arc<Vec<f64>>,
}

/// One output's time series and its summary.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputSeries {
    /// The DOF's id.
    pub output: String,
    /// The DOF's index.
    pub dof: usize,
    /// Absolute motion in SI (m, m/s or m/s²) at each sample.
    pub values: Vec<f64>,
    /// The largest |value|.
    pub peak: f64,
    /// The time of the largest |value|, s.
    pub peak_time_s: f64,
    /// The r.m.s. over the record.
    pub rms: f64,
}

/// A simulation's result: plain data.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeResponse {
    /// The model's id.
    pub model: String,
    /// The cushion's id.
    pub cushion: String,
    /// Travel speed, m/s.
    pub speed_m_s: f64,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// The motion reported.
    pub quantity: Quantity,
    /// The path's length, m.
    pub profile_length_m: f64,
    /// The segments' spellings, in order.
    pub profile: Vec<String>,
    /// Seed of the ISO 8608 realisations.
    pub seed: u64,
    /// Sample times, s.
    pub time_s: Vec<f64>,
    /// The ground under each ground link.
    pub ground: Vec<GroundTrace>,
    /// One series per output asked for.
    pub responses: Vec<OutputSeries>,
    /// Where the linear model stops being true, when asked for ([`SimulateOptions::contacts`]).
    pub contacts: Option<Contacts>,
}

/// The two contacts of the model that only push in reality: the cushion (it bottoms out when
/// compressed to its thickness) and each link to the ground (a tyre: the wheel leaves the
/// ground where its force would turn negative). The linear model lets both pull; these say when
/// it does.
#[derive(Debug, Clone, PartialEq)]
pub struct Contacts {
    /// How the contacts were integrated: linear (the spells say where the linear model pulls)
    /// or unilateral (the spells say where a contact was released).
    pub model: Contact,
    /// The cushion's compression.
    pub cushion: Compression,
    /// Each link to the ground, in link order.
    pub tyres: Vec<TyreContact>,
}

/// The cushion's compression: the static sag under the seat and occupant plus the dynamic
/// travel (the lower end's displacement minus the upper end's).
#[derive(Debug, Clone, PartialEq)]
pub struct Compression {
    /// The static sag, m.
    pub static_sag_m: f64,
    /// The largest compression over the run (sag plus dynamic), m.
    pub peak_m: f64,
    /// When it occurs, s.
    pub peak_time_s: f64,
    /// The compression at each sample, m (with unilateral contacts negative where the seat is
    /// off the cushion: the gap).
    pub series_m: Vec<f64>,
    /// The cushion's thickness (catalogue `thickness_mm`), m, when given.
    pub thickness_m: Option<f64>,
    /// The spells at or beyond the thickness: (start, duration), s, the ends interpolated
    /// between samples.
    pub bottomed: Vec<(f64, f64)>,
    /// With unilateral contacts, the spells the cushion was released (the seat off the
    /// cushion): (start, duration), s, the switching instants located to 2⁻³⁰ of a step. Empty
    /// with linear contacts.
    pub released: Vec<(f64, f64)>,
}

/// One link to the ground.
#[derive(Debug, Clone, PartialEq)]
pub struct TyreContact {
    /// The link's id.
    pub link: String,
    /// Its share of the static weight, N (its stiffness times its static compression).
    pub static_force_n: f64,
    /// The least contact force over the run, N, and when.
    pub min_force_n: f64,
    /// When the least force occurs, s.
    pub min_time_s: f64,
    /// The contact force (static share plus k Δu + c Δu̇) at each sample, N; positive pushes the
    /// wheel up (with unilateral contacts never negative: zero while released).
    pub force_n: Vec<f64>,
    /// With linear contacts, the spells of negative force: (start, duration), s, the ends
    /// interpolated between samples; none judged on a model without wheels (its point contacts'
    /// force is no tyre's). With unilateral contacts, the spells the link was released (the
    /// wheel in flight), the switching instants located to 2⁻³⁰ of a step.
    pub lift_offs: Vec<(f64, f64)>,
}

/// The warnings of the contacts, as sentences: the cushion bottoming out, and with linear
/// contacts a wheel the linear tyre holds down. With unilateral contacts a released wheel is
/// no fault of the model; [`contact_flights`] says when it happens.
pub fn contact_warnings(c: &Contacts) -> Vec<String> {
    let human = |x: f64| crate::units::significant(x, 4);
    let mm = |x: f64| human(x * 1e3);
    let ms = |x: f64| human(x * 1e3);
    let mut out = Vec::new();
    let cu = &c.cushion;
    if let (Some(t), Some(&(start, _))) = (cu.thickness_m, cu.bottomed.first()) {
        let total: f64 = cu.bottomed.iter().map(|s| s.1).sum();
        out.push(format!(
            "the cushion bottoms out: it compresses to {} mm at {} s (static sag {} mm + dynamic {} mm), its thickness is {} mm; from {} s, {} time(s), {} ms in all. The occupant then sits on the seat pan through a fully compressed cushion: the linear spring and damper no longer hold (the real cushion stiffens sharply), the response there is not the chair's, and the tissue under the pelvis takes the impact",
            mm(cu.peak_m),
            human(cu.peak_time_s),
            mm(cu.static_sag_m),
            mm(cu.peak_m - cu.static_sag_m),
            mm(t),
            human(start),
            cu.bottomed.len(),
            ms(total)
        ));
    }
    if c.model == Contact::Unilateral {
        return out;
    }
    for t in &c.tyres {
        if let Some(&(start, first)) = t.lift_offs.first() {
            let total: f64 = t.lift_offs.iter().map(|s| s.1).sum();
            out.push(format!(
                "the {} contact force turns negative at {} s for {} ms ({} time(s), {} ms in all; least {} N against a static share of {} N): the linear tyre pulls the wheel down where a real wheel leaves the ground, so the response from then until it lands is the linear model's, not the chair's",
                t.link,
                human(start),
                ms(first),
                t.lift_offs.len(),
                ms(total),
                human(t.min_force_n),
                human(t.static_force_n)
            ));
        }
    }
    out
}

/// With unilateral contacts, when each contact was released, as sentences: each wheel's
/// flights and the seat's off the cushion (time and duration of the first, count and total).
/// Empty with linear contacts.
pub fn contact_flights(c: &Contacts) -> Vec<String> {
    if c.model != Contact::Unilateral {
        return Vec::new();
    }
    let human = |x: f64| crate::units::significant(x, 4);
    let ms = |x: f64| human(x * 1e3);
    let said = |what: String, spells: &[(f64, f64)], then: &str| -> Option<String> {
        let &(start, first) = spells.first()?;
        let total: f64 = spells.iter().map(|s| s.1).sum();
        Some(format!(
            "{what} at {} s for {} ms ({} time(s), {} ms in all): {then}",
            human(start),
            ms(first),
            spells.len(),
            ms(total)
        ))
    };
    let mut out: Vec<String> = c
        .tyres
        .iter()
        .filter_map(|t| {
            said(
                format!("the {} wheel leaves the ground", t.link),
                &t.lift_offs,
                "its tyre carries no force until it lands",
            )
        })
        .collect();
    out.extend(said(
        "the seat leaves the cushion".into(),
        &c.cushion.released,
        "the cushion carries no force until the seat and occupant land on it again",
    ));
    out
}

/// The contacts as a document writes them ([`Contacts::report`]): the cushion's compression
/// against its thickness and each tyre's least force, with what they come to (the margin left,
/// whether the cushion bottoms out, whether a wheel leaves the ground); the series when asked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactsReport<'a> {
    /// How the contacts were integrated ([`Contact::name`]).
    pub model: &'static str,
    /// The cushion's compression.
    pub cushion: CompressionReport<'a>,
    /// Each link to the ground, in link order.
    pub tyres: Vec<TyreReport<'a>>,
}

/// The cushion's compression as a document writes it ([`Compression`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompressionReport<'a> {
    /// The static sag, m.
    pub static_sag_m: f64,
    /// The largest compression over the run, m.
    pub peak_compression_m: f64,
    /// When it occurs, s.
    pub peak_time_s: f64,
    /// The cushion's thickness, m, when the catalogue gives it.
    pub thickness_m: Option<f64>,
    /// The thickness left at the peak compression, m (negative when it bottoms out).
    pub margin_m: Option<f64>,
    /// Whether the compression reaches the thickness.
    pub bottoms_out: bool,
    /// The spells at or beyond the thickness.
    pub bottomed: Vec<Spell>,
    /// With unilateral contacts, the spells the seat was off the cushion (absent with linear).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub released: Option<Vec<Spell>>,
    /// The compression at each sample, m, when the series are asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub compression_m: Option<&'a [f64]>,
}

/// One link to the ground as a document writes it ([`TyreContact`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TyreReport<'a> {
    /// The link's id.
    pub link: &'a str,
    /// Its share of the static weight, N.
    pub static_force_n: f64,
    /// The least contact force over the run, N.
    pub min_force_n: f64,
    /// When the least force occurs, s.
    pub min_time_s: f64,
    /// Whether the wheel leaves the ground (any lift-off).
    pub leaves_ground: bool,
    /// The spells of negative force (linear) or of flight (unilateral).
    pub lift_offs: Vec<Spell>,
    /// The contact force at each sample, N, when the series are asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_force_n: Option<&'a [f64]>,
}

/// A spell of a contact: when it starts and how long it lasts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spell {
    /// Its start, s.
    pub start_s: f64,
    /// Its duration, s.
    pub duration_s: f64,
}

/// The spells of (start, duration) pairs.
fn spells_of(s: &[(f64, f64)]) -> Vec<Spell> {
    s.iter()
        .map(|&(start_s, duration_s)| Spell {
            start_s,
            duration_s,
        })
        .collect()
}

impl Contacts {
    /// The contacts as a document writes them, with the compression's and the contact forces'
    /// series when `series`.
    pub fn report(&self, series: bool) -> ContactsReport<'_> {
        let cu = &self.cushion;
        let unilateral = self.model == Contact::Unilateral;
        ContactsReport {
            model: self.model.name(),
            cushion: CompressionReport {
                static_sag_m: cu.static_sag_m,
                peak_compression_m: cu.peak_m,
                peak_time_s: cu.peak_time_s,
                thickness_m: cu.thickness_m,
                margin_m: cu.thickness_m.map(|t| t - cu.peak_m),
                bottoms_out: !cu.bottomed.is_empty(),
                bottomed: spells_of(&cu.bottomed),
                released: unilateral.then(|| spells_of(&cu.released)),
                compression_m: series.then_some(cu.series_m.as_slice()),
            },
            tyres: self
                .tyres
                .iter()
                .map(|t| TyreReport {
                    link: &t.link,
                    static_force_n: t.static_force_n,
                    min_force_n: t.min_force_n,
                    min_time_s: t.min_time_s,
                    leaves_ground: !t.lift_offs.is_empty(),
                    lift_offs: spells_of(&t.lift_offs),
                    contact_force_n: series.then_some(t.force_n.as_slice()),
                })
                .collect(),
        }
    }
}

/// The spells where `v[k] − level` has the sign of `above` (≥ 0 when true, < 0 when false):
/// (start, duration), the crossings interpolated linearly between samples.
fn spells(v: &[f64], level: f64, h: f64, above: bool) -> Vec<(f64, f64)> {
    let inside = |x: f64| if above { x >= level } else { x < level };
    let crossing = |k: usize| -> f64 {
        // Between samples k − 1 and k.
        let (a, b) = (v[k - 1] - level, v[k] - level);
        let f = if a != b { a / (a - b) } else { 0.5 };
        ((k - 1) as f64 + f.clamp(0.0, 1.0)) * h
    };
    let mut out = Vec::new();
    let mut start: Option<f64> = None;
    for (k, &x) in v.iter().enumerate() {
        match (inside(x), start) {
            (true, None) => start = Some(if k == 0 { 0.0 } else { crossing(k) }),
            (false, Some(s)) => {
                out.push((s, crossing(k) - s));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, (v.len() - 1) as f64 * h - s));
    }
    out
}

/// The ISO 2631-1 exposure of a simulated acceleration `values_m_s2` sampled at
/// `sample_rate_hz`, judged as the standard judges a seat record: vertical (Wk), and with no mean
/// removed (a run from rest or from the static equilibrium has no sensor offset; the mean of a
/// simulated acceleration is its velocity change over the run's duration, about zero). What the
/// evaluation refuses (too short a record, a rate below the filters') is refused as bad input.
pub fn acceleration_exposure(
    values_m_s2: &[f64],
    sample_rate_hz: f64,
) -> Result<crate::exposure::Exposure> {
    Ok(crate::exposure::evaluate(
        values_m_s2,
        sample_rate_hz,
        crate::exposure::ChannelWeighting::Wk,
        crate::exposure::Options { remove_mean: false },
    )?)
}

/// Checks a travel speed (m/s): the one check of every study,
/// [`crate::load::road::check_speed_m_s`] (positive, finite and within
/// [`crate::model::ranges::SPEED_M_S`]).
pub fn check_speed(speed_m_s: f64) -> Result<f64> {
    Ok(crate::load::road::check_speed_m_s(speed_m_s)?)
}

/// The response of the scenario's model with its cushion as it stands in the model
/// ([`Scenario::modelled_cushion`]: after the changes) travelling over `profile` at `speed_m_s`.
pub fn simulate(
    scenario: &Scenario,
    profile: &[Segment],
    speed_m_s: f64,
    options: &SimulateOptions,
) -> Result<TimeResponse> {
    let model = &scenario.model;
    let cushion = &scenario.modelled_cushion();
    check_initial(model, options)?;
    let course = LaidCourse::lay(model, profile, speed_m_s, options)?;
    let outputs = respond(model, cushion, &course, options)?;
    Ok(course.into_response(outputs, cushion, profile, options))
}

/// The responses of the scenario's model with each of `cushions` (in place of its own) over the
/// same `profile` at `speed_m_s`: the profile is laid and met by the wheels once, and the
/// cushions are integrated in parallel (rayon). Each response is bit for bit the one
/// [`simulate`] gives for that cushion alone (the same code runs for each); the first cushion at
/// fault stops the batch with its error.
pub fn simulate_cushions(
    scenario: &Scenario,
    cushions: &[Cushion],
    profile: &[Segment],
    speed_m_s: f64,
    options: &SimulateOptions,
) -> Result<Vec<TimeResponse>> {
    let model = &scenario.model;
    check_initial(model, options)?;
    let course = LaidCourse::lay(model, profile, speed_m_s, options)?;
    let outputs: Vec<Responded> = cushions
        .par_iter()
        .map(|c| respond(model, c, &course, options))
        .collect::<Result<_>>()?;
    let mut out = Vec::with_capacity(cushions.len());
    let last = outputs.len().saturating_sub(1);
    let mut course = Some(course);
    for (i, (o, c)) in outputs.into_iter().zip(cushions).enumerate() {
        // Each result owns its time and ground series: copies for all but the last.
        let shared = if i == last {
            course
                .take()
                .expect("the course is moved once, into the last result")
        } else {
            course
                .clone()
                .expect("the course is kept until the last result")
        };
        out.push(shared.into_response(o, c, profile, options));
    }
    Ok(out)
}

/// Refuses an initial state beyond the ranges of [`crate::model::ranges::check_initial_state`].
fn check_initial(model: &Model, options: &SimulateOptions) -> Result<()> {
    if let Some(s) = &options.initial {
        let ids: Vec<&str> = model.masses().iter().map(|m| m.id.as_str()).collect();
        crate::model::ranges::check_initial_state(&s.displacement_m, &s.velocity_m_s, &ids)?;
    }
    Ok(())
}

/// What every cushion on one course shares: the sampling, the laid profile and the ground each
/// link meets (the wheels' geometry is the model's, not the cushion's).
#[derive(Clone)]
struct LaidCourse {
    speed_m_s: f64,
    sample_rate_hz: f64,
    profile_length_m: f64,
    time_s: Vec<f64>,
    ground: Vec<GroundTrace>,
}

impl LaidCourse {
    fn lay(
        model: &Model,
        profile: &[Segment],
        speed_m_s: f64,
        options: &SimulateOptions,
    ) -> Result<LaidCourse> {
        let speed = check_speed(speed_m_s)?;
        let (f_lo, f_hi) = options.band_hz;
        if !(f_lo.is_finite() && f_hi.is_finite() && f_lo > 0.0 && f_hi > f_lo) {
            return Err(
                InputError::new(format!("the band {f_lo}–{f_hi} Hz is empty or reversed"))
                    .at(Location::of(crate::error::Input::Band))
                    .hint("give 0 < low < high, for example 0.5–80 Hz")
                    .into(),
            );
        }
        let course = Course::at_speed(profile, speed, options.seed);
        let shortest = course.shortest_feature_m();
        let (default_rate, minimum_rate) = course.sample_rate_rules(f_hi);
        let sample_rate_hz = match options.sample_rate_hz {
            None => default_rate,
            Some(fs) => {
                if !(fs.is_finite() && fs >= minimum_rate) {
                    let why = match shortest {
                    Some(l) if FEATURE_SAMPLES_MIN * speed / l > BAND_FACTOR_MIN * f_hi => format!(
                        "fewer than {FEATURE_SAMPLES_MIN} samples across the shortest profile feature ({} mm at {} m/s)",
                        crate::units::significant(l * 1e3, 4),
                        crate::units::significant(speed, 4)
                    ),
                    _ => format!(
                        "too low for the band up to {} Hz (linear interpolation between samples would lose more than 5 % there)",
                        crate::units::significant(f_hi, 4)
                    ),
                };
                    return Err(InputError::new(format!(
                        "a sample rate of {} Hz is {why}",
                        crate::units::significant(fs, 6)
                    ))
                    .at(Location::of(crate::error::Input::SampleRate))
                    .hint(format!(
                        "use at least {} Hz (the default for this profile and speed is {} Hz)",
                        crate::units::significant(minimum_rate.ceil(), 6),
                        crate::units::significant(default_rate, 6)
                    ))
                    .into());
                }
                fs
            }
        };
        let given = options.sample_rate_hz.is_some();
        crate::work::check_sample_rate(
            sample_rate_hz,
            crate::error::Input::SampleRate,
            &match (given, shortest) {
                (false, Some(l)) => format!(
                    " (the default for {} samples across the shortest feature, {} mm, at {} m/s)",
                    FEATURE_SAMPLES_DEFAULT,
                    crate::units::significant(l * 1e3, 4),
                    crate::units::significant(speed, 4)
                ),
                _ => String::new(),
            },
        )?;
        let h = 1.0 / sample_rate_hz;

        let system = System::assemble(model);
        let layout = WheelLayout::of(model, &system);
        let wheelbase = layout.wheelbase_m();
        // The samples, counted from the segments' lengths before the profile is laid: the time
        // axis, each distinct ground trace and each output are held at once.
        let length_m = course.length_m();
        if length_m + wheelbase <= 0.0 {
            return Err(InputError::new(format!(
                "the profile `{}` has zero length and the chair no wheelbase, so nothing is travelled and no time passes",
                profile.iter().map(Segment::describe).collect::<Vec<_>>().join(" ")
            ))
            .at(Location::of(crate::error::Input::Profile))
            .hint("add ground to travel after it, for example the segments step:-50mm then flat:2m")
            .into());
        }
        let duration = course.duration_s(wheelbase);
        // With unilateral contacts every DOF's displacement, velocity and acceleration and every
        // contact's indentation and force are held at once.
        let held_by_contacts = match options.contact {
            Contact::Linear => 0,
            Contact::Unilateral => 3 * system.dofs() + 2 * (system.ground_inputs.len() + 1),
        };
        let series = 1 + layout.distinct_traces() + options.outputs.len() + held_by_contacts;
        let samples = crate::work::check_time_run(
            duration,
            sample_rate_hz,
            series,
            crate::error::Input::Profile,
            |longest_s| {
                format!(
                    "a path of at most {} m at {} m/s, fewer outputs, or a lower sample rate",
                    crate::units::significant((longest_s * speed - wheelbase).max(0.0), 3),
                    crate::units::significant(speed, 4)
                )
            },
        )?;
        if options.contact == Contact::Unilateral {
            if system.ground_inputs.is_empty() {
                return Err(InputError::new(format!(
                    "unilateral contacts need a link to the ground, and model {} has none",
                    model.id()
                ))
                .at(Location::of(crate::error::Input::Contact))
                .hint("use the linear contacts, or a model with its tyres linked to the ground")
                .into());
            }
            // The piecewise-linear integration steps one sample at a time on the dense
            // augmented matrix (no modal fast path): its cost is estimated before it starts.
            crate::work::check_work(
                &crate::work::Work {
                    what: "samples integrated with unilateral contacts".into(),
                    evaluations: samples as f64,
                    seconds_each: unilateral::estimated_seconds(&system, 1),
                },
                crate::error::Input::Profile,
                "a shorter path, a lower sample rate, or the linear contacts",
            )?;
        }
        let path = course.realise(options.band_hz, h)?;
        let time_s: Vec<f64> = (0..samples).into_par_iter().map(|k| k as f64 * h).collect();
        let laid = course.lay(&path, &layout, samples, h);
        let traces: Vec<Arc<Vec<f64>>> = laid.traces.into_iter().map(Arc::new).collect();
        let ground = layout
            .places
            .iter()
            .zip(&laid.trace_of)
            .map(|(p, &g)| GroundTrace {
                link: model.links()[p.link].id.clone(),
                position_m: p.position_m,
                radius_m: p.radius_m,
                height_m: Arc::clone(&traces[g]),
            })
            .collect();
        Ok(LaidCourse {
            speed_m_s: speed,
            sample_rate_hz,
            profile_length_m: path.length_m(),
            time_s,
            ground,
        })
    }

    /// The laid ground as the integrators take it (the traces lent, not copied: 8 MB per link
    /// at 10⁶ samples).
    fn motion(&self) -> GroundMotion<'_> {
        GroundMotion {
            samples: self.ground.iter().map(|g| g.height_m.as_slice()).collect(),
            before_m: None,
        }
    }
}

/// What [`respond`] gives for one cushion: the model's id, the outputs, the contacts.
type Responded = (String, Vec<OutputSeries>, Option<Contacts>);

/// One cushion's outputs on a laid course, with the id of the model it was integrated on.
fn respond(
    model: &Model,
    cushion: &Cushion,
    course: &LaidCourse,
    options: &SimulateOptions,
) -> Result<Responded> {
    let model = model.with_cushion(cushion.stiffness_n_per_m, cushion.damping_n_s_per_m)?;
    let system = System::assemble(&model);
    let initial = match &options.initial {
        Some(s) => s.clone(),
        None => InitialState::rest(system.dofs()),
    };
    if options.contact == Contact::Unilateral {
        return respond_unilateral(&model, &system, &initial, course, cushion, options);
    }
    let integrator = TimeIntegrator::new(&system, 1.0 / course.sample_rate_hz)?;
    let motion = course.motion();
    let (values, contacts) = rayon::join(
        || integrator.run(&initial, &motion, &options.outputs, options.quantity),
        || {
            options
                .contacts
                .then(|| {
                    contacts(
                        &model,
                        &system,
                        &integrator,
                        &initial,
                        &motion,
                        course,
                        cushion,
                    )
                })
                .transpose()
        },
    );
    let (values, contacts) = (values?, contacts?);
    let responses = series_of(&model, &options.outputs, values, course);
    Ok((model.id().to_string(), responses, contacts))
}

/// The output series of `values`, each with its summary.
fn series_of(
    model: &Model,
    outputs: &[usize],
    values: Vec<Vec<f64>>,
    course: &LaidCourse,
) -> Vec<OutputSeries> {
    outputs
        .iter()
        .zip(values)
        .map(|(&dof, values)| {
            let (i_peak, peak, rms) = summary(&values);
            OutputSeries {
                output: model.masses()[dof].id.clone(),
                dof,
                peak,
                peak_time_s: course.time_s[i_peak],
                rms,
                values,
            }
        })
        .collect()
}

/// [`respond`] with unilateral contacts: one piecewise-linear run gives the outputs and the
/// contacts.
fn respond_unilateral(
    model: &Model,
    system: &System,
    initial: &InitialState,
    course: &LaidCourse,
    cushion: &Cushion,
    options: &SimulateOptions,
) -> Result<Responded> {
    let link_ids = model.links().iter().map(|l| l.id.clone()).collect();
    let mut integrator = UnilateralIntegrator::new(system, 1.0 / course.sample_rate_hz, link_ids)?;
    let motion = course.motion();
    let run = integrator.run(initial, &motion)?;
    let values: Vec<Vec<f64>> = options
        .outputs
        .iter()
        .map(|&o| match options.quantity {
            Quantity::Displacement => run.displacement_m[o].clone(),
            Quantity::Velocity => run.velocity_m_s[o].clone(),
            Quantity::Acceleration => run.acceleration_m_s2[o].clone(),
        })
        .collect();
    let responses = series_of(model, &options.outputs, values, course);
    let contacts = options
        .contacts
        .then(|| unilateral_contacts(model, system, run, course, cushion))
        .transpose()?;
    Ok((model.id().to_string(), responses, contacts))
}

/// The cushion's compression and each ground link's force from a unilateral run.
fn unilateral_contacts(
    model: &Model,
    system: &System,
    mut run: UnilateralRun,
    course: &LaidCourse,
    cushion: &Cushion,
) -> Result<Contacts> {
    let h = 1.0 / course.sample_rate_hz;
    let duration = *course.time_s.last().unwrap_or(&0.0);
    let j_cushion = run
        .contacts
        .iter()
        .position(|c| c.link == system.cushion.link)
        .ok_or_else(|| {
            crate::error::Error::Numerical(
                "the cushion link is neither a ground link nor between two masses".into(),
            )
        })?;
    // The compression is the cushion contact's indentation (sag plus dynamic travel, the time
    // domain's one rule), with its peak by the same rule.
    let compression = crate::response::time::CushionCompression {
        static_sag_m: run.contacts[j_cushion].static_indentation_m,
        series_m: std::mem::take(&mut run.indentation_m[j_cushion]),
    };
    let (i_peak, peak_m) = compression.peak();
    let (static_sag_m, series_m) = (compression.static_sag_m, compression.series_m);
    let thickness_m = cushion.thickness_m();
    let bottomed = thickness_m.map_or_else(Vec::new, |t| spells(&series_m, t, h, true));
    let released = run.released_spells(j_cushion, duration);
    let mut tyres = Vec::new();
    for j in 0..run.contacts.len() {
        let c = &run.contacts[j];
        if c.ground.is_none() || c.link == system.cushion.link {
            continue;
        }
        let force_n = std::mem::take(&mut run.force_n[j]);
        let (i_min, min_force_n) = force_n.iter().enumerate().fold(
            (0, f64::INFINITY),
            |b, (i, &f)| if f < b.1 { (i, f) } else { b },
        );
        tyres.push(TyreContact {
            link: model.links()[c.link].id.clone(),
            static_force_n: c.static_force_n(),
            min_force_n,
            min_time_s: course.time_s[i_min],
            force_n,
            lift_offs: run.released_spells(j, duration),
        });
    }
    Ok(Contacts {
        model: Contact::Unilateral,
        cushion: Compression {
            static_sag_m,
            peak_m,
            peak_time_s: course.time_s[i_peak],
            series_m,
            thickness_m,
            bottomed,
            released,
        },
        tyres,
    })
}

/// The cushion's compression and each ground link's contact force over the run.
fn contacts(
    model: &Model,
    system: &System,
    integrator: &TimeIntegrator,
    initial: &InitialState,
    motion: &GroundMotion<'_>,
    course: &LaidCourse,
    cushion: &Cushion,
) -> Result<Contacts> {
    let statics = system.static_deflection().ok_or_else(|| {
        crate::error::Error::Numerical("the model has no static equilibrium".into())
    })?;
    let mut dofs: Vec<usize> = system.ground_inputs.iter().map(|g| g.dof).collect();
    dofs.sort_unstable();
    dofs.dedup();
    // The cushion's compression by the time domain's one rule (sag plus dynamic travel), beside
    // the tyres' displacements and velocities.
    let (compression, (disp, vel)) = rayon::join(
        || integrator.cushion_compression(initial, motion),
        || {
            rayon::join(
                || integrator.run(initial, motion, &dofs, Quantity::Displacement),
                || integrator.run(initial, motion, &dofs, Quantity::Velocity),
            )
        },
    );
    let (compression, disp, vel) = (compression?, disp?, vel?);
    let n = course.time_s.len();
    let h = 1.0 / course.sample_rate_hz;
    let column = |d: usize| dofs.iter().position(|&x| x == d).expect("asked for");
    let (i_peak, peak_m) = compression.peak();
    let sag = compression.static_sag_m;
    let series_m = compression.series_m;
    let thickness_m = cushion.thickness_m();
    let bottomed = thickness_m.map_or_else(Vec::new, |t| spells(&series_m, t, h, true));
    let mut tyres = Vec::new();
    for (g, input) in system.ground_inputs.iter().enumerate() {
        if input.link == system.cushion.link {
            continue;
        }
        let u = motion.samples[g];
        let (y, v) = (&disp[column(input.dof)], &vel[column(input.dof)]);
        let static_force_n = -input.stiffness_n_per_m * statics[input.dof];
        let force_n: Vec<f64> = (0..n)
            .map(|k| {
                static_force_n
                    + input.stiffness_n_per_m * (u[k] - y[k])
                    + input.damping_n_s_per_m * (motion.velocity_m_s(g, k, h) - v[k])
            })
            .collect();
        let (i_min, min_force_n) = force_n.iter().enumerate().fold(
            (0, f64::INFINITY),
            |b, (i, &f)| if f < b.1 { (i, f) } else { b },
        );
        // Without wheels the ground is a point under each tyre and the damper's input is the
        // raw profile's slope, sample to sample: on a rough road its force spikes both ways at
        // every kink, which no tyre does, so lift-off is judged only on a model with wheels
        // (whose ground is the wheel's envelope).
        let lift_offs = if model.wheels().is_empty() {
            Vec::new()
        } else {
            spells(&force_n, 0.0, h, false)
        };
        tyres.push(TyreContact {
            link: model.links()[input.link].id.clone(),
            static_force_n,
            min_force_n,
            min_time_s: course.time_s[i_min],
            force_n,
            lift_offs,
        });
    }
    Ok(Contacts {
        model: Contact::Linear,
        cushion: Compression {
            static_sag_m: sag,
            peak_m,
            peak_time_s: course.time_s[i_peak],
            series_m,
            thickness_m,
            bottomed,
            released: Vec::new(),
        },
        tyres,
    })
}

/// The index and size of the largest |value| (the first, on a tie; 0 for a record of zeros)
/// and the r.m.s., on all threads: the peak is exact whatever the split, and the mean square is
/// summed in fixed chunks added in order, so it is the same on any number of threads.
fn summary(values: &[f64]) -> (usize, f64, f64) {
    const CHUNK: usize = 1 << 14;
    let peak = values
        .par_chunks(CHUNK)
        .map(|c| c.iter().fold(0.0f64, |m, v| m.max(v.abs())))
        .reduce(|| 0.0, f64::max);
    let i_peak = if peak > 0.0 {
        values.iter().position(|v| v.abs() == peak).unwrap_or(0)
    } else {
        0
    };
    let squares: Vec<f64> = values
        .par_chunks(CHUNK)
        .map(|c| {
            let mut acc = [0.0f64; 4];
            let mut quads = c.chunks_exact(4);
            for q in &mut quads {
                for l in 0..4 {
                    acc[l] += q[l] * q[l];
                }
            }
            let tail: f64 = quads.remainder().iter().map(|v| v * v).sum();
            (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
        })
        .collect();
    let rms = (squares.iter().sum::<f64>() / values.len() as f64).sqrt();
    (i_peak, peak, rms)
}

impl LaidCourse {
    /// The result for one cushion, the course's series moved into it.
    fn into_response(
        self,
        (model, responses, contacts): Responded,
        cushion: &Cushion,
        profile: &[Segment],
        options: &SimulateOptions,
    ) -> TimeResponse {
        TimeResponse {
            model,
            cushion: cushion.id.clone(),
            speed_m_s: self.speed_m_s,
            sample_rate_hz: self.sample_rate_hz,
            quantity: options.quantity,
            profile_length_m: self.profile_length_m,
            profile: profile.iter().map(|s| s.describe()).collect(),
            seed: options.seed,
            time_s: self.time_s,
            ground: self.ground,
            responses,
            contacts,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_contacts_report_says_what_the_spells_mean() {
        let contacts = Contacts {
            model: Contact::Unilateral,
            cushion: Compression {
                static_sag_m: 0.01,
                peak_m: 0.05,
                peak_time_s: 0.4,
                series_m: vec![0.01, 0.05],
                thickness_m: Some(0.04),
                bottomed: vec![(0.35, 0.1)],
                released: Vec::new(),
            },
            tyres: vec![TyreContact {
                link: "rear".into(),
                static_force_n: 400.0,
                min_force_n: 0.0,
                min_time_s: 0.2,
                force_n: vec![400.0, 0.0],
                lift_offs: Vec::new(),
            }],
        };
        let report = contacts.report(false);
        assert_eq!(report.model, "unilateral");
        assert!((report.cushion.margin_m.unwrap() + 0.01).abs() < 1e-15);
        assert!(report.cushion.bottoms_out);
        assert_eq!(report.cushion.released, Some(Vec::new()));
        assert_eq!(report.cushion.compression_m, None);
        assert!(!report.tyres[0].leaves_ground);
        let series = contacts.report(true);
        assert_eq!(series.tyres[0].contact_force_n, Some(&[400.0, 0.0][..]));
        let linear = Contacts {
            model: Contact::Linear,
            ..contacts
        };
        assert_eq!(linear.report(false).cushion.released, None);
    }

    #[test]
    fn the_parallel_summary_is_the_plain_fold() {
        for n in [1usize, 5, 16_384, 16_385, 100_003] {
            let values: Vec<f64> = (0..n)
                .map(|k| ((k as f64) * 0.37).sin() * (1.0 + (k % 7) as f64))
                .collect();
            let (mut i_ref, mut peak_ref) = (0, 0.0);
            for (i, v) in values.iter().enumerate() {
                if v.abs() > peak_ref {
                    (i_ref, peak_ref) = (i, v.abs());
                }
            }
            let rms_ref = (values.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
            let (i_peak, peak, rms) = summary(&values);
            assert_eq!((i_peak, peak), (i_ref, peak_ref), "n = {n}");
            assert!(
                (rms - rms_ref).abs() <= 1e-14 * rms_ref,
                "n = {n}: {rms} {rms_ref}"
            );
        }
        assert_eq!(summary(&[0.0, 0.0]), (0, 0.0, 0.0));
    }

    #[test]
    fn default_rates_are_round_and_cover_band_and_features() {
        assert_eq!(sample_rate_rules(80.0, 1.0, None), (2000.0, 640.0));
        // A 10 mm gap at 1 m/s: 10 samples across it need 1 kHz, less than the band's.
        assert_eq!(sample_rate_rules(80.0, 1.0, Some(0.01)).0, 2000.0);
        // At 3 m/s a 5 mm gap asks 6 kHz → 10 kHz; 4 samples across it: 2.4 kHz.
        let (d, m) = sample_rate_rules(80.0, 3.0, Some(0.005));
        assert_eq!(d, 10000.0);
        assert!((m - 2400.0).abs() < 1e-9);
    }
}
