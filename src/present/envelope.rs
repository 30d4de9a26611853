//! The envelope of every JSON document: which schema it follows, which cushionopt wrote it, what
//! it was computed from and the unit of each numeric field. Built here once, for every front end
//! (the command line's documents, the web page's API, a library user's own), so every document
//! says the same things the same way (docs/schemas/ has one JSON Schema per document).
//!
//! A document is its body (a JSON object, or a typed struct) with an [`Envelope`] around it:
//! [`document`] puts the envelope's keys into a body object; a typed document holds an
//! [`Envelope`] as a `#[serde(flatten)]` field, whose keys then come first as it is written.
//! What the inputs were is said in the words the user gave them ([`ScenarioGiven`],
//! [`QuestionGiven`]), which each front end fills from its own inputs.

use crate::design::catalog::{Catalog, Cushion};
use crate::model::BodyScaling;
use crate::objective::{OBJECTIVES, ROUTE_OBJECTIVES};
use crate::study::{ObjectiveInfo, Scenario};
use serde::Serialize;
use serde_json::{json, Map, Value};

/// The version of every document's schema; raised when a key changes meaning or goes away
/// (adding keys keeps it).
pub const SCHEMA_VERSION: u32 = 1;

/// The schema name of a document: `cushionopt.rank/1`.
pub fn schema_name(document: &str) -> String {
    format!("cushionopt.{document}/{SCHEMA_VERSION}")
}

/// The keys every document carries, around its body.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Envelope {
    /// The schema the document follows ([`schema_name`]).
    pub schema: String,
    /// The cushionopt that wrote it ([`crate::VERSION`]).
    pub cushionopt_version: &'static str,
    /// What it was computed from, as given.
    pub inputs: Map<String, Value>,
    /// The unit of each numeric field, by field name ("1" for a ratio).
    pub units: Map<String, Value>,
}

impl Envelope {
    /// The envelope of document `name` (`rank`, `frf`) with these inputs and `(field, unit)`s.
    pub fn new(name: &str, inputs: Map<String, Value>, units: &[(String, String)]) -> Envelope {
        Envelope {
            schema: schema_name(name),
            cushionopt_version: crate::VERSION,
            inputs,
            units: units
                .iter()
                .map(|(k, u)| (k.clone(), Value::from(u.clone())))
                .collect(),
        }
    }

    /// The whole document: the body's keys with the envelope's beside them (the serialiser sorts
    /// keys alphabetically).
    pub fn around(self, body: Map<String, Value>) -> Value {
        let mut doc = body;
        doc.insert("schema".into(), Value::from(self.schema));
        doc.insert(
            "cushionopt_version".into(),
            Value::from(self.cushionopt_version),
        );
        doc.insert("inputs".into(), Value::Object(self.inputs));
        doc.insert("units".into(), Value::Object(self.units));
        Value::Object(doc)
    }
}

/// A whole document: `schema`, `cushionopt_version`, `inputs` and `units` around the body
/// ([`Envelope::around`]).
pub fn document(
    name: &str,
    inputs: Map<String, Value>,
    units: &[(String, String)],
    body: Map<String, Value>,
) -> Value {
    Envelope::new(name, inputs, units).around(body)
}

/// A whole document around a typed body (a struct written as a JSON object, such as
/// [`crate::identify::Identified`]): as [`document`], its keys sorted alphabetically.
pub fn typed_document(
    name: &str,
    inputs: Map<String, Value>,
    units: &[(String, String)],
    body: &impl Serialize,
) -> serde_json::Result<Value> {
    match serde_json::to_value(body)? {
        Value::Object(body) => Ok(document(name, inputs, units, body)),
        _ => Err(serde::ser::Error::custom(
            "a document's body is written as a JSON object",
        )),
    }
}

/// The document as one line of text.
pub fn to_line(doc: &Value) -> String {
    doc.to_string() + "\n"
}

/// The unit of a field of a document, as the `units` map gives it ("1" for a ratio).
fn unit_text(si: &str) -> &str {
    match si {
        "" => "1",
        u => u,
    }
}

/// A unit list from string pairs.
pub fn units(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(k, u)| (k.to_string(), u.to_string()))
        .collect()
}

/// The units of the fields every cushion-carrying document shares.
pub fn cushion_units() -> Vec<(String, String)> {
    units(&[("stiffness_n_per_m", "N/m"), ("damping_n_s_per_m", "N*s/m")])
}

