//! The schedule: which work of a flow step runs, in which grouping and on which threads —
//! apart from the physics, which it calls (`pipeline` runs the stages of a sub-step, the
//! laws are in `contact`, `drag`, `rigid_body` and `grounding`). This module alone knows
//!
//! * the **chunks**: the logs cut into runs of about equal counts of the elements a pass
//!   advances ([`chunk_active`]; by all logs, [`chunk_logs`], when logs were added), a
//!   function of the state only, never of the number of threads;
//! * the **fork–join** trees over the chunks (`rayon::join` in halves down to single chunks,
//!   so the work of each log and the order-independent reductions are the same for any
//!   number of threads), running a flow step inside the rayon pool, and the parallel loops
//!   of the broad phase's rebuilds (`broad_phase` says what they compute);
//! * the **AVX2 copies** of the chunk kernels ([`crate::simd`]: the same code compiled with
//!   AVX2, the same bits);
//! * **local time steps** (`local_steps`): which logs take the contact sub-steps and which
//!   take long steps of their own;
//! * **sleeping islands** (`islands`): contact islands at rest that take no step until they
//!   wake.
mod islands;
mod local_steps;

use super::contact::pairs::{pair_leaf, PairMut, PairShared};
use super::pipeline::{pass_leaf, PassMut, PassStats, Shared};
use super::state::{Body, BodyScratch};
use super::FluidField;
use crate::simd::Simd;
use rayon::prelude::*;

/// Which logs a pass of the sub-step advances.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum PassMode {
    /// Every live log (local time stepping off, or no log free).
    All,
    /// The logs that are not free: the contact sub-steps.
    Contact,
    /// The free logs only: their long steps (no pair pass).
    Free,
}

impl PassMode {
    /// Whether a log sits this pass out: a sleeping one always, a free one in the contact
    /// sub-steps, the others in the long steps.
    #[inline(always)]
    pub(crate) fn skips(self, sc: &BodyScratch) -> bool {
        sc.asleep
            || match self {
                PassMode::All => false,
                PassMode::Contact => sc.free,
                PassMode::Free => !sc.free,
            }
    }
}

/// Elements per chunk of the parallel sub-step: ~25 µs of work, so that a fork costs
/// little, and enough chunks for two threads to balance on the paper's 5 000 elements.
pub(crate) const CHUNK_ELEMENTS: usize = 512;

/// The logs cut into chunks for the parallel sub-step ([`chunk_active`], [`chunk_logs`]).
#[derive(Debug)]
pub(crate) struct Chunks {
    /// (first log, first element) of each chunk, then (n_logs, n_elements). A function of
    /// the logs only, never of the number of threads.
    pub(crate) chunks: Vec<(u32, u32)>,
    /// Which build of the chunk kernels runs ([`crate::simd`]; the same results).
    pub(crate) simd: Simd,
}

impl Default for Chunks {
    fn default() -> Self {
        Chunks {
            chunks: vec![(0, 0)],
            simd: Simd::detect(),
        }
    }
}

/// At most this many chunks: beyond it, chunks grow (fewer forks per sub-step).
const MAX_CHUNKS: usize = 256;

/// Cuts the logs into consecutive chunks of about equal element counts (whole logs):
/// (first log, first element) of each chunk, then (n_logs, n_elements).
pub(crate) fn chunk_logs(bodies: &[Body], out: &mut Vec<(u32, u32)>) {
    cut_chunks(bodies, |_| true, CHUNK_ELEMENTS, out);
}

/// Elements per chunk of a pass, counting only the logs it advances ([`chunk_active`]).
const ACTIVE_CHUNK_ELEMENTS: usize = 256;

/// The same cut, counting only the elements of the logs a pass in `mode` advances (the logs
/// it skips cost next to nothing there), at least [`ACTIVE_CHUNK_ELEMENTS`] each, so that the
/// few logs in contact of a drifting lump spread over the threads. A function of the state,
/// never of the number of threads; per log and per pair nothing depends on the chunks, so
/// the results are the same bits for any cut.
pub(crate) fn chunk_active(
    bodies: &[Body],
    bsc: &[BodyScratch],
    mode: PassMode,
    out: &mut Vec<(u32, u32)>,
) {
    let active =
        |k: usize| bodies[k].state != super::state::LogState::Passed && !mode.skips(&bsc[k]);
    cut_chunks(bodies, active, ACTIVE_CHUNK_ELEMENTS, out);
}

