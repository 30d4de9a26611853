//! `cushionopt optimize`: the best (k2, c2) within bounds, or the Pareto front, with the
//! catalogue's cushions placed against it.

use super::envelope;
use super::objective_args::{column_name, ObjectiveArgs};
use super::output::{human, Cell, Column, Format, Table};
use super::{CliError, FormatArgs, ModelArgs};
use clap::Args;
use cushionopt::design::catalog::Catalog;
use cushionopt::design::optimize::{Bound, Bounds, Design, FrontOptions, Termination};
use cushionopt::error::{InputError, Location};
use cushionopt::model::Model;
use cushionopt::present::rows::{design_json, front_json, setting_json};
use cushionopt::study::optimize::{
    nearest_feasible, optimize_observed, place_catalog, ConstraintSpec, FrontSpec, OptimizeStudy,
    Placement, SearchSpec,
};
use cushionopt::study::{objective_infos, Scenario, SettingSummary};
use cushionopt::units::{parse_quantity_with_unit, QuantityKind};
use serde_json::{json, Map, Value};

#[derive(Args, Debug, Clone)]
#[command(after_help = "\
Limits (--constraint, repeatable) bound the search, from above or below; a dimensional limit\n\
carries its unit:\n\
\x20 cushionopt optimize --objective head-weighted --constraint 'static-sag<=10mm'\n\
\x20 cushionopt optimize --objective head-peak --constraint 'static-sag>=12mm'\n\
The catalogue is placed against the optimum: the nearest cushion and the gaps are among the\n\
cushions that meet every limit; the others show the limits they break. An optimum or front point\n\
within 0.1 % of a search bound is flagged (on_bounds), with the flag to widen.\n\
With two objectives the front's compromise is the point of smallest worst shortfall (--weight).")]
pub struct OptimizeArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub objectives: ObjectiveArgs,
    #[command(flatten)]
    pub search: SearchArgs,
    /// Which table CSV prints: `design` (the optimum or the front) or `catalog` (each catalogue
    /// cushion against it); the table format prints both, JSON carries both.
    #[arg(long = "table", value_enum, default_value_t = OptimizeTable::Design)]
    pub table: OptimizeTable,
    #[command(flatten)]
    pub client: super::client_args::ClientArgs,
    #[command(flatten)]
    pub format: FormatArgs,
}

/// The tables of `optimize`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OptimizeTable {
    /// The optimum, or the points of the Pareto front.
    Design,
    /// The catalogue's cushions placed against the optimum or front.
    Catalog,
}

#[derive(Args, Debug, Clone)]
pub struct SearchArgs {
    /// Cushion stiffness bounds MIN..MAX, each with its unit (N/m, kN/m or N/mm; a bare number
    /// is refused); the default spans the paper's commercial cushions (40-183 kN/m) with room
    /// either side.
    #[arg(
        long,
        default_value = "20kN/m..250kN/m",
        allow_hyphen_values = true,
        value_name = "MIN..MAX"
    )]
    pub stiffness: String,
    /// Cushion damping bounds MIN..MAX, each with its unit (Ns/m, N*s/m, N.s/m or N·s/m; a
    /// bare number is refused); the default spans the paper's 397-1689 N*s/m.
    #[arg(
        long,
        default_value = "100Ns/m..3000Ns/m",
        allow_hyphen_values = true,
        value_name = "MIN..MAX"
    )]
    pub damping: String,
    /// Limit on any objective, repeatable (quote it for the shell), at most (`<=`) or at least
    /// (`>=`); a dimensional limit carries its unit: 'static-sag<=10mm', 'static-sag>=5mm',
    /// 'cushion-travel<=2mm', 'head-weighted<=0.35m/s2', 'head-peak<=4'. In rank and report
    /// also on a numeric catalogue column ('price_eur<=300').
    #[arg(
        long = "constraint",
        value_name = "NAME<=VALUE",
        allow_hyphen_values = true
    )]
    pub constraints: Vec<String>,
    /// Points per side of the global grid that seeds the local searches.
    #[arg(long, default_value_t = 33, allow_hyphen_values = true, value_parser = super::count)]
    pub grid: usize,
    /// A front is refined where neighbours are farthest apart until every gap (objectives
    /// scaled by the front's range) is below this.
    #[arg(long = "front-tolerance", default_value_t = FrontOptions::default().tolerance, value_name = "GAP")]
    pub front_tolerance: f64,
    /// At most this many points on a front (its ends included).
    #[arg(long = "front-points", default_value_t = FrontOptions::default().max_points, value_name = "N", allow_hyphen_values = true, value_parser = super::count)]
    pub front_points: usize,
    /// The designed cushion's uncompressed thickness with its unit (75mm): needed by the
    /// constraint 'bottoming-margin>=10mm', the thickness minus the peak compression over the
    /// route. A catalogue's cushions bring their own (thickness_mm).
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    pub thickness: Option<String>,
}

