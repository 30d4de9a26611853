//! `cushionopt report`: one self-contained HTML file for a model, a catalogue, a surface and
//! objectives, or its content as a JSON document (`--out FILE.json`). With no arguments: the
//! seed model and the paper's seven cushions.

use super::files::{read_input, write_whole};
use super::frf_cmd::SpacingArg;
use super::objective_args::ObjectiveArgs;
use super::optimize_cmd::SearchArgs;
use super::plot_cmd::scale;
use super::{CliError, ModelArgs};
use clap::Args;
use cushionopt::model::Model;
use cushionopt::study::objective_infos;
use cushionopt::study::optimize::FrontSpec;
use cushionopt::study::report::{ReportData, ReportRequest, REPORT_DEFAULT_OBJECTIVES};
use serde_json::{json, Map, Value};

#[derive(Args, Debug)]
#[command(after_help = super::rank_cmd::DECISIONS_HELP)]
pub struct ReportArgs {
    /// The HTML file to write (self-contained; print it from a browser for a PDF: the decision
    /// fits the first A4 page), or a .json file for the report's content as a
    /// `cushionopt.report/1` document.
    #[arg(long, default_value = "cushionopt-report.html", value_name = "FILE")]
    pub out: String,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub objectives: ObjectiveArgs,
    #[command(flatten)]
    pub search: SearchArgs,
    /// Frequencies drawn in the transfer-function figures (at most 20 000).
    #[arg(long, default_value_t = 800)]
    pub points: usize,
    /// Frequency axis of the figures.
    #[arg(long, value_enum, default_value_t = SpacingArg::Log)]
    pub spacing: SpacingArg,
    #[command(flatten)]
    pub client: super::client_args::ClientArgs,
    #[command(flatten)]
    pub robust: super::robust_args::RobustArgs,
}

/// The most frequencies the report's figures draw (`--points`).
pub const REPORT_MAX_POINTS: usize = 20_000;

