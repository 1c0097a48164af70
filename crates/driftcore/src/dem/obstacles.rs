//! Fixed obstacles and walls: piers (circles or exact oriented rectangles), riparian trees
//! (circles), the paper's fixed elements (circles of the element radius) and bank walls
//! (line segments). All have infinite mass; contacts with them use the same spring–dashpot
//! law as element pairs (see `contact`), with the partner's velocity zero.
//!
//! Geometry convention shared with element pairs: a contact is an overlap δ > 0 and a unit
//! normal `n` pointing *from the element towards the obstacle*; the force on the element is
//! `−f_n n − f_s t`.
//!
//! * Circle (centre c, radius R): `δ = r + R − |c − p|`.
//! * Oriented box: closest point of the box to the element centre `p`; when `p` is inside the
//!   box (deep penetration) the face of least penetration gives the normal and `δ = r + depth`.
//! * Wall segment a→b: two-sided walls push from the closest point of the segment (capsule).
//!   One-sided walls know which side the water is on: within the segment's span the signed
//!   distance `s` to the line gives `δ = r − s` even when the centre has crossed the line (so a
//!   fast element that tunnels is pushed back, not through), up to `s ≥ −d` (an element
//!   deeper behind is on the other side of something else); beyond the ends only the inside
//!   half-plane pushes, from the end point. Banks are one-sided: with the polylines ordered
//!   downstream, the water is on the right of the left bank and on the left of the right bank
//!   ([`bank_walls`]).
//!
//! Obstacles and walls are found through a static grid built once (`StaticGrid`: dense, or
//! hashed for a long reach),
//! so a bank of 10⁴ segments or a forest of 10⁴ trees costs a lookup per element, not a loop
//! (the contact sub-steps look up each element once per neighbour-list rebuild, `broad_phase`).
use crate::error::{Error, Result};

/// A fixed obstacle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Obstacle {
    /// A circle: a round pier, a riparian tree or a fixed element.
    Circle {
        /// Centre \[m\].
        centre: [f64; 2],
        /// Radius \[m\].
        radius: f64,
    },
    /// An exact rectangle: a pier of given span and width.
    OrientedBox {
        /// Centre \[m\].
        centre: [f64; 2],
        /// Half length and half width \[m\] along the box axes.
        half_extents: [f64; 2],
        /// Angle \[rad\] of the box's first axis from the x axis.
        angle_rad: f64,
    },
}

/// The own frame of a rectangle centred at `centre`, turned by `angle_rad` from the x axis
/// (the oriented-box obstacles and the rectangular supply regions).
#[derive(Clone, Copy, Debug)]
pub(crate) struct BoxFrame {
    centre: [f64; 2],
    sin: f64,
    cos: f64,
}

impl BoxFrame {
    #[inline(always)]
    pub(crate) fn new(centre: [f64; 2], angle_rad: f64) -> BoxFrame {
        let (sin, cos) = angle_rad.sin_cos();
        BoxFrame { centre, sin, cos }
    }

    /// The world point `p` in the box's coordinates (along, across).
    #[inline(always)]
    pub(crate) fn local(&self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = (self.sin, self.cos);
        let wx = p[0] - self.centre[0];
        let wy = p[1] - self.centre[1];
        [c * wx + s * wy, -s * wx + c * wy]
    }

    /// A direction in the box's coordinates turned back to the world.
    #[inline(always)]
    pub(crate) fn world_direction(&self, d: [f64; 2]) -> [f64; 2] {
        let (s, c) = (self.sin, self.cos);
        [c * d[0] - s * d[1], s * d[0] + c * d[1]]
    }
}

/// Axis-aligned bounding box (min, max) of the box of half extents `half` [m] centred at
/// `centre`, turned by `angle_rad` from the x axis.
#[inline]
pub(crate) fn oriented_box_bbox(
    centre: [f64; 2],
    half: [f64; 2],
    angle_rad: f64,
) -> ([f64; 2], [f64; 2]) {
    let (s, c) = angle_rad.sin_cos();
    let ex = (c * half[0]).abs() + (s * half[1]).abs();
    let ey = (s * half[0]).abs() + (c * half[1]).abs();
    (
        [centre[0] - ex, centre[1] - ey],
        [centre[0] + ex, centre[1] + ey],
    )
}

impl Obstacle {
    /// A round pier or a riparian tree.
    pub fn circle(centre: [f64; 2], radius: f64) -> Self {
        Obstacle::Circle { centre, radius }
    }
    /// A rectangular pier: `length` along `angle_rad`, `width` across it.
    pub fn rectangle(centre: [f64; 2], length: f64, width: f64, angle_rad: f64) -> Self {
        Obstacle::OrientedBox {
            centre,
            half_extents: [0.5 * length, 0.5 * width],
            angle_rad,
        }
    }

