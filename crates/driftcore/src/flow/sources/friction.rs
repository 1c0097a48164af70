//! Bed friction, eq. (17): τ_b/ρ = g n² |u| u / h^{1/3} (Manning), i.e. K = g n² / h^{1/3}.
use super::{inv_cbrt, DragTerm};
use crate::simd::Simd;

/// Manning friction, uniform or per cell.
#[derive(Clone, Debug)]
pub(crate) struct ManningFriction {
    /// g n² [m s⁻² · s² m^{-2/3}] per cell.
    g_n2: Vec<f64>,
    /// Below this depth the coefficient is that of this depth (momentum is zeroed anyway).
    dry_depth: f64,
}

impl ManningFriction {
    /// `manning_n` [s m^-1/3] per cell.
    pub fn new(manning_n: &[f64], g: f64, dry_depth: f64) -> Self {
        ManningFriction {
            g_n2: manning_n.iter().map(|n| g * n * n).collect(),
            dry_depth,
        }
    }
}

impl DragTerm for ManningFriction {
    fn name(&self) -> &'static str {
        "bed friction (Manning)"
    }
    fn add_coefficient(&self, first_cell: usize, depth: &[f64], k: &mut [f64], simd: Simd) {
        let g_n2 = &self.g_n2[first_cell..first_cell + depth.len()];
        #[cfg(target_arch = "x86_64")]
        if simd.wide() {
            // SAFETY: `Simd::wide` is true only where the CPU has AVX2.
            return unsafe { add_manning_avx2(g_n2, depth, self.dry_depth, k) };
        }
        add_manning(g_n2, depth, self.dry_depth, k)
    }
}

/// K += g n² / h^{1/3} per cell (a loop the compiler vectorises).
#[inline(always)]
fn add_manning(g_n2: &[f64], depth: &[f64], dry_depth: f64, k: &mut [f64]) {
    for ((k, &h), &gn2) in k.iter_mut().zip(depth).zip(g_n2) {
        *k += gn2 * inv_cbrt(h.max(dry_depth));
    }
}

/// [`add_manning`] compiled with AVX2 ([`crate::simd`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn add_manning_avx2(g_n2: &[f64], depth: &[f64], dry_depth: f64, k: &mut [f64]) {
    add_manning(g_n2, depth, dry_depth, k)
}
