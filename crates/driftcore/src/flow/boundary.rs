//! Boundary conditions as ghost states: discharge inflow (constant or a hydrograph) spread
//! across the section by conveyance, with a depth for supercritical inflow; downstream normal
//! depth / fixed stage / critical depth / free outflow; slip walls. Everything the flow knows
//! about its boundaries is here: the stage loop ([`super::solver`]) asks this module for the
//! flux of each boundary face and the slopes of each boundary cell, the time step for the
//! inflow into a dry inlet (`dry_inlet_rate`), and the scene builder for the normal depth and
//! the bed at the inlet.
//!
//! How many conditions a boundary takes is set by the characteristics u − c, u + c (in the
//! face-normal frame, normal pointing downstream): a subcritical inflow (|u| < c) has one
//! entering characteristic (one condition: the discharge), a supercritical inflow two (the
//! discharge and a depth or stage); a subcritical outflow one (a stage, a normal depth or the
//! critical depth), a supercritical outflow none. The scene builder states the regime of each
//! boundary from the initial (or normal-depth) state and refuses a boundary that gives the
//! wrong number ([`Regime`]).
//!
//! The bed at an open boundary face is extrapolated linearly from the boundary cell and its
//! inner neighbour ([`extrapolated_face_bed`]), so a sloping reach continues through the
//! boundary. The ghost side of an open boundary is given at the face (its values are the
//! boundary values), which keeps stage and normal-depth conditions second order on a slope.
//!
//! Each boundary face gets a ghost state from the interior side and the condition:
//! - inflow: the unit discharge q_j = Q(t) K_j / Σ K_k L_k with conveyance K = h^{5/3}/n of the
//!   interior cells ([`inflow_unit_discharges`]; h at least [`MIN_CONVEYANCE_DEPTH_M`], so a
//!   dry inlet cell gets its share). With a given depth h_d (depth, stage − z_b, or the normal
//!   depth (n q/√S)^{3/5}, [`normal_depth`]) that makes the inflow supercritical
//!   (q_j > h_d √(g h_d)), the ghost is (h_d, q_j/h_d): both conditions. Otherwise the ghost
//!   depth h_b solves q_j/h_b − 2√(g h_b) = u_i − 2√(g h_i) (the Riemann invariant that leaves
//!   the domain upstream), a monotone equation with one root for any interior state, so the
//!   condition also works on a dry bed and on both sides of Froude 1. The ghost velocity is
//!   q_j/h_b along the face normal (no tangential part). The flux of an inlet face
//!   (`inlet_flux`): the mass flux is exactly q_j L_j; the momentum flux is, for a
//!   supercritical inflow (every wave entering), the physical flux of the ghost state, and
//!   otherwise the HLLC flux between the ghost and the interior side, whose dissipation damps
//!   the odd-even mode that a purely physical boundary flux leaves near the inlet. Both take
//!   the hydrostatic and centred bed terms of an interior face ([`super::face`]);
//! - stage / normal depth: the outgoing invariant R = u_i + 2 c_i and the given depth h_d fix
//!   the ghost: c_b = max(√(g h_d), R/3), u_b = R − 2 c_b. The max is the critical state of
//!   the invariant (u_b = c_b = R/3): a level below the critical depth cannot be imposed on a
//!   subcritical outflow, which then leaves at critical depth (a free overfall) instead of
//!   being pulled supercritical. A supercritical interior (u_i ≥ c_i) takes no condition: the
//!   ghost is the interior side. At u_i = c_i, R/3 = c_i, so the ghost is continuous as the
//!   Froude number crosses 1 whenever the given level is at or below the critical one. The
//!   normal depth is that of the interior side's unit discharge h_i u_i (the interior depth
//!   where it does not flow out);
//! - critical: the same with h_d = 0, i.e. the critical state R/3 (a weir or a free overfall);
//! - free: zero gradient (transmissive), for supercritical outflow;
//! - wall: mirror state (normal velocity reversed, tangential kept, same bed), i.e. slip;
//!   also the faces of solid cells ([`super::solid`]).
//!
//! Every open-boundary face goes through the HLLC flux of [`super::face`] against its ghost
//! (the supercritical inlet excepted, above). Outflow and inflow cells get second-order slopes
//! too (`inlet_slopes`, `outlet_slopes`), so the boundary cells are not first order.
use super::face::{face, physical_inflow, FaceRecord};
use super::reconstruction::{FaceSide, Limiter};
use super::solid::WallSide;
use super::state::FlowState;
use crate::error::{Error, Result};
use crate::grid::Grid;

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
            InflowDepth::Normal { slope, manning_n } => normal_depth(q.max(0.0), slope, manning_n),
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
pub(crate) enum Regime {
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

/// Manning normal depth (n q / √S)^{3/5} [m] of a wide strip carrying the unit discharge
/// `q` ≥ 0 [m²/s] down the energy slope `slope` [-] with roughness `manning_n` [s m^-1/3].
#[inline(always)]
pub fn normal_depth(q: f64, slope: f64, manning_n: f64) -> f64 {
    (manning_n * q / slope.sqrt()).powf(0.6)
}

/// Manning unit discharge h^{5/3} √S / n [m²/s] of a wide strip of depth `h` [m] on the energy
/// slope `slope` [-] with roughness `manning_n` [s m^-1/3] (its inverse is [`normal_depth`]).
#[inline]
pub(crate) fn manning_unit_discharge(h: f64, slope: f64, manning_n: f64) -> f64 {
    h.powf(5.0 / 3.0) * slope.sqrt() / manning_n
}

/// Manning velocity h^{2/3} √S / n [m/s] of a wide strip (see [`manning_unit_discharge`]).
#[inline]
pub(crate) fn manning_velocity(h: f64, slope: f64, manning_n: f64) -> f64 {
    h.powf(2.0 / 3.0) * slope.sqrt() / manning_n
}

/// Depth [m] below which an inlet cell's conveyance weight is taken at this depth: a dry inlet
/// cell still receives its share of the discharge.
pub(crate) const MIN_CONVEYANCE_DEPTH_M: f64 = 1e-3;

/// The unit discharges q_j = Q K_j / Σ_k K_k L_k [m²/s] of the inlet faces (the conveyance split
/// of the module docs): `q_total` Q [m³/s], the inlet cells' `depth` h_j [m] and their inlet
/// faces' lengths `face_len` L_j [m]; K_j = max(h_j, [`MIN_CONVEYANCE_DEPTH_M`])^{5/3} / n.
pub(crate) fn inflow_unit_discharges<'a>(
    q_total: f64,
    manning_n: f64,
    depth: &'a [f64],
    face_len: &'a [f64],
) -> impl Iterator<Item = f64> + 'a {
    let weight = move |h: f64| h.max(MIN_CONVEYANCE_DEPTH_M).powf(5.0 / 3.0) / manning_n;
    let sum: f64 = depth
        .iter()
        .zip(face_len)
        .map(|(&h, l)| weight(h) * l)
        .sum();
    depth.iter().map(move |&h| q_total * weight(h) / sum)
}

