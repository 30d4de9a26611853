//! `cushionopt identify`: a cushion's (k, c) from a test — a drop-test record or its published
//! summary, a load–deflection record — printed, and appended to a catalogue with `--append-to`.

use super::envelope;
use super::output::{check_all_finite, Cell, Column, Format, Table};
use super::{CliError, FormatArgs};
use clap::{Args, Subcommand};
use cushionopt::error::{Input, InputError, Location};
use cushionopt::identify::drop::{self, DropMetrics, DropSummary};
use cushionopt::identify::transmissibility::{
    self, Carrier, FitOptions, ShakerRecord, TransmissibilityFit,
};
use cushionopt::identify::{self, load_deflection, CatalogRow, Estimate, Identified, Method};
use cushionopt::units::{parse_quantity_with_unit, QuantityKind};
use cushionopt::STANDARD_GRAVITY_M_S2 as G;
use serde::Serialize;
use serde_json::{json, Map, Value};

#[derive(Args, Debug)]
pub struct IdentifyArgs {
    #[command(subcommand)]
    pub test: Test,
}

// `DropTest` is the standard's name for the test (the subcommand `drop-test`), not a repeat of
// the enum's.
#[allow(clippy::enum_variant_names)]
#[derive(Subcommand, Debug)]
pub enum Test {
    /// The ISO 16840-2 impact damping test: a record (CSV time_s, accel_g or accel_m_s2) or,
    /// with --summary, its published peak impact acceleration and rebound ratio.
    DropTest(DropTestArgs),
    /// A load–deflection (hysteresis) record (CSV deflection_mm or deflection_m, force_n;
    /// loading then unloading): the stiffness at the occupant's load, the sag, the loss.
    LoadDeflection(LoadDeflectionArgs),
    /// A shaker record (CSV time_s, base_z_m_s2, top_z_m_s2): the transmissibility by Welch's
    /// H1 with its coherence, and (k, c) fitted to it — a rigid mass on the cushion (--mass), or
    /// the chair frame and seat pad with the model's occupant above (--in-chair; columns
    /// frame_z_m_s2, seat_z_m_s2 also read).
    Transmissibility(TransmissibilityArgs),
}

/// What the identified cushion is called, and where its row goes.
#[derive(Args, Debug, Clone)]
pub struct RowArgs {
    /// Append the identified cushion to this catalogue (CSV or TOML by extension; created when
    /// missing), with its provenance: method, source file, test mass, date.
    #[arg(long = "append-to", value_name = "FILE")]
    pub append_to: Option<String>,
    /// The new row's id [default: the record's file stem].
    #[arg(long, value_name = "ID")]
    pub id: Option<String>,
    /// The new row's name for people [default: the id].
    #[arg(long, value_name = "NAME")]
    pub name: Option<String>,
    /// The new row's category (foam, air, gel, …).
    #[arg(long, value_name = "CATEGORY")]
    pub category: Option<String>,
    /// The identification date written in the row [default: today, UTC], YYYY-MM-DD.
    #[arg(long, value_name = "YYYY-MM-DD")]
    pub date: Option<String>,
}

#[derive(Args, Debug)]
pub struct DropTestArgs {
    /// The record (CSV: time_s and accel_g or accel_m_s2; proper acceleration, upward
    /// positive, 0 in free fall, 1 g at rest). Not with --summary.
    #[arg(value_name = "FILE")]
    pub file: Option<String>,
    /// The indenter's whole falling mass: `33kg`.
    #[arg(long, value_name = "MASS", allow_hyphen_values = true)]
    pub mass: String,
    /// The indenter's fall before it meets the cushion: `25mm`.
    #[arg(
        long = "drop-height",
        value_name = "HEIGHT",
        allow_hyphen_values = true
    )]
    pub drop_height: String,
    /// Invert a published summary instead of fitting a record: give --peak and --rebound-ratio.
    #[arg(long)]
    pub summary: bool,
    /// With --summary: the peak impact acceleration as the accelerometer reads it (1 g at rest
    /// included): `6.2g` or `61m/s2`. Its last digit sets the rounding the result carries.
    #[arg(long, value_name = "ACCEL", allow_hyphen_values = true)]
    pub peak: Option<String>,
    /// With --summary: the second impact's peak over the first's, both above 1 g: `0.31`.
    #[arg(
        long = "rebound-ratio",
        value_name = "RATIO",
        allow_hyphen_values = true
    )]
    pub rebound_ratio: Option<String>,
    /// With --summary: where the values were published (for the row's provenance).
    #[arg(long, value_name = "TEXT")]
    pub source: Option<String>,
    #[command(flatten)]
    pub row: RowArgs,
    #[command(flatten)]
    pub format: FormatArgs,
}

