//! Studies: one typed function per question a user asks, returning plain data for any front end.
//!
//! A front end (the command line, a web page, Python bindings) parses its own inputs into the
//! types here, calls one function, and presents what it returns. Nothing here prints, reads a
//! file or knows a flag; errors name the [`crate::error::Input`] at fault.
//!
//! | question | function | returns |
//! |---|---|---|
//! | the ISO 2631-1 exposure of a measured record | [`exposure::resolve`], [`exposure::evaluate`] | [`exposure::ChannelExposure`]s |
//! | the frequency response of a model | [`frf::frequency_response`] | [`frf::FrfStudy`] |
//! | the head peak of every cushion | [`frf::compare_peaks`] | [`frf::PeakRow`]s |
//! | every cushion's response, for a figure | [`frf::catalog_response`] | [`frf::CatalogResponse`] |
//! | the modes of the chair and occupant | [`modes::modes`] | [`modes::ModesStudy`] |
//! | which cushion of a catalogue is best | [`rank::rank`] | [`rank::RankStudy`] |
//! | the best (k2, c2) within bounds, or a front | [`optimize::optimize`] | [`optimize::OptimizeStudy`] |
//! | where the catalogue stands against it | [`optimize::place_catalog`] | [`optimize::Placement`]s |
//! | what changes with the chair | [`whatif::compare`], [`whatif::sweep`] | [`whatif::WhatifStudy`], [`whatif::SweepStudy`] |
//! | what a ranking means for one client | [`client::ClientFile`], [`client::summary`] | a sentence |
//! | the decision in the reader's words | [`decision::decide`] | [`decision::Decision`] |
//! | which cushion stays best under uncertainty | [`robust::robust_rank`] | [`robust::RobustStudy`] |
//! | what the paper says beside what we compute | [`paper::paper_comparison`] | [`paper::ClaimRow`]s |
//! | which cushions bottom out on the route | [`bottoming::catalog_compression`] | [`bottoming::CushionBottoming`]s |
//! | everything a report shows | [`report::report`] | [`report::ReportData`] |
//! | which inputs look like unit slips | [`plausibility::warnings`] | [`crate::model::ranges::Warning`]s |

pub mod bottoming;
pub mod client;
pub mod decision;
pub mod exposure;
pub mod frf;
pub mod modes;
pub mod optimize;
pub mod paper;
pub mod plausibility;
pub mod progress;
pub mod rank;
pub mod report;
pub mod robust;
pub mod simulate;
pub mod whatif;

use crate::design::catalog::{Catalog, Cushion};
use crate::error::{Input, Location, Result};
use crate::load::road::Surface;
use crate::model::{Change, Model, Parameter};
use crate::objective::{objectives_by_name, Evaluator, Setting};

/// A model with the cushion chosen from a catalogue and the what-if changes applied.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The model as described, before cushion and changes.
    pub base: Model,
    /// The catalogue the cushion comes from and that rankings rank.
    pub catalog: Catalog,
    /// The chosen cushion.
    pub cushion: Cushion,
    /// The what-if changes, in the order applied.
    pub changes: Vec<Change>,
    /// The model with the cushion in its cushion link and the changes applied.
    pub model: Model,
}

impl Scenario {
    /// The id of the cushion written in a model file when no catalogue cushion has its values.
    pub const MODEL_CUSHION_ID: &'static str = "model-cushion";

    /// The scenario for a cushion of the catalogue (by id) and what-if changes written
    /// `TARGET=VALUE`. With no id, the cushion is the one written in the model's cushion link
    /// (for the seed model, Vector's values); it takes the id and name of a catalogue cushion
    /// with exactly those values, else it is [`Scenario::MODEL_CUSHION_ID`].
    pub fn new(
        base: Model,
        catalog: Catalog,
        cushion_id: Option<&str>,
        changes: &[String],
    ) -> Result<Scenario> {
        // The cushion first, so that an unknown cushion is said before a faulty change.
        Self::cushion_of(&base, &catalog, cushion_id)?;
        let changes = changes
            .iter()
            .map(|c| Change::parse(c, &base))
            .collect::<std::result::Result<Vec<_>, _>>()?;
        Self::from_changes(base, catalog, cushion_id, changes)
    }

    /// [`Scenario::new`] with the what-if changes typed (`Change::new(Parameter::Mass("head".into()),
    /// 6.0)`), each checked against the model as it is applied.
    pub fn from_changes(
        base: Model,
        catalog: Catalog,
        cushion_id: Option<&str>,
        changes: Vec<Change>,
    ) -> Result<Scenario> {
        let cushion = Self::cushion_of(&base, &catalog, cushion_id)?;
        let model = base
            .with_cushion(cushion.stiffness_n_per_m, cushion.damping_n_s_per_m)?
            .with_changes(&changes)?;
        Ok(Scenario {
            base,
            catalog,
            cushion,
            changes,
            model,
        })
    }

