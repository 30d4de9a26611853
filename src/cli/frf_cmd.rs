//! `cushionopt frf` and `cushionopt compare`.

use super::output::{human, Cell, Column, Format, Table};
use super::stream::{NumericCsv, Output};
use super::{resolve_dof, CliError, FormatArgs, ModelArgs, QuantityArg};
use clap::{Args, ValueEnum};
use cushionopt::error::{Input, InputError, Location};
use cushionopt::model::Model;
use cushionopt::response::frf::{self, Method, Spacing};
use cushionopt::response::Quantity;
use cushionopt::study::frf::{self as study_frf, FrfRequest, FrfStudy};
use cushionopt::study::Scenario;
use serde::Serialize;

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SpacingArg {
    Linear,
    Log,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum MethodArg {
    /// Modal superposition of the complex modes (checked against the direct solve).
    Modal,
    /// LU solve of the dynamic stiffness at every frequency (the reference).
    Direct,
}

/// The frequency band and grid.
#[derive(Args, Debug, Clone)]
pub struct BandArgs {
    /// Lowest frequency, Hz.
    #[arg(long, default_value_t = 0.1)]
    pub fmin: f64,
    /// Highest frequency, Hz.
    #[arg(long, default_value_t = 100.0)]
    pub fmax: f64,
    /// Number of frequencies.
    #[arg(long, default_value_t = 400, allow_hyphen_values = true, value_parser = super::count)]
    pub points: usize,
    /// Spacing of the frequencies.
    #[arg(long, value_enum, default_value_t = SpacingArg::Log)]
    pub spacing: SpacingArg,
}

impl BandArgs {
    pub fn grid(&self) -> Result<Vec<f64>, CliError> {
        let spacing = match self.spacing {
            SpacingArg::Linear => Spacing::Linear,
            SpacingArg::Log => Spacing::Log,
        };
        Ok(frf::frequency_grid(
            self.fmin,
            self.fmax,
            self.points,
            spacing,
        )?)
    }
}

#[derive(Args, Debug)]
pub struct FrfArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Output DOF(s), comma-separated, or `all`.
    #[arg(long, default_value = "head", value_name = "DOF[,DOF…]|all")]
    pub output: String,
    /// Report the ratio output / this DOF (for example `pelvis` for Figure 2 of the paper).
    #[arg(long, value_name = "DOF")]
    pub relative_to: Option<String>,
    /// `ground` (transmissibility) or `force:DOF` (receptance per newton at that DOF).
    #[arg(long, default_value = "ground", value_name = "ground|force:DOF")]
    pub input: String,
    /// Motion reported.
    #[arg(long, value_enum, default_value_t = QuantityArg::Displacement)]
    pub quantity: QuantityArg,
    #[command(flatten)]
    pub band: BandArgs,
    /// Ground input amplitude (`5mm`, `0.005m`, `0.2in`) [default: the model's, 5mm for weerapong2021].
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    pub amplitude: Option<String>,
    /// Evaluation method.
    #[arg(long, value_enum, default_value_t = MethodArg::Modal)]
    pub method: MethodArg,
    /// Also report the largest sample of the grid (the peak reported is always the refined
    /// one, between the samples, as `rank` and `compare` give it).
    #[arg(long)]
    pub grid_peak: bool,
    /// Travel speed (`1m/s`, `3.6km/h`) of a model with wheels: each ground link meets the
    /// ground L/v after the leading wheel, so its input carries e^(−jωL/v), as in `simulate` and
    /// the objectives [default: no delays, every ground link in phase].
    #[arg(long, value_name = "SPEED", allow_hyphen_values = true)]
    pub speed: Option<String>,
    #[command(flatten)]
    pub format: FormatArgs,
}

#[derive(Serialize)]
struct Peak {
    frequency_hz: f64,
    magnitude: f64,
    /// `refined`: the maximum between the samples from exact solves; `grid`: the largest sample.
    method: &'static str,
}

#[derive(Serialize)]
struct ResponseJson {
    output: String,
    relative_to: Option<String>,
    magnitude: Vec<f64>,
    phase_deg: Vec<f64>,
    amplitude: Option<Vec<f64>>,
    peak: Peak,
    #[serde(skip_serializing_if = "Option::is_none")]
    grid_peak: Option<Peak>,
}

#[derive(Serialize)]
struct FrfJson {
    #[serde(flatten)]
    envelope: super::envelope::Envelope,
    model: String,
    cushion: String,
    input: String,
    quantity: &'static str,
    /// The method that ran (`modal`, or `direct` when asked for or fallen back to).
    method: &'static str,
    frequency_hz: Vec<f64>,
    responses: Vec<ResponseJson>,
}