    pub(crate) fn validate(&self, k: usize) -> Result<()> {
        let ok = |v: f64| v.is_finite();
        match *self {
            Obstacle::Circle { centre, radius } => {
                if !(ok(centre[0]) && ok(centre[1])) {
                    return Err(Error::arg(
                        &format!("obstacles[{k}].centre"),
                        format!("{centre:?}"),
                        "finite coordinates [m]",
                    ));
                }
                if !(ok(radius) && radius > 0.0) {
                    return Err(Error::arg(
                        &format!("obstacles[{k}].radius"),
                        radius,
                        "a finite radius > 0 [m]",
                    ));
                }
            }
            Obstacle::OrientedBox {
                centre,
                half_extents,
                angle_rad,
            } => {
                if !(ok(centre[0]) && ok(centre[1]) && ok(angle_rad)) {
                    return Err(Error::arg(
                        &format!("obstacles[{k}].centre"),
                        format!("{centre:?}"),
                        "finite coordinates [m] and angle [rad]",
                    ));
                }
                if !(ok(half_extents[0])
                    && ok(half_extents[1])
                    && half_extents[0] > 0.0
                    && half_extents[1] > 0.0)
                {
                    return Err(Error::arg(
                        &format!("obstacles[{k}].size"),
                        format!("{half_extents:?}"),
                        "finite half sizes > 0 [m]",
                    ));
                }
            }
        }
        Ok(())
    }

    /// Axis-aligned bounding box (min, max).
    pub(crate) fn bbox(&self) -> ([f64; 2], [f64; 2]) {
        match *self {
            Obstacle::Circle { centre, radius } => (
                [centre[0] - radius, centre[1] - radius],
                [centre[0] + radius, centre[1] + radius],
            ),
            Obstacle::OrientedBox {
                centre,
                half_extents,
                angle_rad,
            } => oriented_box_bbox(centre, half_extents, angle_rad),
        }
    }

    /// Whether the point is inside the obstacle.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        self.contact(p, 0.0).is_some_and(|c| c.overlap > 0.0)
    }

    /// The least distance \[m\] from the segment `a b` to the obstacle: 0 where they meet.
    pub(crate) fn segment_distance(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        match *self {
            Obstacle::Circle { centre, radius } => {
                (segment_distance2(a, b, centre, centre).sqrt() - radius).max(0.0)
            }
            Obstacle::OrientedBox {
                centre,
                half_extents: [hx, hy],
                angle_rad,
            } => {
                if self.contains(a) || self.contains(b) {
                    return 0.0;
                }
                // the four sides, in the world frame (a crossing side gives 0)
                let (s, c) = angle_rad.sin_cos();
                let at = |x: f64, y: f64| [centre[0] + c * x - s * y, centre[1] + s * x + c * y];
                let k = [at(-hx, -hy), at(hx, -hy), at(hx, hy), at(-hx, hy)];
                (0..4)
                    .map(|i| segment_distance2(a, b, k[i], k[(i + 1) % 4]))
                    .fold(f64::INFINITY, f64::min)
                    .sqrt()
            }
        }
    }

    /// Contact of a sphere of radius `r` centred at `p`: `None` when they do not touch.
    #[inline]
    pub fn contact(&self, p: [f64; 2], r: f64) -> Option<Touch> {
        match *self {
            Obstacle::Circle { centre, radius } => {
                let dx = centre[0] - p[0];
                let dy = centre[1] - p[1];
                let d2 = dx * dx + dy * dy;
                let rs = r + radius;
                if d2 >= rs * rs {
                    return None;
                }
                let dist = d2.sqrt();
                let n = if dist > 0.0 {
                    [dx / dist, dy / dist]
                } else {
                    [1.0, 0.0]
                };
                Some(Touch {
                    n,
                    overlap: rs - dist,
                })
            }
            Obstacle::OrientedBox {
                centre,
                half_extents,
                angle_rad,
            } => {
                let frame = BoxFrame::new(centre, angle_rad);
                let [qx, qy] = frame.local(p);
                let (hx, hy) = (half_extents[0], half_extents[1]);
                let kx = qx.clamp(-hx, hx);
                let ky = qy.clamp(-hy, hy);
                let (nbx, nby, overlap);
                if kx != qx || ky != qy {
                    // outside: normal from the element to the closest point
                    let dx = kx - qx;
                    let dy = ky - qy;
                    let d2 = dx * dx + dy * dy;
                    if d2 >= r * r {
                        return None;
                    }
                    let dist = d2.sqrt();
                    nbx = dx / dist;
                    nby = dy / dist;
                    overlap = r - dist;
                } else {
                    // inside: leave through the nearest face
                    let px = hx - qx.abs();
                    let py = hy - qy.abs();
                    if px <= py {
                        nbx = -1.0f64.copysign(if qx == 0.0 { 1.0 } else { qx });
                        nby = 0.0;
                        overlap = r + px;
                    } else {
                        nbx = 0.0;
                        nby = -1.0f64.copysign(if qy == 0.0 { 1.0 } else { qy });
                        overlap = r + py;
                    }
                }
                Some(Touch {
                    n: frame.world_direction([nbx, nby]),
                    overlap,
                })
            }
        }
    }

    /// Distance \[m\] from `p` to the obstacle, 0 inside it: an element of radius `r`
    /// centred at `p` touches it ([`Obstacle::contact`]) only when this is below `r`.
    pub(crate) fn distance(&self, p: [f64; 2]) -> f64 {
        match *self {
            Obstacle::Circle { centre, radius } => {
                ((centre[0] - p[0]).hypot(centre[1] - p[1]) - radius).max(0.0)
            }
            Obstacle::OrientedBox {
                centre,
                half_extents,
                angle_rad,
            } => {
                let [qx, qy] = BoxFrame::new(centre, angle_rad).local(p);
                let dx = qx.abs() - half_extents[0];
                let dy = qy.abs() - half_extents[1];
                dx.max(0.0).hypot(dy.max(0.0))
            }
        }
    }
}