/// The `units` map entries for objectives: each name with its SI unit.
pub fn objective_units(objectives: &[ObjectiveInfo]) -> Vec<(String, String)> {
    objectives
        .iter()
        .map(|o| (o.name.clone(), unit_text(o.unit).to_string()))
        .collect()
}

/// The meaning of an objective name, from the objective registry (the general forms by
/// their prefix); empty for a name it does not know.
pub fn objective_meaning(name: &str) -> String {
    if let Some((_, _, meaning)) = OBJECTIVES
        .iter()
        .chain(ROUTE_OBJECTIVES)
        .find(|o| o.0 == name)
    {
        return meaning.to_string();
    }
    match name.split_once(':') {
        Some(("weighted-acceleration", dof)) => {
            format!("ISO 2631-1 Wk-weighted r.m.s. acceleration of {dof} for the surface and speed")
        }
        Some(("peak", dof)) => format!("peak of |H| at {dof} per unit ground motion over the band"),
        _ => String::new(),
    }
}

/// The objectives as the inputs give them: name, unit and meaning.
pub fn objectives_json(objectives: &[ObjectiveInfo]) -> Value {
    Value::Array(
        objectives
            .iter()
            .map(|o| {
                json!({"name": o.name, "unit": unit_text(o.unit),
                       "meaning": objective_meaning(&o.name)})
            })
            .collect(),
    )
}

/// The numeric extra fields of a catalogue: those whose every non-empty value is a finite number.
pub fn numeric_extra_fields(catalog: &Catalog) -> Vec<String> {
    catalog
        .extra_field_names()
        .into_iter()
        .filter(|name| {
            let mut any = false;
            let all =
                catalog
                    .cushions
                    .iter()
                    .all(|c| match c.extra.iter().find(|(n, _)| n == name) {
                        Some((_, v)) if !v.trim().is_empty() => {
                            any = true;
                            v.trim().parse::<f64>().is_ok_and(f64::is_finite)
                        }
                        _ => true,
                    });
            any && all
        })
        .collect()
}

/// A cushion's extra fields as JSON: numbers for the `numeric` columns ([`numeric_extra_fields`]:
/// `price_eur`: 220), `null` for an empty cell of one, text otherwise.
pub fn extra_json(cushion: &Cushion, numeric: &[String]) -> Map<String, Value> {
    cushion
        .extra
        .iter()
        .map(|(k, v)| {
            let value = if numeric.contains(k) {
                v.trim().parse::<f64>().map_or(Value::Null, Value::from)
            } else {
                Value::from(v.clone())
            };
            (k.clone(), value)
        })
        .collect()
}

/// The catalogue as the inputs name it: its name, the file it was read from (`None`: the
/// built-in catalogue) and its size.
pub fn catalog_json(file: Option<&str>, catalog: &Catalog) -> Value {
    json!({"name": catalog.name, "file": file, "built_in": file.is_none(),
           "cushions": catalog.cushions.len()})
}

/// What a [`Scenario`] was made from, in the words its user gave (a front end fills it from its
/// own inputs: the command line from its flags).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ScenarioGiven<'a> {
    /// The model's description file as given; `None` for a built-in model.
    pub model_file: Option<&'a str>,
    /// The catalogue's file as given; `None` for the built-in catalogue.
    pub catalog_file: Option<&'a str>,
    /// Each of the scenario's changes as given (`head.mass=6kg`), in order. A change without
    /// one (a typed [`crate::model::Change`]) is written `TARGET=VALUE` in SI.
    pub changes: &'a [String],
    /// How the body follows its mass, when the occupant is another than the model's own.
    pub body_scaling: BodyScaling,
}

/// The model, cushion, catalogue and changes a document was computed from, and the occupant the
/// result is for (when the model marks one).
pub fn scenario_inputs(scenario: &Scenario, given: &ScenarioGiven) -> Map<String, Value> {
    let set: Vec<Value> = scenario
        .changes
        .iter()
        .enumerate()
        .map(|(i, change)| {
            let text = given
                .changes
                .get(i)
                .cloned()
                .unwrap_or_else(|| format!("{}={}", change.parameter, change.value));
            json!({"given": text, "target": change.parameter.to_string(),
                   "field": change.parameter.field(), "value": change.value})
        })
        .collect();
    let mut m = Map::new();
    m.insert("model".into(), json!(scenario.model.id()));
    m.insert("model_file".into(), json!(given.model_file));
    m.insert("cushion".into(), json!(scenario.cushion.id));
    m.insert(
        "catalog".into(),
        catalog_json(given.catalog_file, &scenario.catalog),
    );
    m.insert("set".into(), Value::Array(set));
    if let Some(kg) = scenario.base.occupant_mass_kg() {
        m.insert("occupant_mass_kg".into(), json!(kg));
        m.insert("body_scaling".into(), json!(given.body_scaling.name()));
    }
    m
}