/// The output DOFs of `--output`: at least one.
fn parse_outputs(model: &Model, text: &str) -> Result<Vec<usize>, CliError> {
    let outputs = cushionopt::study::dofs(model, text, Input::Output)?;
    if outputs.is_empty() {
        return Err(InputError::new("no output DOF is given")
            .at(Location::of(Input::Output))
            .hint("give one or more of the model's masses, comma-separated (--output head,pelvis), or all")
            .into());
    }
    Ok(outputs)
}

/// The SI unit of a magnitude from its column suffix (`_m_per_n` → `m/N`; "" for a ratio).
fn magnitude_si(suffix: &str) -> &'static str {
    match suffix {
        "_m_per_n" => "m/N",
        "_m_s_per_n" => "m/s/N",
        "_m_s2_per_n" => "m/s2/N",
        _ => "",
    }
}

/// The CSV form is a [`NumericCsv`], formatted as it is written.
pub fn run(a: &FrfArgs) -> Result<Output, CliError> {
    let scenario = a.model.scenario()?;
    let request = request(a, &scenario.model)?;
    let study = study_frf::frequency_response(&scenario, &request)?;
    for note in &study.notes {
        eprintln!("note: {note}");
    }
    if let Some(reason) = &study.fallback_reason {
        eprintln!("note: computed by the direct solve: {reason}");
    }
    match a.format.format {
        Format::Json => json(a, &scenario, &request, study),
        Format::Csv => {
            let header = header(&request, &study.series);
            // The series move into the table: no copy of the columns.
            let mut columns = vec![study.frequency_hz];
            for s in study.series {
                columns.push(s.magnitude);
                columns.push(s.phase_deg);
                columns.extend(s.amplitude);
            }
            Ok(Output::Csv(NumericCsv::new(header, columns)?))
        }
        Format::Table => Ok(Output::Text(table(a, &scenario, &request, &study))),
    }
}

/// The request the flags describe, each flag checked in the words of the command line.
fn request(a: &FrfArgs, model: &Model) -> Result<FrfRequest, CliError> {
    let drive = study_frf::parse_drive(model, &a.input)?;
    let outputs = parse_outputs(model, &a.output)?;
    let relative_to = a
        .relative_to
        .as_deref()
        .map(|r| resolve_dof(model, r, Input::RelativeTo))
        .transpose()?;
    let amplitude_m = match &a.amplitude {
        None => model.ground_amplitude_m(),
        Some(t) => {
            let v = cushionopt::units::parse_with_unit(t, cushionopt::units::QuantityKind::Length)
                .map_err(|e| e.at(Location::new("--amplitude")))?;
            if v.is_nan() || v <= 0.0 {
                return Err(
                    InputError::new(format!("the amplitude must be positive, got {t}"))
                        .at(Location::new("--amplitude"))
                        .hint("give a length with a unit, for example --amplitude 5mm")
                        .into(),
                );
            }
            v
        }
    };
    Ok(FrfRequest {
        drive,
        outputs,
        relative_to,
        quantity: Quantity::from(a.quantity),
        frequency_hz: a.band.grid()?,
        amplitude_m,
        method: match a.method {
            MethodArg::Modal => Method::Modal,
            MethodArg::Direct => Method::Direct,
        },
        speed_m_s: a
            .speed
            .as_deref()
            .map(super::objective_args::parse_speed_with_unit)
            .transpose()?,
    })
}

/// A series' column stem: the output's id, or `output_over_reference` for a ratio.
fn column(s: &study_frf::FrfSeries) -> String {
    match &s.relative_to_id {
        Some(r) => format!("{}_over_{r}", s.output_id),
        None => s.output_id.clone(),
    }
}

/// The unit suffix of an amplitude column (`m_s2` for m/s2).
fn amplitude_suffix(request: &FrfRequest) -> String {
    request.quantity.unit().replace('/', "_")
}

/// The CSV's column names.
fn header(request: &FrfRequest, series: &[study_frf::FrfSeries]) -> Vec<String> {
    // Ratios (ground input, or one DOF over another) carry no unit; receptances are per newton.
    let magnitude_unit = FrfStudy::magnitude_unit(request);
    let amp_unit = amplitude_suffix(request);
    let mut header = vec!["frequency_hz".to_string()];
    for s in series {
        let c = column(s);
        header.push(format!("{c}_magnitude{magnitude_unit}"));
        header.push(format!("{c}_phase_deg"));
        if s.amplitude.is_some() {
            header.push(format!("{c}_amplitude_{amp_unit}"));
        }
    }
    header
}

