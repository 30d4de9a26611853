//! The modal hot loop of the time domain: the shifted modal recurrences of one run in lane groups
//! of [`LANES`] modes, the forced response of a stretch and the free response added to it, a
//! long record split in two halves run at once, the loops specialised at compile time for the
//! small models' shapes, and their dispatch to the AVX2 build where the CPU has it
//! ([`crate::simd`]). [`super::TimeIntegrator::run`] fills the tables from the modal map.

#![allow(clippy::needless_range_loop)] // index loops over modes and lanes mirror the formulas

use num_complex::Complex64;

/// Width of the hot loop's lane groups: its tables are padded with inert modes (decay 0, no
/// input, no output) to a multiple of it, and each step works on whole groups, which the
/// compiler turns into vector instructions (two SSE2 registers, or one AVX2 register where the
/// CPU has it, [`run_task`]).
pub(super) const LANES: usize = 4;
pub(super) type Lane = [f64; LANES];

/// Modal coordinates smaller than this are set to zero every [`FLUSH_EVERY`] samples. A mode
/// left to decay freely (after a bump, from an initial state on level ground, or the free
/// response added to a split record) would otherwise pass through the subnormal numbers, where
/// each operation costs a hundred times more. What a flushed mode would still add to an output
/// is 1e-250 times the output's coefficient (λ^p φ, p ≤ 2: far below 1e10 for any chair and
/// body), hundreds of orders of magnitude under any motion worth reporting.
const FLUSH_BELOW: f64 = 1e-250;
const FLUSH_EVERY: usize = 256;

/// The modal coordinates in the hot loop's layout, lane groups of [`LANES`] modes: real poles,
/// then the pairs' real and imaginary parts.
#[derive(Debug, Clone)]
pub(super) struct ModalState {
    pub(super) re: Vec<Lane>,
    pub(super) pr: Vec<Lane>,
    pub(super) pi: Vec<Lane>,
}

impl ModalState {
    fn zero(real_groups: usize, pair_groups: usize) -> ModalState {
        ModalState {
            re: vec![[0.0; LANES]; real_groups],
            pr: vec![[0.0; LANES]; pair_groups],
            pi: vec![[0.0; LANES]; pair_groups],
        }
    }

    /// Adds `table · u` (a table of the real poles and of the pairs' real and imaginary parts),
    /// lane by lane.
    #[inline(always)]
    fn add_scaled(&mut self, (re, r, i): (&[Lane], &[Lane], &[Lane]), u: f64) {
        for (e, a) in self.re.iter_mut().zip(re) {
            for l in 0..LANES {
                e[l] += a[l] * u;
            }
        }
        for ((pr, pi), (ar, ai)) in self
            .pr
            .iter_mut()
            .zip(self.pi.iter_mut())
            .zip(r.iter().zip(i))
        {
            for l in 0..LANES {
                pr[l] += ar[l] * u;
                pi[l] += ai[l] * u;
            }
        }
    }
}

/// The modal values of one mode list in lane groups, padded with zeros.
pub(super) fn lanes(values: impl IntoIterator<Item = f64>) -> Vec<Lane> {
    let values: Vec<f64> = values.into_iter().collect();
    values
        .chunks(LANES)
        .map(|c| {
            let mut lane = [0.0; LANES];
            lane[..c.len()].copy_from_slice(c);
            lane
        })
        .collect()
}

/// Records at least this long are integrated in two halves at once ([`HotLoop::run`]).
const SPLIT_MIN_SAMPLES: usize = 1 << 16;
/// Samples per task of the free response added to the second half.
const FREE_CHUNK: usize = 1 << 14;