#[derive(Args, Debug)]
pub struct LoadDeflectionArgs {
    /// The record (CSV: deflection_mm or deflection_m, force_n; loading then unloading).
    #[arg(value_name = "FILE")]
    pub file: String,
    /// The client's body mass (`70kg`): the load is the share of it the model's cushion
    /// carries [default: the model's occupant].
    #[arg(long = "body-mass", value_name = "MASS")]
    pub body_mass: Option<String>,
    /// The model whose static equilibrium gives the cushion's load.
    #[arg(long, default_value = "weerapong2021", value_name = "ID|FILE")]
    pub model: String,
    #[command(flatten)]
    pub row: RowArgs,
    #[command(flatten)]
    pub format: FormatArgs,
}

#[derive(Args, Debug)]
pub struct TransmissibilityArgs {
    /// The record (CSV: time_s, base_z_m_s2 or frame_z_m_s2, top_z_m_s2 or seat_z_m_s2;
    /// vertical accelerations at a fixed sample rate under broadband vibration).
    #[arg(value_name = "FILE")]
    pub file: String,
    /// The rigid mass resting on the cushion (`50kg`). Not with --in-chair.
    #[arg(long, value_name = "MASS", allow_hyphen_values = true)]
    pub mass: Option<String>,
    /// The record is of the chair frame (below the cushion) and the seat pad (on it) with the
    /// occupant seated: the body above the cushion is the model's (--model, --body-mass).
    #[arg(long = "in-chair")]
    pub in_chair: bool,
    /// With --in-chair: the model whose seat and occupant rest on the cushion.
    #[arg(long, default_value = "weerapong2021", value_name = "ID|FILE")]
    pub model: String,
    /// With --in-chair: the client's body mass (`70kg`) [default: the model's occupant].
    #[arg(long = "body-mass", value_name = "MASS")]
    pub body_mass: Option<String>,
    /// Lowest frequency fitted, Hz [default: 0.5, or three bins above 0 Hz].
    #[arg(long, allow_hyphen_values = true)]
    pub fmin: Option<f64>,
    /// Highest frequency fitted, Hz [default: 80, or 80 % of the Nyquist frequency].
    #[arg(long, allow_hyphen_values = true)]
    pub fmax: Option<f64>,
    /// Welch segment length (`8s`) [default: the longest power-of-two segment that leaves at
    /// least 15 half-overlapping segments].
    #[arg(long, value_name = "DURATION", allow_hyphen_values = true)]
    pub segment: Option<String>,
    /// The least coherence γ² of a fitted bin.
    #[arg(
        long = "min-coherence",
        default_value_t = 0.9,
        allow_hyphen_values = true
    )]
    pub min_coherence: f64,
    #[command(flatten)]
    pub row: RowArgs,
    #[command(flatten)]
    pub format: FormatArgs,
}

pub fn run(a: &IdentifyArgs) -> Result<String, CliError> {
    match &a.test {
        Test::DropTest(d) if d.summary => run_summary(d),
        Test::DropTest(d) => run_drop(d),
        Test::LoadDeflection(l) => run_load_deflection(l),
        Test::Transmissibility(t) => run_transmissibility(t),
    }
}

fn quantity(
    text: &str,
    kind: QuantityKind,
    input: Input,
) -> Result<cushionopt::units::Given, CliError> {
    parse_quantity_with_unit(text, kind).map_err(|e| e.at(Location::given(input, text)).into())
}

/// The half-width of a number's last written digit (`6.2` → 0.05, `31` → 0.5).
fn last_digit_half_width(number: &str) -> f64 {
    let mantissa = number.split(['e', 'E']).next().unwrap_or(number);
    let exp: i32 = number
        .split_once(['e', 'E'])
        .and_then(|(_, e)| e.parse().ok())
        .unwrap_or(0);
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    0.5 * 10f64.powi(exp - decimals)
}

fn today() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    identify::date_of_unix_seconds(secs)
}

fn row_date(row: &RowArgs) -> Result<String, CliError> {
    match &row.date {
        None => Ok(today()),
        Some(d) => {
            let ok = d.len() == 10
                && d.chars().enumerate().all(|(i, c)| {
                    if i == 4 || i == 7 {
                        c == '-'
                    } else {
                        c.is_ascii_digit()
                    }
                });
            if ok {
                Ok(d.clone())
            } else {
                Err(InputError::new(format!("`{d}` is not a date YYYY-MM-DD"))
                    .at(Location::new("--date"))
                    .hint("write the date as 2026-12-17")
                    .into())
            }
        }
    }
}

