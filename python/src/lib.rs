//! The Python bindings of cushionopt: one entry point, [`call`], that takes a study's name and its
//! request as JSON (plus any numeric arrays as little-endian f64 bytes), runs the library's study
//! layer with the GIL released, and returns the result as JSON (plus its arrays as bytes).
//!
//! Why JSON across the boundary: the requests and results are small, typed structures; serde
//! gives one checked path for every study (an unknown or missing field is an error, not a
//! silent default), and the Python side (`cushionopt/_core.py`) turns the result into typed
//! objects and numpy arrays. serde_json writes the shortest representation that round-trips and
//! Python's `json` reads it back exactly, so no number changes on the way. Large series (frequency
//! responses, time responses, signals) travel as raw f64 bytes instead, copied once.
//!
//! Nothing here decides anything: every rule (defaults of the studies, parsing of objective
//! names, constraints, changes, profiles, surfaces; ranking; errors) is the library's.

use cushionopt::design::catalog::Catalog;
use cushionopt::design::optimize::{Bounds, FrontOptions};
use cushionopt::error::{Error, Input, InputError, Location};
use cushionopt::load::road::parse_surface;
use cushionopt::model::{BodyScaling, Model, Parameter};
use cushionopt::present::rows::{design_json, violations_json};
use cushionopt::response::frf::{Method, Spacing};
use cushionopt::response::Quantity;
use cushionopt::study::client::{ClientFile, Given};
use cushionopt::study::optimize::{place_catalog, ConstraintSpec, FrontSpec};
use cushionopt::study::robust::{RobustSpec, RobustStudy, Uncertainty};
use cushionopt::study::{self, ObjectiveQuestion, Scenario, SettingSummary, DEFAULT_OBJECTIVES};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use serde::Deserialize;
use serde_json::{json, Map, Value};
use std::path::{Path, PathBuf};

mod population;

/// A model as Python describes it: where it comes from, the body mass, the what-if changes.
#[derive(Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub(crate) struct ModelSpec {
    /// A built-in id (`weerapong2021`), or None for `toml`.
    builtin: Option<String>,
    /// A model description (TOML text).
    toml: Option<String>,
    /// Where the TOML came from (a path or `<text>`), for messages.
    source: Option<String>,
    /// Scale the occupant to this body mass, kg.
    body_mass_kg: Option<f64>,
    /// `proportional` or `mass-only`.
    body_scaling: Option<String>,
    /// What-if changes `TARGET=VALUE`, in order.
    #[serde(default)]
    changes: Vec<String>,
}

/// A catalogue: built in, or CSV / TOML text.
#[derive(Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub(crate) struct CatalogSpec {
    /// `builtin`, `csv` or `toml`.
    kind: String,
    text: Option<String>,
    source: Option<String>,
}

/// The objectives and their setting.
#[derive(Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub(crate) struct QuestionSpec {
    objectives: Vec<String>,
    fmin_hz: f64,
    fmax_hz: f64,
    surface: String,
    speed_m_s: f64,
    /// A route file's text, its source and the folder its `file:` segments are relative to.
    route: Option<RouteSpec>,
    trips_per_day: Option<f64>,
    /// (name, weight) pairs; objectives not named weigh 1.
    #[serde(default)]
    weights: Vec<(String, f64)>,
    #[serde(default)]
    constraints: Vec<String>,
}

#[derive(Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub(crate) struct RouteSpec {
    text: String,
    source: String,
    folder: Option<String>,
}

fn read_text(path: &str) -> std::io::Result<String> {
    std::fs::read_to_string(path)
}

impl ModelSpec {
    /// The model as described, scaled to the body mass (before cushion and changes).
    pub(crate) fn base(&self) -> cushionopt::error::Result<Model> {
        let model = match (&self.builtin, &self.toml) {
            (Some(id), _) => Model::built_in(id).ok_or_else(|| {
                let ids: Vec<&str> = cushionopt::model::BUILT_IN_MODELS
                    .iter()
                    .map(|(id, _)| *id)
                    .collect();
                Error::from(
                    InputError::new(format!("`{id}` is not a built-in model"))
                        .suggesting(id, ids.iter().copied())
                        .at(Location::given(Input::Model, id.clone()))
                        .hint(format!("choose one of: {}", ids.join(", "))),
                )
            })?,
            (None, Some(text)) => {
                Model::from_toml_str(text, self.source.as_deref().unwrap_or("<text>"))?
            }
            (None, None) => Model::built_in("weerapong2021").expect("the seed model is built in"),
        };
        let scaling = match &self.body_scaling {
            None => BodyScaling::default(),
            Some(t) => BodyScaling::parse(t)?,
        };
        match self.body_mass_kg {
            None => Ok(model),
            Some(kg) => model.with_body_mass(kg, scaling),
        }
    }
}

