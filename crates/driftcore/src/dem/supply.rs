//! Supply of logs: instantaneous (the paper: "100 pieces of driftwood at the upstream
//! boundary instantaneously") or at a rate, placed without overlap from a seeded RNG.
//!
//! A candidate centre is drawn uniformly in the [`Region`] (rejection from its bounding box),
//! an angle from the [`Orientation`], and the log is accepted when every element is in the
//! flow domain on a wet cell (depth ≥ `dry_depth`; a log may be placed grounded), touches no
//! obstacle or wall, and overlaps no element already there or placed before it. After
//! `max_attempts_per_log` rejections of one log the supply gives up: an instantaneous supply
//! returns an error and adds nothing (all or nothing); a rate supply keeps the log due and
//! tries again at the next sub-step, and errors only if a log has waited more than
//! `max_wait_s`. Supplied logs start with the local flow velocity at their centre (default)
//! or at rest.
//!
//! The random numbers come from xoshiro256** seeded through SplitMix64 (Blackman & Vigna),
//! written here so that a seed means the same logs on every platform and version.
//! Supplying allocates (the element arrays grow); it is not in the sub-step's hot path.
use std::collections::HashMap;
use std::sync::Arc;

use super::obstacles::{BoxFrame, STATIC_WALL};
use super::state::{LogState, Pose, Twist};
use super::system::DemSystem;
use super::FluidField;
use crate::error::{Error, Result};

/// SplitMix64 step: the seeding generator.
pub fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// xoshiro256** pseudo-random generator, seeded with SplitMix64.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rng {
    pub(crate) s: [u64; 4],
}

impl Rng {
    /// A generator from a 64-bit seed.
    pub fn new(seed: u64) -> Self {
        let mut x = seed;
        Rng {
            s: [
                splitmix64(&mut x),
                splitmix64(&mut x),
                splitmix64(&mut x),
                splitmix64(&mut x),
            ],
        }
    }
    /// Next 64 random bits.
    pub(crate) fn next_u64(&mut self) -> u64 {
        let result = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        result
    }
    /// Uniform in [0, 1) with 53 random bits.
    pub(crate) fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Uniform in [a, b).
    pub fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next_f64()
    }
}

/// Where logs are supplied (their centres).
#[derive(Clone)]
pub enum Region {
    /// A rectangle: centre \[m\], half sizes \[m\] along its axes, rotation \[rad\].
    Rectangle {
        /// Centre \[m\].
        centre: [f64; 2],
        /// Half length and half width \[m\].
        half_size: [f64; 2],
        /// Rotation of the first axis from x \[rad\].
        angle_rad: f64,
    },
    /// A simple polygon (vertices in order; even–odd rule).
    Polygon(Vec<[f64; 2]>),
    /// Any region: a bounding box and a containment test (e.g. "cells i < 5 of the grid").
    Custom {
        /// Lower corner of the bounding box \[m\].
        min: [f64; 2],
        /// Upper corner of the bounding box \[m\].
        max: [f64; 2],
        /// Whether (x, y) is in the region.
        contains: Arc<dyn Fn(f64, f64) -> bool + Send + Sync>,
    },
}

impl std::fmt::Debug for Region {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Region::Rectangle {
                centre,
                half_size,
                angle_rad,
            } => f
                .debug_struct("Rectangle")
                .field("centre", centre)
                .field("half_size", half_size)
                .field("angle_rad", angle_rad)
                .finish(),
            Region::Polygon(p) => f.debug_tuple("Polygon").field(p).finish(),
            Region::Custom { min, max, .. } => f
                .debug_struct("Custom")
                .field("min", min)
                .field("max", max)
                .finish_non_exhaustive(),
        }
    }
}

impl Region {
    /// Axis-aligned bounding box.
    pub(crate) fn bbox(&self) -> ([f64; 2], [f64; 2]) {
        match self {
            Region::Rectangle {
                centre,
                half_size,
                angle_rad,
            } => super::obstacles::oriented_box_bbox(*centre, *half_size, *angle_rad),
            Region::Polygon(p) => {
                let mut lo = [f64::INFINITY; 2];
                let mut hi = [f64::NEG_INFINITY; 2];
                for v in p {
                    lo = [lo[0].min(v[0]), lo[1].min(v[1])];
                    hi = [hi[0].max(v[0]), hi[1].max(v[1])];
                }
                (lo, hi)
            }
            Region::Custom { min, max, .. } => (*min, *max),
        }
    }