/// The question a ranking, a search or a what-if answers, as its user gave it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct QuestionGiven<'a> {
    /// The objectives' band, Hz.
    pub band_hz: (f64, f64),
    /// The surface as given (`iso8608:C`, `psd:FILE`).
    pub surface: &'a str,
    /// The travel speed, m/s.
    pub speed_m_s: f64,
    /// The weights as given (`static-sag=2`); after a client file's merge, the merged ones.
    pub weights: &'a [String],
    /// The route file as given (its legs are in the document's `setting.route`).
    pub route_file: Option<&'a str>,
    /// The trips a day, when they override the route file's.
    pub trips_per_day: Option<f64>,
}

/// Adds the objectives, band, surface, speed and (when given) weights, route and trips a day of
/// the question to `inputs`.
pub fn question_inputs(
    inputs: &mut Map<String, Value>,
    given: &QuestionGiven,
    objectives: &[ObjectiveInfo],
) {
    inputs.insert("objectives".into(), objectives_json(objectives));
    inputs.insert("band_hz".into(), json!([given.band_hz.0, given.band_hz.1]));
    inputs.insert("surface".into(), json!(given.surface));
    inputs.insert("speed_m_s".into(), json!(given.speed_m_s));
    if !given.weights.is_empty() {
        inputs.insert("weights".into(), json!(given.weights));
    }
    if let Some(route) = given.route_file {
        inputs.insert("route".into(), json!(route));
    }
    if let Some(trips) = given.trips_per_day {
        inputs.insert("trips_per_day".into(), json!(trips));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Typed {
        #[serde(flatten)]
        envelope: Envelope,
        model: &'static str,
        values: Vec<f64>,
    }

    fn sample() -> Envelope {
        let mut inputs = Map::new();
        inputs.insert("model".into(), json!("weerapong2021"));
        Envelope::new("frf", inputs, &units(&[("values", "m"), ("peak", "1")]))
    }

    #[test]
    fn a_typed_document_and_a_json_body_carry_the_same_envelope() {
        let typed = Typed {
            envelope: sample(),
            model: "weerapong2021",
            values: vec![0.5, -1.0],
        };
        let text = serde_json::to_string(&typed).unwrap();
        // The envelope's keys first, in their order, then the body's.
        let version = crate::VERSION;
        assert_eq!(
            text,
            format!(
                r#"{{"schema":"cushionopt.frf/1","cushionopt_version":"{version}","inputs":{{"model":"weerapong2021"}},"units":{{"peak":"1","values":"m"}},"model":"weerapong2021","values":[0.5,-1.0]}}"#
            )
        );
        let mut body = Map::new();
        body.insert("model".into(), json!("weerapong2021"));
        body.insert("values".into(), json!([0.5, -1.0]));
        let built = sample().around(body);
        assert_eq!(serde_json::from_str::<Value>(&text).unwrap(), built);
        assert_eq!(built["schema"], "cushionopt.frf/1");
        assert_eq!(to_line(&built).matches('\n').count(), 1);
    }

    #[test]
    fn a_typed_change_without_its_text_is_written_in_si() {
        let model = crate::model::Model::built_in("weerapong2021").unwrap();
        let catalog = Catalog::built_in();
        let scenario =
            Scenario::new(model, catalog, Some("jay-j2"), &["head.mass=6kg".into()]).unwrap();
        let given = ScenarioGiven::default();
        let inputs = scenario_inputs(&scenario, &given);
        assert_eq!(inputs["set"][0]["given"], "head.mass=6");
        assert_eq!(inputs["set"][0]["value"], 6.0);
        assert_eq!(inputs["catalog"]["built_in"], true);
        assert_eq!(inputs["model_file"], Value::Null);
        let texts = ["head.mass = 6 kg".to_string()];
        let given = ScenarioGiven {
            changes: &texts,
            ..given
        };
        assert_eq!(
            scenario_inputs(&scenario, &given)["set"][0]["given"],
            "head.mass = 6 kg"
        );
    }
}