impl CatalogSpec {
    pub(crate) fn load(&self) -> cushionopt::error::Result<Catalog> {
        let source = self.source.as_deref().unwrap_or("<text>");
        let text = self.text.as_deref().unwrap_or("");
        match self.kind.as_str() {
            "builtin" => Ok(Catalog::built_in()),
            "csv" => Catalog::from_csv_str(text, source),
            _ => Catalog::from_toml_str(text, source),
        }
    }
}

impl QuestionSpec {
    pub(crate) fn question(&self) -> cushionopt::error::Result<ObjectiveQuestion> {
        let surface = parse_surface(&self.surface, read_text)?;
        let route = match &self.route {
            None => None,
            Some(r) => {
                let folder = std::path::PathBuf::from(r.folder.clone().unwrap_or_default());
                Some(cushionopt::load::route::Route::from_toml_str(
                    &r.text,
                    &r.source,
                    |p| {
                        let p = std::path::Path::new(p);
                        let full = if p.is_absolute() {
                            p.to_path_buf()
                        } else {
                            folder.join(p)
                        };
                        std::fs::read_to_string(full)
                    },
                )?)
            }
        };
        let route = match (route, self.trips_per_day) {
            (route, None) => route,
            (None, Some(_)) => {
                return Err(
                    InputError::new("a number of trips a day was given without a route")
                        .at(Location::of(Input::TripsPerDay))
                        .hint("give the route too, or drop trips_per_day")
                        .into(),
                )
            }
            (Some(mut route), Some(n)) => {
                if !cushionopt::load::route::is_trips_per_day(n) {
                    return Err(
                        InputError::new(format!("{n} is not a number of trips a day"))
                            .at(Location::of(Input::TripsPerDay))
                            .hint(format!(
                                "give a positive number of trips, at most {}",
                                cushionopt::load::route::MAX_TRIPS_PER_DAY
                            ))
                            .into(),
                    );
                }
                route.trips_per_day = n;
                Some(route)
            }
        };
        Ok(ObjectiveQuestion {
            names: self.objectives.clone(),
            band_hz: (self.fmin_hz, self.fmax_hz),
            surface,
            speed_m_s: self.speed_m_s,
            route,
        })
    }

    /// One weight per objective (1 unless named), checked by the library.
    pub(crate) fn weights(&self, names: &[String]) -> cushionopt::error::Result<Vec<f64>> {
        let mut weights = vec![1.0; names.len()];
        for (name, w) in &self.weights {
            let Some(i) = names.iter().position(|n| n == name) else {
                return Err(InputError::new(format!(
                    "`{name}` is not one of the objectives minimised ({})",
                    names.join(", ")
                ))
                .at(Location::given(Input::Weight, name.clone()))
                .hint("weight an objective given in objectives")
                .into());
            };
            weights[i] = *w;
        }
        cushionopt::design::compromise::check_weights(&weights, names.len())?;
        Ok(weights)
    }
}

/// A client file as Python read it: its text, where it came from (for messages) and the
/// folder its route is relative to (None: the working directory).
#[derive(Deserialize, Clone)]
#[serde(deny_unknown_fields)]
struct ClientSpec {
    text: String,
    source: String,
    folder: Option<String>,
}

/// A study's whole request: the scenario, and per study its own fields (`args`).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Request {
    #[serde(default = "default_model")]
    model: ModelSpec,
    #[serde(default = "default_catalog")]
    catalog: CatalogSpec,
    cushion: Option<String>,
    question: Option<QuestionSpec>,
    /// A client file standing in for what the call does not give (the library's rule,
    /// `study::client::ClientFile::apply`, as the command line's `--client`).
    client: Option<ClientSpec>,
    #[serde(default)]
    args: Value,
}

fn default_model() -> ModelSpec {
    ModelSpec {
        builtin: Some("weerapong2021".into()),
        toml: None,
        source: None,
        body_mass_kg: None,
        body_scaling: None,
        changes: Vec::new(),
    }
}

fn default_catalog() -> CatalogSpec {
    CatalogSpec {
        kind: "builtin".into(),
        text: None,
        source: None,
    }
}

