//! `cushionopt simulate`: the time response to a ground profile travelled at a speed.

use super::output::{self, human, Format};
use super::stream::{NumericCsv, Output};
use super::{CliError, FormatArgs, ModelArgs, QuantityArg};
use clap::{Args, ValueEnum};
use cushionopt::error::Input;
use cushionopt::error::{InputError, Location};
use cushionopt::exposure::Exposure;
use cushionopt::load::profile::{parse_segment, Segment};
use cushionopt::model::Model;
use cushionopt::present::text::{contact_lines, wrap_comment};
use cushionopt::response::time::InitialState;
use cushionopt::response::Quantity;
use cushionopt::study::simulate::{
    acceleration_exposure, contact_warnings, simulate, Contact, Contacts, ContactsReport,
    SimulateOptions, TimeResponse,
};
use cushionopt::study::Scenario;
use serde::Serialize;

const PROFILE_HELP: &str = "Profile segment, repeatable, laid in order along the path:
  flat:LENGTH                 level ground (flat:2m)
  iso8608:CLASS:LENGTH        random ISO 8608 road of class A..H (iso8608:C:100m; see --seed)
  bump:HEIGHT:LENGTH          smooth raised bump (a door threshold: bump:13mm:60mm)
  step:HEIGHT                 change of level (step:-50mm a curb drop, step:20mm a step up)
  gaps:WIDTH:SPACING:LENGTH   gaps (slats, joints, cracks) of a width every SPACING (gaps:10mm:100mm:3m)
  file:PATH                   measured profile, CSV with columns x_m,z_m, x increasing";

/// The options that say what is simulated (shared with `plot time`, which has its own --speed).
#[derive(Args, Debug, Clone)]
pub struct ProfileArgs {
    #[arg(long = "profile", value_name = "SPEC", required = true, allow_hyphen_values = true, long_help = PROFILE_HELP)]
    pub profile: Vec<String>,
    /// Seed of the ISO 8608 realisations: the same seed gives the same road on every machine.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Sample rate, Hz [default: at least 20× the top of the 0.5–80 Hz band and 10 samples
    /// across the shortest profile feature, rounded up to 1, 2 or 5 × 10^k: 2000 Hz unless a
    /// short feature at speed needs more]. Below 8× the band top or 4 samples across the
    /// shortest feature it is refused, with the rate that would do.
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub sample_rate: Option<f64>,
    /// Initial state instead of rest in static equilibrium: CSV with columns
    /// dof,displacement_m,velocity_m_s (from the static equilibrium; DOFs not listed start at rest).
    #[arg(long, value_name = "FILE")]
    pub initial: Option<String>,
}

#[derive(Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Travel speed, with its unit (`1m/s`, `3.6km/h`).
    #[arg(
        long,
        value_name = "SPEED",
        required = true,
        allow_hyphen_values = true
    )]
    pub speed: String,
    /// Output DOF(s), comma-separated, or `all`; add `ground` for the CSV columns of the ground
    /// under each ground link (JSON always carries them), and `contacts` for the series of the
    /// cushion's compression and each ground link's contact force (CSV columns and JSON arrays;
    /// their peaks are always reported).
    #[arg(long, default_value = "head", value_name = "DOF[,DOF…]|all")]
    pub output: String,
    /// Motion reported (absolute, in SI).
    #[arg(long, value_enum, default_value_t = QuantityArg::Acceleration)]
    pub quantity: QuantityArg,
    /// The tyres and the cushion: `linear` as the seed model has them (they pull as well as
    /// push; a warning says where a tyre would pull), or `unilateral` (they only push: a wheel
    /// leaves the ground, the seat leaves the cushion, integrated exactly piece by piece between
    /// the switches; the report says when each contact was released).
    #[arg(long, value_enum, default_value_t = ContactArg::Linear)]
    pub contact: ContactArg,
    #[command(flatten)]
    pub format: FormatArgs,
}

/// `--contact`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ContactArg {
    Linear,
    Unilateral,
}

impl ContactArg {
    fn contact(self) -> Contact {
        match self {
            ContactArg::Linear => Contact::Linear,
            ContactArg::Unilateral => Contact::Unilateral,
        }
    }
}

