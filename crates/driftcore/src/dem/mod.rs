//! Driftwood as rigid chains of spheres moved by the Distinct Element Method
//! (Shimizu & Osada 2008, §2.1, eqs. 1–10).
//!
//! # The model
//!
//! A log is a rigid body of N spherical elements of diameter d ([`log`], Fig. 1). Each
//! element i obeys eqs. (1)–(2):
//!
//! ```text
//! ρ (σ/ρ + C_M) A₃ d³ du_pi/dt = Σ_j [contact forces f_n, f_s]  +  ½ ρ C_D A₂ d² |u − u_pi| (u − u_pi)
//! ```
//!
//! with the fluid velocity u sampled at the element centre through [`FluidField`]; the
//! contact forces are the spring–dashpot law of eqs. (3)–(5) ([`contact`]) between elements of
//! different logs and between elements and fixed obstacles and walls ([`obstacles`]); the
//! elements of one log are then made to move as one rigid body, eqs. (6)–(10), which for
//! equal element masses is the rigid-body dynamics of point masses
//! `T ← T + dt ΣF/M`, `ω ← ω + dt Σ r×F / I`, `u_i = T + ω × r_i` (the correspondence with
//! the printed equations, including the 1/N of eq. 9, is worked out in [`rigid_body`]).
//!
//! The DEM does not know the flow solver: it sees the water through [`FluidField`] and
//! hands back, per flow cell, the drag impulse it exchanged ([`DemSystem::advance`]).
//!
//! # Decisions the paper leaves open
//!
//! * **Coefficients** (`log`): C_D = 1.0, C_M = 0.5 (sphere added mass), A₂ = π/4, A₃ = π/6;
//!   element spacing d; branches and root wads are extra elements of the same d.
//! * **Contact stiffness and damping** (`params`, `contact`): k_n = 10⁷ N/m, k_s/k_n = 0.385,
//!   e = 0.5, μ = 0.4. The damping is set so that a contact *with the no-tension clip*
//!   rebounds with exactly e (the textbook relation η = −2√(m*k) ln e / √(π² + ln² e) gives
//!   0.55 for e = 0.5 once tension is clipped). m* is by default the reduced mass of the two
//!   *bodies* at the contact point ([`ContactMass::Body`]), so a log hitting a pier or another
//!   log at one point bounces with the restitution asked for, whatever its number of elements;
//!   [`ContactMass::Element`] (element masses, exact for single-element logs and broadside
//!   impacts) is available.
//! * **Normal spring** evaluated from the overlap (equal to the incremental form of eq. 4 for
//!   a contact that starts at zero overlap); tangential spring incremental with history, one
//!   scalar per contact in 2D; forces act at element centres and the relative velocity is
//!   that of the element centres, as in eqs. (1)–(2).
//! * **Drag is semi-implicit** (linearised in the relative velocity, solved with the body's
//!   3 × 3 system), so it is stable for any sub-step; explicit drag would need
//!   `dt < m/(ρ C_D A₂ d² |u − u_p|)`.
//! * **Time step**: `dt_dem = contact duration / 20` of the lightest element pair by default;
//!   a set value above the explicit stability limit `2(√(1+ζ²) − ζ)√(m*/k_n)` is an error.
//!   A flow step runs `ceil(dt_flow/dt_dem)` equal sub-steps with the flow frozen.
//! * **Grounding** (the paper has none): a floating element's draft solves
//!   `x²(3 − 2x) = σ/ρ` (x = draft/d). Where the sampled depth is below the draft the element
//!   rests on the bed with its submerged weight; bed friction μ_b = 0.5 of that weight acts as
//!   Coulomb friction with a static regime; drag on a grounded element scales with its wetted
//!   frontal area.
//! * **Dry cells**: an element never steps from a wet cell onto a dry one (depth below
//!   `dry_depth`); the log is put back and the element's velocity towards the dry side is
//!   removed, so the log slides or pivots along the shore.
//! * **Exit**: a log with its centre outside the domain is Passed if the exit predicate calls
//!   the place downstream, otherwise it is an `Error::Driftwood` (walls should have held it).
//! * **Reaction sign**: `reaction[cell]` receives the impulse [N·s] the *fluid gave the logs*;
//!   the momentum source of the flow is minus it (divided by dt_flow and the cell area for
//!   eqs. 19–20).
//! * **Walls**: bank polylines are one-sided segments (a log that tunnels past the line is
//!   pushed back, not through); a polyline vertex pushes once.
//! * **Contact history**: every element–element pair within reach keeps its tangential
//!   spring in the neighbour list (`broad_phase`), so there is no limit; obstacle and wall
//!   contacts keep theirs in a per-element history of `HISTORY_CAP` = 12 slots, more keep
//!   their normal force and are counted in `StepReport::history_overflow`.
//! * **Contact detection**: a Verlet neighbour list with a skin of d/5, built from the cell
//!   list and rebuilt only when some element may have moved half the skin (or logs were
//!   added, passed or put back by the dry-cell rule); it never misses a contact (`broad_phase`).
//! * **Determinism**: the same scene and seed give bitwise identical results for any number
//!   of threads: each pair's force is computed once and applied to both elements with
//!   opposite signs, every sum over contacts is taken per element in a fixed order (the
//!   neighbour list's, a function of the positions at its build), every sum over the
//!   elements of a log sequentially; logs are updated in parallel over chunks (a function
//!   of the logs and of which of them the pass advances, not of the threads), and only order-independent reductions (max,
//!   integer counts, bit OR) are taken across them (`broad_phase`, `schedule`).
//! * **Cost**: a sub-step is two parallel passes (pairs, then logs) over chunks of ~512
//!   elements, so small scenes fork little. Nothing is allocated in a sub-step once the
//!   buffers have grown (supplying logs allocates); a scene with no log and no supply to
//!   come runs no sub-step. On one core of a (shared) 2-core machine: 2–4·10⁷ element
//!   sub-steps per second for drifting logs, 1–1.7·10⁷ in a jam with two contact pairs per
//!   element (`benches/dem.rs`), plus the caller's `FluidField::sample`, called once per
//!   element and sub-step (on the paper's curvilinear grid it is two thirds of the time).
//!
//! # Use
//!
//! ```ignore
//! let mut dem = DemSystem::new(DemParams::default(), vec![LogClass::stem("stem", 10.0, 0.2, 0.7)],
//!                              piers, bank_walls(&left, &right))?;
//! dem.set_downstream_exit(|x, _y| x > x_outlet - 1.0);
//! dem.supply_now(&Placement::new(0, region), 100, seed, &field)?;
//! loop {
//!     reaction.iter_mut().for_each(|r| *r = [0.0; 2]);
//!     let report = dem.advance(dt_flow, &field, &mut reaction)?;
//!     // flow source per cell: −reaction[c] / (dt_flow · area[c])
//! }
//! ```
mod broad_phase;
mod checkpoint;
pub mod contact;
pub mod drag;
pub mod grounding;
pub mod log;
pub mod obstacles;
pub mod params;
pub(crate) mod pipeline;
pub(crate) mod rigid_body;
mod schedule;
pub mod state;
pub mod supply;
pub mod system;
pub mod timing;

