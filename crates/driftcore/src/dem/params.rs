//! Parameters of the DEM: contact law, bed friction, fluid constants, time step.
use crate::error::{Error, Result};

/// Which mass a contact's reduced mass m* is taken from: the restitution damping's
/// (eqs. 4–5, [`DemParams::damping_mass`]) and the automatic time step's
/// ([`DemParams::step_mass`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContactMass {
    /// Reduced mass of the two *elements*, `m_i m_j / (m_i + m_j)` (`m_i` for an obstacle or
    /// wall). Exact restitution when every element pair is its own oscillator: single-element
    /// logs, or two parallel logs colliding broadside. A multi-element log hitting something
    /// at one point is under-damped: it bounces back with more than `e`.
    Element,
    /// Reduced mass of the two *bodies* at the contact point along the normal,
    /// `1/m* = Σ_bodies (1/M + (r × n)²/I)` (the obstacle contributes 0). Exact restitution for
    /// any single-point impact of rigid logs (end-on, off-centre, log on a pier), which is
    /// how logs meet piers and each other; a broadside impact with many simultaneous
    /// contacts is over-damped (about √N more damping per contact).
    Body,
}

/// How the drag of an element depends on the direction of the water relative to it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DragModel {
    /// The paper's eqs. (1)–(2): `½ρ C_D A₂ d² |w| w` whatever the direction of `w`.
    Isotropic,
    /// A cylinder (`drag`): across the element's axis `½ρ C_D A₂ d² |w_n| w_n`, along it
    /// `axial_ratio` times that coefficient, `|w_a| w_a`; elements without an axis (a root
    /// wad, a one-element log) stay isotropic.
    NormalAxial {
        /// Axial over normal drag coefficient [-]; 0.1 by default: skin friction along a
        /// cylinder (C_f ≈ 0.01 on the wetted perimeter π d against C_D ≈ 1 on d across
        /// gives 0.03) plus the form drag of bark, knots and the ends.
        axial_ratio: f64,
    },
}

/// The forces of the water on floating logs that eqs. (1)–(2) leave out (`drag`), each a
/// switch. [`LogForces::PAPER`] is the paper's choice (all off, isotropic drag,
/// depth-averaged velocity); the default has all of them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogForces {
    /// The water-surface-slope (Froude–Krylov) force `−ρ g V_sub ∇η` on each element's
    /// submerged volume, from the frozen flow's water-level gradient.
    pub surface_slope: bool,
    /// The fluid-acceleration part of the added mass, `C_M ρ A₃d³ Du/Dt` with the frozen
    /// flow's Du/Dt (with `surface_slope` the two make Morison's `ρV(1 + C_M) Du/Dt` in a
    /// frictionless flow).
    pub fluid_acceleration: bool,
    /// Isotropic or normal/axial drag.
    pub drag: DragModel,
    /// Floating elements see the surface velocity of the secondary-flow model of bends
    /// instead of the depth-averaged velocity.
    pub surface_velocity: bool,
}

impl LogForces {
    /// The paper's choice: eqs. (1)–(2) alone.
    pub const PAPER: LogForces = LogForces {
        surface_slope: false,
        fluid_acceleration: false,
        drag: DragModel::Isotropic,
        surface_velocity: false,
    };
    /// All the forces (the default).
    pub(crate) const PHYSICAL: LogForces = LogForces {
        surface_slope: true,
        fluid_acceleration: true,
        drag: DragModel::NormalAxial { axial_ratio: 0.1 },
        surface_velocity: true,
    };
    /// Whether any force beyond the paper's acts (the sub-step evaluates them only then).
    pub fn any(&self) -> bool {
        *self != Self::PAPER
    }
    /// Whether the flow must provide water-level gradients, accelerations or surface
    /// velocities (`FluidField::forcing`).
    pub(crate) fn needs_forcing(&self) -> bool {
        self.surface_slope || self.fluid_acceleration || self.surface_velocity
    }
}

impl Default for LogForces {
    fn default() -> Self {
        Self::PHYSICAL
    }
}

