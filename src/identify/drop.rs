//! The impact damping (drop) test: a rigid indenter of mass m falls from a height h onto the
//! cushion, and an accelerometer on it records its proper acceleration.
//!
//! The cushion is the seed model's, a linear spring k and damper c, in unilateral contact: with
//! the indentation x (m, downward positive, 0 at the unloaded surface) it pushes with
//! F = max(0, k x + c ẋ) while x > 0 and does nothing otherwise, so the indenter may leave the
//! cushion and land again. The accelerometer reads F/m (upward positive): 0 in free fall, g at
//! rest on the cushion.
//!
//! [`DropModel::accelerations`] is the exact solution, piece by piece: free flight is a parabola,
//! contact the closed-form damped oscillation about x = m g / k; the switches (contact ends when
//! k x + c ẋ falls to 0, begins when the indenter lands or the force would turn positive again)
//! are the roots of those closed forms. [`fit`] adjusts k, c and the impact time to a whole
//! record (Levenberg–Marquardt) and gives 95 % intervals from the Jacobian at the optimum.

use crate::error::{Error, Input, InputError, Location, Result};
use crate::STANDARD_GRAVITY_M_S2 as G;
use serde::{Serialize, Serializer};

/// A drop test's indenter and cushion: everything the record depends on but the impact time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DropModel {
    /// The indenter's mass, kg.
    pub mass_kg: f64,
    /// The cushion's stiffness, N/m.
    pub stiffness_n_per_m: f64,
    /// The cushion's damping, N·s/m.
    pub damping_n_s_per_m: f64,
    /// The speed at which the indenter meets the cushion, m/s (√(2 g h) from a height h).
    pub impact_speed_m_s: f64,
}

/// The impact speed of a free fall from `drop_height_m`, m/s.
pub fn impact_speed_m_s(drop_height_m: f64) -> f64 {
    (2.0 * G * drop_height_m).sqrt()
}

/// The most contact and flight phases one record may hold before the solution is refused (a
/// record has a few dozen at most; a runaway would be a numerical fault).
const MAX_PHASES: usize = 100_000;

/// A contact phase's closed form: y = x − m g / k after the phase's start.
#[derive(Debug, Clone, Copy)]
enum Oscillation {
    /// y = e^(−σt) (a cos ω_d t + b sin ω_d t).
    Under { sigma: f64, wd: f64, a: f64, b: f64 },
    /// y = a e^(λ₁t) + b e^(λ₂t).
    Over { l1: f64, l2: f64, a: f64, b: f64 },
    /// y = (a + b t) e^(−ωt).
    Critical { w: f64, a: f64, b: f64 },
}

impl Oscillation {
    fn new(m: f64, k: f64, c: f64, y0: f64, v0: f64) -> Oscillation {
        let wn = (k / m).sqrt();
        let zeta = c / (2.0 * (k * m).sqrt());
        let sigma = zeta * wn;
        if (zeta - 1.0).abs() < 1e-7 {
            Oscillation::Critical {
                w: wn,
                a: y0,
                b: v0 + wn * y0,
            }
        } else if zeta < 1.0 {
            let wd = wn * (1.0 - zeta * zeta).sqrt();
            Oscillation::Under {
                sigma,
                wd,
                a: y0,
                b: (v0 + sigma * y0) / wd,
            }
        } else {
            let root = (sigma * sigma - wn * wn).sqrt();
            let (l1, l2) = (-sigma + root, -sigma - root);
            let a = (v0 - l2 * y0) / (l1 - l2);
            Oscillation::Over {
                l1,
                l2,
                a,
                b: y0 - a,
            }
        }
    }

    /// (y, ẏ) at time t after the phase's start.
    fn state(&self, t: f64) -> (f64, f64) {
        match *self {
            Oscillation::Under { sigma, wd, a, b } => {
                let e = (-sigma * t).exp();
                let (s, co) = (wd * t).sin_cos();
                (
                    e * (a * co + b * s),
                    e * ((b * wd - sigma * a) * co - (a * wd + sigma * b) * s),
                )
            }
            Oscillation::Over { l1, l2, a, b } => {
                let (e1, e2) = ((l1 * t).exp(), (l2 * t).exp());
                (a * e1 + b * e2, a * l1 * e1 + b * l2 * e2)
            }
            Oscillation::Critical { w, a, b } => {
                let e = (-w * t).exp();
                (e * (a + b * t), e * (b - w * (a + b * t)))
            }
        }
    }

    /// A bound on |k y + c ẏ| from time t on, decreasing in t (for the critical case once
    /// t > 1/ω), so that once it is below m g the force can no longer reach zero.
    fn force_bound(&self, k: f64, c: f64, t: f64) -> f64 {
        match *self {
            Oscillation::Under { sigma, wd, a, b } => {
                let p = k * a + c * (b * wd - sigma * a);
                let q = k * b - c * (a * wd + sigma * b);
                (p * p + q * q).sqrt() * (-sigma * t).exp()
            }
            Oscillation::Over { l1, l2, a, b } => {
                ((k + c * l1) * a).abs() * (l1 * t).exp()
                    + ((k + c * l2) * b).abs() * (l2 * t).exp()
            }
            Oscillation::Critical { w, a, b } => {
                if t * w < 1.0 {
                    return f64::INFINITY;
                }
                let p = k * a + c * (b - w * a);
                let q = k * b - c * w * b;
                (p.abs() + q.abs() * t) * (-w * t).exp()
            }
        }
    }

    /// A time step that cannot step over a sign change of the force unseen (a fraction of the
    /// period, or of the faster time constant).
    fn scan_step(&self) -> f64 {
        match *self {
            Oscillation::Under { wd, sigma, .. } => {
                (2.0 * std::f64::consts::PI / wd / 64.0).min(1.0 / (8.0 * sigma.max(1e-300)))
            }
            Oscillation::Over { l2, .. } => 1.0 / (16.0 * l2.abs()),
            Oscillation::Critical { w, .. } => 1.0 / (16.0 * w),
        }
    }
}

/// One piece of the solution: from `start_s` (absolute time) on, until the next piece.
#[derive(Debug, Clone, Copy)]
enum Piece {
    /// Free flight from (x0, v0): no force.
    Flight,
    /// Contact from (y0 = x0 − m g/k, v0).
    Contact(Oscillation),
}

/// The solution as pieces, each with its start time, up to `t_end_s`.
struct Solution {
    pieces: Vec<(f64, Piece)>,
}

