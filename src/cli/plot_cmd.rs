//! `cushionopt plot KIND --out FILE`: one figure, as SVG (`.svg`) or PNG (`.png`, the SVG
//! rasterised by resvg); any other extension is refused before anything is computed.

use super::files::write_whole_bytes;
use super::frf_cmd::SpacingArg;
use super::objective_args::ObjectiveArgs;
use super::optimize_cmd::{optimise, SearchArgs};
use super::QuantityArg;
use super::{resolve_dof, CliError, ModelArgs};
use clap::{Args, ValueEnum};
use cushionopt::error::{Input, InputError, Location};
use cushionopt::present::figures;
use cushionopt::present::plot::{self, Scale};
use cushionopt::response::frf::{self, Spacing};
use cushionopt::study::rank::rank_constrained;

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum PlotKind {
    /// Magnitude and phase of ground-to-DOF transmissibility per cushion (the paper's Figure 3).
    Bode,
    /// Ratio of two DOFs' motion per cushion (Figure 2: head to pelvis).
    Ratio,
    /// Undamped mode shapes.
    Modes,
    /// The catalogue's best cushions (up to 50), one panel per objective.
    Ranking,
    /// The Pareto front of the first two objectives with the catalogue against it.
    Pareto,
    /// A measured record's weighted acceleration with its running r.m.s. and the MTVV marked
    /// (`--record FILE`, `--channel NAME`).
    Exposure,
    /// A simulation (--profile, --speed): the ground under each wheel on top, the outputs below.
    Time,
    /// Each cushion's objectives and the pick in stock over the body mass
    /// (`--sweep body-mass=50kg..120kg:8`).
    Sweep,
}

#[derive(Args, Debug)]
pub struct PlotArgs {
    /// The figure.
    #[arg(value_enum)]
    pub kind: PlotKind,
    /// The file to write: FILE.svg (vector) or FILE.png (raster, the figure's own pixel size).
    #[arg(long, value_name = "FILE")]
    pub out: String,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub objectives: ObjectiveArgs,
    #[command(flatten)]
    pub search: SearchArgs,
    /// DOF whose response is drawn (bode, ratio).
    #[arg(long, default_value = "head", value_name = "DOF")]
    pub output: String,
    /// The DOF of the ratio's denominator (ratio).
    #[arg(long, default_value = "pelvis", value_name = "DOF")]
    pub relative_to: String,
    /// Frequencies drawn (bode, ratio).
    #[arg(long, default_value_t = 1000)]
    pub points: usize,
    /// Frequency axis.
    #[arg(long, value_enum, default_value_t = SpacingArg::Log)]
    pub spacing: SpacingArg,
    /// The accelerometer record (CSV) drawn by `plot exposure`.
    #[arg(long, value_name = "FILE")]
    pub record: Option<String>,
    /// The record's channel drawn (exposure): its name, NAME_AXIS (`seat_x`) or its header [default: the first].
    #[arg(long, value_name = "NAME")]
    pub channel: Option<String>,
    #[command(flatten)]
    pub record_options: super::exposure_cmd::RecordOptions,
    /// Profile segment of the simulation (time), repeatable: as `cushionopt simulate --profile`.
    #[arg(long = "profile", value_name = "SPEC", allow_hyphen_values = true)]
    pub profile: Vec<String>,
    /// Seed of ISO 8608 realisations (time).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Sample rate, Hz (time) [default: as `cushionopt simulate`].
    #[arg(long, value_name = "HZ")]
    pub sample_rate: Option<f64>,
    /// Initial-state file (time), as `cushionopt simulate --initial`.
    #[arg(long, value_name = "FILE")]
    pub initial: Option<String>,
    /// Motion drawn (time); --output takes DOF[,DOF…] there.
    #[arg(long, value_enum, default_value_t = QuantityArg::Acceleration)]
    pub quantity: QuantityArg,
    /// The body masses of `plot sweep`: body-mass=MIN..MAX:N (with units).
    #[arg(long, value_name = "body-mass=MIN..MAX:N")]
    pub sweep: Option<String>,
}

