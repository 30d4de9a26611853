//! The command line: argument definitions, loading of models and catalogues, and dispatch.
//!
//! Every command checks its whole output before any of it is printed, so a bad input leaves
//! stdout empty (exit 2) and a failure leaves it empty too (exit 1). Text is built in memory; a
//! large numeric CSV table is checked whole, then formatted as it is written ([`stream`]).

pub mod catalog_cmd;
pub mod client_args;
pub mod envelope;
pub mod exposure_cmd;
pub mod files;
pub mod frf_cmd;
pub mod help;
pub mod identify_cmd;
pub mod modes_cmd;
pub mod objective_args;
pub mod optimize_cmd;
pub mod output;
pub mod plot_cmd;
pub mod progress;
pub mod rank_cmd;
pub mod report_cmd;
pub mod robust_args;
pub mod simulate_cmd;
pub mod stream;
pub mod whatif_cmd;

use clap::{Args, Parser, Subcommand};
use cushionopt::design::catalog::Catalog;
use cushionopt::error::{Error, Input, InputError, Location};
use cushionopt::model::Model;
use cushionopt::study::Scenario;
use output::Format;

/// How a command failed: bad input (exit 2) or anything else (exit 1).
#[derive(Debug)]
pub enum CliError {
    Input(String),
    Failure(String),
}

/// The flag that sets a named input of the library.
pub fn flag(input: Input) -> &'static str {
    match input {
        Input::Model => "--model",
        Input::Cushion => "--cushion",
        Input::Catalog => "--catalog",
        Input::Set => "--set",
        Input::Sweep => "--sweep",
        Input::BandMin => "--fmin",
        Input::BandMax => "--fmax",
        Input::Points => "--points",
        Input::Surface => "--surface",
        Input::Speed => "--speed",
        Input::Amplitude => "--amplitude",
        Input::Objective => "--objective",
        Input::Constraint => "--constraint",
        Input::StiffnessBounds => "--stiffness",
        Input::DampingBounds => "--damping",
        Input::Output => "--output",
        Input::RelativeTo => "--relative-to",
        Input::Drive => "--input",
        Input::OutputFile => "--out",
        Input::Weight => "--weight",
        Input::FrontTolerance => "--front-tolerance",
        Input::FrontPoints => "--front-points",
        Input::BodyMass => "--body-mass",
        Input::BodyScaling => "--body-scaling",
        Input::Uncertainty => "--uncertainty",
        Input::Samples => "--samples",
        Input::Seed => "--seed",
        Input::Client => "--client",
        Input::Route => "--route",
        Input::TripsPerDay => "--trips-per-day",
        Input::TestMass => "--mass",
        Input::DropHeight => "--drop-height",
        Input::PeakAcceleration => "--peak",
        Input::ReboundRatio => "--rebound-ratio",
        Input::AppendTo => "--append-to",
        Input::Segment => "--segment",
        Input::MinCoherence => "--min-coherence",
        Input::SampleRate => "--sample-rate",
        Input::Band => "--fmin/--fmax",
        Input::Profile => "--profile",
        Input::InitialState => "--initial",
        Input::Contact => "--contact",
        Input::Record => "the record",
        Input::Unit => "--unit",
        Input::Axis => "--axis",
        Input::Daily => "--daily",
        Input::Grid => "--grid",
        Input::Thickness => "--thickness",
        Input::Quadrature => "the band's quadrature (a library setting)",
    }
}

/// An input error in the command line's words: named inputs become their flags.
pub fn describe(e: &InputError) -> String {
    let mut text = String::new();
    e.write_with(&mut text, |i| flag(i).to_string())
        .expect("writing to a String cannot fail");
    text
}

impl From<Error> for CliError {
    fn from(e: Error) -> Self {
        match e {
            Error::Input(i) => CliError::Input(describe(&i)),
            Error::Internal(m) => CliError::Failure(format!(
                "internal error: {m}; please report it with the command you ran"
            )),
            other => CliError::Failure(other.to_string()),
        }
    }
}

impl From<InputError> for CliError {
    fn from(e: InputError) -> Self {
        CliError::Input(describe(&e))
    }
}

