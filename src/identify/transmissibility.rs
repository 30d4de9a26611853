//! The shaker test: the cushion between a vibrating platform and what rests on it, and its
//! transmissibility T(ω) = top / base (accelerations, vertical).
//!
//! Two arrangements, one fit:
//!
//! * **the rig**: a rigid mass m on the cushion on a platform. The mass on a linear spring and
//!   damper has T(ω) = (k + jωc) / (k − mω² + jωc).
//! * **in the chair**: the chair frame (the cushion's lower end in the model) and the seat pad
//!   (its upper end), with the occupant above known from the model. With z = k + jωc and the
//!   dynamic stiffness D₀(jω) of everything above the cushion without it (the cushion's lower end
//!   held), D = D₀ + z e eᵀ and the force of the moving frame f = z e + f_b (f_b: any other link
//!   from the frame into the body). Sherman–Morrison gives T = eᵀD⁻¹f = (z α + β)/(1 + z α), with
//!   α = eᵀD₀⁻¹e and β = eᵀD₀⁻¹f_b worked out once per frequency. The rig is the case
//!   α = −1/(mω²), β = 0.
//!
//! **The estimate** is Welch's H1: the record cut into Hann-windowed segments overlapping by half,
//! each segment's mean removed, Ĥ = P_xy / P_xx (cross-spectrum over the base's auto-spectrum,
//! averaged over the segments), with the coherence γ² = |P_xy|² / (P_xx P_yy) — the conventions of
//! `scipy.signal.csd` and `scipy.signal.coherence` with their defaults (window `hann`, half
//! overlap, `detrend='constant'`). H1 is unbiased by noise on the top channel and biased low by
//! noise on the base channel by S_nn/S_xx (Bendat & Piersol, *Random Data*, 4th ed., 2010, §9.1).
//!
//! **The fit** is weighted least squares over the bins of the band where γ² is at least the
//! threshold. A segment's window smears the spectrum: the expected cross-spectrum at bin k is
//! ∫ |W(f_k − f)|² S_xx(f) T(f) df, so with a base spectrum locally flat across the window's main
//! lobe (assumption) the estimate's expectation is the model smoothed by the window's power kernel
//! |W|². The model is compared with that (the kernel sampled at an eighth of a bin over ±8 bins),
//! not with T itself: near a lightly damped resonance the smearing would otherwise bias c by
//! several per cent (relative bias ≈ (4/3)(Δf/B)² at the peak, B the half-power bandwidth). Each
//! bin's real and imaginary parts are weighted by the H1 estimate's random error,
//! var(Ĥ − H) ≈ (1 − γ²)|H|² / (γ² n_d) with n_d segments (Bendat & Piersol, eq. 9.90), and the
//! fit is Levenberg–Marquardt over (ln k, ln c).
//!
//! **The intervals** (95 %) are the sandwich covariance s² A⁻¹ B A⁻¹ of the weighted residuals
//! (A = JᵀJ, B = JᵀRJ), with s² the residuals' own mean square (so that a misfit widens them) and
//! R the correlation of neighbouring bins' errors: for a window w the DFT coefficients of white
//! noise at bins k and k + j correlate by ρ_j = Σ w² e^(−2πijn/N) / Σ w², and the product of the
//! base's and the noise's coefficients by ρ_j² (4/9 and 1/36 for Hann). Without R the intervals
//! would be about 30 % too narrow.

use crate::error::{Error, Input, InputError, Location, Result};
use crate::identify::drop::{Estimate, Z95};
use crate::model::{End, Model};
use nalgebra::{DMatrix, DVector, Matrix2, Vector2};
use num_complex::Complex64;
use serde::{Serialize, Serializer};
use std::f64::consts::PI;

/// A shaker record: the platform's (or chair frame's) and the top's (mass or seat pad's)
/// vertical accelerations, m/s², at uniform times.
#[derive(Debug, Clone, PartialEq)]
pub struct ShakerRecord {
    /// Where it came from (a file path), for messages.
    pub source: String,
    /// Sample times, s.
    pub times_s: Vec<f64>,
    /// The base's acceleration, m/s².
    pub base_m_s2: Vec<f64>,
    /// The top's acceleration, m/s².
    pub top_m_s2: Vec<f64>,
    /// Each sample's 1-based line in the file (empty: the header, then one line a sample).
    pub lines: Vec<usize>,
}

/// The fewest segments the estimate averages (n_d): below this the coherence means little.
pub const MIN_SEGMENTS: usize = 8;
/// The shortest segment, samples.
pub const MIN_SEGMENT_LEN: usize = 64;
/// The default coherence threshold of the fitted bins.
pub const DEFAULT_MIN_COHERENCE: f64 = 0.9;
/// Above this ratio of the residual to the noise the coherence predicts, the linear model is
/// called an equivalent cushion (the drop test's limit).
pub const RESIDUAL_OVER_NOISE_LIMIT: f64 = 2.0;
/// The kernel's reach, bins either side, and its samples a bin.
const KERNEL_BINS: usize = 8;
const KERNEL_STEPS: usize = 8;

