//! Source terms of the momentum equations (12)–(13), each its own type, built only when the
//! scene has it (STYLE §2: a scene pays only for what it uses).
//!
//! Bed friction (17), riparian trees and piers (19–20, middle and last terms) are all a drag
//! K(h) |u| u per unit bed area with a non-negative coefficient K [-]; their coefficients are
//! summed per cell and applied together point-implicitly: q = q* − dt K |q| q / h² solved
//! exactly, q = 2 q* / (1 + √(1 + 4 a |q*|)), a = dt K / h². That is finite as h → 0, never
//! reverses the flow and has no stability limit, so dense vegetation or a pier row cannot make
//! the update unstable. With Manning friction alone, a = dt g n² / h^{7/3} (DESIGN §2).
//! Eddy viscosity (21) is a flux term ([`turbulence`]); the driftwood reaction (19–20, first
//! term) is an impulse per cell handed over by the coupling ([`external`]).
pub mod external;
pub mod friction;
pub mod piers;
pub(crate) mod turbulence;
pub(crate) mod vegetation;

pub(crate) use external::apply_impulses;
pub(crate) use friction::ManningFriction;
pub(crate) use piers::{PierDrag, PierFootprint};
pub use turbulence::EddyViscosity;
pub(crate) use vegetation::{VegetationDrag, VegetationZone};

use crate::simd::Simd;

/// x^{−1/3}, to within 2 ulp for x ≥ `f64::MIN_POSITIVE` (smaller arguments, zero included,
/// are taken as `MIN_POSITIVE`; callers pass depths, never NaN or ∞), without a division or a
/// branch: a bit-level first guess (3.5 %) and Newton steps y ← y (4 − x y³)/3, the last in
/// correction form so that its rounding is that of a small term. Friction and eddy viscosity
/// need one per cell and stage, both as a divisor; `1.0 / x.cbrt()` costs about twice as much
/// (a correctly rounded `cbrt` and a division) and does not vectorise, and the last bit does
/// not matter for a roughness law.
#[inline(always)]
pub(crate) fn inv_cbrt(x: f64) -> f64 {
    let x = x.max(f64::MIN_POSITIVE);
    // 0x553E… ≈ (4/3) · bits(1.0): minus a third of the exponent, as a first guess.
    let mut y = f64::from_bits(0x553e_f0ff_289d_d796 - x.to_bits() / 3);
    for _ in 0..3 {
        y = y * (4.0 - x * y * y * y) * (1.0 / 3.0);
    }
    let e = 1.0 - x * (y * y * y);
    y + y * e * (1.0 / 3.0)
}

/// A drag term K(h) |u| u per unit bed area.
///
/// The solver evaluates the terms row by row inside its fused update pass, so a term sees a
/// contiguous run of cells at a time.
pub trait DragTerm: Send + Sync + std::fmt::Debug {
    /// Name shown by `driftwood check` and in the timing summary.
    fn name(&self) -> &'static str;
    /// Adds this term's coefficient K [-] to `k` for the cells `first_cell .. first_cell +
    /// depth.len()` with depths `depth` (`k[i]` and `depth[i]` belong to cell `first_cell + i`),
    /// in the cells of that run it covers. `simd`: the build of a vectorised kernel to run
    /// ([`crate::simd`]).
    fn add_coefficient(&self, first_cell: usize, depth: &[f64], k: &mut [f64], simd: Simd);
    /// Called once when the solver is built: a term may reorganise its data for
    /// [`DragTerm::add_coefficient`] (e.g. sort its cells to find a run by bisection).
    fn prepare(&mut self) {}
}