/// Chunks of whole logs with about equal counts of the elements of the `counted` logs, at
/// least `per_chunk` each (at most [`MAX_CHUNKS`]), each starting at a counted log, into
/// `out`: (first log, first element) of each chunk, then (n_logs, n_elements).
fn cut_chunks(
    bodies: &[Body],
    counted: impl Fn(usize) -> bool,
    per_chunk: usize,
    out: &mut Vec<(u32, u32)>,
) {
    let n_elements: usize = bodies.iter().map(|b| b.n as usize).sum();
    let n_counted: usize = (0..bodies.len())
        .filter(|&k| counted(k))
        .map(|k| bodies[k].n as usize)
        .sum();
    let n_chunks = (n_counted / per_chunk).clamp(1, MAX_CHUNKS);
    let target = n_counted.div_ceil(n_chunks).max(1);
    out.clear();
    out.push((0, 0));
    let mut filled = 0usize;
    for (k, b) in bodies.iter().enumerate() {
        if !counted(k) {
            continue;
        }
        if filled >= target {
            out.push((k as u32, b.first));
            filled = 0;
        }
        filled += b.n as usize;
    }
    out.push((bodies.len() as u32, n_elements as u32));
}

/// The pair pass over chunks `c0..c1` (their pairs start at pair `m.k0`), forked like
/// [`pass_chunks`].
pub(crate) fn pair_chunks(sh: &PairShared<'_>, c0: usize, c1: usize, m: PairMut<'_>) -> PassStats {
    fork_chunks(
        c0,
        c1,
        m,
        &|m: PairMut<'_>, mid| m.split_at(sh.own_start[sh.chunks[mid].1 as usize] as usize),
        &|m| {
            #[cfg(target_arch = "x86_64")]
            if sh.simd.wide() {
                // SAFETY: `Simd::wide` is true only where the CPU has AVX2.
                return unsafe { pair_leaf_avx2(sh, m) };
            }
            pair_leaf(sh, m)
        },
    )
}

/// The fork–join of both passes over chunks `c0..c1`: one chunk runs `leaf`; more are cut
/// in halves before chunk `mid` by `split`, run side by side and their stats merged (a fixed
/// tree, so the work of each log and the reductions are the same for any number of threads).
fn fork_chunks<M: Send>(
    c0: usize,
    c1: usize,
    m: M,
    split: &(impl Fn(M, usize) -> (M, M) + Sync),
    leaf: &(impl Fn(M) -> PassStats + Sync),
) -> PassStats {
    if c1 - c0 <= 1 {
        return leaf(m);
    }
    let mid = (c0 + c1) / 2;
    let (left, right) = split(m, mid);
    let (a, b) = rayon::join(
        || fork_chunks(c0, mid, left, split, leaf),
        || fork_chunks(mid, c1, right, split, leaf),
    );
    PassStats::merge(a, b)
}

/// [`pair_leaf`] compiled with AVX2 ([`crate::simd`]; the same bits).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn pair_leaf_avx2(sh: &PairShared<'_>, m: PairMut<'_>) -> PassStats {
    pair_leaf(sh, m)
}

impl<'a> PairMut<'a> {
    /// Splits before global pair `k`.
    fn split_at(self, k: usize) -> (PairMut<'a>, PairMut<'a>) {
        let at = k - self.k0;
        let (own_l, own_r) = self.own.split_at_mut(at);
        let (force_l, force_r) = self.force.split_at_mut(at);
        let (damp_l, damp_r) = self.damp.split_at_mut(at);
        (
            PairMut {
                k0: self.k0,
                own: own_l,
                force: force_l,
                damp: damp_l,
            },
            PairMut {
                k0: k,
                own: own_r,
                force: force_r,
                damp: damp_r,
            },
        )
    }
}

impl<'a> PassMut<'a> {
    /// Splits before global log `log` and element `e`.
    fn split(self, log: usize, e: usize) -> (PassMut<'a>, PassMut<'a>) {
        let (l, e_) = (log - self.log0, e - self.e0);
        let (b0, b1) = self.bodies.split_at_mut(l);
        let (s0, s1) = self.bsc.split_at_mut(l);
        let (kn0, kn1) = self.kin.split_at_mut(e_);
        let (f0, f1) = self.fluid_next.split_at_mut(e_);
        let (be0, be1) = self.drag.split_at_mut(e_);
        let (r0, r1) = self.react.split_at_mut(e_);
        let (h0, h1) = self.hist_n.split_at_mut(e_);
        let (hi0, hi1) = self.history.split_at_mut(e_);
        (
            PassMut {
                log0: self.log0,
                e0: self.e0,
                bodies: b0,
                bsc: s0,
                kin: kn0,
                fluid_next: f0,
                drag: be0,
                react: r0,
                hist_n: h0,
                history: hi0,
            },
            PassMut {
                log0: log,
                e0: e,
                bodies: b1,
                bsc: s1,
                kin: kn1,
                fluid_next: f1,
                drag: be1,
                react: r1,
                hist_n: h1,
                history: hi1,
            },
        )
    }
}