impl ShakerRecord {
    /// Checks the record (enough samples, increasing and uniform time, a moving base) and
    /// returns its sample rate, Hz.
    pub fn check(&self) -> std::result::Result<f64, InputError> {
        let src = || Location::new(&self.source);
        let line = |i: usize| self.lines.get(i).copied().unwrap_or(i + 2);
        let n = self.times_s.len();
        if n < MIN_SEGMENTS * MIN_SEGMENT_LEN / 2 {
            return Err(InputError::new(format!(
                "the record has {n} samples, too few for a transmissibility estimate"
            ))
            .at(src())
            .hint(format!(
                "record at least {} samples (a minute or more at several hundred Hz)",
                MIN_SEGMENTS * MIN_SEGMENT_LEN
            )));
        }
        for i in 1..n {
            if self.times_s[i] <= self.times_s[i - 1] {
                return Err(InputError::new(format!(
                    "time does not increase at sample {} ({} s after {} s)",
                    i + 1,
                    self.times_s[i],
                    self.times_s[i - 1]
                ))
                .at(src().line(line(i)).field("time_s"))
                .hint("sort the record by time and drop repeated samples"));
            }
        }
        let dt = (self.times_s[n - 1] - self.times_s[0]) / (n - 1) as f64;
        for i in 1..n {
            let step = self.times_s[i] - self.times_s[i - 1];
            if (step - dt).abs() > 0.01 * dt {
                return Err(InputError::new(format!(
                    "the sampling is not uniform: {} s between samples {} and {}, {} s on average",
                    step,
                    i,
                    i + 1,
                    dt
                ))
                .at(src().line(line(i)).field("time_s"))
                .hint(
                    "give the record at a fixed sample rate (resample it, or fill dropped samples)",
                ));
            }
        }
        let spread = |v: &[f64]| {
            let m = v.iter().sum::<f64>() / v.len() as f64;
            (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
        };
        if spread(&self.base_m_s2) == 0.0 {
            return Err(InputError::new("the base does not move: its acceleration is constant")
                .at(src().field("base_z_m_s2"))
                .hint("record while the platform (or the chair) vibrates, with broadband excitation over the band"));
        }
        Ok(1.0 / dt)
    }
}

/// The periodic Hann window of `len` samples (scipy's `get_window('hann', len)`).
pub fn hann(len: usize) -> Vec<f64> {
    (0..len)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / len as f64).cos())
        .collect()
}

/// Welch's spectra of a record pair.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectra {
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Samples a segment.
    pub segment_len: usize,
    /// Segments averaged, n_d.
    pub segments: usize,
    /// Bin frequencies, Hz: k fs / N, k = 0 … N/2.
    pub frequency_hz: Vec<f64>,
    /// Ĥ = P_xy / P_xx at each bin.
    pub h1: Vec<Complex64>,
    /// γ² at each bin.
    pub coherence: Vec<f64>,
    /// The base's one-sided power spectral density, (m/s²)²/Hz.
    pub base_psd: Vec<f64>,
    /// The top's, (m/s²)²/Hz.
    pub top_psd: Vec<f64>,
}

/// Welch's H1 estimate of y over x (module documentation): Hann segments of `segment_len`
/// overlapping by half (⌊N/2⌋), each segment's mean removed.
pub fn welch_h1(x: &[f64], y: &[f64], sample_rate_hz: f64, segment_len: usize) -> Result<Spectra> {
    let n = x.len().min(y.len());
    if segment_len < 2 || segment_len > n {
        return Err(Error::Numerical(format!(
            "a segment of {segment_len} samples for a record of {n}"
        )));
    }
    let overlap = segment_len / 2;
    let step = segment_len - overlap;
    let segments = (n - segment_len) / step + 1;
    let window = hann(segment_len);
    let mut planner = rustfft::FftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(segment_len);
    let bins = segment_len / 2 + 1;
    let mut pxy = vec![Complex64::new(0.0, 0.0); bins];
    let mut pxx = vec![0.0; bins];
    let mut pyy = vec![0.0; bins];
    let mut bx = vec![Complex64::new(0.0, 0.0); segment_len];
    let mut by = vec![Complex64::new(0.0, 0.0); segment_len];
    for s in 0..segments {
        let (xs, ys) = (
            &x[s * step..s * step + segment_len],
            &y[s * step..s * step + segment_len],
        );
        let mx = xs.iter().sum::<f64>() / segment_len as f64;
        let my = ys.iter().sum::<f64>() / segment_len as f64;
        for i in 0..segment_len {
            bx[i] = Complex64::new((xs[i] - mx) * window[i], 0.0);
            by[i] = Complex64::new((ys[i] - my) * window[i], 0.0);
        }
        fft.process(&mut bx);
        fft.process(&mut by);
        for k in 0..bins {
            pxy[k] += bx[k].conj() * by[k];
            pxx[k] += bx[k].norm_sqr();
            pyy[k] += by[k].norm_sqr();
        }
    }
    // One-sided density scaling (scipy's `scaling='density'`): 1/(fs Σw²), doubled off DC and
    // Nyquist; it cancels in Ĥ and γ².
    let w2: f64 = window.iter().map(|w| w * w).sum();
    let scale = 1.0 / (sample_rate_hz * w2 * segments as f64);
    let one_sided = |k: usize| {
        if k == 0 || (segment_len % 2 == 0 && k == segment_len / 2) {
            1.0
        } else {
            2.0
        }
    };
    let mut h1 = Vec::with_capacity(bins);
    let mut coherence = Vec::with_capacity(bins);
    for k in 0..bins {
        if pxx[k] > 0.0 {
            h1.push(pxy[k] / pxx[k]);
        } else {
            h1.push(Complex64::new(0.0, 0.0));
        }
        coherence.push(if pxx[k] > 0.0 && pyy[k] > 0.0 {
            (pxy[k].norm_sqr() / (pxx[k] * pyy[k])).min(1.0)
        } else {
            0.0
        });
    }
    Ok(Spectra {
        sample_rate_hz,
        segment_len,
        segments,
        frequency_hz: (0..bins)
            .map(|k| k as f64 * sample_rate_hz / segment_len as f64)
            .collect(),
        h1,
        coherence,
        base_psd: (0..bins).map(|k| pxx[k] * scale * one_sided(k)).collect(),
        top_psd: (0..bins).map(|k| pyy[k] * scale * one_sided(k)).collect(),
    })
}

/// What carries the cushion: a rigid mass on a rig, or the model's seat and occupant in the
/// chair.
#[derive(Debug, Clone, PartialEq)]
pub struct Carrier {
    kind: CarrierKind,
    /// The mass the natural frequency and damping ratio are stated at, kg: the rig's mass, or
    /// the load the cushion carries in the model over g.
    pub test_mass_kg: f64,
}

