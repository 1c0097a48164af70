//! External momentum per cell: the driftwood reaction, eq. (19–20) first term.
//!
//! The coupling sums, per cell, the drag impulses I [N s] that the water gave to the elements
//! in that cell during a flow step; the water loses exactly that momentum:
//! Δ(hu, hv) = −I / (ρ A). Applied as one explicit update after the flow step, so water and
//! logs exchange equal and opposite momentum to round-off. Dry cells take no momentum: their
//! share is reported back so the budget stays closed.

/// Applies impulses `impulse[c]` [N s] taken *from* the water; returns the impulse that could
/// not be applied because the cell was dry [N s].
pub(crate) fn apply_impulses(
    impulse: &[[f64; 2]],
    area: &[f64],
    depth: &[f64],
    hu: &mut [f64],
    hv: &mut [f64],
    rho: f64,
    dry_depth: f64,
) -> [f64; 2] {
    let mut rejected = [0.0, 0.0];
    for c in 0..impulse.len() {
        let [ix, iy] = impulse[c];
        if ix == 0.0 && iy == 0.0 {
            continue;
        }
        if depth[c] <= dry_depth {
            rejected[0] += ix;
            rejected[1] += iy;
            continue;
        }
        hu[c] -= ix / (rho * area[c]);
        hv[c] -= iy / (rho * area[c]);
    }
    rejected
}
