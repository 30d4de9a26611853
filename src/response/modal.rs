//! Modes: undamped natural frequencies and shapes, damped poles, and the complex-mode expansion.
//!
//! * Undamped modes solve the generalised symmetric eigenproblem K φ = ω² M φ, through the
//!   symmetric standard form M^-½ K M^-½ (M is diagonal for a lumped model). Shapes are
//!   mass-normalised: φᵀ M φ = 1.
//! * Damped poles are the eigenvalues of the state matrix [[0, I], [−M⁻¹K, −M⁻¹C]], each refined
//!   by Newton steps on the quadratic eigenproblem Q(λ) φ = (λ² M + λ C + K) φ = 0.
//! * For symmetric M, C and K, the receptance is the pole-residue sum
//!   Q(s)⁻¹ = Σ_r φ_r φ_rᵀ / (a_r (s − λ_r)), a_r = φ_rᵀ (2 λ_r M + C) φ_r, over all 2n poles
//!   (the upper-left block of the symmetric state-space form). This is the fast path of
//!   [`crate::response::frf`].

use crate::error::{Error, Result};
use crate::model::system::System;
use crate::response::direct::{direct_response, Excitation};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use std::f64::consts::PI;

/// An undamped mode: natural frequency and mass-normalised shape (one entry per DOF).
#[derive(Debug, Clone, PartialEq)]
pub struct UndampedMode {
    /// Natural frequency, Hz.
    pub frequency_hz: f64,
    /// Mass-normalised shape, one entry per DOF.
    pub shape: Vec<f64>,
}

/// A damped mode as python-control's `damp` reports it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedMode {
    /// Undamped natural frequency |λ|/2π, Hz.
    pub natural_frequency_hz: f64,
    /// Damping ratio −Re λ/|λ| (1 for a real pole).
    pub damping_ratio: f64,
    /// Damped frequency |Im λ|/2π, Hz.
    pub damped_frequency_hz: f64,
    /// The pole (the one with non-negative imaginary part of a complex pair), rad/s.
    pub pole: Complex64,
}

/// Undamped modes, sorted by frequency.
pub fn undamped_modes(system: &System) -> Result<Vec<UndampedMode>> {
    let n = system.dofs();
    let inv_sqrt_m = system.mass_kg.map(|m| 1.0 / m.sqrt());
    let kt = DMatrix::from_fn(n, n, |i, j| {
        inv_sqrt_m[i] * system.stiffness[(i, j)] * inv_sqrt_m[j]
    });
    let (eigenvalues, eigenvectors) = symmetric_eigen(kt)?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eigenvalues[a].total_cmp(&eigenvalues[b]));
    Ok(order
        .into_iter()
        .map(|r| {
            let omega2 = eigenvalues[r].max(0.0);
            let mut shape: Vec<f64> = (0..n)
                .map(|i| eigenvectors[(i, r)] * inv_sqrt_m[i])
                .collect();
            // Deterministic sign: the largest component positive.
            let big = shape
                .iter()
                .copied()
                .fold(0.0f64, |a, x| if x.abs() > a.abs() { x } else { a });
            if big < 0.0 {
                shape.iter_mut().for_each(|x| *x = -*x);
            }
            UndampedMode {
                frequency_hz: omega2.sqrt() / (2.0 * PI),
                shape,
            }
        })
        .collect())
}

/// Iterations of nalgebra's symmetric QR per DOF before it is given up (it converges in about
/// two per eigenvalue; its own default, 0, never gives up).
const SYMMETRIC_ITERATIONS_PER_DOF: usize = 100;

/// Eigenvalues and eigenvectors (columns) of a symmetric matrix, by a bounded iteration: nalgebra
/// for a small model (as fast there, and the seed model's figures stay as they were), faer's
/// divide and conquer above [`NALGEBRA_SYMMETRIC_EIGEN_MAX_DOFS`], which is several times faster
/// at hundreds of DOFs. Both report non-convergence instead of iterating without end.
fn symmetric_eigen(kt: DMatrix<f64>) -> Result<(Vec<f64>, DMatrix<f64>)> {
    let n = kt.nrows();
    let failed = || Error::Numerical("the symmetric eigenproblem did not converge".into());
    if !kt.iter().all(|x| x.is_finite()) {
        return Err(Error::Numerical(
            "the stiffness matrix has non-finite entries".into(),
        ));
    }
    if n <= NALGEBRA_SYMMETRIC_EIGEN_MAX_DOFS {
        let eig =
            nalgebra::SymmetricEigen::try_new(kt, 1e-15, SYMMETRIC_ITERATIONS_PER_DOF * n.max(1))
                .ok_or_else(failed)?;
        return Ok((eig.eigenvalues.iter().copied().collect(), eig.eigenvectors));
    }
    let a = faer::Mat::<f64>::from_fn(n, n, |i, j| kt[(i, j)]);
    let eig = a
        .self_adjoint_eigen(faer::Side::Lower)
        .map_err(|_| failed())?;
    let s = eig.S().column_vector();
    let u = eig.U();
    Ok((
        (0..n).map(|r| s[r]).collect(),
        DMatrix::from_fn(n, n, |i, j| u[(i, j)]),
    ))
}