fn stem(path: &str) -> String {
    std::path::Path::new(path)
        .file_stem()
        .map_or("identified".into(), |s| s.to_string_lossy().to_string())
}

/// The identified cushion's catalogue row: `--id`, `--name`, `--category` and `--date` as
/// given (id and name `default_id` when not), the pair (k, c) and its provenance.
fn catalog_row(
    row: &RowArgs,
    default_id: String,
    (k, c): (f64, f64),
    method: Method,
    source: String,
    test_mass_kg: f64,
) -> Result<CatalogRow, CliError> {
    Ok(CatalogRow {
        id: row.id.clone().unwrap_or_else(|| default_id.clone()),
        name: row.name.clone().or(row.id.clone()).unwrap_or(default_id),
        category: row.category.clone(),
        stiffness_n_per_m: k,
        damping_n_s_per_m: c,
        method,
        source,
        test_mass_kg,
        date: row_date(row)?,
    })
}

/// Appends the row to `--append-to` (whole file or nothing), when given.
fn append(row_args: &RowArgs, row: &CatalogRow) -> Result<(), CliError> {
    let Some(path) = &row_args.append_to else {
        return Ok(());
    };
    let existing = if std::path::Path::new(path).exists() {
        Some(super::files::read_input(path, "catalogue", "--append-to")?)
    } else {
        None
    };
    let toml = path.to_ascii_lowercase().ends_with(".toml");
    let csv = path.to_ascii_lowercase().ends_with(".csv");
    if !toml && !csv {
        return Err(
            InputError::new(format!("`{path}` is neither .csv nor .toml"))
                .at(Location::of(Input::AppendTo))
                .hint("give a catalogue file ending in .csv or .toml")
                .into(),
        );
    }
    let text = if toml {
        row.append_toml(existing.as_deref(), path)?
    } else {
        row.append_csv(existing.as_deref(), path)?
    };
    super::files::write_whole(path, &text, "--append-to")?;
    eprintln!("appended `{}` to {path}", row.id);
    Ok(())
}

/// `identify`'s document: the inputs as given around the identification
/// ([`Identified`], typed in the library with the unit of each field).
fn identify_document<F: Serialize>(
    inputs: Map<String, Value>,
    body: &Identified<F>,
) -> Result<String, CliError> {
    let units = envelope::units(&body.units());
    envelope::typed_document("identify", inputs, &units, body)
        .map(|doc| envelope::to_line(&doc))
        .map_err(|e| CliError::Failure(e.to_string()))
}

/// The identified pair as a table: one row, intervals beside the values.
fn pair_table(
    k: &Estimate,
    c: &Estimate,
    fn_hz: f64,
    zeta: f64,
    extra: &[(&str, &str, f64)],
) -> Table {
    let mut columns = vec![
        Column::number_keyed("stiffness_n_per_m", "k", "N/m"),
        Column::number_keyed("stiffness_low_n_per_m", "k 95% from", "N/m"),
        Column::number_keyed("stiffness_high_n_per_m", "k 95% to", "N/m"),
        Column::number_keyed("damping_n_s_per_m", "c", "N*s/m"),
        Column::number_keyed("damping_low_n_s_per_m", "c 95% from", "N*s/m"),
        Column::number_keyed("damping_high_n_s_per_m", "c 95% to", "N*s/m"),
        Column::number_keyed("natural_frequency_hz", "f_n", "Hz"),
        Column::number_keyed("damping_ratio", "ζ", ""),
    ];
    let mut row: Vec<Cell> = vec![
        k.value.into(),
        k.low.into(),
        k.high.into(),
        c.value.into(),
        c.low.into(),
        c.high.into(),
        fn_hz.into(),
        zeta.into(),
    ];
    for (key, label, v) in extra {
        let (label, si) = label.split_once('|').unwrap_or((label, ""));
        columns.push(Column::number_keyed(key, label, si).droppable(2));
        row.push((*v).into());
    }
    let mut t = Table::new(columns);
    t.push(row);
    t
}