impl Request {
    /// The request with its client file merged in ([`ClientFile::apply`]: what the call gives
    /// wins), and the default objective where neither names one.
    fn merged(mut self) -> cushionopt::error::Result<Request> {
        if let Some(c) = self.client.take() {
            let client = ClientFile::from_toml_str(&c.text, &c.source)?;
            let described = ModelSpec {
                body_mass_kg: None,
                body_scaling: None,
                changes: Vec::new(),
                ..self.model.clone()
            };
            client.check(&described.base()?, &self.catalog.load()?)?;
            let q = self.question.as_ref();
            let given = Given {
                body_mass_kg: self.model.body_mass_kg,
                body_scaling: self
                    .model
                    .body_scaling
                    .as_deref()
                    .map(BodyScaling::parse)
                    .transpose()?,
                cushion: self.cushion.clone(),
                changes: self.model.changes.clone(),
                objectives: q.map(|q| q.objectives.clone()).unwrap_or_default(),
                weights: q.map(|q| q.weights.clone()).unwrap_or_default(),
                constraints: q.map(|q| q.constraints.clone()).unwrap_or_default(),
                route: q.and_then(|q| q.route.as_ref().map(|r| PathBuf::from(&r.source))),
                trips_per_day: q.and_then(|q| q.trips_per_day),
            };
            let folder = PathBuf::from(c.folder.unwrap_or_default());
            let m = client.apply(given, &folder, &DEFAULT_OBJECTIVES);
            self.model.body_mass_kg = m.body_mass_kg;
            self.model.body_scaling = m.body_scaling.map(|s| s.name().to_string());
            self.model.changes = m.changes;
            self.cushion = m.cushion;
            if let Some(q) = self.question.as_mut() {
                if q.route.is_none() {
                    if let (Some(path), Some(r)) = (m.route, &client.route) {
                        q.route = Some(client_route(&path, &c.source, r.line)?);
                    }
                }
                q.objectives = m.objectives;
                q.weights = m.weights;
                q.constraints = m.constraints;
                q.trips_per_day = m.trips_per_day;
            }
        }
        if let Some(q) = self.question.as_mut() {
            if q.objectives.is_empty() {
                q.objectives = DEFAULT_OBJECTIVES.iter().map(|s| s.to_string()).collect();
            }
        }
        Ok(self)
    }

    fn scenario(&self) -> cushionopt::error::Result<Scenario> {
        Scenario::new(
            self.model.base()?,
            self.catalog.load()?,
            self.cushion.as_deref(),
            &self.model.changes,
        )
    }

    fn question(&self) -> cushionopt::error::Result<&QuestionSpec> {
        self.question.as_ref().ok_or_else(|| {
            Error::from(
                InputError::new("this study needs objectives").at(Location::of(Input::Objective)),
            )
        })
    }

    fn arg<T: for<'de> Deserialize<'de>>(&self, name: &str) -> cushionopt::error::Result<T> {
        let v = self.args.get(name).cloned().unwrap_or(Value::Null);
        serde_json::from_value(v)
            .map_err(|e| Error::from(InputError::new(format!("argument `{name}`: {e}"))))
    }
}

/// What a study returns: a JSON document, and arrays the document refers to by index.
pub(crate) struct Answer {
    pub(crate) doc: Value,
    pub(crate) arrays: Vec<Vec<f64>>,
}

impl Answer {
    fn json(doc: Value) -> Answer {
        Answer {
            doc,
            arrays: Vec::new(),
        }
    }
    /// Stores an array; the document holds `{"__array__": index}` in its place.
    fn array(&mut self, values: Vec<f64>) -> Value {
        self.arrays.push(values);
        json!({"__array__": self.arrays.len() - 1})
    }
}

/// The Python argument that sets a named input of the library (as `cli::flag` maps inputs to
/// flags, for this front end).
fn python_name(input: Input) -> &'static str {
    match input {
        Input::Model => "model",
        Input::Cushion => "cushion",
        Input::Catalog => "catalog",
        Input::Set => "changes",
        Input::Sweep => "parameter",
        Input::BandMin => "fmin_hz",
        Input::BandMax => "fmax_hz",
        Input::Points => "points",
        Input::Surface => "surface",
        Input::Speed => "speed_m_s",
        Input::Amplitude => "amplitude_m",
        Input::Objective => "objectives",
        Input::Constraint => "constraints",
        Input::StiffnessBounds => "stiffness_n_per_m",
        Input::DampingBounds => "damping_n_s_per_m",
        Input::Output => "outputs",
        Input::RelativeTo => "relative_to",
        Input::Drive => "drive",
        Input::OutputFile => "path",
        Input::Weight => "weights",
        Input::FrontTolerance => "front_tolerance",
        Input::FrontPoints => "front_points",
        Input::BodyMass => "body_mass_kg",
        Input::BodyScaling => "body_scaling",
        Input::Uncertainty => "uncertainty",
        Input::Samples => "samples",
        Input::Seed => "seed",
        Input::Client => "client",
        Input::Route => "route",
        Input::TripsPerDay => "trips_per_day",
        Input::SampleRate => "sample_rate_hz",
        Input::Band => "fmin_hz/fmax_hz",
        Input::Profile => "profile",
        Input::InitialState => "initial state",
        Input::Contact => "contact",
        Input::Record => "signal",
        Input::Unit => "signal unit",
        Input::Axis => "weighting",
        Input::Daily => "daily_s",
        Input::Grid => "grid",
        Input::Thickness => "thickness_m",
        Input::Quadrature => "the band's quadrature (a library setting)",
        // Identification is not bound in Python yet: the inputs keep the library's names.
        Input::TestMass => "test mass",
        Input::DropHeight => "drop height",
        Input::PeakAcceleration => "peak impact acceleration",
        Input::ReboundRatio => "rebound ratio",
        Input::AppendTo => "catalogue to append to",
        Input::Segment => "spectral segment length",
        Input::MinCoherence => "coherence threshold",
    }
}