/// The 2n×2n state matrix in mass-scaled coordinates q = M^½ y (same eigenvalues).
pub fn state_matrix(system: &System) -> DMatrix<f64> {
    let n = system.dofs();
    let s = system.mass_kg.map(|m| 1.0 / m.sqrt());
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        for j in 0..n {
            a[(n + i, j)] = -s[i] * system.stiffness[(i, j)] * s[j];
            a[(n + i, n + j)] = -s[i] * system.damping[(i, j)] * s[j];
        }
    }
    a
}

fn quadratic(system: &System, lambda: Complex64) -> DMatrix<Complex64> {
    system.dynamic_stiffness(lambda)
}

fn quadratic_derivative(system: &System, lambda: Complex64) -> DMatrix<Complex64> {
    let n = system.dofs();
    DMatrix::from_fn(n, n, |i, j| {
        let m = if i == j { system.mass_kg[i] } else { 0.0 };
        2.0 * lambda * m + system.damping[(i, j)]
    })
}

fn bilinear(x: &DVector<Complex64>, a: &DMatrix<Complex64>, y: &DVector<Complex64>) -> Complex64 {
    (x.transpose() * a * y)[(0, 0)]
}

/// Refines a pole and its mode shape from the eigen-decomposition: inverse iteration with the
/// two-sided (complex-symmetric) Rayleigh functional, started from the eigenvector, so one or two
/// LU solves reach rounding level. Returns (λ, φ) or None when the iteration leaves the pole.
fn refine_pole(
    system: &System,
    lambda0: Complex64,
    phi0: &DVector<Complex64>,
) -> Option<(Complex64, DVector<Complex64>)> {
    let scale = lambda0.norm().max(1.0);
    let mut phi = phi0.clone();
    let mut lambda = lambda0;
    for iteration in 0..6 {
        let q = quadratic(system, lambda);
        let dq = quadratic_derivative(system, lambda);
        let den = bilinear(&phi, &dq, &phi);
        let delta = bilinear(&phi, &q, &phi) / den;
        if !delta.is_finite() {
            return None;
        }
        if iteration > 0 && delta.norm() <= 1e-15 * scale {
            break;
        }
        lambda -= delta;
        let rhs = &quadratic_derivative(system, lambda) * &phi;
        let x = quadratic(system, lambda).lu().solve(&rhs).or_else(|| {
            // Exactly singular: step off the pole by a rounding-sized amount.
            let nudged = lambda * (1.0 + 1e-13);
            quadratic(system, nudged).lu().solve(&rhs)
        })?;
        phi = normalised(x)?;
    }
    ((lambda - lambda0).norm() <= 1e-6 * scale).then_some((lambda, phi))
}

/// Scales a shape by its largest component, so the shape of a real pole comes out real.
fn normalised(x: DVector<Complex64>) -> Option<DVector<Complex64>> {
    let pivot = x.iter().copied().fold(Complex64::default(), |a, z| {
        if z.norm() > a.norm() {
            z
        } else {
            a
        }
    });
    let n = pivot.norm();
    (n.is_finite() && n > 0.0).then(|| x / pivot)
}

/// The forms φᵀMφ, φᵀCφ and φᵀKφ of every shape (unconjugated, complex-symmetric), with C and
/// K applied to all shapes at once as real matrix products.
fn quadratic_forms(system: &System, shapes: &[&DVector<Complex64>]) -> Vec<[Complex64; 3]> {
    let (n, p) = (system.dofs(), shapes.len());
    let re = DMatrix::from_fn(n, p, |i, r| shapes[r][i].re);
    let im = DMatrix::from_fn(n, p, |i, r| shapes[r][i].im);
    let products = [&system.damping, &system.stiffness].map(|a| (a * &re, a * &im));
    (0..p)
        .map(|r| {
            let phi = shapes[r];
            let m = (0..n).fold(Complex64::default(), |acc, i| {
                acc + system.mass_kg[i] * phi[i] * phi[i]
            });
            let [c, k] = [0, 1].map(|w| {
                let (ar, ai) = &products[w];
                (0..n).fold(Complex64::default(), |acc, i| {
                    acc + phi[i] * Complex64::new(ar[(i, r)], ai[(i, r)])
                })
            });
            [m, c, k]
        })
        .collect()
}

