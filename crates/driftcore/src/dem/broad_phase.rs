//! Contact detection: a uniform cell list rebuilt by a counting sort, and from it a Verlet
//! neighbour list with a skin that serves many sub-steps.
//!
//! **Cell list.** Bins are squares of side `h ≥ d_max + skin` (the largest contact range
//! between two elements plus the list skin), so every element within reach of an element
//! lies in the 3 × 3 cells around it. Cells are
//! numbered row-major over the bounding box of the active elements, `c = cy · nx + cx`.
//! When that box has at most ~16 cells per element the bins are those cells (*dense*); the
//! three cells of a row are then one contiguous run of the sorted array and a neighbour
//! search reads three runs. When the elements are spread over a large area (a long
//! meandering reach) the cell number is *folded* into a table of about four times the number of
//! elements, `bin = c mod m`: rows stay contiguous (so the sorted order stays spatial and
//! a row is still one run, or two where it wraps), unrelated cells may share a bin (the
//! distance test filters them), and `m` is chosen so that the three rows of a query never
//! share a bin (`nx mod m` and `2 nx mod m` are kept away from 0), so no bin is read twice.
//!
//! Build: keys in parallel; histogram, prefix sum and scatter sequentially in element order,
//! so each bin lists its elements by increasing index; then the sorted coordinates, radii and
//! log ids are gathered (SoA) in parallel.
//!
//! **Neighbour list** ([`NeighbourList`]). For each element, the elements of other logs whose
//! centres are closer than `r_i + r_j + skin`, in the cell list's candidate order, as half
//! lists: a pair is kept by its lower element index, with the tangential spring of the
//! contact (eq. 5, so the history is read in place) and the pair's force of the sub-step;
//! the higher element keeps the pair's index. The list stays valid while no two elements
//! have closed by more than `skin` since it was built: the sub-steps rebuild it once the
//! listed logs may have moved `skin / 2` against one another (`pipeline::list_spread`; logs
//! drifting alike do not age it), and after anything that moves elements outside the
//! sub-step's update (new logs, a log leaving, the dry-cell rule). The static candidates
//! (below) age by each element's own moves instead: the sub-steps add up the largest
//! displacement of each step in `moved` and list them again when it passes `skin / 2`. A
//! settled jam almost never rebuilds. Rebuild: count per element (parallel), prefix sum, fill
//! (parallel over fixed blocks of elements), springs carried over from the old list, then
//! the mirrors.
//!
//! **Static candidates.** Each rebuild also lists, for every listed element, the obstacles
//! and walls of the static grid that may touch it before the next rebuild (within `2 r + skin`
//! of a wall, `r + skin` of an obstacle: twice what it may move meanwhile), in increasing id
//! as a grid query returns them, so the contact passes read that short list instead of a grid
//! query per element and sub-step, and find the same contacts in the same order.
//!
//! The candidate order of an element, and so the order of its force sum, is a function of
//! the positions only — never of the number of threads — which is what makes the force sums
//! bitwise reproducible. All buffers are kept between sub-steps.
use super::obstacles::{floor_i64, item_may_touch, Obstacle, StaticGrid, Wall};
use super::schedule::{fill_blocks, fold_elements, for_each_element, gather_elements, scan_blocks};

/// Bounding box of the active elements and their number (min/max: order-independent, so a
/// parallel reduction is deterministic).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Bbox {
    pub lo: [f64; 2],
    pub hi: [f64; 2],
    pub n: usize,
}

