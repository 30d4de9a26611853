//! The metrics of ISO 2631-1 §6.1–6.3 of a frequency-weighted acceleration `a_w(t)` sampled at `fs`.
//!
//! With `n` samples, `Δt = 1/fs` and `T = n·Δt` (sums are the rectangle rule of the integrals):
//!
//! * weighted r.m.s. (eq. 1): `a_w = (Σ a² / n)^½`;
//! * running r.m.s., τ = 1 s, **linear integration** (eq. 2, the one behind MTVV here):
//!   `a_w(t_i) = (Σ_{j = i−N+1..i} a_j² / N)^½` with `N = round(τ·fs)` samples and `a_j = 0` before the
//!   record (the record starts from rest, so the first second is averaged over a full τ);
//! * running r.m.s., **exponential** (eq. 3, ISO 8041's form), reported beside it:
//!   `s_i = α·s_{i−1} + (1 − α)·a_i²`, `α = exp(−Δt/τ)`, `a_w(t_i) = s_i^½`, `s_{−1} = 0`;
//! * MTVV: the largest running r.m.s.;
//! * VDV (eq. 5): `(Σ a⁴·Δt)^¼` in m/s^1.75;
//! * peak `max |a|`, crest factor `peak / a_w`;
//! * the ratios of §6.3, `MTVV / a_w` and `VDV / (a_w·T^¼)`, against the standard's thresholds
//!   ([`CREST_FACTOR_LIMIT`], [`MTVV_RATIO_LIMIT`], [`VDV_RATIO_LIMIT`]): above any of them "the
//!   r.m.s. method underestimates this exposure";
//! * the estimated VDV `eVDV = 1.4·a_w·T^¼`.

use serde::Serialize;

/// ISO 2631-1 §6.2: the basic method may underestimate above this crest factor.
pub const CREST_FACTOR_LIMIT: f64 = 9.0;
/// ISO 2631-1 §6.3.3, eq. 7: MTVV / a_w above this.
pub const MTVV_RATIO_LIMIT: f64 = 1.5;
/// ISO 2631-1 §6.3.3, eq. 8: VDV / (a_w·T^¼) above this.
pub const VDV_RATIO_LIMIT: f64 = 1.75;
/// The running r.m.s. integration time of ISO 2631-1 (s).
pub const RUNNING_RMS_TAU_S: f64 = 1.0;

/// Which running r.m.s. a curve is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RunningRms {
    /// Linear integration over the last τ (ISO 2631-1 eq. 2).
    Linear,
    /// Exponential averaging with time constant τ (ISO 2631-1 eq. 3, ISO 8041).
    Exponential,
}

/// The metrics of one weighted signal (SI).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// Duration `T = n / fs` (s).
    pub duration_s: f64,
    /// Weighted r.m.s. acceleration (m/s²).
    pub a_w_m_s2: f64,
    /// MTVV from the linear running r.m.s., τ = 1 s (m/s²).
    pub mtvv_m_s2: f64,
    /// The time of the MTVV (s from the first sample).
    pub mtvv_time_s: f64,
    /// MTVV from the exponential running r.m.s., τ = 1 s (m/s²).
    pub mtvv_exponential_m_s2: f64,
    /// Vibration dose value (m/s^1.75).
    pub vdv_m_s175: f64,
    /// Largest |a_w| (m/s²).
    pub peak_m_s2: f64,
    /// The time of the peak (s).
    pub peak_time_s: f64,
    /// `peak / a_w`; `None` for a signal that is zero throughout.
    pub crest_factor: Option<f64>,
    /// `MTVV / a_w`; `None` for a zero signal.
    pub mtvv_ratio: Option<f64>,
    /// `VDV / (a_w·T^¼)`; `None` for a zero signal.
    pub vdv_ratio: Option<f64>,
    /// `1.4·a_w·T^¼` (m/s^1.75).
    pub evdv_m_s175: f64,
    /// The thresholds of §6.2–6.3 exceeded: `crest_factor`, `mtvv_ratio`, `vdv_ratio`. When any is,
    /// the r.m.s. method underestimates this exposure.
    pub exceeded: Vec<&'static str>,
}

impl Metrics {
    /// Whether the r.m.s. method underestimates this exposure (some threshold exceeded).
    pub fn rms_underestimates(&self) -> bool {
        !self.exceeded.is_empty()
    }
}