/// Models up to this many DOFs have every pole polished by inverse iteration (a few LU solves
/// of n×n each, so O(n⁴) in all but a few milliseconds at this size) and use the symmetric
/// residues φ φᵀ / a. Larger ones use the eigen-decomposition as it stands, with the left
/// eigenvectors from one inverse of the eigenvector matrix, which keeps the expansion O(n³).
pub const POLISH_POLES_MAX_DOFS: usize = 40;

/// Symmetric eigenproblems up to this size go to nalgebra's QR (as fast there, and the seed
/// model's figures stay as they were); larger ones to faer's divide and conquer, several times
/// faster at hundreds of DOFs (docs/performance.md, "Model size").
const NALGEBRA_SYMMETRIC_EIGEN_MAX_DOFS: usize = 40;

/// The eigenvalues (and, when asked, the eigenvectors as columns) of a real matrix by faer's
/// Hessenberg reduction and the small-bulge double-shift QR of its Schur step (LAPACK's dlahqr
/// algorithm), not its multishift QR with aggressive early deflation.
///
/// Why: the multishift QR's deflation window reorders its Schur blocks by magnitude, and on
/// clusters of nearly equal complex eigenvalues (a 500-mass chain with equal dampings has
/// pairs repeated five and six times to 1e-9) that reordering did not finish in minutes. The
/// double-shift QR deflates from the bottom of the active block without reordering and stops
/// after 30 iterations per eigenvalue (LAPACK's limit); faer does not pass that outcome on, so the
/// eigenvalues are checked here against two invariants of the matrix, Σλ = tr A and
/// Σλ² = tr A², which an unconverged block (its eigenvalues left at zero) fails. Its cost is
/// O(n³) as before, about twice the multishift's at 1000 states (docs/performance.md, "Model
/// size").
fn real_eigen(
    a: faer::MatRef<'_, f64>,
    vectors: bool,
) -> Result<(Vec<Complex64>, Option<faer::Mat<faer::c64>>)> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd::{self, ComputeEigenvectors, EvdParams};
    let n = a.nrows();
    if !a.is_all_finite() {
        return Err(Error::Numerical(
            "the state matrix has non-finite entries".into(),
        ));
    }
    let mut params: EvdParams = faer::Auto::<f64>::auto();
    // Below this size faer's Schur step is the double-shift QR alone.
    params.schur.blocking_threshold = usize::MAX;
    let par = faer::get_global_parallelism();
    let want = if vectors {
        ComputeEigenvectors::Yes
    } else {
        ComputeEigenvectors::No
    };
    let mut re = faer::diag::Diag::<f64>::zeros(n);
    let mut im = faer::diag::Diag::<f64>::zeros(n);
    let mut u = vectors.then(|| faer::Mat::<f64>::zeros(n, n));
    let scratch = evd::evd_scratch::<f64>(n, ComputeEigenvectors::No, want, par, params.into());
    evd::evd_real(
        a,
        re.as_mut(),
        im.as_mut(),
        None,
        u.as_mut().map(|u| u.as_mut()),
        par,
        MemStack::new(&mut MemBuffer::new(scratch)),
        params.into(),
    )
    .map_err(|e| {
        Error::Numerical(format!(
            "the eigen-decomposition of the state matrix did not converge ({e:?})"
        ))
    })?;
    let values: Vec<Complex64> = (0..n).map(|r| Complex64::new(re[r], im[r])).collect();
    check_invariants(a, &values)?;
    // Complex pairs come as (re, im) column pairs: v = re ± i im.
    let u = u.map(|u| {
        let mut c = faer::Mat::<faer::c64>::zeros(n, n);
        let mut j = 0;
        while j < n {
            if im[j] == 0.0 || j + 1 == n {
                for i in 0..n {
                    c[(i, j)] = faer::c64::new(u[(i, j)], 0.0);
                }
                j += 1;
            } else {
                for i in 0..n {
                    c[(i, j)] = faer::c64::new(u[(i, j)], u[(i, j + 1)]);
                    c[(i, j + 1)] = faer::c64::new(u[(i, j)], -u[(i, j + 1)]);
                }
                j += 2;
            }
        }
        c
    });
    Ok((values, u))
}