    /// Whether the point is in the region.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        match self {
            Region::Rectangle {
                centre,
                half_size,
                angle_rad,
            } => {
                let [along, across] = BoxFrame::new(*centre, *angle_rad).local(p);
                along.abs() <= half_size[0] && across.abs() <= half_size[1]
            }
            Region::Polygon(v) => {
                let mut inside = false;
                let n = v.len();
                let mut j = n - 1;
                for i in 0..n {
                    let (a, b) = (v[i], v[j]);
                    if (a[1] > p[1]) != (b[1] > p[1])
                        && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0]
                    {
                        inside = !inside;
                    }
                    j = i;
                }
                inside
            }
            Region::Custom { contains, .. } => contains(p[0], p[1]),
        }
    }

    fn validate(&self) -> Result<()> {
        let (lo, hi) = self.bbox();
        let ok =
            lo.iter().chain(hi.iter()).all(|v| v.is_finite()) && lo[0] <= hi[0] && lo[1] <= hi[1];
        let good_shape = match self {
            Region::Rectangle { half_size, .. } => half_size[0] >= 0.0 && half_size[1] >= 0.0,
            Region::Polygon(v) => v.len() >= 3,
            Region::Custom { .. } => true,
        };
        if !(ok && good_shape) {
            return Err(Error::arg(
                "supply.region",
                format!("{self:?}"),
                "a finite region: half sizes >= 0, a polygon of >= 3 vertices, or min <= max",
            ));
        }
        Ok(())
    }

    /// A uniformly distributed point, by rejection from the bounding box (None after 1000
    /// misses: the region is empty or very thin).
    fn draw(&self, rng: &mut Rng) -> Option<[f64; 2]> {
        let (lo, hi) = self.bbox();
        for _ in 0..1000 {
            let p = [rng.uniform(lo[0], hi[0]), rng.uniform(lo[1], hi[1])];
            if self.contains(p) {
                return Some(p);
            }
        }
        None
    }
}

/// Orientation of supplied logs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Orientation {
    /// Uniform in [0, 2π).
    Random,
    /// A given angle \[rad\] of the stem axis from x.
    Fixed {
        /// Angle \[rad\].
        angle_rad: f64,
    },
    /// Stem along the local flow direction at the centre, plus a uniform jitter in
    /// [−jitter, jitter] \[rad\]; random where the water is still.
    AlongFlow {
        /// Half width of the jitter \[rad\].
        jitter_rad: f64,
    },
}

/// Initial velocity of supplied logs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SupplyVelocity {
    /// At rest.
    Rest,
    /// The fluid velocity at the log centre (no rotation).
    LocalFlow,
}

/// What to supply and where.
#[derive(Clone, Debug)]
pub struct Placement {
    /// Log class index.
    pub class: usize,
    /// Region of the log centres.
    pub region: Region,
    /// Orientation.
    pub orientation: Orientation,
    /// Initial velocity; default the local flow.
    pub velocity: SupplyVelocity,
    /// Candidate positions tried per log before giving up; default 10 000.
    pub max_attempts_per_log: usize,
}

impl Placement {
    /// Random orientation, local-flow velocity, 10 000 attempts per log.
    pub fn new(class: usize, region: Region) -> Self {
        Placement {
            class,
            region,
            orientation: Orientation::Random,
            velocity: SupplyVelocity::LocalFlow,
            max_attempts_per_log: 10_000,
        }
    }
    /// Sets the orientation.
    pub(crate) fn with_orientation(mut self, o: Orientation) -> Self {
        self.orientation = o;
        self
    }
}

/// A supply at a constant rate: logs due at `t_start + k / rate`, `k = 0 .. total_logs()`.
#[derive(Clone, Debug)]
pub(crate) struct RateSupply {
    /// What and where.
    pub placement: Placement,
    /// Logs per second [1/s].
    pub rate_per_s: f64,
    /// Start time \[s\].
    pub t_start_s: f64,
    /// End time \[s\] (exclusive).
    pub t_end_s: f64,
    /// Seed of this supply's RNG.
    pub seed: u64,
    /// Longest time \[s\] a due log may wait for room before it is an error; default 60 s.
    pub max_wait_s: f64,
}