fn run_drop(a: &DropTestArgs) -> Result<String, CliError> {
    let Some(path) = &a.file else {
        return Err(InputError::new("`identify drop-test` needs a record, or --summary")
            .at(Location::new("FILE"))
            .hint("give the record's CSV file (time_s, accel_g), or --summary with --peak and --rebound-ratio")
            .into());
    };
    if a.peak.is_some() || a.rebound_ratio.is_some() {
        return Err(InputError::new("--peak and --rebound-ratio go with --summary")
            .at(Location::new("--summary"))
            .hint("fit the record alone, or give --summary (and no record) to invert the published values")
            .into());
    }
    let mass = quantity(&a.mass, QuantityKind::Mass, Input::TestMass)?;
    let height = quantity(&a.drop_height, QuantityKind::Length, Input::DropHeight)?;
    let text = super::files::read_input(path, "drop-test record", "FILE")?;
    let record = identify::read_drop_record(&text, path)?;
    let fit = drop::fit(&record, mass.si, height.si)?;
    let k = fit.stiffness_n_per_m;
    let c = fit.damping_n_s_per_m;
    let mut numbers = vec![
        k.value,
        k.low,
        k.high,
        c.value,
        c.low,
        c.high,
        fit.residual_rms_m_s2,
        fit.natural_frequency_hz,
        fit.damping_ratio,
        fit.impact_time_s,
    ];
    numbers.push(fit.metrics.peak_impact_m_s2);
    check_all_finite(&numbers, "the identified cushion")?;
    for f in &fit.linearity.findings {
        eprintln!("warning: {f}");
    }
    if fit.linearity.amplitude_dependent() {
        eprintln!(
            "warning: the cushion is not linear over this test's amplitudes: (k, c) is an equivalent linear cushion at this load ({} kg from {}), not a property of the cushion",
            mass.echo(),
            height.echo()
        );
    }
    let row = catalog_row(
        &a.row,
        stem(path),
        (k.value, c.value),
        Method::DropTest,
        path.clone(),
        mass.si,
    )?;
    let out = match a.format.format {
        Format::Json => {
            let mut inputs = Map::new();
            inputs.insert("file".into(), json!(path));
            inputs.insert("test_mass_kg".into(), json!(mass.si));
            inputs.insert("drop_height_m".into(), json!(height.si));
            inputs.insert("append_to".into(), json!(a.row.append_to));
            identify_document(inputs, &Identified::new(&row, &fit))?
        }
        Format::Csv => pair_table(
            &k,
            &c,
            fit.natural_frequency_hz,
            fit.damping_ratio,
            &drop_extra(&fit.metrics, fit.residual_rms_m_s2),
        )
        .csv(),
        Format::Table => {
            let mut s = format!(
                "# drop test {}: {} from {}; impact at {} s; {} iterations\n",
                super::output::escape_controls(path),
                mass.echo(),
                height.echo(),
                cushionopt::units::significant(fit.impact_time_s, 6),
                fit.iterations
            );
            s.push_str(
                &pair_table(
                    &k,
                    &c,
                    fit.natural_frequency_hz,
                    fit.damping_ratio,
                    &drop_extra(&fit.metrics, fit.residual_rms_m_s2),
                )
                .render(a.format.wide),
            );
            s.push_str(&metrics_lines(&fit.metrics, Some(&fit.model_metrics)));
            s.push_str(&format!(
                "# residual {} m/s² r.m.s., the record's noise {} m/s²; intervals are 95 % (Gauss–Newton at the optimum)\n",
                cushionopt::units::significant(fit.residual_rms_m_s2, 3),
                cushionopt::units::significant(fit.noise_rms_m_s2, 3)
            ));
            if fit.linearity.amplitude_dependent() {
                s.push_str("# amplitude-dependent: an equivalent linear cushion at this load, not a property of the cushion\n");
            }
            s
        }
    };
    append(&a.row, &row)?;
    Ok(out)
}

fn drop_extra(m: &DropMetrics, residual: f64) -> Vec<(&'static str, &'static str, f64)> {
    vec![
        ("peak_impact_m_s2", "peak|m/s2", m.peak_impact_m_s2),
        (
            "rebound_ratio",
            "rebound ratio|",
            m.rebound_ratio.unwrap_or(f64::NAN),
        ),
        (
            "rebounds_above_10_percent",
            "rebounds >10%|",
            m.rebounds_above_10_percent as f64,
        ),
        ("residual_rms_m_s2", "residual|m/s2", residual),
    ]
    .into_iter()
    .filter(|x| x.2.is_finite())
    .collect()
}