impl DropModel {
    fn check(&self) -> Result<()> {
        let ok = |x: f64| x.is_finite() && x > 0.0;
        if !(ok(self.mass_kg)
            && ok(self.stiffness_n_per_m)
            && ok(self.damping_n_s_per_m)
            && ok(self.impact_speed_m_s))
        {
            return Err(Error::Numerical(format!(
                "drop model with non-positive or non-finite values: {self:?}"
            )));
        }
        Ok(())
    }

    /// The static indentation under the indenter's weight, m.
    pub fn static_indentation_m(&self) -> f64 {
        self.mass_kg * G / self.stiffness_n_per_m
    }

    /// Natural frequency of the indenter on the cushion, Hz.
    pub fn natural_frequency_hz(&self) -> f64 {
        (self.stiffness_n_per_m / self.mass_kg).sqrt() / (2.0 * std::f64::consts::PI)
    }

    /// Damping ratio of the indenter on the cushion.
    pub fn damping_ratio(&self) -> f64 {
        self.damping_n_s_per_m / (2.0 * (self.stiffness_n_per_m * self.mass_kg).sqrt())
    }

    /// The pieces of the solution from the impact at time 0 to `t_end_s`.
    fn solve(&self, t_end_s: f64) -> Result<Solution> {
        self.check()?;
        let (m, k, c) = (self.mass_kg, self.stiffness_n_per_m, self.damping_n_s_per_m);
        let xe = m * G / k;
        let mut pieces = Vec::new();
        let (mut t, mut x, mut v) = (0.0_f64, 0.0_f64, self.impact_speed_m_s);
        let mut contact = true;
        while t < t_end_s {
            if pieces.len() > MAX_PHASES {
                return Err(Error::Numerical(format!(
                    "the drop solution switched more than {MAX_PHASES} times"
                )));
            }
            if contact {
                let osc = Oscillation::new(m, k, c, x - xe, v);
                pieces.push((t, Piece::Contact(osc)));
                let force = |s: f64| {
                    let (y, yd) = osc.state(s);
                    k * y + c * yd + m * G
                };
                // Scan for the first time the force falls below zero.
                let step = osc.scan_step();
                let mut lo = 0.0;
                let mut end = None;
                loop {
                    let hi = lo + step;
                    if t + lo >= t_end_s {
                        break;
                    }
                    if force(hi) < 0.0 {
                        end = Some(bisect(|s| force(s) < 0.0, lo, hi));
                        break;
                    }
                    if osc.force_bound(k, c, hi) < m * G {
                        break;
                    }
                    lo = hi;
                }
                let Some(te) = end else { break };
                let (y, yd) = osc.state(te);
                t += te;
                x = y + xe;
                v = yd;
                contact = false;
            } else {
                pieces.push((t, Piece::Flight));
                // Flight from (x, v) with k x + c v = 0, x > 0, v < 0 (just separated).
                // Force would turn positive again at t* = −2(k v + c g)/(k g) while x > 0;
                // the indenter reaches the surface (x = 0) first if v² ≥ 2 g x.
                let t_star = (-2.0 * (k * v + c * G) / (k * G)).max(0.0);
                let disc = v * v - 2.0 * G * x;
                let dt = if disc >= 0.0 {
                    let t_up = (-v - disc.sqrt()) / G;
                    if t_up < t_star {
                        (-v + disc.sqrt()) / G
                    } else {
                        t_star
                    }
                } else {
                    t_star
                };
                x += v * dt + 0.5 * G * dt * dt;
                v += G * dt;
                if dt == 0.0 {
                    // A tangent separation: contact resumes at once; step past it.
                    x = x.max(0.0);
                }
                t += dt;
                contact = true;
            }
        }
        // The state at each piece's start is implied by the closed forms; flights need it.
        Ok(Solution { pieces })
    }

    /// The accelerometer's reading (proper acceleration, m/s², upward positive) at each time,
    /// with the impact at `impact_time_s`; before it the indenter is in free fall (0).
    pub fn accelerations(&self, times_s: &[f64], impact_time_s: f64) -> Result<Vec<f64>> {
        let t_end = times_s.last().copied().unwrap_or(0.0) - impact_time_s;
        let solution = self.solve(t_end.max(0.0) + 1e-9)?;
        let (m, k, c) = (self.mass_kg, self.stiffness_n_per_m, self.damping_n_s_per_m);
        let mut out = Vec::with_capacity(times_s.len());
        let mut p = 0;
        for &ti in times_s {
            let s = ti - impact_time_s;
            if s < 0.0 {
                out.push(0.0);
                continue;
            }
            while p + 1 < solution.pieces.len() && solution.pieces[p + 1].0 <= s {
                p += 1;
            }
            let (start, piece) = solution.pieces[p];
            out.push(match piece {
                Piece::Flight => 0.0,
                Piece::Contact(osc) => {
                    let (y, yd) = osc.state(s - start);
                    ((k * y + c * yd) / m + G).max(0.0)
                }
            });
        }
        Ok(out)
    }

    /// The contact intervals (start, end) in seconds after impact, up to `t_end_s` (the last
    /// one ends at `t_end_s` when the indenter settles).
    pub fn contacts(&self, t_end_s: f64) -> Result<Vec<(f64, f64)>> {
        let solution = self.solve(t_end_s)?;
        let mut out = Vec::new();
        for (i, (start, piece)) in solution.pieces.iter().enumerate() {
            if let Piece::Contact(_) = piece {
                let end = solution
                    .pieces
                    .get(i + 1)
                    .map_or(t_end_s, |(s, _)| *s)
                    .min(t_end_s);
                out.push((*start, end));
            }
        }
        Ok(out)
    }
}

