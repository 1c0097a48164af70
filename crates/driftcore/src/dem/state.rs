//! The state of the DEM as plain data: bodies (pose, velocity, state, the per-log constants
//! contact partners read and the per-log scratch of a sub-step), element kinematics and the
//! fluid sampled at each element. The laws that change it are functions in `contact`,
//! `drag`, `rigid_body` and `grounding`; `pipeline` runs them in order.
//!
//! Layout. Logs are few and each is visited once per sub-step: one `Body` struct per log
//! (pose, velocity, state, written only by the log's own update), and apart from it the
//! per-log constants a contact partner needs (`PartnerConst`: radius, element mass, 1/M,
//! 1/I), a small read-only array that stays in cache. Elements are many and are read at
//! random by their contact partners: one small struct per element and concern (static
//! offsets, kinematics, fluid sample, drag scratch, cold reaction slots), so that a
//! partner's position and velocity come in one cache line. A sub-step is two passes
//! (`pipeline`): the pair pass reads every element's kinematics and writes one force per
//! listed pair (`broad_phase`, which also keeps the pair's tangential spring); the log pass
//! reads only its own log's elements and their pairs' forces, and updates the kinematics in
//! place. Obstacle and wall contacts keep their spring in a small per-element history split
//! into a one-byte count and the slots, so an element away from piers and banks does not
//! touch its slots. The elements of a log are contiguous, in log order; logs are never
//! removed (a passed log keeps its index and is skipped), so indices are stable for output.
use super::broad_phase::NeighbourList;
use super::contact::History;
use super::drag::{ElemDrag, ReactionAcc};
use super::supply::RateState;
use super::FluidField;

/// The logs, one entry per log ever added, in log order (a passed log keeps its index).
#[derive(Debug, Default)]
pub(crate) struct Logs {
    pub(crate) bodies: Vec<Body>,
    pub(crate) partner: Vec<PartnerConst>,
    pub(crate) bscratch: Vec<BodyScratch>,
}

/// The elements of all logs, contiguous per log, in log order.
#[derive(Debug, Default)]
pub(crate) struct Elements {
    pub(crate) stat: Vec<ElemStatic>,
    /// Kinematics (read by every contact in the pair pass, updated in place by each log).
    pub(crate) kin: Vec<ElemKin>,
}

/// The fluid sampled at each element: the sample of the current sub-step, the one at the new
/// positions (swapped at the end of each sub-step), and the one when its log fell asleep.
#[derive(Debug, Default)]
pub(crate) struct Samples {
    pub(crate) fluid_cur: Vec<ElemFluid>,
    pub(crate) fluid_next: Vec<ElemFluid>,
    /// The fluid at each element when its log fell asleep (`schedule`: the island wakes when
    /// the water there changes).
    pub(crate) fluid_at_sleep: Vec<ElemFluid>,
    /// Elements from this index on have not been sampled yet.
    pub(crate) sampled_upto: usize,
}

/// The state of the contacts (eqs. 3–5): the neighbour list with the tangential spring of
/// every element–element pair, the obstacle and wall springs of each element, and the counts
/// after the last sub-step.
#[derive(Debug)]
pub(crate) struct Contacts {
    pub(crate) nbr: NeighbourList,
    /// Obstacle and wall contacts of each element (element–element springs live in `nbr`).
    pub(crate) history: Vec<History>,
    /// Live entries of each element's history.
    pub(crate) hist_n: Vec<u8>,
    /// Element–element pairs and element–obstacle/wall contacts after the last sub-step.
    pub(crate) last_contacts: (usize, usize),
}

/// The drag impulses of the flow step, per element (eqs. 1–2; handed to the flow at its end).
#[derive(Debug, Default)]
pub(crate) struct Reaction {
    /// Drag scratch of each element (β, running impulse of the current cell).
    pub(crate) drag: Vec<ElemDrag>,
    pub(crate) react: Vec<ReactionAcc>,
}

/// The clock, the rate supplies still to deliver and the count of passed logs.
#[derive(Debug, Default)]
pub(crate) struct RunState {
    pub(crate) time_s: f64,
    pub(crate) supplies: Vec<RateState>,
    pub(crate) n_passed_total: usize,
}