#[cfg(test)]
mod tests;

pub use log::{Branch, BranchPosition, LogClass, LogShape, RootWad, RootWadShape};
pub use obstacles::{bank_walls, Obstacle, Wall, WallSide};
pub use params::{ContactMass, DemParams, DragModel, LogForces};
pub use pipeline::StepReport;
pub use state::{LogState, Pose, Twist};
pub(crate) use supply::RateSupply;
pub use supply::{Orientation, Placement, Region, Rng, SupplyVelocity};
pub(crate) use system::Clusters;
pub use system::DemSystem;
pub use timing::DemTimings;

/// What the DEM needs to know about the water at a point.
#[derive(Clone, Copy, Debug)]
pub struct FluidSample {
    /// Fluid velocity, x [m/s].
    pub u: f64,
    /// Fluid velocity, y [m/s].
    pub v: f64,
    /// Water depth \[m\].
    pub depth: f64,
    /// Bed elevation \[m\].
    pub bed: f64,
    /// Flow cell containing the point (index into the reaction array).
    pub cell: usize,
}

/// What the water does in a flow cell beyond its velocity, for the forces of [`LogForces`]
/// (piecewise constant per cell, like the depth): the water-level gradient, the water's
/// acceleration and the surface velocity's departure from the depth-averaged one.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CellForcing {
    /// ∇η, the gradient of the water level [-].
    pub grad_level: [f64; 2],
    /// Du/Dt of the water [m/s²].
    pub accel: [f64; 2],
    /// Surface velocity minus depth-averaged velocity [m/s] (the helical flow of bends).
    pub surface_offset: [f64; 2],
}