/// The boundary of `pred` in [lo, hi] (false at lo, true at hi) to the last bit.
fn bisect(pred: impl Fn(f64) -> bool, mut lo: f64, mut hi: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if pred(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// The standard's summary of an impact damping record.
///
/// Peaks are taken about the rest level 1 g (s = a − g): an *impact* is a positive lobe of s (a
/// compression), a *rebound* a negative one. The rebound ratio is the second impact's peak over
/// the first's, both above 1 g, and the rebounds counted are the later impacts whose peak exceeds
/// 10 % of the first's: the revised test computes impact accelerations instead of rebounds
/// (Arias-Guzmán et al., RESNA 2019, on ISO 16840-2 and RESNA WC-3 section 2; the original reports
/// "the number of rebounds greater than 10 % of the peak impact acceleration and the ratio of the
/// second to first rebound", Chung 2010, Sprigle et al.). The dips below 1 g are reported too.
#[derive(Debug, Clone, PartialEq)]
pub struct DropMetrics {
    /// The highest reading, m/s² (proper acceleration, 1 g at rest included).
    pub peak_impact_m_s2: f64,
    /// When it occurs, s (record time).
    pub peak_time_s: f64,
    /// The later impacts' peaks above 1 g, m/s², in order.
    pub later_impacts_m_s2: Vec<f64>,
    /// The dips below 1 g (magnitudes, m/s²), in order.
    pub rebounds_m_s2: Vec<f64>,
    /// Second impact over first, both above 1 g (None without a second impact).
    pub rebound_ratio: Option<f64>,
    /// Later impacts above 10 % of the first (above 1 g).
    pub rebounds_above_10_percent: usize,
}

/// As a document writes them: the fields, and the peak in g beside the peak in m/s².
impl Serialize for DropMetrics {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        #[derive(Serialize)]
        struct Written<'a> {
            peak_impact_m_s2: f64,
            peak_impact_g: f64,
            peak_time_s: f64,
            rebound_ratio: Option<f64>,
            rebounds_above_10_percent: usize,
            later_impacts_m_s2: &'a [f64],
            rebounds_m_s2: &'a [f64],
        }
        Written {
            peak_impact_m_s2: self.peak_impact_m_s2,
            peak_impact_g: self.peak_impact_m_s2 / G,
            peak_time_s: self.peak_time_s,
            rebound_ratio: self.rebound_ratio,
            rebounds_above_10_percent: self.rebounds_above_10_percent,
            later_impacts_m_s2: &self.later_impacts_m_s2,
            rebounds_m_s2: &self.rebounds_m_s2,
        }
        .serialize(s)
    }
}

/// The metrics of a sampled record, lobes smaller than `floor_m_s2` (the noise) ignored.
/// Peaks are refined by a parabola through the three samples around each.
pub fn metrics(times_s: &[f64], accel_m_s2: &[f64], floor_m_s2: f64) -> DropMetrics {
    let n = accel_m_s2.len();
    let refine = |i: usize| -> (f64, f64) {
        if i == 0 || i + 1 >= n {
            return (times_s[i], accel_m_s2[i]);
        }
        let (a, b, c) = (accel_m_s2[i - 1], accel_m_s2[i], accel_m_s2[i + 1]);
        let den = a - 2.0 * b + c;
        if den >= 0.0 {
            return (times_s[i], b);
        }
        let d = (0.5 * (a - c) / den).clamp(-0.5, 0.5);
        let dt = if d >= 0.0 {
            times_s[i + 1] - times_s[i]
        } else {
            times_s[i] - times_s[i - 1]
        };
        (times_s[i] + d * dt, b - 0.25 * (a - c) * d)
    };
    let (ip, _) =
        accel_m_s2
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |(bi, bv), (i, &v)| {
                if v > bv {
                    (i, v)
                } else {
                    (bi, bv)
                }
            });
    let (peak_time_s, peak) = refine(ip);
    // Lobes of s = a − g after the peak, with a hysteresis of `floor` against noise.
    let floor = floor_m_s2.max(1e-9 * peak.abs());
    let mut impacts = Vec::new();
    let mut rebounds = Vec::new();
    let mut sign = 1; // in the impact lobe
    let mut best = (ip, accel_m_s2[ip] - G);
    let mut first = true;
    for i in ip + 1..n {
        let s = accel_m_s2[i] - G;
        if sign > 0 {
            if s > best.1 {
                best = (i, s);
            }
            if s < -floor {
                if !first {
                    impacts.push(refine(best.0).1 - G);
                }
                first = false;
                sign = -1;
                best = (i, s);
            }
        } else {
            if s < best.1 {
                best = (i, s);
            }
            if s > floor {
                let (_, v) = refine_min(times_s, accel_m_s2, best.0);
                rebounds.push(G - v);
                sign = 1;
                best = (i, s);
            }
        }
    }
    let first_impact = peak - G;
    let rebound_ratio = impacts.first().map(|i2| i2 / first_impact);
    let rebounds_above_10_percent = impacts.iter().filter(|&&v| v > 0.1 * first_impact).count();
    DropMetrics {
        peak_impact_m_s2: peak,
        peak_time_s,
        later_impacts_m_s2: impacts,
        rebounds_m_s2: rebounds,
        rebound_ratio,
        rebounds_above_10_percent,
    }
}

fn refine_min(times_s: &[f64], a: &[f64], i: usize) -> (f64, f64) {
    if i == 0 || i + 1 >= a.len() {
        return (times_s[i], a[i]);
    }
    let (p, b, q) = (a[i - 1], a[i], a[i + 1]);
    let den = p - 2.0 * b + q;
    if den <= 0.0 {
        return (times_s[i], b);
    }
    let d = (0.5 * (p - q) / den).clamp(-0.5, 0.5);
    (times_s[i], b - 0.25 * (p - q) * d)
}

/// A value with its 95 % confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// The estimate.
    pub value: f64,
    /// Lower end of the 95 % interval.
    pub low: f64,
    /// Upper end of the 95 % interval.
    pub high: f64,
}

/// The two-sided 95 % point of the normal distribution.
pub const Z95: f64 = 1.959_963_984_540_054;

/// A drop-test record: times and readings (m/s²), checked.
#[derive(Debug, Clone, PartialEq)]
pub struct DropRecord {
    /// Where it came from (a file path), for messages.
    pub source: String,
    /// Sample times, s, strictly increasing.
    pub times_s: Vec<f64>,
    /// Proper acceleration, m/s², upward positive.
    pub accel_m_s2: Vec<f64>,
    /// Each sample's 1-based line in the file (empty: the header, then one line a sample).
    pub lines: Vec<usize>,
}

