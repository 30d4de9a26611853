//! The frequency response of a model as a user asks for it: which DOFs, driven how, which
//! motion, relative to which DOF, scaled to a ground amplitude; and the refined peak of every
//! catalogue cushion's transmissibility (the paper's Figure 3 as numbers).

use super::Scenario;
use crate::error::{Error, Result};
use crate::model::system::System;
use crate::response::frf::{self, Excitation, Method};
use crate::response::Quantity;
use num_complex::Complex64;
use std::f64::consts::PI;

/// What response to compute.
#[derive(Debug, Clone)]
pub struct FrfRequest {
    /// Where the system is driven.
    pub drive: Excitation,
    /// The DOFs reported.
    pub outputs: Vec<usize>,
    /// Report each output divided by this DOF's response (a ratio).
    pub relative_to: Option<usize>,
    /// The motion reported.
    pub quantity: Quantity,
    /// The frequencies, Hz.
    pub frequency_hz: Vec<f64>,
    /// The ground-input amplitude for [`FrfSeries::amplitude`], m.
    pub amplitude_m: f64,
    /// The method asked for (the modal path may fall back to the direct one; see
    /// [`FrfStudy::method`]).
    pub method: Method,
    /// The travel speed, m/s: with wheels, each ground link's input is delayed by its
    /// wheelbase at this speed ([`system_at_speed`]); None: every ground link sees one input.
    pub speed_m_s: Option<f64>,
}

/// One output's response.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfSeries {
    /// The output DOF.
    pub output: usize,
    /// Its id in the model.
    pub output_id: String,
    /// The DOF it is divided by, if any.
    pub relative_to: Option<usize>,
    /// Its id in the model.
    pub relative_to_id: Option<String>,
    /// |H|: dimensionless for ground input and ratios, per newton for a force.
    pub magnitude: Vec<f64>,
    /// Phase, degrees, unwrapped from the lowest frequency, lag negative.
    pub phase_deg: Vec<f64>,
    /// Response amplitude in SI for the request's ground amplitude (ground input, no ratio).
    pub amplitude: Option<Vec<f64>>,
    /// The refined peak of the magnitude.
    pub peak: SeriesPeak,
}

/// The computed responses.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfStudy {
    /// The frequencies, Hz.
    pub frequency_hz: Vec<f64>,
    /// One series per output.
    pub series: Vec<FrfSeries>,
    /// The method that ran.
    pub method: Method,
    /// Why the modal path was not used, when it was asked for and not used.
    pub fallback_reason: Option<String>,
    /// What a reader should know of the request as answered, in words (a speed given for a
    /// model without wheels changes nothing).
    pub notes: Vec<String>,
}

impl FrfStudy {
    /// The SI unit suffix of the magnitude, for column names (`_m_per_n` for a receptance).
    pub fn magnitude_unit(request: &FrfRequest) -> &'static str {
        match (request.drive, request.relative_to, request.quantity) {
            (Excitation::Ground, _, _) | (_, Some(_), _) => "",
            (_, None, Quantity::Displacement) => "_m_per_n",
            (_, None, Quantity::Velocity) => "_m_s_per_n",
            (_, None, Quantity::Acceleration) => "_m_s2_per_n",
        }
    }
}

/// The peak of one series between the samples, from exact direct solves (as `rank` and
/// `compare` report it), and the largest sample of the grid: the refined peak is the one to
/// quote, the grid maximum only shows how fine the grid was.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeriesPeak {
    /// The refined peak's frequency, Hz.
    pub frequency_hz: f64,
    /// The refined peak's magnitude (the unit of the series' magnitude).
    pub magnitude: f64,
    /// The grid sample with the largest magnitude: (Hz, magnitude).
    pub grid: (f64, f64),
}

/// The model's system for a frequency response at a travel speed: with wheels, each ground
/// link's input delayed by its wheelbase at `speed_m_s` (checked as every study checks a speed);
/// without a speed, every ground link sees the same input.
pub fn system_at_speed(model: &crate::model::Model, speed_m_s: Option<f64>) -> Result<System> {
    let system = System::assemble(model);
    Ok(match speed_m_s {
        Some(v) => system.at_speed(model, crate::load::road::check_speed_m_s(v)?),
        None => system,
    })
}

