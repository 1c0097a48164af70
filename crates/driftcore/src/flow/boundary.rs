//! Boundary conditions: discharge inflow (constant or a hydrograph) spread across the section
//! by conveyance, with a depth for supercritical inflow; downstream normal depth / fixed stage
//! / critical depth / free outflow; slip walls.
//!
//! How many conditions a boundary takes is set by the characteristics u − c, u + c (in the
//! face-normal frame, normal pointing downstream): a subcritical inflow (|u| < c) has one
//! entering characteristic (one condition: the discharge), a supercritical inflow two (the
//! discharge and a depth or stage); a subcritical outflow one (a stage, a normal depth or the
//! critical depth), a supercritical outflow none. The scene builder states the regime of each
//! boundary from the initial (or normal-depth) state and refuses a boundary that gives the
//! wrong number ([`Regime`]).
//!
//! Each boundary face gets a ghost state from the interior side and the condition:
//! - inflow: the unit discharge q_j = Q(t) K_j / Σ K_k L_k with conveyance K = h^{5/3}/n of the
//!   interior cells. With a given depth h_d (depth, stage − z_b, or the normal depth
//!   (n q/√S)^{3/5}) that makes the inflow supercritical (q_j > h_d √(g h_d)), the ghost is
//!   (h_d, q_j/h_d): both conditions. Otherwise the ghost depth h_b solves
//!   q_j/h_b − 2√(g h_b) = u_i − 2√(g h_i) (the Riemann invariant that leaves the domain
//!   upstream), a monotone equation with one root for any interior state, so the condition
//!   also works on a dry bed and on both sides of Froude 1. The mass flux is exactly q_j;
//! - stage / normal depth: the outgoing invariant R = u_i + 2 c_i and the given depth h_d fix
//!   the ghost: c_b = max(√(g h_d), R/3), u_b = R − 2 c_b. The max is the critical state of
//!   the invariant (u_b = c_b = R/3): a level below the critical depth cannot be imposed on a
//!   subcritical outflow, which then leaves at critical depth (a free overfall) instead of
//!   being pulled supercritical. A supercritical interior (u_i ≥ c_i) takes no condition: the
//!   ghost is the interior side. At u_i = c_i, R/3 = c_i, so the ghost is continuous as the
//!   Froude number crosses 1 whenever the given level is at or below the critical one;
//! - critical: the same with h_d = 0, i.e. the critical state R/3 (a weir or a free overfall);
//! - free: zero gradient (transmissive), for supercritical outflow;
//! - wall: mirror state (normal velocity reversed), i.e. slip.
use crate::error::{Error, Result};

/// Discharge against time.
#[derive(Clone, Debug, PartialEq)]
pub enum Hydrograph {
    Constant(f64),
    /// (time [s], discharge [m³/s]) pairs, increasing in time; linear in between, held
    /// constant outside.
    Table(Vec<(f64, f64)>),
}

impl Hydrograph {
    pub fn at(&self, t: f64) -> f64 {
        match self {
            Hydrograph::Constant(q) => *q,
            Hydrograph::Table(tab) => {
                if t <= tab[0].0 {
                    return tab[0].1;
                }
                for w in tab.windows(2) {
                    if t <= w[1].0 {
                        let f = (t - w[0].0) / (w[1].0 - w[0].0);
                        return w[0].1 + f * (w[1].1 - w[0].1);
                    }
                }
                tab[tab.len() - 1].1
            }
        }
    }

    pub fn validate(&self, key: &str) -> Result<()> {
        match self {
            Hydrograph::Constant(q) if q.is_finite() && *q >= 0.0 => Ok(()),
            Hydrograph::Constant(q) => Err(Error::arg(key, q, "a finite discharge ≥ 0 m³/s")),
            Hydrograph::Table(tab) => {
                if tab.is_empty() {
                    return Err(Error::arg(
                        key,
                        "[]",
                        "at least one [time_s, discharge_m3s] pair",
                    ));
                }
                for (k, &(t, q)) in tab.iter().enumerate() {
                    if !(t.is_finite() && q.is_finite() && q >= 0.0) {
                        return Err(Error::arg(
                            key,
                            format!("[{t}, {q}]"),
                            "finite times and discharges ≥ 0",
                        ));
                    }
                    if k > 0 && t <= tab[k - 1].0 {
                        return Err(Error::arg(
                            key,
                            format!("time {t} after {}", tab[k - 1].0),
                            "strictly increasing times",
                        ));
                    }
                }
                Ok(())
            }
        }
    }
}