/// DEM parameters. Every field documents its unit, its default and why.
#[derive(Clone, Debug, PartialEq)]
pub struct DemParams {
    /// Normal spring stiffness k_n [N/m]; default 1e7. The paper gives none. With the paper's
    /// case (100 logs of 50 elements, d = 0.2 m, ~3 m/s, four piers) a jam presses a pier with
    /// ~10⁵ N spread over a few contacts, which this stiffness holds with overlaps of a few
    /// percent of d; stiffer springs cost time step (dt ∝ 1/√k_n). Flume-scale scenes can
    /// use far smaller values (overlap ≈ force / k_n).
    pub k_n: f64,
    /// Tangential over normal stiffness k_s/k_n [-]; default 1/(2(1+ν)) = 0.385 with Poisson's
    /// ratio ν = 0.3 (the rule of Kiyama & Fujimura used in Japanese DEM practice).
    pub k_s_ratio: f64,
    /// Coefficient of restitution e ∈ (0, 1] of a contact; default 0.5 (wet wood on wood or
    /// concrete: collisions in water lose much of their energy). The damping is chosen so that
    /// a single contact *with the no-tension clip* rebounds with exactly e (see `contact`).
    pub restitution: f64,
    /// Coulomb friction coefficient μ of contacts [-]; default 0.4 (wet wood on wood is 0.2–0.5;
    /// bark is rough).
    pub friction: f64,
    /// Bed friction coefficient μ_b [-] of grounded logs; default 0.5. Flume tests of logs
    /// sliding on gravel beds (Braudrick & Grant 2000) span about 0.4–0.8.
    pub bed_friction: f64,
    /// Water density ρ [kg/m³]; default 1000.
    pub rho: f64,
    /// Gravity g [m/s²]; default 9.81.
    pub gravity: f64,
    /// DEM time step \[s\]; `None` (default) = `dt_fraction` × the contact duration of the
    /// lightest pair ([`DemParams::step_mass`]). A set value must be below the explicit
    /// stability limit of the lightest element pair.
    pub dt_dem: Option<f64>,
    /// Fraction of the contact duration used as the automatic time step [-]; default 1/20
    /// (DESIGN §3): ~20 steps per collision resolve the spring–dashpot to about 1 %.
    pub dt_fraction: f64,
    /// Depth \[m\] below which a cell is dry: no drag, and no element may be moved onto it;
    /// default 1e-3 (use the flow solver's dry tolerance).
    pub dry_depth: f64,
    /// Mass used in the restitution damping; default [`ContactMass::Body`].
    pub damping_mass: ContactMass,
    /// Mass whose contact duration sets the automatic time step; default
    /// [`ContactMass::Body`]: `dt_fraction` × the contact duration of the lightest pair of
    /// *bodies* at their most mobile points (1/m_eff = 1/M + r_max²/I for each log, the
    /// duration every single-point impact of rigid logs lasts at least), capped at a quarter
    /// of the lightest *element* pair's stability limit, which bounds a log pressed at many
    /// elements at once (the stiffness of N contacts on a body of N elements is an element
    /// pair's). [`ContactMass::Element`] (the reference) takes `dt_fraction` × the element
    /// pair's duration: for logs of 50 elements 2.6× more sub-steps.
    pub step_mass: ContactMass,
    /// Local time stepping (`schedule`): a log out of every contact's reach for a whole flow
    /// step takes a few long steps instead of the `dt_dem` sub-steps; default on. Off, every
    /// log takes every sub-step (the uniform reference).
    pub local_steps: bool,
    /// Furthest a free log moves in one of its long steps \[m\]; default 0.5. A scene sets it
    /// to `dem.free_step_cells` × the flow grid's smallest cell size: the fluid sample, taken
    /// once per step, is the accuracy limit.
    pub free_step_m: f64,
    /// Resampling: an element keeps its fluid sample while it stays within this fraction of
    /// its cell's size of where it was sampled (and in the same cell; the sample of a frozen
    /// flow then differs by at most the velocity's change over that distance); default 0.01.
    /// 0 = every element sampled at every sub-step (the reference).
    pub resample_cells: f64,
    /// Length of the blocks a flow step is cut into for local time stepping, as the reach
    /// `S dt_block` in element diameters (`schedule`); default 1. Shorter blocks free more
    /// logs that drift close together, at the cost of a split and a long step per block.
    pub split_reach_diameters: f64,
    /// Margin of the split (`schedule`) in element diameters, added to each log's reach (the
    /// bound of how far it and its neighbours may move in the block): a log further than its
    /// reach plus this from every other log, pier, tree and bank takes long steps; default
    /// 0.05. Logs supplied side by side drift a few cm apart for minutes: on the first 200 s
    /// of `meander_piers` (seed 1) 0.2 (the neighbour list's margin) took 7.43e8 element
    /// sub-steps, 0.05 took 6.05e8 and 0 took 5.72e8.
    pub split_margin_diameters: f64,
    /// How the split judges piers, trees and banks (`schedule`): measured from each log's
    /// cover to the items around it; default on. Off, any item listed in the coarse blocks
    /// (8 element diameters) around the log's box keeps it in the contact sub-steps.
    pub split_exact_static: bool,
    /// Longest long step of a free log as a fraction of the shortest drag time m/β of its
    /// elements (`schedule`); default 0.02, which keeps a log released at rest in a current
    /// within 1 % of the exact drag relaxation.
    pub free_step_drag_time: f64,
    /// Sleeping islands (`schedule`): a contact cluster held by obstacles, walls or the bed
    /// whose logs all stay below `sleep_speed_ms` for `sleep_after_s` takes no step until it
    /// is woken; default on.
    pub sleep: bool,
    /// Speed |v| + |ω| r_max below which a log counts as at rest [m/s]; default 0.01.
    pub sleep_speed_ms: f64,
    /// Time an island must stay at rest before it sleeps \[s\]; default 2.
    pub sleep_after_s: f64,
    /// Relative change of the water velocity or depth at an element of a sleeping island
    /// that wakes it [-]; default 0.05 (of at least 0.1 m/s and 0.01 m).
    pub wake_flow_change: f64,
    /// Calm logs sleep without their whole cluster (`schedule`): the logs of a cluster that
    /// have been calm for `sleep_after_s` and are held through calm logs by an obstacle, a
    /// wall, the bed or a sleeping island sleep while the cluster's other logs stay awake
    /// and press on them as on fixed elements; an awake log slower than `wake_speed_ms`
    /// does not wake an island it touches. Default off (only whole clusters sleep): in a jam
    /// of 485 stems it froze the jam's slow compaction, trapped 355 logs instead of the
    /// reference's 485 and backed the water up 4.7 % less (`tests/local_steps.rs`, 500
    /// stems); in the paper meander it takes a quarter off the run (57.9 against 76.9 s,
    /// docs/performance.md).
    pub sleep_calm_logs: bool,
    /// Speed |v| + |ω| r_max [m/s] above which an awake log that may reach a sleeping island
    /// wakes it when `sleep_calm_logs` is on (slower ones press on it as on fixed
    /// elements, the island holding their push); default 0.3: logs arriving at drift speed
    /// (metres per second) wake it, a log rattling in the jam at a few cm/s does not (seen:
    /// 0.06 m/s plus 0.009 rad/s spin on a 10 m log in the paper's meander jam).
    pub wake_speed_ms: f64,
    /// Sampling without searching (`coupling`): the coupled flow caches each cell's velocity
    /// as bilinear forms of its local coordinates once per flow step, and an element that
    /// stays in its cell evaluates its form instead of interpolating from the four cell
    /// centres; equal to the interpolation up to round-off. Default off.
    pub cell_forms: bool,
    /// Fraction of the explicit stability limit of the contacts in force that the sub-step
    /// keeps within, judged once per flow step (`contact::step_limit`); default 0.9, 0 =
    /// off (`dt_dem` alone). The automatic `dt_dem` bounds one contact; a log pressed by a
    /// jam along its whole length carries ~75 contacts at once, whose dashpots add up: at
    /// the lightest log pair's sub-step such a log in the paper meander's jam rattled at
    /// ±0.025 m/s, reversing every sub-step, and kept its island awake.
    pub contact_stability: f64,
    /// Dashpots bounded to the sub-step (`pipeline`): where the contacts' dashpots of both
    /// logs of a pair would take more than [`BOUNDED_DAMPING_ABOVE`] (= all) of their velocity
    /// in one explicit sub-step (logs pressed by a jam along their length), the pair's are
    /// scaled so that they take about just that — the backward-Euler limit of an overdamped
    /// mode — and the sub-step is limited by the contacts' springs, not by their dashpots
    /// (`contact::step_limit`). Every collision of a log with fewer contacts keeps the law
    /// as it is. Default on; off = the law everywhere (the reference).
    pub bounded_damping: bool,
    /// The forces on logs beyond eqs. (1)–(2); default all ([`LogForces::PHYSICAL`]),
    /// [`LogForces::PAPER`] is the paper's.
    pub forces: LogForces,
}