#[derive(Debug, Clone, PartialEq)]
enum CarrierKind {
    Mass,
    /// Everything above the cushion, its lower end held: mass diagonal, K₀ and C₀ (the links
    /// from the lower end on the diagonal), those links' drive k_b, c_b, and the cushion's upper
    /// end's index.
    Chair {
        mass_kg: DVector<f64>,
        stiffness: DMatrix<f64>,
        damping: DMatrix<f64>,
        drive_stiffness: DVector<f64>,
        drive_damping: DVector<f64>,
        upper: usize,
    },
}

/// Checks a test mass: positive and finite.
pub fn check_mass(mass_kg: f64) -> std::result::Result<(), InputError> {
    if !(mass_kg.is_finite() && mass_kg > 0.0) {
        return Err(
            InputError::new(format!("the test mass must be positive, not {mass_kg} kg"))
                .at(Location::of(Input::TestMass))
                .hint("give the rigid mass resting on the cushion, for example 50kg"),
        );
    }
    Ok(())
}

impl Carrier {
    /// A rigid mass on the cushion.
    pub fn mass(mass_kg: f64) -> Result<Carrier> {
        check_mass(mass_kg)?;
        Ok(Carrier {
            kind: CarrierKind::Mass,
            test_mass_kg: mass_kg,
        })
    }

    /// The model's seat and occupant on the cushion, the cushion's lower end (the chair frame)
    /// the base. Refused when something above the cushion is also tied to the ground (its
    /// motion would then be an input the record does not hold).
    pub fn in_chair(model: &Model) -> Result<Carrier> {
        let n = model.masses().len();
        let ci = model.cushion_link_index();
        let cushion = &model.links()[ci];
        let base = match cushion.from {
            End::Mass(i) => Some(i),
            End::Ground => None,
        };
        let End::Mass(up) = cushion.to else {
            return Err(Error::Numerical(
                "the cushion's upper end is the ground".into(),
            ));
        };
        let dofs: Vec<usize> = (0..n).filter(|&i| Some(i) != base).collect();
        let ns = dofs.len();
        let at = |i: usize| dofs.iter().position(|&d| d == i);
        let mut k = DMatrix::zeros(ns, ns);
        let mut c = DMatrix::zeros(ns, ns);
        let mut kb = DVector::zeros(ns);
        let mut cb = DVector::zeros(ns);
        for (li, link) in model.links().iter().enumerate() {
            if li == ci {
                continue;
            }
            let (kl, cl) = (link.stiffness_n_per_m, link.damping_n_s_per_m);
            let is_base = |e: End| match e {
                End::Ground => base.is_none(),
                End::Mass(i) => Some(i) == base,
            };
            let sub = |e: End| match e {
                End::Mass(i) => at(i),
                End::Ground => None,
            };
            match (sub(link.from), sub(link.to)) {
                (Some(i), Some(j)) => {
                    for (m, v) in [(&mut k, kl), (&mut c, cl)] {
                        m[(i, i)] += v;
                        m[(j, j)] += v;
                        m[(i, j)] -= v;
                        m[(j, i)] -= v;
                    }
                }
                (Some(i), None) | (None, Some(i)) => {
                    let other = if sub(link.from).is_some() {
                        link.to
                    } else {
                        link.from
                    };
                    if !is_base(other) {
                        return Err(InputError::new(format!(
                            "link `{}` ties `{}`, above the cushion, to the ground: a seat-pad record holds the chair frame's motion, not the ground's",
                            link.id,
                            model.masses()[dofs[i]].id
                        ))
                        .at(Location::of(Input::Model))
                        .hint("identify in the chair with a model whose seat and occupant rest on the cushion and the frame only, or test the cushion on a rig with a rigid mass")
                        .into());
                    }
                    k[(i, i)] += kl;
                    c[(i, i)] += cl;
                    kb[i] += kl;
                    cb[i] += cl;
                }
                (None, None) => {}
            }
        }
        let load_n = crate::identify::load_deflection::cushion_static_load_n(model)?;
        Ok(Carrier {
            kind: CarrierKind::Chair {
                mass_kg: DVector::from_iterator(
                    ns,
                    dofs.iter().map(|&i| model.masses()[i].mass_kg),
                ),
                stiffness: k,
                damping: c,
                drive_stiffness: kb,
                drive_damping: cb,
                upper: at(up).expect("the upper end is above the cushion"),
            },
            test_mass_kg: load_n / crate::STANDARD_GRAVITY_M_S2,
        })
    }

    /// (α, β) at angular frequency ω > 0 (module documentation).
    fn alpha_beta(&self, w: f64) -> Result<(Complex64, Complex64)> {
        match &self.kind {
            CarrierKind::Mass => Ok((
                Complex64::new(-1.0 / (self.test_mass_kg * w * w), 0.0),
                Complex64::new(0.0, 0.0),
            )),
            CarrierKind::Chair {
                mass_kg,
                stiffness,
                damping,
                drive_stiffness,
                drive_damping,
                upper,
            } => {
                let ns = mass_kg.len();
                let jw = Complex64::new(0.0, w);
                let d = DMatrix::from_fn(ns, ns, |i, j| {
                    let m = if i == j { mass_kg[i] } else { 0.0 };
                    Complex64::new(stiffness[(i, j)] - w * w * m, 0.0) + jw * damping[(i, j)]
                });
                let mut rhs = DMatrix::zeros(ns, 2);
                rhs[(*upper, 0)] = Complex64::new(1.0, 0.0);
                for i in 0..ns {
                    rhs[(i, 1)] = Complex64::new(drive_stiffness[i], 0.0) + jw * drive_damping[i];
                }
                let sol = d.lu().solve(&rhs).ok_or_else(|| {
                    Error::Numerical(format!(
                        "the body above the cushion is singular at {} Hz",
                        w / (2.0 * PI)
                    ))
                })?;
                Ok((sol[(*upper, 0)], sol[(*upper, 1)]))
            }
        }
    }

