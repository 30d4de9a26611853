//! `cushionopt whatif`: the same question on the baseline and on a changed model, side by side,
//! or objectives tabulated over one parameter (`--sweep`).

use super::envelope;
use super::objective_args::{column_name, ObjectiveArgs};
use super::optimize_cmd::SearchArgs;
use super::output::{self, exact, human, Cell, Column, Format, Table};
use super::{CliError, FormatArgs, ModelArgs};
use clap::Args;
use cushionopt::design::rank::RankedCushion;
use cushionopt::error::{InputError, Location};
use cushionopt::study::objective_infos;
use cushionopt::study::whatif::{self, SweepSpec};
use serde_json::{json, Map, Value};

#[derive(Args, Debug)]
pub struct WhatifArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub objectives: ObjectiveArgs,
    #[command(flatten)]
    pub search: SearchArgs,
    /// Tabulate the objectives over one parameter instead: TARGET=MIN..MAX:N, for example
    /// `rear-tires.stiffness=3000..12000:10` (N values, evenly spaced, ends included).
    #[arg(long, value_name = "TARGET=MIN..MAX:N", allow_hyphen_values = true)]
    pub sweep: Option<String>,
    /// Which table CSV prints for a comparison: `ranking` (each cushion on both models) or
    /// `optimum` (the optimum of the first objective on both); the table format prints both.
    #[arg(long = "table", value_enum, default_value_t = WhatifTable::Ranking)]
    pub table: WhatifTable,
    #[command(flatten)]
    pub format: FormatArgs,
}

/// The tables of `whatif`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum WhatifTable {
    /// Every cushion ranked on the baseline and on the changed model.
    Ranking,
    /// The optimum of the first objective on both.
    Optimum,
}

/// The inputs of a what-if document: the scenario (with its `--set` changes) and the question.
fn inputs(
    a: &WhatifArgs,
    scenario: &cushionopt::study::Scenario,
    objectives: &[cushionopt::study::ObjectiveInfo],
    speed_m_s: f64,
) -> Map<String, Value> {
    let mut m = envelope::scenario_inputs(&a.model, scenario);
    envelope::question_inputs(&mut m, &a.objectives, objectives, speed_m_s);
    m
}

pub fn run(a: &WhatifArgs) -> Result<String, CliError> {
    match &a.sweep {
        Some(spec) if whatif::BodyMassSweep::is_body_mass(spec) => body_mass_sweep(a, spec),
        Some(spec) => sweep(a, spec),
        None => compare(a),
    }
}