pub fn scale(spacing: SpacingArg) -> (Spacing, Scale) {
    match spacing {
        SpacingArg::Log => (Spacing::Log, Scale::Log),
        SpacingArg::Linear => (Spacing::Linear, Scale::Linear),
    }
}

/// The objectives of a front when none are given: comfort against sag.
pub const FRONT_DEFAULT: [&str; 2] = ["head-weighted", "static-sag"];

/// What `--out` asks for, from its extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum OutFormat {
    Svg,
    Png,
}

fn out_format(path: &str) -> Result<OutFormat, CliError> {
    let ext = std::path::Path::new(path)
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("svg") => Ok(OutFormat::Svg),
        Some("png") => Ok(OutFormat::Png),
        other => Err(InputError::new(match other {
            Some(e) => format!("cannot write a figure as `.{e}`"),
            None => format!("`{path}` has no extension to say the figure's format"),
        })
        .at(Location::given(Input::OutputFile, path))
        .hint("end the file name in .svg (vector) or .png (raster), for example --out bode.png")
        .into()),
    }
}

/// Writes the figure in the format `--out` names.
fn write_figure(path: &str, svg: &str) -> Result<(), CliError> {
    match out_format(path)? {
        OutFormat::Svg => write_whole_bytes(path, svg.as_bytes(), "--out")?,
        OutFormat::Png => write_whole_bytes(path, &plot::png(svg)?, "--out")?,
    }
    eprintln!("wrote {path}");
    Ok(())
}

/// The most curves (cushions) a response figure draws.
pub const MAX_FIGURE_CURVES: usize = 100;

/// Cushions shown by the ranking figure (the best first); the full ranking is `rank`'s.
pub const RANKING_FIGURE_TOP: usize = 50;