/// Reads `dof,displacement_m,velocity_m_s`; DOFs not named start at rest.
pub fn read_initial(model: &Model, path: &str) -> Result<InitialState, CliError> {
    // Bounded, regular files only: a FIFO or a device is refused before any read.
    let text = super::files::read_input(path, "the initial-state file", "--initial")?;
    let n = model.masses().len();
    let mut state = InitialState::rest(n);
    let form = "the file needs a header `dof,displacement_m,velocity_m_s` and one row per DOF (m, m/s from the static equilibrium)";
    let mut rows = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let Some((hl, header)) = rows.next() else {
        return Err(InputError::new("the initial-state file is empty")
            .at(Location::new(path))
            .hint(form)
            .into());
    };
    let names: Vec<&str> = header.split(',').map(|c| c.trim()).collect();
    let col = |c: &str| names.iter().position(|n| *n == c);
    let (Some(dc), Some(yc), vc) = (col("dof"), col("displacement_m"), col("velocity_m_s")) else {
        return Err(InputError::new(format!(
            "the header `{header}` does not name the columns dof and displacement_m"
        ))
        .at(Location::new(path).line(hl))
        .hint(form)
        .into());
    };
    let mut seen = vec![false; n];
    for (line, row) in rows {
        let cells: Vec<&str> = row.split(',').map(|c| c.trim()).collect();
        let dof = cells.get(dc).copied().unwrap_or("");
        let i = model.mass_index(dof).ok_or_else(|| {
            CliError::from(
                InputError::new(format!("`{dof}` is not a DOF of model {}", model.id()))
                    .at(Location::new(path).line(line).field("dof"))
                    .hint(format!(
                        "the DOFs are the model's masses: {}",
                        cushionopt::error::shortlist(dof, model.dof_ids())
                    )),
            )
        })?;
        if seen[i] {
            return Err(InputError::new(format!("DOF `{dof}` is given twice"))
                .at(Location::new(path).line(line).field("dof"))
                .hint("give each DOF one row")
                .into());
        }
        seen[i] = true;
        let number = |c: Option<usize>, name: &str| -> Result<f64, CliError> {
            let Some(c) = c else { return Ok(0.0) };
            let t = cells.get(c).copied().unwrap_or("");
            match t.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(
                    InputError::new(format!("{name} = `{t}` is not a finite number"))
                        .at(Location::new(path).line(line).field(name))
                        .hint(form)
                        .into(),
                ),
            }
        };
        state.displacement_m[i] = number(Some(yc), "displacement_m")?;
        state.velocity_m_s[i] = number(vc, "velocity_m_s")?;
    }
    Ok(state)
}

/// Loads the model and runs the simulation (shared with `plot time`).
pub fn run_simulation(
    model_args: &ModelArgs,
    profile: &ProfileArgs,
    speed_text: &str,
    output: &str,
    quantity: Quantity,
) -> Result<(Scenario, TimeResponse), CliError> {
    run_simulation_with(
        model_args,
        profile,
        speed_text,
        output,
        quantity,
        false,
        Contact::Linear,
    )
}

/// [`run_simulation`], with the contacts (cushion compression, tyre forces) when `contacts`.
fn run_simulation_with(
    model_args: &ModelArgs,
    profile: &ProfileArgs,
    speed_text: &str,
    output: &str,
    quantity: Quantity,
    contacts: bool,
    contact: Contact,
) -> Result<(Scenario, TimeResponse), CliError> {
    let loaded = model_args.scenario()?;
    let model = &loaded.model;
    let speed = super::objective_args::parse_speed_with_unit(speed_text)?;
    let outputs = cushionopt::study::dofs(model, output, Input::Output)?;
    let segments: Vec<Segment> = profile
        .profile
        .iter()
        .enumerate()
        .map(|(i, s)| {
            // The bounded, regular-file-only reader of every other input file.
            parse_segment(s, i, |p| {
                super::files::read_input_text(p)
                    .map_err(|(reason, _)| std::io::Error::other(reason))
            })
            .map_err(CliError::from)
        })
        .collect::<Result<_, _>>()?;
    let mut options = SimulateOptions::new(outputs, quantity);
    options.seed = profile.seed;
    options.sample_rate_hz = profile.sample_rate;
    options.contacts = contacts;
    options.contact = contact;
    if let Some(path) = &profile.initial {
        options.initial = Some(read_initial(model, path)?);
    }
    let response = simulate(&loaded, &segments, speed, &options)?;
    Ok((loaded, response))
}

#[derive(Serialize)]
struct ResponseJson<'a> {
    output: &'a str,
    quantity: &'static str,
    values: &'a [f64],
    peak: f64,
    peak_time_s: f64,
    rms: f64,
    /// ISO 2631-1 evaluation (Wk) of an acceleration response, as `exposure` gives a channel.
    #[serde(skip_serializing_if = "Option::is_none")]
    exposure: Option<serde_json::Value>,
}