/// Bed [m] at an open boundary face of a cell with bed `z_cell`: linearly extrapolated from the
/// cell and its inner neighbour's bed `z_inner` (the cell's own bed on a grid one row long).
#[inline(always)]
pub(crate) fn extrapolated_face_bed(z_cell: f64, z_inner: Option<f64>) -> f64 {
    z_inner.map_or(z_cell, |zi| z_cell + 0.5 * (z_cell - zi))
}

/// Bed [m] at the inlet face of column `j` ([`extrapolated_face_bed`]).
#[inline]
pub(crate) fn inlet_face_bed(grid: &Grid, j: usize) -> f64 {
    let z = &grid.z_bed;
    extrapolated_face_bed(z[j], (grid.ni > 1).then(|| z[j + grid.nj]))
}

/// Bed [m] at the outlet face of column `j` ([`extrapolated_face_bed`]).
#[inline]
pub(crate) fn outlet_face_bed(grid: &Grid, j: usize) -> f64 {
    let (z, c) = (&grid.z_bed, (grid.ni - 1) * grid.nj + j);
    extrapolated_face_bed(z[c], (grid.ni > 1).then(|| z[c - grid.nj]))
}

/// Ghost side from the interior side `a`: depth h_g over bed z_g, normal velocity un_g along
/// (nx, ny), tangential velocity kept.
#[inline(always)]
pub(crate) fn ghost(a: &FaceSide, h_g: f64, z_g: f64, un_g: f64, nx: f64, ny: f64) -> FaceSide {
    let ut = -a.u * ny + a.v * nx;
    FaceSide {
        h: h_g,
        eta: h_g + z_g,
        u: un_g * nx - ut * ny,
        v: un_g * ny + ut * nx,
    }
}