impl Bbox {
    pub(crate) fn empty() -> Self {
        Bbox {
            lo: [f64::INFINITY; 2],
            hi: [f64::NEG_INFINITY; 2],
            n: 0,
        }
    }
    #[inline]
    pub(crate) fn with(self, x: f64, y: f64) -> Self {
        Bbox {
            lo: [self.lo[0].min(x), self.lo[1].min(y)],
            hi: [self.hi[0].max(x), self.hi[1].max(y)],
            n: self.n + 1,
        }
    }
    pub(crate) fn merge(a: Self, b: Self) -> Self {
        Bbox {
            lo: [a.lo[0].min(b.lo[0]), a.lo[1].min(b.lo[1])],
            hi: [a.hi[0].max(b.hi[0]), a.hi[1].max(b.hi[1])],
            n: a.n + b.n,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    Dense,
    Hashed,
}

/// The cell list. `sorted[k]` is the element index at sorted position `k`; `sx`, `sy`, `sr`,
/// `slog` are its coordinates, radius and log id.
#[derive(Clone, Debug)]
pub(crate) struct CellList {
    inv_h: f64,
    x0: f64,
    y0: f64,
    nx: i64,
    ny: i64,
    mode: Mode,
    /// Folded mode: the table size m.
    modulus: u64,
    n_bins: usize,
    keys: Vec<u32>,
    start: Vec<u32>,
    pub(crate) sorted: Vec<u32>,
    pub(crate) sx: Vec<f64>,
    pub(crate) sy: Vec<f64>,
    pub(crate) sr: Vec<f64>,
    pub(crate) slog: Vec<u32>,
}

const INACTIVE: u32 = u32::MAX;

impl CellList {
    /// A cell list with bins of side `h` \[m\].
    pub(crate) fn new(h: f64) -> Self {
        CellList {
            inv_h: 1.0 / h,
            x0: 0.0,
            y0: 0.0,
            nx: 1,
            ny: 1,
            mode: Mode::Dense,
            modulus: 0,
            n_bins: 1,
            keys: Vec::new(),
            start: Vec::new(),
            sorted: Vec::new(),
            sx: Vec::new(),
            sy: Vec::new(),
            sr: Vec::new(),
            slog: Vec::new(),
        }
    }

    /// Rebuilds from element positions: `pos(e)` gives (x, y, radius, log id) of an active
    /// element, `None` for an inactive one. `bbox`, when known (from the previous sub-step's
    /// position update), must contain every active element; otherwise it is computed.
    pub(crate) fn build<P>(&mut self, n: usize, bbox: Option<Bbox>, pos: P)
    where
        P: Fn(usize) -> Option<(f64, f64, f64, u32)> + Sync,
    {
        let bb = match bbox {
            Some(b) => b,
            None => fold_elements(
                n,
                Bbox::empty,
                |a, e| match pos(e) {
                    Some((x, y, _, _)) => a.with(x, y),
                    None => a,
                },
                Bbox::merge,
            ),
        };
        self.keys.resize(n, INACTIVE);
        if bb.n == 0 {
            self.mode = Mode::Dense;
            self.nx = 1;
            self.ny = 1;
            self.n_bins = 1;
            self.start.clear();
            self.start.resize(3, 0);
            self.sorted.clear();
            self.sx.clear();
            self.sy.clear();
            self.sr.clear();
            self.slog.clear();
            self.keys.iter_mut().for_each(|k| *k = INACTIVE);
            return;
        }
        self.x0 = bb.lo[0];
        self.y0 = bb.lo[1];
        let nx = (((bb.hi[0] - bb.lo[0]) * self.inv_h) as i64 + 1).max(1);
        let ny = (((bb.hi[1] - bb.lo[1]) * self.inv_h) as i64 + 1).max(1);
        let dense_bins = (nx as f64) * (ny as f64);
        self.nx = nx;
        self.ny = ny;
        // Dense costs a clear and a prefix sum over its bins per build, the folded table (4
        // bins an element) a remainder per key and unrelated elements sharing bins: dense up
        // to as many bins as the folded table has. (Up to 16 an element plus 65 536 was
        // dearer: a jam with logs arriving from upstream spent 3.54e8 instructions a simulated
        // second in its cell-list builds against 2.79e8, callgrind.) The lists are the same
        // either way.
        if dense_bins <= (4 * bb.n + 1024) as f64 {
            self.mode = Mode::Dense;
            self.n_bins = (nx * ny) as usize;
        } else {
            self.mode = Mode::Hashed;
            let mut m = (4 * bb.n).max(1024) as i64 + 1;
            let near_zero = |v: i64, m: i64| v <= 2 || v >= m - 2;
            while near_zero(nx % m, m) || near_zero((2 * nx) % m, m) {
                m += 1;
            }
            self.modulus = m as u64;
            self.n_bins = m as usize;
        }
        // keys (positions are ≥ the box corner, so truncation is the floor)
        let (x0, y0, inv_h, mode, nxx, modulus) = (
            self.x0,
            self.y0,
            self.inv_h,
            self.mode,
            self.nx,
            self.modulus,
        );
        for_each_element(&mut self.keys, |e, k| {
            *k = match pos(e) {
                Some((x, y, _, _)) => {
                    let cx = (((x - x0) * inv_h) as i64).min(nxx - 1);
                    let cy = (((y - y0) * inv_h) as i64).min(ny - 1);
                    match mode {
                        Mode::Dense => (cy * nxx + cx) as u32,
                        Mode::Hashed => ((cy * nxx + cx) as u64 % modulus) as u32,
                    }
                }
                None => INACTIVE,
            }
        });
        // counting sort, sequential and in element order. Counts go to start[b + 2]; after
        // the prefix sum start[b + 1] is where bin b begins, and the scatter advances it to
        // where bin b ends = where bin b + 1 begins, so that finally bin b is
        // start[b]..start[b + 1].
        self.start.clear();
        self.start.resize(self.n_bins + 2, 0);
        let mut n_act = 0usize;
        for &k in &self.keys {
            if k != INACTIVE {
                self.start[k as usize + 2] += 1;
                n_act += 1;
            }
        }
        for b in 2..self.n_bins + 2 {
            self.start[b] += self.start[b - 1];
        }
        self.sorted.resize(n_act, 0);
        {
            let (start, sorted) = (&mut self.start, &mut self.sorted);
            for (e, &k) in self.keys.iter().enumerate() {
                if k != INACTIVE {
                    let c = &mut start[k as usize + 1];
                    sorted[*c as usize] = e as u32;
                    *c += 1;
                }
            }
        }
        self.sx.resize(n_act, 0.0);
        self.sy.resize(n_act, 0.0);
        self.sr.resize(n_act, 0.0);
        self.slog.resize(n_act, 0);
        let sorted = &self.sorted;
        gather_elements(
            (
                &mut self.sx[..],
                &mut self.sy[..],
                &mut self.sr[..],
                &mut self.slog[..],
            ),
            |k| pos(sorted[k] as usize).expect("active element"),
        );
    }

    /// The runs `start..end` of sorted positions whose bins neighbour the point (x, y), in a
    /// fixed order (rows bottom to top, bins left to right, elements by index). At most six
    /// runs: three rows, each one run (two where a folded row wraps).
    #[inline]
    pub(crate) fn candidate_runs(&self, x: f64, y: f64) -> Runs {
        let mut out = Runs {
            run: [(0, 0); 6],
            n: 0,
        };
        if self.sorted.is_empty() {
            return out;
        }
        let cx = floor_i64((x - self.x0) * self.inv_h);
        let cy = floor_i64((y - self.y0) * self.inv_h);
        let c0 = (cx - 1).max(0);
        let c1 = (cx + 1).min(self.nx - 1);
        if c0 > c1 {
            return out;
        }
        let (r0, r1) = ((cy - 1).max(0), (cy + 1).min(self.ny - 1));
        match self.mode {
            Mode::Dense => {
                for row in r0..=r1 {
                    let b0 = (row * self.nx + c0) as usize;
                    let b1 = (row * self.nx + c1) as usize + 1;
                    out.run[out.n] = (self.start[b0], self.start[b1]);
                    out.n += 1;
                }
            }
            Mode::Hashed => {
                let m = self.modulus as i64;
                let len = c1 - c0 + 1;
                let step = self.nx % m;
                let mut b0 = (r0 * self.nx + c0) % m;
                for _row in r0..=r1 {
                    let b1 = b0 + len;
                    if b1 <= m {
                        out.run[out.n] = (self.start[b0 as usize], self.start[b1 as usize]);
                        out.n += 1;
                    } else {
                        out.run[out.n] = (self.start[b0 as usize], self.start[m as usize]);
                        out.run[out.n + 1] = (self.start[0], self.start[(b1 - m) as usize]);
                        out.n += 2;
                    }
                    b0 += step;
                    if b0 >= m {
                        b0 -= m;
                    }
                }
            }
        }
        out
    }

    /// Calls `f(k)` for every sorted position of [`CellList::candidate_runs`], in order.
    #[cfg(test)]
    pub(crate) fn for_each_candidate(&self, x: f64, y: f64, mut f: impl FnMut(usize)) {
        let runs = self.candidate_runs(x, y);
        for &(a, b) in &runs.run[..runs.n] {
            for k in a as usize..b as usize {
                f(k);
            }
        }
    }
}

/// Runs of candidate sorted positions (see [`CellList::candidate_runs`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Runs {
    pub run: [(u32, u32); 6],
    pub n: usize,
}

/// A listed pair (i, j), i < j, kept in i's list: the partner `j`, its log (with
/// [`TOUCHING`] set while the two are in contact) and the tangential spring e_s \[N\] of the
/// contact seen from i (0 when not in contact). The pair's contact force is kept apart
/// (`NeighbourList::force`), the only part the force sums read.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Pair {
    pub spring: f64,
    pub j: u32,
    pub log: u32,
}