/// The share of a log's velocity its contacts' dashpots may take in one sub-step before
/// [`DemParams::bounded_damping`] scales them: `dt Σ 2η (1/M + r²/I)` over its element
/// contacts (a pair's dashpot counted twice: its partner moves too; once against a pier, a
/// tree or a bank), a bound of the largest damping rate of its modes times dt. Half the
/// explicit limit of 2; a collision of two of the paper's logs is at about 0.05.
pub(crate) const BOUNDED_DAMPING_ABOVE: f64 = 1.0;

impl Default for DemParams {
    fn default() -> Self {
        DemParams {
            k_n: 1.0e7,
            k_s_ratio: 1.0 / (2.0 * (1.0 + 0.3)),
            restitution: 0.5,
            friction: 0.4,
            bed_friction: 0.5,
            rho: 1000.0,
            gravity: 9.81,
            dt_dem: None,
            dt_fraction: 1.0 / 20.0,
            dry_depth: 1.0e-3,
            damping_mass: ContactMass::Body,
            step_mass: ContactMass::Body,
            local_steps: true,
            free_step_m: 0.5,
            resample_cells: 0.01,
            split_reach_diameters: 1.0,
            split_margin_diameters: 0.05,
            split_exact_static: true,
            free_step_drag_time: 0.02,
            sleep: true,
            sleep_speed_ms: 0.01,
            sleep_after_s: 2.0,
            wake_flow_change: 0.05,
            sleep_calm_logs: false,
            wake_speed_ms: 0.3,
            cell_forms: false,
            contact_stability: 0.9,
            bounded_damping: true,
            forces: LogForces::PHYSICAL,
        }
    }
}

