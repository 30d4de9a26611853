//! `cushionopt rank`: every cushion of a catalogue by one or more objectives.

use super::client_args::ClientArgs;
use super::envelope;
use super::objective_args::{column_name, ObjectiveArgs};
use super::output::{human, Cell, Column, Format, Table};
use super::robust_args::RobustArgs;
use super::{CliError, FormatArgs, ModelArgs};
use clap::Args;
use cushionopt::design::catalog::Catalog;
use cushionopt::design::constraint::{ConstraintSpec, Feasibility};
use cushionopt::present::rows::{
    self, constraints_json, ranking_units, robust_summary_json, setting_json,
};
use cushionopt::study::rank::{rank_constrained, RankStudy};
use cushionopt::study::robust::{robust_rank_observed, RobustStudy};
use serde_json::{json, Map, Value};

/// The compromise and the limits, with one example each (shared by rank and report).
pub const DECISIONS_HELP: &str = "\
With two or more objectives, cushions are ordered by Pareto rank, then by the compromise: the\n\
smallest worst shortfall. Each objective's shortfall is (value - best) / (worst - best) over the\n\
cushions ranked (those that meet the limits); a cushion's score is its largest weighted\n\
shortfall, so 0.12 means within 12 % of the best in stock on every objective. --weight\n\
static-sag=2 lets sag fall only half as far behind:\n\
\x20 cushionopt rank --objective head-weighted --objective static-sag --weight static-sag=2\n\
\n\
Limits (--constraint, repeatable) exclude cushions: those that meet every limit are ranked, the\n\
others follow with the limits they break and by how much. A limit is on an objective, with its\n\
unit when it has one (static-sag<=10mm, head-weighted<=0.35m/s2, head-peak<=4), or on a numeric\n\
column of the catalogue in the column's own unit (a budget):\n\
\x20 cushionopt rank --catalog clinic.csv --objective head-weighted --constraint 'static-sag<=10mm' --constraint 'price_eur<=300'";

#[derive(Args, Debug)]
#[command(after_help = DECISIONS_HELP)]
pub struct RankArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub objectives: ObjectiveArgs,
    /// Limit, repeatable (quote it for the shell): on any objective, a dimensional value with
    /// its unit ('static-sag<=10mm', 'head-weighted<=0.35m/s2', 'head-peak<=4'), or on a
    /// numeric column of the catalogue in the column's unit ('price_eur<=300'). Cushions that
    /// meet every limit are ranked; the others follow with the limits they break.
    #[arg(long = "constraint", value_name = "NAME<=VALUE")]
    pub constraints: Vec<String>,
    #[command(flatten)]
    pub client: ClientArgs,
    #[command(flatten)]
    pub robust: RobustArgs,
    #[command(flatten)]
    pub format: FormatArgs,
}

/// Parses `--constraint` texts against a model and the catalogue (objectives or columns).
pub fn parse_constraints(
    texts: &[String],
    model: &cushionopt::model::Model,
    catalog: &Catalog,
) -> Result<Vec<ConstraintSpec>, CliError> {
    Ok(texts
        .iter()
        .map(|t| ConstraintSpec::parse_for_catalog(t, model, catalog))
        .collect::<Result<_, _>>()?)
}