#[derive(Serialize)]
struct SimulateJson<'a> {
    #[serde(flatten)]
    envelope: super::envelope::Envelope,
    model: &'a str,
    cushion: &'a str,
    profile: &'a [String],
    seed: u64,
    speed_m_s: f64,
    sample_rate_hz: f64,
    time_s: &'a [f64],
    ground: std::collections::BTreeMap<&'a str, &'a [f64]>,
    responses: Vec<ResponseJson<'a>>,
    /// Where the linear model stops being true: the cushion against its thickness, each tyre's
    /// contact force (series only with `--output …,contacts`).
    #[serde(skip_serializing_if = "Option::is_none")]
    contacts: Option<ContactsReport<'a>>,
}

/// `simulate --format json`: the response and what the document says beside it, serialised
/// straight to the output as it is written (10⁷ samples of several outputs are gigabytes of
/// text, never held whole).
#[derive(Debug)]
struct SimulateDocument {
    response: TimeResponse,
    envelope: super::envelope::Envelope,
    quantity: Quantity,
    exposures: Vec<Option<serde_json::Value>>,
    contact_series: bool,
}

impl super::stream::Streamed for SimulateDocument {
    fn write_to(&self, out: &mut dyn std::io::Write) -> std::io::Result<()> {
        let r = &self.response;
        let doc = SimulateJson {
            envelope: self.envelope.clone(),
            model: &r.model,
            cushion: &r.cushion,
            profile: &r.profile,
            seed: r.seed,
            speed_m_s: r.speed_m_s,
            sample_rate_hz: r.sample_rate_hz,
            time_s: &r.time_s,
            ground: r
                .ground
                .iter()
                .map(|g| (g.link.as_str(), g.height_m.as_slice()))
                .collect(),
            responses: r
                .responses
                .iter()
                .zip(&self.exposures)
                .map(|(s, e)| ResponseJson {
                    output: &s.output,
                    quantity: self.quantity.name(),
                    values: &s.values,
                    peak: s.peak,
                    peak_time_s: s.peak_time_s,
                    rms: s.rms,
                    exposure: e.clone(),
                })
                .collect(),
            contacts: r.contacts.as_ref().map(|c| c.report(self.contact_series)),
        };
        cushionopt::present::stream::write_json_line(out, &doc)
    }
}

pub fn run(a: &SimulateArgs) -> Result<Output, CliError> {
    let quantity = Quantity::from(a.quantity);
    let with_ground = a.output.split(',').any(|s| s.trim() == "ground");
    let with_contacts = a.output.split(',').any(|s| s.trim() == "contacts");
    let dofs: Vec<&str> = a
        .output
        .split(',')
        .map(|s| s.trim())
        .filter(|s| *s != "ground" && *s != "contacts")
        .collect();
    let (scenario, r) = run_simulation_with(
        &a.model,
        &a.profile,
        &a.speed,
        &dofs.join(","),
        quantity,
        true,
        a.contact.contact(),
    )?;
    if let Some(c) = &r.contacts {
        check_contacts(c)?;
    }
    let exposures = judged_exposures(&r, quantity, a.format.format)?;
    match a.format.format {
        Format::Json => json_output(a, &scenario, r, quantity, &exposures, with_contacts),
        Format::Csv => csv_output(r, quantity, with_ground, with_contacts),
        Format::Table => Ok(Output::Text(table_text(
            &r,
            &exposures,
            quantity,
            a.format.wide,
        ))),
    }
}

/// Refuses contacts with a value that is not finite, and warns where the linear model fails.
fn check_contacts(c: &Contacts) -> Result<(), CliError> {
    output::check_all_finite(&c.cushion.series_m, "the cushion's compression")?;
    for t in &c.tyres {
        output::check_all_finite(&t.force_n, "the tyre contact force")?;
    }
    for w in contact_warnings(c) {
        eprintln!("warning: {w}");
    }
    Ok(())
}

/// Each output's ISO 2631-1 judgement when it is an acceleration, its warnings said; every value
/// checked finite before it is judged or printed.
fn judged_exposures(
    r: &TimeResponse,
    quantity: Quantity,
    format: Format,
) -> Result<Vec<Option<Exposure>>, CliError> {
    // Accelerations are judged as ISO 2631-1 judges a seat record (`acceleration_exposure`). CSV
    // prints no metric, only the evaluation's warnings and refusals: a record that has none is
    // not filtered for nothing.
    let csv = matches!(format, Format::Csv);
    let exposures: Vec<Option<Exposure>> = r
        .responses
        .iter()
        .map(|s| {
            let judged = quantity == Quantity::Acceleration
                && !(csv && cushionopt::exposure::evaluates_quietly(&s.values, r.sample_rate_hz));
            // Every value is checked finite before it is judged or printed. CSV leaves it to its
            // table (`NumericCsv::new` checks every column), so a series that evaluates quietly
            // (which bounds every value, NaN and inf failing) is read twice, not three times.
            if judged || !csv {
                output::check_all_finite(&s.values, "the time response")?;
            }
            judged
                .then(|| acceleration_exposure(&s.values, r.sample_rate_hz))
                .transpose()
                .map_err(CliError::from)
        })
        .collect::<Result<_, _>>()?;
    for e in exposures.iter().flatten() {
        for w in &e.warnings {
            eprintln!("warning: {w}");
        }
    }
    Ok(exposures)
}