/// Flag in [`Pair::log`]: the pair was in contact at the last sub-step.
pub(crate) const TOUCHING: u32 = 1 << 31;

/// Verlet neighbour list (module docs), as half lists: each pair within reach is listed
/// once, by its lower element index (`own`, CSR `own_start`), and its higher element keeps the
/// pair's index in `own` (`mirror`, CSR `mirror_start`). The contact law is then evaluated
/// once per pair, and each element sums the forces of its own pairs then of its mirrored ones,
/// in list order.
#[derive(Clone, Debug)]
pub(crate) struct NeighbourList {
    /// Skin \[m\]: pairs closer than the sum of their radii plus this are listed.
    pub skin: f64,
    /// CSR offsets into `own`, one more than the number of elements.
    pub own_start: Vec<u32>,
    /// Pairs, by lower element; one spare pair at the end.
    pub own: Vec<Pair>,
    /// Contact force \[N\] of each pair on its lower element in the current sub-step (the
    /// higher one gets exactly −f); the spare entry at the end stays zero.
    pub force: Vec<[f64; 2]>,
    /// √m* of each touching pair's damping in the current sub-step, 0 when open (read by
    /// the implicit contact damping, `pipeline`); the spare entry at the end stays zero.
    pub damp: Vec<f64>,
    /// CSR offsets into `mirror`.
    pub mirror_start: Vec<u32>,
    /// Index in `own` of each pair listed by the partner.
    pub mirror: Vec<u32>,
    /// The lower element of each pair in `own` and its log, `[i, log_i]` (the pair pass walks
    /// the pairs as one flat array instead of element by element).
    pub owner: Vec<[u32; 2]>,
    old_start: Vec<u32>,
    old_own: Vec<Pair>,
    old_mirror_start: Vec<u32>,
    old_mirror: Vec<u32>,
    old_owner: Vec<[u32; 2]>,
    /// Per log: asleep at the last build and not woken since (a sleeping log does not move:
    /// its pairs with other such logs are those of that build; [`NeighbourList::build`]).
    pub asleep_at_build: Vec<bool>,
    /// Scratch of the rebuild's scan, one per block of [`SCAN_BLOCK`] elements.
    blocks: Vec<BlockScan>,
    /// For each pair, the end of the run of consecutive pairs from it whose two logs both
    /// sleep (its own index when its logs do not both sleep; one entry more than the pairs):
    /// the pair pass skips such a run in one step ([`NeighbourList::mark_held`]).
    pub held_end: Vec<u32>,
    /// For each pair of such a run, how many pairs from it to the run's end touch (0 for the
    /// others; one entry more than the pairs): the contacts a skipped part of a run holds.
    pub held_touching: Vec<u32>,
    /// Set when `held_end` may be out of date (a rebuild, a log falling asleep or waking).
    pub held_stale: bool,
    /// CSR offsets into `static_items`, one more than the number of elements (after
    /// [`NeighbourList::build_statics`]).
    pub static_start: Vec<u32>,
    /// For each element of the list, the static-grid ids (obstacles and walls) that may touch
    /// it before the next rebuild, in increasing id: the order a grid query gives them.
    pub static_items: Vec<u32>,
    /// For each element of the list: it lists no pair, mirrors none and has no static
    /// candidate, so that its contact sum is of nothing until
    /// [`NeighbourList::build_statics`] runs again (at each rebuild and between them).
    pub lone: Vec<bool>,
    static_scratch: Vec<u32>,
    /// Upper bound of the distance any element has moved since the static candidates were
    /// listed ([`NeighbourList::build_statics`] starts it at 0; [`NeighbourList::statics_aged`])
    /// \[m\].
    pub moved: f64,
    /// Set when elements were added, removed or moved outside the sub-step update.
    pub stale: bool,
}

