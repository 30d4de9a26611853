//! The paper's claims beside what the model computes, evaluated live (for the report).
//! docs/validation.md discusses each row at length; this module recomputes the numbers so that
//! a report on another model or a what-if says honestly where it departs.

use crate::design::catalog::Catalog;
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
    let mut rows = Vec::new();
    let with = |k: f64, c: f64| model.with_cushion(k, c);
    let mut peaks = Vec::new();
    for c in &catalog.cushions {
        let (f, m) = peak(
            &with(c.stiffness_n_per_m, c.damping_n_s_per_m)?,
            head,
            0.5,
            20.0,
        )?;
        peaks.push((c, f, m));
    }
    let lo = peaks.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let hi = peaks.iter().map(|p| p.1).fold(0.0, f64::max);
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
        .max_by(|a, b| a.2.total_cmp(&b.2))
        .expect("a catalogue is never empty");
    let lowest = peaks
        .iter()
        .min_by(|a, b| a.2.total_cmp(&b.2))
        .expect("a catalogue is never empty");
    rows.push(ClaimRow {
        claim: "Highest head peak".into(),
        paper: "Meridian Wave, at 2 Hz".into(),
        computed: format!("{}, {:.3} at {:.3} Hz", highest.0.name, highest.2, highest.1),
        verdict: if highest.0.id == "meridian-wave" {
            "agrees".into()
        } else {
            "differs: the softest cushion's lower resonance has the lowest damping ratio; a 0.1 Hz grid misses its peak (docs/validation.md §2)".into()
        },
    });
    rows.push(ClaimRow {
        claim: "Lowest head peak".into(),
        paper: "Comfort Mate Foam, at 2.1 Hz".into(),
        computed: format!("{}, {:.3} at {:.3} Hz", lowest.0.name, lowest.2, lowest.1),
        verdict: if lowest.0.id == "comfort-mate" {
            "agrees".into()
        } else {
            "differs".into()
        },
    });
    // Lower damping, higher peak: count the pairs ordered the other way.
    let mut discordant = Vec::new();
    for a in &peaks {
        for b in &peaks {
            if a.0.damping_n_s_per_m < b.0.damping_n_s_per_m && a.2 < b.2 {
                discordant.push(format!("{} / {}", a.0.id, b.0.id));
            }
        }
    }
    rows.push(ClaimRow {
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
    });
    // Figure 2: head-to-pelvis ratio over 0.5–11 Hz, for the model's own cushion.
    let system = System::assemble(model);
    let f = frf::frequency_grid(0.5, 11.0, 2000, Spacing::Log)?;
    let h = frf::frequency_response(
        &system,
        Excitation::Ground,
        &[head, pelvis],
        &f,
        Method::Modal,
    )?;
    let ratio: Vec<f64> = h[0]
        .iter()
        .zip(&h[1])
        .map(|(a, b)| (a / b).norm())
        .collect();
    let i = frf::peak_index(&ratio).unwrap_or(0);
    rows.push(ClaimRow {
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
    });
    let undamped = modal::undamped_modes(&system)?;
    let damped = modal::damp(&ModalExpansion::new(&system)?);
    let oscillating = damped
        .iter()
        .filter(|d| d.damped_frequency_hz > 0.0)
        .count();
    rows.push(ClaimRow {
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
    });
    let t = frf::direct_response(&system, Excitation::Ground, 0.1)?[head].norm();
    let r = frf::direct_response(&system, Excitation::Force(chassis), 0.1)?[chassis].norm();
    let k_ground: f64 = system.ground_stiffness.iter().sum();
    rows.push(ClaimRow {
        claim: "Low-frequency response".into(),
        paper: "roughly 1/k".into(),
        computed: format!(
            "|H91| = {t:.4} at 0.1 Hz (→ 1); chassis receptance {r:.4e} m/N against 1/k_tires = {:.4e}",
            1.0 / k_ground
        ),
        verdict: "partly: 1/k holds for the receptance per unit force, the ground transmissibility tends to 1".into(),
    });
    let hd =
        frf::frequency_response(&system, Excitation::Ground, &[head], &f, Method::Modal)?.remove(0);
    let phase = frf::unwrap_phase_deg(&hd);
    let cross = f
        .iter()
        .zip(&phase)
        .find(|(_, p)| **p <= -90.0)
        .map(|(x, _)| *x);
    rows.push(ClaimRow {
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
    });
    Ok(Some(rows))
}