    /// The catalogue's cushion `cushion_id`, or without one the cushion written in the model.
    fn cushion_of(base: &Model, catalog: &Catalog, cushion_id: Option<&str>) -> Result<Cushion> {
        Ok(match cushion_id {
            Some(id) => catalog
                .get(id)
                .cloned()
                .ok_or_else(|| catalog.unknown(id))?,
            None => {
                let link = base.cushion();
                let (k, c) = (link.stiffness_n_per_m, link.damping_n_s_per_m);
                catalog
                    .cushions
                    .iter()
                    .find(|x| x.stiffness_n_per_m == k && x.damping_n_s_per_m == c)
                    .cloned()
                    .unwrap_or_else(|| Cushion {
                        id: Self::MODEL_CUSHION_ID.to_string(),
                        name: format!("the cushion written in model {}", base.id()),
                        category: None,
                        stiffness_n_per_m: k,
                        damping_n_s_per_m: c,
                        extra: Vec::new(),
                    })
            }
        })
    }

    /// The chosen cushion as it stands in the model: its id, name and catalogue columns with the
    /// stiffness and damping after the changes (`cushion.damping=…` included), which is what a
    /// single cushion's response (`simulate`) integrates.
    pub fn modelled_cushion(&self) -> Cushion {
        let link = self.model.cushion();
        Cushion {
            stiffness_n_per_m: link.stiffness_n_per_m,
            damping_n_s_per_m: link.damping_n_s_per_m,
            ..self.cushion.clone()
        }
    }

    /// The model with another cushion of this stiffness and damping, changes applied.
    pub fn model_with_cushion(
        &self,
        stiffness_n_per_m: f64,
        damping_n_s_per_m: f64,
    ) -> Result<Model> {
        self.base
            .with_cushion(stiffness_n_per_m, damping_n_s_per_m)?
            .with_changes(&self.changes)
    }

    /// Refuses a change of the cushion's own stiffness or damping in a study that gives every
    /// cushion its own values: ranking a catalogue, optimising the cushion, a what-if of the
    /// ranking and the optimum. There the change would be overridden by each cushion's values
    /// and the answer would be the same as without it, while saying it was made. `study`
    /// names the study in the message (`ranking a catalogue`). Each such study calls it
    /// itself, before its work, so every front end says the same. One cushion's response with
    /// other values (frf, simulate, modes) and a sweep of the cushion's value take the change.
    pub fn refuse_cushion_changes(&self, study: &str) -> Result<()> {
        let cushion = self.base.link_index("cushion");
        for change in &self.changes {
            let (Parameter::Stiffness(id) | Parameter::Damping(id)) = &change.parameter else {
                continue;
            };
            if self.base.link_index(id) != cushion {
                continue;
            }
            return Err(crate::error::InputError::new(format!(
                "a change of the cushion's own value ({}) has no effect when {study}: each \
                 cushion there brings its own stiffness and damping",
                change.parameter
            ))
            .at(Location::given(Input::Set, change.parameter.to_string()))
            .hint(
                "to see one cushion with other values, give the change to frf, simulate or \
                 modes, or sweep it (whatif --sweep cushion.stiffness=20kN/m..250kN/m:5); to \
                 rank or place such a cushion, add it to the catalogue",
            )
            .into());
        }
        Ok(())
    }

    /// The baseline: the same model and cushion without the changes.
    pub fn baseline(&self) -> Result<Model> {
        self.base.with_cushion(
            self.cushion.stiffness_n_per_m,
            self.cushion.damping_n_s_per_m,
        )
    }
}

/// The objective a study minimises when none is named (the report has its own three).
pub const DEFAULT_OBJECTIVES: [&str; 1] = ["head-peak"];

/// The objectives asked about and the setting they are evaluated in.
#[derive(Debug, Clone)]
pub struct ObjectiveQuestion {
    /// Objective names ([`crate::objective::ObjectiveSpec::parse`]), the first one leading.
    pub names: Vec<String>,
    /// The band, Hz.
    pub band_hz: (f64, f64),
    /// The ground roughness.
    pub surface: Surface,
    /// The travel speed, m/s.
    pub speed_m_s: f64,
    /// A client's route, for the route objectives (`seat-vdv`, `head-aw-route`, …); None when
    /// no route is given (route objectives are then refused).
    pub route: Option<crate::load::route::Route>,
}

impl ObjectiveQuestion {
    /// The same question about other objectives.
    pub fn with_names(&self, names: &[String]) -> ObjectiveQuestion {
        ObjectiveQuestion {
            names: names.to_vec(),
            ..self.clone()
        }
    }