/// Elements per block of the rebuild's scan (fixed: the blocks are a function of the
/// element count only). Small enough that two threads share a scan whose listed elements are
/// a few of the logs (1024: the rebuilds' share of `meander_bar_trees`' DEM on 2 threads
/// 0.338 and 0.347 of the bodies' against 0.320 and 0.314 with 256, with `MIN_LEN` and
/// `FILL_BLOCK` 2048 and 1024 against 512 and 256; the coupled bench, 240 s, two rounds).
const SCAN_BLOCK: usize = 256;

/// What the rebuild's scan found for a block of elements, element by element in candidate
/// order: the higher partners (with their logs) and the lower ones.
#[derive(Clone, Debug, Default)]
struct BlockScan {
    own: Vec<[u32; 2]>,
    mirror: Vec<u32>,
}

impl NeighbourList {
    pub(crate) fn new(skin: f64) -> Self {
        NeighbourList {
            skin,
            own_start: vec![0],
            own: vec![Pair::default()],
            force: vec![[0.0, 0.0]],
            damp: vec![0.0],
            mirror_start: vec![0],
            mirror: Vec::new(),
            owner: Vec::new(),
            old_start: Vec::new(),
            old_own: Vec::new(),
            old_mirror_start: Vec::new(),
            old_mirror: Vec::new(),
            old_owner: Vec::new(),
            asleep_at_build: Vec::new(),
            blocks: Vec::new(),
            held_end: Vec::new(),
            held_touching: Vec::new(),
            held_stale: true,
            static_start: vec![0],
            static_items: Vec::new(),
            lone: Vec::new(),
            static_scratch: Vec::new(),
            moved: 0.0,
            stale: true,
        }
    }

    /// Recomputes `held_end` and `held_touching` from `asleep(log)`, and sets the force and
    /// dashpot of each held pair (both its logs asleep) to zero: the pair pass does not
    /// evaluate a held pair, so its spring and contact flag stay as they were when its logs
    /// fell asleep, and its force, which acts on sleeping logs only (they do not move), stays
    /// zero, so that what they book as held (`pipeline`) is a function of the state alone.
    pub(crate) fn mark_held(&mut self, asleep: impl Fn(usize) -> bool) {
        let n = self.own.len() - 1;
        self.held_end.clear();
        self.held_end.resize(n + 1, n as u32);
        self.held_touching.clear();
        self.held_touching.resize(n + 1, 0);
        for k in (0..n).rev() {
            let held =
                asleep(self.owner[k][1] as usize) && asleep((self.own[k].log & !TOUCHING) as usize);
            if held {
                self.held_end[k] = self.held_end[k + 1];
                self.held_touching[k] =
                    self.held_touching[k + 1] + (self.own[k].log & TOUCHING != 0) as u32;
                self.force[k] = [0.0, 0.0];
                self.damp[k] = 0.0;
            } else {
                self.held_end[k] = k as u32;
            }
        }
        self.held_stale = false;
    }

    /// Whether the list may miss a contact now, with the listed elements moved by at most
    /// `spread` against one another since the build (`pipeline::list_spread`) \[m\].
    #[inline]
    pub(crate) fn needs_rebuild(&self, n_elements: usize, spread: f64) -> bool {
        self.stale || 2.0 * spread > self.skin || self.own_start.len() != n_elements + 1
    }

    /// Whether the static candidates may miss a pier, tree or bank now: an element may
    /// have moved half the skin since they were listed.
    #[inline]
    pub(crate) fn statics_aged(&self) -> bool {
        2.0 * self.moved > self.skin
    }

    /// Pairs listed by element `e` (its partners have higher indices).
    #[inline]
    pub(crate) fn own_of(&self, e: usize) -> &[Pair] {
        &self.own[self.own_start[e] as usize..self.own_start[e + 1] as usize]
    }