impl DemParams {
    /// Checks every value (the time-step limit, which needs the log classes, is checked by
    /// `DemSystem::new`).
    pub fn validate(&self) -> Result<()> {
        let (pos, nonneg) = ("a finite number > 0", "a finite number >= 0");
        let (r, e, f, c) = (
            self.k_s_ratio,
            self.restitution,
            self.dt_fraction,
            self.resample_cells,
        );
        let dt = self.dt_dem.unwrap_or(1.0);
        let axial = match self.forces.drag {
            DragModel::NormalAxial { axial_ratio } => axial_ratio,
            _ => 1.0,
        };
        // (name, value, whether it is allowed, what is allowed); the value must be finite too
        let rows = [
            ("dem.k_n", self.k_n, self.k_n > 0.0, pos),
            (
                "dem.k_s_ratio",
                r,
                (0.0..=1.0).contains(&r),
                "a ratio k_s/k_n in [0, 1]",
            ),
            (
                "dem.restitution",
                e,
                e > 0.0 && e <= 1.0,
                "a coefficient of restitution in (0, 1]",
            ),
            ("dem.friction", self.friction, self.friction >= 0.0, nonneg),
            (
                "dem.bed_friction",
                self.bed_friction,
                self.bed_friction >= 0.0,
                nonneg,
            ),
            ("dem.rho", self.rho, self.rho > 0.0, pos),
            ("dem.gravity", self.gravity, self.gravity > 0.0, pos),
            ("dem.dt_s", dt, dt > 0.0, pos),
            (
                "dem.dt_fraction",
                f,
                f > 0.0 && f <= 0.2,
                "a fraction of the contact duration in (0, 0.2]",
            ),
            ("dem.dry_depth", self.dry_depth, self.dry_depth > 0.0, pos),
            (
                "dem.free_step_m",
                self.free_step_m,
                self.free_step_m > 0.0,
                pos,
            ),
            (
                "dem.resample_cells",
                c,
                (0.0..=0.5).contains(&c),
                "a fraction of a cell in [0, 0.5] (0: sample at every sub-step)",
            ),
            (
                "dem.split_reach_diameters",
                self.split_reach_diameters,
                self.split_reach_diameters > 0.0,
                pos,
            ),
            (
                "dem.split_margin_diameters",
                self.split_margin_diameters,
                self.split_margin_diameters >= 0.0,
                nonneg,
            ),
            (
                "dem.free_step_drag_time",
                self.free_step_drag_time,
                self.free_step_drag_time > 0.0,
                pos,
            ),
            (
                "dem.sleep_speed_ms",
                self.sleep_speed_ms,
                self.sleep_speed_ms >= 0.0,
                nonneg,
            ),
            (
                "dem.sleep_after_s",
                self.sleep_after_s,
                self.sleep_after_s >= 0.0,
                nonneg,
            ),
            (
                "dem.wake_flow_change",
                self.wake_flow_change,
                self.wake_flow_change > 0.0,
                pos,
            ),
            (
                "dem.wake_speed_ms",
                self.wake_speed_ms,
                self.wake_speed_ms >= 0.0,
                nonneg,
            ),
            (
                "dem.contact_stability",
                self.contact_stability,
                (0.0..1.0).contains(&self.contact_stability),
                "a fraction in [0, 1) of the contacts' stability limit (0 = off)",
            ),
            (
                "dem.axial_drag_ratio",
                axial,
                axial > 0.0 && axial <= 1.0,
                "axial over normal drag coefficient in (0, 1]",
            ),
        ];
        for (name, v, ok, allowed) in rows {
            if !(v.is_finite() && ok) {
                return Err(Error::arg(name, v, allowed));
            }
        }
        Ok(())
    }
}
