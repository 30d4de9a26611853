//! The report's content as a JSON document, `cushionopt.report/1`: the numbers and words of the
//! HTML report ([`super::report`]) for a script or a clinic's records, from the same
//! [`ReportData`]. Its rows are the other documents' ([`super::rows`]): a ranked cushion is
//! written as `rank` writes it, a designed one as `optimize` does. The model and the catalogue
//! are named (the model's id, the catalogue's name and source), not written out.

use super::envelope::{document, numeric_extra_fields, units};
use super::rows::{
    constraints_json, design_json, front_json, ranked_json, ranking_units, robust_summary_json,
    setting_json,
};
use crate::study::decision::Decision;
use crate::study::report::ReportData;
use crate::study::{objective_infos, SettingSummary};
use serde_json::{json, Map, Value};

/// The report's document: `inputs` (the envelope's, as each front end fills them) around the
/// decision, the ranking, the limits, the optimum, the front, the paper comparison, the ranking
/// under uncertainty, the compression on a route and the client's file, each when the report
/// has it.
pub fn report_document(data: &ReportData, inputs: Map<String, Value>) -> Value {
    let catalog = &data.catalog;
    let names = data.evaluator.names();
    let numeric = numeric_extra_fields(catalog);
    let cushion = |i: usize| {
        let c = &catalog.cushions[i];
        json!({"id": c.id, "name": c.name})
    };
    let mut body = Map::new();
    body.insert("model".into(), json!({"id": data.model.id()}));
    body.insert(
        "catalog".into(),
        json!({"name": catalog.name, "source": data.catalog_source,
               "cushions": catalog.cushions.len()}),
    );
    body.insert("command".into(), json!(data.command));
    body.insert("changes".into(), json!(data.changes));
    body.insert("objectives".into(), json!(names));
    body.insert(
        "setting".into(),
        setting_json(&SettingSummary::of(&data.evaluator)),
    );
    body.insert("decision".into(), decision_json(&data.decision, &cushion));
    body.insert(
        "ranking".into(),
        Value::Array(
            data.ranking
                .iter()
                .map(|r| ranked_json(r, catalog, &names, &numeric, data.robust.as_ref()))
                .collect(),
        ),
    );
    body.insert("full_ranking_command".into(), json!(data.full_ranking));
    body.insert("constraints".into(), constraints_json(&data.constraints));
    body.insert("optimum".into(), optimum_json(data, &names));
    if let Some(front) = &data.front {
        let front_names = front.evaluator.names();
        let mut f = Map::new();
        f.insert("objectives".into(), json!(front_names[..front.minimised]));
        f.insert(
            "points".into(),
            Value::Array(
                front
                    .outcome
                    .front
                    .iter()
                    .map(|d| design_json(front, &front_names, d))
                    .collect(),
            ),
        );
        f.insert("evaluations".into(), json!(front.outcome.evaluations));
        front_json(&mut f, front, &front_names);
        body.insert("front".into(), Value::Object(f));
    }
    if let Some(rows) = &data.validation {
        let rows: Vec<Value> = rows
            .iter()
            .map(|r| {
                json!({"claim": r.claim, "paper": r.paper, "computed": r.computed,
                       "verdict": r.verdict})
            })
            .collect();
        body.insert("paper_comparison".into(), Value::Array(rows));
    }
    if let Some(robust) = &data.robust {
        body.insert("robust".into(), robust_summary_json(robust, catalog));
    }
    if let Some(rows) = &data.bottoming {
        let rows: Vec<Value> = rows
            .iter()
            .map(|b| {
                let mut row = cushion(b.cushion);
                row["static_sag_m"] = json!(b.static_sag_m);
                row["peak_compression_m"] = json!(b.peak_compression_m);
                row["thickness_m"] = json!(b.thickness_m);
                row["margin_m"] = json!(b.margin_m());
                row["bottoms_out"] = json!(b.bottoms_out());
                row
            })
            .collect();
        body.insert("route_compression".into(), Value::Array(rows));
    }
    if data.client_current.is_some() || data.client_file.is_some() {
        let file = data
            .client_file
            .as_ref()
            .map(|f| json!({"name": f.name, "text": f.text, "date": f.date}));
        body.insert(
            "client".into(),
            json!({"current_cushion": data.client_current.map(cushion), "file": file}),
        );
    }
    let mut units_list = ranking_units(&objective_infos(&data.evaluator));
    units_list.extend(units(&[
        ("static_sag_m", "m"),
        ("peak_compression_m", "m"),
        ("thickness_m", "m"),
        ("margin_m", "m"),
        ("score", "1"),
        ("shortfall_sum", "1"),
        ("distance", "1"),
    ]));
    document("report", inputs, &units_list, body)
}

/// The decision: the pick (id and name), its words and reasons, the warnings, the key figures
/// (in the units people read, as text) and the cushions left out and why.
fn decision_json(d: &Decision, cushion: &dyn Fn(usize) -> Value) -> Value {
    let key_figures: Vec<Value> = d
        .key_figures
        .iter()
        .map(|k| {
            json!({"name": k.name, "words": k.words, "unit": k.unit, "pick": k.pick,
                   "pick_band": k.pick_band,
                   "current": k.current.as_ref().map(|(v, w)| json!({"value": v, "words": w})),
                   "best_name": k.best_name, "best": k.best, "against_best": k.against_best,
                   "reference": k.reference, "for_reference": k.for_reference})
        })
        .collect();
    let excluded: Vec<Value> = d
        .excluded
        .iter()
        .map(|e| {
            let mut row = cushion(e.cushion);
            row["why"] = json!(e.why);
            row["borderline"] = json!(e.borderline);
            row
        })
        .collect();
    json!({"title": d.title, "scope": d.scope, "client": d.client, "warnings": d.warnings,
           "pick": d.pick.map(cushion), "lead": d.lead, "setting": d.setting,
           "key_figures": key_figures, "excluded": excluded})
}

/// The optimum of the first objective: its design and the search bounds it sits on, with every
/// objective of the ranking at it (as the report shows them), and the work it took.
fn optimum_json(data: &ReportData, names: &[&str]) -> Value {
    let study = &data.optimum;
    let d = &study.outcome.optimum;
    let own = study.evaluator.names();
    let mut v = design_json(study, &own, d);
    v["objectives"] = Value::Object(
        names
            .iter()
            .zip(&data.optimum_all)
            .map(|(n, x)| (n.to_string(), json!(x)))
            .collect(),
    );
    v["minimises"] = json!(own[0]);
    v["evaluations"] = json!(study.outcome.evaluations);
    v
}
