//! What a scene may ask for: the ranges of physical values where the model means something,
//! the bounds on sizes and counts, and the memory a scene needs, estimated before anything is
//! allocated (STYLE §5: validate once, at construction). `docs/limits.md` lists them with
//! examples of the messages.
//!
//! Counts are computed in f64 from the scene's values and compared with their bound before
//! any conversion to `usize`, so a huge or non-finite value is a scene error naming its key,
//! never a capacity overflow, an abort on memory or a hang.
//!
//! # Memory rule
//!
//! A scene needs about `cells × 400 B` for the flow (measured: a 10⁶-cell grid peaks at
//! 366 MB RSS, docs/performance.md), twice that with driftwood and the backwater reference run, plus
//! `nodes × 64 B` of grid, `log elements × 1 kB` (state, neighbour lists, contact history,
//! with a margin), `logs × 512 B` and `tree circles × 64 B`. It is refused when that exceeds
//! the budget: 80 % of `MemAvailable` in `/proc/meminfo` when it can be read, else a fixed
//! 8 GiB. Tests can lower the budget for the calling thread with [`with_memory_budget`].
use super::schema::SceneFile;
use crate::error::{Error, Result};
use std::cell::Cell;

/// Cells in either direction of the grid [-].
pub(crate) const MAX_CELLS_PER_DIRECTION: usize = 1_000_000;
/// Cells of the whole grid [-] (memory is checked as well).
pub(crate) const MAX_CELLS: usize = 100_000_000;
/// Smallest cell side [m] along or across the channel.
pub(crate) const MIN_CELL_SIZE_M: f64 = 1e-4;
/// Most elliptic smoothing sweeps of a fitted grid (`grid.smoothing_iterations`): the sweeps
/// stop earlier when converged, and this bounds the work of a grid that does not converge.
pub(crate) const MAX_SMOOTHING_ITERATIONS: usize = 100_000;
/// Longest channel (centreline) [m].
pub(crate) const MAX_CHANNEL_LENGTH_M: f64 = 1e7;
/// Widest channel [m].
pub(crate) const MAX_CHANNEL_WIDTH_M: f64 = 1e5;
/// Largest |coordinate| of the origin and of node-file nodes [m]: keeps a cell size of
/// `MIN_CELL_SIZE_M` well above the round-off of a coordinate.
pub(crate) const MAX_COORDINATE_M: f64 = 1e8;
/// Largest |bed elevation| [m] anywhere (also from slope × length).
pub(crate) const MAX_ELEVATION_M: f64 = 1e5;
/// Largest |bed slope| [-].
pub(crate) const MAX_SLOPE: f64 = 1.0;
/// Most bends of a meander or Kinoshita planform; also at most one bend per 4 cells along.
pub(crate) const MAX_BENDS: usize = 10_000;
/// Largest discharge [m³/s] (the Amazon carries about 2 × 10⁵).
pub(crate) const MAX_DISCHARGE_M3S: f64 = 1e6;
/// Largest Manning n [s m^-1/3] (0.2 is dense brush; 1 leaves room).
pub(crate) const MAX_MANNING_N: f64 = 1.0;
/// Gravity range [m/s²].
pub(crate) const GRAVITY_MS2: (f64, f64) = (0.01, 100.0);
/// Water density range [kg/m³].
pub(crate) const DENSITY_KGM3: (f64, f64) = (100.0, 1e5);
/// Largest dry-cell depth threshold [m].
pub(crate) const MAX_DRY_DEPTH_M: f64 = 0.1;
/// Largest velocity limit [m/s].
pub(crate) const MAX_SPEED_MS: f64 = 1e5;
/// Largest initial depth or level above the bed [m].
pub(crate) const MAX_DEPTH_M: f64 = 1e4;
/// Longest simulated time and spin-up [s].
pub(crate) const MAX_TIME_S: f64 = 1e9;
/// Most saved output steps (`time.end_s / output.interval_s`).
pub(crate) const MAX_SAVED_STEPS: f64 = 100_000.0;
/// Most flow steps of a fixed step (`time.end_s / time.fixed_dt_s`).
pub(crate) const MAX_FIXED_STEPS: f64 = 1e9;
/// Most adaptive flow steps of spin-up and run, estimated from the initial CFL step.
pub(crate) const MAX_FLOW_STEPS: f64 = 1e9;
/// Most DEM sub-steps of a run (`time.end_s / dt_dem`).
pub(crate) const MAX_DEM_SUBSTEPS: f64 = 1e9;
/// Largest normal contact stiffness [N/m].
pub(crate) const MAX_STIFFNESS_N_PER_M: f64 = 1e12;
/// Most logs of one supply and of the whole scene.
pub(crate) const MAX_LOGS: f64 = 1_000_000.0;
/// Most elements of one log (the DEM's own bound, [`crate::dem::log::MAX_ELEMENTS_PER_LOG`]).
pub(crate) const MAX_ELEMENTS_PER_LOG: f64 = crate::dem::log::MAX_ELEMENTS_PER_LOG as f64;
/// Longest log, branch or root-wad diameter [m] (the tallest trees are about 115 m).
pub(crate) const MAX_LOG_LENGTH_M: f64 = 200.0;
/// Largest element diameter [m]; also at most a quarter of the channel width.
pub(crate) const MAX_LOG_DIAMETER_M: f64 = 10.0;
/// Largest drag, added-mass and geometric coefficient of a log, pier or tree [-].
pub(crate) const MAX_COEFFICIENT: f64 = 100.0;
/// Largest friction coefficient [-].
pub(crate) const MAX_FRICTION: f64 = 10.0;
/// Largest tree stem diameter [m].
pub(crate) const MAX_STEM_DIAMETER_M: f64 = 10.0;