/// What a log is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LogState {
    /// Every element floats (the local depth is at least the draft everywhere).
    Floating,
    /// At least one element rests on the bed (depth below the draft): bed friction acts.
    Grounded,
    /// Left the domain through the downstream boundary; no longer simulated.
    Passed,
}

/// Position of a log's centre of mass \[m\] and its angle \[rad\] (body x axis = stem axis
/// towards the tip, from the world x axis; not wrapped).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pose {
    /// x of the centre of mass \[m\].
    pub x: f64,
    /// y of the centre of mass \[m\].
    pub y: f64,
    /// Angle θ \[rad\].
    pub theta: f64,
}

/// Velocity of a log: centre of mass [m/s] and angular velocity [rad/s].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Twist {
    /// Translational velocity, x [m/s].
    pub vx: f64,
    /// Translational velocity, y [m/s].
    pub vy: f64,
    /// Angular velocity ω [rad/s], counter-clockwise positive.
    pub omega: f64,
}

/// Per-log state (written only by the log's own update; the constants a contact partner
/// reads are in [`PartnerConst`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Body {
    pub pose: Pose,
    pub twist: Twist,
    /// Element radius d/2 \[m\].
    pub r: f64,
    /// Largest distance of an element centre from the centre of mass \[m\].
    pub r_max: f64,
    /// Half-extents \[m\] of the body-frame box holding every element centre, enlarged by
    /// half an element diameter: the elements' box at angle θ is `pose ± (|cos| a + |sin| b,
    /// |sin| a + |cos| b)`, a cheap test for the static grid.
    pub half_extent: [f64; 2],
    pub class: u32,
    pub state: LogState,
    pub first: u32,
    pub n: u32,
}

impl Body {
    /// The axis-aligned box `pose ± (|c| a + |s| b, |s| a + |c| b)` of the elements
    /// (`half_extent` (a, b) at the angle of cosine `c` and sine `s`), grown by `margin` \[m\].
    #[inline(always)]
    pub(crate) fn elements_box(&self, c: f64, s: f64, margin: f64) -> ([f64; 2], [f64; 2]) {
        let (c, s) = (c.abs(), s.abs());
        let [a, b] = self.half_extent;
        let hx = c * a + s * b + margin;
        let hy = s * a + c * b + margin;
        (
            [self.pose.x - hx, self.pose.y - hy],
            [self.pose.x + hx, self.pose.y + hy],
        )
    }
}

/// Per-log constants read by contact partners (never written after the log is added).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PartnerConst {
    /// Element radius d/2 \[m\].
    pub r: f64,
    /// Element mass \[kg\].
    pub m_el: f64,
    /// 1/M [1/kg].
    pub inv_mb: f64,
    /// 1/I [1/(kg m²)], 0 for a single element.
    pub inv_ib: f64,
}

/// Per-log scratch of one sub-step.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct BodyScratch {
    pub old: Pose,
    pub cos: f64,
    pub sin: f64,
    /// Velocity after the (implicit) drag and contact update, before bed friction.
    pub q_star: [f64; 3],
    /// Bed-friction and dry-bank impulse of this flow step [N s] (accumulated).
    pub bed_impulse: [f64; 2],
    /// Impulse obstacles and walls gave the log in this flow step [N s] (accumulated).
    pub boundary_impulse: [f64; 2],
    pub grounded: bool,
    /// Element flags of the sub-step OR-ed (`pipeline`: went dry, outside, bad fluid
    /// sample, non-finite pose).
    pub flags: u8,
    /// Free for the current flow step: out of every contact's reach, it takes long steps
    /// instead of the contact sub-steps (`schedule`).
    pub free: bool,
    /// Asleep: part of a contact island at rest, it takes no step until the island wakes
    /// (`schedule`).
    pub asleep: bool,
    /// Id of its island while asleep (the island's lowest log index).
    pub island: u32,
    /// Held by the bed (grounded island touching no obstacle or wall) rather than by
    /// obstacles and walls, while asleep: where its drag impulse is booked.
    pub held_by_bed: bool,
    /// Time it has stayed below the sleep speed \[s\].
    pub calm_s: f64,
    /// Damping rate of its contacts in the last contact sub-step, `Σ 2η (1/M + r²/I)`
    /// (`dem.bounded_damping`, `pipeline`) \[1/s\].
    pub damp_rate: f64,
    /// Its pose at the last build of the neighbour list: how far it has moved since,
    /// against the other listed logs, says when the list must be built again (`pipeline`).
    pub list_pose: Pose,
}