fn compare(a: &WhatifArgs) -> Result<String, CliError> {
    if a.model.set.is_empty() {
        return Err(InputError::new("a what-if needs a change")
            .at(Location::new("whatif"))
            .hint("give one or more --set TARGET=VALUE (for example --set rear-tires.stiffness=3000), or --sweep")
            .into());
    }
    let scenario = a.model.scenario()?;
    let catalog = &scenario.catalog;
    let question = a.objectives.question()?;
    super::route_warnings(&scenario, &question);
    let search = a.search.spec(&scenario.model)?;
    let study = whatif::compare(&scenario, &question, &search)?;
    let (base, what) = (&study.baseline, &study.whatif);
    let names = base.optimum.evaluator.names();
    let all_names = a.objectives.names();
    let rank_of = |r: &[RankedCushion], i: usize| {
        r.iter()
            .find(|x| x.cushion == i)
            .expect("every cushion ranked")
            .clone()
    };

    match a.format.format {
        Format::Json => {
            let ranking_json = |r: &[RankedCushion]| -> Value {
                Value::Array(
                    r.iter()
                        .map(|x| {
                            let o: Map<String, Value> = all_names
                                .iter()
                                .zip(&x.objectives)
                                .map(|(n, v)| (n.clone(), Value::from(*v)))
                                .collect();
                            json!({"rank": x.rank, "id": catalog.cushions[x.cushion].id,
                                   "pareto_rank": x.pareto_rank, "objectives": o})
                        })
                        .collect(),
                )
            };
            let optimum_json = |s: &whatif::Side| {
                let d = &s.optimum.outcome.optimum;
                json!({"stiffness_n_per_m": d.stiffness_n_per_m, "damping_n_s_per_m": d.damping_n_s_per_m,
                       "objectives": {names[0]: d.values[0]}})
            };
            let body = json!({
                "changes": a.model.set,
                "objectives": all_names,
                "setting": cushionopt::present::rows::setting_json(&cushionopt::study::SettingSummary::of(&base.optimum.evaluator)),
                "baseline": {"ranking": ranking_json(&base.ranking.ranking), "optimum": optimum_json(base)},
                "whatif": {"ranking": ranking_json(&what.ranking.ranking), "optimum": optimum_json(what)},
            });
            let Value::Object(body) = body else {
                unreachable!("an object literal")
            };
            let mut units = envelope::cushion_units();
            units.extend(envelope::objective_units(&what.ranking.objectives));
            units.extend(envelope::units(&[
                ("setting.fmin_hz", "Hz"),
                ("setting.fmax_hz", "Hz"),
                ("setting.speed_m_s", "m/s"),
            ]));
            Ok(envelope::to_line(&envelope::document(
                "whatif",
                inputs(a, &scenario, &what.ranking.objectives, question.speed_m_s),
                &units,
                body,
            )))
        }
        fmt => {
            let infos = objective_infos(&base.optimum.evaluator);
            let mut columns = vec![
                Column::text("id"),
                Column::count("rank_baseline").labelled("rank before"),
                Column::count("rank_whatif").labelled("rank after"),
                Column::text("rank_change").labelled("change"),
            ];
            for o in &what.ranking.objectives {
                let key = column_name(o);
                columns.push(Column::number_keyed(
                    &format!("{key}_baseline"),
                    &format!("{} before", o.name),
                    o.unit,
                ));
                columns.push(Column::number_keyed(
                    &format!("{key}_whatif"),
                    &format!("{} after", o.name),
                    o.unit,
                ));
            }
            let mut ranking = Table::new(columns);
            for w in &what.ranking.ranking {
                let b = rank_of(&base.ranking.ranking, w.cushion);
                let mut r: Vec<Cell> = vec![
                    catalog.cushions[w.cushion].id.as_str().into(),
                    b.rank.into(),
                    w.rank.into(),
                    format!("{:+}", b.rank as i64 - w.rank as i64).into(),
                ];
                for (x, y) in b.objectives.iter().zip(&w.objectives) {
                    r.push((*x).into());
                    r.push((*y).into());
                }
                ranking.push(r);
            }
            let (bo, wo) = (&base.optimum.outcome.optimum, &what.optimum.outcome.optimum);
            let mut optimum = Table::new(vec![
                Column::text("model"),
                Column::number_keyed("stiffness_n_per_m", "stiffness", "N/m"),
                Column::number_keyed("damping_n_s_per_m", "damping", "N*s/m"),
                Column::number_keyed(&column_name(&infos[0]), &infos[0].name, infos[0].unit),
            ]);
            for (label, d) in [("baseline", bo), ("what-if", wo)] {
                optimum.push(vec![
                    label.into(),
                    d.stiffness_n_per_m.into(),
                    d.damping_n_s_per_m.into(),
                    d.values[0].into(),
                ]);
            }
            if fmt == Format::Csv {
                return Ok(match a.table {
                    WhatifTable::Ranking => ranking.csv(),
                    WhatifTable::Optimum => optimum.csv(),
                });
            }
            Ok(format!(
                "# what-if: {}\n# ranking (change > 0: the cushion moves up; CSV: --table ranking)\n{}\n# optimum of {} within the bounds (CSV: --table optimum)\n{}",
                a.model.set.join(", "),
                ranking.render(a.format.wide),
                names[0],
                optimum.render(a.format.wide)
            ))
        }
    }
}