/// Σλ = tr A and Σλ² = tr A² (= Σ_ij a_ij a_ji), each to 1e-8 of the scale the sums are made of
/// (Σ|λ| and Σ|λ|², and the matrix's own sums of magnitudes): an eigenvalue that was never
/// found (left at zero) or a block that did not converge breaks them by far more.
fn check_invariants(a: faer::MatRef<'_, f64>, values: &[Complex64]) -> Result<()> {
    let n = a.nrows();
    let trace: f64 = (0..n).map(|i| a[(i, i)]).sum();
    let trace_scale: f64 = (0..n).map(|i| a[(i, i)].abs()).sum();
    let (mut trace2, mut trace2_scale) = (0.0, 0.0);
    for i in 0..n {
        for j in 0..n {
            trace2 += a[(i, j)] * a[(j, i)];
            trace2_scale += (a[(i, j)] * a[(j, i)]).abs();
        }
    }
    let sum: Complex64 = values.iter().sum();
    let sum2: Complex64 = values.iter().map(|l| l * l).sum();
    let scale1 = trace_scale.max(values.iter().map(|l| l.norm()).sum());
    let scale2 = trace2_scale.max(values.iter().map(|l| l.norm_sqr()).sum());
    let off1 = (sum - trace).norm();
    let off2 = (sum2 - trace2).norm();
    if !(off1 <= 1e-8 * scale1 && off2 <= 1e-8 * scale2) {
        return Err(Error::Numerical(format!(
            "the eigenvalues of the state matrix did not converge (their sum is off the trace by \
             {:.1e} of its scale, their squares' sum by {:.1e})",
            off1 / scale1,
            off2 / scale2
        )));
    }
    Ok(())
}

/// The state matrix's eigen-decomposition ([`real_eigen`]): eigenvalues and eigenvectors (columns).
fn state_eigen(system: &System) -> Result<(Vec<Complex64>, faer::Mat<faer::c64>)> {
    let n = system.dofs();
    let a = state_matrix(system);
    let a = faer::Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| a[(i, j)]);
    let (values, u) = real_eigen(a.as_ref(), true)?;
    Ok((values, u.expect("asked for the eigenvectors")))
}

/// One kept pole (one of each conjugate pair, every real pole) as it is built.
struct Pole {
    lambda: Complex64,
    real: bool,
    /// Right shape φ (physical coordinates, largest component 1).
    shape: DVector<Complex64>,
    /// Left vector ψ: the residue of output o for force vector f is φ_o ψᵀ f.
    left: DVector<Complex64>,
}

/// The complex modes of a system: poles λ_r with shapes φ_r and modal constants a_r.
#[derive(Debug, Clone)]
pub struct ModalExpansion {
    /// The 2n poles λ_r of the quadratic eigenproblem.
    pub poles: Vec<Complex64>,
    /// The mode shape φ_r of each pole (its displacement part).
    pub shapes: Vec<DVector<Complex64>>,
    /// a_r = φ_rᵀ (2 λ_r M + C) φ_r.
    pub constants: Vec<Complex64>,
    /// ψ_r: the residue of output o for the force vector f is φ_r[o] ψ_rᵀ f (ψ = φ / a for the
    /// symmetric form; the left eigenvector's velocity half, mass-scaled, otherwise).
    left: Vec<DVector<Complex64>>,
    ground_stiffness: DVector<f64>,
    ground_damping: DVector<f64>,
}

impl ModalExpansion {
    /// The expansion from one eigen-decomposition of the state matrix (eigenvectors included),
    /// O(n³) in the number of DOFs; see [`POLISH_POLES_MAX_DOFS`] for the polishing of small models.
    pub fn new(system: &System) -> Result<ModalExpansion> {
        Self::build(system, system.dofs() <= POLISH_POLES_MAX_DOFS)
    }