const BYTES_PER_CELL: f64 = 400.0;
const BYTES_PER_NODE: f64 = 64.0;
const BYTES_PER_ELEMENT: f64 = 1024.0;
const BYTES_PER_LOG: f64 = 512.0;
const BYTES_PER_TREE: f64 = 64.0;
const FALLBACK_BUDGET_BYTES: f64 = 8.0 * 1024.0 * 1024.0 * 1024.0;

thread_local! {
    static BUDGET_OVERRIDE: Cell<Option<f64>> = const { Cell::new(None) };
}

/// Runs `f` with the memory budget of this thread set to `bytes` (tests, fuzzing).
pub fn with_memory_budget<T>(bytes: f64, f: impl FnOnce() -> T) -> T {
    let old = BUDGET_OVERRIDE.with(|b| b.replace(Some(bytes)));
    let out = f();
    BUDGET_OVERRIDE.with(|b| b.set(old));
    out
}

/// The memory a scene may use [bytes] and where the number comes from.
pub(crate) fn memory_budget() -> (f64, String) {
    if let Some(b) = BUDGET_OVERRIDE.with(Cell::get) {
        return (b, "the budget set for this thread".into());
    }
    let avail = std::fs::read_to_string("/proc/meminfo").ok().and_then(|t| {
        t.lines()
            .find_map(|l| l.strip_prefix("MemAvailable:"))
            .and_then(|r| r.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
    });
    match avail {
        Some(kb) => (
            0.8 * kb * 1024.0,
            format!("80 % of the {:.0} MB available", kb / 1024.0),
        ),
        None => (FALLBACK_BUDGET_BYTES, "the fixed 8 GiB budget".into()),
    }
}

/// A value in [lo, hi], finite.
pub(crate) fn in_range(key: &str, v: f64, lo: f64, hi: f64, what: &str) -> Result<f64> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(v)
    } else {
        Err(Error::arg(
            key,
            v,
            &format!("{what}: a finite number in [{lo}, {hi}]"),
        ))
    }
}

/// A value in (0, hi], finite.
pub(crate) fn positive_up_to(key: &str, v: f64, hi: f64, what: &str) -> Result<f64> {
    if v.is_finite() && v > 0.0 && v <= hi {
        Ok(v)
    } else {
        Err(Error::arg(
            key,
            v,
            &format!("{what}: a finite number > 0 and at most {hi}"),
        ))
    }
}

/// A value in (0, hi), finite; `allowed` is what the error says is allowed.
pub(crate) fn positive_below(key: &str, v: f64, hi: f64, allowed: &str) -> Result<f64> {
    if v.is_finite() && v > 0.0 && v < hi {
        Ok(v)
    } else {
        Err(Error::arg(key, v, allowed))
    }
}

/// Elements of a log class, counted as [`crate::dem::LogClass`] places them, in f64.
pub(crate) fn elements_per_log(
    length_m: f64,
    spacing_m: f64,
    branches: impl Iterator<Item = f64>,
    root_wad: Option<(f64, bool)>,
) -> f64 {
    let count = |l: f64| (l / spacing_m).round().max(1.0);
    let mut n = count(length_m);
    for b in branches {
        n += count(b);
    }
    if let Some((r, ring)) = root_wad {
        let rings = if ring { 1.0 } else { count(r) };
        // Rings at r j / n_r, each of round(2π r_j / s) ≥ 3 elements: about π r (n_r + 1) / s.
        let around = if ring {
            (std::f64::consts::TAU * r / spacing_m).round().max(3.0)
        } else {
            (std::f64::consts::PI * r * (rings + 1.0) / spacing_m).max(3.0 * rings)
        };
        n += around;
    }
    n
}

/// What the scene asks for, counted before anything is allocated.
#[derive(Clone, Debug, Default)]
pub(crate) struct Estimate {
    pub cells: f64,
    pub nodes: f64,
    pub logs: f64,
    pub elements: f64,
    pub tree_circles: f64,
    /// The key that asks for most of the memory, named in the message.
    pub main_key: String,
}

