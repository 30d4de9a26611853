//! The one decision of whether a kernel runs its AVX2 build: the CPU must have AVX2, and the
//! baseline build can be forced, so that tests (and anyone doubting a result) can run both.
//!
//! The kernels that dispatch here (the modal recurrences of `response::time`, the lock-step
//! route kernel of `objective::route`) are written once and compiled twice, plainly and with
//! `#[target_feature(enable = "avx2")]`. AVX2 without FMA changes the width of the vectors, not
//! the operations or their order (Rust never fuses a multiply and an add on its own), so both
//! builds give the same bits; the tests of each kernel hold that.
//!
//! `CUSHIONOPT_SIMD=baseline` in the environment forces the baseline build for the whole process
//! (read once, at the first dispatch).

use std::sync::OnceLock;

/// Whether the AVX2 builds of the kernels may run: the CPU has AVX2 and the baseline build is
/// not forced. Where this is true, calling a `#[target_feature(enable = "avx2")]` function is
/// sound.
#[inline]
pub(crate) fn avx2() -> bool {
    if forced_baseline() {
        return false;
    }
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether the baseline build is forced: by the environment, or (in unit tests) by
/// [`baseline_only`].
fn forced_baseline() -> bool {
    static BY_ENVIRONMENT: OnceLock<bool> = OnceLock::new();
    #[cfg(test)]
    if testing::FORCED.load(std::sync::atomic::Ordering::SeqCst) {
        return true;
    }
    *BY_ENVIRONMENT.get_or_init(|| {
        std::env::var("CUSHIONOPT_SIMD").is_ok_and(|v| v.eq_ignore_ascii_case("baseline"))
    })
}

#[cfg(test)]
pub(crate) use testing::baseline_only;

#[cfg(test)]
mod testing {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Mutex;

    /// Set while a test runs on the baseline build alone.
    pub(super) static FORCED: AtomicBool = AtomicBool::new(false);
    /// One such test at a time (the flag is the process's). Other tests running meanwhile take
    /// the baseline build too, which gives them the same bits.
    static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

    /// Runs `f` with the AVX2 builds switched off (on every thread, rayon's included).
    pub(crate) fn baseline_only<R>(f: impl FnOnce() -> R) -> R {
        let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
        struct Reset;
        impl Drop for Reset {
            fn drop(&mut self) {
                FORCED.store(false, Ordering::SeqCst);
            }
        }
        FORCED.store(true, Ordering::SeqCst);
        let _reset = Reset;
        f()
    }

    #[test]
    fn the_baseline_can_be_forced() {
        assert!(baseline_only(|| !super::avx2()));
    }
}