/// Samples in the linear window of `tau_s` at `fs` (at least one).
pub fn window_samples(sample_rate_hz: f64, tau_s: f64) -> usize {
    ((tau_s * sample_rate_hz).round() as usize).max(1)
}

/// The linear running r.m.s. (see the module docs), one value per sample.
pub fn running_rms_linear(a: &[f64], sample_rate_hz: f64, tau_s: f64) -> Vec<f64> {
    let n_win = window_samples(sample_rate_hz, tau_s);
    let mut out = Vec::with_capacity(a.len());
    let mut sum = 0.0f64;
    for (i, v) in a.iter().enumerate() {
        sum += v * v;
        if i >= n_win {
            let old = a[i - n_win];
            sum -= old * old;
        }
        // Every window length, sum the window afresh so that the add-and-subtract cannot drift
        // (a quiet stretch after a loud one would otherwise keep the loud one's rounding).
        if i % n_win == n_win - 1 {
            let lo = (i + 1).saturating_sub(n_win);
            sum = a[lo..=i].iter().map(|x| x * x).sum();
        }
        out.push((sum.max(0.0) / n_win as f64).sqrt());
    }
    out
}

/// The exponential running r.m.s. (see the module docs), one value per sample.
pub fn running_rms_exponential(a: &[f64], sample_rate_hz: f64, tau_s: f64) -> Vec<f64> {
    let alpha = (-1.0 / (tau_s * sample_rate_hz)).exp();
    let mut s = 0.0f64;
    a.iter()
        .map(|v| {
            s = alpha * s + (1.0 - alpha) * v * v;
            s.sqrt()
        })
        .collect()
}

/// The metrics of a weighted signal `a` (m/s²) sampled at `fs`, with the running r.m.s. of τ = 1 s.
/// An empty signal gives zeros. One pass over the signal (plus the periodic re-summing of the
/// linear window that [`running_rms_linear`] does, in the same way, so the two agree exactly).
pub fn metrics(a: &[f64], sample_rate_hz: f64) -> Metrics {
    let n = a.len();
    let n_win = window_samples(sample_rate_hz, RUNNING_RMS_TAU_S);
    let alpha = (-1.0 / (RUNNING_RMS_TAU_S * sample_rate_hz)).exp();
    let (mut s2, mut s4, mut peak, mut peak_i) = (0.0f64, 0.0f64, 0.0f64, 0usize);
    let (mut window, mut best_window, mut mtvv_i) = (0.0f64, 0.0f64, 0usize);
    let (mut ema, mut best_ema) = (0.0f64, 0.0f64);
    // `i % n_win`, kept by wrapping (a division per sample costs more than the rest).
    let mut slot = 0usize;
    for (i, v) in a.iter().enumerate() {
        let v2 = v * v;
        s2 += v2;
        s4 += v2 * v2;
        if v.abs() > peak {
            peak = v.abs();
            peak_i = i;
        }
        window += v2;
        if i >= n_win {
            let old = a[i - n_win];
            window -= old * old;
        }
        if slot == n_win - 1 {
            let lo = (i + 1).saturating_sub(n_win);
            window = a[lo..=i].iter().map(|x| x * x).sum();
        }
        let w = window.max(0.0);
        if w > best_window {
            best_window = w;
            mtvv_i = i;
        }
        ema = alpha * ema + (1.0 - alpha) * v2;
        best_ema = best_ema.max(ema);
        slot = if slot + 1 == n_win { 0 } else { slot + 1 };
    }
    summarise(&Sums {
        n,
        sample_rate_hz,
        n_win,
        s2,
        s4,
        peak,
        peak_i,
        best_window,
        mtvv_i,
        best_ema,
    })
}

/// What one pass over a weighted signal gathers, for [`summarise`].
struct Sums {
    n: usize,
    sample_rate_hz: f64,
    n_win: usize,
    /// Σ a², Σ a⁴.
    s2: f64,
    s4: f64,
    /// Largest |a| and its sample.
    peak: f64,
    peak_i: usize,
    /// Largest window sum of a² (linear running r.m.s. times N) and its last sample.
    best_window: f64,
    mtvv_i: usize,
    /// Largest exponential mean square.
    best_ema: f64,
}