/// What the fit found (a document writes every field).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DropFit {
    /// k, N/m, with its 95 % interval.
    pub stiffness_n_per_m: Estimate,
    /// c, N·s/m, with its 95 % interval.
    pub damping_n_s_per_m: Estimate,
    /// The impact time, s (record time).
    pub impact_time_s: f64,
    /// r.m.s. of the residual, m/s².
    pub residual_rms_m_s2: f64,
    /// The record's own noise (r.m.s., m/s²), from its second differences.
    pub noise_rms_m_s2: f64,
    /// The indenter's natural frequency on the identified cushion, Hz.
    pub natural_frequency_hz: f64,
    /// The damping ratio at the test mass.
    pub damping_ratio: f64,
    /// The standard's metrics of the record.
    pub metrics: DropMetrics,
    /// The same metrics of the fitted model sampled as the record.
    pub model_metrics: DropMetrics,
    /// The amplitude check: the linear model's shortcomings seen in this record.
    pub linearity: Linearity,
    /// Levenberg–Marquardt iterations taken.
    pub iterations: usize,
}

/// Whether the record behaves as one linear cushion at every amplitude.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearity {
    /// The first impact's duration (impact to the first fall below 1 g), measured, s.
    pub first_impact_s: Option<f64>,
    /// The same of the fitted model, s.
    pub first_impact_model_s: Option<f64>,
    /// The settling oscillation's period (upward crossings of 1 g at the end), measured, s.
    pub settling_period_s: Option<f64>,
    /// The same of the fitted model, s.
    pub settling_period_model_s: Option<f64>,
    /// Residual r.m.s. over the record's noise r.m.s.
    pub residual_over_noise: f64,
    /// Reasons the pair is an equivalent linear cushion at this load only (empty when none).
    pub findings: Vec<String>,
}

impl Linearity {
    /// True when the record shows amplitude-dependent behaviour.
    pub fn amplitude_dependent(&self) -> bool {
        !self.findings.is_empty()
    }
}

/// As a document writes it: the verdict ([`Linearity::amplitude_dependent`]) and the fields
/// behind it (a ratio that is not finite as null).
impl Serialize for Linearity {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        #[derive(Serialize)]
        struct Written<'a> {
            amplitude_dependent: bool,
            first_impact_s: Option<f64>,
            first_impact_model_s: Option<f64>,
            settling_period_s: Option<f64>,
            settling_period_model_s: Option<f64>,
            residual_over_noise: Option<f64>,
            findings: &'a [String],
        }
        Written {
            amplitude_dependent: self.amplitude_dependent(),
            first_impact_s: self.first_impact_s,
            first_impact_model_s: self.first_impact_model_s,
            settling_period_s: self.settling_period_s,
            settling_period_model_s: self.settling_period_model_s,
            residual_over_noise: Some(self.residual_over_noise).filter(|r| r.is_finite()),
            findings: &self.findings,
        }
        .serialize(s)
    }
}

/// The record's noise r.m.s. from its second differences, robustly (median absolute value, so
/// the impacts' few large second differences do not count): for white noise of variance σ²,
/// the second difference has variance 6σ².
pub fn noise_rms(a: &[f64]) -> f64 {
    if a.len() < 5 {
        return 0.0;
    }
    let mut d: Vec<f64> = a
        .windows(3)
        .map(|w| (w[0] - 2.0 * w[1] + w[2]).abs())
        .collect();
    let mid = d.len() / 2;
    d.select_nth_unstable_by(mid, |x, y| x.total_cmp(y));
    d[mid] * 1.482_602_218_505_602 / 6f64.sqrt()
}