    /// T(f) for a cushion (k, c), directly (no smoothing).
    pub fn transmissibility(&self, k: f64, c: f64, frequency_hz: f64) -> Result<Complex64> {
        let w = 2.0 * PI * frequency_hz;
        let (a, b) = self.alpha_beta(w)?;
        Ok(t_of(k, c, w, a, b))
    }
}

fn t_of(k: f64, c: f64, w: f64, a: Complex64, b: Complex64) -> Complex64 {
    let z = Complex64::new(k, w * c);
    (z * a + b) / (1.0 + z * a)
}

/// What the fit is asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Samples a segment (None: the largest power of two giving at least 15 half-overlapping
    /// segments, at most 2¹⁶).
    pub segment_len: Option<usize>,
    /// The band fitted, Hz (None: 0.5–80 Hz, the objectives' ISO 2631-1 band, within three bins
    /// of DC and 80 % of Nyquist).
    pub band_hz: Option<(f64, f64)>,
    /// The least coherence γ² of a fitted bin.
    pub min_coherence: f64,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            segment_len: None,
            band_hz: None,
            min_coherence: DEFAULT_MIN_COHERENCE,
        }
    }
}

/// What the fit found.
#[derive(Debug, Clone, PartialEq)]
pub struct TransmissibilityFit {
    /// k, N/m, with its 95 % interval.
    pub stiffness_n_per_m: Estimate,
    /// c, N·s/m, with its 95 % interval.
    pub damping_n_s_per_m: Estimate,
    /// √(k/m)/2π at the test mass, Hz.
    pub natural_frequency_hz: f64,
    /// c / (2√(km)) at the test mass.
    pub damping_ratio: f64,
    /// The test mass (the rig's, or the cushion's load over g in the chair), kg.
    pub test_mass_kg: f64,
    /// The band fitted, Hz.
    pub band_hz: (f64, f64),
    /// Bins in the band, and of them those coherent enough to be fitted.
    pub bins_in_band: usize,
    /// Bins fitted.
    pub bins_used: usize,
    /// r.m.s. of |Ĥ − T̄| over the fitted bins (T̄ the window-smoothed model).
    pub residual_rms: f64,
    /// The weighted residual's r.m.s.: 1 when the misfit is the noise the coherence predicts.
    pub residual_over_noise: f64,
    /// The estimate.
    pub spectra: Spectra,
    /// The smoothed fitted model at each bin (0 outside the band).
    pub model_h: Vec<Complex64>,
    /// Whether each bin was fitted.
    pub used: Vec<bool>,
    /// Why the pair is an equivalent linear cushion only, or what limits the estimate.
    pub findings: Vec<String>,
    /// Levenberg–Marquardt iterations.
    pub iterations: usize,
}

impl TransmissibilityFit {
    /// True when the record shows more than one linear cushion can do.
    pub fn amplitude_dependent(&self) -> bool {
        self.residual_over_noise > RESIDUAL_OVER_NOISE_LIMIT
    }

    /// The spectra's resolution, Hz a bin.
    pub fn resolution_hz(&self) -> f64 {
        self.spectra.sample_rate_hz / self.spectra.segment_len as f64
    }

    /// The bins of the band fitted, in order.
    pub fn band_bins(&self) -> Vec<usize> {
        let f = &self.spectra.frequency_hz;
        (0..f.len())
            .filter(|&b| f[b] >= self.band_hz.0 && f[b] <= self.band_hz.1)
            .collect()
    }
}

/// As a document writes it: the pair and what it means at the test mass, the estimate's
/// resolution and bins, the verdict with its findings, and the spectra over the band fitted
/// (the estimate, its coherence and the fitted model, bin by bin, each bin marked fitted or not).
/// The test mass is the document's input, not written here.
impl Serialize for TransmissibilityFit {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        #[derive(Serialize)]
        struct Linearity<'a> {
            amplitude_dependent: bool,
            findings: &'a [String],
        }
        #[derive(Serialize)]
        struct Spectrum {
            frequency_hz: Vec<f64>,
            h1_re: Vec<f64>,
            h1_im: Vec<f64>,
            coherence: Vec<f64>,
            model_re: Vec<f64>,
            model_im: Vec<f64>,
            used: Vec<bool>,
        }
        #[derive(Serialize)]
        struct Written<'a> {
            stiffness_n_per_m: Estimate,
            damping_n_s_per_m: Estimate,
            natural_frequency_hz: f64,
            damping_ratio: f64,
            band_hz: (f64, f64),
            sample_rate_hz: f64,
            segment_len: usize,
            segments: usize,
            resolution_hz: f64,
            bins_in_band: usize,
            bins_used: usize,
            residual_rms: f64,
            residual_over_noise: f64,
            iterations: usize,
            linearity: Linearity<'a>,
            spectrum: Spectrum,
        }
        let sp = &self.spectra;
        let bins = self.band_bins();
        let each = |f: &dyn Fn(usize) -> f64| bins.iter().map(|&b| f(b)).collect::<Vec<f64>>();
        Written {
            stiffness_n_per_m: self.stiffness_n_per_m,
            damping_n_s_per_m: self.damping_n_s_per_m,
            natural_frequency_hz: self.natural_frequency_hz,
            damping_ratio: self.damping_ratio,
            band_hz: self.band_hz,
            sample_rate_hz: sp.sample_rate_hz,
            segment_len: sp.segment_len,
            segments: sp.segments,
            resolution_hz: self.resolution_hz(),
            bins_in_band: self.bins_in_band,
            bins_used: self.bins_used,
            residual_rms: self.residual_rms,
            residual_over_noise: self.residual_over_noise,
            iterations: self.iterations,
            linearity: Linearity {
                amplitude_dependent: self.amplitude_dependent(),
                findings: &self.findings,
            },
            spectrum: Spectrum {
                frequency_hz: each(&|b| sp.frequency_hz[b]),
                h1_re: each(&|b| sp.h1[b].re),
                h1_im: each(&|b| sp.h1[b].im),
                coherence: each(&|b| sp.coherence[b]),
                model_re: each(&|b| self.model_h[b].re),
                model_im: each(&|b| self.model_h[b].im),
                used: bins.iter().map(|&b| self.used[b]).collect(),
            },
        }
        .serialize(s)
    }
}