/// `MIN..MAX`, each end with its unit of `kind` (a bare number is refused).
fn parse_range(text: &str, flag: &str, kind: QuantityKind) -> Result<(f64, f64), CliError> {
    let example = match kind {
        QuantityKind::Stiffness => "20kN/m..250kN/m",
        _ => "100Ns/m..3000Ns/m",
    };
    let (lo, hi) = text.split_once("..").ok_or_else(|| {
        InputError::new(format!("`{text}` is not a range"))
            .at(Location::new(flag))
            .hint(format!(
                "write MIN..MAX with units, for example {flag} {example}"
            ))
    })?;
    let at = |e: InputError| {
        let hint = e.hint.clone().unwrap_or_default();
        InputError {
            hint: Some(format!("{hint}; for example {flag} {example}")),
            ..e
        }
        .at(Location::new(flag))
    };
    let end = |t: &str| {
        parse_quantity_with_unit(t.trim(), kind)
            .map(|g| g.si)
            .map_err(at)
    };
    Ok((end(lo)?, end(hi)?))
}

impl SearchArgs {
    /// The front's refinement and the compromise weights of the objectives `names`.
    pub fn front_spec(
        &self,
        objectives: &ObjectiveArgs,
        names: &[String],
    ) -> Result<FrontSpec, CliError> {
        Ok(FrontSpec {
            options: self.front_options(),
            weights: objectives.weights(names)?,
        })
    }

    /// The front's refinement: tolerance and point budget.
    pub fn front_options(&self) -> FrontOptions {
        FrontOptions {
            tolerance: self.front_tolerance,
            max_points: self.front_points,
            ..FrontOptions::default()
        }
    }

    /// The designed cushion's thickness, m, when given (with its unit).
    pub fn thickness_m(&self) -> Result<Option<f64>, CliError> {
        self.thickness
            .as_deref()
            .map(|t| {
                parse_quantity_with_unit(t.trim(), QuantityKind::Length)
                    .map(|g| g.si)
                    .map_err(|e| e.at(Location::new("--thickness")).into())
            })
            .transpose()
    }

    /// The stiffness and damping bounds.
    pub fn bounds(&self) -> Result<Bounds, CliError> {
        let k = parse_range(&self.stiffness, "--stiffness", QuantityKind::Stiffness)?;
        let c = parse_range(&self.damping, "--damping", QuantityKind::Damping)?;
        Ok(Bounds::new(k, c)?)
    }

    /// The search these options describe, with constraints parsed against `model`.
    pub fn spec(&self, model: &Model) -> Result<SearchSpec, CliError> {
        Ok(SearchSpec {
            bounds: self.bounds()?,
            constraints: self
                .constraints
                .iter()
                .map(|t| ConstraintSpec::parse(t, model))
                .collect::<Result<_, _>>()?,
            grid: self.grid,
            thickness_m: self.thickness_m()?,
        })
    }
}

/// Runs the optimisation for a scenario (its model with its reference cushion). With `placed`,
/// the scenario's catalogue, to be placed against the result, is checked first
/// ([`cushionopt::study::optimize::check_catalog`]), before the search's work.
pub fn optimise(
    scenario: &Scenario,
    objectives: &ObjectiveArgs,
    search: &SearchArgs,
    placed: bool,
) -> Result<OptimizeStudy, CliError> {
    let spec = search.spec(&scenario.model)?;
    if placed {
        cushionopt::study::optimize::check_catalog(scenario, &spec)?;
    }
    let question = objectives.question()?;
    // Said on stderr here; `run` puts them in its output too.
    super::route_warnings(scenario, &question);
    let front = search.front_spec(objectives, &question.names)?;
    let progress = super::progress::Terminal::stderr();
    Ok(optimize_observed(
        scenario, &question, &spec, &front, &progress,
    )?)
}