fn metrics_lines(m: &DropMetrics, model: Option<&DropMetrics>) -> String {
    let ratio =
        |r: Option<f64>| r.map_or("none (no second impact)".to_string(), |r| format!("{r:.3}"));
    let mut s = format!(
        "# ISO 16840-2 metrics: peak impact {:.3} g at {:.4} s, rebound ratio {}, rebounds above 10 %: {}\n",
        m.peak_impact_m_s2 / G,
        m.peak_time_s,
        ratio(m.rebound_ratio),
        m.rebounds_above_10_percent
    );
    if let Some(f) = model {
        s.push_str(&format!(
            "# the fitted model's: peak impact {:.3} g, rebound ratio {}, rebounds above 10 %: {}\n",
            f.peak_impact_m_s2 / G,
            ratio(f.rebound_ratio),
            f.rebounds_above_10_percent
        ));
    }
    s
}

fn run_summary(a: &DropTestArgs) -> Result<String, CliError> {
    if a.file.is_some() {
        return Err(InputError::new("--summary inverts published values, not a record")
            .at(Location::new("--summary"))
            .hint("drop the record to invert --peak and --rebound-ratio, or drop --summary to fit the record")
            .into());
    }
    let (Some(peak_text), Some(ratio_text)) = (&a.peak, &a.rebound_ratio) else {
        return Err(InputError::new("--summary needs --peak and --rebound-ratio")
            .at(Location::new("--summary"))
            .hint("give the published peak impact acceleration (--peak 6.2g) and rebound ratio (--rebound-ratio 0.31)")
            .into());
    };
    let mass = quantity(&a.mass, QuantityKind::Mass, Input::TestMass)?;
    let height = quantity(&a.drop_height, QuantityKind::Length, Input::DropHeight)?;
    let peak = quantity(
        peak_text,
        QuantityKind::Acceleration,
        Input::PeakAcceleration,
    )?;
    let ratio: f64 = ratio_text.trim().parse().map_err(|_| {
        CliError::from(
            InputError::new(format!("`{ratio_text}` is not a number"))
                .at(Location::of(Input::ReboundRatio))
                .hint("give the ratio as a plain number between 0 and 1, for example 0.31"),
        )
    })?;
    let summary = DropSummary {
        peak_impact_m_s2: peak.si,
        rebound_ratio: ratio,
        peak_resolution_m_s2: last_digit_half_width(&peak.number) * peak.factor,
        ratio_resolution: last_digit_half_width(ratio_text.trim()),
    };
    let fit = drop::invert_summary(&summary, mass.si, height.si)?;
    let k = fit.stiffness_n_per_m;
    let c = fit.damping_n_s_per_m;
    check_all_finite(
        &[
            k.value,
            k.low,
            k.high,
            c.value,
            c.low,
            c.high,
            fit.natural_frequency_hz,
            fit.damping_ratio,
        ],
        "the identified cushion",
    )?;
    let source = a
        .source
        .clone()
        .unwrap_or_else(|| "published summary".into());
    let row = catalog_row(
        &a.row,
        "identified".into(),
        (k.value, c.value),
        Method::DropTestSummary,
        source.clone(),
        mass.si,
    )?;
    let out = match a.format.format {
        Format::Json => {
            let mut inputs = Map::new();
            inputs.insert("peak_impact_m_s2".into(), json!(peak.si));
            inputs.insert("rebound_ratio".into(), json!(ratio));
            inputs.insert("test_mass_kg".into(), json!(mass.si));
            inputs.insert("drop_height_m".into(), json!(height.si));
            inputs.insert("source".into(), json!(source));
            inputs.insert("append_to".into(), json!(a.row.append_to));
            identify_document(inputs, &Identified::new(&row, &fit))?
        }
        Format::Csv => pair_table(&k, &c, fit.natural_frequency_hz, fit.damping_ratio, &[]).csv(),
        Format::Table => {
            let mut s = format!(
                "# drop-test summary ({}): peak {} and rebound ratio {}, {} from {}\n",
                super::output::escape_controls(&source),
                peak.echo(),
                ratio_text.trim(),
                mass.echo(),
                height.echo()
            );
            s.push_str(
                &pair_table(&k, &c, fit.natural_frequency_hz, fit.damping_ratio, &[])
                    .render(a.format.wide),
            );
            s.push_str(
                &metrics_lines(&fit.metrics, None)
                    .replace("# ISO 16840-2 metrics", "# the identified model reproduces"),
            );
            for line in drop::SUMMARY_ASSUMPTIONS {
                s.push_str(&format!("# assumed: {line}\n"));
            }
            s
        }
    };
    append(&a.row, &row)?;
    Ok(out)
}