/// Where a frequency response is driven, as written: `ground` (the ground under every ground
/// link) or `force:DOF` (a unit force on one mass), located at [`crate::error::Input::Drive`].
pub fn parse_drive(model: &crate::model::Model, text: &str) -> Result<Excitation> {
    use crate::error::{Input, InputError, Location};
    if text == "ground" {
        return Ok(Excitation::Ground);
    }
    match text.strip_prefix("force:") {
        Some(dof) => Ok(Excitation::Force(super::dof(model, dof, Input::Drive)?)),
        None => Err(InputError::new(format!("unknown drive `{text}`"))
            .at(Location::given(Input::Drive, text))
            .hint("use `ground` or `force:DOF`, for example force:seat")
            .into()),
    }
}

/// The refined peak of the magnitude `m` of `output` (on the request's frequencies, computed for
/// `request` on `system`): the largest sample refined by parabolic steps on exact values of the
/// same magnitude — the output's motion in the quantity asked for, divided by the reference
/// DOF's when there is one.
fn series_peak(
    system: &System,
    request: &FrfRequest,
    output: usize,
    m: &[f64],
) -> Result<SeriesPeak> {
    let f = &request.frequency_hz;
    let i = frf::peak_index(m).unwrap_or(0);
    let grid = (f[i], m[i]);
    let failure = std::cell::RefCell::new(None);
    let (peak_hz, peak) = frf::refined_peak(f, m, |hz| {
        match frf::direct_response(system, request.drive, hz) {
            Ok(y) => {
                let value = match request.relative_to {
                    Some(r) => y[output] / y[r],
                    None => match request.drive {
                        // Output motion per unit ground motion of the same quantity.
                        Excitation::Ground => y[output],
                        _ => y[output] * request.quantity.factor(2.0 * PI * hz),
                    },
                };
                value.norm()
            }
            Err(e) => {
                failure.borrow_mut().get_or_insert(e);
                f64::NAN
            }
        }
    });
    match failure.into_inner() {
        Some(e) => Err(e),
        None if !(peak_hz.is_finite() && peak.is_finite()) => Err(Error::Numerical(
            "the refined peak of the frequency response is not finite".into(),
        )),
        None => Ok(SeriesPeak {
            frequency_hz: peak_hz,
            magnitude: peak,
            grid,
        }),
    }
}