pub fn run(a: &OptimizeArgs) -> Result<String, CliError> {
    let merged = a.client.merge(
        &a.model,
        &a.objectives,
        &a.search.constraints,
        &super::objective_args::DEFAULT_OBJECTIVES,
    )?;
    let search = SearchArgs {
        constraints: merged.constraints.clone(),
        ..a.search.clone()
    };
    let scenario = merged.model.scenario()?;
    let result = optimise(&scenario, &merged.objectives, &search, true)?;
    let infos = objective_infos(&result.evaluator);
    let mut inputs = envelope::scenario_inputs(&merged.model, &scenario);
    envelope::question_inputs(
        &mut inputs,
        &merged.objectives,
        &infos[..result.minimised],
        result.evaluator.setting.speed_m_s,
    );
    inputs.insert("stiffness_bounds".into(), json!(search.stiffness));
    inputs.insert("damping_bounds".into(), json!(search.damping));
    inputs.insert("constraints".into(), json!(search.constraints));
    let warnings: Vec<String> = cushionopt::study::plausibility::route_warnings(
        &scenario,
        result.evaluator.route.as_ref().map(|r| &r.route),
    )
    .iter()
    .map(|w| format!("{}; fix: {}", w.message, w.hint))
    .collect();
    let text = render(
        &result,
        &scenario,
        a,
        inputs,
        &super::rank_cmd::changes_line(&merged.model.set),
    )?;
    Ok(super::with_warnings(a.format.format, text, &warnings))
}

/// The mark of front point `i`: compromise, knee, both or none.
fn mark(result: &OptimizeStudy, i: usize) -> &'static str {
    let c = result.compromise.as_ref().is_some_and(|c| c.index == i);
    let k = result.knee.as_ref().is_some_and(|k| k.index == i);
    match (c, k) {
        (true, true) => "compromise+knee",
        (true, false) => "compromise",
        (false, true) => "knee",
        (false, false) => "",
    }
}

/// A bound in people's units: `20 kN/m`, `3000 N*s/m`.
fn bound_value(b: Bound, bounds: &Bounds) -> String {
    let v = b.value(bounds);
    if b.is_stiffness() {
        format!("{} kN/m", human(v / 1000.0))
    } else {
        format!("{} N*s/m", human(v))
    }
}

/// The bounds a design sits on, for a table cell: `stiffness_min+damping_max`, or empty.
fn bounds_cell(result: &OptimizeStudy, d: &Design) -> String {
    result
        .on_bounds(d)
        .iter()
        .map(|b| b.name())
        .collect::<Vec<_>>()
        .join("+")
}

/// One line per bound reached by the optimum or the front: which, and the flag to widen.
pub fn bound_hints(result: &OptimizeStudy) -> String {
    let b = &result.bounds;
    let what = if result.minimised < 2 {
        "the optimum sits"
    } else {
        "front points sit"
    };
    let mut text = String::new();
    if result.minimised >= 2 {
        let n = result.front_points_on_bounds();
        if n > 0 {
            text.push_str(&format!(
                "# {n} of the {} front points sit on a search bound (column on_bounds)\n",
                result.outcome.front.len()
            ));
        }
    }
    let lines: String = result
        .bounds_reached()
        .into_iter()
        .map(|bound| {
            let (side, quantity, flag) = match bound {
                Bound::StiffnessMin => ("lower", "stiffness", "--stiffness"),
                Bound::StiffnessMax => ("upper", "stiffness", "--stiffness"),
                Bound::DampingMin => ("lower", "damping", "--damping"),
                Bound::DampingMax => ("upper", "damping", "--damping"),
            };
            let value = bound_value(bound, b);
            format!(
                "# {what} on the {side} {quantity} bound ({value}): widen {flag} to look past {value}\n"
            )
        })
        .collect();
    text + &lines
}