/// Squared distance between the segments `a0 a1` and `b0 b1` (2-D).
pub(crate) fn segment_distance2(a0: [f64; 2], a1: [f64; 2], b0: [f64; 2], b1: [f64; 2]) -> f64 {
    let cross = |o: [f64; 2], p: [f64; 2], q: [f64; 2]| {
        (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
    };
    let (d1, d2) = (cross(b0, b1, a0), cross(b0, b1, a1));
    let (d3, d4) = (cross(a0, a1, b0), cross(a0, a1, b1));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return 0.0;
    }
    let point_seg = |p: [f64; 2], s0: [f64; 2], s1: [f64; 2]| {
        let (ex, ey) = (s1[0] - s0[0], s1[1] - s0[1]);
        let l2 = ex * ex + ey * ey;
        let t = if l2 > 0.0 {
            (((p[0] - s0[0]) * ex + (p[1] - s0[1]) * ey) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (dx, dy) = (s0[0] + t * ex - p[0], s0[1] + t * ey - p[1]);
        dx * dx + dy * dy
    };
    point_seg(a0, b0, b1)
        .min(point_seg(a1, b0, b1))
        .min(point_seg(b0, a0, a1))
        .min(point_seg(b1, a0, a1))
}

/// Which side of a wall the water (and the logs) are on, looking from `a` to `b`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WallSide {
    /// Both sides: a thin wall, pushed from its closest point.
    Both,
    /// Logs belong on the left of a→b.
    Left,
    /// Logs belong on the right of a→b.
    Right,
}

/// A straight wall segment, alone or one piece of a polyline.
///
/// Along a polyline a shared vertex must push an element once: the end point `b` pushes
/// only when `cap_b` (the last piece), and the start point `a` pushes only when the element
/// is beyond the end of the previous piece (`prev`, its start point), i.e. in the vertex's
/// own Voronoi region; elsewhere the neighbouring piece's line does the pushing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wall {
    /// Start point \[m\].
    pub a: [f64; 2],
    /// End point \[m\].
    pub b: [f64; 2],
    /// The side the logs belong on.
    pub side: WallSide,
    /// Start point of the previous piece of the polyline (whose end is `a`), if any.
    pub prev: Option<[f64; 2]>,
    /// Whether the end point `b` pushes (false where the next piece starts at `b`).
    pub cap_b: bool,
}

/// Geometry of a contact: unit normal from the element towards the partner, overlap δ > 0 \[m\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Touch {
    /// Unit normal, element → partner.
    pub n: [f64; 2],
    /// Overlap δ \[m\].
    pub overlap: f64,
}

impl Wall {
    /// A two-sided segment on its own.
    pub fn segment(a: [f64; 2], b: [f64; 2]) -> Self {
        Wall {
            a,
            b,
            side: WallSide::Both,
            prev: None,
            cap_b: true,
        }
    }
    /// A one-sided segment on its own: logs belong on `side` of a→b.
    #[cfg(test)]
    pub(crate) fn one_sided(a: [f64; 2], b: [f64; 2], side: WallSide) -> Self {
        Wall {
            a,
            b,
            side,
            prev: None,
            cap_b: true,
        }
    }

    pub(crate) fn validate(&self, k: usize) -> Result<()> {
        let fin = self.a.iter().chain(self.b.iter()).all(|v| v.is_finite());
        if !fin || (self.a[0] == self.b[0] && self.a[1] == self.b[1]) {
            return Err(Error::arg(
                &format!("walls[{k}]"),
                format!("{:?} -> {:?}", self.a, self.b),
                "a segment with finite, distinct end points [m]",
            ));
        }
        Ok(())
    }

    /// Contact of a sphere of radius `r` centred at `p`; `None` when they do not touch.
    #[inline]
    pub fn contact(&self, p: [f64; 2], r: f64) -> Option<Touch> {
        let ex = self.b[0] - self.a[0];
        let ey = self.b[1] - self.a[1];
        let wx = p[0] - self.a[0];
        let wy = p[1] - self.a[1];
        let len2 = ex * ex + ey * ey;
        let t = (wx * ex + wy * ey) / len2;
        // a vertex pushes only from its own Voronoi region (see the type docs)
        let vertex_ok = |at_a: bool| -> bool {
            if !at_a {
                return self.cap_b;
            }
            match self.prev {
                None => true,
                Some(q) => {
                    let (fx, fy) = (self.a[0] - q[0], self.a[1] - q[1]);
                    (p[0] - q[0]) * fx + (p[1] - q[1]) * fy > fx * fx + fy * fy
                }
            }
        };
        let endpoint = |q: [f64; 2]| -> Option<Touch> {
            let dx = q[0] - p[0];
            let dy = q[1] - p[1];
            let d2 = dx * dx + dy * dy;
            if d2 >= r * r || d2 == 0.0 {
                return None;
            }
            let dist = d2.sqrt();
            Some(Touch {
                n: [dx / dist, dy / dist],
                overlap: r - dist,
            })
        };
        match self.side {
            WallSide::Both => {
                if (t < 0.0 && !vertex_ok(true)) || (t > 1.0 && !vertex_ok(false)) {
                    return None;
                }
                let tc = t.clamp(0.0, 1.0);
                endpoint([self.a[0] + tc * ex, self.a[1] + tc * ey])
            }
            WallSide::Left | WallSide::Right => {
                let len = len2.sqrt();
                // inward unit normal (towards the water)
                let (nx, ny) = if self.side == WallSide::Left {
                    (-ey / len, ex / len)
                } else {
                    (ey / len, -ex / len)
                };
                let s = wx * nx + wy * ny;
                if (0.0..=1.0).contains(&t) {
                    if s >= r || s < -2.0 * r {
                        return None;
                    }
                    Some(Touch {
                        n: [-nx, -ny],
                        overlap: r - s,
                    })
                } else if s >= 0.0 && vertex_ok(t < 0.0) {
                    endpoint(if t < 0.0 { self.a } else { self.b })
                } else {
                    None
                }
            }
        }
    }