    /// The static candidates of the elements `pos(e)` places (as for [`CellList::build`];
    /// the others get none): the items of `grid` that [`item_may_touch`] an element anywhere
    /// within `skin` of its position, twice the distance it may move before they are listed
    /// again ([`NeighbourList::statics_aged`]; `moved` starts at 0 here). Every obstacle or
    /// wall a grid query at its position during that time finds touching is listed, in the
    /// query's order (increasing id), so a sub-step reading these lists sums the same
    /// contacts in the same order as one querying the grid.
    pub(crate) fn build_statics<P>(
        &mut self,
        n: usize,
        grid: &StaticGrid,
        obstacles: &[Obstacle],
        walls: &[Wall],
        pos: P,
    ) where
        P: Fn(usize) -> Option<(f64, f64, f64, u32)>,
    {
        let m = self.skin;
        self.moved = 0.0;
        self.static_start.clear();
        self.static_start.push(0);
        self.static_items.clear();
        self.lone.clear();
        let lists = self.own_start.len() == n + 1 && self.mirror_start.len() == n + 1;
        for e in 0..n {
            let before = self.static_items.len();
            if let Some((x, y, r, _)) = pos(e) {
                let (lo, hi) = ([x - m, y - m], [x + m, y + m]);
                if grid.may_touch_box(lo, hi) && grid.items_in_box(lo, hi, &mut self.static_scratch)
                {
                    let near = |&&id: &&u32| item_may_touch(id, obstacles, walls, [x, y], r, m);
                    self.static_items
                        .extend(self.static_scratch.iter().filter(near));
                }
            }
            self.static_start.push(self.static_items.len() as u32);
            let (o, m) = (&self.own_start, &self.mirror_start);
            self.lone.push(
                lists && o[e] == o[e + 1] && m[e] == m[e + 1] && self.static_items.len() == before,
            );
        }
    }