/// A placement's broken limits in the units the limits were given in.
fn placement_violations(result: &OptimizeStudy, p: &Placement) -> String {
    super::rank_cmd::violations_text(&result.constraints, &p.feasibility)
}

/// The optimum or front as a table (the main table of `optimize`).
fn design_table(result: &OptimizeStudy) -> Table {
    let m = result.minimised;
    let mut columns = vec![
        Column::text("point"),
        Column::number_keyed("stiffness_n_per_m", "stiffness", "N/m"),
        Column::number_keyed("damping_n_s_per_m", "damping", "N*s/m"),
    ];
    columns.extend(
        objective_infos(&result.evaluator)
            .iter()
            .map(|o| Column::number_keyed(&column_name(o), &o.name, o.unit)),
    );
    columns.push(Column::text("on_bounds").labelled("on bounds"));
    if m > 1 {
        columns.push(Column::text("mark"));
    }
    let designs: Vec<&Design> = if m == 1 {
        vec![&result.outcome.optimum]
    } else {
        result.outcome.front.iter().collect()
    };
    let mut table = Table::new(columns);
    for (i, d) in designs.iter().enumerate() {
        let mut r: Vec<Cell> = vec![
            if m == 1 {
                "optimum".into()
            } else {
                format!("front-{}", i + 1).into()
            },
            d.stiffness_n_per_m.into(),
            d.damping_n_s_per_m.into(),
        ];
        r.extend(d.values.iter().map(|v| Cell::Number(*v)));
        r.push(bounds_cell(result, d).into());
        if m > 1 {
            r.push(mark(result, i).into());
        }
        table.push(r);
    }
    table
}

/// The catalogue's cushions against the optimum or front, nearest first. The gap to a single
/// optimum is a percentage here (a fraction in JSON, as its `units` map says).
fn catalog_table(result: &OptimizeStudy, catalog: &Catalog, placements: &[Placement]) -> Table {
    let m = result.minimised;
    let mut columns = vec![
        Column::text("id"),
        Column::number_keyed("stiffness_n_per_m", "stiffness", "N/m").droppable(1),
        Column::number_keyed("damping_n_s_per_m", "damping", "N*s/m").droppable(1),
    ];
    columns.extend(
        objective_infos(&result.evaluator)
            .iter()
            .map(|o| Column::number_keyed(&column_name(o), &o.name, o.unit)),
    );
    columns.push(if m == 1 {
        Column::number_keyed("gap_to_optimum_percent", "gap", "%")
    } else {
        Column::number_keyed("distance_to_front", "to front", "")
    });
    columns.push(Column::number_keyed("design_distance", "design dist.", "").droppable(2));
    columns.push(Column::text("feasible"));
    let limited = !result.constraints.is_empty();
    if limited {
        columns.push(Column::text("violations").cut_at(40));
    }
    // Feasible cushions first, nearest first; then the others, closest to feasible first.
    let mut sorted: Vec<&Placement> = placements.iter().collect();
    sorted.sort_by(|a, b| {
        b.feasibility
            .feasible()
            .cmp(&a.feasibility.feasible())
            .then(
                a.feasibility
                    .worst_relative_excess()
                    .total_cmp(&b.feasibility.worst_relative_excess()),
            )
            .then(a.gap.total_cmp(&b.gap))
    });
    let mut table = Table::new(columns);
    for p in sorted {
        let c = &catalog.cushions[p.index];
        let mut r: Vec<Cell> = vec![
            c.id.as_str().into(),
            c.stiffness_n_per_m.into(),
            c.damping_n_s_per_m.into(),
        ];
        r.extend(p.values.iter().map(|v| Cell::Number(*v)));
        r.push(match p.feasible_gap() {
            None => Cell::Empty,
            Some(g) if m == 1 => Cell::Number(100.0 * g),
            Some(g) => Cell::Number(g),
        });
        r.push(p.design_distance.into());
        r.push(
            if p.feasibility.feasible() {
                "yes"
            } else {
                "no"
            }
            .into(),
        );
        if limited {
            r.push(placement_violations(result, p).into());
        }
        table.push(r);
    }
    table
}