    /// Distance \[m\] from `p` to the segment: an element of radius `r` centred at `p`
    /// touches the wall ([`Wall::contact`]) only when this is at most `2 r`.
    pub(crate) fn distance(&self, p: [f64; 2]) -> f64 {
        segment_distance2(p, p, self.a, self.b).sqrt()
    }

    fn bbox(&self) -> ([f64; 2], [f64; 2]) {
        (
            [self.a[0].min(self.b[0]), self.a[1].min(self.b[1])],
            [self.a[0].max(self.b[0]), self.a[1].max(self.b[1])],
        )
    }
}

/// One-sided walls along a polyline (consecutive points); the logs belong on `side`.
pub(crate) fn polyline_walls(points: &[[f64; 2]], side: WallSide) -> Vec<Wall> {
    let mut pts: Vec<[f64; 2]> = Vec::with_capacity(points.len());
    for p in points {
        if pts.last() != Some(p) {
            pts.push(*p);
        }
    }
    let n = pts.len().saturating_sub(1);
    (0..n)
        .map(|k| Wall {
            a: pts[k],
            b: pts[k + 1],
            side,
            prev: if k > 0 { Some(pts[k - 1]) } else { None },
            cap_b: k + 1 == n,
        })
        .collect()
}

/// Bank walls from the grid's left and right bank polylines, both ordered downstream
/// (increasing i): the water is on the right of the left bank and on the left of the right
/// bank.
pub fn bank_walls(left_bank: &[[f64; 2]], right_bank: &[[f64; 2]]) -> Vec<Wall> {
    let mut w = polyline_walls(left_bank, WallSide::Right);
    w.extend(polyline_walls(right_bank, WallSide::Left));
    w
}

/// Item ids in the static grid: obstacle `k` is `k`, wall `k` is `STATIC_WALL | k`.
pub(crate) const STATIC_WALL: u32 = 0x8000_0000;

/// Whether static item `id` (obstacle `id`, or wall `id & !STATIC_WALL`) may touch an
/// element of radius `r` whose centre is anywhere within `m` of `p`: `contact` finds a touch
/// only within `r` of an obstacle ([`Obstacle::distance`] below `r`) and within `2 r` of a
/// wall (a one-sided wall pushes from behind its line down to `s = −2 r`), and the distance
/// changes by at most `m` over the disc (the per-element candidates of
/// `NeighbourList::build_statics`).
pub(crate) fn item_may_touch(
    id: u32,
    obstacles: &[Obstacle],
    walls: &[Wall],
    p: [f64; 2],
    r: f64,
    m: f64,
) -> bool {
    if id & STATIC_WALL != 0 {
        walls[(id & !STATIC_WALL) as usize].distance(p) <= 2.0 * r + m
    } else {
        obstacles[id as usize].distance(p) <= r + m
    }
}

/// A static grid of obstacles and walls: for every grid cell that an item's bounding box
/// (inflated by the contact reach) overlaps, the item's id. Built once; queried with the
/// element centre. Dense (one range per cell of the items' bounding box) when that box has
/// at most a few million cells, else hashed (open addressing, power-of-two table) so that a
/// long meandering reach costs memory only along its banks. Items of a cell are sorted by id:
/// queries return them in a fixed order.
#[derive(Clone, Debug, Default)]
pub(crate) struct StaticGrid {
    inv_cell: f64,
    dense: bool,
    /// Dense: the cell (x0, y0) at the grid corner and the grid's `nx` × `ny` cells, as
    /// floats (exact) for the query's bounds test, and `nx` for its cell index.
    corner: [f64; 2],
    extent: [f64; 2],
    nx: i64,
    /// Dense: item range of cell `(cy − y0)·nx + (cx − x0)` is `start[c]..start[c + 1]`.
    start: Vec<u32>,
    mask: usize,
    /// Hashed: (key, start, len) per slot; key u64::MAX = empty.
    slots: Vec<(u64, u32, u32)>,
    items: Vec<u32>,
    /// Coarse occupancy: blocks of `COARSE` × `COARSE` cells from cell (`cx0`, `cy0`),
    /// `cnx` blocks per row, true where some cell of the block lists an item; empty when
    /// there are too many blocks (then [`StaticGrid::may_touch_box`] always says yes).
    coarse: Vec<bool>,
    cx0: i64,
    cy0: i64,
    cx1: i64,
    cy1: i64,
    cnx: i64,
}