    fn build(system: &System, polish: bool) -> Result<ModalExpansion> {
        let n = system.dofs();
        let (values, u) = state_eigen(system)?;
        let failed = |l0: Complex64| {
            Error::Numerical(format!(
                "the state matrix has no usable eigenvector for the pole {l0}"
            ))
        };
        let inv_sqrt_m = system.mass_kg.map(|m| 1.0 / m.sqrt());
        let c = |z: faer::c64| Complex64::new(z.re, z.im);
        // Left eigenvectors (rows of V⁻¹), only where the symmetric form is not used.
        let w = if polish {
            None
        } else {
            use faer::linalg::solvers::DenseSolveCore;
            let inverse = u.partial_piv_lu().inverse();
            if !inverse.as_ref().is_all_finite() {
                return Err(Error::Numerical(
                    "the eigenvectors of the state matrix are not independent (a defective mode)"
                        .into(),
                ));
            }
            Some(inverse)
        };
        let mut kept: Vec<Pole> = Vec::with_capacity(values.len());
        for (r, &l0) in values.iter().enumerate() {
            let real = l0.im.abs() <= 1e-12 * l0.norm();
            if !real && l0.im < 0.0 {
                continue; // taken with its conjugate below
            }
            let lambda = if real { Complex64::new(l0.re, 0.0) } else { l0 };
            // A state eigenvector is [q; λq] in mass-scaled coordinates q = M^½ φ.
            let q = |i: usize| match &w {
                // The residues need the very columns V⁻¹ inverts: the displacement half.
                Some(_) => c(u[(i, r)]),
                // The polish only needs a start: the better-conditioned half.
                None if lambda.norm() <= 1.0 => c(u[(i, r)]),
                None => c(u[(n + i, r)]) / lambda,
            };
            let raw = DVector::from_fn(n, |i, _| q(i) * inv_sqrt_m[i]);
            let pivot = raw.iter().copied().fold(Complex64::default(), |a, z| {
                if z.norm() > a.norm() {
                    z
                } else {
                    a
                }
            });
            if !(pivot.norm().is_finite() && pivot.norm() > 0.0) {
                return Err(failed(lambda));
            }
            let shape = raw / pivot;
            let left = match &w {
                Some(w) => DVector::from_fn(n, |i, _| pivot * c(w[(r, n + i)]) * inv_sqrt_m[i]),
                None => DVector::zeros(n),
            };
            kept.push(Pole {
                lambda,
                real,
                shape,
                left,
            });
        }
        if polish {
            for p in kept.iter_mut() {
                if let Some((lambda, shape)) = refine_pole(system, p.lambda, &p.shape) {
                    p.lambda = lambda;
                    p.shape = shape;
                }
            }
        }
        for p in kept.iter_mut().filter(|p| p.real) {
            p.lambda.im = 0.0;
            p.shape = p.shape.map(|z| Complex64::new(z.re, 0.0));
            p.left = p.left.map(|z| Complex64::new(z.re, 0.0));
        }
        let shapes: Vec<&DVector<Complex64>> = kept.iter().map(|p| &p.shape).collect();
        let forms = quadratic_forms(system, &shapes);
        let mut out = ModalExpansion {
            poles: Vec::with_capacity(values.len()),
            shapes: Vec::with_capacity(values.len()),
            constants: Vec::with_capacity(values.len()),
            left: Vec::with_capacity(values.len()),
            ground_stiffness: system.ground_stiffness.clone(),
            ground_damping: system.ground_damping.clone(),
        };
        for (p, [m, cf, _]) in kept.into_iter().zip(forms) {
            let mut a = 2.0 * p.lambda * m + cf;
            if p.real {
                a.im = 0.0;
            }
            if !(p.lambda.is_finite() && a.is_finite() && a.norm() > 0.0) {
                return Err(failed(p.lambda));
            }
            let left = if polish { &p.shape / a } else { p.left };
            if !left.iter().all(|z| z.is_finite()) {
                return Err(failed(p.lambda));
            }
            let pairs: &[bool] = if p.real { &[false] } else { &[false, true] };
            for &conjugate in pairs {
                let cj = |v: &DVector<Complex64>| {
                    if conjugate {
                        v.map(|z| z.conj())
                    } else {
                        v.clone()
                    }
                };
                out.poles
                    .push(if conjugate { p.lambda.conj() } else { p.lambda });
                out.constants.push(if conjugate { a.conj() } else { a });
                out.shapes.push(cj(&p.shape));
                out.left.push(cj(&left));
            }
        }
        if out.poles.len() != 2 * n {
            return Err(Error::Numerical(format!(
                "found {} poles for {} DOFs",
                out.poles.len(),
                n
            )));
        }
        Ok(out)
    }

    /// Residues R_r of output `o` for this excitation: H_o(s) = Σ R_r / (s − λ_r).
    ///
    /// For ground input the force k_g + s c_g is taken at s = λ_r: the difference,
    /// (s − λ_r) φ_r ψ_rᵀ c_g / (s − λ_r) summed over r, is the displacement-velocity block of
    /// V V⁻¹ = I, which is zero.
    pub fn output_coefficients(&self, excitation: Excitation, o: usize) -> Vec<Complex64> {
        (0..self.poles.len())
            .map(|r| {
                let psi = &self.left[r];
                let participation = match excitation {
                    Excitation::Force(j) => psi[j],
                    Excitation::Ground => {
                        psi.iter()
                            .enumerate()
                            .fold(Complex64::default(), |acc, (i, &p)| {
                                acc + p
                                    * (self.ground_stiffness[i]
                                        + self.poles[r] * self.ground_damping[i])
                            })
                    }
                };
                self.shapes[r][o] * participation
            })
            .collect()
    }

    /// Σ R_r / (s − λ_r).
    pub fn evaluate(&self, residues: &[Complex64], s: Complex64) -> Complex64 {
        residues
            .iter()
            .zip(&self.poles)
            .fold(Complex64::default(), |acc, (r, l)| acc + r / (s - l))
    }