/// Slip wall: the face between side `a` of the cell with centre state `cell` and its mirror
/// state over the same bed; `interior_right` when the cell is on the +normal side.
#[inline(always)]
pub(crate) fn wall<const SECOND: bool>(
    a: &FaceSide,
    cell: &FaceSide,
    interior_right: bool,
    nx: f64,
    ny: f64,
    len: f64,
    g: f64,
) -> FaceRecord {
    let un = a.u * nx + a.v * ny;
    let gs = ghost(a, a.h, a.eta - a.h, -un, nx, ny);
    if interior_right {
        face::<SECOND, false>(&gs, a, None, Some(cell), nx, ny, len, g)
    } else {
        face::<SECOND, false>(a, &gs, Some(cell), None, nx, ny, len, g)
    }
}

/// A face next to a solid cell ([`super::solid`]): a slip wall on the side holding water
/// (`water_low` / `water_high` give that side and its cell's centre state), nothing through
/// it, and no flux at all between two solid cells.
#[inline(always)]
pub(crate) fn solid_wall<const SECOND: bool>(
    wall_side: WallSide,
    water_low: impl FnOnce() -> (FaceSide, FaceSide),
    water_high: impl FnOnce() -> (FaceSide, FaceSide),
    nx: f64,
    ny: f64,
    len: f64,
    g: f64,
) -> FaceRecord {
    let mut rec = match wall_side {
        WallSide::WaterLow => {
            let (a, cell) = water_low();
            wall::<SECOND>(&a, &cell, false, nx, ny, len, g)
        }
        WallSide::WaterHigh => {
            let (b, cell) = water_high();
            wall::<SECOND>(&b, &cell, true, nx, ny, len, g)
        }
        WallSide::Closed => [0.0; 5],
    };
    rec[0] = 0.0;
    rec
}

/// The inflow ghost at an inlet face with bed `z_face` [m] for the unit discharge `q` [m²/s]
/// against the interior side `a` (normal (nx, ny) pointing into the domain), and whether the
/// inflow is supercritical (the given `depth` taken).
#[inline(always)]
fn inlet_ghost(
    a: &FaceSide,
    q: f64,
    z_face: f64,
    depth: Option<InflowDepth>,
    nx: f64,
    ny: f64,
    g: f64,
) -> (FaceSide, bool) {
    let un = a.u * nx + a.v * ny;
    let given = depth.map(|d| d.at(q, z_face));
    let hb = inflow_ghost_depth(q, a.h, un, g, given);
    let ub = if hb > 0.0 { q / hb } else { 0.0 };
    let mut gs = ghost(a, hb, z_face, ub, nx, ny);
    // Inflow enters along the face normal.
    gs.u = ub * nx;
    gs.v = ub * ny;
    (gs, given == Some(hb))
}

/// Flux of an inlet face (see the module docs): interior side `a` of the cell with centre
/// state `cell`, unit discharge `q` [m²/s], face bed `z_face` [m], the inflow's given depth.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn inlet_flux<const SECOND: bool>(
    a: &FaceSide,
    cell: &FaceSide,
    q: f64,
    z_face: f64,
    depth: Option<InflowDepth>,
    nx: f64,
    ny: f64,
    len: f64,
    g: f64,
) -> FaceRecord {
    let (gs, supercritical) = inlet_ghost(a, q, z_face, depth, nx, ny, g);
    let mut rec = if supercritical {
        physical_inflow::<SECOND>(&gs, a, cell, nx, ny, len, g)
    } else {
        face::<SECOND, false>(&gs, a, None, Some(cell), nx, ny, len, g)
    };
    rec[0] = q * len;
    rec
}

/// Flux of an outlet face under the condition `down` (see the module docs): interior side `a`
/// of the cell with centre state `cell`, face bed `z_face` [m], normal (nx, ny) out of the
/// domain.
///
/// Its head (the face arguments, the normal velocity un) is that of [`wall`] and
/// `inlet_flux`: each boundary flux is a separate `#[inline(always)]` function of the face
/// loops, kept apart because their ghost states differ.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn outlet_flux<const SECOND: bool>(
    down: &Downstream,
    a: &FaceSide,
    cell: &FaceSide,
    z_face: f64,
    nx: f64,
    ny: f64,
    len: f64,
    g: f64,
) -> FaceRecord {
    let un = a.u * nx + a.v * ny;
    let outflow = |given: Option<f64>| {
        let (hb, ub) = outflow_ghost(given, a.h, un, g);
        ghost(a, hb, z_face, ub, nx, ny)
    };
    let gs = match down {
        Downstream::Wall => return wall::<SECOND>(a, cell, false, nx, ny, len, g),
        // Zero gradient of depth and velocity (transmissive).
        Downstream::Free => ghost(a, a.h, z_face, un, nx, ny),
        Downstream::Stage { level_m } => outflow(Some((level_m - z_face).max(0.0))),
        Downstream::NormalDepth { slope, manning_n } => {
            let q = a.h * un;
            outflow(Some(if q > 0.0 {
                normal_depth(q, *slope, *manning_n)
            } else {
                a.h
            }))
        }
        Downstream::Critical => outflow(None),
    };
    face::<SECOND, false>(a, &gs, Some(cell), None, nx, ny, len, g)
}