/// Applies the combined implicit drag to the discharges of a run of cells (see module docs):
/// `k`, `depth`, `hu` and `hv` are the same cells. Dry cells lose their momentum.
#[inline(always)]
pub(crate) fn apply_implicit_drag(
    k: &[f64],
    depth: &[f64],
    hu: &mut [f64],
    hv: &mut [f64],
    dt: f64,
    dry_depth: f64,
) {
    // Written with selects instead of branches so that the loops run on SIMD registers; the
    // values of a case that does not apply (a dry cell's a = ∞) are never used. In chunks: the
    // factors first (two divisions and a square root per cell, in a loop of independent
    // iterations), then the update; the same operations as one loop, so the same bits.
    const CHUNK: usize = 32;
    // As many cells as the shortest slice (as a zip of the four would take).
    let n = k.len().min(depth.len()).min(hu.len()).min(hv.len());
    let (depth, hu, hv) = (&depth[..n], &mut hu[..n], &mut hv[..n]);
    for c0 in (0..n).step_by(CHUNK) {
        let c1 = (c0 + CHUNK).min(n);
        let mut factor = [0.0; CHUNK];
        for (f, j) in factor.iter_mut().zip(c0..c1) {
            let (k, h, qx, qy) = (k[j], depth[j], hu[j], hv[j]);
            let a = dt * k / (h * h);
            // |q| without `hypot`: no overflow is possible at physical discharges.
            let q = (qx * qx + qy * qy).sqrt();
            // Computed in every cell and then selected: a branch here would keep the loop off
            // the SIMD registers.
            let implicit = 2.0 / (1.0 + (1.0 + 4.0 * a * q).sqrt());
            *f = if k <= 0.0 { 1.0 } else { implicit };
        }
        for (f, j) in factor.iter().zip(c0..c1) {
            let wet = depth[j] > dry_depth;
            hu[j] = if wet { hu[j] * f } else { 0.0 };
            hv[j] = if wet { hv[j] * f } else { 0.0 };
        }
    }
}

/// Work done by the optional terms since the solver was built: cell evaluations (cells ×
/// stages; rows a block recomputes from its upstream neighbour included), counted per row
/// where the term is entered, so a term that is not in the scene shows no work at all. The
/// counts are integers added per row, so they cost nothing measurable and do not depend on
/// the number of threads (every block is counted once per stage).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SourceWork {
    /// Stages run (two per step at second order, one at first).
    pub stages: u64,
    /// Cells passed to each drag term, in the order of [`crate::flow::FlowSolver::drag`].
    pub drag_cells: Vec<u64>,
    /// Cells whose eddy stresses were evaluated (0 without eddy viscosity).
    pub eddy_cells: u64,
}

/// Zeroes the momentum of dry cells.
pub(crate) fn zero_dry(h: &[f64], hu: &mut [f64], hv: &mut [f64], dry: f64) {
    for ((&h, qx), qy) in h.iter().zip(hu.iter_mut()).zip(hv.iter_mut()) {
        if h <= dry {
            *qx = 0.0;
            *qy = 0.0;
        }
    }
}