pub fn run(a: &ReportArgs) -> Result<String, CliError> {
    let command = std::iter::once("cushionopt".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ");
    let text = match refuse_non_html(&a.out)? {
        Written::Html => html(a, &command)?,
        Written::Json => json(a, &command)?,
    };
    write_whole(&a.out, &text, "--out")?;
    eprintln!("wrote {}", a.out);
    Ok(String::new())
}

/// The report's HTML (what `run` writes), for `command`, the way it was asked for.
pub fn html(a: &ReportArgs, command: &str) -> Result<String, CliError> {
    let (data, _) = data(a, command)?;
    Ok(cushionopt::present::report::render(&data)?)
}

/// The report's content as a `cushionopt.report/1` JSON document (what `run` writes for a
/// `.json` file), for `command`, the way it was asked for.
pub fn json(a: &ReportArgs, command: &str) -> Result<String, CliError> {
    let (data, inputs) = data(a, command)?;
    let doc = cushionopt::present::report_document::report_document(&data, inputs);
    Ok(super::envelope::to_line(&doc))
}

/// The report's data, and the inputs of its JSON document as the flags gave them.
fn data(a: &ReportArgs, command: &str) -> Result<(ReportData, Map<String, Value>), CliError> {
    // The figures draw every frequency of every cushion; past this the report's HTML grows to
    // hundreds of megabytes and takes minutes, for curves no screen can show more finely.
    if a.points > REPORT_MAX_POINTS {
        return Err(cushionopt::error::InputError::new(format!(
            "{} frequencies are more than a report's figures can use (at most {REPORT_MAX_POINTS})",
            a.points
        ))
        .at(cushionopt::error::Location::new("--points"))
        .hint(format!(
            "give --points {REPORT_MAX_POINTS} or fewer (the default 800 is smooth); for a dense \
             frequency response as numbers, use `cushionopt frf --points N --format csv`"
        ))
        .into());
    }
    let merged = a.client.merge(
        &a.model,
        &a.objectives,
        &a.search.constraints,
        &REPORT_DEFAULT_OBJECTIVES,
    )?;
    let robust = a.robust.spec()?;
    let scenario = merged.model.scenario()?;
    let objectives = merged.objectives.or_default(&REPORT_DEFAULT_OBJECTIVES);
    let question = objectives.question()?;
    super::route_warnings(&scenario, &question);
    // Limits on objectives or catalogue columns rank the catalogue; those on objectives also
    // bound the optimum and the front.
    let constraints = super::rank_cmd::parse_constraints(
        &merged.constraints,
        &scenario.model,
        &scenario.catalog,
    )?;
    let search = cushionopt::study::optimize::SearchSpec {
        bounds: a.search.bounds()?,
        constraints: constraints
            .iter()
            // Upper and lower limits on objectives bound the optimum and the front too.
            .filter(|c| c.target == cushionopt::design::constraint::Limited::Objective)
            .cloned()
            .collect(),
        grid: a.search.grid,
        thickness_m: a.search.thickness_m()?,
    };
    let weights = objectives.weights(&question.names)?;
    // The front is of the first two objectives: their weights pick its compromise.
    let front = FrontSpec {
        options: a.search.front_options(),
        weights: weights[..weights.len().min(2)].to_vec(),
    };
    let (spacing, _) = scale(a.spacing);
    let model_text = model_description_text(&merged.model)?;
    let body_mass_given = merged.model.body()?.0.is_some();
    let client = merged.client.as_ref().map(|c| {
        let kg = scenario.base.occupant_mass_kg().filter(|_| body_mass_given);
        let current = c
            .current_cushion
            .as_ref()
            .and(Some(scenario.cushion.id.as_str()))
            .and_then(|id| scenario.catalog.cushions.iter().position(|x| x.id == id));
        (c.id.as_str(), kg, current)
    });
    let client_file = merged
        .client
        .as_ref()
        .zip(merged.client_text.as_ref())
        .map(|(c, text)| {
            let name = std::path::Path::new(&c.source).file_name().map_or_else(
                || "client.toml".to_string(),
                |n| n.to_string_lossy().into_owned(),
            );
            (name, text.clone())
        });
    let date = today();
    let catalog_source = merged.model.catalog.clone().unwrap_or_else(|| {
        scenario
            .catalog
            .name
            .clone()
            .unwrap_or_else(|| "built-in catalogue".into())
    });
    let progress = super::progress::Terminal::stderr();
    let data = cushionopt::study::report::report(&ReportRequest {
        scenario: &scenario,
        question: &question,
        search: &search,
        front: &front,
        weights: &weights,
        constraints: &constraints,
        points: a.points,
        spacing,
        changes_text: &merged.model.set,
        model_text: &model_text,
        catalog_source: &catalog_source,
        command,
        client,
        client_file: client_file
            .as_ref()
            .map(|(n, t)| (n.as_str(), t.as_str(), date.as_str())),
        robust,
        full_ranking: &full_ranking_command(a, &question.names),
        progress: &progress,
    })?;
    drop(progress);
    let mut inputs = super::envelope::scenario_inputs(&merged.model, &scenario);
    super::envelope::question_inputs(
        &mut inputs,
        &merged.objectives,
        &objective_infos(&data.evaluator),
        question.speed_m_s,
    );
    inputs.insert("constraints".into(), json!(merged.constraints));
    if let Some(c) = &merged.client {
        inputs.insert("client".into(), json!(c.source));
    }
    if let Some(r) = &data.robust {
        inputs.insert("uncertainty".into(), json!(a.robust.uncertainty));
        inputs.insert("samples".into(), json!(r.spec.samples));
        inputs.insert("seed".into(), json!(r.spec.seed));
    }
    Ok((data, inputs))
}

/// What `--out` asks for, by its extension.
enum Written {
    /// The HTML page (`.html`, `.htm`, or no extension).
    Html,
    /// The JSON document (`.json`).
    Json,
}

/// What an output name asks for; refuses one that says another format: the report is HTML or
/// JSON, and HTML written into a `.pdf` is a file no PDF reader opens.
fn refuse_non_html(out: &str) -> Result<Written, CliError> {
    let ext = std::path::Path::new(out)
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let Some(ext) = ext else {
        return Ok(Written::Html);
    };
    if ext == "html" || ext == "htm" {
        return Ok(Written::Html);
    }
    if ext == "json" {
        return Ok(Written::Json);
    }
    let stem = std::path::Path::new(out).with_extension("html");
    let stem = stem.to_string_lossy();
    let mut e = cushionopt::error::InputError::new(format!(
        "the report is an HTML page (or a .json document), not a .{ext} file"
    ))
    .at(cushionopt::error::Location::new("--out"));
    e = if ext == "pdf" {
        e.hint(format!(
            "write --out {stem}, open it in a browser and print it to PDF (A4: the decision, the key figures and \
             the side-by-side fill the first page); or without a window: chromium --headless \
             --print-to-pdf={out} {stem}"
        ))
    } else {
        e.hint(format!(
            "write --out {stem} (.html or .htm), or a .json file for the report's numbers"
        ))
    };
    Err(e.into())
}

/// Today's date (UTC) as `2026-12-17`, from the system clock: the report's date line.
fn today() -> String {
    let days = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs() / 86_400) as i64;
    // Days since 1970-01-01 to the civil date (H. Hinnant, "chrono-Compatible Low-Level Date
    // Algorithms", civil_from_days).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    format!("{:04}-{m:02}-{d:02}", if m <= 2 { y + 1 } else { y })
}

/// The `rank` command that prints this report's whole ranking as CSV: the same model,
/// catalogue, changes, objectives, setting, weights and limits.
fn full_ranking_command(a: &ReportArgs, objectives: &[String]) -> String {
    let quote = |s: &str| {
        if s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.,:/=+@".contains(c))
        {
            s.to_string()
        } else {
            format!("'{}'", s.replace('\'', "'\\''"))
        }
    };
    let mut words: Vec<String> = vec!["cushionopt".into(), "rank".into()];
    let mut flag = |f: &str, v: &str| {
        words.push(f.to_string());
        words.push(quote(v));
    };
    flag("--model", &a.model.model);
    if let Some(c) = &a.model.catalog {
        flag("--catalog", c);
    }
    for s in &a.model.set {
        flag("--set", s);
    }
    for o in objectives {
        flag("--objective", o);
    }
    flag("--fmin", &a.objectives.fmin.to_string());
    flag("--fmax", &a.objectives.fmax.to_string());
    flag("--surface", &a.objectives.surface);
    flag("--speed", &a.objectives.speed);
    for w in &a.objectives.weights {
        flag("--weight", w);
    }
    for c in &a.search.constraints {
        flag("--constraint", c);
    }
    flag("--format", "csv");
    words.join(" ")
}

/// The model description as the user gave it: the built-in text or the file's, re-read by the
/// same bounded, regular-file-only reader as the model itself, so a file that changed into a
/// FIFO, a device or a huge file between the two reads is refused as bad input (exit 2), not
/// reported as an internal failure.
fn model_description_text(args: &ModelArgs) -> Result<String, CliError> {
    if let Some(text) = Model::built_in_text(&args.model) {
        return Ok(text.to_string());
    }
    read_input(&args.model, "model file", "--model")
}