/// The modal recurrences of one run in lane groups (tables `[group or output][lane group]`).
///
/// The step η_{k+1} = e^{λh} η_k + Σ_g (now_g u_g,k + next_g u_g,k+1) runs in the shifted
/// coordinates f_k = η_k − Σ_g next_g u_g,k, which take one input term a step:
///
/// ```text
///     f_{k+1} = e^{λh} f_k + Σ_g (e^{λh} next_g + now_g) u_g,k,
///     output_k = Σ_r Re(c_r η_r,k) = Σ_r Re(c_r f_r,k) + Σ_g (Σ_r Re(c_r next_r,g)) u_g,k.
/// ```
pub(super) struct HotLoop<'a> {
    pub(super) decay_re: Vec<Lane>,
    pub(super) decay_r: Vec<Lane>,
    pub(super) decay_i: Vec<Lane>,
    /// `[group][lane group]`: e^{λh} next + now, the input coefficient of the shifted step.
    pub(super) input_re: Vec<Vec<Lane>>,
    pub(super) input_r: Vec<Vec<Lane>>,
    pub(super) input_i: Vec<Vec<Lane>>,
    /// `[group][lane group]`: next, between η and f.
    pub(super) next_re: Vec<Vec<Lane>>,
    pub(super) next_r: Vec<Vec<Lane>>,
    pub(super) next_i: Vec<Vec<Lane>>,
    /// `[output][lane group]`: the output's coefficients (for the pairs, Re and −Im).
    pub(super) out_re: Vec<Vec<Lane>>,
    pub(super) out_cr: Vec<Vec<Lane>>,
    pub(super) out_ci: Vec<Vec<Lane>>,
    /// `[output][group]`: Σ_r Re(c_r next_r,g), the ground's direct share of output in f.
    pub(super) feed: Vec<Vec<f64>>,
    /// The distinct ground inputs, each `samples` long.
    pub(super) signals: &'a [&'a [f64]],
    pub(super) samples: usize,
}

impl HotLoop<'_> {
    /// η ± Σ_g next_g u_g,k: from the modal coordinates to the shifted ones (sign −1) and back
    /// (sign +1).
    fn shifted(&self, mut s: ModalState, k: usize, sign: f64) -> ModalState {
        for (g, signal) in self.signals.iter().enumerate() {
            s.add_scaled(
                (&self.next_re[g], &self.next_r[g], &self.next_i[g]),
                sign * signal[k],
            );
        }
        s
    }

    /// e^{λhm} η: the free response m steps on.
    fn advanced(&self, s: &ModalState, m: usize) -> ModalState {
        let mut out = s.clone();
        for (e, d) in out.re.iter_mut().zip(&self.decay_re) {
            for l in 0..LANES {
                e[l] *= d[l].powi(m as i32);
            }
        }
        for c in 0..out.pr.len() {
            for l in 0..LANES {
                let d = Complex64::new(self.decay_r[c][l], self.decay_i[c][l]).powu(m as u32);
                let e = d * Complex64::new(s.pr[c][l], s.pi[c][l]);
                out.pr[c][l] = e.re;
                out.pi[c][l] = e.im;
            }
        }
        out
    }

    /// Runs `job` on the [`Kernel`] of the model's shape: its lane groups in arrays where the
    /// shape is one of the small models' (up to four groups of real poles and four of pairs),
    /// else in vectors of the model's size. Both are the one loop, [`Kernel::forced`] and
    /// [`Kernel::free`], so they give the same bits (the tests check every shape).
    fn dispatch<J: Job>(&self, job: J) -> J::Out {
        macro_rules! shapes {
            ($(($r:literal, $c:literal)),*) => {
                match (self.decay_re.len(), self.decay_r.len()) {
                    $(($r, $c) => return job.on(&Kernel::<[Lane; $r], [Lane; $c]>::new(self)),)*
                    _ => {}
                }
            };
        }
        shapes!(
            (0, 1),
            (0, 2),
            (0, 3),
            (0, 4),
            (1, 0),
            (1, 1),
            (1, 2),
            (1, 3),
            (1, 4),
            (2, 0),
            (2, 1),
            (2, 2),
            (2, 3),
            (2, 4),
            (3, 0),
            (3, 1),
            (3, 2),
            (3, 3),
            (3, 4),
            (4, 0),
            (4, 1),
            (4, 2),
            (4, 3),
            (4, 4)
        );
        job.on(&Kernel::<Vec<Lane>, Vec<Lane>>::new(self))
    }

    /// The outputs at samples k0 … k0 + len − 1 into `out[j]`, from the modal state `s` at k0,
    /// on the kernel of the model's shape; returns the state at k0 + len (or at the last sample).
    #[cfg(test)]
    fn forced_fast(
        &self,
        k0: usize,
        len: usize,
        s: ModalState,
        out: &mut [&mut [f64]],
    ) -> ModalState {
        self.dispatch(OneTask(Task::Forced { k0, len, s, out }))
            .expect("a forced stretch returns its final state")
    }

    /// Adds to `out[j]` the free response from the modal state `s` over `len` samples, on the
    /// kernel of the model's shape.
    #[cfg(test)]
    fn free_fast(&self, len: usize, s: ModalState, out: &mut [&mut [f64]]) {
        self.dispatch(OneTask(Task::Free { len, s, out }));
    }

    /// The `outputs` outputs at every sample from the modal state `start` at sample 0.
    ///
    /// A long record is integrated as two halves at once, the second from rest, and then the
    /// free response of the true state at the half-way sample (e^{λh(k−m)} η_m per mode, the
    /// first half's end) is added to the second half, in chunks on all threads: the recurrences
    /// are linear, so this is the sequential result to rounding (the unit tests hold it to
    /// 1e-12). The split is fixed by the record's length, never by the number of threads, so a
    /// result is the same on any machine.
    pub(super) fn run(&self, start: ModalState, outputs: usize) -> Vec<Vec<f64>> {
        self.dispatch(Whole { start, outputs })
    }
}