/// A cushion's broken limits in words, each in the unit its limit was given in:
/// `static-sag 20.3 mm > 10 mm`.
pub fn violations_text(constraints: &[ConstraintSpec], f: &Feasibility) -> String {
    f.violations
        .iter()
        .map(|v| {
            let c = &constraints[v.constraint];
            // A cushion that bottoms out says so first, where a narrow table column keeps it.
            if v.name == cushionopt::objective::BOTTOMING_MARGIN && v.value <= 0.0 {
                return format!("bottoms out: {} {}", v.name, c.show(v.value));
            }
            format!(
                "{} {} {} {}",
                v.name,
                c.show(v.value),
                if v.at_least { "<" } else { ">" },
                c.given.echo()
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

pub fn run(a: &RankArgs) -> Result<String, CliError> {
    let merged = a.client.merge(
        &a.model,
        &a.objectives,
        &a.constraints,
        &super::objective_args::DEFAULT_OBJECTIVES,
    )?;
    let scenario = merged.model.scenario()?;
    let question = merged.objectives.question()?;
    let warnings = super::route_warnings(&scenario, &question);
    let weights = merged.objectives.weights(&question.names)?;
    let robust_spec = a.robust.spec()?;
    let constraints = parse_constraints(&merged.constraints, &scenario.model, &scenario.catalog)?;
    let study = rank_constrained(&scenario, &question, &weights, &constraints)?;
    let robust = match robust_spec {
        Some(spec) => Some(robust_rank_observed(
            &scenario,
            &question,
            &weights,
            &constraints,
            &spec,
            &super::progress::Terminal::stderr(),
        )?),
        None => None,
    };
    let mut inputs = envelope::scenario_inputs(&merged.model, &scenario);
    envelope::question_inputs(
        &mut inputs,
        &merged.objectives,
        &study.objectives,
        question.speed_m_s,
    );
    inputs.insert("constraints".into(), json!(merged.constraints));
    if let Some(r) = &robust {
        inputs.insert("uncertainty".into(), json!(a.robust.uncertainty));
        inputs.insert("samples".into(), json!(r.spec.samples));
        inputs.insert("seed".into(), json!(r.spec.seed));
    }
    let text = render(
        &study,
        &scenario.catalog,
        merged.model.catalog.is_none(),
        &a.format,
        inputs,
        &changes_line(&merged.model.set),
        robust.as_ref(),
    );
    Ok(super::with_warnings(a.format.format, text, &warnings))
}

/// The `--set` changes as a header line for a table (empty when there are none).
pub fn changes_line(set: &[String]) -> String {
    if set.is_empty() {
        String::new()
    } else {
        format!("# with --set {}\n", set.join(", "))
    }
}

/// The ranking as a table, from which both the table and the CSV are printed. `marks` puts
/// `*` beside Pareto rank 1 (for people, with several objectives).
pub fn ranking_table(
    study: &RankStudy,
    catalog: &Catalog,
    marks: bool,
    robust: Option<&RobustStudy>,
) -> Table {
    let numeric = envelope::numeric_extra_fields(catalog);
    let extra_names = catalog.extra_field_names();
    let mut columns = vec![
        Column::count("rank").key(),
        Column::count("pareto_rank").labelled("pareto"),
        // Repeated in every part of a wrapped table (the spreads under uncertainty), so no
        // part reads by rank number alone.
        Column::text("id").key(),
        Column::text("name").cut_at(28).droppable(2),
        Column::text("category").droppable(4),
        Column::number_keyed("stiffness_n_per_m", "stiffness", "N/m").droppable(1),
        Column::number_keyed("damping_n_s_per_m", "damping", "N*s/m").droppable(1),
    ];
    columns.extend(
        study
            .objectives
            .iter()
            .map(|o| Column::number_keyed(&column_name(o), &o.name, o.unit)),
    );
    columns.extend(extra_names.iter().map(|k| {
        if numeric.contains(k) {
            Column::number_keyed(k, k, "").droppable(3)
        } else {
            Column::text(k).cut_at(24).droppable(5)
        }
    }));
    let limited = !study.constraints.is_empty();
    if limited {
        columns.push(Column::text("feasible"));
        columns.push(Column::text("violations").cut_at(40));
    }
    if robust.is_some() {
        // p_best with its standard error, p_top3, then each objective's median, p10 and p90.
        columns.push(Column::number_keyed("p_best", "p_best", "1"));
        columns.push(Column::number_keyed(
            "p_best_standard_error",
            "p_best se",
            "1",
        ));
        columns.push(Column::number_keyed("p_top3", "p_top3", "1"));
        for o in &study.objectives {
            let c = column_name(o);
            for q in ["median", "p10", "p90"] {
                columns.push(Column::number_keyed(
                    &format!("{c}_{q}"),
                    &format!("{} {q}", o.name),
                    o.unit,
                ));
            }
        }
    }
    let mut table = Table::new(columns);
    for r in &study.ranking {
        let c = &catalog.cushions[r.cushion];
        let mut row: Vec<Cell> = vec![
            r.rank.into(),
            if marks && r.pareto_rank == 1 && r.feasibility.feasible() {
                "1 *".into()
            } else {
                r.pareto_rank.into()
            },
            c.id.as_str().into(),
            c.name.as_str().into(),
            c.category.clone().map_or(Cell::Empty, Cell::Text),
            c.stiffness_n_per_m.into(),
            c.damping_n_s_per_m.into(),
        ];
        row.extend(r.objectives.iter().map(|v| Cell::Number(*v)));
        row.extend(extra_names.iter().map(|k| {
            let v = c.extra.iter().find(|(n, _)| n == k).map(|(_, v)| v.trim());
            match v {
                None | Some("") => Cell::Empty,
                Some(v) if numeric.contains(k) => {
                    v.parse::<f64>().map_or(Cell::Empty, Cell::Number)
                }
                Some(v) => Cell::Text(v.to_string()),
            }
        }));
        if limited {
            row.push(
                if r.feasibility.feasible() {
                    "yes"
                } else {
                    "no"
                }
                .into(),
            );
            row.push(violations_text(&study.constraints, &r.feasibility).into());
        }
        if let Some(robust) = robust {
            let x = &robust.cushions[r.cushion];
            row.push(Cell::Number(x.p_best));
            row.push(Cell::Number(robust.standard_error(x.p_best)));
            row.push(Cell::Number(x.p_top3));
            for sp in &x.objectives {
                row.extend([sp.median, sp.p10, sp.p90].map(Cell::Number));
            }
        }
        table.push(row);
    }
    table
}

/// The ranking in a format; `built_in` says that no catalogue was given, so the header says
/// which one was ranked. `inputs` are the JSON document's inputs, `changes` the header line of
/// the `--set` changes.
pub fn render(
    study: &RankStudy,
    catalog: &Catalog,
    built_in: bool,
    format: &FormatArgs,
    inputs: Map<String, Value>,
    changes: &str,
    robust: Option<&RobustStudy>,
) -> String {
    let ranking = &study.ranking;
    let names: Vec<&str> = study.objectives.iter().map(|o| o.name.as_str()).collect();
    let numeric = envelope::numeric_extra_fields(catalog);
    match format.format {
        Format::Json => {
            let rows: Vec<Value> = ranking
                .iter()
                .map(|r| rows::ranked_json(r, catalog, &names, &numeric, robust))
                .collect();
            let best_on: Map<String, Value> = names
                .iter()
                .zip(&study.best_on)
                .map(|(n, &i)| (n.to_string(), Value::from(catalog.cushions[i].id.clone())))
                .collect();
            let units = ranking_units(&study.objectives);
            let mut body = Map::new();
            body.insert("objectives".into(), json!(names));
            body.insert("setting".into(), setting_json(&study.setting));
            body.insert("ranking".into(), Value::Array(rows));
            body.insert("best_on".into(), Value::Object(best_on));
            body.insert("constraints".into(), constraints_json(&study.constraints));
            if let Some(robust) = robust {
                body.insert("robust".into(), robust_summary_json(robust, catalog));
            }
            envelope::to_line(&envelope::document("rank", inputs, &units, body))
        }
        fmt => {
            let table = ranking_table(
                study,
                catalog,
                fmt == Format::Table && names.len() > 1,
                robust,
            );
            if fmt == Format::Csv {
                return table.csv();
            }
            let s = &study.setting;
            let mut text = format!(
                "# {} cushions{} ranked by {} over {}–{} Hz, surface {}, speed {} m/s\n",
                ranking.len(),
                match built_in {
                    true => format!(
                        " of the built-in catalogue ({})",
                        catalog.name.as_deref().unwrap_or("the paper's cushions")
                    ),
                    false => String::new(),
                },
                names.join(", "),
                human(s.fmin_hz),
                human(s.fmax_hz),
                s.surface,
                human(s.speed_m_s)
            );
            if let Some(r) = &s.route {
                text.push_str(&format!(
                    "# the route objectives over the route {}{}: {} m, {} s at {} Hz, seed {}, {} trips a day\n",
                    r.source,
                    r.name
                        .as_ref()
                        .map_or(String::new(), |n| format!(" (\"{n}\")")),
                    human(r.length_m),
                    human(r.duration_s),
                    human(r.sample_rate_hz),
                    r.seed,
                    human(r.trips_per_day)
                ));
            }
            text.push_str(changes);
            let limited = !study.constraints.is_empty();
            if limited {
                text.push_str(&limits_line(study));
            }
            if limited && study.feasible().next().is_none() {
                // Nothing to compromise between: say only who is best on what.
                let best: Vec<String> = names
                    .iter()
                    .zip(&study.best_on)
                    .map(|(n, &i)| format!("{n}: {}", catalog.cushions[i].id))
                    .collect();
                text.push_str(&format!(
                    "# best on each objective, though none meets the limits: {}\n",
                    best.join("; ")
                ));
            } else if names.len() > 1 {
                let front = ranking
                    .iter()
                    .filter(|r| r.pareto_rank == 1 && r.feasibility.feasible())
                    .count();
                text.push_str(&format!(
                    "# * marks the {front} non-dominated {}cushions (Pareto rank 1): none of the others{} is better in every objective\n",
                    if limited { "feasible " } else { "" },
                    if limited { " that meet the limits" } else { "" }
                ));
                text.push_str(&compromise_lines(study, catalog));
            }
            if let Some(robust) = robust {
                text.push_str(&robust_lines(robust, catalog));
            }
            text + &table.render(format.wide)
        }
    }
}

/// The limits in the units given, and how many cushions meet them.
fn limits_line(study: &RankStudy) -> String {
    let feasible = study.feasible().count();
    let limits: Vec<String> = study.constraints.iter().map(|c| c.describe()).collect();
    let mut text = format!(
        "# limits: {}; {feasible} of {} cushions meet them{}\n",
        limits.join(", "),
        study.ranking.len(),
        if feasible < study.ranking.len() {
            ", the others follow with the limits they break"
        } else {
            ""
        }
    );
    if feasible == 0 {
        text.push_str(
            "# no cushion meets every limit: the ranking below is of cushions that all break one\n",
        );
    }
    text
}

/// The compromise in words: how the order inside a Pareto rank is chosen, what the first
/// cushion's score means, and which cushion is best on each objective.
fn compromise_lines(study: &RankStudy, catalog: &Catalog) -> String {
    let names: Vec<&str> = study.objectives.iter().map(|o| o.name.as_str()).collect();
    let mut text = String::from(
        "# inside a Pareto rank, cushions are ordered by the compromise: the smallest worst shortfall,\n\
         #   each objective's shortfall being (value - best) / (worst - best) over this catalogue",
    );
    if !study.constraints.is_empty() {
        text.push_str("'s cushions that meet the limits");
    }
    if study.weights.iter().any(|w| *w != 1.0) {
        let w: Vec<String> = names
            .iter()
            .zip(&study.weights)
            .map(|(n, w)| format!("{n}={}", human(*w)))
            .collect();
        text.push_str(&format!(", weighted {}", w.join(", ")));
    }
    text.push('\n');
    if let Some(first) = study.feasible().next() {
        let score = first.compromise_score.unwrap_or(0.0);
        text.push_str(&format!(
            "# first: {}, at most {:.0} % of the {} range behind the best on any objective\n",
            catalog.cushions[first.cushion].id,
            100.0 * score,
            if study.constraints.is_empty() {
                "catalogue's"
            } else {
                "feasible cushions'"
            }
        ));
    }
    let best: Vec<String> = names
        .iter()
        .zip(&study.best_on)
        .map(|(n, &i)| format!("{n}: {}", catalog.cushions[i].id))
        .collect();
    text.push_str(&format!("# best on each objective: {}\n", best.join("; ")));
    text
}

/// The robust ranking in words, for the table's header.
fn robust_lines(robust: &RobustStudy, catalog: &Catalog) -> String {
    let ids: Vec<&str> = catalog.cushions.iter().map(|c| c.id.as_str()).collect();
    let u = &robust.spec.uncertainty;
    format!(
        "# under uncertainty (log-normal, relative sd: occupant {} %, cushion {} %, chair {} %; {} samples, seed {}):\n\
         #   {}\n\
         #   p_best: share of samples in which the cushion is ranked first (± its standard error); p_top3: in the first three;\n\
         #   _median, _p10, _p90: each objective over the samples\n",
        human(100.0 * u.occupant),
        human(100.0 * u.cushion),
        human(100.0 * u.chair),
        robust.spec.samples,
        robust.spec.seed,
        robust.verdict(&ids)
    )
}