    /// Rebuilds from a freshly built cell list; `pos(e)` as for [`CellList::build`]. The
    /// springs of pairs already listed are kept. With `frozen = (awake, frozen)`:
    /// `frozen[log]` marks the logs asleep now and at the last build of this list (of the
    /// same `n` elements), and `awake` is a cell list of the other elements alone. A frozen
    /// element's pairs with frozen partners are then those of the last build (neither moved)
    /// and its scan runs over `awake` only; every other element scans `cells` as without.
    /// The pairs are the same either way, and so is every list of a non-frozen element
    /// (its scan); a frozen element lists its old pairs first.
    pub(crate) fn build<P>(
        &mut self,
        cells: &CellList,
        n: usize,
        pos: P,
        frozen: Option<(&CellList, &[bool])>,
    ) where
        P: Fn(usize) -> Option<(f64, f64, f64, u32)> + Sync,
    {
        std::mem::swap(&mut self.own_start, &mut self.old_start);
        std::mem::swap(&mut self.own, &mut self.old_own);
        std::mem::swap(&mut self.mirror_start, &mut self.old_mirror_start);
        std::mem::swap(&mut self.mirror, &mut self.old_mirror);
        std::mem::swap(&mut self.owner, &mut self.old_owner);
        let frozen = frozen.filter(|_| self.old_start.len() == n + 1);
        let (old_start, old_own) = (&self.old_start, &self.old_own);
        let (old_mirror_start, old_mirror, old_owner) =
            (&self.old_mirror_start, &self.old_mirror, &self.old_owner);
        let skin = self.skin;
        // one scan per element: its candidates within reach, in the cell list's order (a
        // symmetric relation: the squared distance and the reach are the same numbers from
        // both sides), the higher ones (its own pairs, with their logs) and the lower ones
        // (the pairs it mirrors) into its block's scratch, their counts into the CSR starts
        self.own_start.clear();
        self.own_start.resize(n + 1, 0);
        self.mirror_start.clear();
        self.mirror_start.resize(n + 1, 0);
        self.blocks
            .resize_with(n.div_ceil(SCAN_BLOCK), BlockScan::default);
        scan_blocks(
            SCAN_BLOCK,
            &mut self.own_start[1..],
            &mut self.mirror_start[1..],
            &mut self.blocks,
            |e0, n_own, n_mir, blk: &mut BlockScan| {
                blk.own.clear();
                blk.mirror.clear();
                for (i, (c_own, c_mir)) in n_own.iter_mut().zip(n_mir.iter_mut()).enumerate() {
                    let e = e0 + i;
                    let (a, b) = (blk.own.len(), blk.mirror.len());
                    if let Some((x, y, r, log)) = pos(e) {
                        let mut list = cells;
                        if let Some((awake, fz)) = frozen {
                            if fz[log as usize] {
                                // the pairs with frozen partners of the last build
                                let old =
                                    &old_own[old_start[e] as usize..old_start[e + 1] as usize];
                                for p in old {
                                    let lj = p.log & !TOUCHING;
                                    if fz[lj as usize] {
                                        blk.own.push([p.j, lj]);
                                    }
                                }
                                let (a, b) = (
                                    old_mirror_start[e] as usize,
                                    old_mirror_start[e + 1] as usize,
                                );
                                for &q in &old_mirror[a..b] {
                                    if let Some(&[i, li]) = old_owner.get(q as usize) {
                                        if fz[li as usize] {
                                            blk.mirror.push(i);
                                        }
                                    }
                                }
                                list = awake;
                            }
                        }
                        let runs = list.candidate_runs(x, y);
                        for &(ra, rb) in &runs.run[..runs.n] {
                            for k in ra as usize..rb as usize {
                                let dx = list.sx[k] - x;
                                let dy = list.sy[k] - y;
                                let reach = r + list.sr[k] + skin;
                                if dx * dx + dy * dy < reach * reach && list.slog[k] != log {
                                    let j = list.sorted[k];
                                    if j as usize > e {
                                        blk.own.push([j, list.slog[k]]);
                                    } else {
                                        blk.mirror.push(j);
                                    }
                                }
                            }
                        }
                    }
                    *c_own = (blk.own.len() - a) as u32;
                    *c_mir = (blk.mirror.len() - b) as u32;
                }
            },
        );
        for e in 0..n {
            self.own_start[e + 1] += self.own_start[e];
            self.mirror_start[e + 1] += self.mirror_start[e];
        }
        let n_own = self.own_start[n] as usize;
        self.own.clear();
        self.own.resize(n_own + 1, Pair::default());
        // the spare force at the end stays zero: a mirror that found no pair points to it
        self.force.clear();
        self.force.resize(n_own + 1, [0.0, 0.0]);
        self.damp.clear();
        self.damp.resize(n_own + 1, 0.0);
        self.mirror.clear();
        self.mirror
            .resize(self.mirror_start[n] as usize, n_own as u32);
        // the pairs of element e in its block's scratch
        let blocks = &self.blocks;
        let of_block = |start: &[u32], e: usize| {
            let b = e / SCAN_BLOCK;
            let at = (start[e] - start[b * SCAN_BLOCK]) as usize;
            (b, at..at + (start[e + 1] - start[e]) as usize)
        };
        let (old_start, old_own, own_start) = (&self.old_start, &self.old_own, &self.own_start);
        let fill_own = |e: usize, out: &mut [Pair]| {
            let old: &[Pair] = if e + 1 < old_start.len() {
                &old_own[old_start[e] as usize..old_start[e + 1] as usize]
            } else {
                &[]
            };
            let (b, r) = of_block(own_start, e);
            for (o, &[j, log]) in out.iter_mut().zip(&blocks[b].own[r]) {
                *o = match old.iter().find(|o| o.j == j) {
                    Some(o) => Pair {
                        spring: o.spring,
                        j,
                        log: log | (o.log & TOUCHING),
                    },
                    None => Pair {
                        spring: 0.0,
                        j,
                        log,
                    },
                };
            }
        };
        fill_blocks(0, n, 0, &mut self.own[..n_own], &self.own_start, &fill_own);
        let (own_start, own, mirror_start) = (&self.own_start, &self.own, &self.mirror_start);
        let fill_mirror = |e: usize, out: &mut [u32]| {
            let (b, r) = of_block(mirror_start, e);
            for (o, &j) in out.iter_mut().zip(&blocks[b].mirror[r]) {
                let (a, b) = (
                    own_start[j as usize] as usize,
                    own_start[j as usize + 1] as usize,
                );
                if let Some(k) = own[a..b].iter().position(|p| p.j as usize == e) {
                    *o = (a + k) as u32;
                }
            }
        };
        fill_blocks(0, n, 0, &mut self.mirror, &self.mirror_start, &fill_mirror);
        self.owner.clear();
        self.owner.resize(n_own, [0, 0]);
        for e in 0..n {
            let (a, b) = (self.own_start[e] as usize, self.own_start[e + 1] as usize);
            if a < b {
                let log = pos(e).map_or(0, |p| p.3);
                self.owner[a..b].fill([e as u32, log]);
            }
        }
        self.stale = false;
        self.held_stale = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The touching items of a grid query at `p`, in the query's order.
    fn touching(
        items: &[u32],
        obstacles: &[Obstacle],
        walls: &[Wall],
        p: [f64; 2],
        r: f64,
    ) -> Vec<u32> {
        use crate::dem::obstacles::STATIC_WALL;
        items
            .iter()
            .copied()
            .filter(|&id| {
                if id & STATIC_WALL != 0 {
                    walls[(id & !STATIC_WALL) as usize].contact(p, r).is_some()
                } else {
                    obstacles[id as usize].contact(p, r).is_some()
                }
            })
            .collect()
    }

    #[test]
    fn static_lists_hold_every_item_a_query_finds_touching_until_the_rebuild() {
        use crate::dem::obstacles::bank_walls;
        let obstacles = vec![
            Obstacle::circle([3.0, 3.0], 0.5),
            Obstacle::rectangle([8.0, 2.0], 3.0, 1.0, 0.7),
            Obstacle::circle([8.5, 2.2], 0.15),
        ];
        let walls = bank_walls(
            &[[0.0, 0.0], [5.0, 1.0], [12.0, 0.0]],
            &[[0.0, 6.0], [12.0, 7.0]],
        );
        let (r, skin) = (0.1, 0.04);
        let grid = StaticGrid::build(&obstacles, &walls, 2.0 * r + skin, 4.0 * r);
        let mut next = crate::test_util::lcg(777);
        // elements of 3 per log, every fifth log left out of the list (free)
        let pts: Vec<[f64; 2]> = (0..30000)
            .map(|_| [next() * 14.0 - 1.0, next() * 9.0 - 1.5])
            .collect();
        let pos = |e: usize| {
            let log = (e / 3) as u32;
            (log % 5 != 4).then_some((pts[e][0], pts[e][1], r, log))
        };
        let mut nbr = NeighbourList::new(skin);
        nbr.build_statics(pts.len(), &grid, &obstacles, &walls, pos);
        assert_eq!(nbr.static_start.len(), pts.len() + 1);
        let (mut touching_seen, mut listed) = (0, 0);
        for (e, p0) in pts.iter().enumerate() {
            let list =
                &nbr.static_items[nbr.static_start[e] as usize..nbr.static_start[e + 1] as usize];
            listed += list.len();
            if pos(e).is_none() {
                assert!(list.is_empty());
                continue;
            }
            assert!(list.windows(2).all(|w| w[0] < w[1]), "{list:?}");
            for _ in 0..4 {
                // anywhere within skin / 2 of where the list was built
                let (a, d) = (next() * std::f64::consts::TAU, 0.5 * skin * next().sqrt());
                let p = [p0[0] + d * a.cos(), p0[1] + d * a.sin()];
                let want = touching(grid.query(p), &obstacles, &walls, p, r);
                touching_seen += want.len();
                assert_eq!(
                    touching(list, &obstacles, &walls, p, r),
                    want,
                    "element {e} at {p:?}"
                );
            }
        }
        // the case is not empty, and the lists are far shorter than the grid's cells
        assert!(touching_seen > 1000, "{touching_seen}");
        let queried: usize = pts.iter().map(|&p| grid.query(p).len()).sum();
        assert!(
            2 * listed < queried,
            "{listed} listed against {queried} in the cells"
        );
    }

    fn brute(xs: &[(f64, f64, f64, u32)]) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for i in 0..xs.len() {
            for j in 0..xs.len() {
                if i == j || xs[i].3 == xs[j].3 {
                    continue;
                }
                let dx = xs[i].0 - xs[j].0;
                let dy = xs[i].1 - xs[j].1;
                let rs = xs[i].2 + xs[j].2;
                if dx * dx + dy * dy < rs * rs {
                    out.push((i, j));
                }
            }
        }
        out
    }