/// The metrics from the sums of one pass: the one place [`metrics`] and [`MetricsAccumulator`]
/// turn sums into ISO 2631-1's quantities and thresholds.
fn summarise(s: &Sums) -> Metrics {
    let dt = 1.0 / s.sample_rate_hz;
    let duration = s.n as f64 * dt;
    let a_w = if s.n == 0 {
        0.0
    } else {
        (s.s2 / s.n as f64).sqrt()
    };
    let vdv = (s.s4 * dt).powf(0.25);
    let mtvv = (s.best_window / s.n_win as f64).sqrt();
    let t4 = duration.powf(0.25);
    let positive = a_w > 0.0;
    let crest = positive.then(|| s.peak / a_w);
    let mtvv_ratio = positive.then(|| mtvv / a_w);
    let vdv_ratio = positive.then(|| vdv / (a_w * t4));
    let mut exceeded = Vec::new();
    if crest.is_some_and(|c| c > CREST_FACTOR_LIMIT) {
        exceeded.push("crest_factor");
    }
    if mtvv_ratio.is_some_and(|r| r > MTVV_RATIO_LIMIT) {
        exceeded.push("mtvv_ratio");
    }
    if vdv_ratio.is_some_and(|r| r > VDV_RATIO_LIMIT) {
        exceeded.push("vdv_ratio");
    }
    Metrics {
        duration_s: duration,
        a_w_m_s2: a_w,
        mtvv_m_s2: mtvv,
        mtvv_time_s: s.mtvv_i as f64 * dt,
        mtvv_exponential_m_s2: s.best_ema.sqrt(),
        vdv_m_s175: vdv,
        peak_m_s2: s.peak,
        peak_time_s: s.peak_i as f64 * dt,
        crest_factor: crest,
        mtvv_ratio,
        vdv_ratio,
        evdv_m_s175: 1.4 * a_w * t4,
        exceeded,
    }
}

/// [`metrics`] one sample at a time, for a weighted signal that is never stored whole (the route
/// objectives run thousands of cushions over a long trip). It does the same arithmetic in the same
/// order as [`metrics`], so the two agree to the last bit (tested); it keeps the last τ·fs squares.
#[derive(Debug, Clone)]
pub struct MetricsAccumulator {
    sample_rate_hz: f64,
    alpha: f64,
    /// The squares of the last `n_win` samples, sample i at `i % n_win`.
    ring: Vec<f64>,
    i: usize,
    /// `i % n_win`, kept by wrapping (a division per sample costs more than the rest).
    slot: usize,
    s2: f64,
    s4: f64,
    peak: f64,
    peak_i: usize,
    window: f64,
    best_window: f64,
    mtvv_i: usize,
    ema: f64,
    best_ema: f64,
}

impl MetricsAccumulator {
    /// An empty accumulator for a signal at `sample_rate_hz`.
    pub fn new(sample_rate_hz: f64) -> MetricsAccumulator {
        MetricsAccumulator {
            sample_rate_hz,
            alpha: (-1.0 / (RUNNING_RMS_TAU_S * sample_rate_hz)).exp(),
            ring: vec![0.0; window_samples(sample_rate_hz, RUNNING_RMS_TAU_S)],
            i: 0,
            slot: 0,
            s2: 0.0,
            s4: 0.0,
            peak: 0.0,
            peak_i: 0,
            window: 0.0,
            best_window: 0.0,
            mtvv_i: 0,
            ema: 0.0,
            best_ema: 0.0,
        }
    }

    /// The next sample of the weighted signal (m/s²).
    #[inline]
    pub fn push(&mut self, v: f64) {
        let n_win = self.ring.len();
        let i = self.i;
        let slot = self.slot;
        let v2 = v * v;
        self.s2 += v2;
        self.s4 += v2 * v2;
        if v.abs() > self.peak {
            self.peak = v.abs();
            self.peak_i = i;
        }
        self.window += v2;
        if i >= n_win {
            self.window -= self.ring[slot];
        }
        self.ring[slot] = v2;
        if slot == n_win - 1 {
            self.window = self.ring.iter().sum();
        }
        let w = self.window.max(0.0);
        if w > self.best_window {
            self.best_window = w;
            self.mtvv_i = i;
        }
        self.ema = self.alpha * self.ema + (1.0 - self.alpha) * v2;
        self.best_ema = self.best_ema.max(self.ema);
        self.i += 1;
        self.slot = if slot + 1 == n_win { 0 } else { slot + 1 };
    }

