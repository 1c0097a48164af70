//! Numerical parameters of the flow solver: order, limiter, Courant number, tolerances.
use super::cfl::CflRule;
use super::reconstruction::Limiter;

/// Spatial order of the scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    First,
    Second,
}

/// Numerical parameters of the flow solver.
#[derive(Clone, Debug, PartialEq)]
pub struct FlowParams {
    /// Gravity [m/s²]; 9.81.
    pub g: f64,
    /// Courant number C [-]; 0.45 (≤ ½ keeps the second-order hydrostatic reconstruction
    /// positive under [`CflRule::Directions`]).
    pub cfl: f64,
    pub cfl_rule: CflRule,
    pub order: Order,
    pub limiter: Limiter,
    /// A cell inside a standing hydraulic jump takes zero slopes (`reconstruction`), so that
    /// a steady jump settles under any limiter; true. False: the limiter's slopes there too.
    pub first_order_at_jumps: bool,
    /// Where the depth's centred change across a cell is at most this fraction of its depth
    /// (linearly less up to twice it), its slope is the surface's minus the bed's
    /// (`reconstruction`); 0.03. 0: only the depth's change against the bed's decides.
    pub surface_slope_depth_change: f64,
    /// Depth below which a cell is dry and its momentum is zeroed [m]; 1e-9.
    pub dry_depth: f64,
    /// Depth ε below which a cell's velocity is desingularised after each stage
    /// ([`super::sources::desingularise_films`], Kurganov & Petrova 2007) [m]; 1e-7. 0 (or
    /// anything ≤ `dry_depth`): off.
    pub film_depth: f64,
    /// A velocity above this stops the run as a blow-up [m/s]; 1000.
    pub max_speed: f64,
}

impl Default for FlowParams {
    fn default() -> Self {
        FlowParams {
            g: 9.81,
            cfl: 0.45,
            cfl_rule: CflRule::Directions,
            order: Order::Second,
            limiter: Limiter::VanLeer,
            first_order_at_jumps: true,
            surface_slope_depth_change: 0.03,
            dry_depth: 1e-9,
            film_depth: 1e-7,
            max_speed: 1000.0,
        }
    }
}