/// The result in a format: JSON carries everything; CSV the table `--table` selects; the
/// table format both tables, with the lines that explain them.
pub fn render(
    result: &OptimizeStudy,
    scenario: &Scenario,
    a: &OptimizeArgs,
    inputs: Map<String, Value>,
    changes: &str,
) -> Result<String, CliError> {
    let placements = place_catalog(scenario, result)?;
    let catalog = &scenario.catalog;
    let nearest = nearest_feasible(&placements).map(|p| catalog.cushions[p.index].id.clone());
    let placed = CatalogPlaced {
        catalog,
        placements: &placements,
        nearest,
    };
    Ok(match a.format.format {
        Format::Json => json_document(result, &placed, inputs),
        Format::Csv => match a.table {
            OptimizeTable::Design => design_table(result).csv(),
            OptimizeTable::Catalog => catalog_table(result, catalog, &placements).csv(),
        },
        Format::Table => table_text(result, a, &placed, changes),
    })
}

/// The catalogue placed against an optimisation: its cushions' placements and the id of the
/// nearest that meets the limits.
struct CatalogPlaced<'a> {
    /// The catalogue.
    catalog: &'a Catalog,
    /// Its cushions against the optimum or front, in the catalogue's order.
    placements: &'a [Placement],
    /// The id of the nearest cushion that meets the limits, when one does.
    nearest: Option<String>,
}

/// The JSON document of an optimisation: the optimum or front, the compromise and knee, the
/// bounds, limits and setting, and the catalogue placed against it, with the units.
fn json_document(
    result: &OptimizeStudy,
    placed: &CatalogPlaced,
    inputs: Map<String, Value>,
) -> String {
    let all_names = result.evaluator.names();
    let m = result.minimised;
    let minimised = &all_names[..m];
    let b = &result.bounds;
    let mut doc = Map::new();
    doc.insert("objectives".into(), json!(minimised));
    if m == 1 {
        doc.insert(
            "optimum".into(),
            design_json(result, &all_names, &result.outcome.optimum),
        );
    } else {
        doc.insert(
            "pareto_front".into(),
            Value::Array(
                result
                    .outcome
                    .front
                    .iter()
                    .map(|d| design_json(result, &all_names, d))
                    .collect(),
            ),
        );
    }
    doc.insert("evaluations".into(), json!(result.outcome.evaluations));
    if m > 1 {
        front_json(&mut doc, result, &all_names);
    }
    doc.insert(
        "bounds".into(),
        json!({"stiffness_n_per_m": [b.stiffness_n_per_m.0, b.stiffness_n_per_m.1],
               "damping_n_s_per_m": [b.damping_n_s_per_m.0, b.damping_n_s_per_m.1]}),
    );
    doc.insert(
        "constraints".into(),
        Value::Array(
            result
                .constraints
                .iter()
                .map(|c| json!({"objective": c.name, "limit": c.limit, "given": c.describe(), "unit": c.given.unit}))
                .collect(),
        ),
    );
    doc.insert(
        "setting".into(),
        setting_json(&SettingSummary::of(&result.evaluator)),
    );
    let gap_key = if m == 1 {
        "gap_to_optimum"
    } else {
        "distance_to_front"
    };
    doc.insert("catalog".into(), catalog_json(placed, &all_names, gap_key));
    doc.insert("nearest_catalog_cushion".into(), json!(placed.nearest));
    let infos = objective_infos(&result.evaluator);
    let mut units = envelope::cushion_units();
    units.extend(envelope::objective_units(&infos));
    units.extend(envelope::units(&[
        (gap_key, "1"),
        ("design_distance", "1"),
        ("score", "1"),
        ("shortfall_sum", "1"),
        ("distance", "1"),
        ("setting.fmin_hz", "Hz"),
        ("setting.fmax_hz", "Hz"),
        ("setting.speed_m_s", "m/s"),
        ("constraints.limit", "the objective's unit"),
    ]));
    envelope::to_line(&envelope::document("optimize", inputs, &units, doc))
}