/// The default segment length for `n` samples.
pub fn default_segment_len(n: usize) -> usize {
    let mut len = MIN_SEGMENT_LEN;
    // 15 segments at half overlap need n ≥ 8 len.
    while len * 2 * 8 <= n && len * 2 <= 1 << 16 {
        len *= 2;
    }
    len
}

/// The window's power kernel |W(δ)|² at δ = j/KERNEL_STEPS bins, j = −R…R, normalised to sum 1.
fn kernel(window: &[f64]) -> Vec<f64> {
    let n = window.len() as f64;
    let reach = (KERNEL_BINS * KERNEL_STEPS) as i64;
    let mut out: Vec<f64> = (-reach..=reach)
        .map(|j| {
            let d = j as f64 / KERNEL_STEPS as f64;
            let mut s = Complex64::new(0.0, 0.0);
            for (i, w) in window.iter().enumerate() {
                s += Complex64::from_polar(*w, -2.0 * PI * d * i as f64 / n);
            }
            s.norm_sqr()
        })
        .collect();
    let total: f64 = out.iter().sum();
    for v in &mut out {
        *v /= total;
    }
    out
}

/// The correlation of the H1 errors at bins k and k + j: ρ_j² with ρ_j the window's
/// (module documentation), j = 0, 1, 2, ….
fn bin_correlation(window: &[f64], lags: usize) -> Vec<f64> {
    let n = window.len() as f64;
    let w2: f64 = window.iter().map(|w| w * w).sum();
    (0..=lags)
        .map(|j| {
            let r: f64 = window
                .iter()
                .enumerate()
                .map(|(i, w)| w * w * (2.0 * PI * j as f64 * i as f64 / n).cos())
                .sum::<f64>()
                / w2;
            r * r
        })
        .collect()
}

/// Fits (k, c) to the record's transmissibility.
pub fn fit(
    record: &ShakerRecord,
    carrier: &Carrier,
    options: &FitOptions,
) -> Result<TransmissibilityFit> {
    let fs = record.check()?;
    let len = segment_length(record, options.segment_len, fs)?;
    check_min_coherence(options.min_coherence)?;
    let spectra = welch_h1(&record.base_m_s2, &record.top_m_s2, fs, len)?;
    let df = fs / len as f64;
    let (lo, hi) = fitted_band(record, options.band_hz, fs, df)?;
    let k_lo = (lo / df).ceil() as usize;
    let k_hi = (hi / df).floor() as usize;
    let in_band: Vec<usize> = (k_lo..=k_hi).collect();
    let used_bins = coherent_bins(record, &spectra, &in_band, (lo, hi), options.min_coherence)?;
    let window = hann(len);
    let model = SmoothedModel::new(carrier, &window, (k_lo, k_hi), df)?;
    let weights = bin_weights(&spectra, &used_bins);
    let residual = |th: &[f64; 2]| -> Vec<f64> {
        let (k, c) = (th[0].exp(), th[1].exp());
        let mut r = Vec::with_capacity(2 * used_bins.len());
        for (i, &bin) in used_bins.iter().enumerate() {
            let e = (spectra.h1[bin] - model.at(k, c, bin)) * weights[i];
            r.push(e.re);
            r.push(e.im);
        }
        r
    };
    let m = carrier.test_mass_kg;
    let start = starting_point(&spectra, &used_bins, m, &residual);
    let (theta, res, jac, iterations) = levenberg_marquardt(&residual, start);
    let cov = sandwich_covariance(&jac, &res, &used_bins, &window)?;
    let sd = [cov[(0, 0)].max(0.0).sqrt(), cov[(1, 1)].max(0.0).sqrt()];
    let interval = |v: f64, s: f64| Estimate {
        value: v.exp(),
        low: (v - Z95 * s).exp(),
        high: (v + Z95 * s).exp(),
    };
    let (k, c) = (theta[0].exp(), theta[1].exp());
    let mut model_h = vec![Complex64::new(0.0, 0.0); spectra.h1.len()];
    let mut used = vec![false; spectra.h1.len()];
    for &bin in &in_band {
        model_h[bin] = model.at(k, c, bin);
    }
    for &bin in &used_bins {
        used[bin] = true;
    }
    let residual_rms = (used_bins
        .iter()
        .map(|&b| (spectra.h1[b] - model_h[b]).norm_sqr())
        .sum::<f64>()
        / used_bins.len() as f64)
        .sqrt();
    let natural_frequency_hz = (k / m).sqrt() / (2.0 * PI);
    let damping_ratio = c / (2.0 * (k * m).sqrt());
    let ratio = (sum_of_squares(&res) / res.len() as f64).sqrt();
    Ok(TransmissibilityFit {
        stiffness_n_per_m: interval(theta[0], sd[0]),
        damping_n_s_per_m: interval(theta[1], sd[1]),
        natural_frequency_hz,
        damping_ratio,
        test_mass_kg: m,
        band_hz: (lo, hi),
        bins_in_band: in_band.len(),
        bins_used: used_bins.len(),
        residual_rms,
        residual_over_noise: ratio,
        spectra,
        model_h,
        used,
        findings: fit_findings(ratio, natural_frequency_hz, damping_ratio, (lo, hi), df),
        iterations,
    })
}

/// The sum of the squares of `v`.
fn sum_of_squares(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>()
}

