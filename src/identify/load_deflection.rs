//! The load–deflection (hysteresis) test: an indenter pressed into the cushion and withdrawn,
//! force against deflection on the way in and out.
//!
//! The stiffness the model needs is the slope of the loading curve where the occupant sits: at
//! the force the cushion carries in the model's static equilibrium (the weight above it, the
//! occupant scaled to the client's body mass), found by the model itself
//! ([`cushion_static_load_n`]). The sag is where the loading curve reaches that force. The
//! hysteresis loss is the area between loading and unloading over the area under loading.
//!
//! A quasi-static test measures no viscous damping: its loss is rate-independent. The damping
//! reported beside it is the viscous damping that dissipates the same energy per cycle at the
//! natural frequency of the occupant's load on that stiffness, c = η k / ω (loss factor
//! η = loss / (2π × the elastic energy at the peak)), and is labelled as such.

use crate::error::{Error, InputError, Location, Result};
use crate::model::system::System;
use crate::model::Model;
use serde::Serialize;

/// A load–deflection record, loading then unloading, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadDeflectionRecord {
    /// Where it came from, for messages.
    pub source: String,
    /// Deflection, m (0 at first contact).
    pub deflection_m: Vec<f64>,
    /// Force, N.
    pub force_n: Vec<f64>,
    /// Each row's 1-based line in the file (empty: the header, then one line a row).
    pub lines: Vec<usize>,
}

/// Reads `deflection_mm` or `deflection_m`, and `force_n`.
pub fn read(text: &str, source: &str) -> Result<LoadDeflectionRecord> {
    let (mut cols, lines) = super::read_columns(
        text,
        source,
        &[
            &[("deflection_mm", 1e-3), ("deflection_m", 1.0)],
            &[("force_n", 1.0)],
        ],
    )?;
    let force_n = cols.pop().expect("two columns");
    let deflection_m = cols.pop().expect("two columns");
    Ok(LoadDeflectionRecord {
        source: source.to_string(),
        deflection_m,
        force_n,
        lines,
    })
}

/// The force the cushion carries at the model's static equilibrium, N: its stiffness times its
/// static compression under gravity (the weight of what sits on it).
pub fn cushion_static_load_n(model: &Model) -> Result<f64> {
    let system = System::assemble(model);
    let y = system
        .static_deflection()
        .ok_or_else(|| Error::Numerical("the model has no static equilibrium".into()))?;
    let sag = -system.cushion_incidence().dot(&y);
    Ok(model.cushion().stiffness_n_per_m * sag)
}

/// What the load–deflection test gives at the occupant's load (a document writes every field
/// but the load's mass, which is its catalogue row's test mass).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoadDeflectionFit {
    /// The load the cushion carries, N.
    pub load_n: f64,
    /// The loading curve's slope there (least squares over the samples within ±15 % of the
    /// load), N/m, with its 95 % interval.
    pub stiffness_n_per_m: super::Estimate,
    /// The loading curve's deflection at the load, m.
    pub sag_m: f64,
    /// The secant stiffness load / sag, N/m.
    pub secant_stiffness_n_per_m: f64,
    /// Energy put in on loading, J.
    pub loading_energy_j: f64,
    /// Energy lost over the cycle (the loop's area), J.
    pub loss_j: f64,
    /// Loss over loading energy.
    pub hysteresis_loss: f64,
    /// The loss factor η = loss / (2π × the elastic energy at the peak).
    pub loss_factor: f64,
    /// The viscous damping that loses as much per cycle at `natural_frequency_hz`, N·s/m.
    pub equivalent_damping_n_s_per_m: f64,
    /// The natural frequency of the load's mass (load / g) on the tangent stiffness, Hz.
    pub natural_frequency_hz: f64,
    /// The equivalent damping ratio, η / 2.
    pub damping_ratio: f64,
    /// r.m.s. of the local line's residual, N.
    pub residual_rms_n: f64,
    /// The mass the load stands for, kg (load / g).
    #[serde(skip)]
    pub load_mass_kg: f64,
}