impl Estimate {
    pub(crate) fn bytes(&self, reference_run: bool) -> f64 {
        let flow = self.cells * BYTES_PER_CELL * if reference_run { 2.0 } else { 1.0 };
        flow + self.nodes * BYTES_PER_NODE
            + self.elements * BYTES_PER_ELEMENT
            + self.logs * BYTES_PER_LOG
            + self.tree_circles * BYTES_PER_TREE
    }
}

/// Counts the cells of a grid section (generated channels; a node file is counted when it is
/// read, see [`check_cells`]).
pub(crate) fn grid_cells(f: &SceneFile) -> Result<f64> {
    let g = &f.grid;
    if !g.kind.is_generated() {
        return Ok(0.0);
    }
    check_cells(
        g.cells_along as f64,
        g.cells_across as f64,
        "grid.cells_along",
        "grid.cells_across",
    )
}

/// Bounds on the two cell counts and their product.
pub(crate) fn check_cells(ni: f64, nj: f64, key_i: &str, key_j: &str) -> Result<f64> {
    for (key, n) in [(key_i, ni), (key_j, nj)] {
        if !(n >= 1.0 && n <= MAX_CELLS_PER_DIRECTION as f64) {
            return Err(Error::arg(
                key,
                n,
                &format!("a number of cells in [1, {MAX_CELLS_PER_DIRECTION}]"),
            ));
        }
    }
    if ni * nj > MAX_CELLS as f64 {
        return Err(Error::arg(
            key_i,
            ni,
            &format!(
                "at most {MAX_CELLS} cells in all ({ni} × {nj} = {:.3e})",
                ni * nj
            ),
        ));
    }
    Ok(ni * nj)
}

/// Refuses `n` cells (`key`) over `size` m `what` ("along", "across") the channel when they
/// are smaller than [`MIN_CELL_SIZE_M`].
pub(crate) fn check_cell_size(key: &str, n: usize, size: f64, what: &str) -> Result<()> {
    if size / n as f64 <= MIN_CELL_SIZE_M {
        return Err(Error::arg(
            key,
            format!("{n} (over {size:e} m)"),
            &format!(
                "cells at least {MIN_CELL_SIZE_M} m {what} the channel (this gives {:.3e} m)",
                size / n as f64
            ),
        ));
    }
    Ok(())
}

/// Refuses an estimate above the memory budget, naming its main key.
pub(crate) fn check_memory(
    e: &Estimate,
    reference_run: bool,
    value: impl std::fmt::Display,
) -> Result<()> {
    let need = e.bytes(reference_run);
    let (budget, why) = memory_budget();
    if need > budget {
        return Err(Error::arg(
            &e.main_key,
            value,
            &format!(
                "a scene that fits in memory: it needs about {:.0} MB ({:.3e} cells, {:.3e} log elements, {:.3e} tree circles), more than {why} ({:.0} MB)",
                need / 1e6,
                e.cells,
                e.elements,
                e.tree_circles,
                budget / 1e6
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn element_count_matches_the_log_class_it_estimates() {
        use crate::dem::{BranchPosition, LogClass, RootWadShape};
        for (l, d, br, rw) in [
            (10.0, 0.2, vec![], None),
            (10.0, 0.2, vec![3.0, 2.0], None),
            (8.0, 0.3, vec![1.0], Some((1.0, false))),
            (8.0, 0.3, vec![], Some((1.5, true))),
        ] {
            let mut c = LogClass::stem("a", l, d, 0.7);
            for &b in &br {
                c = c.with_branch(BranchPosition::Fraction(0.5), 30.0, b);
            }
            if let Some((r, ring)) = rw {
                c = c.with_root_wad(
                    r,
                    if ring {
                        RootWadShape::Ring
                    } else {
                        RootWadShape::Disc
                    },
                );
            }
            let exact = c.build(1000.0, 9.81).unwrap().n_elements as f64;
            let est = elements_per_log(l, d, br.iter().copied(), rw);
            // Exact for stems and branches; the disc is an estimate within 15 %.
            assert!((est - exact).abs() <= 0.15 * exact, "{est} vs {exact}");
        }
    }

    #[test]
    fn budget_override_is_per_thread_and_restored() {
        let before = memory_budget().0;
        with_memory_budget(1e6, || assert_eq!(memory_budget().0, 1e6));
        assert_eq!(memory_budget().0, before);
        let e = Estimate {
            cells: 1e4,
            main_key: "grid.cells_along".into(),
            ..Default::default()
        };
        assert!(with_memory_budget(1e6, || check_memory(&e, false, 100)).is_err());
        assert!(with_memory_budget(1e9, || check_memory(&e, false, 100)).is_ok());
    }
}