    #[allow(clippy::needless_range_loop)]
    fn check(spread: f64, n: usize) -> Mode {
        let mut rnd = crate::test_util::xorshift(987654321);
        let xs: Vec<(f64, f64, f64, u32)> = (0..n)
            .map(|i| {
                let far = if i % 7 == 0 { spread } else { 0.0 };
                (
                    rnd() * 5.0 + far * rnd(),
                    rnd() * 5.0 - far * rnd(),
                    0.05 + 0.05 * rnd(),
                    (i / 3) as u32,
                )
            })
            .collect();
        let mut cl = CellList::new(0.2 * 1.01);
        cl.build(n, None, |e| if e % 11 == 5 { None } else { Some(xs[e]) });
        let mut found = Vec::new();
        for i in 0..n {
            if i % 11 == 5 {
                continue;
            }
            cl.for_each_candidate(xs[i].0, xs[i].1, |k| {
                let j = cl.sorted[k] as usize;
                if j == i || cl.slog[k] == xs[i].3 {
                    return;
                }
                let dx = xs[i].0 - cl.sx[k];
                let dy = xs[i].1 - cl.sy[k];
                let rs = xs[i].2 + cl.sr[k];
                if dx * dx + dy * dy < rs * rs {
                    found.push((i, j));
                }
            });
        }
        found.sort();
        let mut want: Vec<_> = brute(&xs)
            .into_iter()
            .filter(|&(i, j)| i % 11 != 5 && j % 11 != 5)
            .collect();
        want.sort();
        assert_eq!(found, want);
        cl.mode
    }