fn sweep(a: &WhatifArgs, spec: &str) -> Result<String, CliError> {
    let scenario = a.model.scenario()?;
    let sweep = SweepSpec::parse(spec, &scenario.model)?;
    let study = whatif::sweep(&scenario, &a.objectives.question()?, &sweep)?;
    let target = spec
        .split_once('=')
        .map_or(spec, |(t, _)| t)
        .trim()
        .to_string();
    let cushion = &scenario.cushion;
    let names: Vec<&str> = study.objectives.iter().map(|o| o.name.as_str()).collect();
    let rows: Vec<(f64, &[f64], String)> = study
        .rows
        .iter()
        .map(|r| {
            (
                r.value,
                r.objectives.as_slice(),
                scenario.catalog.cushions[r.best].id.clone(),
            )
        })
        .collect();
    let question = a.objectives.question()?;
    super::route_warnings(&scenario, &question);
    match a.format.format {
        Format::Json => {
            let body = json!({
                "target": target, "cushion": cushion.id, "objectives": names,
                "sweep_spec": spec, "value_unit": sweep.parameter.field(),
                "sweep": rows.iter().map(|(x, v, best)| {
                    let o: Map<String, Value> = names.iter().zip(v.iter()).map(|(n, y)| (n.to_string(), Value::from(*y))).collect();
                    json!({"value": x, "objectives": o, "best_catalog_cushion": best})
                }).collect::<Vec<_>>()
            });
            let Value::Object(body) = body else {
                unreachable!("an object literal")
            };
            let mut units = envelope::objective_units(&study.objectives);
            units.push(("value".into(), sweep_unit(sweep.parameter.field()).into()));
            let mut inputs = inputs(a, &scenario, &study.objectives, question.speed_m_s);
            inputs.insert("sweep".into(), json!(spec));
            Ok(envelope::to_line(&envelope::document(
                "sweep", inputs, &units, body,
            )))
        }
        fmt => {
            let unit = sweep_unit(sweep.parameter.field());
            // The CSV key carries the unit, as every other column's does
            // (`rear-tires.stiffness_n_per_m`).
            let field = sweep.parameter.field();
            let key = format!(
                "{target}_{}",
                field.split_once('_').map_or(field, |(_, u)| u)
            );
            let mut cols = vec![Column::number_keyed(&key, &target, unit)];
            cols.extend(
                study
                    .objectives
                    .iter()
                    .map(|o| Column::number_keyed(&column_name(o), &o.name, o.unit)),
            );
            cols.push(Column::text("best_catalog_cushion").labelled("best cushion"));
            let mut table = Table::new(cols);
            for (x, v, best) in &rows {
                let mut r: Vec<Cell> = vec![(*x).into()];
                r.extend(v.iter().map(|y| Cell::Number(*y)));
                r.push(best.as_str().into());
                table.push(r);
            }
            if fmt == Format::Csv {
                Ok(table.csv())
            } else {
                Ok(format!(
                    "# {} over {target} with cushion {}; best cushion by {}\n{}{}",
                    names.join(", "),
                    cushion.id,
                    names.first().copied().unwrap_or(""),
                    super::rank_cmd::changes_line(&a.model.set),
                    table.render(a.format.wide)
                ))
            }
        }
    }
}

/// The body-mass sweep's study, for `whatif` and `plot sweep`.
pub fn body_mass_study(
    model: &ModelArgs,
    objectives: &ObjectiveArgs,
    spec: &str,
) -> Result<(whatif::BodyMassStudy, cushionopt::study::Scenario), CliError> {
    let scenario = model.scenario()?;
    let scaling = match &model.body_scaling {
        Some(t) => cushionopt::model::BodyScaling::parse(t)?,
        None => cushionopt::model::BodyScaling::default(),
    };
    let sweep = whatif::BodyMassSweep::parse(spec, scaling)?;
    let question = objectives.question()?;
    super::route_warnings(&scenario, &question);
    let weights = objectives.weights(&question.names)?;
    let study = whatif::sweep_body_mass(&scenario, &question, &weights, &sweep)?;
    Ok((study, scenario))
}