impl LoadDeflectionRecord {
    /// Splits at the deepest deflection; checks that loading is monotonic.
    fn split(&self) -> std::result::Result<usize, InputError> {
        let n = self.deflection_m.len();
        let src = || Location::new(&self.source);
        if n < 6 {
            return Err(InputError::new(format!(
                "the load–deflection record has {n} rows, too few"
            ))
            .at(src())
            .hint("give the loading and the unloading curve, a few dozen rows each"));
        }
        let top = (0..n).fold(0, |b, i| {
            if self.deflection_m[i] > self.deflection_m[b] {
                i
            } else {
                b
            }
        });
        let fmax = self.force_n.iter().copied().fold(f64::MIN, f64::max);
        if top < 3 || fmax <= 0.0 {
            return Err(InputError::new("the record does not load the cushion")
                .at(src())
                .hint("start at first contact (deflection 0), press in to beyond the occupant's load, then withdraw"));
        }
        let tol = 0.005 * fmax;
        for i in 1..=top {
            let (d0, d1) = (self.deflection_m[i - 1], self.deflection_m[i]);
            let (f0, f1) = (self.force_n[i - 1], self.force_n[i]);
            // Data line i + 2: the header is line 1 (comments and blanks aside, as read).
            if d1 < d0 || f1 < f0 - tol {
                return Err(InputError::new(format!(
                    "the loading curve is not monotonic at row {}: {} mm, {} N after {} mm, {} N",
                    i + 1,
                    d1 * 1e3,
                    f1,
                    d0 * 1e3,
                    f0
                ))
                .at(src().line(self.lines.get(i).copied().unwrap_or(i + 2)))
                .hint("give loading rows in order of increasing deflection (force rising with it), then the unloading rows; drop settling pauses or repeated cycles"));
            }
        }
        Ok(top)
    }
}

/// Trapezoid area under f(d) along the path (signed by the direction of d).
fn area(d: &[f64], f: &[f64]) -> f64 {
    d.windows(2)
        .zip(f.windows(2))
        .map(|(dd, ff)| (dd[1] - dd[0]) * 0.5 * (ff[0] + ff[1]))
        .sum()
}

/// The stiffness, sag and hysteresis at `load_n`.
pub fn fit(record: &LoadDeflectionRecord, load_n: f64) -> Result<LoadDeflectionFit> {
    let top = record.split()?;
    let d = &record.deflection_m;
    let f = &record.force_n;
    let fmax = f[..=top].iter().copied().fold(f64::MIN, f64::max);
    if load_n > fmax {
        return Err(InputError::new(format!(
            "the loading curve stops at {:.0} N, below the occupant's load of {:.0} N",
            fmax, load_n
        ))
        .at(Location::new(&record.source))
        .hint("load the cushion beyond the occupant's share of the body weight, or check the body mass the load was worked out for")
        .into());
    }
    // Sag: the loading curve's deflection at the load (linear interpolation).
    let j = (1..=top)
        .find(|&i| f[i] >= load_n)
        .expect("the loading curve reaches the load");
    let w = (load_n - f[j - 1]) / (f[j] - f[j - 1]).max(1e-300);
    let sag = d[j - 1] + w.clamp(0.0, 1.0) * (d[j] - d[j - 1]);
    // Tangent: least squares over the loading samples within ±15 % of the load.
    let pts: Vec<(f64, f64)> = (0..=top)
        .filter(|&i| (f[i] - load_n).abs() <= 0.15 * load_n)
        .map(|i| (d[i], f[i]))
        .collect();
    if pts.len() < 3 {
        return Err(InputError::new(format!(
            "only {} loading samples lie within 15 % of the occupant's load ({:.0} N)",
            pts.len(),
            load_n
        ))
        .at(Location::new(&record.source))
        .hint("record the loading curve more densely (a sample every millimetre or every few newtons)")
        .into());
    }
    let nf = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / nf,
        pts.iter().map(|p| p.1).sum::<f64>() / nf,
    );
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    if sxx <= 0.0 {
        return Err(
            InputError::new("the loading samples near the load share one deflection")
                .at(Location::new(&record.source))
                .hint("check the deflection column")
                .into(),
        );
    }
    let k = sxy / sxx;
    let rss: f64 = pts
        .iter()
        .map(|p| (p.1 - my - k * (p.0 - mx)).powi(2))
        .sum();
    let dof = (nf - 2.0).max(1.0);
    let sk = (rss / dof / sxx).sqrt();
    let t = student_t95(dof as usize);
    let loading_energy = area(&d[..=top], &f[..=top]);
    let unloading_energy = -area(&d[top..], &f[top..]);
    let loss = loading_energy - unloading_energy;
    let dmax = d[top];
    let elastic_peak = 0.5 * f[top] * dmax;
    let eta = loss / (2.0 * std::f64::consts::PI * elastic_peak);
    let g = crate::STANDARD_GRAVITY_M_S2;
    let load_mass = load_n / g;
    let wn = (k.max(0.0) / load_mass).sqrt();
    Ok(LoadDeflectionFit {
        load_n,
        stiffness_n_per_m: super::Estimate {
            value: k,
            low: k - t * sk,
            high: k + t * sk,
        },
        sag_m: sag,
        secant_stiffness_n_per_m: load_n / sag,
        loading_energy_j: loading_energy,
        loss_j: loss,
        hysteresis_loss: loss / loading_energy,
        loss_factor: eta,
        equivalent_damping_n_s_per_m: eta * k / wn,
        natural_frequency_hz: wn / (2.0 * std::f64::consts::PI),
        damping_ratio: eta / 2.0,
        residual_rms_n: (rss / nf).sqrt(),
        load_mass_kg: load_mass,
    })
}

