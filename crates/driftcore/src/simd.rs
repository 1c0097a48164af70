//! Wider SIMD where the CPU has it, with the same bits.
//!
//! The hot kernels (the flow stage, the DEM sub-step) are written so that the compiler keeps
//! them on SIMD registers; built for the x86-64 baseline they get SSE2 (2 doubles). Where the
//! CPU has AVX2, the same source compiled with AVX2 enabled runs faster (one core: the flow
//! stage on the 2000 × 100 meander 4.1e6 → 4.9e6 cell updates per second, the DEM jam of 5,000
//! elements 1.61–1.64e7 → 1.69–1.71e7 element sub-steps per second): wider registers in the
//! vectorised loops and three-operand instructions everywhere. FMA is *not*
//! enabled: a fused multiply–add rounds once where a multiply and an add round twice, so it
//! would change results between machines. Without it every operation is the same IEEE
//! operation on the same operands in the same order, so both builds give the same bits
//! (tested: `flow::solver` and `dem` runs with and without).
//!
//! A kernel opts in by having its body `#[inline(always)]` (and the helpers it calls), called
//! from two entry points: one plain, one `#[target_feature(enable = "avx2")]`, into which the
//! body is inlined and so compiled with AVX2; the caller picks one with [`wide`] (a cached CPU
//! check).
use std::sync::atomic::{AtomicBool, Ordering};

static WIDE_ALLOWED: AtomicBool = AtomicBool::new(true);

/// Whether the AVX2 versions of the kernels run: the CPU has AVX2 and [`allow_wide`] has not
/// turned them off.
#[inline]
pub fn wide() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        WIDE_ALLOWED.load(Ordering::Relaxed) && std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Allows (the default) or forbids the AVX2 kernels for the whole process: for comparing the
/// two builds, which give the same results.
pub fn allow_wide(allowed: bool) {
    WIDE_ALLOWED.store(allowed, Ordering::Relaxed);
}

/// Held by the tests that switch the AVX2 kernels off and on (the switch is process-wide).
#[cfg(test)]
pub(crate) static SWITCH_LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Runs `f` once with the AVX2 kernels allowed and once without; returns both results.
#[cfg(test)]
pub(crate) fn with_and_without_wide<T>(mut f: impl FnMut() -> T) -> (T, T) {
    let _switch = SWITCH_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    #[cfg(target_arch = "x86_64")]
    assert_eq!(
        wide(),
        std::arch::is_x86_feature_detected!("avx2"),
        "the AVX2 kernels run exactly where the CPU has AVX2"
    );
    let wide_result = f();
    allow_wide(false);
    assert!(!wide());
    let narrow_result = f();
    allow_wide(true);
    (wide_result, narrow_result)
}