#[derive(Parser, Debug)]
#[command(
    name = "cushionopt",
    version,
    about = "Choose and design wheelchair seat cushions from a biodynamic model of chair and occupant",
    long_about = "Choose and design wheelchair seat cushions from a biodynamic model of chair and occupant.\n\n\
The built-in model is the 9-DOF wheelchair-occupant model of Weerapong et al. (2021) with its seven\n\
commercial cushions. Data goes to stdout, messages to stderr; exit 2 means bad input."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Frequency response: transmissibility from ground motion, or receptance from a force.
    #[command(after_help = help::examples("frf"))]
    Frf(frf_cmd::FrfArgs),
    /// Undamped natural frequencies and shapes, and the damped poles.
    #[command(after_help = help::examples("modes"))]
    Modes(modes_cmd::ModesArgs),
    /// List the cushions of a catalogue.
    #[command(after_help = help::examples("cushions"))]
    Cushions(catalog_cmd::CushionsArgs),
    /// List the built-in models, or print one (`models show ID`).
    #[command(after_help = help::examples("models"))]
    Models(catalog_cmd::ModelsArgs),
    /// Rank every cushion of a catalogue by one or more objectives (Pareto ranks for several).
    #[command(after_help = help::examples("rank"))]
    Rank(rank_cmd::RankArgs),
    /// The best cushion (k2, c2) within bounds, or the Pareto front for several objectives.
    #[command(after_help = help::examples("optimize"))]
    Optimize(optimize_cmd::OptimizeArgs),
    /// The same question on the baseline and on a changed model (--set), side by side, or
    /// objectives over one parameter (--sweep).
    #[command(after_help = help::examples("whatif"))]
    Whatif(whatif_cmd::WhatifArgs),
    /// Draw one figure as SVG or PNG: bode, ratio, modes, ranking, pareto, exposure, time or sweep.
    #[command(after_help = help::examples("plot"))]
    Plot(Box<plot_cmd::PlotArgs>),
    /// Write a self-contained HTML report (figures, ranking, optimum, front, validation).
    #[command(after_help = help::examples("report"))]
    Report(report_cmd::ReportArgs),
    /// Compare the head transmissibility of every cushion of the catalogue (Figure 3 of the paper).
    #[command(after_help = help::examples("compare"))]
    Compare(frf_cmd::CompareArgs),
    /// ISO 2631-1 evaluation of a measured accelerometer record (a_w, MTVV, VDV, daily guidance).
    #[command(after_help = help::examples("exposure"))]
    Exposure(exposure_cmd::ExposureArgs),
    /// Time response to a ground profile (curbs, thresholds, gaps, ISO 8608 roads, measured
    /// profiles) travelled at a speed, from rest or a given initial state.
    #[command(after_help = help::examples("simulate"))]
    Simulate(simulate_cmd::SimulateArgs),
    /// The seating clinic's page and a JSON API, on this machine (127.0.0.1:8080 by default),
    /// offline: the same computations as these commands, in a browser.
    #[cfg(feature = "serve")]
    #[command(after_help = help::examples("serve"))]
    Serve(crate::serve::ServeArgs),
    /// A cushion's stiffness and damping from a test: an impact damping (drop) record or its
    /// published summary, or a load-deflection record; appended to a catalogue with provenance.
    #[command(after_help = help::examples("identify"))]
    Identify(identify_cmd::IdentifyArgs),
}

/// The options of every command that involves a model.
#[derive(Args, Debug, Clone)]
pub struct ModelArgs {
    /// Built-in model id or a model description file (TOML).
    #[arg(long, default_value = "weerapong2021", value_name = "ID|FILE")]
    pub model: String,
    /// Cushion id from the catalogue [default: vector-vicair, or the catalogue's first cushion].
    #[arg(long, value_name = "ID")]
    pub cushion: Option<String>,
    /// Cushion catalogue file: TOML, CSV or a spreadsheet (.xlsx, .xls, .ods) by extension [default: the paper's seven cushions].
    #[arg(long, value_name = "FILE")]
    pub catalog: Option<String>,
    /// What-if change for this run, repeatable: `front-tires.stiffness=30000`,
    /// `cushion.damping=900`, `head.mass=6kg`.
    #[arg(long = "set", value_name = "TARGET=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// Scale the occupant (the masses the model file marks `occupant`, and the body's links) to
    /// this body mass, with its unit: `62kg`, `137lb`. Applied before `--set`.
    #[arg(long = "body-mass", value_name = "MASS")]
    pub body_mass: Option<String>,
    /// How the body's links follow `--body-mass`: proportional (stiffness and damping by the
    /// mass ratio: the body's frequencies unchanged) or mass-only [default: proportional].
    #[arg(long = "body-scaling", value_name = "proportional|mass-only")]
    pub body_scaling: Option<String>,
    /// The body mass (kg) and scaling after a client file was merged in
    /// ([`cushionopt::study::client::ClientFile::apply`]); `None` when no client file was
    /// given, and the two flags above are read instead.
    #[arg(skip)]
    pub merged_body: Option<(Option<f64>, Option<cushionopt::model::BodyScaling>)>,
}

fn read_file(path: &str, what: &str, flag: &str) -> Result<String, CliError> {
    files::read_input(path, what, flag)
}