/// The model `--model` names, scaled to `--body-mass` when given: the occupant a test's load
/// or an in-chair record is worked out for.
fn described_model(
    model: &str,
    body_mass: &Option<String>,
) -> Result<cushionopt::model::Model, CliError> {
    super::ModelArgs {
        model: model.to_string(),
        cushion: None,
        catalog: None,
        set: Vec::new(),
        body_mass: body_mass.clone(),
        body_scaling: None,
        merged_body: None,
    }
    .base_model()
}

fn run_load_deflection(a: &LoadDeflectionArgs) -> Result<String, CliError> {
    let model = described_model(&a.model, &a.body_mass)?;
    let load = load_deflection::cushion_static_load_n(&model)?;
    let text = super::files::read_input(&a.file, "load–deflection record", "FILE")?;
    let record = load_deflection::read(&text, &a.file)?;
    let fit = load_deflection::fit(&record, load)?;
    let k = fit.stiffness_n_per_m;
    let c = Estimate {
        value: fit.equivalent_damping_n_s_per_m,
        low: f64::NAN,
        high: f64::NAN,
    };
    check_all_finite(
        &[
            k.value,
            k.low,
            k.high,
            c.value,
            fit.sag_m,
            fit.hysteresis_loss,
            fit.loss_j,
        ],
        "the identified cushion",
    )?;
    if k.value <= 0.0 {
        return Err(InputError::new(format!(
            "the loading curve falls at the occupant's load ({:.0} N): no stiffness",
            load
        ))
        .at(Location::new(&a.file))
        .hint("check the record's force column and its sign")
        .into());
    }
    let row = catalog_row(
        &a.row,
        stem(&a.file),
        (k.value, c.value),
        Method::LoadDeflection,
        a.file.clone(),
        fit.load_mass_kg,
    )?;
    let occupant = model.occupant_mass_kg();
    let out = match a.format.format {
        Format::Json => {
            let mut inputs = Map::new();
            inputs.insert("file".into(), json!(a.file));
            inputs.insert("model".into(), json!(model.id()));
            inputs.insert("occupant_mass_kg".into(), json!(occupant));
            inputs.insert("append_to".into(), json!(a.row.append_to));
            identify_document(inputs, &Identified::new(&row, &fit))?
        }
        Format::Csv | Format::Table => {
            let mut t = Table::new(vec![
                Column::number_keyed("load_n", "load", "N"),
                Column::number_keyed("stiffness_n_per_m", "k", "N/m"),
                Column::number_keyed("stiffness_low_n_per_m", "k 95% from", "N/m"),
                Column::number_keyed("stiffness_high_n_per_m", "k 95% to", "N/m"),
                Column::number_keyed("sag_m", "sag", "m"),
                Column::number_keyed("hysteresis_loss", "loss", ""),
                Column::number_keyed("equivalent_damping_n_s_per_m", "c equiv.", "N*s/m"),
                Column::number_keyed("natural_frequency_hz", "f_n", "Hz").droppable(2),
                Column::number_keyed("secant_stiffness_n_per_m", "k secant", "N/m").droppable(3),
            ]);
            t.push(vec![
                fit.load_n.into(),
                k.value.into(),
                k.low.into(),
                k.high.into(),
                fit.sag_m.into(),
                fit.hysteresis_loss.into(),
                fit.equivalent_damping_n_s_per_m.into(),
                fit.natural_frequency_hz.into(),
                fit.secant_stiffness_n_per_m.into(),
            ]);
            if a.format.format == Format::Csv {
                t.csv()
            } else {
                let mut s = format!(
                    "# load–deflection {}: the cushion carries {:.0} N in {} (occupant {} kg)\n",
                    super::output::escape_controls(&a.file),
                    fit.load_n,
                    model.id(),
                    occupant.map_or("?".into(), |m| format!("{m:.1}"))
                );
                s.push_str(&t.render(a.format.wide));
                s.push_str(&format!(
                    "# k is the loading curve's slope at the load (a line through the samples within 15 % of it); the sag is where loading reaches it\n\
                     # hysteresis: {:.3} J lost of {:.3} J put in ({:.1} %); loss factor {:.3}\n\
                     # c equiv. is not measured: a quasi-static test has no viscous damping; it is the viscous c losing as much per cycle at {:.2} Hz\n",
                    fit.loss_j,
                    fit.loading_energy_j,
                    100.0 * fit.hysteresis_loss,
                    fit.loss_factor,
                    fit.natural_frequency_hz
                ));
                s
            }
        }
    };
    append(&a.row, &row)?;
    Ok(out)
}