/// Sets the coordinates below [`FLUSH_BELOW`] to zero.
#[inline(always)]
fn flush_lanes(groups: &mut [Lane]) {
    for lane in groups.iter_mut() {
        for v in lane.iter_mut() {
            if v.abs() < FLUSH_BELOW {
                *v = 0.0;
            }
        }
    }
}

/// Where a kernel keeps one kind of lane group (the real poles', or the pairs' real or imaginary
/// parts), for its coefficients and its state: a vector of the model's size, or an array of a
/// size fixed when compiled, which the compiler keeps in registers across a step.
trait Groups: Clone + Send + Sync {
    /// The groups of a table (its length is the kernel's by construction).
    fn of(table: &[Lane]) -> Self;
    fn get(&self) -> &[Lane];
    fn get_mut(&mut self) -> &mut [Lane];
    fn into_vec(self) -> Vec<Lane>;
}

impl Groups for Vec<Lane> {
    fn of(table: &[Lane]) -> Self {
        table.to_vec()
    }
    #[inline(always)]
    fn get(&self) -> &[Lane] {
        self
    }
    #[inline(always)]
    fn get_mut(&mut self) -> &mut [Lane] {
        self
    }
    fn into_vec(self) -> Vec<Lane> {
        self
    }
}

impl<const N: usize> Groups for [Lane; N] {
    fn of(table: &[Lane]) -> Self {
        table
            .try_into()
            .expect("a table has one lane group per group of modes")
    }
    #[inline(always)]
    fn get(&self) -> &[Lane] {
        self
    }
    #[inline(always)]
    fn get_mut(&mut self) -> &mut [Lane] {
        self
    }
    fn into_vec(self) -> Vec<Lane> {
        self.to_vec()
    }
}

/// One coefficient per mode in lane groups: of the real poles, and of the pairs' real and
/// imaginary parts.
struct Coefficients<R, C> {
    re: R,
    r: C,
    i: C,
}

impl<R: Groups, C: Groups> Coefficients<R, C> {
    fn of(re: &[Lane], r: &[Lane], i: &[Lane]) -> Self {
        Coefficients {
            re: R::of(re),
            r: C::of(r),
            i: C::of(i),
        }
    }
}