    /// The setting: the band with its quadrature, the surface at the speed.
    pub fn setting(&self) -> Result<Setting> {
        let speed = crate::load::road::check_speed_m_s(self.speed_m_s)?;
        for (f, input) in [
            (self.band_hz.0, Input::BandMin),
            (self.band_hz.1, Input::BandMax),
        ] {
            crate::model::ranges::check_range(
                f,
                crate::model::ranges::FREQUENCY_HZ,
                "a band edge",
                "Hz",
            )
            .map_err(|e| e.at(Location::of(input)))?;
        }
        crate::load::road::check_coverage(&self.surface, self.band_hz, speed)?;
        Setting::new(self.band_hz.0, self.band_hz.1, self.surface.clone(), speed)
    }

    /// The evaluator of these objectives for a model (which carries the reference cushion).
    pub fn evaluator(&self, model: &Model) -> Result<Evaluator> {
        // A route's samples are counted before it is realised (the route objectives' engine
        // lays and samples it when the evaluator is made).
        if let Some(route) = &self.route {
            crate::objective::route::check_route(model, route, self.band_hz.1)?;
        }
        Evaluator::with_route(
            model,
            self.setting()?,
            objectives_by_name(&self.names, model)?,
            self.route.as_ref(),
        )
    }
}

/// Name and SI unit of an objective, for presenting its values.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ObjectiveInfo {
    /// The objective's name.
    pub name: String,
    /// Its SI unit ("" for a ratio, "%" for a percentage).
    pub unit: &'static str,
}

/// The objectives of an evaluator, as data.
pub fn objective_infos(evaluator: &Evaluator) -> Vec<ObjectiveInfo> {
    evaluator
        .objectives
        .iter()
        .map(|o| ObjectiveInfo {
            name: o.name().to_string(),
            unit: o.unit(),
        })
        .collect()
}

/// A study's setting, as data: what its numbers answer.
#[derive(Debug, Clone, PartialEq)]
pub struct SettingSummary {
    /// The band, Hz.
    pub fmin_hz: f64,
    /// The band, Hz.
    pub fmax_hz: f64,
    /// `iso8608:C` or `psd:FILE`.
    pub surface: String,
    /// The travel speed, m/s.
    pub speed_m_s: f64,
    /// The route the route objectives were evaluated over, when they were.
    pub route: Option<RouteSummary>,
}

/// A route as evaluated, as data.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteSummary {
    /// Where it came from.
    pub source: String,
    /// Its name, when the file gives one.
    pub name: Option<String>,
    /// Trips a day.
    pub trips_per_day: f64,
    /// The ground's length, m.
    pub length_m: f64,
    /// One trip's duration as evaluated (the last wheel off the ground), s.
    pub duration_s: f64,
    /// The sample rate of the evaluation, Hz.
    pub sample_rate_hz: f64,
    /// The seed of the ISO 8608 realisations.
    pub seed: u64,
    /// Each segment's spelling and speed (m/s), in order.
    pub segments: Vec<(String, f64)>,
}

impl SettingSummary {
    /// The summary of an evaluator's setting.
    pub fn of(evaluator: &Evaluator) -> SettingSummary {
        let s = &evaluator.setting;
        SettingSummary {
            fmin_hz: s.fmin_hz,
            fmax_hz: s.fmax_hz,
            surface: s.surface.describe(),
            speed_m_s: s.speed_m_s,
            route: evaluator.route.as_ref().map(|r| RouteSummary {
                source: r.route.source.clone(),
                name: r.route.name.clone(),
                trips_per_day: r.route.trips_per_day,
                length_m: r.route.length_m(),
                duration_s: r.duration_s(),
                sample_rate_hz: r.sample_rate_hz,
                seed: r.route.seed,
                segments: r
                    .route
                    .segments
                    .iter()
                    .map(|s| (s.segment.describe(), s.speed_m_s))
                    .collect(),
            }),
        }
    }
}

/// The DOF with this id, located at `input` when the model has none.
pub fn dof(model: &Model, id: &str, input: Input) -> Result<usize> {
    model.mass_index(id).ok_or_else(|| {
        crate::error::InputError::new(format!("`{id}` is not a mass of model {}", model.id()))
            .suggesting(id, model.dof_ids())
            .at(Location::given(input, id))
            .hint(format!(
                "choose from the model's masses: {}",
                crate::error::shortlist(id, model.dof_ids())
            ))
            .into()
    })
}

/// The DOFs a list names, located at `input`: `all` for every mass in the model's order, or ids
/// separated by commas (each checked by [`dof`]); an empty list names none (each study says
/// whether it needs one).
pub fn dofs(model: &Model, list: &str, input: Input) -> Result<Vec<usize>> {
    match list {
        "" => Ok(Vec::new()),
        "all" => Ok((0..model.masses().len()).collect()),
        _ => list
            .split(',')
            .map(|id| dof(model, id.trim(), input))
            .collect(),
    }
}