    /// Half lists: every pair of different logs within reach once, by its lower index, its
    /// mirror pointing at it; springs and contact flags survive a rebuild.
    #[test]
    fn neighbour_list_lists_each_pair_within_reach_once() {
        let mut rnd = crate::test_util::xorshift(42);
        let n = 2000;
        let mut xs: Vec<(f64, f64, f64, u32)> = (0..n)
            .map(|i| (rnd() * 6.0, rnd() * 6.0, 0.1, (i / 4) as u32))
            .collect();
        let skin = 0.04;
        let mut cl = CellList::new(0.2 + skin);
        let mut nl = NeighbourList::new(skin);
        let active = |e: usize| e % 13 != 7;
        // round 2: the logs of every third id did not move since round 1 (asleep then and
        // now): built from their old pairs and a cell list of the others, the same pairs
        let n_logs = n / 4;
        let frozen: Vec<bool> = (0..n_logs).map(|l| l % 3 == 0).collect();
        let mut cl_awake = CellList::new(0.2 + skin);
        for round in 0..3 {
            cl.build(n, None, |e| active(e).then(|| xs[e]));
            if round == 2 {
                cl_awake.build(n, None, |e| {
                    (active(e) && !frozen[xs[e].3 as usize]).then(|| xs[e])
                });
                nl.build(
                    &cl,
                    n,
                    |e| active(e).then(|| xs[e]),
                    Some((&cl_awake, &frozen)),
                );
            } else {
                nl.build(&cl, n, |e| active(e).then(|| xs[e]), None);
            }
            let mut want = Vec::new();
            for i in 0..n {
                for j in i + 1..n {
                    let (a, b) = (xs[i], xs[j]);
                    let reach = a.2 + b.2 + skin;
                    if active(i)
                        && active(j)
                        && a.3 != b.3
                        && (a.0 - b.0).powi(2) + (a.1 - b.1).powi(2) < reach * reach
                    {
                        want.push((i, j));
                    }
                }
            }
            let mut got = Vec::new();
            for i in 0..n {
                for p in nl.own_of(i) {
                    assert!(p.j as usize > i);
                    assert_eq!(p.log & !TOUCHING, xs[p.j as usize].3);
                    got.push((i, p.j as usize));
                    if round >= 1 {
                        // set in the round before for the pairs that were listed then
                        let was = p.spring != 0.0;
                        assert_eq!(was, p.log & TOUCHING != 0);
                        if was {
                            assert_eq!(p.spring, (i * 7 + p.j as usize) as f64);
                        }
                    }
                }
                for &k in &nl.mirror[nl.mirror_start[i] as usize..nl.mirror_start[i + 1] as usize] {
                    // the pair k is (j, i) with j < i
                    let j = nl
                        .own_start
                        .partition_point(|&st| st as usize <= k as usize)
                        - 1;
                    assert!(
                        j < i && nl.own[k as usize].j as usize == i,
                        "mirror of {i} points to pair {k} of {j}"
                    );
                }
            }
            got.sort();
            assert_eq!(got, want);
            assert_eq!(nl.mirror.len(), want.len());
            // mark every listed pair as touching with a recognisable spring, then move a little
            for i in 0..n {
                let (a, b) = (nl.own_start[i] as usize, nl.own_start[i + 1] as usize);
                for p in &mut nl.own[a..b] {
                    p.spring = (i * 7 + p.j as usize) as f64;
                    p.log |= TOUCHING;
                }
            }
            for x in xs.iter_mut() {
                let (dx, dy) = (0.05 * (rnd() - 0.5), 0.05 * (rnd() - 0.5));
                if !(round == 1 && frozen[x.3 as usize]) {
                    x.0 += dx;
                    x.1 += dy;
                }
            }
        }
    }

    /// `lone`: an element with no pair of its own, none mirrored and no pier within reach;
    /// one of each kind, the mirrored one on the higher index of a pair.
    #[test]
    fn lone_elements_have_nothing_within_reach() {
        let skin = 0.04;
        // elements 0-1 log 0 and 2-3 log 1: 1 and 2 within reach; 4 (log 2) beside the pier;
        // 5 (log 3) far from all; 6 (log 4) left out of the list
        let xs = [
            (0.0, 0.0, 0.1, 0),
            (0.2, 0.0, 0.1, 0),
            (0.42, 0.0, 0.1, 1),
            (0.62, 0.0, 0.1, 1),
            (3.0, 3.62, 0.1, 2),
            (5.0, 0.0, 0.1, 3),
            (0.4, 0.1, 0.1, 4),
        ];
        let pos = |e: usize| (e != 6).then_some(xs[e]);
        let obstacles = vec![Obstacle::circle([3.0, 3.0], 0.5)];
        let grid = StaticGrid::build(&obstacles, &[], 0.2 + skin, 0.4);
        let mut cl = CellList::new(0.2 + skin);
        let mut nl = NeighbourList::new(skin);
        cl.build(xs.len(), None, pos);
        nl.build(&cl, xs.len(), pos, None);
        nl.build_statics(xs.len(), &grid, &obstacles, &[], pos);
        assert_eq!(nl.own_of(1).len(), 1);
        assert_eq!(nl.static_start[5] - nl.static_start[4], 1);
        assert_eq!(nl.lone, [true, false, false, true, false, true, true]);
    }

    #[test]
    fn held_runs_end_where_a_pair_has_an_awake_log() {
        let mut nl = NeighbourList::new(0.04);
        // pairs of (owner log, partner log); logs 1 and 2 asleep
        let logs = [(1, 2), (2, 1), (0, 1), (1, 2), (1, 2), (2, 3)];
        nl.own = logs
            .iter()
            .map(|&(_, lj)| Pair {
                spring: 0.0,
                j: 0,
                log: lj | TOUCHING,
            })
            .chain([Pair::default()])
            .collect();
        nl.owner = logs.iter().map(|&(li, _)| [0, li]).collect();
        // the third held pair is open
        nl.own[3].log = 2;
        nl.force = vec![[1.0, 2.0]; 7];
        nl.damp = vec![3.0; 7];
        nl.mark_held(|l| l == 1 || l == 2);
        assert_eq!(nl.held_end, vec![2, 2, 2, 5, 5, 5, 6]);
        assert_eq!(nl.held_touching, vec![2, 1, 0, 1, 1, 0, 0]);
        let held = [true, true, false, true, true, false];
        for (k, &h) in held.iter().enumerate() {
            let (f, d) = if h {
                ([0.0, 0.0], 0.0)
            } else {
                ([1.0, 2.0], 3.0)
            };
            assert_eq!((nl.force[k], nl.damp[k]), (f, d), "pair {k}");
        }
        assert!(!nl.held_stale);
    }

    #[test]
    fn dense_cell_list_finds_all_pairs() {
        assert_eq!(check(0.0, 3000), Mode::Dense);
    }

    #[test]
    fn hashed_cell_list_finds_all_pairs() {
        assert_eq!(check(1.0e5, 3000), Mode::Hashed);
    }
}