impl RateSupply {
    /// A supply of `rate_per_s` logs per second from `t_start_s` to `t_end_s`.
    pub fn new(
        placement: Placement,
        rate_per_s: f64,
        t_start_s: f64,
        t_end_s: f64,
        seed: u64,
    ) -> Self {
        RateSupply {
            placement,
            rate_per_s,
            t_start_s,
            t_end_s,
            seed,
            max_wait_s: 60.0,
        }
    }
    /// Number of logs this supply delivers: `round(rate · (t_end − t_start))`.
    pub(crate) fn total_logs(&self) -> usize {
        (self.rate_per_s * (self.t_end_s - self.t_start_s))
            .round()
            .max(0.0) as usize
    }
}

/// A rate supply in progress.
#[derive(Clone, Debug)]
pub(crate) struct RateState {
    supply: RateSupply,
    pub(crate) rng: Rng,
    pub(crate) placed: usize,
    pub(crate) total: usize,
}

impl RateState {
    /// Whether every log of this supply has been placed.
    pub(crate) fn done(&self) -> bool {
        self.placed >= self.total
    }
    /// Whether this supply may place a log at some time up to `t1` (a log that is due and
    /// waits for room counts).
    pub(crate) fn may_place_by(&self, t1: f64) -> bool {
        !self.done() && t1 >= self.supply.t_start_s
    }
    /// Bounding box of the region the log centres are placed in.
    pub(crate) fn region_bbox(&self) -> ([f64; 2], [f64; 2]) {
        self.supply.placement.region.bbox()
    }
}

type Occupancy = HashMap<(i64, i64), Vec<[f64; 3]>>;

impl DemSystem {
    fn validate_placement(&self, p: &Placement) -> Result<()> {
        if p.class >= self.setup.shapes.len() {
            return Err(Error::arg(
                "supply.class",
                p.class,
                &format!("a class index below {}", self.setup.shapes.len()),
            ));
        }
        if p.max_attempts_per_log == 0 {
            return Err(Error::arg("supply.max_attempts_per_log", 0, "at least 1"));
        }
        if let Orientation::Fixed { angle_rad: a } | Orientation::AlongFlow { jitter_rad: a } =
            p.orientation
        {
            if !a.is_finite() {
                return Err(Error::arg("supply.orientation", a, "a finite angle [rad]"));
            }
        }
        p.region.validate()
    }

    fn occupancy(&self) -> Occupancy {
        let mut occ: Occupancy = HashMap::new();
        let inv = 1.0 / self.setup.d_max;
        for (e, k) in self.elements.kin.iter().enumerate() {
            let st = &self.elements.stat[e];
            let b = &self.logs.bodies[st.log as usize];
            if b.state == LogState::Passed {
                continue;
            }
            occ.entry(((k.x * inv).floor() as i64, (k.y * inv).floor() as i64))
                .or_default()
                .push([k.x, k.y, b.r]);
        }
        occ
    }