/// The hot loop itself: [`HotLoop`]'s tables with the real poles' groups held in `R` and the
/// pairs' in `C` ([`Groups`]). One step is the decay of every mode, then each input's term;
/// an output is Σ_r Re(c_r f_r) in [`LANES`] partial sums added in a fixed order, plus the
/// ground's direct share.
struct Kernel<'h, 'a, R, C> {
    hot: &'h HotLoop<'a>,
    decay_re: R,
    decay_r: C,
    decay_i: C,
    /// Per distinct input: its coefficients and its samples.
    inputs: Vec<(Coefficients<R, C>, &'a [f64])>,
    /// Per output: its coefficients.
    outputs: Vec<Coefficients<R, C>>,
}

impl<'h, 'a, R: Groups, C: Groups> Kernel<'h, 'a, R, C> {
    fn new(hot: &'h HotLoop<'a>) -> Self {
        Kernel {
            hot,
            decay_re: R::of(&hot.decay_re),
            decay_r: C::of(&hot.decay_r),
            decay_i: C::of(&hot.decay_i),
            inputs: (0..hot.signals.len())
                .map(|g| {
                    let table =
                        Coefficients::of(&hot.input_re[g], &hot.input_r[g], &hot.input_i[g]);
                    (table, hot.signals[g])
                })
                .collect(),
            outputs: (0..hot.out_re.len())
                .map(|j| Coefficients::of(&hot.out_re[j], &hot.out_cr[j], &hot.out_ci[j]))
                .collect(),
        }
    }

    /// Σ_r Re(c_r f_r) of output j (without the ground's share).
    #[inline(always)]
    fn modal_output(&self, j: usize, re: &R, pr: &C, pi: &C) -> f64 {
        let c = &self.outputs[j];
        let (cre, cr, ci) = (c.re.get(), c.r.get(), c.i.get());
        let (re, pr, pi) = (re.get(), pr.get(), pi.get());
        let mut acc = [0.0; LANES];
        for g in 0..re.len() {
            for l in 0..LANES {
                acc[l] += cre[g][l] * re[g][l];
            }
        }
        for g in 0..pr.len() {
            for l in 0..LANES {
                acc[l] += cr[g][l] * pr[g][l];
                acc[l] += ci[g][l] * pi[g][l];
            }
        }
        (acc[0] + acc[1]) + (acc[2] + acc[3])
    }

    /// η ← e^{λh} η, the free part of a step.
    #[inline(always)]
    fn decay(&self, re: &mut R, pr: &mut C, pi: &mut C) {
        let (dre, dr, di) = (self.decay_re.get(), self.decay_r.get(), self.decay_i.get());
        let re = re.get_mut();
        for g in 0..re.len() {
            for l in 0..LANES {
                re[g][l] *= dre[g][l];
            }
        }
        let (pr, pi) = (pr.get_mut(), pi.get_mut());
        for g in 0..pr.len() {
            for l in 0..LANES {
                let (a, b) = (pr[g][l], pi[g][l]);
                pr[g][l] = dr[g][l] * a - di[g][l] * b;
                pi[g][l] = dr[g][l] * b + di[g][l] * a;
            }
        }
    }

    /// The shifted step from sample k to k + 1: f ← e^{λh} f + Σ_g input_g u_g,k.
    #[inline(always)]
    fn step(&self, re: &mut R, pr: &mut C, pi: &mut C, k: usize) {
        self.decay(re, pr, pi);
        let (re, pr, pi) = (re.get_mut(), pr.get_mut(), pi.get_mut());
        for (a, signal) in &self.inputs {
            let u = signal[k];
            let (are, ar, ai) = (a.re.get(), a.r.get(), a.i.get());
            for g in 0..re.len() {
                for l in 0..LANES {
                    re[g][l] += are[g][l] * u;
                }
            }
            for g in 0..pr.len() {
                for l in 0..LANES {
                    pr[g][l] += ar[g][l] * u;
                    pi[g][l] += ai[g][l] * u;
                }
            }
        }
    }

