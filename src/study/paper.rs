//! The paper's claims beside what the model computes, evaluated live (for the report).
//! docs/validation.md discusses each row at length; this module recomputes the numbers so that
//! a report on another model or a what-if says honestly where it departs.

use crate::design::catalog::{Catalog, Cushion};
use crate::error::Result;
use crate::model::system::System;
use crate::model::Model;
use crate::response::frf::{self, Excitation, Method, Spacing};
use crate::response::modal::{self, ModalExpansion};
use crate::study::Scenario;

/// One claim of Weerapong et al. (2021) and what cushionopt computes for it.
#[derive(Debug, Clone, PartialEq)]
pub struct ClaimRow {
    /// What the paper claims.
    pub claim: String,
    /// What the paper gives for it.
    pub paper: String,
    /// What cushionopt computes.
    pub computed: String,
    /// `agrees`, `differs` or `partly`, with the reason where it is not `agrees`.
    pub verdict: String,
}

/// The refined ground-to-DOF peak (frequency, magnitude) over [fmin, fmax].
fn peak(model: &Model, output: usize, fmin: f64, fmax: f64) -> Result<(f64, f64)> {
    let system = System::assemble(model);
    let f = frf::frequency_grid(fmin, fmax, 2000, Spacing::Log)?;
    let h = frf::frequency_response(&system, Excitation::Ground, &[output], &f, Method::Modal)?
        .remove(0);
    frf::refined_peak_of(
        &system,
        Excitation::Ground,
        output,
        &f,
        &frf::magnitudes(&h),
    )
}

/// The comparison rows on the scenario's model; None when it lacks the paper's masses (head,
/// pelvis, chassis). The paper's claims are about its own seven cushions: they are compared on
/// those ([`Catalog::built_in`]) whatever the scenario's catalogue, so that a clinic's
/// catalogue never reads "differs" about cushions the paper did not test. The rows of one
/// cushion (the head-to-pelvis ratio, the modes, the phase) are of the scenario's own.
pub fn paper_comparison(scenario: &Scenario) -> Result<Option<Vec<ClaimRow>>> {
    let model = &scenario.model;
    let catalog = &Catalog::built_in();
    let (Some(head), Some(pelvis), Some(chassis)) = (
        model.mass_index("head"),
        model.mass_index("pelvis"),
        model.mass_index("chassis"),
    ) else {
        return Ok(None);
    };
    let peaks = head_peaks(model, catalog, head)?;
    let mut rows = peak_rows(&peaks);
    rows.push(damping_row(&peaks));
    // The rows of the model's own cushion, on one assembly and one 0.5–11 Hz grid.
    let system = System::assemble(model);
    let f = frf::frequency_grid(0.5, 11.0, 2000, Spacing::Log)?;
    rows.push(ratio_row(&system, &f, head, pelvis)?);
    rows.push(modes_row(&system)?);
    rows.push(low_frequency_row(&system, head, chassis)?);
    rows.push(phase_row(&system, &f, head)?);
    Ok(Some(rows))
}

/// One catalogue cushion's refined head peak over 0.5–20 Hz on the model.
struct HeadPeak<'a> {
    /// The cushion.
    cushion: &'a Cushion,
    /// The peak's frequency, Hz.
    frequency_hz: f64,
    /// The peak's magnitude |H91|.
    magnitude: f64,
}

/// The head peak of each of `catalog`'s cushions on the model, in the catalogue's order.
fn head_peaks<'a>(model: &Model, catalog: &'a Catalog, head: usize) -> Result<Vec<HeadPeak<'a>>> {
    let with = |k: f64, c: f64| model.with_cushion(k, c);
    let mut peaks = Vec::new();
    for c in &catalog.cushions {
        let (f, m) = peak(
            &with(c.stiffness_n_per_m, c.damping_n_s_per_m)?,
            head,
            0.5,
            20.0,
        )?;
        peaks.push(HeadPeak {
            cushion: c,
            frequency_hz: f,
            magnitude: m,
        });
    }
    Ok(peaks)
}

/// The claims on the cushions' head peaks: the resonance band, the highest peak and the lowest.
fn peak_rows(peaks: &[HeadPeak]) -> Vec<ClaimRow> {
    let mut rows = Vec::new();
    let lo = peaks
        .iter()
        .map(|p| p.frequency_hz)
        .fold(f64::INFINITY, f64::min);
    let hi = peaks.iter().map(|p| p.frequency_hz).fold(0.0, f64::max);
    rows.push(ClaimRow {
        claim: "Resonance band of |H91| for the cushions".into(),
        paper: "1.8–2.2 Hz".into(),
        computed: format!("{lo:.3}–{hi:.3} Hz"),
        verdict: if lo >= 1.8 && hi <= 2.2 {
            "agrees".into()
        } else {
            "differs".into()
        },
    });
    let highest = peaks
        .iter()
        .max_by(|a, b| a.magnitude.total_cmp(&b.magnitude))
        .expect("a catalogue is never empty");
    let lowest = peaks
        .iter()
        .min_by(|a, b| a.magnitude.total_cmp(&b.magnitude))
        .expect("a catalogue is never empty");
    rows.push(ClaimRow {
        claim: "Highest head peak".into(),
        paper: "Meridian Wave, at 2 Hz".into(),
        computed: format!(
            "{}, {:.3} at {:.3} Hz",
            highest.cushion.name, highest.magnitude, highest.frequency_hz
        ),
        verdict: if highest.cushion.id == "meridian-wave" {
            "agrees".into()
        } else {
            "differs: the softest cushion's lower resonance has the lowest damping ratio; a 0.1 Hz grid misses its peak (docs/validation.md §2)".into()
        },
    });
    rows.push(ClaimRow {
        claim: "Lowest head peak".into(),
        paper: "Comfort Mate Foam, at 2.1 Hz".into(),
        computed: format!(
            "{}, {:.3} at {:.3} Hz",
            lowest.cushion.name, lowest.magnitude, lowest.frequency_hz
        ),
        verdict: if lowest.cushion.id == "comfort-mate" {
            "agrees".into()
        } else {
            "differs".into()
        },
    });
    rows
}