/// Upstream boundary (i = 0).
#[derive(Clone, Debug, PartialEq)]
pub enum Upstream {
    Wall,
    /// Discharge Q(t) spread by conveyance; `manning_n` weights the conveyance. `depth`: the
    /// second condition of a supercritical inflow (None: discharge only).
    Discharge {
        hydrograph: Hydrograph,
        manning_n: f64,
        depth: Option<InflowDepth>,
    },
}

/// The depth a supercritical inflow is given at its face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InflowDepth {
    /// Depth above the face bed [m].
    Depth(f64),
    /// Water level [m]: depth = level − z_face.
    Level(f64),
    /// Manning normal depth (n q/√S)^{3/5} of the face's unit discharge.
    Normal { slope: f64, manning_n: f64 },
}

impl InflowDepth {
    /// Depth [m] at a face with bed `z_face` [m] carrying the unit discharge `q` [m²/s].
    #[inline]
    pub fn at(&self, q: f64, z_face: f64) -> f64 {
        match *self {
            InflowDepth::Depth(d) => d,
            InflowDepth::Level(l) => (l - z_face).max(0.0),
            InflowDepth::Normal { slope, manning_n } => {
                (manning_n * q.max(0.0) / slope.sqrt()).powf(0.6)
            }
        }
    }
}

/// Downstream boundary (i = ni).
#[derive(Clone, Debug, PartialEq)]
pub enum Downstream {
    Wall,
    Free,
    Stage {
        level_m: f64,
    },
    NormalDepth {
        slope: f64,
        manning_n: f64,
    },
    /// Critical depth for the outgoing invariant (a free overfall or a weir crest).
    Critical,
}

/// Flow regime at a boundary, with the Froude number it was judged from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Regime {
    Subcritical {
        froude: f64,
    },
    Supercritical {
        froude: f64,
    },
    /// No water or no flow to judge from (a dry inlet on a flat or frictionless bed).
    Unknown,
}

impl Regime {
    /// The regime of depth `h` [m] carrying unit discharge `q` [m²/s] (Froude exactly 1 counts
    /// as subcritical: one characteristic is stationary, one condition is needed at the outflow
    /// and at most one may be given at the inflow).
    pub fn of(h: f64, q: f64, g: f64) -> Regime {
        if h.is_nan() || h <= 0.0 || !q.is_finite() {
            return Regime::Unknown;
        }
        let froude = q.abs() / (h * (g * h).sqrt());
        if froude > 1.0 {
            Regime::Supercritical { froude }
        } else {
            Regime::Subcritical { froude }
        }
    }
}

impl std::fmt::Display for Regime {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Regime::Subcritical { froude } => write!(f, "subcritical (Froude {froude:.3})"),
            Regime::Supercritical { froude } => write!(f, "supercritical (Froude {froude:.3})"),
            Regime::Unknown => write!(f, "unknown (no water at the boundary)"),
        }
    }
}

/// Ghost depth at a discharge inflow: the given depth `given` [m] where it makes the inflow of
/// `q` [m²/s] supercritical, else the invariant depth [`inflow_depth`].
#[inline]
pub fn inflow_ghost_depth(q: f64, h_i: f64, u_i: f64, g: f64, given: Option<f64>) -> f64 {
    match given {
        Some(d) if d > 0.0 && q > d * (g * d).sqrt() => d,
        _ => inflow_depth(q, h_i, u_i, g),
    }
}

/// Ghost (depth, normal velocity) at an outflow face from the interior side (depth `h_i`,
/// normal velocity `u_i`): `given` is the imposed depth (None: the critical condition);
/// see the module docs.
#[inline]
pub fn outflow_ghost(given: Option<f64>, h_i: f64, u_i: f64, g: f64) -> (f64, f64) {
    let c_i = (g * h_i).sqrt();
    if u_i >= c_i {
        return (h_i, u_i);
    }
    let c_crit = ((u_i + 2.0 * c_i) / 3.0).max(0.0);
    match given.map(|h| (h, (g * h).sqrt())) {
        Some((h, c_b)) if c_b >= c_crit => (h, u_i + 2.0 * (c_i - c_b)),
        _ => (c_crit * c_crit / g, c_crit),
    }
}