/// Most cells [`StaticGrid::items_in_box`] visits.
const ITEMS_BOX_CELLS: f64 = 65536.0;

/// Side of a coarse occupancy block, in cells.
const COARSE: i64 = 4;

/// Largest number of coarse blocks kept.
const MAX_COARSE_BLOCKS: i64 = 1 << 22;

/// Largest number of cells of a dense static grid.
const DENSE_STATIC_CELLS: i64 = 1 << 22;

#[inline]
fn cell_key(cx: i64, cy: i64) -> u64 {
    ((cx as u32 as u64) << 32) | (cy as u32 as u64)
}

#[inline]
fn hash_key(k: u64) -> u64 {
    // SplitMix64 finaliser
    let mut z = k.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// `floor(v) as i64` without a libm call (the default x86-64 target has no `roundsd`).
#[inline]
pub(crate) fn floor_i64(v: f64) -> i64 {
    let i = v as i64;
    if (i as f64) > v {
        i - 1
    } else {
        i
    }
}

impl StaticGrid {
    /// `reach` \[m\]: the largest element *diameter* plus a skin (a one-sided wall acts on
    /// centres up to one diameter behind it); `cell` \[m\] the grid spacing.
    pub(crate) fn build(obstacles: &[Obstacle], walls: &[Wall], reach: f64, cell: f64) -> Self {
        let inv_cell = 1.0 / cell;
        let mut pairs: Vec<(i64, i64, u32)> = Vec::new();
        let mut add = |lo: [f64; 2], hi: [f64; 2], id: u32, filter: &dyn Fn(i64, i64) -> bool| {
            let x0 = floor_i64((lo[0] - reach) * inv_cell);
            let y0 = floor_i64((lo[1] - reach) * inv_cell);
            let x1 = floor_i64((hi[0] + reach) * inv_cell);
            let y1 = floor_i64((hi[1] + reach) * inv_cell);
            for cx in x0..=x1 {
                for cy in y0..=y1 {
                    if filter(cx, cy) {
                        pairs.push((cy, cx, id));
                    }
                }
            }
        };
        for (k, o) in obstacles.iter().enumerate() {
            let (lo, hi) = o.bbox();
            add(lo, hi, k as u32, &|_, _| true);
        }
        for (k, w) in walls.iter().enumerate() {
            let (lo, hi) = w.bbox();
            // keep only cells whose centre is within reach + half a cell diagonal of the
            // segment, so a long diagonal bank does not fill its whole bounding box
            let lim = reach + 0.7072 * cell;
            add(lo, hi, STATIC_WALL | k as u32, &|cx, cy| {
                let p = [(cx as f64 + 0.5) * cell, (cy as f64 + 0.5) * cell];
                let ex = w.b[0] - w.a[0];
                let ey = w.b[1] - w.a[1];
                let t = (((p[0] - w.a[0]) * ex + (p[1] - w.a[1]) * ey) / (ex * ex + ey * ey))
                    .clamp(0.0, 1.0);
                let qx = w.a[0] + t * ex - p[0];
                let qy = w.a[1] + t * ey - p[1];
                qx * qx + qy * qy < lim * lim
            });
        }
        pairs.sort_unstable();
        pairs.dedup();
        let mut g = StaticGrid {
            inv_cell,
            ..Default::default()
        };
        if pairs.is_empty() {
            return g;
        }
        let (mut x0, mut x1, mut y0, mut y1) = (i64::MAX, i64::MIN, i64::MAX, i64::MIN);
        for &(cy, cx, _) in &pairs {
            x0 = x0.min(cx);
            x1 = x1.max(cx);
            y0 = y0.min(cy);
            y1 = y1.max(cy);
        }
        let (nx, ny) = (x1 - x0 + 1, y1 - y0 + 1);
        let (cnx, cny) = ((nx + COARSE - 1) / COARSE, (ny + COARSE - 1) / COARSE);
        if cnx.saturating_mul(cny) <= MAX_COARSE_BLOCKS {
            g.coarse = vec![false; (cnx * cny) as usize];
            for &(cy, cx, _) in &pairs {
                g.coarse[(((cy - y0) / COARSE) * cnx + (cx - x0) / COARSE) as usize] = true;
            }
            (g.cx0, g.cy0, g.cx1, g.cy1, g.cnx) = (x0, y0, x1, y1, cnx);
        }
        g.items = pairs.iter().map(|p| p.2).collect();
        if nx.saturating_mul(ny) <= DENSE_STATIC_CELLS {
            // pairs are sorted by (cy, cx, id), i.e. by dense cell index
            g.dense = true;
            g.corner = [x0 as f64, y0 as f64];
            g.extent = [nx as f64, ny as f64];
            g.nx = nx;
            let n_cells = (nx * ny) as usize;
            let mut start = vec![0u32; n_cells + 1];
            for &(cy, cx, _) in &pairs {
                start[((cy - y0) * nx + (cx - x0)) as usize + 1] += 1;
            }
            for c in 0..n_cells {
                start[c + 1] += start[c];
            }
            g.start = start;
        } else {
            let n_keys = 1 + pairs
                .windows(2)
                .filter(|w| (w[0].0, w[0].1) != (w[1].0, w[1].1))
                .count();
            let size = (2 * n_keys).next_power_of_two().max(16);
            g.mask = size - 1;
            g.slots = vec![(u64::MAX, 0u32, 0u32); size];
            let mut i = 0;
            while i < pairs.len() {
                let (cy, cx, _) = pairs[i];
                let start = i as u32;
                while i < pairs.len() && (pairs[i].0, pairs[i].1) == (cy, cx) {
                    i += 1;
                }
                let key = cell_key(cx, cy);
                let mut h = hash_key(key) as usize & g.mask;
                while g.slots[h].0 != u64::MAX {
                    h = (h + 1) & g.mask;
                }
                g.slots[h] = (key, start, i as u32 - start);
            }
        }
        g
    }

    /// Whether some item may touch an element centred in the box `lo..hi` (false only when no
    /// cell overlapping the box lists an item, so every [`StaticGrid::query`] in it would be
    /// empty).
    #[inline]
    pub(crate) fn may_touch_box(&self, lo: [f64; 2], hi: [f64; 2]) -> bool {
        if self.items.is_empty() {
            return false;
        }
        if self.coarse.is_empty()
            || !(lo[0].is_finite() && lo[1].is_finite() && hi[0].is_finite() && hi[1].is_finite())
        {
            return true;
        }
        let fx0 = floor_i64(lo[0] * self.inv_cell).max(self.cx0);
        let fy0 = floor_i64(lo[1] * self.inv_cell).max(self.cy0);
        let fx1 = floor_i64(hi[0] * self.inv_cell).min(self.cx1);
        let fy1 = floor_i64(hi[1] * self.inv_cell).min(self.cy1);
        if fx0 > fx1 || fy0 > fy1 {
            return false;
        }
        let (bx0, bx1) = ((fx0 - self.cx0) / COARSE, (fx1 - self.cx0) / COARSE);
        for by in (fy0 - self.cy0) / COARSE..=(fy1 - self.cy0) / COARSE {
            let row = (by * self.cnx) as usize;
            if self.coarse[row + bx0 as usize..=row + bx1 as usize]
                .iter()
                .any(|&b| b)
            {
                return true;
            }
        }
        false
    }

    /// Every item (obstacle or wall id) listed in a cell that overlaps the box `lo..hi`,
    /// sorted, once each, into `out` (cleared first): every item with a point in the box.
    /// False (and `out` empty) when the box is not finite or spans more than
    /// [`ITEMS_BOX_CELLS`] cells.
    pub(crate) fn items_in_box(&self, lo: [f64; 2], hi: [f64; 2], out: &mut Vec<u32>) -> bool {
        out.clear();
        if self.items.is_empty() {
            return true;
        }
        let cell = 1.0 / self.inv_cell;
        let span =
            ((hi[0] - lo[0]) * self.inv_cell + 2.0) * ((hi[1] - lo[1]) * self.inv_cell + 2.0);
        if !(span <= ITEMS_BOX_CELLS) {
            return false;
        }
        let (x0, y0) = (
            floor_i64(lo[0] * self.inv_cell),
            floor_i64(lo[1] * self.inv_cell),
        );
        let (x1, y1) = (
            floor_i64(hi[0] * self.inv_cell),
            floor_i64(hi[1] * self.inv_cell),
        );
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                out.extend_from_slice(
                    self.query([(cx as f64 + 0.5) * cell, (cy as f64 + 0.5) * cell]),
                );
            }
        }
        out.sort_unstable();
        out.dedup();
        true
    }

    /// Items (obstacle or wall ids) that may touch an element centred at `p`.
    #[inline]
    pub(crate) fn query(&self, p: [f64; 2]) -> &[u32] {
        if self.items.is_empty() {
            return &[];
        }
        if self.dense {
            // relative to the grid corner: a truncation, no floor, and one bounds test each
            let fx = p[0] * self.inv_cell - self.corner[0];
            let fy = p[1] * self.inv_cell - self.corner[1];
            if !(fx >= 0.0 && fy >= 0.0 && fx < self.extent[0] && fy < self.extent[1]) {
                return &[];
            }
            let c = (fy as i64 * self.nx + fx as i64) as usize;
            return &self.items[self.start[c] as usize..self.start[c + 1] as usize];
        }
        let cx = floor_i64(p[0] * self.inv_cell);
        let cy = floor_i64(p[1] * self.inv_cell);
        // most elements of a log near a pier or a bank are in empty blocks: the coarse
        // occupancy answers for them without hashing
        if !self.coarse.is_empty() {
            if cx < self.cx0 || cx > self.cx1 || cy < self.cy0 || cy > self.cy1 {
                return &[];
            }
            let b = (cy - self.cy0) / COARSE * self.cnx + (cx - self.cx0) / COARSE;
            if !self.coarse[b as usize] {
                return &[];
            }
        }
        let key = cell_key(cx, cy);
        let mut h = hash_key(key) as usize & self.mask;
        loop {
            let (k, start, len) = self.slots[h];
            if k == key {
                return &self.items[start as usize..(start + len) as usize];
            }
            if k == u64::MAX {
                return &[];
            }
            h = (h + 1) & self.mask;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_and_box_contacts() {
        let c = Obstacle::circle([0.0, 0.0], 1.0);
        let t = c.contact([1.05, 0.0], 0.1).unwrap();
        assert!((t.overlap - 0.05).abs() < 1e-12 && (t.n[0] + 1.0).abs() < 1e-12);
        assert!(c.contact([1.2, 0.0], 0.1).is_none());
        // box 2 x 1 rotated by 90°: spans x ∈ [-0.5, 0.5], y ∈ [-1, 1]
        let b = Obstacle::rectangle([0.0, 0.0], 2.0, 1.0, std::f64::consts::FRAC_PI_2);
        let t = b.contact([0.55, 0.0], 0.1).unwrap();
        assert!((t.overlap - 0.05).abs() < 1e-12, "{t:?}");
        assert!((t.n[0] + 1.0).abs() < 1e-12 && t.n[1].abs() < 1e-12);
        let t = b.contact([0.0, 1.05], 0.1).unwrap();
        assert!((t.overlap - 0.05).abs() < 1e-12 && (t.n[1] + 1.0).abs() < 1e-12);
        // corner
        let t = b.contact([0.55, 1.05], 0.1).unwrap();
        assert!((t.overlap - (0.1 - 0.05 * 2f64.sqrt())).abs() < 1e-12);
        // inside: nearest face is x = +0.5
        let t = b.contact([0.4, 0.0], 0.1).unwrap();
        assert!((t.overlap - 0.2).abs() < 1e-12 && (t.n[0] + 1.0).abs() < 1e-12);
        assert!(b.contains([0.4, 0.9]) && !b.contains([0.6, 0.0]));
    }

    #[test]
    fn one_sided_wall_pushes_back_a_tunnelled_element() {
        // bank along +x, water on the left (y > 0)
        let w = Wall::one_sided([0.0, 0.0], [10.0, 0.0], WallSide::Left);
        let t = w.contact([5.0, 0.05], 0.1).unwrap();
        assert!((t.overlap - 0.05).abs() < 1e-12 && (t.n[1] + 1.0).abs() < 1e-12);
        let t = w.contact([5.0, -0.05], 0.1).unwrap();
        assert!(
            (t.overlap - 0.15).abs() < 1e-12 && (t.n[1] + 1.0).abs() < 1e-12,
            "pushed towards +y"
        );
        assert!(w.contact([5.0, -0.5], 0.1).is_none());
        assert!(w.contact([-0.05, 0.05], 0.1).is_some());
        assert!(w.contact([-0.05, -0.05], 0.1).is_none());
        let two = Wall::segment([0.0, 0.0], [10.0, 0.0]);
        let t = two.contact([5.0, -0.05], 0.1).unwrap();
        assert!(
            (t.n[1] - 1.0).abs() < 1e-12,
            "two-sided pushes to the nearer side"
        );
    }

    #[test]
    fn a_polyline_vertex_pushes_once() {
        // a bank bulging into the water (convex vertex at (5, 0)), water above
        let walls = polyline_walls(&[[0.0, -1.0], [5.0, 0.0], [10.0, -1.0]], WallSide::Left);
        assert_eq!(walls.len(), 2);
        for p in [
            [5.0, 0.05],
            [4.98, 0.06],
            [5.03, 0.05],
            [2.0, -0.55],
            [9.0, -0.75],
        ] {
            let touches: Vec<Touch> = walls.iter().filter_map(|w| w.contact(p, 0.1)).collect();
            assert_eq!(touches.len(), 1, "at {p:?}: {touches:?}");
        }
        // a corner (concave vertex): two walls push
        let corner = polyline_walls(&[[0.0, 1.0], [0.0, 0.0], [1.0, 0.0]], WallSide::Right);
        let n = corner
            .iter()
            .filter(|w| w.contact([0.05, 0.05], 0.1).is_some())
            .count();
        assert_eq!(n, 2);
    }

    #[test]
    fn coarse_occupancy_never_hides_an_item() {
        let obstacles = vec![
            Obstacle::circle([3.0, 4.0], 0.5),
            Obstacle::rectangle([-20.0, 7.0], 2.0, 0.5, 0.3),
        ];
        let walls = polyline_walls(&[[-30.0, -5.0], [10.0, -5.0], [30.0, 10.0]], WallSide::Left);
        let g = StaticGrid::build(&obstacles, &walls, 0.22, 0.4);
        let mut rnd = crate::test_util::xorshift(5);
        let mut skipped = 0;
        for _ in 0..20_000 {
            let lo = [-40.0 + 80.0 * rnd(), -20.0 + 40.0 * rnd()];
            let hi = [lo[0] + 6.0 * rnd(), lo[1] + 6.0 * rnd()];
            if !g.may_touch_box(lo, hi) {
                skipped += 1;
                for _ in 0..20 {
                    let p = [
                        lo[0] + (hi[0] - lo[0]) * rnd(),
                        lo[1] + (hi[1] - lo[1]) * rnd(),
                    ];
                    assert!(
                        g.query(p).is_empty(),
                        "box {lo:?}..{hi:?} said empty but {p:?} lists items"
                    );
                }
            }
        }
        assert!(
            skipped > 5000,
            "the coarse grid should skip most boxes ({skipped})"
        );
    }

    #[test]
    fn static_grid_finds_every_touching_item() {
        let obstacles = vec![
            Obstacle::circle([3.0, 3.0], 0.5),
            Obstacle::rectangle([8.0, 2.0], 3.0, 1.0, 0.7),
        ];
        let walls = bank_walls(
            &[[0.0, 0.0], [5.0, 1.0], [12.0, 0.0]],
            &[[0.0, 6.0], [12.0, 7.0]],
        );
        let g = StaticGrid::build(&obstacles, &walls, 0.2 * 1.01, 0.4);
        assert!(g.dense);
        // a far-away tree makes the bounding box huge: hashed mode, same answers
        let mut far = obstacles.clone();
        far.push(Obstacle::circle([1.0e5, -1.0e5], 1.0));
        let h = StaticGrid::build(&far, &walls, 0.2 * 1.01, 0.4);
        assert!(!h.dense);
        let mut next = crate::test_util::lcg(12345);
        for _ in 0..20000 {
            let p = [next() * 14.0 - 1.0, next() * 9.0 - 1.0];
            let found = g.query(p);
            assert_eq!(found, h.query(p));
            for (k, o) in obstacles.iter().enumerate() {
                if o.contact(p, 0.1).is_some() {
                    assert!(found.contains(&(k as u32)), "obstacle {k} missed at {p:?}");
                }
            }
            for (k, w) in walls.iter().enumerate() {
                if w.contact(p, 0.1).is_some() {
                    assert!(
                        found.contains(&(STATIC_WALL | k as u32)),
                        "wall {k} missed at {p:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn segment_distance_cases() {
        // crossing
        assert_eq!(
            segment_distance2([0.0, 0.0], [2.0, 2.0], [0.0, 2.0], [2.0, 0.0]),
            0.0
        );
        // parallel, 1 apart
        let d = segment_distance2([0.0, 0.0], [2.0, 0.0], [0.5, 1.0], [1.5, 1.0]);
        assert!((d - 1.0).abs() < 1e-15, "{d}");
        // end to end, collinear, 3 apart
        let d = segment_distance2([0.0, 0.0], [1.0, 0.0], [4.0, 0.0], [5.0, 0.0]);
        assert!((d - 9.0).abs() < 1e-12, "{d}");
        // T: end of one 0.5 from the middle of the other
        let d = segment_distance2([0.0, 0.0], [2.0, 0.0], [1.0, 0.5], [1.0, 3.0]);
        assert!((d - 0.25).abs() < 1e-15, "{d}");
        // a point
        let d = segment_distance2([0.0, 0.0], [0.0, 0.0], [3.0, -1.0], [3.0, 1.0]);
        assert!((d - 9.0).abs() < 1e-12, "{d}");
    }

    #[test]
    fn segment_distance_to_obstacles() {
        let c = Obstacle::circle([0.0, 0.0], 1.0);
        // beside, across, and with an end inside
        assert!((c.segment_distance([-5.0, 3.0], [5.0, 3.0]) - 2.0).abs() < 1e-12);
        assert_eq!(c.segment_distance([-5.0, 0.5], [5.0, 0.5]), 0.0);
        assert_eq!(c.segment_distance([0.2, 0.2], [0.3, 0.3]), 0.0);
        // box 4 x 2 turned by 90°: x ∈ [-1, 1], y ∈ [-2, 2]
        let b = Obstacle::rectangle([0.0, 0.0], 4.0, 2.0, std::f64::consts::FRAC_PI_2);
        let d = b.segment_distance([3.0, -1.0], [3.0, 1.0]);
        assert!((d - 2.0).abs() < 1e-12, "{d}");
        // towards a corner: from (2, 3) the corner (1, 2) is √2 away
        let d = b.segment_distance([2.0, 3.0], [4.0, 5.0]);
        assert!((d - 2f64.sqrt()).abs() < 1e-12, "{d}");
        // through the box without an end inside, and wholly inside
        assert_eq!(b.segment_distance([-3.0, 0.0], [3.0, 0.0]), 0.0);
        assert_eq!(b.segment_distance([-0.5, 0.0], [0.5, 0.0]), 0.0);
    }

    #[test]
    fn items_in_box_lists_every_item_with_a_point_in_the_box() {
        let obstacles = vec![
            Obstacle::circle([0.0, 0.0], 0.5),
            Obstacle::rectangle([10.0, 0.0], 2.0, 0.5, 0.0),
        ];
        let walls = polyline_walls(&[[-20.0, -5.0], [20.0, -5.0]], WallSide::Left);
        let g = StaticGrid::build(&obstacles, &walls, 0.22, 0.4);
        let mut out = vec![];
        assert!(g.items_in_box([-1.0, -1.0], [1.0, 1.0], &mut out));
        assert_eq!(out, vec![0]);
        assert!(g.items_in_box([-1.0, -6.0], [11.0, 1.0], &mut out));
        assert_eq!(out, vec![0, 1, STATIC_WALL]);
        assert!(g.items_in_box([3.0, -3.0], [6.0, 3.0], &mut out));
        assert!(out.is_empty(), "{out:?}");
        // a box too large to visit says so
        assert!(!g.items_in_box([-1e6, -1e6], [1e6, 1e6], &mut out));
        assert!(!g.items_in_box([0.0, 0.0], [f64::NAN, 1.0], &mut out));
    }
}