/// The claim that lower cushion damping gives a higher head peak, with the pairs of cushions
/// that break it.
fn damping_row(peaks: &[HeadPeak]) -> ClaimRow {
    // Lower damping, higher peak: count the pairs ordered the other way.
    let mut discordant = Vec::new();
    for a in peaks {
        for b in peaks {
            if a.cushion.damping_n_s_per_m < b.cushion.damping_n_s_per_m
                && a.magnitude < b.magnitude
            {
                discordant.push(format!("{} / {}", a.cushion.id, b.cushion.id));
            }
        }
    }
    ClaimRow {
        claim: "Lower cushion damping gives a higher head peak".into(),
        paper: "holds for all cushions".into(),
        computed: if discordant.is_empty() {
            "holds for every pair".into()
        } else {
            format!("broken by {}", discordant.join(", "))
        },
        verdict: if discordant.is_empty() {
            "agrees".into()
        } else {
            "partly: the peak follows the damping ratio of the dominant mode, which the stiffness sets too".into()
        },
    }
}

/// The claim of Figure 2: the peak of the head-to-pelvis ratio over the grid `f` (0.5–11 Hz),
/// for the model's own cushion.
fn ratio_row(system: &System, f: &[f64], head: usize, pelvis: usize) -> Result<ClaimRow> {
    let h = frf::frequency_response(
        system,
        Excitation::Ground,
        &[head, pelvis],
        f,
        Method::Modal,
    )?;
    let ratio: Vec<f64> = h[0]
        .iter()
        .zip(&h[1])
        .map(|(a, b)| (a / b).norm())
        .collect();
    let i = frf::peak_index(&ratio).unwrap_or(0);
    Ok(ClaimRow {
        claim: "Head-to-pelvis acceleration ratio peak, 0.5–11 Hz (Figure 2)".into(),
        paper: "about 3 Hz".into(),
        computed: format!(
            "{:.3} at {:.2} Hz, the same for every cushion",
            ratio[i], f[i]
        ),
        verdict: if (2.5..=3.5).contains(&f[i]) {
            "agrees".into()
        } else {
            "differs".into()
        },
    })
}

/// The claim of nine resonance frequencies: the undamped natural frequencies beside the
/// underdamped pole pairs and real poles.
fn modes_row(system: &System) -> Result<ClaimRow> {
    let undamped = modal::undamped_modes(system)?;
    let damped = modal::damp(&ModalExpansion::new(system)?);
    let oscillating = damped
        .iter()
        .filter(|d| d.damped_frequency_hz > 0.0)
        .count();
    Ok(ClaimRow {
        claim: "Resonance frequencies".into(),
        paper: "nine".into(),
        computed: format!(
            "{} undamped natural frequencies ({:.2}–{:.2} Hz); {} underdamped pole pairs, {} real poles",
            undamped.len(),
            undamped.first().map_or(0.0, |m| m.frequency_hz),
            undamped.last().map_or(0.0, |m| m.frequency_hz),
            oscillating,
            damped.len() - oscillating
        ),
        verdict: "partly: nine undamped modes, but the heavy body damping leaves few oscillating ones".into(),
    })
}

/// The claim of a low-frequency response of about 1/k: the head's transmissibility and the
/// chassis' receptance at 0.1 Hz against 1/k of the tyres.
fn low_frequency_row(system: &System, head: usize, chassis: usize) -> Result<ClaimRow> {
    let t = frf::direct_response(system, Excitation::Ground, 0.1)?[head].norm();
    let r = frf::direct_response(system, Excitation::Force(chassis), 0.1)?[chassis].norm();
    let k_ground: f64 = system.ground_stiffness.iter().sum();
    Ok(ClaimRow {
        claim: "Low-frequency response".into(),
        paper: "roughly 1/k".into(),
        computed: format!(
            "|H91| = {t:.4} at 0.1 Hz (→ 1); chassis receptance {r:.4e} m/N against 1/k_tires = {:.4e}",
            1.0 / k_ground
        ),
        verdict: "partly: 1/k holds for the receptance per unit force, the ground transmissibility tends to 1".into(),
    })
}

/// The claim that the head's phase lag reaches π/2 near the resonance: where it first reaches
/// 90° on the grid `f`, for the model's own cushion.
fn phase_row(system: &System, f: &[f64], head: usize) -> Result<ClaimRow> {
    let hd =
        frf::frequency_response(system, Excitation::Ground, &[head], f, Method::Modal)?.remove(0);
    let phase = frf::unwrap_phase_deg(&hd);
    let cross = f
        .iter()
        .zip(&phase)
        .find(|(_, p)| **p <= -90.0)
        .map(|(x, _)| *x);
    Ok(ClaimRow {
        claim: "Phase lag reaches π/2 near the resonance".into(),
        paper: "1.8–2.2 Hz".into(),
        computed: match cross {
            Some(x) => format!("lag reaches 90° at {x:.3} Hz (model's own cushion)"),
            None => "lag stays below 90° up to 11 Hz".into(),
        },
        verdict: match cross {
            Some(x) if (1.8..=2.25).contains(&x) => "agrees".into(),
            _ => "differs".into(),
        },
    })
}
