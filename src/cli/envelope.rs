//! The command line's side of the JSON envelope: what its flags were, in the library's typed
//! form ([`ScenarioGiven`], [`QuestionGiven`]). The envelope itself (`schema`,
//! `cushionopt_version`, `inputs`, `units`) is built once, in [`cushionopt::present::envelope`],
//! whose builders are re-exported here so that a command names one module for its document.

use super::objective_args::ObjectiveArgs;
use super::ModelArgs;
use cushionopt::design::catalog::Catalog;
// The library's builders, as the commands call them (`envelope::document`).
pub use cushionopt::present::envelope::{
    cushion_units, document, extra_json, numeric_extra_fields, objective_units, to_line,
    typed_document, units, Envelope,
};
use cushionopt::present::envelope::{QuestionGiven, ScenarioGiven};
use cushionopt::study::{ObjectiveInfo, Scenario};
use serde_json::{Map, Value};

/// The catalogue as `--catalog` names it (no flag: the built-in catalogue).
pub fn catalog_json(args_catalog: &Option<String>, catalog: &Catalog) -> Value {
    cushionopt::present::envelope::catalog_json(args_catalog.as_deref(), catalog)
}

/// The model, cushion, catalogue and `--set` changes a document was computed from.
pub fn scenario_inputs(args: &ModelArgs, scenario: &Scenario) -> Map<String, Value> {
    let built_in = cushionopt::model::Model::built_in(&args.model).is_some();
    let given = ScenarioGiven {
        model_file: (!built_in).then_some(args.model.as_str()),
        catalog_file: args.catalog.as_deref(),
        changes: &args.set,
        // The occupant's scaling as asked (--body-scaling, or a client file's), else the default.
        body_scaling: args
            .body()
            .ok()
            .and_then(|(_, scaling)| scaling)
            .unwrap_or_default(),
    };
    cushionopt::present::envelope::scenario_inputs(scenario, &given)
}

/// The objectives, band, surface and speed of the question asked (`--objective`, `--fmin`,
/// `--fmax`, `--surface`, `--speed`, `--weight`, `--route`, `--trips-per-day`).
pub fn question_inputs(
    m: &mut Map<String, Value>,
    args: &ObjectiveArgs,
    objectives: &[ObjectiveInfo],
    speed_m_s: f64,
) {
    // The weights as given; after a client merge, the merged ones (the file's first).
    let weights: Vec<String> = match &args.merged_weights {
        Some(pairs) => pairs.iter().map(|(n, w)| format!("{n}={w}")).collect(),
        None => args.weights.clone(),
    };
    let given = QuestionGiven {
        band_hz: (args.fmin, args.fmax),
        surface: &args.surface,
        speed_m_s,
        weights: &weights,
        route_file: args.route.as_deref(),
        trips_per_day: args.trips_per_day,
    };
    cushionopt::present::envelope::question_inputs(m, &given, objectives);
}