/// An error as JSON for the Python side to raise: `InputError` with its fields, or another.
fn error_json(e: &Error) -> Value {
    match e {
        Error::Input(i) => {
            let mut text = String::new();
            i.write_with(&mut text, |x| python_name(x).to_string())
                .expect("writing to a String cannot fail");
            let loc = i.location.as_ref();
            json!({
                "kind": "input",
                "text": text,
                "message": i.message,
                "hint": i.hint,
                "input": loc.and_then(|l| l.input).map(python_name),
                "given": loc.map(|l| l.source.clone()),
                "line": loc.and_then(|l| l.line),
                "field": loc.and_then(|l| l.field.clone()),
            })
        }
        other => json!({"kind": "failure", "text": other.to_string()}),
    }
}

fn setting_json(s: &SettingSummary) -> Value {
    let route = s.route.as_ref().map(|r| {
        json!({"source": r.source, "name": r.name, "trips_per_day": r.trips_per_day,
               "length_m": r.length_m, "duration_s": r.duration_s,
               "sample_rate_hz": r.sample_rate_hz, "seed": r.seed,
               "segments": r.segments.iter().map(|(p, v)| json!({"profile": p, "speed_m_s": v})).collect::<Vec<_>>()})
    });
    json!({"fmin_hz": s.fmin_hz, "fmax_hz": s.fmax_hz, "surface": s.surface,
           "speed_m_s": s.speed_m_s, "route": route})
}

fn infos_json(infos: &[study::ObjectiveInfo]) -> Value {
    Value::Array(
        infos
            .iter()
            .map(|o| json!({"name": o.name, "unit": o.unit}))
            .collect(),
    )
}

fn cushion_json(c: &cushionopt::design::catalog::Cushion) -> Value {
    let extra: Map<String, Value> = c
        .extra
        .iter()
        .map(|(k, v)| (k.clone(), Value::from(v.clone())))
        .collect();
    json!({"id": c.id, "name": c.name, "category": c.category,
           "stiffness_n_per_m": c.stiffness_n_per_m, "damping_n_s_per_m": c.damping_n_s_per_m,
           "extra": extra})
}

fn constraints_of(
    texts: &[String],
    model: &Model,
    catalog: &Catalog,
) -> cushionopt::error::Result<Vec<ConstraintSpec>> {
    texts
        .iter()
        .map(|t| ConstraintSpec::parse_for_catalog(t, model, catalog))
        .collect()
}

fn robust_spec(r: &Request) -> cushionopt::error::Result<Option<RobustSpec>> {
    let Some(text) = r.arg::<Option<String>>("uncertainty")? else {
        return Ok(None);
    };
    let spec = RobustSpec {
        uncertainty: Uncertainty::parse(&text)?,
        samples: r.arg::<Option<usize>>("samples")?.unwrap_or(1000),
        seed: r.arg::<Option<u64>>("seed")?.unwrap_or(1),
    };
    spec.check()?;
    Ok(Some(spec))
}

fn robust_json(robust: &RobustStudy, catalog: &Catalog, names: &[String]) -> Value {
    let ids: Vec<&str> = catalog.cushions.iter().map(|c| c.id.as_str()).collect();
    let u = &robust.spec.uncertainty;
    let cushions: Vec<Value> = robust
        .cushions
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let objectives: Map<String, Value> = names
                .iter()
                .zip(&r.objectives)
                .map(|(n, s)| (n.clone(), json!({"median": s.median, "p10": s.p10, "p90": s.p90})))
                .collect();
            json!({"id": ids[i], "p_best": r.p_best, "p_best_standard_error": robust.standard_error(r.p_best),
                   "p_top3": r.p_top3, "p_feasible": r.p_feasible, "objectives": objectives})
        })
        .collect();
    json!({"samples": robust.spec.samples, "seed": robust.spec.seed,
           "uncertainty": {"occupant": u.occupant, "cushion": u.cushion, "chair": u.chair},
           "reliable_winner": robust.reliable_winner().map(|i| ids[i]),
           "verdict": robust.verdict(&ids), "cushions": cushions})
}

fn ranking_json(
    ranking: &[cushionopt::design::rank::RankedCushion],
    catalog: &Catalog,
    names: &[String],
) -> Value {
    Value::Array(
        ranking
            .iter()
            .map(|x| {
                let o: Map<String, Value> = names
                    .iter()
                    .zip(&x.objectives)
                    .map(|(n, v)| (n.clone(), Value::from(*v)))
                    .collect();
                json!({"rank": x.rank, "pareto_rank": x.pareto_rank,
                       "cushion": cushion_json(&catalog.cushions[x.cushion]),
                       "objectives": o, "compromise_score": x.compromise_score,
                       "feasible": x.feasibility.violations.is_empty(),
                       "violations": violations_json(&x.feasibility)})
            })
            .collect(),
    )
}

