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
//! (tested: `flow::solver` and `dem` runs with each).
//!
//! A kernel opts in by having its body `#[inline(always)]` (and the helpers it calls), called
//! from two entry points: one plain, one `#[target_feature(enable = "avx2")]`, into which the
//! body is inlined and so compiled with AVX2; the caller picks one with [`Simd::wide`]. Which
//! build runs is a setting of each model ([`crate::Model::set_simd`]), handed down to the
//! flow stages and the DEM sub-steps, not a process-wide switch: by default the widest the
//! CPU has ([`Simd::detect`]), `Simd::BASELINE` (tests) to compare the two builds.

/// Which build of the hot kernels runs. Only [`Simd::detect`] gives the AVX2 build, and only
/// on a CPU that has AVX2, so a kernel may call its AVX2 entry point whenever
/// [`Simd::wide`] says so.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Simd {
    wide: bool,
}

impl Simd {
    /// The baseline build (SSE2 on x86-64): the same results as the AVX2 one.
    #[cfg(any(test, not(target_arch = "x86_64")))]
    pub(crate) const BASELINE: Simd = Simd { wide: false };

    /// The widest build this CPU runs: AVX2 where it has it.
    pub(crate) fn detect() -> Simd {
        #[cfg(target_arch = "x86_64")]
        {
            Simd {
                wide: std::arch::is_x86_feature_detected!("avx2"),
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            Simd::BASELINE
        }
    }

    /// Whether the AVX2 versions of the kernels run (the CPU has AVX2).
    #[inline(always)]
    pub(crate) fn wide(self) -> bool {
        self.wide
    }
}

impl Default for Simd {
    fn default() -> Simd {
        Simd::detect()
    }
}

/// Runs `f` with the widest kernels and with the baseline ones; returns both results.
#[cfg(test)]
pub(crate) fn with_and_without_wide<T>(mut f: impl FnMut(Simd) -> T) -> (T, T) {
    #[cfg(target_arch = "x86_64")]
    assert_eq!(
        Simd::detect().wide(),
        std::arch::is_x86_feature_detected!("avx2"),
        "the AVX2 kernels run exactly where the CPU has AVX2"
    );
    assert!(!Simd::BASELINE.wide());
    (f(Simd::detect()), f(Simd::BASELINE))
}