/// The Welch segment's samples: the one asked for or the default, refused when it leaves the
/// record fewer than [`MIN_SEGMENTS`] segments.
fn segment_length(record: &ShakerRecord, asked: Option<usize>, fs: f64) -> Result<usize> {
    let n = record.times_s.len();
    let len = match asked {
        Some(l) => {
            if l < MIN_SEGMENT_LEN || l > n || (n - l) / (l - l / 2) + 1 < MIN_SEGMENTS {
                return Err(InputError::new(format!(
                    "a segment of {l} samples leaves fewer than {MIN_SEGMENTS} segments in {n} samples (or is shorter than {MIN_SEGMENT_LEN})"
                ))
                .at(Location::of(Input::Segment))
                .hint(format!(
                    "give a segment of at most {} s, or a longer record",
                    crate::units::significant(
                        (2.0 * n as f64 / (MIN_SEGMENTS + 1) as f64).floor() / fs,
                        3
                    )
                ))
                .into());
            }
            l
        }
        None => default_segment_len(n),
    };
    if (n - len) / (len - len / 2) + 1 < MIN_SEGMENTS {
        return Err(InputError::new(format!(
            "the record has {n} samples, too few for {MIN_SEGMENTS} segments of {len}"
        ))
        .at(Location::new(&record.source))
        .hint("record longer: a minute or more of broadband vibration")
        .into());
    }
    Ok(len)
}

/// Refuses a coherence threshold γ² outside [0, 1).
fn check_min_coherence(min_coherence: f64) -> Result<()> {
    if !(0.0..1.0).contains(&min_coherence) {
        return Err(InputError::new(format!(
            "a coherence threshold of {min_coherence} is not between 0 and 1"
        ))
        .at(Location::of(Input::MinCoherence))
        .hint("give γ² between 0 and 1, for example 0.9")
        .into());
    }
    Ok(())
}

/// The band fitted, Hz: the one asked for, refused beyond what the record resolves (three bins
/// above 0 Hz, the kernel's reach below 80 % of Nyquist), or the default 0.5–80 Hz within that.
fn fitted_band(
    record: &ShakerRecord,
    asked: Option<(f64, f64)>,
    fs: f64,
    df: f64,
) -> Result<(f64, f64)> {
    let nyquist = fs / 2.0;
    // Bins 0–2 carry the segments' mean removal; the kernel reaches KERNEL_BINS past the top.
    let edge_lo = 3.0 * df;
    let edge_hi = 0.8 * nyquist - KERNEL_BINS as f64 * df;
    let (lo, hi) = match asked {
        Some((lo, hi)) => {
            if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
                return Err(
                    InputError::new(format!("the band {lo}–{hi} Hz is empty or reversed"))
                        .at(Location::of(Input::Band))
                        .hint("give 0 < low < high, for example 1..40Hz")
                        .into(),
                );
            }
            if lo < edge_lo || hi > edge_hi {
                return Err(InputError::new(format!(
                    "the band {}–{} Hz reaches beyond what the record resolves ({}–{} Hz: three bins above 0 Hz at {} Hz a bin, and 80 % of the Nyquist frequency)",
                    crate::units::significant(lo, 4),
                    crate::units::significant(hi, 4),
                    crate::units::significant(edge_lo, 4),
                    crate::units::significant(edge_hi, 4),
                    crate::units::significant(df, 4)
                ))
                .at(Location::of(Input::Band))
                .hint("narrow the band, record faster for a higher top, or longer (or with longer segments) for a lower bottom")
                .into());
            }
            (lo, hi)
        }
        None => (0.5f64.max(edge_lo), 80f64.min(edge_hi)),
    };
    if hi <= lo {
        return Err(InputError::new(format!(
            "the record resolves no band: {} Hz a bin at {} Hz",
            crate::units::significant(df, 4),
            crate::units::significant(fs, 4)
        ))
        .at(Location::new(&record.source))
        .hint("record faster (several hundred Hz) and longer (a minute or more)")
        .into());
    }
    Ok((lo, hi))
}

/// The bins of the band coherent enough to be fitted (γ² at least the threshold, Ĥ not 0),
/// refused when fewer than ten.
fn coherent_bins(
    record: &ShakerRecord,
    spectra: &Spectra,
    in_band: &[usize],
    (lo, hi): (f64, f64),
    min_coherence: f64,
) -> Result<Vec<usize>> {
    let used_bins: Vec<usize> = in_band
        .iter()
        .copied()
        .filter(|&k| spectra.coherence[k] >= min_coherence && spectra.h1[k].norm() > 0.0)
        .collect();
    if used_bins.len() < 10 {
        return Err(InputError::new(format!(
            "only {} of the {} bins in {}–{} Hz have a coherence of {} or more",
            used_bins.len(),
            in_band.len(),
            crate::units::significant(lo, 4),
            crate::units::significant(hi, 4),
            min_coherence
        ))
        .at(Location::new(&record.source))
        .hint("excite the base with broadband vibration over the band (not a single tone), check that both channels are the same test, or lower the coherence threshold")
        .into());
    }
    Ok(used_bins)
}

/// The carrier's transmissibility as the H1 estimate expects it: smoothed by the window's power
/// kernel, from the carrier's α and β on a grid of an eighth of a bin.
struct SmoothedModel {
    /// (ω, α, β, whether the frequency is negative) at each grid point; None at 0 Hz.
    grid: Vec<Option<(f64, Complex64, Complex64, bool)>>,
    /// The window's power kernel ([`kernel`]).
    kernel: Vec<f64>,
    /// The first grid point, in eighths of a bin.
    g_lo: i64,
}