    /// The metrics of the samples pushed so far.
    pub fn finish(&self) -> Metrics {
        summarise(&Sums {
            n: self.i,
            sample_rate_hz: self.sample_rate_hz,
            n_win: self.ring.len(),
            s2: self.s2,
            s4: self.s4,
            peak: self.peak,
            peak_i: self.peak_i,
            best_window: self.best_window,
            mtvv_i: self.mtvv_i,
            best_ema: self.best_ema,
        })
    }
}

/// [`MetricsAccumulator`] for `L` signals at once, in lock-step: lane `l` does the same arithmetic
/// in the same order as a [`MetricsAccumulator`] fed lane `l`'s samples, so the two agree to the
/// bit (tested), whichever signals share the other lanes. The state is laid out across the lanes
/// (`[f64; L]`) and the comparisons are selects, so the compiler vectorises the lanes at the
/// baseline SIMD width.
#[derive(Debug, Clone)]
pub struct LaneAccumulator<const L: usize> {
    sample_rate_hz: f64,
    alpha: f64,
    /// The squares of the last `n_win` samples of each lane, sample i at `i % n_win`.
    ring: Vec<[f64; L]>,
    i: usize,
    slot: usize,
    s2: [f64; L],
    s4: [f64; L],
    peak: [f64; L],
    peak_i: [usize; L],
    window: [f64; L],
    best_window: [f64; L],
    mtvv_i: [usize; L],
    ema: [f64; L],
    best_ema: [f64; L],
}

impl<const L: usize> LaneAccumulator<L> {
    /// An empty accumulator for `L` signals at `sample_rate_hz`.
    pub fn new(sample_rate_hz: f64) -> Self {
        LaneAccumulator {
            sample_rate_hz,
            alpha: (-1.0 / (RUNNING_RMS_TAU_S * sample_rate_hz)).exp(),
            ring: vec![[0.0; L]; window_samples(sample_rate_hz, RUNNING_RMS_TAU_S)],
            i: 0,
            slot: 0,
            s2: [0.0; L],
            s4: [0.0; L],
            peak: [0.0; L],
            peak_i: [0; L],
            window: [0.0; L],
            best_window: [0.0; L],
            mtvv_i: [0; L],
            ema: [0.0; L],
            best_ema: [0.0; L],
        }
    }

    /// The next sample of each lane's weighted signal (m/s²).
    // Lane loops index several arrays by the lane, the form the compiler vectorises.
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    pub fn push(&mut self, v: &[f64; L]) {
        let n_win = self.ring.len();
        let i = self.i;
        let slot = self.slot;
        let full = i >= n_win;
        let (alpha, beta) = (self.alpha, 1.0 - self.alpha);
        let old = self.ring[slot];
        let mut v2 = [0.0; L];
        for l in 0..L {
            let x = v[l] * v[l];
            v2[l] = x;
            self.s2[l] += x;
            self.s4[l] += x * x;
            let a = v[l].abs();
            let up = a > self.peak[l];
            self.peak_i[l] = if up { i } else { self.peak_i[l] };
            self.peak[l] = if up { a } else { self.peak[l] };
            self.window[l] += x;
        }
        if full {
            for l in 0..L {
                self.window[l] -= old[l];
            }
        }
        self.ring[slot] = v2;
        if slot == n_win - 1 {
            let mut sum = [0.0; L];
            for r in &self.ring {
                for l in 0..L {
                    sum[l] += r[l];
                }
            }
            self.window = sum;
        }
        for l in 0..L {
            let w = self.window[l].max(0.0);
            let up = w > self.best_window[l];
            self.mtvv_i[l] = if up { i } else { self.mtvv_i[l] };
            self.best_window[l] = if up { w } else { self.best_window[l] };
            self.ema[l] = alpha * self.ema[l] + beta * v2[l];
            self.best_ema[l] = self.best_ema[l].max(self.ema[l]);
        }
        self.i += 1;
        self.slot = if slot + 1 == n_win { 0 } else { slot + 1 };
    }