/// `simulate --format json`: the response streamed with its envelope, the ground traces checked
/// finite first.
fn json_output(
    a: &SimulateArgs,
    scenario: &Scenario,
    r: TimeResponse,
    quantity: Quantity,
    exposures: &[Option<Exposure>],
    contact_series: bool,
) -> Result<Output, CliError> {
    // Every series is finite (checked above); the ground traces too.
    for g in &r.ground {
        output::check_all_finite(&g.height_m, "the ground profile")?;
    }
    let mut inputs = super::envelope::scenario_inputs(&a.model, scenario);
    inputs.insert("profile".into(), serde_json::json!(a.profile.profile));
    inputs.insert("seed".into(), a.profile.seed.into());
    inputs.insert("speed".into(), a.speed.clone().into());
    inputs.insert(
        "sample_rate_hz".into(),
        serde_json::json!(a.profile.sample_rate),
    );
    inputs.insert("initial".into(), serde_json::json!(a.profile.initial));
    inputs.insert("output".into(), a.output.clone().into());
    inputs.insert("quantity".into(), quantity.name().into());
    inputs.insert("contact".into(), a.contact.contact().name().into());
    let exposures = r
        .responses
        .iter()
        .zip(exposures)
        .map(|(s, e)| {
            e.as_ref()
                .map(|e| super::exposure_cmd::channel_json(&s.output, Some("z"), e, None, 1.0))
        })
        .collect();
    Ok(Output::Streamed(Box::new(SimulateDocument {
        response: r,
        envelope: super::envelope::Envelope::new("simulate", inputs, &simulate_units(quantity)),
        quantity,
        exposures,
        contact_series,
    })))
}

/// The unit of each numeric field of `simulate`'s document, the series' in `quantity`'s.
fn simulate_units(quantity: Quantity) -> Vec<(String, String)> {
    let value_unit = quantity.unit();
    super::envelope::units(&[
        ("speed_m_s", "m/s"),
        ("sample_rate_hz", "Hz"),
        ("time_s", "s"),
        ("ground", "m"),
        ("values", value_unit),
        ("peak", value_unit),
        ("peak_time_s", "s"),
        ("rms", value_unit),
        ("exposure.a_w_m_s2", "m/s2"),
        ("exposure.vdv_m_s175", "m/s1.75"),
        ("exposure.mtvv_m_s2", "m/s2"),
        ("exposure.peak_m_s2", "m/s2"),
        ("contacts.cushion.static_sag_m", "m"),
        ("contacts.cushion.peak_compression_m", "m"),
        ("contacts.cushion.peak_time_s", "s"),
        ("contacts.cushion.thickness_m", "m"),
        ("contacts.cushion.margin_m", "m"),
        ("contacts.cushion.compression_m", "m"),
        ("contacts.tyres.static_force_n", "N"),
        ("contacts.tyres.min_force_n", "N"),
        ("contacts.tyres.min_time_s", "s"),
        ("contacts.tyres.contact_force_n", "N"),
        ("start_s", "s"),
        ("duration_s", "s"),
    ])
}

/// `simulate --format csv`: time, the ground traces (`ground`), the outputs and the contacts'
/// series (`contacts`) as columns.
fn csv_output(
    mut r: TimeResponse,
    quantity: Quantity,
    with_ground: bool,
    with_contacts: bool,
) -> Result<Output, CliError> {
    let unit = quantity.unit().replace('/', "_");
    // The series move into the table (no copy); it checks them all before a byte is
    // written, so a bad value cannot leave half a file.
    let mut header = vec!["time_s".to_string()];
    let mut columns = vec![std::mem::take(&mut r.time_s)];
    for g in r.ground.iter_mut().filter(|_| with_ground) {
        header.push(format!("ground_{}_m", g.link));
        // A trace shared by several links is copied for all but the last.
        columns.push(std::sync::Arc::unwrap_or_clone(std::mem::take(
            &mut g.height_m,
        )));
    }
    for s in &mut r.responses {
        header.push(format!("{}_{}_{unit}", s.output, quantity.name()));
        columns.push(std::mem::take(&mut s.values));
    }
    if let Some(c) = r.contacts.as_mut().filter(|_| with_contacts) {
        header.push("cushion_compression_m".into());
        columns.push(std::mem::take(&mut c.cushion.series_m));
        for t in &mut c.tyres {
            header.push(format!("{}_contact_force_n", t.link));
            columns.push(std::mem::take(&mut t.force_n));
        }
    }
    let table = NumericCsv::new(header, columns)?.sampled(r.sample_rate_hz);
    Ok(Output::Csv(table))
}