impl SmoothedModel {
    /// The grid over the bins `k_lo..=k_hi` and the kernel's reach either side; a real system
    /// has T(−f) = conj T(f), and T(0) = 1 (everything above the cushion rests on it).
    fn new(
        carrier: &Carrier,
        window: &[f64],
        (k_lo, k_hi): (usize, usize),
        df: f64,
    ) -> Result<SmoothedModel> {
        let q = KERNEL_STEPS as i64;
        let reach = (KERNEL_BINS * KERNEL_STEPS) as i64;
        let g_lo = k_lo as i64 * q - reach;
        let g_hi = k_hi as i64 * q + reach;
        let grid = (g_lo..=g_hi)
            .map(|g| {
                if g == 0 {
                    return Ok(None);
                }
                let w = 2.0 * PI * g.unsigned_abs() as f64 * df / q as f64;
                carrier.alpha_beta(w).map(|(a, b)| Some((w, a, b, g < 0)))
            })
            .collect::<Result<_>>()?;
        Ok(SmoothedModel {
            grid,
            kernel: kernel(window),
            g_lo,
        })
    }

    /// The expected estimate at `bin` of the cushion (k, c).
    fn at(&self, k: f64, c: f64, bin: usize) -> Complex64 {
        let q = KERNEL_STEPS as i64;
        let reach = (KERNEL_BINS * KERNEL_STEPS) as i64;
        let centre = (bin as i64 * q - self.g_lo) as usize;
        let mut s = Complex64::new(0.0, 0.0);
        for (j, kv) in self.kernel.iter().enumerate() {
            let t = match self.grid[centre + j - reach as usize] {
                None => Complex64::new(1.0, 0.0),
                Some((w, a, b, negative)) => {
                    let t = t_of(k, c, w, a, b);
                    if negative {
                        t.conj()
                    } else {
                        t
                    }
                }
            };
            s += t * *kv;
        }
        s
    }
}

/// Each fitted bin's weight: √2 over the H1 estimate's random error, var(Ĥ − H) ≈
/// (1 − γ²)|H|² / (γ² n_d).
fn bin_weights(spectra: &Spectra, used_bins: &[usize]) -> Vec<f64> {
    let nd = spectra.segments as f64;
    used_bins
        .iter()
        .map(|&k| {
            let g2 = spectra.coherence[k];
            let var = (1.0 - g2).max(1e-12) / g2 * spectra.h1[k].norm_sqr() / nd;
            (2.0 / var).sqrt()
        })
        .collect()
}

/// The fit's start (ln k, ln c): the peak of |Ĥ| (T's peak is near f_n; its height gives ζ),
/// then the best of a 13 × 13 grid a factor 8 either way of it.
fn starting_point(
    spectra: &Spectra,
    used_bins: &[usize],
    m: f64,
    residual: &dyn Fn(&[f64; 2]) -> Vec<f64>,
) -> [f64; 2] {
    let (peak_bin, peak) = used_bins
        .iter()
        .map(|&k| (k, spectra.h1[k].norm()))
        .fold((used_bins[0], 0.0), |b, x| if x.1 > b.1 { x } else { b });
    let k0 = m * (2.0 * PI * spectra.frequency_hz[peak_bin]).powi(2);
    let zeta0 = if peak > 1.05 {
        (0.5 / (peak * peak - 1.0).sqrt()).clamp(0.02, 2.0)
    } else {
        0.5
    };
    let mut best = (f64::INFINITY, [0.0, 0.0]);
    for i in 0..13 {
        let k = k0 * 8f64.powf(-1.0 + 2.0 * i as f64 / 12.0);
        for j in 0..13 {
            let zeta = zeta0 * 8f64.powf(-1.0 + 2.0 * j as f64 / 12.0);
            let c = zeta * 2.0 * (k * m).sqrt();
            let th = [k.ln(), c.ln()];
            let cost = sum_of_squares(&residual(&th));
            if cost < best.0 {
                best = (cost, th);
            }
        }
    }
    best.1
}

/// The covariance of (ln k, ln c): the sandwich s² A⁻¹ B A⁻¹ with the neighbouring bins'
/// correlation in B and s² the residuals' own mean square.
fn sandwich_covariance(
    jac: &[[f64; 2]],
    res: &[f64],
    used_bins: &[usize],
    window: &[f64],
) -> Result<Matrix2<f64>> {
    let lags = 3;
    let corr = bin_correlation(window, lags);
    let mut a = Matrix2::<f64>::zeros();
    for row in jac {
        for p in 0..2 {
            for r in 0..2 {
                a[(p, r)] += row[p] * row[r];
            }
        }
    }
    let mut b = a;
    for (i, &bi) in used_bins.iter().enumerate() {
        for (j, &bj) in used_bins.iter().enumerate().skip(i + 1) {
            let lag = bj - bi;
            if lag > lags {
                break;
            }
            for part in 0..2 {
                let (ri, rj) = (&jac[2 * i + part], &jac[2 * j + part]);
                for p in 0..2 {
                    for r in 0..2 {
                        b[(p, r)] += corr[lag] * (ri[p] * rj[r] + rj[p] * ri[r]);
                    }
                }
            }
        }
    }
    let nres = res.len() as f64;
    let s2 = sum_of_squares(res) / (nres - 2.0);
    let ainv = a.try_inverse().ok_or_else(|| {
        Error::Numerical("the transmissibility fit's Jacobian is singular".into())
    })?;
    Ok(ainv * b * ainv * s2)
}

/// Why the pair is an equivalent linear cushion only, or what limits the estimate: a misfit
/// beyond the noise, a natural frequency outside the band, a resolution coarse against the
/// resonance.
fn fit_findings(
    ratio: f64,
    natural_frequency_hz: f64,
    damping_ratio: f64,
    (lo, hi): (f64, f64),
    df: f64,
) -> Vec<String> {
    let s = crate::units::significant;
    let mut findings = Vec::new();
    if ratio > RESIDUAL_OVER_NOISE_LIMIT {
        findings.push(format!(
            "the fit's residual is {} times the scatter the coherence predicts",
            s(ratio, 3)
        ));
    }
    if natural_frequency_hz < lo || natural_frequency_hz > hi {
        findings.push(format!(
            "the identified natural frequency, {} Hz, lies outside the band fitted ({}–{} Hz)",
            s(natural_frequency_hz, 3),
            s(lo, 3),
            s(hi, 3)
        ));
    }
    let bandwidth = 2.0 * damping_ratio * natural_frequency_hz;
    if df > bandwidth {
        findings.push(format!(
            "the resolution ({} Hz a bin) is coarse against the resonance's half-power bandwidth ({} Hz), and the window's correction assumes the base's spectrum flat over a few bins: record longer or give longer segments",
            s(df, 3),
            s(bandwidth, 3)
        ));
    }
    findings
}