/// The sub-step of chunks `c0..c1`: forks in halves down to single chunks
/// ([`fork_chunks`]).
pub(crate) fn pass_chunks<F: FluidField>(
    sh: &Shared<'_, F>,
    c0: usize,
    c1: usize,
    m: PassMut<'_>,
) -> PassStats {
    fork_chunks(
        c0,
        c1,
        m,
        &|m: PassMut<'_>, mid| {
            let (log, e) = sh.chunks[mid];
            m.split(log as usize, e as usize)
        },
        &|m| {
            #[cfg(target_arch = "x86_64")]
            if sh.simd.wide() {
                // SAFETY: `Simd::wide` is true only where the CPU has AVX2.
                return unsafe { pass_leaf_avx2(sh, m) };
            }
            pass_leaf(sh, m)
        },
    )
}

/// [`pass_leaf`] compiled with AVX2 ([`crate::simd`]; the same bits).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn pass_leaf_avx2<F: FluidField>(sh: &Shared<'_, F>, m: PassMut<'_>) -> PassStats {
    pass_leaf(sh, m)
}

/// Fewest elements one task of a parallel loop of the broad phase takes.
const MIN_LEN: usize = 512;

/// Elements per block of the parallel list fill ([`fill_blocks`]).
const FILL_BLOCK: usize = 256;

/// The broad phase's reduction over elements `0..n` (`fold` from `identity` within blocks of
/// at least [`MIN_LEN`], blocks merged with `merge`), in parallel: for order-independent
/// reductions only (min, max, counts).
pub(crate) fn fold_elements<A: Send>(
    n: usize,
    identity: impl Fn() -> A + Sync + Send,
    fold: impl Fn(A, usize) -> A + Sync + Send,
    merge: impl Fn(A, A) -> A + Sync + Send,
) -> A {
    (0..n)
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .fold(&identity, fold)
        .reduce(&identity, merge)
}

/// `f(e, &mut items[e])` for every item, in parallel blocks of at least [`MIN_LEN`].
pub(crate) fn for_each_element<T: Send>(items: &mut [T], f: impl Fn(usize, &mut T) + Sync + Send) {
    items
        .par_iter_mut()
        .with_min_len(MIN_LEN)
        .enumerate()
        .for_each(|(e, k)| f(e, k));
}

/// `f(e0, a_block, b_block, &mut scratch[k])` for each block k of `block` consecutive
/// entries of `a` and `b` (entry i of a block is item `e0 + i`), the blocks in parallel: the
/// blocks are fixed by the lengths, never by the number of threads.
pub(crate) fn scan_blocks<T: Send, S: Send>(
    block: usize,
    a: &mut [T],
    b: &mut [T],
    scratch: &mut [S],
    f: impl Fn(usize, &mut [T], &mut [T], &mut S) + Sync + Send,
) {
    a.par_chunks_mut(block)
        .zip(b.par_chunks_mut(block))
        .zip(scratch.par_iter_mut())
        .enumerate()
        .for_each(|(k, ((x, y), s))| f(k * block, x, y, s));
}

/// The broad phase's gather of the sorted coordinates, radii and log ids: entry k of the four
/// slices from `f(k)`, in parallel blocks of at least [`MIN_LEN`].
pub(crate) fn gather_elements(
    out: (&mut [f64], &mut [f64], &mut [f64], &mut [u32]),
    f: impl Fn(usize) -> (f64, f64, f64, u32) + Sync + Send,
) {
    out.into_par_iter()
        .with_min_len(MIN_LEN)
        .enumerate()
        .for_each(|(k, (x, y, r, l))| {
            let (px, py, pr, pl) = f(k);
            *x = px;
            *y = py;
            *r = pr;
            *l = pl;
        });
}

/// Calls `f(e, items of e)` for e in `e0..e1` (CSR `start`, `out` starting at item `k0`),
/// splitting into blocks run with `rayon::join`.
pub(crate) fn fill_blocks<T: Send>(
    e0: usize,
    e1: usize,
    k0: usize,
    out: &mut [T],
    start: &[u32],
    f: &(impl Fn(usize, &mut [T]) + Sync),
) {
    if e1 - e0 <= FILL_BLOCK {
        for e in e0..e1 {
            f(
                e,
                &mut out[start[e] as usize - k0..start[e + 1] as usize - k0],
            );
        }
        return;
    }
    let mid = (e0 + e1) / 2;
    let km = start[mid] as usize;
    let (l, r) = out.split_at_mut(km - k0);
    rayon::join(
        || fill_blocks(e0, mid, k0, l, start, f),
        || fill_blocks(mid, e1, km, r, start, f),
    );
}

/// Runs `f` (a whole flow step) on a worker thread of the current rayon pool: the parallel
/// loops inside it are then forked from inside the pool, instead of each one being injected
/// from the caller's thread and waited for with a lock (two context switches per loop).
pub(crate) fn in_pool<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    rayon::scope(|_| f())
}