fn rank(r: &Request) -> cushionopt::error::Result<Answer> {
    let scenario = r.scenario()?;
    let q = r.question()?;
    let question = q.question()?;
    let weights = q.weights(&question.names)?;
    let constraints = constraints_of(&q.constraints, &scenario.model, &scenario.catalog)?;
    let study = study::rank::rank_constrained(&scenario, &question, &weights, &constraints)?;
    let names: Vec<String> = study.objectives.iter().map(|o| o.name.clone()).collect();
    let robust = match robust_spec(r)? {
        None => Value::Null,
        Some(spec) => {
            let rs =
                study::robust::robust_rank(&scenario, &question, &weights, &constraints, &spec)?;
            robust_json(&rs, &scenario.catalog, &names)
        }
    };
    Ok(Answer::json(json!({
        "model": scenario.model.id(),
        "cushion": scenario.cushion.id,
        "objectives": infos_json(&study.objectives),
        "setting": setting_json(&study.setting),
        "weights": study.weights,
        "ranking": ranking_json(&study.ranking, &scenario.catalog, &names),
        "best_on": study.best_on.iter().map(|&i| scenario.catalog.cushions[i].id.clone()).collect::<Vec<_>>(),
        "robust": robust,
    })))
}

fn search_spec(
    r: &Request,
    model: &Model,
    q: &QuestionSpec,
) -> cushionopt::error::Result<study::optimize::SearchSpec> {
    let k: (f64, f64) = r.arg("stiffness_n_per_m")?;
    let c: (f64, f64) = r.arg("damping_n_s_per_m")?;
    Ok(study::optimize::SearchSpec {
        bounds: Bounds::new(k, c)?,
        constraints: q
            .constraints
            .iter()
            .map(|t| ConstraintSpec::parse(t, model))
            .collect::<std::result::Result<_, _>>()?,
        grid: r.arg("grid")?,
        thickness_m: r.arg("thickness_m")?,
    })
}

fn optimize(r: &Request) -> cushionopt::error::Result<Answer> {
    let scenario = r.scenario()?;
    let q = r.question()?;
    let question = q.question()?;
    let spec = search_spec(r, &scenario.model, q)?;
    study::optimize::check_catalog(&scenario, &spec)?;
    let defaults = FrontOptions::default();
    let front = FrontSpec {
        options: FrontOptions {
            tolerance: r
                .arg::<Option<f64>>("front_tolerance")?
                .unwrap_or(defaults.tolerance),
            max_points: r
                .arg::<Option<usize>>("front_points")?
                .unwrap_or(defaults.max_points),
            ..defaults
        },
        weights: q.weights(&question.names)?,
    };
    let study = study::optimize::optimize_with_front(&scenario, &question, &spec, &front)?;
    let infos = study::objective_infos(&study.evaluator);
    let names: Vec<String> = infos.iter().map(|o| o.name.clone()).collect();
    let name_refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let placements = place_catalog(&scenario, &study)?;
    let o = &study.outcome;
    let front_json: Vec<Value> = o
        .front
        .iter()
        .map(|d| design_json(&study, &name_refs, d))
        .collect();
    let placements_json: Vec<Value> = placements
        .iter()
        .map(|p| {
            let values: Map<String, Value> = names
                .iter()
                .zip(&p.values)
                .map(|(n, v)| (n.clone(), Value::from(*v)))
                .collect();
            json!({"id": scenario.catalog.cushions[p.index].id, "objectives": values,
                   "gap": p.gap, "design_distance": p.design_distance,
                   "dominated_by_front": p.dominated_by_front,
                   "feasible": p.feasibility.violations.is_empty(),
                   "violations": violations_json(&p.feasibility)})
        })
        .collect();
    Ok(Answer::json(json!({
        "model": scenario.model.id(),
        "objectives": infos_json(&infos),
        "minimised": names[..study.minimised].to_vec(),
        "setting": setting_json(&SettingSummary::of(&study.evaluator)),
        "optimum": design_json(&study, &name_refs, &o.optimum),
        "front": front_json,
        "compromise": study.compromise.as_ref().map(|c| c.index),
        "knee": study.knee.as_ref().map(|k| k.index),
        "evaluations": o.evaluations,
        "catalog": placements_json,
    })))
}