/// Levenberg–Marquardt over θ = (ln k, ln c), the Jacobian by central differences. Returns θ,
/// the residual and the Jacobian there, and the iterations.
#[allow(clippy::type_complexity)]
fn levenberg_marquardt(
    r: &dyn Fn(&[f64; 2]) -> Vec<f64>,
    theta0: [f64; 2],
) -> ([f64; 2], Vec<f64>, Vec<[f64; 2]>, usize) {
    let h = 1e-6;
    let jacobian = |th: &[f64; 2]| -> Vec<[f64; 2]> {
        let mut cols = Vec::new();
        for p in 0..2 {
            let (mut a, mut b) = (*th, *th);
            a[p] += h;
            b[p] -= h;
            let (ra, rb) = (r(&a), r(&b));
            cols.push(
                ra.iter()
                    .zip(&rb)
                    .map(|(x, y)| (x - y) / (2.0 * h))
                    .collect::<Vec<f64>>(),
            );
        }
        (0..cols[0].len())
            .map(|i| [cols[0][i], cols[1][i]])
            .collect()
    };
    let ss = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>();
    let mut theta = theta0;
    let mut res = r(&theta);
    let mut cost = ss(&res);
    let mut jac = jacobian(&theta);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    for it in 0..200 {
        iterations = it + 1;
        let mut jtj = Matrix2::<f64>::zeros();
        let mut jtr = Vector2::<f64>::zeros();
        for (row, ri) in jac.iter().zip(&res) {
            for a in 0..2 {
                jtr[a] += row[a] * ri;
                for b in 0..2 {
                    jtj[(a, b)] += row[a] * row[b];
                }
            }
        }
        let mut improved = false;
        let mut converged = false;
        for _ in 0..40 {
            let mut m = jtj;
            for a in 0..2 {
                m[(a, a)] *= 1.0 + lambda;
                m[(a, a)] += 1e-300;
            }
            let Some(delta) = m.lu().solve(&(-jtr)) else {
                lambda *= 10.0;
                continue;
            };
            let trial = [theta[0] + delta[0], theta[1] + delta[1]];
            if trial.iter().any(|x| !x.is_finite() || x.abs() > 40.0) {
                lambda *= 10.0;
                continue;
            }
            let tres = r(&trial);
            let tcost = ss(&tres);
            if tcost < cost {
                let rel = (cost - tcost) / cost.max(1e-300);
                let step = delta[0].abs().max(delta[1].abs());
                theta = trial;
                res = tres;
                cost = tcost;
                lambda = (lambda / 10.0).max(1e-12);
                improved = true;
                converged = rel < 1e-14 || step < 1e-12;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
        jac = jacobian(&theta);
        if converged {
            break;
        }
    }
    (theta, res, jac, iterations)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chair_formula_is_the_direct_solve() {
        // Sherman–Morrison against the whole system solved with the chassis prescribed.
        let model = Model::built_in("weerapong2021").unwrap();
        let carrier = Carrier::in_chair(&model).unwrap();
        let (k, c) = (70_000.0, 900.0);
        let model2 = model.with_cushion(k, c).unwrap();
        let sys = crate::model::system::System::assemble(&model2);
        let chassis = model.mass_index("chassis").unwrap();
        let seat = model.mass_index("seat").unwrap();
        for f in [0.7, 3.0, 5.5, 12.0, 40.0] {
            let w = 2.0 * PI * f;
            let d = sys.dynamic_stiffness(Complex64::new(0.0, w));
            // Rows and columns of everything but the chassis; the chassis column is the drive.
            let keep: Vec<usize> = (0..sys.dofs()).filter(|&i| i != chassis).collect();
            let dd = DMatrix::from_fn(keep.len(), keep.len(), |i, j| d[(keep[i], keep[j])]);
            let rhs = DVector::from_fn(keep.len(), |i, _| -d[(keep[i], chassis)]);
            let y = dd.lu().solve(&rhs).unwrap();
            let direct = y[keep.iter().position(|&i| i == seat).unwrap()];
            let t = carrier.transmissibility(k, c, f).unwrap();
            assert!(
                (t - direct).norm() < 1e-12 * direct.norm(),
                "{f} Hz: {t} vs {direct}"
            );
        }
        // The mass on the spring-damper, closed form.
        let rig = Carrier::mass(50.0).unwrap();
        let w = 2.0 * PI * 6.0;
        let z = Complex64::new(k, w * c);
        let expect = z / (z - 50.0 * w * w);
        assert!((rig.transmissibility(k, c, 6.0).unwrap() - expect).norm() < 1e-14);
    }

    #[test]
    fn hann_bins_correlate_as_the_closed_form() {
        let corr = bin_correlation(&hann(1024), 3);
        assert!((corr[0] - 1.0).abs() < 1e-12);
        assert!((corr[1] - 4.0 / 9.0).abs() < 1e-12, "{}", corr[1]);
        assert!((corr[2] - 1.0 / 36.0).abs() < 1e-12, "{}", corr[2]);
        assert!(corr[3].abs() < 1e-12);
        // The kernel sums to one and is the Hann main lobe: |W(±1)|² / |W(0)|² = 1/4.
        let k = kernel(&hann(256));
        let mid = KERNEL_BINS * KERNEL_STEPS;
        assert!((k.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!((k[mid + KERNEL_STEPS] / k[mid] - 0.25).abs() < 1e-9);
    }
}