    #[inline(always)]
    fn flush(re: &mut R, pr: &mut C, pi: &mut C) {
        flush_lanes(re.get_mut());
        flush_lanes(pr.get_mut());
        flush_lanes(pi.get_mut());
    }

    fn state(s: &ModalState) -> (R, C, C) {
        (R::of(&s.re), C::of(&s.pr), C::of(&s.pi))
    }

    fn modal_state(re: R, pr: C, pi: C) -> ModalState {
        ModalState {
            re: re.into_vec(),
            pr: pr.into_vec(),
            pi: pi.into_vec(),
        }
    }

    /// The outputs at samples k0 … k0 + len − 1 into `out[j]`, from the modal state `s` at k0;
    /// returns the state at k0 + len (or at the last sample).
    #[inline(always)]
    fn forced(&self, k0: usize, len: usize, s: ModalState, out: &mut [&mut [f64]]) -> ModalState {
        let hot = self.hot;
        let (mut re, mut pr, mut pi) = Self::state(&hot.shifted(s, k0, -1.0));
        for i in 0..len {
            let k = k0 + i;
            if i % FLUSH_EVERY == 0 {
                Self::flush(&mut re, &mut pr, &mut pi);
            }
            for (j, o) in out.iter_mut().enumerate() {
                let mut direct = 0.0;
                for (b, signal) in hot.feed[j].iter().zip(hot.signals) {
                    direct += b * signal[k];
                }
                o[i] = self.modal_output(j, &re, &pr, &pi) + direct;
            }
            if k + 1 == hot.samples {
                return hot.shifted(Self::modal_state(re, pr, pi), k, 1.0);
            }
            self.step(&mut re, &mut pr, &mut pi, k);
        }
        hot.shifted(Self::modal_state(re, pr, pi), k0 + len, 1.0)
    }