/// Ghost depth at a discharge inflow for unit discharge `q` [m²/s] against an interior state
/// with depth `h_i` and inward normal velocity `u_i` (see the module docs).
pub fn inflow_depth(q: f64, h_i: f64, u_i: f64, g: f64) -> f64 {
    if q <= 0.0 {
        return h_i.max(0.0);
    }
    let target = u_i - 2.0 * (g * h_i.max(0.0)).sqrt();
    let f = |h: f64| q / h - 2.0 * (g * h).sqrt() - target;
    // f decreases monotonically from +∞ to −∞: bracket then bisect-Newton.
    let (mut lo, mut hi) = (1e-12, h_i.max((q * q / g).cbrt()).max(1e-6));
    while f(hi) > 0.0 {
        lo = hi;
        hi *= 2.0;
    }
    let mut h = 0.5 * (lo + hi);
    for _ in 0..100 {
        let fh = f(h);
        if fh > 0.0 {
            lo = h;
        } else {
            hi = h;
        }
        let df = -q / (h * h) - (g / h).sqrt();
        let mut next = h - fh / df;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - h).abs() <= 1e-15 * h {
            return next;
        }
        h = next;
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inflow_depth_satisfies_invariant() {
        let g = 9.81;
        for (q, h, u) in [(2.0, 1.0, 1.5), (4.0, 0.0, 0.0), (0.1, 3.0, -0.2)] {
            let hb = inflow_depth(q, h, u, g);
            let lhs = q / hb - 2.0 * (g * hb).sqrt();
            let rhs = u - 2.0 * (g * h).sqrt();
            assert!((lhs - rhs).abs() < 1e-9, "{q} {h} {u}: {lhs} vs {rhs}");
        }
    }

    #[test]
    fn outflow_ghost_is_continuous_across_froude_one_and_keeps_the_invariant() {
        let g = 9.81;
        let h: f64 = 1.0;
        let c = (g * h).sqrt();
        // Below critical: the invariant is kept; the critical condition gives u = c.
        for fr in [0.3, 0.9, 0.99, 0.999999] {
            let u = fr * c;
            let (hb, ub) = outflow_ghost(Some(1.2), h, u, g);
            assert!((ub + 2.0 * (g * hb).sqrt() - (u + 2.0 * c)).abs() < 1e-12);
            let (hc, uc) = outflow_ghost(None, h, u, g);
            assert!((uc - (g * hc).sqrt()).abs() < 1e-12, "critical ghost");
            // A stage below the critical depth is clipped to it.
            assert_eq!(outflow_ghost(Some(1e-3), h, u, g), (hc, uc));
        }
        // Either side of Froude 1 the critical ghost meets the interior state.
        let below = outflow_ghost(None, h, c * (1.0 - 1e-12), g);
        let above = outflow_ghost(None, h, c * (1.0 + 1e-12), g);
        assert!((below.0 - above.0).abs() < 1e-10 && (below.1 - above.1).abs() < 1e-10);
        // Supercritical: the interior side.
        assert_eq!(outflow_ghost(Some(5.0), h, 2.0 * c, g), (h, 2.0 * c));
    }

    #[test]
    fn supercritical_inflow_takes_the_given_depth_subcritical_the_invariant() {
        let g = 9.81;
        // q = 2, d = 0.5: Froude 1.81, supercritical: the depth is imposed.
        assert_eq!(inflow_ghost_depth(2.0, 1.0, 1.0, g, Some(0.5)), 0.5);
        // d = 1.5: subcritical, the depth is not imposed.
        let h = inflow_ghost_depth(2.0, 1.0, 1.0, g, Some(1.5));
        assert_eq!(h, inflow_depth(2.0, 1.0, 1.0, g));
        assert!(matches!(
            Regime::of(0.5, 2.0, g),
            Regime::Supercritical { .. }
        ));
        assert!(matches!(
            Regime::of(1.5, 2.0, g),
            Regime::Subcritical { .. }
        ));
        assert_eq!(Regime::of(0.0, 2.0, g), Regime::Unknown);
    }

    #[test]
    fn hydrograph_interpolates_and_validates() {
        let h = Hydrograph::Table(vec![(0.0, 20.0), (100.0, 400.0)]);
        assert_eq!(h.at(50.0), 210.0);
        assert_eq!(h.at(500.0), 400.0);
        assert!(Hydrograph::Table(vec![(0.0, 1.0), (0.0, 2.0)])
            .validate("q")
            .is_err());
        assert!(Hydrograph::Constant(f64::NAN).validate("q").is_err());
    }
}