pub fn run(a: &PlotArgs) -> Result<String, CliError> {
    out_format(&a.out)?;
    if let PlotKind::Exposure = a.kind {
        let svg = super::exposure_cmd::plot(
            a.record.as_deref(),
            a.channel.as_deref(),
            &a.record_options,
        )?;
        write_figure(&a.out, &svg)?;
        return Ok(String::new());
    }
    if let PlotKind::Sweep = a.kind {
        let spec = a.sweep.as_deref().unwrap_or("");
        if !cushionopt::study::whatif::BodyMassSweep::is_body_mass(spec) {
            return Err(InputError::new("a sweep figure needs the body masses")
                .at(Location::new("--sweep"))
                .hint("give --sweep body-mass=MIN..MAX:N, for example --sweep body-mass=50kg..120kg:8")
                .into());
        }
        let objectives = a.objectives.or_default(&FRONT_DEFAULT);
        let (study, scenario) = super::whatif_cmd::body_mass_study(&a.model, &objectives, spec)?;
        let catalog = scenario.catalog;
        let svg = cushionopt::present::sweep_figure::body_mass_sweep(&study, &catalog)?;
        write_figure(&a.out, &svg)?;
        return Ok(String::new());
    }
    if a.sweep.is_some() {
        return Err(InputError::new("--sweep belongs to `plot sweep`")
            .at(Location::new("--sweep"))
            .hint("drop --sweep, or draw `plot sweep --sweep body-mass=50kg..120kg:8`")
            .into());
    }
    let loaded = a.model.scenario()?;
    let model = &loaded.model;
    let (spacing, axis) = scale(a.spacing);
    let grid = || frf::frequency_grid(a.objectives.fmin, a.objectives.fmax, a.points, spacing);
    if let PlotKind::Time = a.kind {
        if a.profile.is_empty() {
            return Err(InputError::new("a time plot needs a profile")
                .at(Location::new("--profile"))
                .hint("give one or more segments, for example --profile flat:1m --profile step:-50mm --profile flat:2m")
                .into());
        }
        let profile = super::simulate_cmd::ProfileArgs {
            profile: a.profile.clone(),
            seed: a.seed,
            sample_rate: a.sample_rate,
            initial: a.initial.clone(),
        };
        let (_, r) = super::simulate_cmd::run_simulation(
            &a.model,
            &profile,
            &a.objectives.speed,
            &a.output,
            cushionopt::response::Quantity::from(a.quantity),
        )?;
        let svg = figures::time_response(&r)?;
        write_figure(&a.out, &svg)?;
        return Ok(String::new());
    }
    if matches!(a.kind, PlotKind::Bode | PlotKind::Ratio) {
        // One curve per cushion: the work model's cost of the responses, and a legend that can
        // still be read.
        let cushions = loaded.catalog.cushions.len();
        if cushions > MAX_FIGURE_CURVES {
            return Err(InputError::new(format!(
                "the catalogue has {cushions} cushions: a figure of more than {MAX_FIGURE_CURVES} curves cannot be read"
            ))
            .at(Location::of(Input::Catalog))
            .hint(format!("plot a catalogue of at most {MAX_FIGURE_CURVES} cushions (`rank` ranks any number), or `plot ranking`"))
            .into());
        }
    }
    let svg = match a.kind {
        PlotKind::Bode => {
            let o = resolve_dof(model, &a.output, Input::Output)?;
            let data = cushionopt::study::frf::catalog_response(&loaded, None, &[o], &grid()?)?;
            figures::bode(&data, 0, axis)?
        }
        PlotKind::Ratio => {
            let o = resolve_dof(model, &a.output, Input::Output)?;
            let r = resolve_dof(model, &a.relative_to, Input::RelativeTo)?;
            let data = cushionopt::study::frf::catalog_response(&loaded, None, &[o, r], &grid()?)?;
            figures::ratio(&data, (0, 1), axis)?
        }
        PlotKind::Modes => figures::modes(&cushionopt::study::modes::modes(&loaded)?)?,
        PlotKind::Ranking => {
            // Limits and weights rank as `rank` ranks: the cushions that break a limit are drawn
            // hollow, after those that meet them.
            let question = a.objectives.question()?;
            let constraints =
                super::rank_cmd::parse_constraints(&a.search.constraints, model, &loaded.catalog)?;
            let weights = a.objectives.weights(&question.names)?;
            let study = rank_constrained(&loaded, &question, &weights, &constraints)?;
            figures::ranking(
                &study.evaluator,
                &loaded.catalog,
                &study.ranking,
                RANKING_FIGURE_TOP,
            )?
        }
        PlotKind::Pareto => {
            if a.objectives.objectives.len() == 1 {
                return Err(InputError::new("a Pareto front needs two or more objectives")
                    .at(Location::new("--objective"))
                    .hint("name two, for example --objective head-weighted --objective static-sag")
                    .into());
            }
            let result = optimise(
                &loaded,
                &a.objectives.or_default(&FRONT_DEFAULT),
                &a.search,
                false,
            )?;
            if result.minimised >= 3 {
                figures::front_projections(
                    &result.evaluator,
                    &result.outcome.front,
                    (0, 1, 2),
                    result.compromise.as_ref().map(|c| c.index),
                )?
            } else {
                figures::pareto(
                    &result.evaluator,
                    &result.outcome.front,
                    &loaded.catalog,
                    (0, 1),
                    &result.constraints,
                    None,
                    result.compromise.as_ref().map(|c| c.index),
                    result.knee.as_ref().map(|k| k.index),
                )?
            }
        }
        PlotKind::Exposure => unreachable!("drawn above"),
        PlotKind::Time => unreachable!("drawn above"),
        PlotKind::Sweep => unreachable!("drawn above"),
    };
    write_figure(&a.out, &svg)?;
    Ok(String::new())
}