fn whatif(r: &Request) -> cushionopt::error::Result<Answer> {
    let scenario = r.scenario()?;
    let q = r.question()?;
    let question = q.question()?;
    let search = search_spec(r, &scenario.model, q)?;
    let study = study::whatif::compare(&scenario, &question, &search)?;
    let names: Vec<String> = study
        .baseline
        .ranking
        .objectives
        .iter()
        .map(|o| o.name.clone())
        .collect();
    let side = |s: &study::whatif::Side| {
        let d = &s.optimum.outcome.optimum;
        let optimum_names = s.optimum.evaluator.names();
        json!({"ranking": ranking_json(&s.ranking.ranking, &scenario.catalog, &names),
               "optimum": {"stiffness_n_per_m": d.stiffness_n_per_m, "damping_n_s_per_m": d.damping_n_s_per_m,
                           "objectives": {optimum_names[0]: d.values[0]}}})
    };
    Ok(Answer::json(json!({
        "changes": r.model.changes,
        "objectives": infos_json(&study.baseline.ranking.objectives),
        "setting": setting_json(&SettingSummary::of(&study.baseline.optimum.evaluator)),
        "baseline": side(&study.baseline),
        "whatif": side(&study.whatif),
    })))
}

fn sweep(r: &Request) -> cushionopt::error::Result<Answer> {
    let scenario = r.scenario()?;
    let q = r.question()?;
    let question = q.question()?;
    let target: String = r.arg("parameter")?;
    let values: Vec<f64> = r.arg("values")?;
    let spec = study::whatif::SweepSpec {
        parameter: Parameter::parse(&target, &scenario.model, Input::Sweep)?,
        values,
    };
    let study = study::whatif::sweep(&scenario, &question, &spec)?;
    let names: Vec<String> = study.objectives.iter().map(|o| o.name.clone()).collect();
    let rows: Vec<Value> = study
        .rows
        .iter()
        .map(|row| {
            let o: Map<String, Value> = names
                .iter()
                .zip(&row.objectives)
                .map(|(n, v)| (n.clone(), Value::from(*v)))
                .collect();
            json!({"value": row.value, "objectives": o,
                   "best_catalog_cushion": scenario.catalog.cushions[row.best].id})
        })
        .collect();
    Ok(Answer::json(json!({
        "parameter": target.trim(),
        "value_unit": spec.parameter.field(),
        "cushion": scenario.cushion.id,
        "objectives": infos_json(&study.objectives),
        "rows": rows,
    })))
}

fn quantity(text: &str) -> cushionopt::error::Result<Quantity> {
    match text {
        "displacement" => Ok(Quantity::Displacement),
        "velocity" => Ok(Quantity::Velocity),
        "acceleration" => Ok(Quantity::Acceleration),
        other => Err(InputError::new(format!("unknown quantity `{other}`"))
            .hint("give displacement, velocity or acceleration")
            .into()),
    }
}

/// The DOFs of an `outputs` list: ids, or `["all"]` (the library's grammar of a DOF list).
fn outputs_of(model: &Model, outputs: &[String]) -> cushionopt::error::Result<Vec<usize>> {
    study::dofs(model, &outputs.join(","), Input::Output)
}

fn frf(r: &Request) -> cushionopt::error::Result<Answer> {
    let scenario = r.scenario()?;
    let model = &scenario.model;
    let drive: String = r.arg("drive")?;
    let drive = study::frf::parse_drive(model, &drive)?;
    let outputs = outputs_of(model, &r.arg::<Vec<String>>("outputs")?)?;
    let relative_to = r
        .arg::<Option<String>>("relative_to")?
        .map(|d| study::dof(model, &d, Input::RelativeTo))
        .transpose()?;
    let quantity = quantity(&r.arg::<String>("quantity")?)?;
    let spacing = match r.arg::<String>("spacing")?.as_str() {
        "linear" => Spacing::Linear,
        _ => Spacing::Log,
    };
    let grid = cushionopt::response::frf::frequency_grid(
        r.arg("fmin_hz")?,
        r.arg("fmax_hz")?,
        r.arg("points")?,
        spacing,
    )?;
    let amplitude_m = match r.arg::<Option<f64>>("amplitude_m")? {
        None => model.ground_amplitude_m(),
        Some(v) if v.is_nan() || v <= 0.0 => {
            return Err(
                InputError::new(format!("the amplitude must be positive, got {v}"))
                    .at(Location::of(Input::Amplitude))
                    .hint("give a length in metres, for example amplitude_m=0.005")
                    .into(),
            )
        }
        Some(v) => v,
    };
    let method = match r.arg::<String>("method")?.as_str() {
        "direct" => Method::Direct,
        _ => Method::Modal,
    };
    let request = study::frf::FrfRequest {
        drive,
        outputs,
        relative_to,
        quantity,
        frequency_hz: grid,
        amplitude_m,
        method,
        speed_m_s: r.arg::<Option<f64>>("speed_m_s")?,
    };
    let study = study::frf::frequency_response(&scenario, &request)?;
    let mut answer = Answer::json(Value::Null);
    let frequency = answer.array(study.frequency_hz.clone());
    let mut series = Vec::new();
    for s in study.series {
        let p = s.peak;
        let magnitude = answer.array(s.magnitude);
        let phase = answer.array(s.phase_deg);
        let amplitude = s.amplitude.map(|a| answer.array(a));
        series.push(json!({
            "output": s.output_id, "relative_to": s.relative_to_id,
            "magnitude": magnitude, "phase_deg": phase, "amplitude": amplitude,
            "peak": {"frequency_hz": p.frequency_hz, "magnitude": p.magnitude},
            "grid_peak": {"frequency_hz": p.grid.0, "magnitude": p.grid.1},
        }));
    }
    answer.doc = json!({
        "model": model.id(), "cushion": scenario.cushion.id,
        "quantity": quantity.name(),
        "magnitude_unit": study::frf::FrfStudy::magnitude_unit(&request),
        "method": study.method.name(), "fallback_reason": study.fallback_reason,
        "notes": study.notes,
        "amplitude_m": amplitude_m,
        "frequency_hz": frequency, "responses": series,
    });
    Ok(answer)
}