/// The responses asked for, of the scenario's model with its cushion and changes, each with its
/// refined peak.
pub fn frequency_response(scenario: &Scenario, request: &FrfRequest) -> Result<FrfStudy> {
    let model = &scenario.model;
    let system = &system_at_speed(model, request.speed_m_s)?;
    let ids = model.dof_ids();
    let mut wanted = request.outputs.clone();
    if let Some(r) = request.relative_to {
        wanted.push(r);
    }
    crate::model::ranges::check_frf_work(request.frequency_hz.len(), system.dofs(), wanted.len())?;
    crate::model::ranges::check_range(
        request.amplitude_m,
        crate::model::ranges::AMPLITUDE_M,
        "the ground amplitude",
        "m",
    )
    .map_err(|e| e.at(crate::error::Location::of(crate::error::Input::Amplitude)))?;
    let computed = frf::frequency_response_reported(
        system,
        request.drive,
        &wanted,
        &request.frequency_hz,
        request.method,
    )?;
    let responses = &computed.values;
    let f = &request.frequency_hz;
    let series = request
        .outputs
        .iter()
        .enumerate()
        .map(|(k, &o)| {
            let h: Vec<Complex64> = match request.relative_to {
                Some(_) => responses[k]
                    .iter()
                    .zip(responses.last().expect("reference computed"))
                    .map(|(x, r)| x / r)
                    .collect(),
                None => f
                    .iter()
                    .zip(&responses[k])
                    .map(|(f, x)| match request.drive {
                        // Ground input: the same quantity at both ends, so the ratio is the
                        // displacement transmissibility. Force input: (jω)^p per newton.
                        Excitation::Ground => *x,
                        Excitation::Force(_) => x * request.quantity.factor(2.0 * PI * f),
                    })
                    .collect(),
            };
            let magnitude = frf::magnitudes(&h);
            let amplitude = (request.drive == Excitation::Ground && request.relative_to.is_none())
                .then(|| {
                    f.iter()
                        .zip(&magnitude)
                        .map(|(f, m)| {
                            m * request.amplitude_m * request.quantity.factor(2.0 * PI * f).norm()
                        })
                        .collect()
                });
            let phase_deg = frf::unwrap_phase_deg(&h);
            if magnitude.iter().chain(&phase_deg).any(|v| !v.is_finite()) {
                return Err(Error::Numerical(
                    "the frequency response is not finite at some frequency".into(),
                ));
            }
            Ok(FrfSeries {
                output: o,
                output_id: ids[o].to_string(),
                relative_to: request.relative_to,
                relative_to_id: request.relative_to.map(|r| ids[r].to_string()),
                phase_deg,
                peak: series_peak(system, request, o, &magnitude)?,
                magnitude,
                amplitude,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let mut notes = Vec::new();
    if request.speed_m_s.is_some() && model.wheels().is_empty() {
        notes.push(format!(
            "model {} has no wheels, so every ground link sees the same input at any speed",
            model.id()
        ));
    }
    Ok(FrfStudy {
        frequency_hz: request.frequency_hz.clone(),
        series,
        method: computed.method,
        fallback_reason: computed.fallback_reason,
        notes,
    })
}

/// The peak of one cushion's ground-to-DOF transmissibility, refined between the grid samples.
#[derive(Debug, Clone, PartialEq)]
pub struct PeakRow {
    /// Index into the scenario's catalogue.
    pub cushion: usize,
    /// Frequency of the peak, Hz.
    pub peak_frequency_hz: f64,
    /// |H| at the peak.
    pub peak_magnitude: f64,
    /// Phase at the peak, degrees, continuing the unwrapped curve.
    pub phase_at_peak_deg: f64,
}

/// The work of one frequency response per cushion ([`crate::work`]): per cushion the model's
/// modes (1e-4 s on the seed model, 1e-8 n³ s above 40 DOFs) and 1 µs per frequency (the
/// frequency-response budget's measured figure, [`crate::model::ranges::check_frf_work`]).
pub fn compare_work(cushions: usize, frequencies: usize, dofs: usize) -> crate::work::Work {
    let n = dofs as f64;
    crate::work::Work {
        what: format!("{cushions} cushions' responses at {frequencies} frequencies"),
        evaluations: cushions as f64,
        seconds_each: 1e-4
            + if dofs > 40 { 1e-8 * n.powi(3) } else { 0.0 }
            + 1e-6 * frequencies as f64,
    }
}

/// The refined transmissibility peak at `output` of every cushion of the scenario's catalogue.
pub fn compare_peaks(
    scenario: &Scenario,
    output: usize,
    frequency_hz: &[f64],
) -> Result<Vec<PeakRow>> {
    scenario.refuse_cushion_changes("comparing the catalogue's cushions")?;
    crate::work::check_work(
        &compare_work(
            scenario.catalog.cushions.len(),
            frequency_hz.len(),
            scenario.model.masses().len(),
        ),
        crate::error::Input::Catalog,
        "compare a smaller catalogue, or fewer frequencies",
    )?;
    scenario
        .catalog
        .cushions
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let model = scenario.model_with_cushion(c.stiffness_n_per_m, c.damping_n_s_per_m)?;
            let system = System::assemble(&model);
            let h = frf::frequency_response(
                &system,
                Excitation::Ground,
                &[output],
                frequency_hz,
                Method::Modal,
            )?
            .remove(0);
            let magnitude = frf::magnitudes(&h);
            if magnitude.iter().any(|v| !v.is_finite()) {
                return Err(Error::Numerical(format!(
                    "the frequency response of cushion {} is not finite",
                    c.id
                )));
            }
            // The peak between samples, from exact solves; its phase continues the unwrapped curve.
            let (peak_hz, peak) = frf::refined_peak_of(
                &system,
                Excitation::Ground,
                output,
                frequency_hz,
                &magnitude,
            )?;
            let exact =
                |f: f64| frf::direct_response(&system, Excitation::Ground, f).map(|y| y[output]);
            let phase = frf::unwrap_phase_deg(&h);
            let k = frf::peak_index(&magnitude).unwrap_or(0);
            let at_peak = exact(peak_hz)?.arg().to_degrees();
            Ok(PeakRow {
                cushion: i,
                peak_frequency_hz: peak_hz,
                peak_magnitude: peak,
                phase_at_peak_deg: at_peak + 360.0 * ((phase[k] - at_peak) / 360.0).round(),
            })
        })
        .collect()
}

/// One cushion's responses from the ground to each output of a [`CatalogResponse`].
#[derive(Debug, Clone, PartialEq)]
pub struct CushionResponse {
    /// The cushion's index in the catalogue.
    pub cushion: usize,
    /// Its name, as a figure's legend gives it.
    pub name: String,
    /// Per output of [`CatalogResponse::outputs`], the complex response per unit ground
    /// displacement at each frequency.
    pub response: Vec<Vec<Complex64>>,
}

/// The responses of a catalogue's cushions from the ground to some DOFs: the data of the paper's
/// Figures 3 (ground to head) and 2 (head to pelvis, as the ratio of two outputs).
#[derive(Debug, Clone, PartialEq)]
pub struct CatalogResponse {
    /// The model's id.
    pub model_id: String,
    /// The frequencies, Hz.
    pub frequency_hz: Vec<f64>,
    /// The output DOFs (indices into the model's masses).
    pub outputs: Vec<usize>,
    /// Their ids, in the same order.
    pub output_ids: Vec<String>,
    /// One entry per cushion drawn, in the order asked for.
    pub cushions: Vec<CushionResponse>,
}

/// The ground-to-`outputs` responses of the scenario's catalogue cushions `drawn` (indices; every
/// cushion when `None`), each cushion in the model in place of the scenario's: refused, with the
/// work model's estimate, beyond the budget, and refused when a change sets the cushion's own
/// values (each cushion brings its own).
pub fn catalog_response(
    scenario: &Scenario,
    drawn: Option<&[usize]>,
    outputs: &[usize],
    frequency_hz: &[f64],
) -> Result<CatalogResponse> {
    scenario.refuse_cushion_changes("drawing each cushion's response")?;
    let cushions: Vec<usize> = match drawn {
        None => (0..scenario.catalog.cushions.len()).collect(),
        Some(idx) => idx
            .iter()
            .copied()
            .filter(|&i| i < scenario.catalog.cushions.len())
            .collect(),
    };
    crate::work::check_work(
        &compare_work(
            cushions.len(),
            frequency_hz.len(),
            scenario.model.masses().len(),
        ),
        crate::error::Input::Points,
        "draw fewer frequencies or a smaller catalogue",
    )?;
    let model = &scenario.model;
    let masses = model.masses();
    let cushions = cushions
        .into_iter()
        .map(|i| {
            let c = &scenario.catalog.cushions[i];
            let system =
                System::assemble(&model.with_cushion(c.stiffness_n_per_m, c.damping_n_s_per_m)?);
            let response = frf::frequency_response(
                &system,
                Excitation::Ground,
                outputs,
                frequency_hz,
                Method::Modal,
            )?;
            if response
                .iter()
                .flatten()
                .any(|h| !(h.re.is_finite() && h.im.is_finite()))
            {
                return Err(Error::Numerical(format!(
                    "the frequency response of cushion {} is not finite",
                    c.id
                )));
            }
            Ok(CushionResponse {
                cushion: i,
                name: c.name.clone(),
                response,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(CatalogResponse {
        model_id: model.id().to_string(),
        frequency_hz: frequency_hz.to_vec(),
        outputs: outputs.to_vec(),
        output_ids: outputs.iter().map(|&o| masses[o].id.clone()).collect(),
        cushions,
    })
}