impl DropRecord {
    /// Checks a record for what the identification needs, with the culprit and the fix.
    pub fn check(&self) -> std::result::Result<(), InputError> {
        let src = || Location::new(&self.source);
        let line = |i: usize| self.lines.get(i).copied().unwrap_or(i + 2);
        let n = self.times_s.len();
        if n < 20 {
            return Err(InputError::new(format!(
                "the record has {n} samples, too few to identify a cushion"
            ))
            .at(src())
            .hint("record the whole test (free fall, impacts and settling) at 1 kHz or more"));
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
        let peak = self.accel_m_s2.iter().copied().fold(f64::MIN, f64::max);
        if peak < 1.2 * G {
            return Err(InputError::new(format!(
                "no impact in the record: the highest reading is {:.3} g",
                peak / G
            ))
            .at(src())
            .hint("a drop onto a cushion reads well above 1 g at impact; check the column's unit (accel_g or accel_m_s2) and that the record holds the drop"));
        }
        // The rest level at the end: 1 g when the unit is right.
        let tail = &self.accel_m_s2[n - n / 10..];
        let rest = tail.iter().sum::<f64>() / tail.len() as f64;
        if !(0.7 * G..=1.3 * G).contains(&rest) {
            return Err(InputError::new(format!(
                "the record ends at {:.3} g, not at rest (1 g)",
                rest / G
            ))
            .at(src())
            .hint("record until the indenter rests on the cushion; if the reading at rest is 9.8, the column is in m/s²: name it accel_m_s2"));
        }
        let first = self.accel_m_s2[..3].iter().sum::<f64>() / 3.0;
        if first > 0.5 * G {
            return Err(InputError::new(format!(
                "the record starts at {:.2} g, not in free fall (0 g)",
                first / G
            ))
            .at(src().line(line(0)))
            .hint(
                "start the record before the impact, while the indenter falls (it reads about 0 g)",
            ));
        }
        // Clipping: the top held flat over several samples.
        let ip = self
            .accel_m_s2
            .iter()
            .position(|&v| v == peak)
            .expect("the peak is a sample");
        let tol = 1e-9 * peak.abs();
        let mut j = ip;
        while j + 1 < n && (self.accel_m_s2[j + 1] - peak).abs() <= tol {
            j += 1;
        }
        if j - ip + 1 >= 3 {
            return Err(InputError::new(format!(
                "the accelerometer clipped: {} samples in a row at the top reading {:.4} g (from {} s)",
                j - ip + 1,
                peak / G,
                self.times_s[ip]
            ))
            .at(src().line(line(ip)))
            .hint("repeat the test with an accelerometer range above the peak (or a lower gain), or a lower drop height"));
        }
        // Samples in the first impact: from the rise to the fall below half the peak.
        let rise = self
            .accel_m_s2
            .iter()
            .position(|&v| v > 0.5 * G)
            .unwrap_or(0);
        let width = (ip..n)
            .find(|&i| self.accel_m_s2[i] < G)
            .unwrap_or(n)
            .saturating_sub(rise);
        if width < 8 {
            let dt = (self.times_s[n - 1] - self.times_s[0]) / (n - 1) as f64;
            return Err(InputError::new(format!(
                "too few samples per period: the first impact spans {width} samples ({:.1} ms at {:.0} Hz)",
                width as f64 * dt * 1e3,
                1.0 / dt
            ))
            .at(src())
            .hint("record at a higher sample rate: at least 20 samples across the first impact (1 kHz or more for cushions)"));
        }
        Ok(())
    }
}

/// What [`levenberg_marquardt`] returns: θ, the residual, the Jacobian at θ and the iterations.
type Fitted = ([f64; 3], Vec<f64>, Vec<[f64; 3]>, usize);

/// Levenberg–Marquardt over θ = (ln k, ln c, t₀) for the residual `r(θ)`, with the Jacobian by
/// central differences.
fn levenberg_marquardt(
    r: &dyn Fn(&[f64; 3]) -> Result<Vec<f64>>,
    theta0: [f64; 3],
    steps: [f64; 3],
) -> Result<Fitted> {
    use nalgebra::{Matrix3, Vector3};
    let jacobian = |th: &[f64; 3]| -> Result<Vec<[f64; 3]>> {
        let mut cols = Vec::new();
        for p in 0..3 {
            let (mut a, mut b) = (*th, *th);
            a[p] += steps[p];
            b[p] -= steps[p];
            let (ra, rb) = (r(&a)?, r(&b)?);
            cols.push(
                ra.iter()
                    .zip(&rb)
                    .map(|(x, y)| (x - y) / (2.0 * steps[p]))
                    .collect::<Vec<f64>>(),
            );
        }
        Ok((0..cols[0].len())
            .map(|i| [cols[0][i], cols[1][i], cols[2][i]])
            .collect())
    };
    let ss = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>();
    let mut theta = theta0;
    let mut res = r(&theta)?;
    let mut cost = ss(&res);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut jac = jacobian(&theta)?;
    for it in 0..200 {
        iterations = it + 1;
        let mut jtj = Matrix3::<f64>::zeros();
        let mut jtr = Vector3::<f64>::zeros();
        for (row, ri) in jac.iter().zip(&res) {
            for a in 0..3 {
                jtr[a] += row[a] * ri;
                for b in 0..3 {
                    jtj[(a, b)] += row[a] * row[b];
                }
            }
        }
        let mut improved = false;
        for _ in 0..30 {
            let mut m = jtj;
            for a in 0..3 {
                m[(a, a)] *= 1.0 + lambda;
                m[(a, a)] += 1e-300;
            }
            let Some(delta) = m.lu().solve(&(-jtr)) else {
                lambda *= 10.0;
                continue;
            };
            let trial = [
                theta[0] + delta[0],
                theta[1] + delta[1],
                theta[2] + delta[2],
            ];
            // Keep the parameters physical (a step to k or c of 10^±30 is a wild guess).
            if trial.iter().any(|x| !x.is_finite())
                || trial[0].abs() > 40.0
                || trial[1].abs() > 40.0
            {
                lambda *= 10.0;
                continue;
            }
            let tres = r(&trial)?;
            let tcost = ss(&tres);
            if tcost < cost {
                let rel = (cost - tcost) / cost.max(1e-300);
                theta = trial;
                res = tres;
                cost = tcost;
                lambda = (lambda / 10.0).max(1e-12);
                improved = true;
                if rel < 1e-12 {
                    let jac = jacobian(&theta)?;
                    return Ok((theta, res, jac, iterations));
                }
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
        jac = jacobian(&theta)?;
    }
    let jac = jacobian(&theta)?;
    Ok((theta, res, jac, iterations))
}

/// The covariance's diagonal of θ: σ² (JᵀJ)⁻¹ with σ² = RSS / (n − 3).
fn parameter_sd(jac: &[[f64; 3]], res: &[f64]) -> Result<[f64; 3]> {
    use nalgebra::Matrix3;
    let mut jtj = Matrix3::<f64>::zeros();
    for row in jac {
        for a in 0..3 {
            for b in 0..3 {
                jtj[(a, b)] += row[a] * row[b];
            }
        }
    }
    let n = res.len() as f64;
    let s2 = res.iter().map(|x| x * x).sum::<f64>() / (n - 3.0);
    let inv = jtj
        .try_inverse()
        .ok_or_else(|| Error::Numerical("the fit's Jacobian is singular".into()))?;
    Ok([
        (s2 * inv[(0, 0)]).max(0.0).sqrt(),
        (s2 * inv[(1, 1)]).max(0.0).sqrt(),
        (s2 * inv[(2, 2)]).max(0.0).sqrt(),
    ])
}

/// The first impact's duration (from the rise above 0.5 g to the first fall below 1 g after the
/// peak) and the settling period (mean spacing of upward 1 g crossings once the indenter stays
/// on the cushion, where the oscillation stands above `floor`), of a sampled record.
fn periods(times_s: &[f64], a: &[f64], floor: f64) -> (Option<f64>, Option<f64>) {
    let n = a.len();
    let cross = |i: usize| -> f64 {
        // Time at which a crosses g between samples i and i+1.
        let (y0, y1) = (a[i] - G, a[i + 1] - G);
        times_s[i] + (times_s[i + 1] - times_s[i]) * (-y0 / (y1 - y0))
    };
    let rise = (0..n.saturating_sub(1)).find(|&i| a[i] <= 0.5 * G && a[i + 1] > 0.5 * G);
    let ip = (0..n).fold(0, |b, i| if a[i] > a[b] { i } else { b });
    let first = rise.and_then(|r| {
        let t_rise =
            times_s[r] + (times_s[r + 1] - times_s[r]) * ((0.5 * G - a[r]) / (a[r + 1] - a[r]));
        (ip..n - 1)
            .find(|&i| a[i] >= G && a[i + 1] < G)
            .map(|i| cross(i) - t_rise)
    });
    // The last flight: the last sample reading below 0.3 g. From there, upward crossings of
    // 1 g with a hysteresis of `floor` (the reading must have fallen below 1 g − floor since
    // the last one), so that noise about a slow crossing counts once and the noise at rest not.
    let settle_from = (0..n)
        .rev()
        .find(|&i| a[i] < 0.3 * G)
        .map_or(ip, |i| i.max(ip));
    let mut ups = Vec::new();
    let mut armed = false;
    for i in settle_from..n.saturating_sub(1) {
        if a[i] - G < -floor {
            armed = true;
        }
        if armed && a[i] < G && a[i + 1] >= G {
            ups.push(cross(i));
            armed = false;
        }
    }
    let settling = (ups.len() >= 3).then(|| (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64);
    (first, settling)
}

/// The relative disagreement of the first impact's duration or the settling period, between
/// record and fit, beyond which the record is called amplitude-dependent.
pub const PERIOD_TOLERANCE: f64 = 0.05;
/// The residual r.m.s. over the noise r.m.s. beyond which the linear model is called unable to
/// follow the record.
pub const RESIDUAL_OVER_NOISE_LIMIT: f64 = 2.0;

/// Fits k and c (and the impact time) to a whole drop record. `mass_kg` and `drop_height_m` are
/// the test's (the indenter's mass, its fall before impact).
pub fn fit(record: &DropRecord, mass_kg: f64, drop_height_m: f64) -> Result<DropFit> {
    check_mass_height(mass_kg, drop_height_m)?;
    record.check()?;
    let t = &record.times_s;
    let a = &record.accel_m_s2;
    let n = t.len();
    let v0 = impact_speed_m_s(drop_height_m);
    let noise = noise_rms(a);
    let peak = a.iter().copied().fold(f64::MIN, f64::max);
    // Impact time: the first sample above a twentieth of the peak, less half a sample.
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    let i_up = a.iter().position(|&v| v > 0.05 * peak.max(G)).unwrap_or(0);
    let t0_guess = t[i_up] - 0.5 * dt;
    // Starting point: a coarse grid around the undamped estimate from the peak
    // (a_peak − g = √(g² + v₀²ω²)), the best of it refined.
    let w_guess = (((peak - G).powi(2) - G * G).max(G * G) / (v0 * v0)).sqrt();
    let k_guess = mass_kg * w_guess * w_guess;
    let residual = |th: &[f64; 3]| -> Result<Vec<f64>> {
        let model = DropModel {
            mass_kg,
            stiffness_n_per_m: th[0].exp(),
            damping_n_s_per_m: th[1].exp(),
            impact_speed_m_s: v0,
        };
        let m = model.accelerations(t, th[2])?;
        Ok(m.iter().zip(a).map(|(x, y)| x - y).collect())
    };
    let ss = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>();
    let mut best = (f64::INFINITY, [k_guess.ln(), 1.0, t0_guess]);
    for i in 0..9 {
        let k = k_guess * 4f64.powf(-1.0 + 2.0 * i as f64 / 8.0);
        for j in 0..9 {
            let zeta = 0.02 * 75f64.powf(j as f64 / 8.0);
            let c = zeta * 2.0 * (k * mass_kg).sqrt();
            let th = [k.ln(), c.ln(), t0_guess];
            let cost = ss(&residual(&th)?);
            if cost < best.0 {
                best = (cost, th);
            }
        }
    }
    let steps = [1e-6, 1e-6, 1e-4 * dt];
    let (mut theta, mut res, mut jac, mut iterations) =
        levenberg_marquardt(&residual, best.1, steps)?;
    // A landing moves across a sample as k and c change, and the reading jumps there (from 0 to
    // c v at touch-down), so the cost has small steps that can stall the Levenberg–Marquardt
    // iteration short of the optimum. A compass search around the stall (steps of 2 % in k and
    // c, a quarter sample in the impact time, halved to 0.1 %) restarts it past them.
    let mut cost = ss(&res);
    let mut reach = [0.02, 0.02, 0.25 * dt];
    let moves: [[f64; 3]; 8] = [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
        [1.0, 1.0, 0.0],
        [-1.0, -1.0, 0.0],
    ];
    let mut rounds = 0;
    while reach[0] >= 1e-3 && rounds < 60 {
        rounds += 1;
        let mut improved = false;
        for mv in moves {
            let trial = [
                theta[0] + mv[0] * reach[0],
                theta[1] + mv[1] * reach[1],
                theta[2] + mv[2] * reach[2],
            ];
            if ss(&residual(&trial)?) >= cost {
                continue;
            }
            let (t2, r2, j2, it2) = levenberg_marquardt(&residual, trial, steps)?;
            let c2 = ss(&r2);
            iterations += it2;
            if c2 < cost {
                (theta, res, jac, cost) = (t2, r2, j2, c2);
                improved = true;
                break;
            }
        }
        if !improved {
            reach = reach.map(|r| r * 0.5);
        }
    }
    let sd = parameter_sd(&jac, &res)?;
    let interval = |v: f64, s: f64| Estimate {
        value: v.exp(),
        low: (v - Z95 * s).exp(),
        high: (v + Z95 * s).exp(),
    };
    let model = DropModel {
        mass_kg,
        stiffness_n_per_m: theta[0].exp(),
        damping_n_s_per_m: theta[1].exp(),
        impact_speed_m_s: v0,
    };
    let fitted = model.accelerations(t, theta[2])?;
    let residual_rms = (ss(&res) / n as f64).sqrt();
    let floor = 3.0 * noise;
    let record_metrics = metrics(t, a, floor);
    let model_metrics = metrics(t, &fitted, floor);
    // Too few samples per period of the identified cushion.
    let period = 1.0 / model.natural_frequency_hz();
    if period / dt < 16.0 {
        return Err(InputError::new(format!(
            "too few samples per period: the identified cushion oscillates at {:.1} Hz, {:.1} samples a period at {:.0} Hz",
            model.natural_frequency_hz(),
            period / dt,
            1.0 / dt
        ))
        .at(Location::new(&record.source))
        .hint(format!(
            "record at {:.0} Hz or more (20 samples a period)",
            20.0 / period
        ))
        .into());
    }
    let linearity = linearity(t, a, &fitted, residual_rms, noise);
    Ok(DropFit {
        stiffness_n_per_m: interval(theta[0], sd[0]),
        damping_n_s_per_m: interval(theta[1], sd[1]),
        impact_time_s: theta[2],
        residual_rms_m_s2: residual_rms,
        noise_rms_m_s2: noise,
        natural_frequency_hz: model.natural_frequency_hz(),
        damping_ratio: model.damping_ratio(),
        metrics: record_metrics,
        model_metrics,
        linearity,
        iterations,
    })
}

fn linearity(t: &[f64], a: &[f64], fitted: &[f64], residual_rms: f64, noise: f64) -> Linearity {
    let floor = 5.0 * noise + 0.01 * G;
    let (first, settling) = periods(t, a, floor);
    let (first_m, settling_m) = periods(t, fitted, floor);
    let mut findings = Vec::new();
    let s = crate::units::significant;
    if let (Some(x), Some(y)) = (first, first_m) {
        if (x / y - 1.0).abs() > PERIOD_TOLERANCE {
            findings.push(format!(
                "the first impact lasts {} ms in the record and {} ms in the linear fit",
                s(x * 1e3, 3),
                s(y * 1e3, 3)
            ));
        }
    }
    if let (Some(x), Some(y)) = (settling, settling_m) {
        if (x / y - 1.0).abs() > PERIOD_TOLERANCE {
            findings.push(format!(
                "the settling oscillation's period is {} ms in the record and {} ms in the linear fit",
                s(x * 1e3, 3),
                s(y * 1e3, 3)
            ));
        }
    }
    let ratio = if noise > 0.0 {
        residual_rms / noise
    } else {
        f64::INFINITY
    };
    if ratio > RESIDUAL_OVER_NOISE_LIMIT && residual_rms > 1e-6 * G {
        findings.push(format!(
            "the fit's residual ({} m/s² r.m.s.) is {} times the record's noise ({} m/s²)",
            s(residual_rms, 3),
            s(ratio, 3),
            s(noise, 3)
        ));
    }
    Linearity {
        first_impact_s: first,
        first_impact_model_s: first_m,
        settling_period_s: settling,
        settling_period_model_s: settling_m,
        residual_over_noise: ratio,
        findings,
    }
}

/// Checks a test's mass and drop height.
pub fn check_mass_height(mass_kg: f64, drop_height_m: f64) -> std::result::Result<(), InputError> {
    if !(mass_kg.is_finite() && mass_kg > 0.0) {
        return Err(
            InputError::new(format!("the test mass must be positive, not {mass_kg} kg"))
                .at(Location::of(Input::TestMass))
                .hint("give the indenter's whole falling mass, for example 33kg"),
        );
    }
    if !(drop_height_m.is_finite() && drop_height_m > 0.0) {
        return Err(InputError::new(format!(
            "the drop height must be positive, not {} mm",
            drop_height_m * 1e3
        ))
        .at(Location::of(Input::DropHeight))
        .hint("give the indenter's fall before it meets the cushion, for example 25mm"));
    }
    Ok(())
}

/// The published summary of one drop test: what a paper or a data sheet gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DropSummary {
    /// Peak impact acceleration, m/s² (the reading, 1 g at rest included).
    pub peak_impact_m_s2: f64,
    /// Second impact over first, both above 1 g.
    pub rebound_ratio: f64,
    /// The half-width of the peak as published (its rounding), m/s².
    pub peak_resolution_m_s2: f64,
    /// The half-width of the ratio as published (its rounding).
    pub ratio_resolution: f64,
}

/// What the summary inversion found.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryFit {
    /// k with the interval the summary's rounding leaves, N/m.
    pub stiffness_n_per_m: Estimate,
    /// c with the interval the summary's rounding leaves, N·s/m.
    pub damping_n_s_per_m: Estimate,
    /// The metrics of the identified model (they reproduce the summary).
    pub metrics: DropMetrics,
    /// Natural frequency at the test mass, Hz.
    pub natural_frequency_hz: f64,
    /// Damping ratio at the test mass.
    pub damping_ratio: f64,
    /// Newton iterations.
    pub iterations: usize,
}

/// What [`invert_summary`] assumes, in words: a document and a table say them beside the pair.
pub const SUMMARY_ASSUMPTIONS: [&str; 4] = [
    "the cushion is one linear spring and damper in unilateral contact (it pushes, never pulls)",
    "the indenter is rigid and falls freely from the drop height: impact speed sqrt(2 g h)",
    "the rebound ratio is the second impact's peak over the first's, both above 1 g",
    "the intervals are the published values' rounding (half their last digit) carried through the inversion; the test's own scatter is not in them",
];

/// As a document writes it: the fields and [`SUMMARY_ASSUMPTIONS`].
impl Serialize for SummaryFit {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        #[derive(Serialize)]
        struct Written<'a> {
            stiffness_n_per_m: Estimate,
            damping_n_s_per_m: Estimate,
            natural_frequency_hz: f64,
            damping_ratio: f64,
            iterations: usize,
            metrics: &'a DropMetrics,
            assumptions: [&'static str; 4],
        }
        Written {
            stiffness_n_per_m: self.stiffness_n_per_m,
            damping_n_s_per_m: self.damping_n_s_per_m,
            natural_frequency_hz: self.natural_frequency_hz,
            damping_ratio: self.damping_ratio,
            iterations: self.iterations,
            metrics: &self.metrics,
            assumptions: SUMMARY_ASSUMPTIONS,
        }
        .serialize(s)
    }
}

/// The model's metrics at a fine sampling (the continuous record, peaks refined).
pub fn model_metrics(model: &DropModel) -> Result<DropMetrics> {
    let wn = (model.stiffness_n_per_m / model.mass_kg).sqrt();
    let period = 2.0 * std::f64::consts::PI / wn;
    let tau = 2.0 * model.mass_kg / model.damping_n_s_per_m;
    let span = (8.0 * period).max(6.0 * tau).min(400.0 * period);
    let dt = period / 2000.0;
    let n = (span / dt).ceil() as usize + 2;
    let times: Vec<f64> = (0..n).map(|i| -dt + i as f64 * dt).collect();
    let a = model.accelerations(&times, 0.0)?;
    Ok(metrics(&times, &a, 1e-9 * G))
}

/// (k, c) from a published peak impact acceleration and rebound ratio, with the test's mass and
/// drop height: two equations for two unknowns, solved by Newton's method on the exact model.
pub fn invert_summary(
    summary: &DropSummary,
    mass_kg: f64,
    drop_height_m: f64,
) -> Result<SummaryFit> {
    check_mass_height(mass_kg, drop_height_m)?;
    let v0 = impact_speed_m_s(drop_height_m);
    let peak = summary.peak_impact_m_s2;
    if !(peak.is_finite() && peak > 2.0 * G) {
        return Err(InputError::new(format!(
            "a peak impact acceleration of {:.3} g cannot come from a drop onto a spring and damper (it is always above 2 g)",
            peak / G
        ))
        .at(Location::of(Input::PeakAcceleration))
        .hint("give the peak as the accelerometer reads it, 1 g at rest included, for example 6.2g")
        .into());
    }
    let r = summary.rebound_ratio;
    if !(r.is_finite() && r > 0.0 && r < 1.0) {
        return Err(InputError::new(format!(
            "the rebound ratio must lie between 0 and 1, not {r}"
        ))
        .at(Location::of(Input::ReboundRatio))
        .hint("give the second impact's peak over the first's (both above 1 g), for example 0.3; a test with no second impact has no ratio to invert")
        .into());
    }
    // Starting point: the linear oscillator without separation, δ = −ln r = 2πζ/√(1−ζ²),
    // and the undamped peak a − g = √(g² + v₀²ω²).
    let delta = -r.ln();
    let zeta0 = delta / (4.0 * std::f64::consts::PI.powi(2) + delta * delta).sqrt();
    let w0 = (((peak - G).powi(2) - G * G).max(1e-6) / (v0 * v0)).sqrt();
    let values = |th: [f64; 2]| -> Result<Option<[f64; 2]>> {
        let model = DropModel {
            mass_kg,
            stiffness_n_per_m: th[0].exp(),
            damping_n_s_per_m: th[1].exp(),
            impact_speed_m_s: v0,
        };
        let m = model_metrics(&model)?;
        Ok(m.rebound_ratio
            .map(|ratio| [m.peak_impact_m_s2.ln(), ratio.ln()]))
    };
    let target = [peak.ln(), r.ln()];
    let k0 = mass_kg * w0 * w0;
    let mut th = [k0.ln(), (zeta0 * 2.0 * (k0 * mass_kg).sqrt()).ln()];
    let mut iterations = 0;
    let jac_at = |th: [f64; 2]| -> Result<Option<[[f64; 2]; 2]>> {
        let h = 1e-5;
        let mut j = [[0.0; 2]; 2];
        for p in 0..2 {
            let (mut a, mut b) = (th, th);
            a[p] += h;
            b[p] -= h;
            let (Some(fa), Some(fb)) = (values(a)?, values(b)?) else {
                return Ok(None);
            };
            for q in 0..2 {
                j[q][p] = (fa[q] - fb[q]) / (2.0 * h);
            }
        }
        Ok(Some(j))
    };
    let no_solution = || -> Error {
        InputError::new(format!(
            "no linear cushion gives a peak of {:.3} g with a rebound ratio of {r} from {} mm with {} kg",
            peak / G,
            drop_height_m * 1e3,
            mass_kg
        ))
        .at(Location::of(Input::PeakAcceleration))
        .hint("check the test's mass and drop height and the peak's unit (the reading in g, 1 g at rest included)")
        .into()
    };
    let mut converged = false;
    for it in 0..60 {
        iterations = it + 1;
        let Some(f) = values(th)? else {
            return Err(no_solution());
        };
        let e = [f[0] - target[0], f[1] - target[1]];
        if e[0].abs() < 1e-11 && e[1].abs() < 1e-11 {
            converged = true;
            break;
        }
        let Some(j) = jac_at(th)? else {
            return Err(no_solution());
        };
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if det.abs() < 1e-14 {
            return Err(no_solution());
        }
        let d0 = -(j[1][1] * e[0] - j[0][1] * e[1]) / det;
        let d1 = -(-j[1][0] * e[0] + j[0][0] * e[1]) / det;
        // Damped step: at most a factor e per iteration.
        let scale = 1f64.min(1.0 / d0.abs().max(d1.abs()).max(1e-300));
        th = [th[0] + scale * d0, th[1] + scale * d1];
    }
    if !converged {
        return Err(no_solution());
    }
    // The uncertainty the summary leaves: its rounding, propagated through the inverse Jacobian
    // (a half-width of the last digit on each value, combined in quadrature as a 95 % band).
    let j = jac_at(th)?.ok_or_else(no_solution)?;
    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    let inv = [
        [j[1][1] / det, -j[0][1] / det],
        [-j[1][0] / det, j[0][0] / det],
    ];
    let dp = summary.peak_resolution_m_s2 / peak;
    let dr = summary.ratio_resolution / r;
    let half = |row: [f64; 2]| ((row[0] * dp).powi(2) + (row[1] * dr).powi(2)).sqrt();
    let (hk, hc) = (half(inv[0]), half(inv[1]));
    let model = DropModel {
        mass_kg,
        stiffness_n_per_m: th[0].exp(),
        damping_n_s_per_m: th[1].exp(),
        impact_speed_m_s: v0,
    };
    Ok(SummaryFit {
        stiffness_n_per_m: Estimate {
            value: th[0].exp(),
            low: (th[0] - hk).exp(),
            high: (th[0] + hk).exp(),
        },
        damping_n_s_per_m: Estimate {
            value: th[1].exp(),
            low: (th[1] - hc).exp(),
            high: (th[1] + hc).exp(),
        },
        metrics: model_metrics(&model)?,
        natural_frequency_hz: model.natural_frequency_hz(),
        damping_ratio: model.damping_ratio(),
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without separation (heavy damping keeps the force positive) the first contact is the
    /// textbook damped oscillation about m g / k from x = 0, ẋ = v₀.
    #[test]
    fn contact_matches_the_closed_form_without_separation() {
        let model = DropModel {
            mass_kg: 50.0,
            stiffness_n_per_m: 60_000.0,
            damping_n_s_per_m: 1_500.0,
            impact_speed_m_s: impact_speed_m_s(0.02),
        };
        let contacts = model.contacts(2.0).unwrap();
        assert_eq!(contacts.len(), 1, "{contacts:?}");
        let (m, k, c, v0): (f64, f64, f64, f64) = (50.0, 60_000.0, 1_500.0, impact_speed_m_s(0.02));
        let wn = (k / m).sqrt();
        let zeta = c / (2.0 * (k * m).sqrt());
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let xe = m * G / k;
        let times: Vec<f64> = (0..2000).map(|i| i as f64 * 1e-3).collect();
        let a = model.accelerations(&times, 0.0).unwrap();
        for (t, ai) in times.iter().zip(&a) {
            let e = (-zeta * wn * t).exp();
            let (s, co) = (wd * t).sin_cos();
            let y = e * (-xe * co + (v0 - zeta * wn * xe) / wd * s);
            let yd = e * (v0 * co - (wn * wn * (-xe) + zeta * wn * v0) / wd * s);
            let expect = (k * y + c * yd) / m + G;
            assert!((ai - expect).abs() < 1e-9 * G, "t {t}: {ai} vs {expect}");
        }
    }
}