    /// Checks the expansion against the direct solve at 25 frequencies over [lo, hi] Hz and at
    /// up to 25 damped frequencies inside it, for every output: relative 1e-9.
    pub fn agrees_with_direct(
        &self,
        system: &System,
        excitation: Excitation,
        lo_hz: f64,
        hi_hz: f64,
    ) -> Result<bool> {
        Ok(self.worst_disagreement(system, excitation, lo_hz, hi_hz)? <= 1e-9)
    }

    /// The largest relative difference |modal − direct| / |direct| over the probes of
    /// [`ModalExpansion::agrees_with_direct`] (the damped frequencies in the band, thinned evenly
    /// to 25 for a large model so the check costs 50 solves at most).
    pub fn worst_disagreement(
        &self,
        system: &System,
        excitation: Excitation,
        lo_hz: f64,
        hi_hz: f64,
    ) -> Result<f64> {
        let all: Vec<usize> = (0..system.dofs()).collect();
        self.worst_disagreement_at(system, excitation, &all, lo_hz, hi_hz)
    }

    /// [`ModalExpansion::worst_disagreement`] over these outputs (DOF indices) only.
    pub fn worst_disagreement_at(
        &self,
        system: &System,
        excitation: Excitation,
        outputs: &[usize],
        lo_hz: f64,
        hi_hz: f64,
    ) -> Result<f64> {
        let lo = lo_hz.max(1e-6);
        let hi = hi_hz.max(lo);
        let mut probes: Vec<f64> = (0..25)
            .map(|i| lo * (hi / lo).powf(i as f64 / 24.0))
            .collect();
        let resonances: Vec<f64> = self
            .poles
            .iter()
            .filter(|p| p.im > 0.0)
            .map(|p| p.im / (2.0 * PI))
            .filter(|&f| f >= lo && f <= hi)
            .collect();
        let stride = resonances.len().div_ceil(25).max(1);
        probes.extend(resonances.iter().step_by(stride));
        let coefficients: Vec<(usize, Vec<Complex64>)> = outputs
            .iter()
            .map(|&o| (o, self.output_coefficients(excitation, o)))
            .collect();
        let mut worst = 0.0f64;
        for f in probes {
            let direct = direct_response(system, excitation, f)?;
            let s = Complex64::new(0.0, 2.0 * PI * f);
            for (o, c) in &coefficients {
                let o = *o;
                let modal = self.evaluate(c, s);
                let e = (modal - direct[o]).norm() / (direct[o].norm() + 1e-300);
                worst = if e.is_nan() {
                    f64::INFINITY
                } else {
                    worst.max(e)
                };
            }
        }
        Ok(worst)
    }
}

/// The damped modes, python-control's `damp`: each complex pair once, each real pole alone
/// (damping ratio 1 for a stable real pole), sorted by natural frequency.
pub fn damp(expansion: &ModalExpansion) -> Vec<DampedMode> {
    damp_poles(&expansion.poles)
}

/// The damped modes of a system without its expansion: for a small model (up to
/// [`POLISH_POLES_MAX_DOFS`]) the polished poles of [`ModalExpansion`], for a larger one the
/// eigenvalues of the state matrix alone (no eigenvectors, the cheapest O(n³) path).
pub fn damped_modes(system: &System) -> Result<Vec<DampedMode>> {
    if system.dofs() <= POLISH_POLES_MAX_DOFS {
        return Ok(damp(&ModalExpansion::new(system)?));
    }
    let n = system.dofs();
    let a = state_matrix(system);
    let a = faer::Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| a[(i, j)]);
    let (values, _) = real_eigen(a.as_ref(), false)?;
    let poles: Vec<Complex64> = values
        .iter()
        .map(|&l| {
            if l.im.abs() <= 1e-12 * l.norm() {
                Complex64::new(l.re, 0.0)
            } else {
                l
            }
        })
        .collect();
    Ok(damp_poles(&poles))
}