fn simulate(r: &Request) -> cushionopt::error::Result<Answer> {
    let scenario = r.scenario()?;
    let model = &scenario.model;
    let speed: f64 = r.arg("speed_m_s")?;
    let outputs = outputs_of(model, &r.arg::<Vec<String>>("outputs")?)?;
    let quantity = quantity(&r.arg::<String>("quantity")?)?;
    let segments: Vec<cushionopt::load::profile::Segment> = r
        .arg::<Vec<String>>("profile")?
        .iter()
        .enumerate()
        .map(|(i, s)| cushionopt::load::profile::parse_segment(s, i, read_text))
        .collect::<cushionopt::error::Result<_>>()?;
    let mut options = study::simulate::SimulateOptions::new(outputs, quantity);
    options.seed = r.arg::<Option<u64>>("seed")?.unwrap_or(options.seed);
    options.sample_rate_hz = r.arg("sample_rate_hz")?;
    let t = study::simulate::simulate(&scenario, &segments, speed, &options)?;
    let mut answer = Answer::json(Value::Null);
    let time = answer.array(t.time_s);
    let mut ground = Vec::new();
    for g in t.ground {
        let h = answer.array(g.height_m.to_vec());
        ground.push(json!({"link": g.link, "position_m": g.position_m, "radius_m": g.radius_m, "height_m": h}));
    }
    let mut responses = Vec::new();
    for s in t.responses {
        // Accelerations are judged as ISO 2631-1 judges a seat record.
        let exposure = if quantity == Quantity::Acceleration {
            let e = study::simulate::acceleration_exposure(&s.values, t.sample_rate_hz)?;
            serde_json::to_value(&e).expect("an exposure serialises")
        } else {
            Value::Null
        };
        let values = answer.array(s.values);
        responses.push(json!({"output": s.output, "values": values, "peak": s.peak,
                              "peak_time_s": s.peak_time_s, "rms": s.rms, "exposure": exposure}));
    }
    answer.doc = json!({
        "model": t.model, "cushion": t.cushion, "speed_m_s": t.speed_m_s,
        "sample_rate_hz": t.sample_rate_hz, "quantity": t.quantity.name(), "unit": t.quantity.unit(),
        "profile_length_m": t.profile_length_m, "profile": t.profile, "seed": t.seed,
        "time_s": time, "ground": ground, "responses": responses,
    });
    Ok(answer)
}

fn exposure(r: &Request, signal: Vec<f64>) -> cushionopt::error::Result<Answer> {
    let rate: f64 = r.arg("sample_rate_hz")?;
    let weighting = cushionopt::exposure::ChannelWeighting::parse(&r.arg::<String>("weighting")?)?;
    let remove_mean: bool = r.arg("remove_mean")?;
    let daily_s: Option<f64> = r.arg("daily_s")?;
    let health_factor: f64 = r.arg::<Option<f64>>("health_factor")?.unwrap_or(1.0);
    let e = cushionopt::exposure::evaluate_owned(
        signal,
        rate,
        weighting,
        cushionopt::exposure::Options { remove_mean },
    )?;
    let daily = match daily_s {
        None => Value::Null,
        Some(t) => serde_json::to_value(e.daily(t, health_factor)?).expect("serialises"),
    };
    let mut doc = serde_json::to_value(&e).expect("an exposure serialises");
    doc["daily"] = daily;
    doc["health_factor"] = json!(health_factor);
    doc["rms_underestimates"] = json!(e.metrics.rms_underestimates());
    Ok(Answer::json(doc))
}

fn model_info(r: &Request) -> cushionopt::error::Result<Answer> {
    let scenario = r.scenario()?;
    let m = &scenario.model;
    let masses: Vec<Value> = m
        .masses()
        .iter()
        .map(|x| json!({"id": x.id, "mass_kg": x.mass_kg}))
        .collect();
    Ok(Answer::json(json!({
        "id": m.id(), "dofs": m.dof_ids(), "masses": masses,
        "cushion": cushion_json(&scenario.cushion),
        "cushion_stiffness_n_per_m": m.cushion().stiffness_n_per_m,
        "cushion_damping_n_s_per_m": m.cushion().damping_n_s_per_m,
        "built_in_text": r.model.builtin.as_deref().and_then(Model::built_in_text),
    })))
}