/// Limited slopes [h, η, u, v] of an inlet cell with centre state `cell` and inner neighbour
/// `inner`: h and η against the inflow ghost (its depth from the boundary condition for the
/// unit discharge `q` over the face bed `z_face`, inlet normal (nx, ny)), no velocity slopes.
/// Zero slopes here would leave an odd-even error next to the inlet on a steep bed.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn inlet_slopes(
    lim: Limiter,
    cell: &FaceSide,
    inner: &FaceSide,
    q: f64,
    z_face: f64,
    depth: Option<InflowDepth>,
    nx: f64,
    ny: f64,
    g: f64,
) -> [f64; 4] {
    let given = depth.map(|d| d.at(q, z_face));
    let hb = inflow_ghost_depth(q, cell.h, cell.u * nx + cell.v * ny, g, given);
    // Ghost centre level from the face value: η_g = 2 η_face − η_0.
    let eta_g = 2.0 * (hb + z_face) - cell.eta;
    [
        lim.slope(cell.h - hb, inner.h - cell.h),
        lim.slope(cell.eta - eta_g, inner.eta - cell.eta),
        0.0,
        0.0,
    ]
}

/// Slopes [h, η, u, v] of an open outlet cell with centre state `cell` and inner (upstream)
/// neighbour `inner`: the one-sided difference (a linearly extrapolated ghost), keeping both
/// face depths ≥ 0, no velocity slopes. Without it the boundary cells would be first order
/// and, on a steep bed, the hydrostatic reconstruction leaves an O(1) odd-even error next to
/// them.
#[inline(always)]
pub(crate) fn outlet_slopes(cell: &FaceSide, inner: &FaceSide) -> [f64; 4] {
    let sign = -1.0;
    let dh = (sign * (inner.h - cell.h)).clamp(-2.0 * cell.h, 2.0 * cell.h);
    [dh, sign * (inner.eta - cell.eta), 0.0, 0.0]
}

/// The largest inverse time step L_f (|u_b| + c_b) / A [1/s] of the dry inlet cells under a
/// discharge inflow at time `time_s` (0 when there is none): the inflow ghost's wave speed at
/// its face. On a wet inlet the ghost is tied to the cell by the Riemann invariant and the
/// cell's own speed bounds it; without this a discharge into a dry channel would get an
/// unbounded first step. `inv_area`: 1 / cell area [1/m²].
pub(crate) fn dry_inlet_rate(
    up: &Upstream,
    grid: &Grid,
    state: &FlowState,
    time_s: f64,
    g: f64,
    dry: f64,
    inv_area: &[f64],
) -> f64 {
    let Upstream::Discharge {
        hydrograph,
        manning_n,
        depth,
    } = up
    else {
        return 0.0;
    };
    let nj = grid.nj;
    let mut rate: f64 = 0.0;
    if (0..nj).any(|j| state.h[j] <= dry) {
        let len = &grid.metrics.xi_len[..nj];
        let q_face = inflow_unit_discharges(hydrograph.at(time_s), *manning_n, &state.h[..nj], len);
        for (j, q) in q_face.enumerate().filter(|&(j, _)| state.h[j] <= dry) {
            if q > 0.0 {
                let given = depth.map(|d| d.at(q, inlet_face_bed(grid, j)));
                let hb = inflow_ghost_depth(q, state.h[j], 0.0, g, given);
                let speed = q / hb + (g * hb).sqrt();
                rate = rate.max(len[j] * speed * inv_area[j]);
            }
        }
    }
    rate
}

/// Water volume crossing the open boundaries [m³], accumulated over the run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BoundaryVolumes {
    pub inflow_m3: f64,
    pub outflow_m3: f64,
}