    /// Tries to place one log; returns its pose and velocity.
    fn try_place_one(
        &self,
        p: &Placement,
        rng: &mut Rng,
        fluid: &impl FluidField,
        occ: &mut Occupancy,
    ) -> Option<(Pose, Twist)> {
        let shape = &self.setup.shapes[p.class];
        let r = 0.5 * shape.diameter_m;
        let inv = 1.0 / self.setup.d_max;
        let dry = self.setup.params.dry_depth;
        let mut elems: Vec<[f64; 2]> = Vec::with_capacity(shape.n_elements);
        'attempt: for _ in 0..p.max_attempts_per_log {
            let c = p.region.draw(rng)?;
            let theta = match p.orientation {
                Orientation::Random => rng.uniform(0.0, std::f64::consts::TAU),
                Orientation::Fixed { angle_rad } => angle_rad,
                Orientation::AlongFlow { jitter_rad } => {
                    let jitter = rng.uniform(-jitter_rad, jitter_rad);
                    match fluid.sample(c[0], c[1], usize::MAX) {
                        Some(s) if s.u != 0.0 || s.v != 0.0 => s.v.atan2(s.u) + jitter,
                        _ => rng.uniform(0.0, std::f64::consts::TAU),
                    }
                }
            };
            let (sn, cs) = theta.sin_cos();
            elems.clear();
            let mut hint = usize::MAX;
            for b in &shape.offsets {
                let q = [c[0] + cs * b[0] - sn * b[1], c[1] + sn * b[0] + cs * b[1]];
                match fluid.sample(q[0], q[1], hint) {
                    Some(s) if s.depth >= dry => hint = s.cell,
                    _ => continue 'attempt,
                }
                for &id in self.setup.static_grid.query(q) {
                    let t = if id & STATIC_WALL != 0 {
                        self.setup.walls[(id & !STATIC_WALL) as usize].contact(q, r)
                    } else {
                        self.setup.obstacles[id as usize].contact(q, r)
                    };
                    if t.is_some() {
                        continue 'attempt;
                    }
                }
                let (cx, cy) = ((q[0] * inv).floor() as i64, (q[1] * inv).floor() as i64);
                for dx in -1..=1 {
                    for dy in -1..=1 {
                        if let Some(v) = occ.get(&(cx + dx, cy + dy)) {
                            for o in v {
                                let (ex, ey) = (o[0] - q[0], o[1] - q[1]);
                                let rs = o[2] + r;
                                if ex * ex + ey * ey < rs * rs {
                                    continue 'attempt;
                                }
                            }
                        }
                    }
                }
                elems.push(q);
            }
            for q in &elems {
                occ.entry(((q[0] * inv).floor() as i64, (q[1] * inv).floor() as i64))
                    .or_default()
                    .push([q[0], q[1], r]);
            }
            let twist = match p.velocity {
                SupplyVelocity::Rest => Twist::default(),
                SupplyVelocity::LocalFlow => match fluid.sample(c[0], c[1], hint) {
                    Some(s) => Twist {
                        vx: s.u,
                        vy: s.v,
                        omega: 0.0,
                    },
                    None => Twist::default(),
                },
            };
            return Some((
                Pose {
                    x: c[0],
                    y: c[1],
                    theta,
                },
                twist,
            ));
        }
        None
    }

    /// Supplies `count` logs at once, placed without overlap by an RNG seeded with `seed`.
    /// All or nothing: on failure no log is added and the error says how many could be
    /// placed. Returns the indices of the new logs.
    pub(crate) fn supply_now(
        &mut self,
        placement: &Placement,
        count: usize,
        seed: u64,
        fluid: &impl FluidField,
    ) -> Result<std::ops::Range<usize>> {
        self.validate_placement(placement)?;
        let mut rng = Rng::new(seed);
        let mut occ = self.occupancy();
        let mut placed = Vec::with_capacity(count);
        for i in 0..count {
            match self.try_place_one(placement, &mut rng, fluid, &mut occ) {
                Some(pt) => placed.push(pt),
                None => {
                    return Err(Error::Driftwood {
                        time_s: self.run.time_s,
                        log: self.logs.bodies.len() + i,
                        message: format!(
                            "could not place log {} of {count} (class '{}') without overlap after {} attempts: \
                             the supply region {:?} is too small, too crowded or not wet; nothing was added",
                            i + 1,
                            self.setup.classes[placement.class].name,
                            placement.max_attempts_per_log,
                            placement.region
                        ),
                    })
                }
            }
        }
        let first = self.logs.bodies.len();
        for (pose, twist) in placed {
            self.add_log(placement.class, pose, twist)?;
        }
        self.sample_new_elements(fluid);
        Ok(first..self.logs.bodies.len())
    }

    /// Registers a supply at a constant rate; it runs inside `advance`.
    pub(crate) fn add_rate_supply(&mut self, supply: RateSupply) -> Result<()> {
        self.validate_placement(&supply.placement)?;
        if !(supply.rate_per_s.is_finite() && supply.rate_per_s > 0.0) {
            return Err(Error::arg(
                "supply.rate_per_s",
                supply.rate_per_s,
                "a finite rate > 0 [logs/s]",
            ));
        }
        if !(supply.t_start_s.is_finite()
            && supply.t_end_s.is_finite()
            && supply.t_end_s > supply.t_start_s)
        {
            return Err(Error::arg(
                "supply.t_end_s",
                supply.t_end_s,
                &format!("a finite time after t_start_s = {}", supply.t_start_s),
            ));
        }
        if supply.max_wait_s.is_nan() || supply.max_wait_s < 0.0 {
            return Err(Error::arg(
                "supply.max_wait_s",
                supply.max_wait_s,
                "a time >= 0 [s]",
            ));
        }
        let total = supply.total_logs();
        let rng = Rng::new(supply.seed);
        self.run.supplies.push(RateState {
            supply,
            rng,
            placed: 0,
            total,
        });
        Ok(())
    }

    /// Places the logs of the rate supplies that are due at the current time; returns how
    /// many were added.
    pub(crate) fn run_rate_supplies(&mut self, fluid: &impl FluidField) -> Result<usize> {
        if self.run.supplies.is_empty() {
            return Ok(0);
        }
        let t = self.run.time_s;
        let mut supplies = std::mem::take(&mut self.run.supplies);
        let mut added = 0;
        let mut result = Ok(());
        for s in supplies.iter_mut() {
            if t < s.supply.t_start_s || s.placed >= s.total {
                continue;
            }
            let due = (((t - s.supply.t_start_s) * s.supply.rate_per_s).floor() as usize + 1)
                .min(s.total);
            if s.placed >= due {
                continue;
            }
            let mut occ = self.occupancy();
            while s.placed < due {
                match self.try_place_one(&s.supply.placement, &mut s.rng, fluid, &mut occ) {
                    Some((pose, twist)) => {
                        self.add_log(s.supply.placement.class, pose, twist)?;
                        s.placed += 1;
                        added += 1;
                    }
                    None => {
                        let t_due = s.supply.t_start_s + s.placed as f64 / s.supply.rate_per_s;
                        if t - t_due > s.supply.max_wait_s {
                            result = Err(Error::Driftwood {
                                time_s: t,
                                log: self.logs.bodies.len(),
                                message: format!(
                                    "rate supply of class '{}': log {} of {} has waited {:.1} s for room in {:?} \
                                     (more than max_wait_s = {} s): the region is blocked",
                                    self.setup.classes[s.supply.placement.class].name,
                                    s.placed + 1,
                                    s.total,
                                    t - t_due,
                                    s.supply.placement.region,
                                    s.supply.max_wait_s
                                ),
                            });
                        }
                        break;
                    }
                }
            }
            if result.is_err() {
                break;
            }
        }
        self.run.supplies = supplies;
        result?;
        if added > 0 {
            self.sample_new_elements(fluid);
        }
        Ok(added)
    }

    /// Logs still due from the rate supplies (placed later when there is room or time).
    #[cfg(test)]
    pub(crate) fn supply_backlog(&self) -> usize {
        let t = self.run.time_s;
        self.run
            .supplies
            .iter()
            .map(|s| {
                if t < s.supply.t_start_s {
                    0
                } else {
                    let due = (((t - s.supply.t_start_s) * s.supply.rate_per_s).floor() as usize
                        + 1)
                    .min(s.total);
                    due.saturating_sub(s.placed)
                }
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rng_is_deterministic_and_uniform() {
        let mut a = Rng::new(42);
        let mut b = Rng::new(42);
        let mut c = Rng::new(43);
        let xs: Vec<u64> = (0..10).map(|_| a.next_u64()).collect();
        let ys: Vec<u64> = (0..10).map(|_| b.next_u64()).collect();
        let zs: Vec<u64> = (0..10).map(|_| c.next_u64()).collect();
        assert_eq!(xs, ys);
        assert_ne!(xs, zs);
        // SplitMix64 reference values for seed 0 (Vigna's splitmix64.c)
        let mut s = 0u64;
        assert_eq!(splitmix64(&mut s), 0xE220_A839_7B1D_CDAF);
        assert_eq!(splitmix64(&mut s), 0x6E78_9E6A_A1B9_65F4);
        let mut r = Rng::new(7);
        let n = 200_000;
        let (mut sum, mut sum2) = (0.0, 0.0);
        for _ in 0..n {
            let x = r.next_f64();
            assert!((0.0..1.0).contains(&x));
            sum += x;
            sum2 += x * x;
        }
        let mean = sum / n as f64;
        let var = sum2 / n as f64 - mean * mean;
        assert!(
            (mean - 0.5).abs() < 0.005 && (var - 1.0 / 12.0).abs() < 0.002,
            "{mean} {var}"
        );
    }

    #[test]
    fn regions_contain_what_they_should() {
        let r = Region::Rectangle {
            centre: [1.0, 1.0],
            half_size: [2.0, 0.5],
            angle_rad: std::f64::consts::FRAC_PI_2,
        };
        assert!(r.contains([1.0, 2.9]) && !r.contains([2.0, 1.0]));
        let p = Region::Polygon(vec![
            [0.0, 0.0],
            [4.0, 0.0],
            [4.0, 4.0],
            [2.0, 1.0],
            [0.0, 4.0],
        ]);
        assert!(p.contains([1.0, 0.5]) && !p.contains([2.0, 3.0]) && p.contains([3.5, 3.0]));
        let c = Region::Custom {
            min: [0.0, 0.0],
            max: [1.0, 1.0],
            contains: Arc::new(|x, y| x + y < 1.0),
        };
        let mut rng = Rng::new(1);
        for _ in 0..100 {
            let q = c.draw(&mut rng).unwrap();
            assert!(q[0] + q[1] < 1.0);
        }
    }
}