    /// Adds to `out[j]` the free response from the modal state `s` over `len` samples.
    #[inline(always)]
    fn free(&self, len: usize, s: ModalState, out: &mut [&mut [f64]]) {
        let (mut re, mut pr, mut pi) = Self::state(&s);
        for i in 0..len {
            if i % FLUSH_EVERY == 0 {
                Self::flush(&mut re, &mut pr, &mut pi);
            }
            for (j, o) in out.iter_mut().enumerate() {
                o[i] += self.modal_output(j, &re, &pr, &pi);
            }
            self.decay(&mut re, &mut pr, &mut pi);
        }
    }
}

/// What [`HotLoop::dispatch`] runs on the kernel of the model's shape.
trait Job {
    type Out;
    fn on<R: Groups, C: Groups>(self, kernel: &Kernel<'_, '_, R, C>) -> Self::Out;
}

/// One stretch of work (the tests run stretches on their own).
#[cfg(test)]
struct OneTask<'o, 's>(Task<'o, 's>);

#[cfg(test)]
impl Job for OneTask<'_, '_> {
    type Out = Option<ModalState>;
    fn on<R: Groups, C: Groups>(self, kernel: &Kernel<'_, '_, R, C>) -> Self::Out {
        run_task(kernel, self.0)
    }
}

/// A whole record ([`HotLoop::run`]).
struct Whole {
    start: ModalState,
    outputs: usize,
}

impl Job for Whole {
    type Out = Vec<Vec<f64>>;
    fn on<R: Groups, C: Groups>(self, kernel: &Kernel<'_, '_, R, C>) -> Self::Out {
        use rayon::prelude::*;
        let (start, hot) = (self.start, kernel.hot);
        let n = hot.samples;
        let mut result: Vec<Vec<f64>> = (0..self.outputs).map(|_| vec![0.0; n]).collect();
        if self.outputs == 0 {
            return result;
        }
        if n < SPLIT_MIN_SAMPLES {
            let mut out: Vec<&mut [f64]> = result.iter_mut().map(|o| o.as_mut_slice()).collect();
            run_task(
                kernel,
                Task::Forced {
                    k0: 0,
                    len: n,
                    s: start,
                    out: &mut out,
                },
            );
            return result;
        }
        let half = n / 2;
        let (mut first, mut second): (Vec<&mut [f64]>, Vec<&mut [f64]>) =
            result.iter_mut().map(|o| o.split_at_mut(half)).unzip();
        let zero = ModalState::zero(start.re.len(), start.pr.len());
        let (at_half, _) = rayon::join(
            || {
                run_task(
                    kernel,
                    Task::Forced {
                        k0: 0,
                        len: half,
                        s: start,
                        out: &mut first,
                    },
                )
            },
            || {
                run_task(
                    kernel,
                    Task::Forced {
                        k0: half,
                        len: n - half,
                        s: zero,
                        out: &mut second,
                    },
                )
            },
        );
        let at_half = at_half.expect("a forced stretch returns its final state");
        // The second half's free response, chunk by chunk from e^{λh·offset} η_m.
        let mut chunks: Vec<Vec<&mut [f64]>> = Vec::new();
        for o in second.iter_mut() {
            for (c, piece) in o.chunks_mut(FREE_CHUNK).enumerate() {
                if chunks.len() <= c {
                    chunks.push(Vec::new());
                }
                chunks[c].push(piece);
            }
        }
        chunks.par_iter_mut().enumerate().for_each(|(c, out)| {
            let len = out[0].len();
            let s = hot.advanced(&at_half, c * FREE_CHUNK);
            run_task(kernel, Task::Free { len, s, out });
        });
        result
    }
}

/// Runs a task on a kernel, on the AVX2 build of the kernel where [`crate::simd::avx2`] allows
/// it (the same bits as the baseline build: tested for every shape).
fn run_task<R: Groups, C: Groups>(
    kernel: &Kernel<'_, '_, R, C>,
    task: Task<'_, '_>,
) -> Option<ModalState> {
    #[cfg(target_arch = "x86_64")]
    if crate::simd::avx2() {
        // SAFETY: `simd::avx2` is true only where the CPU supports AVX2.
        return unsafe { run_task_avx2(kernel, task) };
    }
    run_task_here(kernel, task)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn run_task_avx2<R: Groups, C: Groups>(
    kernel: &Kernel<'_, '_, R, C>,
    task: Task<'_, '_>,
) -> Option<ModalState> {
    run_task_here(kernel, task)
}

#[inline(always)]
fn run_task_here<R: Groups, C: Groups>(
    kernel: &Kernel<'_, '_, R, C>,
    task: Task<'_, '_>,
) -> Option<ModalState> {
    match task {
        Task::Forced { k0, len, s, out } => Some(kernel.forced(k0, len, s, out)),
        Task::Free { len, s, out } => {
            kernel.free(len, s, out);
            None
        }
    }
}

/// A stretch of the hot loop's work: the forced response from a state, or the free response
/// added to outputs.
enum Task<'o, 's> {
    Forced {
        k0: usize,
        len: usize,
        s: ModalState,
        out: &'o mut [&'s mut [f64]],
    },
    Free {
        len: usize,
        s: ModalState,
        out: &'o mut [&'s mut [f64]],
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hot loop of R real and C pair lane groups with made-up coefficients (stable decays,
    /// every lane of every table set), two distinct inputs and two outputs.
    fn made_up<'a>(r: usize, c: usize, signals: &'a [&'a [f64]]) -> HotLoop<'a> {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move |scale: f64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            scale * ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
        };
        let mut table = |n: usize, scale: f64| -> Vec<Lane> {
            (0..n)
                .map(|_| [next(scale), next(scale), next(scale), next(scale)])
                .collect()
        };
        // Slow decays (0.981–0.999, and |e^{λh}| < 0.99 for the pairs), so the free response
        // lasts the record.
        let decay_re: Vec<Lane> = table(r, 0.018)
            .iter()
            .map(|l| l.map(|v| 0.99 + v))
            .collect();
        let decay_r: Vec<Lane> = table(c, 0.04).iter().map(|l| l.map(|v| 0.95 + v)).collect();
        let decay_i = table(c, 0.4);
        let groups = signals.len();
        HotLoop {
            decay_re,
            decay_r,
            decay_i,
            input_re: (0..groups).map(|_| table(r, 1.0)).collect(),
            input_r: (0..groups).map(|_| table(c, 1.0)).collect(),
            input_i: (0..groups).map(|_| table(c, 1.0)).collect(),
            next_re: (0..groups).map(|_| table(r, 0.1)).collect(),
            next_r: (0..groups).map(|_| table(c, 0.1)).collect(),
            next_i: (0..groups).map(|_| table(c, 0.1)).collect(),
            out_re: (0..2).map(|_| table(r, 3.0)).collect(),
            out_cr: (0..2).map(|_| table(c, 3.0)).collect(),
            out_ci: (0..2).map(|_| table(c, 3.0)).collect(),
            feed: (0..2)
                .map(|j| vec![0.25 * j as f64 - 0.1; groups])
                .collect(),
            signals,
            samples: signals[0].len(),
        }
    }

    /// The kernel with its lane groups in vectors, whatever the shape (called here directly, on
    /// the baseline build).
    fn general<'h, 'a>(hot: &'h HotLoop<'a>) -> Kernel<'h, 'a, Vec<Lane>, Vec<Lane>> {
        Kernel::new(hot)
    }

    #[test]
    fn the_fixed_shape_loops_are_the_general_loop_bit_for_bit() {
        let n = 3000;
        let u: Vec<f64> = (0..n).map(|k| (k as f64 * 0.013).sin()).collect();
        let w: Vec<f64> = (0..n).map(|k| (k as f64 * 0.007).cos() * 0.5).collect();
        let signals: Vec<&[f64]> = vec![&u, &w];
        for (r, c) in [(3, 1), (0, 2), (4, 4), (1, 0), (2, 3)] {
            let hot = made_up(r, c, &signals);
            let start = ModalState {
                re: (0..r)
                    .map(|g| [0.1 * g as f64, -0.2, 0.3, 1e-260])
                    .collect(),
                pr: (0..c).map(|g| [0.05 * g as f64, 0.2, -0.1, 0.0]).collect(),
                pi: (0..c).map(|_| [0.3, -0.05, 1e-300, 0.7]).collect(),
            };
            let run = |fast: bool, forced: bool| {
                let mut a = vec![0.5; n - 7];
                let mut b = vec![-0.25; n - 7];
                let mut out: Vec<&mut [f64]> = vec![&mut a, &mut b];
                let end = match (fast, forced) {
                    (true, true) => Some(hot.forced_fast(7, n - 7, start.clone(), &mut out)),
                    (false, true) => Some(general(&hot).forced(7, n - 7, start.clone(), &mut out)),
                    (true, false) => {
                        hot.free_fast(n - 7, start.clone(), &mut out);
                        None
                    }
                    (false, false) => {
                        general(&hot).free(n - 7, start.clone(), &mut out);
                        None
                    }
                };
                (a, b, end.map(|s| (s.re, s.pr, s.pi)))
            };
            for forced in [true, false] {
                let (fast, general) = (run(true, forced), run(false, forced));
                assert!(fast == general, "R = {r}, C = {c}, forced = {forced}");
                assert!(fast.0.iter().all(|v| v.is_finite()));
                let moved = fast.0.iter().filter(|v| **v != 0.5).count();
                assert!(
                    moved > n / 4,
                    "R = {r}, C = {c}, forced = {forced}: {moved}"
                );
            }
        }
    }

    /// A start state for R real and C pair lane groups: every lane set, some tiny (flushed).
    fn start_state(r: usize, c: usize) -> ModalState {
        ModalState {
            re: (0..r)
                .map(|g| [0.1 * g as f64, -0.2, 0.3, 1e-260])
                .collect(),
            pr: (0..c).map(|g| [0.05 * g as f64, 0.2, -0.1, 0.0]).collect(),
            pi: (0..c).map(|_| [0.3, -0.05, 1e-300, 0.7]).collect(),
        }
    }

    /// Outputs and end state of the dispatched forced stretch, and outputs of the free one.
    type Runs = (Vec<f64>, Vec<f64>, [Vec<Lane>; 3], Vec<f64>, Vec<f64>);

    fn dispatched(hot: &HotLoop<'_>, start: &ModalState, n: usize) -> Runs {
        let (mut a, mut b) = (vec![0.5; n - 7], vec![-0.25; n - 7]);
        let end = hot.forced_fast(7, n - 7, start.clone(), &mut [&mut a[..], &mut b[..]]);
        let (mut c, mut d) = (vec![0.5; n - 7], vec![-0.25; n - 7]);
        hot.free_fast(n - 7, start.clone(), &mut [&mut c[..], &mut d[..]]);
        (a, b, [end.re, end.pr, end.pi], c, d)
    }

    #[test]
    fn every_dispatched_shape_gives_the_same_bits_on_the_baseline_build() {
        // The 24 shapes of `dispatch` and the general loop's (R or C of 5, and 0 × 5), each run
        // as dispatched (AVX2 where the CPU has it) and with the baseline build forced.
        let n = 1500;
        let u: Vec<f64> = (0..n).map(|k| (k as f64 * 0.013).sin()).collect();
        let w: Vec<f64> = (0..n).map(|k| (k as f64 * 0.007).cos() * 0.5).collect();
        let signals: Vec<&[f64]> = vec![&u, &w];
        let mut shapes = 0;
        for r in 0..=5 {
            for c in 0..=5 {
                if r + c == 0 {
                    continue;
                }
                let hot = made_up(r, c, &signals);
                let start = start_state(r, c);
                let fast = dispatched(&hot, &start, n);
                let baseline = crate::simd::baseline_only(|| dispatched(&hot, &start, n));
                assert!(fast == baseline, "R = {r}, C = {c}");
                assert!(fast.0.iter().filter(|v| **v != 0.5).count() > n / 4);
                assert!(fast.3.iter().filter(|v| **v != 0.5).count() > n / 4);
                shapes += 1;
            }
        }
        assert_eq!(shapes, 35);
    }

    #[test]
    fn the_split_run_is_the_sequential_run_at_its_blocking_edges() {
        // One sample short of the split (not split), at it (second half two whole chunks of the
        // free response), one chunk's sample past a whole number of chunks, and one short of
        // three chunks: each the sequential forced run to rounding, and the same bits with the
        // baseline build forced.
        for n in [
            SPLIT_MIN_SAMPLES - 1,
            SPLIT_MIN_SAMPLES,
            SPLIT_MIN_SAMPLES + 2,
            SPLIT_MIN_SAMPLES + 2 * FREE_CHUNK - 2,
        ] {
            let u: Vec<f64> = (0..n).map(|k| (k as f64 * 0.0013).sin()).collect();
            let w: Vec<f64> = (0..n).map(|k| (k as f64 * 0.0007).cos() * 0.5).collect();
            let signals: Vec<&[f64]> = vec![&u, &w];
            let hot = made_up(2, 3, &signals);
            let start = start_state(2, 3);
            let split = hot.run(start.clone(), 2);
            let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
            hot.forced_fast(0, n, start.clone(), &mut [&mut a[..], &mut b[..]]);
            let scale = a.iter().chain(&b).fold(0.0f64, |m, v| m.max(v.abs()));
            let worst = split[0]
                .iter()
                .zip(&a)
                .chain(split[1].iter().zip(&b))
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            assert!(
                scale > 0.1 && worst <= 1e-12 * scale,
                "n = {n}: {worst:e} of {scale:e}"
            );
            if n < SPLIT_MIN_SAMPLES {
                assert!(split == vec![a, b], "n = {n}: unsplit, so the same bits");
            }
            let baseline = crate::simd::baseline_only(|| hot.run(start.clone(), 2));
            assert!(split == baseline, "n = {n}");
        }
    }
}