fn run_transmissibility(a: &TransmissibilityArgs) -> Result<String, CliError> {
    let (carrier, mass_echo, method) = shaker_carrier(a)?;
    let text = super::files::read_input(&a.file, "shaker record", "FILE")?;
    let record = identify::read_shaker_record(&text, &a.file)?;
    let options = FitOptions {
        segment_len: segment_samples(&a.segment, &record)?,
        band_hz: fitted_band(a.fmin, a.fmax)?,
        min_coherence: a.min_coherence,
    };
    let fit = transmissibility::fit(&record, &carrier, &options)?;
    check_shaker_fit(&fit)?;
    let row = catalog_row(
        &a.row,
        stem(&a.file),
        (fit.stiffness_n_per_m.value, fit.damping_n_s_per_m.value),
        method,
        a.file.clone(),
        fit.test_mass_kg,
    )?;
    let out = match a.format.format {
        Format::Json => identify_document(shaker_inputs(a, &fit), &Identified::new(&row, &fit))?,
        Format::Csv => shaker_pair_table(&fit).csv(),
        Format::Table => shaker_table_text(a, &fit, &mass_echo, record.times_s.len()),
    };
    append(&a.row, &row)?;
    Ok(out)
}

/// What rests on the cushion in a shaker test (a rigid mass on a rig, or the model's occupant in
/// the chair), in words, and the method it makes.
fn shaker_carrier(a: &TransmissibilityArgs) -> Result<(Carrier, String, Method), CliError> {
    match (&a.mass, a.in_chair) {
        (Some(_), true) => Err(InputError::new("--mass and --in-chair are two different tests")
            .at(Location::of(Input::TestMass))
            .hint("give --mass for a rigid mass on the cushion on a rig, or --in-chair for a seat-pad record with the occupant seated")
            .into()),
        (None, false) => Err(InputError::new("`identify transmissibility` needs --mass or --in-chair")
            .at(Location::of(Input::TestMass))
            .hint("give the rigid mass on the cushion (--mass 50kg), or --in-chair for a chair-frame and seat-pad record")
            .into()),
        (Some(m), false) => {
            let mass = quantity(m, QuantityKind::Mass, Input::TestMass)?;
            Ok((
                Carrier::mass(mass.si)?,
                format!("a rigid {} on the cushion", mass.echo()),
                Method::Transmissibility,
            ))
        }
        (None, true) => {
            let model = described_model(&a.model, &a.body_mass)?;
            let carrier = Carrier::in_chair(&model)?;
            let echo = format!(
                "in the chair, {} above the cushion ({:.1} kg on it)",
                model.id(),
                carrier.test_mass_kg
            );
            Ok((carrier, echo, Method::SeatPad))
        }
    }
}

/// The Welch segment `--segment` asks for, in samples of the record (None: the default).
fn segment_samples(
    segment: &Option<String>,
    record: &ShakerRecord,
) -> Result<Option<usize>, CliError> {
    let Some(t) = segment else {
        return Ok(None);
    };
    let d = quantity(t, QuantityKind::Duration, Input::Segment)?;
    let n = record.times_s.len();
    let fs = if n > 1 {
        (n - 1) as f64 / (record.times_s[n - 1] - record.times_s[0])
    } else {
        0.0
    };
    let len = (d.si * fs).round();
    if !(len.is_finite() && len >= 1.0 && len <= n as f64) {
        return Err(InputError::new(format!(
            "a segment of {} is not within the record ({} samples)",
            d.echo(),
            n
        ))
        .at(Location::of(Input::Segment))
        .hint("give a segment a few times shorter than the record, for example 8s")
        .into());
    }
    Ok(Some(len as usize))
}

/// The band `--fmin` and `--fmax` ask for, Hz: both or neither (None: the default).
fn fitted_band(fmin: Option<f64>, fmax: Option<f64>) -> Result<Option<(f64, f64)>, CliError> {
    let (lo, hi) = match (fmin, fmax) {
        (None, None) => return Ok(None),
        (lo, hi) => (lo.unwrap_or(f64::NAN), hi.unwrap_or(f64::NAN)),
    };
    if lo.is_nan() || hi.is_nan() {
        return Err(InputError::new("give both ends of the band")
            .at(Location::of(if lo.is_nan() {
                Input::BandMin
            } else {
                Input::BandMax
            }))
            .hint("give --fmin and --fmax together (for example --fmin 1 --fmax 40), or neither for the default")
            .into());
    }
    Ok(Some((lo, hi)))
}