fn damp_poles(poles: &[Complex64]) -> Vec<DampedMode> {
    let mut modes: Vec<DampedMode> = poles
        .iter()
        .filter(|p| p.im >= 0.0)
        .map(|&p| {
            let wn = p.norm();
            DampedMode {
                natural_frequency_hz: wn / (2.0 * PI),
                damping_ratio: if wn > 0.0 { -p.re / wn } else { 1.0 },
                damped_frequency_hz: p.im.abs() / (2.0 * PI),
                pole: p,
            }
        })
        .collect();
    modes.sort_by(|a, b| a.natural_frequency_hz.total_cmp(&b.natural_frequency_hz));
    modes
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::model::Model;

    /// A chain of `n` masses on the ground, values varied so no two modes coincide.
    fn chain(n: usize) -> System {
        chain_with_cushion(n, "l0")
    }

    /// [`chain`] with the cushion at link `cushion_link` (the cushion sweep's tests use `l1`).
    pub(crate) fn chain_with_cushion(n: usize, cushion_link: &str) -> System {
        let mut text = format!("[model]\nid = \"chain\"\ncushion_link = \"{cushion_link}\"\n");
        for i in 0..n {
            let kg = 1.0 + 0.37 * ((i * 7) % 11) as f64;
            text += &format!("[[mass]]\nid = \"m{i}\"\nmass_kg = {kg}\n");
        }
        for i in 0..n {
            let from = if i == 0 {
                "ground".to_string()
            } else {
                format!("m{}", i - 1)
            };
            let k = 2.0e4 * (1.0 + 0.13 * ((i * 5) % 7) as f64);
            let c = 40.0 + 3.0 * ((i * 3) % 5) as f64;
            text += &format!(
                "[[link]]\nid = \"l{i}\"\nfrom = \"{from}\"\nto = \"m{i}\"\nstiffness_n_per_m = {k}\ndamping_n_s_per_m = {c}\n"
            );
        }
        System::assemble(&Model::from_toml_str(&text, "chain").unwrap())
    }

    fn seed() -> System {
        System::assemble(&Model::built_in("weerapong2021").unwrap())
    }

    #[test]
    fn unpolished_expansion_of_the_seed_agrees_with_the_direct_solve() {
        // The path large models take, on the seed model: eigenvectors straight from the Schur
        // decomposition with one Rayleigh step must already meet the 1e-9 check.
        let sys = seed();
        let e = ModalExpansion::build(&sys, false).unwrap();
        assert_eq!(e.poles.len(), 18);
        for x in [Excitation::Ground, Excitation::Force(8)] {
            assert!(e.agrees_with_direct(&sys, x, 0.1, 100.0).unwrap());
        }
        // And its poles are the polished ones to 1e-10 relative.
        let polished = ModalExpansion::build(&sys, true).unwrap();
        for (a, b) in e.poles.iter().zip(&polished.poles) {
            assert!((a - b).norm() < 1e-10 * b.norm(), "{a} vs {b}");
        }
    }

    #[test]
    fn a_large_chain_expansion_agrees_with_the_direct_solve() {
        let sys = chain(60);
        let e = ModalExpansion::new(&sys).unwrap();
        assert_eq!(e.poles.len(), 120);
        for (p, phi) in e.poles.iter().zip(&e.shapes) {
            let residual = (sys.dynamic_stiffness(*p) * phi).norm();
            let scale = sys.dynamic_stiffness(*p).norm() * phi.norm();
            assert!(residual < 1e-11 * scale, "pole {p}: residual {residual:e}");
        }
        // Outputs near the input (far along a 60-stage chain the response falls by ~1e-70,
        // below what any residue sum can resolve; there the modal path's own check fails and
        // the frequency response falls back to the direct solve).
        for (x, o) in [
            (Excitation::Ground, 0),
            (Excitation::Force(59), 59),
            (Excitation::Force(30), 31),
        ] {
            let c = e.output_coefficients(x, o);
            for i in 0..200 {
                let f = 0.1 * 1000f64.powf(i as f64 / 199.0);
                let direct = crate::response::direct::direct_response(&sys, x, f).unwrap()[o];
                let modal = e.evaluate(&c, Complex64::new(0.0, 2.0 * PI * f));
                let err = (modal - direct).norm() / direct.norm();
                assert!(err < 1e-9, "{x:?} output {o} at {f} Hz: {err:e}");
            }
        }
        // The eigenvalue-only path of `modes` gives the expansion's poles.
        let quick = damped_modes(&sys).unwrap();
        let full = damp(&e);
        assert_eq!(quick.len(), full.len());
        for (a, b) in quick.iter().zip(&full) {
            assert!(
                (a.pole - b.pole).norm() < 1e-9 * b.pole.norm(),
                "{:?} {:?}",
                a,
                b
            );
        }
    }

    /// A uniform chain of `n` equal masses m and links (k, c), the first on the ground: C = (c/k) K,
    /// so the modes are classical, with K = k T (T tridiagonal, 2 on the diagonal but 1 at the free
    /// end, −1 beside it) of eigenvalues μ_j = 4 sin²((2j−1)π / (2(2n+1))), and each pole solves
    /// m λ² + c μ λ + k μ = 0. Its eigenvalues crowd together at the top of the spectrum (500
    /// masses: the highest 100 within 2 % of each other), the case once reported as a hang.
    fn uniform_chain(n: usize, kg: f64, k: f64, c: f64) -> System {
        let mut text = String::from("[model]\nid = \"uniform\"\ncushion_link = \"l0\"\n");
        for i in 0..n {
            text += &format!("[[mass]]\nid = \"m{i}\"\nmass_kg = {kg}\n");
        }
        for i in 0..n {
            let from = if i == 0 {
                "ground".to_string()
            } else {
                format!("m{}", i - 1)
            };
            text += &format!(
                "[[link]]\nid = \"l{i}\"\nfrom = \"{from}\"\nto = \"m{i}\"\nstiffness_n_per_m = {k}\ndamping_n_s_per_m = {c}\n"
            );
        }
        System::assemble(&Model::from_toml_str(&text, "uniform").unwrap())
    }

    #[test]
    fn a_uniform_500_mass_chain_with_equal_dampings_has_the_closed_form_modes() {
        let (n, m, k, c) = (500, 1.0, 2.0e4, 40.0);
        let sys = uniform_chain(n, m, k, c);
        let mu = |j: usize| {
            let x = (2 * j - 1) as f64 * PI / (2.0 * (2 * n + 1) as f64);
            4.0 * x.sin().powi(2)
        };
        let mut expected: Vec<Complex64> = (1..=n)
            .map(|j| {
                let (b, q) = (c * mu(j), k * mu(j));
                let disc = Complex64::new(b * b - 4.0 * m * q, 0.0).sqrt();
                (Complex64::new(-b, 0.0) + disc) / (2.0 * m)
            })
            .collect();
        expected.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
        let modes = damped_modes(&sys).unwrap();
        assert_eq!(modes.len(), n);
        for (got, want) in modes.iter().zip(&expected) {
            let rel = (got.pole - want).norm() / want.norm();
            assert!(rel < 1e-9, "{} vs {want}: {rel:e}", got.pole);
        }
        let undamped = undamped_modes(&sys).unwrap();
        for (j, u) in undamped.iter().enumerate() {
            let want = (k * mu(j + 1) / m).sqrt() / (2.0 * PI);
            let rel = (u.frequency_hz - want).abs() / want;
            assert!(rel < 1e-10, "undamped {j}: {} vs {want}", u.frequency_hz);
        }
    }

    #[test]
    fn the_eigenvalue_invariants_refuse_a_spectrum_with_a_missing_or_wrong_value() {
        // The check that stands in for the QR's unreported iteration limit: the computed
        // spectrum passes, and fails with one eigenvalue left at zero (as an unconverged block
        // leaves it) or the largest moved by 1e-5 of its size.
        let sys = chain(60);
        let a = state_matrix(&sys);
        let a = faer::Mat::<f64>::from_fn(120, 120, |i, j| a[(i, j)]);
        let (values, _) = real_eigen(a.as_ref(), false).unwrap();
        check_invariants(a.as_ref(), &values).unwrap();
        let mut missing = values.clone();
        missing[7] = Complex64::default();
        assert!(check_invariants(a.as_ref(), &missing).is_err());
        let mut moved = values.clone();
        let top = (0..120)
            .max_by(|&i, &j| values[i].norm().total_cmp(&values[j].norm()))
            .unwrap();
        moved[top] *= 1.0 + 1e-5;
        assert!(check_invariants(a.as_ref(), &moved).is_err());
        // And the eigenvalues agree with nalgebra's own Schur form of the same matrix.
        let mut reference: Vec<Complex64> = state_matrix(&sys)
            .complex_eigenvalues()
            .iter()
            .copied()
            .collect();
        let mut got = values;
        for v in [&mut got, &mut reference] {
            v.sort_by(|x, y| x.norm().total_cmp(&y.norm()).then(x.im.total_cmp(&y.im)));
        }
        for (x, y) in got.iter().zip(&reference) {
            assert!((x - y).norm() <= 1e-9 * y.norm(), "{x} vs {y}");
        }
    }

    #[test]
    fn the_large_model_symmetric_path_agrees_with_nalgebra() {
        // faer above NALGEBRA_SYMMETRIC_EIGEN_MAX_DOFS, nalgebra below: on the same 60-DOF
        // matrix both must give the same spectrum.
        let sys = chain(60);
        let s = sys.mass_kg.map(|m| 1.0 / m.sqrt());
        let kt = DMatrix::from_fn(60, 60, |i, j| s[i] * sys.stiffness[(i, j)] * s[j]);
        let (mut fast, _) = symmetric_eigen(kt.clone()).unwrap();
        let mut reference: Vec<f64> = nalgebra::SymmetricEigen::new(kt)
            .eigenvalues
            .iter()
            .copied()
            .collect();
        fast.sort_by(f64::total_cmp);
        reference.sort_by(f64::total_cmp);
        for (a, b) in fast.iter().zip(&reference) {
            assert!((a - b).abs() < 1e-10 * b.abs(), "{a} vs {b}");
        }
    }
}