/// The JSON document.
fn json(
    a: &FrfArgs,
    scenario: &Scenario,
    request: &FrfRequest,
    study: FrfStudy,
) -> Result<Output, CliError> {
    let quantity = request.quantity;
    let mut inputs = super::envelope::scenario_inputs(&a.model, scenario);
    inputs.insert("input".into(), a.input.clone().into());
    inputs.insert("output".into(), a.output.clone().into());
    inputs.insert("relative_to".into(), a.relative_to.clone().into());
    inputs.insert("quantity".into(), quantity.name().into());
    inputs.insert(
        "band_hz".into(),
        serde_json::json!([a.band.fmin, a.band.fmax]),
    );
    inputs.insert("points".into(), a.band.points.into());
    inputs.insert(
        "spacing".into(),
        format!("{:?}", a.band.spacing).to_lowercase().into(),
    );
    inputs.insert("amplitude_m".into(), request.amplitude_m.into());
    inputs.insert("speed".into(), a.speed.clone().into());
    let magnitude_si = match magnitude_si(FrfStudy::magnitude_unit(request)) {
        "" => "1".to_string(),
        u => u.to_string(),
    };
    let units = super::envelope::units(&[
        ("frequency_hz", "Hz"),
        ("magnitude", magnitude_si.as_str()),
        ("phase_deg", "deg"),
        ("amplitude", quantity.unit()),
        ("peak.frequency_hz", "Hz"),
        ("peak.magnitude", magnitude_si.as_str()),
    ]);
    let doc = FrfJson {
        envelope: super::envelope::Envelope::new("frf", inputs, &units),
        model: scenario.model.id().to_string(),
        cushion: scenario.cushion.id.clone(),
        input: a.input.clone(),
        quantity: quantity.name(),
        method: study.method.name(),
        responses: study
            .series
            .into_iter()
            .map(|s| ResponseJson {
                peak: Peak {
                    frequency_hz: s.peak.frequency_hz,
                    magnitude: s.peak.magnitude,
                    method: "refined",
                },
                grid_peak: a.grid_peak.then_some(Peak {
                    frequency_hz: s.peak.grid.0,
                    magnitude: s.peak.grid.1,
                    method: "grid",
                }),
                output: s.output_id,
                relative_to: s.relative_to_id,
                magnitude: s.magnitude,
                phase_deg: s.phase_deg,
                amplitude: s.amplitude,
            })
            .collect(),
        frequency_hz: study.frequency_hz,
    };
    Ok(Output::Text(
        serde_json::to_string(&doc).map_err(|e| CliError::Failure(e.to_string()))? + "\n",
    ))
}

/// The table: a header naming the model, cushion, input and changes, each series' refined peak
/// in words, and the columns.
fn table(a: &FrfArgs, scenario: &Scenario, request: &FrfRequest, study: &FrfStudy) -> String {
    let (quantity, series) = (request.quantity, &study.series);
    let magnitude_unit = FrfStudy::magnitude_unit(request);
    let amp_unit = amplitude_suffix(request);
    let peak_words = |p: &study_frf::SeriesPeak| {
        let mut t = format!(
            "{} at {} Hz (refined between the grid's samples)",
            human(p.magnitude),
            human(p.frequency_hz)
        );
        if a.grid_peak {
            t.push_str(&format!(
                "; largest sample {} at {} Hz",
                human(p.grid.1),
                human(p.grid.0)
            ));
        }
        t
    };
    let mut columns = vec![Column::number("frequency", "Hz").key()];
    for s in series {
        let c = column(s);
        columns.push(Column::number_keyed(
            &format!("{c}_magnitude{magnitude_unit}"),
            &format!("{c} |H|"),
            magnitude_si(magnitude_unit),
        ));
        columns.push(
            Column::number_keyed(&format!("{c}_phase_deg"), &format!("{c} phase"), "deg")
                .droppable(1),
        );
        if s.amplitude.is_some() {
            columns.push(
                Column::number_keyed(
                    &format!("{c}_amplitude_{amp_unit}"),
                    &format!("{c} amplitude"),
                    quantity.unit(),
                )
                .droppable(2),
            );
        }
    }
    let mut table = Table::new(columns);
    for (i, &f) in study.frequency_hz.iter().enumerate() {
        let mut r: Vec<Cell> = vec![f.into()];
        for s in series {
            r.push(s.magnitude[i].into());
            r.push(s.phase_deg[i].into());
            if let Some(amp) = &s.amplitude {
                r.push(amp[i].into());
            }
        }
        table.push(r);
    }
    let mut text = format!(
        "# model {}, cushion {}, input {}, {}\n",
        scenario.model.id(),
        scenario.cushion.id,
        a.input,
        quantity.name()
    );
    text.push_str(&super::rank_cmd::changes_line(&a.model.set));
    for s in series {
        text.push_str(&format!(
            "# peak of {}: {}\n",
            column(s),
            peak_words(&s.peak)
        ));
    }
    text + &table.render(a.format.wide)
}