/// `simulate --format table`: the run and its profile, the contacts, the wheels, the summary
/// table and the ISO 2631-1 words of each judged output.
fn table_text(
    r: &TimeResponse,
    exposures: &[Option<Exposure>],
    quantity: Quantity,
    wide: bool,
) -> String {
    // The header lines fit the table's 100 columns: the run, then the profile's
    // segments wrapped.
    let mut text = wrap_comment(
        &format!(
            "model {}, cushion {}: {} at {} m/s, {} samples at {} Hz ({} s), over {} m: {}",
            r.model,
            r.cushion,
            quantity.name(),
            human(r.speed_m_s),
            r.time_s.len(),
            human(r.sample_rate_hz),
            human(*r.time_s.last().unwrap_or(&0.0)),
            human(r.profile_length_m),
            r.profile.join(" ")
        ),
        output::TABLE_WIDTH_CHARS,
    );
    if let Some(c) = &r.contacts {
        text.push_str(&contact_lines(c, output::TABLE_WIDTH_CHARS));
    }
    for g in &r.ground {
        if g.radius_m > 0.0 {
            text.push_str(&format!(
                "# {} rolls on a wheel of radius {} mm at {} m along the chair\n",
                g.link,
                human(g.radius_m * 1e3),
                human(g.position_m)
            ));
        }
    }
    text.push_str(&summary_table(r, exposures, quantity).render(wide));
    let judged: Vec<(&str, &Exposure)> = r
        .responses
        .iter()
        .zip(exposures)
        .filter_map(|(s, e)| Some((s.output.as_str(), e.as_ref()?)))
        .collect();
    if !judged.is_empty() {
        text.push_str(
            "# a_w, VDV, MTVV: ISO 2631-1 Wk-weighted, running r.m.s. linear with tau = 1 s\n",
        );
        for (output, e) in judged {
            text.push_str(&wrap_comment(
                &format!(
                    "{output}: {} (Annex C comfort words, a_w {} m/s²)",
                    e.comfort,
                    human(e.metrics.a_w_m_s2)
                ),
                output::TABLE_WIDTH_CHARS,
            ));
        }
    }
    text
}

/// `simulate`'s table: per output its peak, the time of the peak and the r.m.s. in the human
/// unit of the quantity (mm, m/s, m/s²), and for an acceleration judged by ISO 2631-1 its
/// weighted r.m.s., VDV, MTVV and crest factor. Headings are words over their units.
fn summary_table(
    r: &TimeResponse,
    exposures: &[Option<Exposure>],
    quantity: Quantity,
) -> output::Table {
    use output::{Cell, Column, Table};
    let si = quantity.unit();
    let mut columns = vec![
        Column::text("output").key(),
        Column::number("peak", si),
        Column::number("at", "s"),
        Column::number("r.m.s.", si),
    ];
    let judged = exposures.iter().any(|e| e.is_some());
    if judged {
        columns.extend([
            Column::number("a_w", "m/s2"),
            Column::number("VDV", "m/s1.75"),
            Column::number("MTVV", "m/s2"),
            Column::count("crest"),
        ]);
    }
    let mut table = Table::new(columns);
    for (s, e) in r.responses.iter().zip(exposures) {
        let mut row: Vec<Cell> = vec![
            s.output.clone().into(),
            s.peak.into(),
            s.peak_time_s.into(),
            s.rms.into(),
        ];
        if judged {
            match e {
                Some(e) => {
                    let m = &e.metrics;
                    row.extend([
                        m.a_w_m_s2.into(),
                        m.vdv_m_s175.into(),
                        m.mtvv_m_s2.into(),
                        m.crest_factor.into(),
                    ]);
                }
                None => row.extend([Cell::Empty, Cell::Empty, Cell::Empty, Cell::Empty]),
            }
        }
        table.push(row);
    }
    table
}