/// Per-element data that does not change.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ElemStatic {
    /// Body-frame offset from the centre of mass \[m\].
    pub bx: f64,
    pub by: f64,
    pub log: u32,
}

/// Per-element kinematics: world position, velocity, world offset from the centre of mass.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ElemKin {
    pub x: f64,
    pub y: f64,
    pub ux: f64,
    pub uy: f64,
    pub ox: f64,
    pub oy: f64,
}

/// The fluid seen by an element at its position (48 bytes). `cell` is the last known cell
/// (the search hint; `NO_CELL32` if none), meaningful for the reaction only when `inside`;
/// `xi`, `eta` are the local coordinates the field gave with it (the start of the next search,
/// see [`super::SampleHint`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct ElemFluid {
    pub u: f64,
    pub v: f64,
    pub h: f64,
    pub xi: f64,
    pub eta: f64,
    /// Where the sample was taken, and the square of the radius around it within which it
    /// serves the element unchanged (`dem.resample_cells`; 0: sample at every sub-step).
    pub at: [f64; 2],
    pub room2: f64,
    pub cell: u32,
    pub inside: bool,
}

/// `ElemFluid::cell` of an element never located.
pub(crate) const NO_CELL32: u32 = u32::MAX;

impl ElemFluid {
    /// From a sample (`None`: outside the domain, keeping the hint). A cell index that does
    /// not fit 32 bits (4·10⁹ cells) is kept as `u32::MAX − 1` and fails the reaction's
    /// index check at the end of the flow step.
    #[inline]
    pub(crate) fn from_sample(s: Option<super::FluidSample>, hint: super::SampleHint) -> Self {
        match s {
            Some(s) => ElemFluid {
                u: s.u,
                v: s.v,
                h: s.depth,
                xi: hint.xi,
                eta: hint.eta,
                at: [0.0, 0.0],
                room2: 0.0,
                cell: u32::try_from(s.cell)
                    .unwrap_or(NO_CELL32 - 1)
                    .min(NO_CELL32 - 1),
                inside: true,
            },
            None => ElemFluid {
                u: 0.0,
                v: 0.0,
                h: 0.0,
                xi: hint.xi,
                eta: hint.eta,
                at: [0.0, 0.0],
                room2: 0.0,
                cell: if hint.cell == usize::MAX {
                    NO_CELL32
                } else {
                    u32::try_from(hint.cell)
                        .unwrap_or(NO_CELL32 - 1)
                        .min(NO_CELL32 - 1)
                },
                inside: false,
            },
        }
    }
    /// The cell as the search hint of `FluidField::sample` (usize::MAX if none).
    #[inline]
    pub fn hint(&self) -> usize {
        if self.cell == NO_CELL32 {
            usize::MAX
        } else {
            self.cell as usize
        }
    }
    /// This element's last location as the start of the next search.
    #[inline]
    pub(crate) fn sample_hint(&self) -> super::SampleHint {
        super::SampleHint {
            cell: self.hint(),
            xi: self.xi,
            eta: self.eta,
        }
    }
    /// The fluid at (x, y) sampled from this element's last location (`FluidField::sample_from`).
    #[inline]
    pub fn resample(&self, fluid: &impl FluidField, x: f64, y: f64) -> Self {
        let mut hint = self.sample_hint();
        let s = fluid.sample_from(x, y, &mut hint);
        ElemFluid::from_sample(s, hint)
    }
}

impl Default for ElemFluid {
    fn default() -> Self {
        ElemFluid {
            u: 0.0,
            v: 0.0,
            h: 0.0,
            xi: 0.5,
            eta: 0.5,
            at: [0.0, 0.0],
            room2: 0.0,
            cell: NO_CELL32,
            inside: false,
        }
    }
}