/// Kurganov & Petrova's (2007) velocity desingularisation of thin films, applied to the state:
/// in a cell with `dry` < h < `eps` the discharge becomes h u with
/// u = √2 h q / √(h⁴ + max(h⁴, ε⁴)) = √2 h q / √(h⁴ + ε⁴), so q ← q · √2 h² / √(h⁴ + ε⁴).
/// The velocity q/h of a film tends to zero with h instead of growing as 1/h with the round-off
/// of its momentum, and every later use of the state (fluxes, the step limit, the output) sees
/// that velocity. At h ≥ ε the formula is q/h itself, so deeper cells are left bit for bit;
/// `eps` ≤ `dry` (0 among them) does nothing.
pub(crate) fn desingularise_films(h: &[f64], hu: &mut [f64], hv: &mut [f64], dry: f64, eps: f64) {
    if eps <= dry {
        return;
    }
    let e4 = (eps * eps) * (eps * eps);
    for ((&h, qx), qy) in h.iter().zip(hu.iter_mut()).zip(hv.iter_mut()) {
        if h > dry && h < eps {
            let h2 = h * h;
            let f = std::f64::consts::SQRT_2 * h2 / (h2 * h2 + e4).sqrt();
            *qx *= f;
            *qy *= f;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn films_keep_the_desingularised_velocity_and_deeper_cells_their_bits() {
        let (dry, eps) = (1e-9, 1e-7);
        let h = [0.0, 5e-10, 1e-8, 5e-8, 1e-7, 2e-7, 0.5];
        let (q0x, q0y): (Vec<f64>, Vec<f64>) = h.iter().map(|&h| (3.0 * h, -4.0 * h)).unzip();
        let (mut qx, mut qy) = (q0x.clone(), q0y.clone());
        desingularise_films(&h, &mut qx, &mut qy, dry, eps);
        for k in 0..h.len() {
            if h[k] <= dry || h[k] >= eps {
                assert_eq!(
                    (qx[k].to_bits(), qy[k].to_bits()),
                    (q0x[k].to_bits(), q0y[k].to_bits())
                );
            } else {
                // u = √2 h q / √(h⁴ + ε⁴): at speed 5 m/s, h = ε/10 keeps 1.41 % of it.
                let want =
                    std::f64::consts::SQRT_2 * h[k].powi(2) / (h[k].powi(4) + eps.powi(4)).sqrt();
                assert!(
                    (qx[k] / q0x[k] - want).abs() < 1e-14 && (qy[k] / q0y[k] - want).abs() < 1e-14
                );
                assert!(qx[k].abs() < q0x[k].abs(), "a film is slowed");
            }
        }
        let speed = |k: usize| qx[k].hypot(qy[k]) / h[k];
        assert!(
            (speed(2) - 5.0 * 0.01 * std::f64::consts::SQRT_2 / (1.0 + 1e-4f64).sqrt()).abs()
                < 1e-12
        );
        // Off when ε is not above the dry depth.
        let (mut qx, mut qy) = (q0x.clone(), q0y.clone());
        desingularise_films(&h, &mut qx, &mut qy, 1e-6, 1e-7);
        assert_eq!((qx, qy), (q0x, q0y));
    }

    #[test]
    fn implicit_drag_solves_backward_euler_exactly() {
        let (h, dt, k) = (0.5, 0.3, 0.02);
        let (mut qx, mut qy) = (vec![1.2], vec![-0.4]);
        let (qx0, qy0) = (qx[0], qy[0]);
        apply_implicit_drag(&[k], &[h], &mut qx, &mut qy, dt, 1e-6);
        let q = qx[0].hypot(qy[0]);
        // q + dt K |q| q / h² = q*
        assert!((qx[0] + dt * k * q * qx[0] / (h * h) - qx0).abs() < 1e-14);
        assert!((qy[0] + dt * k * q * qy[0] / (h * h) - qy0).abs() < 1e-14);
        assert!(qx[0] > 0.0 && qy[0] < 0.0, "never reverses");
    }

    #[test]
    fn inverse_cube_root_within_two_ulp() {
        // From a 1 µm film to a 20 km column, the whole range of depths (and beyond).
        for k in 0..200_000 {
            let x = 1e-7 * 1.000_15f64.powi(k);
            let (fast, exact) = (inv_cbrt(x), 1.0 / x.cbrt());
            assert!(
                (fast - exact).abs() <= 2.0 * f64::EPSILON * exact,
                "{x}: {fast} vs {exact}"
            );
        }
        assert_eq!(inv_cbrt(0.0), inv_cbrt(f64::MIN_POSITIVE));
        assert!(inv_cbrt(0.0).is_finite());
    }

    #[test]
    fn film_stays_finite() {
        let (mut qx, mut qy) = (vec![1e-3], vec![0.0]);
        apply_implicit_drag(
            &[9.81 * 0.01 / 1e-3f64.cbrt()],
            &[1e-3],
            &mut qx,
            &mut qy,
            10.0,
            1e-6,
        );
        assert!(qx[0].is_finite() && qx[0] > 0.0 && qx[0] < 1e-3);
    }
}