impl ModelArgs {
    /// The model as described (built in or from a file), scaled to `--body-mass`, before
    /// cushion and what-ifs.
    pub fn base_model(&self) -> Result<Model, CliError> {
        let model = self.described_model()?;
        let (body_mass_kg, scaling) = self.body()?;
        match body_mass_kg {
            None if scaling.is_some() => Err(InputError::new(
                "a body scaling was given without a body mass",
            )
            .at(Location::of(Input::BodyScaling))
            .hint("give --body-mass MASS (for example 62kg) with --body-scaling, or drop --body-scaling")
            .into()),
            None => Ok(model),
            Some(kg) => Ok(model.with_body_mass(kg, scaling.unwrap_or_default())?),
        }
    }

    /// The body mass (kg) and body scaling asked for: the client merge's when a client file was
    /// given, else `--body-mass` and `--body-scaling` parsed.
    pub fn body(&self) -> Result<(Option<f64>, Option<cushionopt::model::BodyScaling>), CliError> {
        if let Some(body) = self.merged_body {
            return Ok(body);
        }
        let kg = self
            .body_mass
            .as_deref()
            .map(cushionopt::model::occupant::parse_body_mass)
            .transpose()?;
        let scaling = self
            .body_scaling
            .as_deref()
            .map(cushionopt::model::BodyScaling::parse)
            .transpose()?;
        Ok((kg, scaling))
    }

    /// The model as described (built in or from a file).
    pub fn described_model(&self) -> Result<Model, CliError> {
        if let Some(m) = Model::built_in(&self.model) {
            return Ok(m);
        }
        if files::exists(&self.model) {
            let text = read_file(&self.model, "model file", "--model")?;
            return Ok(Model::from_toml_str(&text, &self.model)?);
        }
        let ids: Vec<&str> = cushionopt::model::BUILT_IN_MODELS
            .iter()
            .map(|(id, _)| *id)
            .collect();
        Err(InputError::new(format!(
            "`{}` is neither a built-in model nor a file",
            self.model
        ))
        .suggesting(&self.model, ids.iter().copied())
        .at(Location::new("--model"))
        .hint(format!(
            "give a model file path or a built-in id: {}",
            ids.join(", ")
        ))
        .into())
    }

    /// The catalogue: the file given, or the built-in one.
    pub fn catalog(&self) -> Result<Catalog, CliError> {
        match &self.catalog {
            None => Ok(Catalog::built_in()),
            Some(path) => {
                if !files::exists(path) {
                    return Err(missing_catalog(path));
                }
                if cushionopt::design::catalog::is_workbook(path) {
                    let bytes = files::read_input_bytes(path, "catalogue", "--catalog")?;
                    return Ok(Catalog::from_workbook_bytes(&bytes, path)?);
                }
                let text = read_file(path, "catalogue", "--catalog")?;
                Ok(Catalog::from_str_by_extension(&text, path)?)
            }
        }
    }

    /// The model, catalogue and cushion with the `--set` what-ifs applied. Values that look
    /// like unit slips (a catalogue in kN/m) are warned about on stderr.
    pub fn scenario(&self) -> Result<Scenario, CliError> {
        let base = self.base_model()?;
        let catalog = self.catalog()?;
        let source = self.catalog.as_deref().unwrap_or("built-in catalogue");
        print_warnings(&cushionopt::study::plausibility::warnings(
            &base,
            &self.model,
            &catalog,
            source,
        )?);
        let scenario = Scenario::new(base, catalog, self.cushion.as_deref(), &self.set)?;
        print_warnings(&cushionopt::study::plausibility::change_warnings(&scenario));
        Ok(scenario)
    }
}

/// Warns on stderr when the question's route has steps, bumps or gaps and the model no wheels
/// ([`cushionopt::study::plausibility::route_warnings`]), and returns each warning as one line
/// (`message; fix: hint`) for the command's own output ([`with_warnings`]).
pub fn route_warnings(
    scenario: &Scenario,
    question: &cushionopt::study::ObjectiveQuestion,
) -> Vec<String> {
    let warnings =
        cushionopt::study::plausibility::route_warnings(scenario, question.route.as_ref());
    print_warnings(&warnings);
    warnings
        .iter()
        .map(|w| format!("{}; fix: {}", w.message, w.hint))
        .collect()
}