#[derive(Args, Debug)]
pub struct CompareArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Output DOF.
    #[arg(long, default_value = "head", value_name = "DOF")]
    pub output: String,
    #[command(flatten)]
    pub band: BandArgs,
    #[command(flatten)]
    pub format: FormatArgs,
}

#[derive(Serialize)]
struct CompareRow {
    id: String,
    name: String,
    stiffness_n_per_m: f64,
    damping_n_s_per_m: f64,
    peak_frequency_hz: f64,
    peak_magnitude: f64,
    phase_at_peak_deg: f64,
}

/// Peak of ground-to-`output` transmissibility for every cushion of the catalogue.
pub fn run_compare(a: &CompareArgs) -> Result<String, CliError> {
    let scenario = a.model.scenario()?;
    let frequency_hz = a.band.grid()?;
    let output = resolve_dof(&scenario.model, &a.output, Input::Output)?;
    let rows: Vec<CompareRow> = study_frf::compare_peaks(&scenario, output, &frequency_hz)?
        .into_iter()
        .map(|p| {
            let c = &scenario.catalog.cushions[p.cushion];
            CompareRow {
                id: c.id.clone(),
                name: c.name.clone(),
                stiffness_n_per_m: c.stiffness_n_per_m,
                damping_n_s_per_m: c.damping_n_s_per_m,
                peak_frequency_hz: p.peak_frequency_hz,
                peak_magnitude: p.peak_magnitude,
                phase_at_peak_deg: p.phase_at_peak_deg,
            }
        })
        .collect();
    let mut table = Table::new(vec![
        Column::text("id"),
        Column::text("name").cut_at(28).droppable(2),
        Column::number_keyed("stiffness_n_per_m", "stiffness", "N/m"),
        Column::number_keyed("damping_n_s_per_m", "damping", "N*s/m"),
        Column::number_keyed("peak_frequency_hz", "peak at", "Hz"),
        Column::number_keyed("peak_magnitude", "peak |H|", ""),
        Column::number_keyed("phase_at_peak_deg", "phase at peak", "deg").droppable(1),
    ]);
    for r in &rows {
        table.push(vec![
            r.id.as_str().into(),
            r.name.as_str().into(),
            r.stiffness_n_per_m.into(),
            r.damping_n_s_per_m.into(),
            r.peak_frequency_hz.into(),
            r.peak_magnitude.into(),
            r.phase_at_peak_deg.into(),
        ]);
    }
    match a.format.format {
        Format::Json => {
            let mut inputs = super::envelope::scenario_inputs(&a.model, &scenario);
            inputs.insert("output".into(), a.output.clone().into());
            inputs.insert("band_hz".into(), serde_json::json!([a.band.fmin, a.band.fmax]));
            inputs.insert("points".into(), a.band.points.into());
            let mut body = serde_json::Map::new();
            body.insert(
                "peaks".into(),
                serde_json::to_value(&rows).map_err(|e| CliError::Failure(e.to_string()))?,
            );
            let mut units = super::envelope::cushion_units();
            units.extend(super::envelope::units(&[
                ("peak_frequency_hz", "Hz"),
                ("peak_magnitude", "1"),
                ("phase_at_peak_deg", "deg"),
            ]));
            Ok(super::envelope::to_line(&super::envelope::document(
                "compare", inputs, &units, body,
            )))
        }
        Format::Csv => Ok(table.csv()),
        Format::Table => Ok(format!(
            "# peak of |{}/ground| transmissibility per cushion, {}–{} Hz ({} points, refined between them)\n{}{}",
            a.output,
            human(a.band.fmin),
            human(a.band.fmax),
            a.band.points,
            super::rank_cmd::changes_line(&a.model.set),
            table.render(a.format.wide)
        )),
    }
}