/// Refuses a shaker fit with a value that is not finite; warns of its findings and when one
/// linear cushion does not explain the record.
fn check_shaker_fit(fit: &TransmissibilityFit) -> Result<(), CliError> {
    let (k, c) = (fit.stiffness_n_per_m, fit.damping_n_s_per_m);
    let sp = &fit.spectra;
    let mut numbers = vec![
        k.value,
        k.low,
        k.high,
        c.value,
        c.low,
        c.high,
        fit.natural_frequency_hz,
        fit.damping_ratio,
        fit.residual_rms,
        fit.residual_over_noise,
    ];
    numbers.extend(sp.h1.iter().flat_map(|h| [h.re, h.im]));
    numbers.extend(&sp.coherence);
    check_all_finite(&numbers, "the identified cushion")?;
    for f in &fit.findings {
        eprintln!("warning: {f}");
    }
    if fit.amplitude_dependent() {
        eprintln!(
            "warning: one linear cushion does not explain this record: (k, c) is an equivalent linear cushion at this load and this vibration level, not a property of the cushion"
        );
    }
    Ok(())
}

/// The shaker document's inputs: the record, the test's flags as given and the test mass.
fn shaker_inputs(a: &TransmissibilityArgs, fit: &TransmissibilityFit) -> Map<String, Value> {
    let mut inputs = Map::new();
    inputs.insert("file".into(), json!(a.file));
    inputs.insert("in_chair".into(), json!(a.in_chair));
    if a.in_chair {
        inputs.insert("model".into(), json!(a.model));
        inputs.insert("body_mass".into(), json!(a.body_mass));
    }
    inputs.insert("test_mass_kg".into(), json!(fit.test_mass_kg));
    inputs.insert("fmin_hz".into(), json!(a.fmin));
    inputs.insert("fmax_hz".into(), json!(a.fmax));
    inputs.insert("segment".into(), json!(a.segment));
    inputs.insert("min_coherence".into(), json!(a.min_coherence));
    inputs.insert("append_to".into(), json!(a.row.append_to));
    inputs
}

/// The shaker fit's pair as a table, with the misfit over the noise and the bins fitted.
fn shaker_pair_table(fit: &TransmissibilityFit) -> Table {
    let extra = [
        (
            "residual_over_noise",
            "residual/noise|",
            fit.residual_over_noise,
        ),
        ("bins_used", "bins|", fit.bins_used as f64),
    ];
    pair_table(
        &fit.stiffness_n_per_m,
        &fit.damping_n_s_per_m,
        fit.natural_frequency_hz,
        fit.damping_ratio,
        &extra,
    )
}

/// `identify transmissibility`'s table: the test, the pair, the estimate (segments, resolution,
/// bins fitted) and the misfit.
fn shaker_table_text(
    a: &TransmissibilityArgs,
    fit: &TransmissibilityFit,
    mass_echo: &str,
    samples: usize,
) -> String {
    let s = cushionopt::units::significant;
    let sp = &fit.spectra;
    let mut out = format!(
        "# transmissibility {}: {}; {} samples at {} Hz\n",
        super::output::escape_controls(&a.file),
        mass_echo,
        samples,
        s(sp.sample_rate_hz, 6)
    );
    out.push_str(&shaker_pair_table(fit).render(a.format.wide));
    out.push_str(&format!(
        "# Welch H1: {} Hann segments of {} s overlapping by half, {} Hz a bin; fitted {} of the {} bins in {}–{} Hz with coherence ≥ {}\n",
        sp.segments,
        s(sp.segment_len as f64 / sp.sample_rate_hz, 4),
        s(fit.resolution_hz(), 3),
        fit.bins_used,
        fit.bins_in_band,
        s(fit.band_hz.0, 3),
        s(fit.band_hz.1, 3),
        a.min_coherence
    ));
    out.push_str(&format!(
        "# residual |H1 − T| {} r.m.s.; {} times the scatter the coherence predicts; f_n and ζ at {} kg; intervals are 95 % (weighted least squares, neighbouring bins' correlation included)\n",
        s(fit.residual_rms, 3),
        s(fit.residual_over_noise, 3),
        s(fit.test_mass_kg, 4)
    ));
    if fit.amplitude_dependent() {
        out.push_str("# amplitude-dependent: an equivalent linear cushion at this load and vibration level, not a property of the cushion\n");
    }
    out
}