/// The catalogue's cushions against the optimum or front as JSON, in the catalogue's order, the
/// gap under `gap_key`.
fn catalog_json(placed: &CatalogPlaced, all_names: &[&str], gap_key: &str) -> Value {
    Value::Array(
        placed
            .placements
            .iter()
            .map(|p| {
                let c = &placed.catalog.cushions[p.index];
                let objectives: Map<String, Value> = all_names
                    .iter()
                    .zip(&p.values)
                    .map(|(n, v)| (n.to_string(), Value::from(*v)))
                    .collect();
                json!({"id": c.id, "name": c.name, "stiffness_n_per_m": c.stiffness_n_per_m,
                       "damping_n_s_per_m": c.damping_n_s_per_m, "objectives": objectives,
                       gap_key: p.feasible_gap(), "design_distance": p.design_distance,
                       "dominated": p.dominated_by_front,
                       "feasible": p.feasibility.feasible(),
                       "violations": cushionopt::present::rows::violations_json(&p.feasibility)})
            })
            .collect(),
    )
}

/// The table format's text: the heading line, the design table with the lines under it, and
/// the catalogue against the optimum or front.
fn table_text(
    result: &OptimizeStudy,
    a: &OptimizeArgs,
    placed: &CatalogPlaced,
    changes: &str,
) -> String {
    let all_names = result.evaluator.names();
    let m = result.minimised;
    let minimised = &all_names[..m];
    let limited = !result.constraints.is_empty();
    let b = &result.bounds;
    let mut text = format!(
        "# {} of {} within stiffness {}..{} N/m, damping {}..{} N*s/m{}; {} evaluations\n",
        if m == 1 { "optimum" } else { "Pareto front" },
        minimised.join(", "),
        human(b.stiffness_n_per_m.0),
        human(b.stiffness_n_per_m.1),
        human(b.damping_n_s_per_m.0),
        human(b.damping_n_s_per_m.1),
        result
            .constraints
            .iter()
            .map(|c| format!(", {}", c.describe()))
            .collect::<String>(),
        result.outcome.evaluations
    );
    text.push_str(changes);
    text.push_str(&design_table(result).render(a.format.wide));
    if m > 1 {
        text.push_str(&front_summary(result));
    }
    text.push_str(&bound_hints(result));
    text.push_str(&format!(
        "\n# the catalogue against the {}; nearest{}: {} (CSV: --table catalog)\n",
        if m == 1 {
            "optimum (gap: how far the cushion's objective is above the optimum's)"
        } else {
            "front (distance in objective space scaled by the front's extent)"
        },
        if limited {
            " that meets the limits"
        } else {
            ""
        },
        placed
            .nearest
            .clone()
            .unwrap_or_else(|| "none meets the limits".to_string())
    ));
    if limited {
        text.push_str(
            "# a cushion that breaks a limit shows the limits it breaks instead of a gap\n",
        );
    }
    text + &catalog_table(result, placed.catalog, placed.placements).render(a.format.wide)
}

/// The lines under a front's table: how it was refined, the compromise and the knee.
fn front_summary(result: &OptimizeStudy) -> String {
    let names = result.evaluator.names();
    let m = result.minimised;
    let o = &result.outcome;
    let mut text = format!(
        "# {} points; largest gap between neighbours {} of the front's range ({}, tolerance {})\n",
        o.front.len(),
        o.largest_gap.map_or("-".to_string(), human),
        match o.termination {
            Termination::FrontBudget => "point budget spent",
            _ => "tolerance met",
        },
        human(result.front_tolerance),
    );
    if let Some(c) = &result.compromise {
        let weighted = result.weights.iter().any(|w| *w != 1.0);
        let meaning = if weighted {
            String::new()
        } else {
            format!(
                ": within {} % of the front's range from the best on every objective",
                human(100.0 * c.score)
            )
        };
        text.push_str(&format!(
            "# compromise: front-{} (smallest worst{} shortfall {}{meaning}{})\n",
            c.index + 1,
            if weighted { " weighted" } else { "" },
            human(c.score),
            if weighted {
                format!(
                    "; weights {}",
                    names[..m]
                        .iter()
                        .zip(&result.weights)
                        .map(|(n, w)| format!("{n}={}", human(*w)))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            } else {
                String::new()
            }
        ));
    }
    if let Some(k) = &result.knee {
        text.push_str(&format!(
            "# knee: front-{} (farthest from the line joining the ends: {} in normalised objectives)\n",
            k.index + 1,
            human(k.distance)
        ));
    }
    text
}