/// The two-sided 95 % point of Student's t with `dof` degrees of freedom (table to 30, then the
/// normal's with the first correction term).
fn student_t95(dof: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match dof {
        0 => f64::INFINITY,
        d if d <= 30 => T[d - 1],
        d => {
            let z = super::drop::Z95;
            z + (z.powi(3) + z) / (4.0 * d as f64)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear spring with a constant friction band: loading F = k x + F_f, unloading
    /// F = k x − F_f. Tangent k, sag (L − F_f)/k, loss 2 F_f X over loading k X²/2 + F_f X.
    #[test]
    fn friction_band_spring_closed_form() {
        let (k, ff, xmax) = (80_000.0, 40.0, 0.03);
        let n = 301;
        let mut d = Vec::new();
        let mut f = Vec::new();
        for i in 0..n {
            let x = xmax * i as f64 / (n - 1) as f64;
            d.push(x);
            f.push(k * x + ff);
        }
        for i in (0..n).rev() {
            let x = xmax * i as f64 / (n - 1) as f64;
            d.push(x);
            f.push(k * x - ff);
        }
        let r = LoadDeflectionRecord {
            source: "test".into(),
            deflection_m: d,
            force_n: f,
            lines: Vec::new(),
        };
        let load = 800.0;
        let fit = fit(&r, load).unwrap();
        assert!((fit.stiffness_n_per_m.value / k - 1.0).abs() < 1e-9);
        assert!((fit.sag_m - (load - ff) / k).abs() < 1e-9);
        assert!((fit.loss_j - 2.0 * ff * xmax).abs() < 1e-9);
        let loading = 0.5 * k * xmax * xmax + ff * xmax;
        assert!((fit.hysteresis_loss - 2.0 * ff * xmax / loading).abs() < 1e-9);
    }

    #[test]
    fn non_monotonic_loading_is_refused_with_its_row() {
        let r = LoadDeflectionRecord {
            source: "ld.csv".into(),
            deflection_m: vec![0.0, 0.001, 0.002, 0.0015, 0.003, 0.004, 0.002, 0.0],
            force_n: vec![0.0, 100.0, 200.0, 150.0, 300.0, 400.0, 150.0, 0.0],
            lines: Vec::new(),
        };
        let e = fit(&r, 250.0).unwrap_err();
        let text = e.to_string();
        assert!(text.contains("not monotonic at row 4"), "{text}");
    }

    #[test]
    fn the_paper_model_carries_seat_and_occupant() {
        let model = Model::built_in("weerapong2021").unwrap();
        let load = cushion_static_load_n(&model).unwrap();
        // Pelvis to head 81.33 kg and the 1.5 kg seat stand on the cushion (catalog file).
        let expect = (81.33 + 1.5) * crate::STANDARD_GRAVITY_M_S2;
        assert!((load / expect - 1.0).abs() < 1e-9, "{load} vs {expect}");
    }
}