/// Ghost depth at a discharge inflow: the given depth `given` [m] where it makes the inflow of
/// `q` [m²/s] supercritical and the inlet is not drowned, else the invariant depth
/// [`inflow_depth`].
///
/// Drowned: the interior (depth `h_i`, inward normal velocity `u_i`) is subcritical and its
/// momentum flux h_i u_i² + ½ g h_i² exceeds the inflow's q²/h_d + ½ g h_d². A hydraulic jump
/// between the two then moves upstream, out of the domain (Bélanger: the tailwater is above
/// the conjugate depth of the inflow), so only the discharge enters as a condition. Imposing
/// both there pushed the stability suite's jump, arriving at the inlet, into a pile of 15.3 m
/// with 11.2 m/s against the inflow in the inlet cell.
#[inline]
pub(crate) fn inflow_ghost_depth(q: f64, h_i: f64, u_i: f64, g: f64, given: Option<f64>) -> f64 {
    match given {
        Some(d) if d > 0.0 && q > d * (g * d).sqrt() && !drowned(q, d, h_i, u_i, g) => d,
        _ => inflow_depth(q, h_i, u_i, g),
    }
}

/// Whether a supercritical inflow (unit discharge `q`, depth `d`) is drowned by the interior
/// state (`h_i`, `u_i`): see [`inflow_ghost_depth`].
#[inline]
fn drowned(q: f64, d: f64, h_i: f64, u_i: f64, g: f64) -> bool {
    let h_i = h_i.max(0.0);
    let subcritical = u_i * u_i < g * h_i;
    subcritical && h_i * u_i * u_i + 0.5 * g * h_i * h_i > q * q / d + 0.5 * g * d * d
}

/// Ghost (depth, normal velocity) at an outflow face from the interior side (depth `h_i`,
/// normal velocity `u_i`): `given` is the imposed depth (None: the critical condition);
/// see the module docs.
#[inline]
pub(crate) fn outflow_ghost(given: Option<f64>, h_i: f64, u_i: f64, g: f64) -> (f64, f64) {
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
pub(crate) fn inflow_depth(q: f64, h_i: f64, u_i: f64, g: f64) -> f64 {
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
    let f_df = |h: f64| (f(h), -q / (h * h) - (g / h).sqrt());
    crate::roots::bracketed_newton(f_df, true, lo, hi, |h| 1e-15 * h)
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
        // Drowned: q = 2, d = 0.4 (q²/d + ½ g d² = 10.78) against still water 1.5 m deep
        // (½ g h² = 11.04): the jump leaves upstream and only the discharge is imposed; 1.45 m
        // (10.31) does not drown it, nor does a supercritical interior of any depth.
        assert_eq!(
            inflow_ghost_depth(2.0, 1.5, 0.0, g, Some(0.4)),
            inflow_depth(2.0, 1.5, 0.0, g)
        );
        assert_eq!(inflow_ghost_depth(2.0, 1.45, 0.0, g, Some(0.4)), 0.4);
        assert_eq!(inflow_ghost_depth(2.0, 1.5, 4.0, g, Some(0.4)), 0.4);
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
    fn the_conveyance_split_carries_the_discharge_and_favours_the_deep_cells() {
        let (h, len) = ([0.0, 0.5, 2.0, 1.0], [1.0, 2.0, 2.0, 0.5]);
        let q: Vec<f64> = inflow_unit_discharges(30.0, 0.03, &h, &len).collect();
        let total: f64 = q.iter().zip(&len).map(|(q, l)| q * l).sum();
        assert!((total - 30.0).abs() < 1e-12, "{total}");
        assert!(
            q[0] > 0.0 && q[0] < q[1] && q[1] < q[3] && q[3] < q[2],
            "{q:?}"
        );
    }

    #[test]
    fn an_inlet_face_carries_exactly_its_discharge_and_a_wall_none() {
        let g = 9.81;
        let (nx, ny, len) = (0.6, 0.8, 1.5);
        for (h, u, depth) in [
            (1.0, 0.5, None),
            (0.0, 0.0, None),
            (1.0, 0.5, Some(InflowDepth::Depth(0.2))),
            (
                0.5,
                3.0,
                Some(InflowDepth::Normal {
                    slope: 0.01,
                    manning_n: 0.03,
                }),
            ),
        ] {
            let a = FaceSide {
                h,
                eta: h + 0.1,
                u: u * nx,
                v: u * ny,
            };
            for q in [0.0, 0.3, 2.0] {
                let rec = inlet_flux::<true>(&a, &a, q, 0.1, depth, nx, ny, len, g);
                assert_eq!(rec[0], q * len);
                assert!(rec.iter().all(|x| x.is_finite()), "{rec:?}");
                assert_eq!(&rec[1..3], &[0.0, 0.0], "the ghost side has no cell");
            }
            // The mirror state is rotated into and out of the face frame: no mass crosses the
            // wall up to that round-off.
            let w = wall::<true>(&a, &a, true, nx, ny, len, g);
            assert!(w[0].abs() < 1e-15 * len * (h + 1.0), "{w:?}");
        }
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