impl CellForcing {
    /// No forcing (still, level water; the default of [`FluidField::forcing`]).
    pub const ZERO: CellForcing = CellForcing {
        grad_level: [0.0, 0.0],
        accel: [0.0, 0.0],
        surface_offset: [0.0, 0.0],
    };
}

/// Where an element was last found, kept by the DEM from one sub-step to the next as the start
/// of the next search: the cell and local coordinates (ξ, η) in it. The coordinates mean what
/// the [`FluidField`] makes them mean (the DEM only stores them); a field that does not use
/// them leaves them alone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleHint {
    /// Last cell (`usize::MAX` if none).
    pub cell: usize,
    /// Local coordinates in it.
    pub xi: f64,
    /// See `xi`.
    pub eta: f64,
}

impl SampleHint {
    /// No known location.
    pub(crate) const NONE: SampleHint = SampleHint {
        cell: usize::MAX,
        xi: 0.5,
        eta: 0.5,
    };

    /// The last cell, if there is one.
    #[cfg(test)]
    pub(crate) fn known_cell(&self) -> Option<usize> {
        (self.cell != SampleHint::NONE.cell).then_some(self.cell)
    }
}

/// The water as the DEM sees it.
pub trait FluidField: Sync {
    /// Fluid velocity [m/s], depth \[m\], bed elevation \[m\] at point (x, y) \[m\]; `hint` is the last known cell of this element (usize::MAX if none), used as the starting guess of the search. None when the point is outside the domain.
    fn sample(&self, x: f64, y: f64, hint: usize) -> Option<FluidSample>;
    /// Number of flow cells (for the reaction accumulation array).
    fn n_cells(&self) -> usize;
    /// The forcing of the water in `cell` (a cell a sample gave), read by the forces of
    /// [`LogForces`] when any is on. An element that keeps its sample (`sample_room`) stays
    /// in its cell and so keeps its forcing too. The default is none.
    #[inline]
    fn forcing(&self, cell: usize) -> CellForcing {
        let _ = cell;
        CellForcing::ZERO
    }
    /// [`FluidField::sample`] from the element's last location, which it updates when the
    /// point is inside (left as it is otherwise). This is the call of every element and
    /// sub-step; a field that can use the local coordinates as the start of its search
    /// overrides it, and must give the same sample as `sample` up to round-off. The default
    /// calls `sample` with the cell.
    #[inline]
    fn sample_from(&self, x: f64, y: f64, hint: &mut SampleHint) -> Option<FluidSample> {
        let s = self.sample(x, y, hint.cell)?;
        hint.cell = s.cell;
        Some(s)
    }
    /// Around a point just sampled at `hint` (the location `sample_from` gave): the distance
    /// \[m\] within which every point is in the same cell, and the cell's size \[m\]. An
    /// element that stays within `min(distance, dem.resample_cells × size)` of where it was
    /// sampled keeps its sample until the flow changes (the field is frozen during a flow
    /// step). The default, `[0, 0]`, has every element sampled at every sub-step.
    #[inline]
    fn sample_room(&self, x: f64, y: f64, hint: &SampleHint) -> [f64; 2] {
        let _ = (x, y, hint);
        [0.0, 0.0]
    }
    /// [`FluidField::sample_from`] of each point in turn (`out[k]` for `pts[k]` and
    /// `hints[k]`; the three have the same length, at most [`SAMPLE_BATCH`]). The DEM samples
    /// the elements of a log this way; a field may override it to overlap the work of the
    /// independent points, with the same results.
    #[inline]
    fn sample_many(
        &self,
        pts: &[[f64; 2]],
        hints: &mut [SampleHint],
        out: &mut [Option<FluidSample>],
    ) {
        for ((p, h), o) in pts.iter().zip(hints.iter_mut()).zip(out.iter_mut()) {
            *o = self.sample_from(p[0], p[1], h);
        }
    }
}

/// Most points the DEM passes to one [`FluidField::sample_many`].
pub(crate) const SAMPLE_BATCH: usize = 16;
