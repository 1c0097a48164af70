//! Afflux of a row of bridge piers in a rectangular channel: the two standard methods of
//! bridge hydraulics (HEC-RAS Hydraulic Reference Manual, ch. 5, "low flow" class A).
//!
//! Section 3 is downstream of the piers where the flow has re-expanded (depth y₃, velocity
//! V₃), section 1 upstream of them (y₁); the afflux is y₁ − y₃. The blockage α is the pier
//! width over the pier spacing (the obstructed fraction of the section).
//!
//! - **Yarnell (1934)**, the empirical pier equation:
//!   y₁ − y₃ = 2 K (K + 10 ω − 0.6)(α + 15 α⁴) V₃²/(2g), ω = V₃²/(2g y₃), K the pier shape
//!   coefficient ([`yarnell_k`]).
//! - **Momentum**: momentum between sections 1 and 3 of a frictionless horizontal channel,
//!   per unit width, with the pier drag ½ C_D α y₁ V₁² on the upstream depth and velocity:
//!   ½ g y₁² + q²/y₁ − ½ C_D α q²/y₁ = ½ g y₃² + q²/y₃, solved for the subcritical y₁
//!   ([`momentum_upstream_depth`]); C_D from [`momentum_cd`].
use super::{find_root_bracketed, ROOT_RELATIVE_TOLERANCE};
use crate::scene::schema::PierShape;

/// Yarnell's pier shape coefficient K [-] (HEC-RAS Table 5-1): 1.25 for square nose and tail,
/// 0.90 for semicircular nose and tail.
pub(crate) fn yarnell_k(shape: PierShape) -> f64 {
    match shape {
        PierShape::Rectangular => 1.25,
        PierShape::RoundNosed => 0.90,
    }
}

/// The pier drag coefficient C_D [-] of the momentum method (HEC-RAS Table 5-2): 2.00 for a
/// square nose, 1.33 for an elongated pier with semicircular ends.
pub(crate) fn momentum_cd(shape: PierShape) -> f64 {
    match shape {
        PierShape::Rectangular => 2.0,
        PierShape::RoundNosed => 1.33,
    }
}

/// Yarnell's afflux y₁ − y₃ [m] for shape coefficient `k`, blockage `alpha` [-], downstream
/// velocity `v3` [m/s] and depth `y3` [m].
pub(crate) fn yarnell_afflux(k: f64, alpha: f64, v3: f64, y3: f64, g: f64) -> f64 {
    let head = v3 * v3 / (2.0 * g);
    let omega = head / y3;
    2.0 * k * (k + 10.0 * omega - 0.6) * (alpha + 15.0 * alpha.powi(4)) * head
}

/// The subcritical upstream depth y₁ [m] of the momentum balance (module docs) for unit
/// discharge `q` [m²/s], downstream depth `y3` [m], blockage `alpha` and drag coefficient
/// `cd`. NaN when no subcritical depth balances (the piers choke the flow).
pub(crate) fn momentum_upstream_depth(q: f64, y3: f64, alpha: f64, cd: f64, g: f64) -> f64 {
    let m3 = 0.5 * g * y3 * y3 + q * q / y3;
    let a = (1.0 - 0.5 * cd * alpha) * q * q;
    let f = |y: f64| (0.5 * g * y * y + a / y - m3, g * y - a / (y * y));
    // The momentum function has its minimum at y³ = a/g; the subcritical root is above it.
    let y_min = (a.max(0.0) / g).cbrt().max(y3);
    let mut hi = 2.0 * y3;
    while f(hi).0 < 0.0 {
        hi *= 2.0;
    }
    if f(y_min).0 > 0.0 {
        return f64::NAN;
    }
    find_root_bracketed(f, y_min, hi, ROOT_RELATIVE_TOLERANCE * hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yarnell_matches_a_hand_calculation() {
        // K = 1.25, α = 0.1, V₃ = 2 m/s, y₃ = 2 m: V²/2g = 0.203874 m, ω = 0.101937,
        // 2 × 1.25 × (1.25 + 1.01937 − 0.6) × (0.1 + 0.0015) × 0.203874.
        let d = yarnell_afflux(1.25, 0.1, 2.0, 2.0, 9.81);
        let head = 4.0 / 19.62;
        let expect = 2.0 * 1.25 * (1.25 + 10.0 * head / 2.0 - 0.6) * 0.1015 * head;
        assert!(
            (d - expect).abs() < 1e-15 && (d - 0.08640).abs() < 1e-4,
            "{d}"
        );
    }

    #[test]
    fn momentum_depth_balances_and_grows_with_the_drag() {
        let (g, y3): (f64, f64) = (9.81, 1.0);
        let q = 0.5 * (g * y3).sqrt() * y3;
        let y1 = momentum_upstream_depth(q, y3, 0.15, 2.0, g);
        let lhs = 0.5 * g * y1 * y1 + q * q / y1 - 0.5 * 2.0 * 0.15 * q * q / y1;
        let rhs = 0.5 * g * y3 * y3 + q * q / y3;
        assert!((lhs - rhs).abs() < 1e-12 * rhs, "{lhs} vs {rhs}");
        assert!(y1 > y3);
        assert!(momentum_upstream_depth(q, y3, 0.15, 1.33, g) < y1);
        assert!(momentum_upstream_depth(q, y3, 0.0, 2.0, g) - y3 < 1e-12);
    }
}