    /// The metrics of lane `l`'s samples pushed so far.
    pub fn finish(&self, l: usize) -> Metrics {
        MetricsAccumulator {
            sample_rate_hz: self.sample_rate_hz,
            alpha: self.alpha,
            ring: vec![0.0; self.ring.len()],
            i: self.i,
            slot: self.slot,
            s2: self.s2[l],
            s4: self.s4[l],
            peak: self.peak[l],
            peak_i: self.peak_i[l],
            window: self.window[l],
            best_window: self.best_window[l],
            mtvv_i: self.mtvv_i[l],
            ema: self.ema[l],
            best_ema: self.best_ema[l],
        }
        .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn half_sine_shock_by_hand() {
        // a(t) = A·sin(πt/D) on [0, D], zero elsewhere, in a record of T seconds, D < τ.
        // ∫a² = A²D/2, ∫a⁴ = 3A⁴D/8, so a_w = A·(D/(2T))^½, VDV = A·(3D/8)^¼, peak A, and the
        // linear running r.m.s. peaks once the whole shock is inside the window: A·(D/(2τ))^½.
        let (amp, d, t, fs) = (5.0, 0.1, 10.0, 10_000.0);
        let n = (t * fs) as usize;
        let start = 2.0;
        let a: Vec<f64> = (0..n)
            .map(|i| {
                let u = i as f64 / fs - start;
                if (0.0..=d).contains(&u) {
                    amp * (PI * u / d).sin()
                } else {
                    0.0
                }
            })
            .collect();
        let m = metrics(&a, fs);
        let rel = |x: f64, y: f64| (x / y - 1.0).abs();
        // The rectangle rule of a smooth pulse sampled 1000 times: errors O(1e-7) and below.
        assert!(
            rel(m.a_w_m_s2, amp * (d / (2.0 * t)).sqrt()) < 1e-6,
            "{m:?}"
        );
        assert!(rel(m.vdv_m_s175, amp * (3.0 * d / 8.0).powf(0.25)) < 1e-6);
        assert!(rel(m.mtvv_m_s2, amp * (d / 2.0).sqrt()) < 1e-6);
        assert!(rel(m.peak_m_s2, amp) < 1e-6);
        assert!((m.peak_time_s - (start + d / 2.0)).abs() < 1.0 / fs);
        // The MTVV is reached while the window holds all of the shock: from start + D to start + τ
        // (a plateau, equal to rounding, so any instant of it may be the one found).
        assert!(
            (start + d - 2.0 / fs..=start + 1.0).contains(&m.mtvv_time_s),
            "{}",
            m.mtvv_time_s
        );
        // crest = A / (A (D/2T)^½) = (2T/D)^½ = 14.14 > 9; MTVV ratio (T/τ)^½ = 3.16 > 1.5.
        assert!(rel(m.crest_factor.unwrap(), (2.0 * t / d).sqrt()) < 1e-6);
        assert_eq!(m.exceeded, vec!["crest_factor", "mtvv_ratio", "vdv_ratio"]);
        // Exponential form: ≈ ∫a²·e^{-(t0-t)/τ}dt/τ at its maximum, just after the shock: for D ≪ τ
        // that is (A²D/2)/τ·e^{-small}; with D = 0.1 τ the weighting inside the pulse lowers it by
        // about D/(2τ) = 5 %: between 0.9 and 1 times the linear value.
        let ratio = m.mtvv_exponential_m_s2 / m.mtvv_m_s2;
        assert!((0.9..1.0).contains(&ratio), "{ratio}");
    }

    #[test]
    fn quiet_part_and_burst_step_by_step() {
        // 3 s at zero, then a constant burst of B for 2.5 s, then zero, at fs = 20 Hz (N = 20).
        // Linear: after k burst samples in the window, a_w = B·(k/N)^½; exponential:
        // s = B²(1 − α^k) during the burst and decays by α per sample after it.
        let (fs, b) = (20.0, 2.0);
        let n_win = 20usize;
        let a: Vec<f64> = (0..200)
            .map(|i| if (60..110).contains(&i) { b } else { 0.0 })
            .collect();
        let lin = running_rms_linear(&a, fs, 1.0);
        let exp = running_rms_exponential(&a, fs, 1.0);
        let alpha = (-1.0f64 / 20.0).exp();
        let mut s = 0.0;
        for i in 0..200usize {
            let lo = (i + 1).saturating_sub(n_win);
            let k = (lo..=i).filter(|j| (60..110).contains(j)).count();
            let expected = b * (k as f64 / n_win as f64).sqrt();
            assert!(
                (lin[i] - expected).abs() < 1e-14,
                "linear at {i}: {} vs {expected}",
                lin[i]
            );
            s = if (60..110).contains(&i) {
                b * b * (1.0 - alpha.powi(i as i32 - 59))
            } else if i >= 110 {
                s * alpha
            } else {
                0.0
            };
            assert!(
                (exp[i] - s.sqrt()).abs() < 1e-12,
                "exp at {i}: {} vs {}",
                exp[i],
                s.sqrt()
            );
        }
        let m = metrics(&a, fs);
        assert!((m.mtvv_m_s2 - b).abs() < 1e-14);
        assert!((m.mtvv_time_s - 79.0 / fs).abs() < 1e-12);
        // a_w = B·(2.5/10)^½ = 1, VDV = (B⁴·2.5)^¼.
        assert!((m.a_w_m_s2 - 1.0).abs() < 1e-14);
        assert!((m.vdv_m_s175 - (b.powi(4) * 2.5).powf(0.25)).abs() < 1e-12);
    }

    #[test]
    fn no_drift_after_a_loud_stretch() {
        // 1e4 m/s² for 10 s, then 1e-3 m/s²: the running r.m.s. must read 1e-3 to 1e-9 relative.
        let fs = 1000.0;
        let a: Vec<f64> = (0..30_000)
            .map(|i| {
                if i < 10_000 {
                    1e4 * (i as f64 * 0.37).sin()
                } else {
                    1e-3
                }
            })
            .collect();
        let lin = running_rms_linear(&a, fs, 1.0);
        for v in &lin[12_000..] {
            assert!((v / 1e-3 - 1.0).abs() < 1e-9, "{v}");
        }
    }

    #[test]
    fn zero_signal_has_no_ratios() {
        let m = metrics(&[0.0; 100], 100.0);
        assert_eq!(m.a_w_m_s2, 0.0);
        assert!(m.crest_factor.is_none() && m.mtvv_ratio.is_none() && m.vdv_ratio.is_none());
        assert!(m.exceeded.is_empty());
    }

    #[test]
    fn the_accumulator_agrees_with_metrics_to_the_bit() {
        // A loud burst inside a quiet, odd-length record at a rate whose window is not a whole
        // number of periods: every branch (drift re-sum, window subtraction, peaks) is exercised.
        let fs = 997.0;
        let a: Vec<f64> = (0..7 * 997 + 123)
            .map(|i| {
                let t = i as f64 / fs;
                (13.0 * t).sin() * 0.2
                    + if (2.0..2.4).contains(&t) {
                        40.0 * (90.0 * t).cos()
                    } else {
                        0.0
                    }
            })
            .collect();
        let mut acc = MetricsAccumulator::new(fs);
        a.iter().for_each(|&v| acc.push(v));
        assert_eq!(acc.finish(), metrics(&a, fs));
        assert_eq!(MetricsAccumulator::new(fs).finish(), metrics(&[], fs));
    }

    #[test]
    fn the_lane_accumulator_is_the_scalar_one_in_every_lane() {
        // Three different signals (one of them the bit-test's burst record, one zero) in lanes of 4:
        // each lane must give exactly what a MetricsAccumulator of its own signal gives.
        let fs = 997.0;
        let n = 7 * 997 + 123;
        let signal = |lane: usize, i: usize| {
            let t = i as f64 / fs;
            match lane {
                0 => {
                    (13.0 * t).sin() * 0.2
                        + if (2.0..2.4).contains(&t) {
                            40.0 * (90.0 * t).cos()
                        } else {
                            0.0
                        }
                }
                1 => 0.0,
                2 => (i as f64 * 0.731).sin() * (1.0 + t),
                _ => -(3.0 * t).cos(),
            }
        };
        let mut lanes = LaneAccumulator::<4>::new(fs);
        let mut scalar: Vec<MetricsAccumulator> =
            (0..4).map(|_| MetricsAccumulator::new(fs)).collect();
        for i in 0..n {
            let v = [signal(0, i), signal(1, i), signal(2, i), signal(3, i)];
            lanes.push(&v);
            for (l, s) in scalar.iter_mut().enumerate() {
                s.push(v[l]);
            }
        }
        for (l, s) in scalar.iter().enumerate() {
            assert_eq!(lanes.finish(l), s.finish(), "lane {l}");
        }
    }
}