/// A command's output with the warnings a reader must not miss in it, not only on stderr: in a
/// table as `# warning:` lines above it (wrapped at 100 characters), in JSON as a top-level
/// `warnings` array of strings; CSV (data for a program) is left as it is.
pub fn with_warnings(format: Format, text: String, warnings: &[String]) -> String {
    if warnings.is_empty() {
        return text;
    }
    match format {
        Format::Csv => text,
        Format::Table => {
            let mut out = String::new();
            for w in warnings {
                out.push_str(&cushionopt::present::text::wrap_comment(
                    &format!("warning: {w}"),
                    output::TABLE_WIDTH_CHARS,
                ));
            }
            out + &text
        }
        Format::Json => match serde_json::from_str::<serde_json::Value>(&text) {
            Ok(serde_json::Value::Object(mut doc)) => {
                doc.insert("warnings".into(), serde_json::json!(warnings));
                envelope::to_line(&serde_json::Value::Object(doc))
            }
            _ => text,
        },
    }
}

/// Prints warnings on stderr, each line's control characters escaped.
pub fn print_warnings(warnings: &[cushionopt::model::ranges::Warning]) {
    for w in warnings {
        // The location with the command line's names for its inputs (`--set`).
        let mut at = String::new();
        w.location
            .write_with(&mut at, |i| flag(i).to_string())
            .expect("writing to a String does not fail");
        let text = format!("{at}: {}\n  hint: {}", w.message, w.hint);
        let lines: Vec<String> = text.split('\n').map(output::escape_controls).collect();
        eprintln!("warning: {}", lines.join("\n"));
    }
}

/// The error for a `--catalog` path that does not exist. There are no built-in catalogue ids:
/// the paper's catalogue is what no `--catalog` gives, which the hint says (and says so
/// especially when the text is a model id, the likeliest mix-up).
fn missing_catalog(path: &str) -> CliError {
    let shown = output::escape_controls(path);
    let model_id = Model::built_in(path).is_some();
    InputError::new(if model_id {
        format!("`{shown}` is a built-in model id, not a catalogue file")
    } else {
        format!("no catalogue file `{shown}`")
    })
    .at(Location::new("--catalog"))
    .hint(
        "--catalog takes a TOML, CSV or spreadsheet (.xlsx, .ods) file; without --catalog the paper's seven cushions (built in) are used",
    )
    .into()
}

/// A count on the command line (`--points`, `--grid`, `--front-points`): a whole number ≥ 0,
/// with a message that says so for `-5` or `2.5` (the commands check their own ranges).
pub fn count(text: &str) -> Result<usize, String> {
    let t = text.trim();
    if let Ok(n) = t.parse::<usize>() {
        return Ok(n);
    }
    if t.parse::<f64>().is_ok() {
        let why = if t.starts_with('-') {
            "negative"
        } else {
            "not a whole number"
        };
        return Err(format!(
            "`{t}` is {why}; give a positive whole number, for example 400"
        ));
    }
    Err(format!(
        "`{t}` is not a number; give a positive whole number, for example 400"
    ))
}

/// The index of a DOF named on the command line.
pub fn resolve_dof(model: &Model, id: &str, input: Input) -> Result<usize, CliError> {
    Ok(cushionopt::study::dof(model, id, input)?)
}

/// Runs a command: its whole output, checked and ready to be written ([`stream::Output`]).
pub fn run(cli: Cli) -> Result<stream::Output, CliError> {
    let text = match cli.command {
        Command::Frf(a) => return frf_cmd::run(&a),
        Command::Simulate(a) => return simulate_cmd::run(&a),
        Command::Modes(a) => modes_cmd::run(&a),
        Command::Cushions(a) => catalog_cmd::run_cushions(&a),
        Command::Models(a) => catalog_cmd::run_models(&a),
        Command::Compare(a) => frf_cmd::run_compare(&a),
        Command::Rank(a) => rank_cmd::run(&a),
        Command::Optimize(a) => optimize_cmd::run(&a),
        Command::Whatif(a) => whatif_cmd::run(&a),
        Command::Plot(a) => plot_cmd::run(&a),
        Command::Report(a) => report_cmd::run(&a),
        Command::Exposure(a) => exposure_cmd::run(&a),
        #[cfg(feature = "serve")]
        Command::Serve(a) => crate::serve::run(&a),
        Command::Identify(a) => identify_cmd::run(&a),
    }?;
    Ok(stream::Output::Text(text))
}

/// The motion `--quantity` asks for (frf, simulate, plot time).
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum QuantityArg {
    Displacement,
    Velocity,
    Acceleration,
}

impl From<QuantityArg> for cushionopt::response::Quantity {
    fn from(q: QuantityArg) -> Self {
        match q {
            QuantityArg::Displacement => Self::Displacement,
            QuantityArg::Velocity => Self::Velocity,
            QuantityArg::Acceleration => Self::Acceleration,
        }
    }
}

/// The `--format` option shared by all commands.
#[derive(Args, Debug, Clone)]
pub struct FormatArgs {
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Tables: show every column, however wide (by default the least useful columns are
    /// dropped to fit 100 characters, and a last line names them).
    #[arg(long)]
    pub wide: bool,
}