fn catalog_info(r: &Request) -> cushionopt::error::Result<Answer> {
    let catalog = r.catalog.load()?;
    Ok(Answer::json(json!({
        "cushions": catalog.cushions.iter().map(cushion_json).collect::<Vec<_>>(),
    })))
}

fn client_info(r: &Request) -> cushionopt::error::Result<Answer> {
    let text: String = r.arg("text")?;
    let source: String = r.arg("source")?;
    let c = study::client::ClientFile::from_toml_str(&text, &source)?;
    c.check(&r.model.base()?, &r.catalog.load()?)?;
    let values = |v: &[study::client::Located<String>]| -> Vec<String> {
        v.iter().map(|x| x.value.clone()).collect()
    };
    Ok(Answer::json(json!({
        "id": c.id,
        "body_mass_kg": c.body_mass_kg,
        "body_scaling": c.body_scaling.map(|s| s.name()),
        "current_cushion": c.current_cushion.as_ref().map(|x| x.value.clone()),
        "chair": values(&c.chair),
        "objectives": values(&c.objectives),
        "weights": c.weights.iter().map(|w| w.value.clone()).collect::<Vec<_>>(),
        "constraints": values(&c.constraints),
        "route": c.route.as_ref().map(|x| x.value.clone()),
        "trips_per_day": c.trips_per_day.as_ref().map(|x| x.value),
    })))
}

/// The route file a client file names, read (a path relative to the client file's folder).
fn client_route(path: &Path, client: &str, line: usize) -> cushionopt::error::Result<RouteSpec> {
    let text = read_text(&path.to_string_lossy()).map_err(|e| {
        Error::from(
            InputError::new(format!("route file `{}` cannot be read: {e}", path.display()))
                .at(Location::new(client).line(line).field("route"))
                .hint("give the route file's path relative to the client file (or absolute), or remove `route`"),
        )
    })?;
    Ok(RouteSpec {
        text,
        source: path.to_string_lossy().into_owned(),
        folder: path.parent().map(|p| p.to_string_lossy().into_owned()),
    })
}

fn dispatch(name: &str, request: &str, input: Vec<f64>) -> cushionopt::error::Result<Answer> {
    let r: Request = serde_json::from_str::<Request>(request)
        .map_err(|e| Error::from(InputError::new(format!("a malformed request: {e}"))))?
        .merged()?;
    match name {
        "frf" => frf(&r),
        "rank" => rank(&r),
        "optimize" => optimize(&r),
        "whatif" => whatif(&r),
        "sweep" => sweep(&r),
        "simulate" => simulate(&r),
        "exposure" => exposure(&r, input),
        "model_info" => model_info(&r),
        "catalog_info" => catalog_info(&r),
        "client_info" => client_info(&r),
        "population" => population::run(&r.model, &r.catalog, r.question()?, &r.args),
        other => Err(InputError::new(format!("no study `{other}`")).into()),
    }
}

fn to_bytes(values: &[f64]) -> Vec<u8> {
    let mut out = Vec::with_capacity(values.len() * 8);
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// Runs the study `name` on a JSON request, with the GIL released from parsing the request to
/// serialising the answer. `signal` is an input array as little-endian f64 bytes (empty when the
/// study takes none). Returns (ok, JSON, arrays as bytes, seconds the study took from parsing
/// the request to building the answer); when not ok the JSON is the error. The seconds let the
/// benchmark tell the binding's overhead from the computation.
#[pyfunction]
#[pyo3(signature = (name, request, signal = None))]
fn call<'py>(
    py: Python<'py>,
    name: &str,
    request: &str,
    signal: Option<&[u8]>,
) -> PyResult<(bool, String, Vec<Bound<'py, PyBytes>>, f64)> {
    let signal: Vec<f64> = signal
        .unwrap_or(&[])
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect();
    let (ok, text, blobs, seconds) = py.detach(|| {
        let start = std::time::Instant::now();
        let answer = dispatch(name, request, signal);
        let seconds = start.elapsed().as_secs_f64();
        match answer {
            Ok(a) => (
                true,
                a.doc.to_string(),
                a.arrays.iter().map(|x| to_bytes(x)).collect::<Vec<_>>(),
                seconds,
            ),
            Err(e) => (false, error_json(&e).to_string(), Vec::new(), seconds),
        }
    });
    let blobs = blobs.iter().map(|b| PyBytes::new(py, b)).collect();
    Ok((ok, text, blobs, seconds))
}

/// The library's version (the cushionopt crate's, which every document names; this binding
/// crate's own version may differ).
#[pyfunction]
fn version() -> &'static str {
    cushionopt::VERSION
}

#[pymodule]
fn _cushionopt(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(call, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    Ok(())
}