/// `--sweep body-mass=MIN..MAX:N`: every cushion's objectives and the compromise pick at each
/// body mass.
fn body_mass_sweep(a: &WhatifArgs, spec: &str) -> Result<String, CliError> {
    let (study, scenario) = body_mass_study(&a.model, &a.objectives, spec)?;
    let catalog = &scenario.catalog;
    let names: Vec<&str> = study.objectives.iter().map(|o| o.name.as_str()).collect();
    match a.format.format {
        Format::Json => {
            let body = json!({
                "target": whatif::BodyMassSweep::TARGET,
                "body_scaling": a.model.body_scaling.clone().unwrap_or_else(|| "proportional".into()),
                "objectives": names,
                "sweep": study.rows.iter().map(|r| json!({
                    "body_mass_kg": r.body_mass_kg,
                    "compromise_pick": catalog.cushions[r.ranking[0].cushion].id,
                    "ranking": r.ranking.iter().map(|x| {
                        let o: Map<String, Value> = names.iter().zip(&x.objectives).map(|(n, y)| (n.to_string(), Value::from(*y))).collect();
                        json!({"rank": x.rank, "id": catalog.cushions[x.cushion].id, "pareto_rank": x.pareto_rank, "objectives": o})
                    }).collect::<Vec<_>>(),
                })).collect::<Vec<_>>()
            });
            let Value::Object(body) = body else {
                unreachable!("an object literal")
            };
            let mut units = envelope::objective_units(&study.objectives);
            units.push(("body_mass_kg".into(), "kg".into()));
            let speed = a.objectives.question()?.speed_m_s;
            let mut inputs = inputs(a, &scenario, &study.objectives, speed);
            inputs.insert("sweep".into(), json!(spec));
            Ok(envelope::to_line(&envelope::document(
                "body-mass-sweep",
                inputs,
                &units,
                body,
            )))
        }
        fmt => {
            let number = if fmt == Format::Csv { exact } else { human };
            let people = fmt != Format::Csv;
            let mut header: Vec<String> = if people {
                vec!["body mass (kg)".into(), "rank".into(), "cushion".into()]
            } else {
                vec!["body_mass_kg".to_string(), "rank".into(), "id".into()]
            };
            if people {
                header.extend(study.objectives.iter().map(|o| {
                    let (_, unit) = cushionopt::study::decision::human_unit(o.unit);
                    format!("{} ({unit})", o.name)
                }));
            } else {
                header.extend(study.objectives.iter().map(column_name));
            }
            let factors: Vec<f64> = study
                .objectives
                .iter()
                .map(|o| {
                    if people {
                        cushionopt::study::decision::human_unit(o.unit).0
                    } else {
                        1.0
                    }
                })
                .collect();
            let factors = &factors;
            let cells: Vec<Vec<String>> = study
                .rows
                .iter()
                .flat_map(|r| {
                    r.ranking.iter().map(move |x| {
                        let c = &catalog.cushions[x.cushion];
                        let mut row = vec![
                            number(r.body_mass_kg),
                            x.rank.to_string(),
                            if people { c.name.clone() } else { c.id.clone() },
                        ];
                        row.extend(
                            x.objectives
                                .iter()
                                .zip(factors.iter())
                                .map(|(y, f)| number(*y * f)),
                        );
                        row
                    })
                })
                .collect();
            if fmt == Format::Csv {
                Ok(output::csv(&header, &cells))
            } else {
                let picks: Vec<String> = study
                    .rows
                    .iter()
                    .map(|r| {
                        format!(
                            "{} kg: {}",
                            human(r.body_mass_kg),
                            catalog.cushions[r.ranking[0].cushion].name
                        )
                    })
                    .collect();
                Ok(format!(
                    "# {} of every cushion over the body mass; rank 1 is the pick in stock\n# pick in stock: {}\n{}",
                    names.join(", "),
                    picks.join("; "),
                    output::table(&header, &cells)
                ))
            }
        }
    }
}

/// The SI unit of a swept parameter, from its field name.
fn sweep_unit(field: &str) -> &'static str {
    match field {
        "mass_kg" => "kg",
        "stiffness_n_per_m" => "N/m",
        "damping_n_s_per_m" => "N*s/m",
        _ => "m",
    }
}
