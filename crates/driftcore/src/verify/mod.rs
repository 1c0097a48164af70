//! Verification: error against run time (DESIGN §6). Every analytic case of the model, run at
//! doubling resolutions (flow: cells; DEM: halving time steps), with its error against the
//! exact solution, the work (cells or elements, steps, wall time) and the observed order
//!
//! ```text
//! p_k = ln(E_{k-1} / E_k) / ln(r_k),   r_k = resolution_k / resolution_{k-1} (= 2)
//! ```
//!
//! of the L1 error between successive levels. Used by `driftwood verify`, by
//! `driftwood.verify()` from Python and by the validation tests (`tests/flow_validation.rs`
//! builds its runs through the case set-ups of [`flow`]).
//!
//! A [`Case`] is plain data: its name, scheme, what is measured, its levels (full and quick)
//! and the function that builds, runs and measures one level. [`run`] runs a list of cases and
//! hands each [`Row`] to a callback as it is done (the CLI prints it; Python checks Ctrl-C).
//!
//! Cases that are exact to round-off (lake at rest, rigid rotation, momentum of the coupling,
//! uniform flow) have no order: `order_l1` is NaN and their error is a bound, not a rate.
pub mod coupled;
pub mod dem;
pub mod flow;
pub mod piers;

use crate::error::{Error, Result};
use std::fmt::Write as _;
use std::time::Instant;

/// What a case exercises.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CaseKind {
    /// The shallow-water solver alone.
    Flow,
    /// The DEM alone, in a prescribed flow field.
    Dem,
    /// Flow and logs coupled both ways.
    Coupled,
}

/// What one level of a case measured.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LevelOutcome {
    /// Flow cells, or DEM elements.
    pub cells_or_elements: usize,
    /// Flow steps (including the spin-up), or DEM sub-steps.
    pub steps: u64,
    /// Wall time of building and running the level [s] (not of measuring its error).
    pub wall_s: f64,
    /// L1 error (see the case's `measures`).
    pub l1: f64,
    /// L∞ error.
    pub linf: f64,
    /// Further measured quantities by name (front position error in cells, mass error, ...),
    /// asserted by the validation tests.
    pub extra: Vec<(&'static str, f64)>,
}

impl LevelOutcome {
    /// The extra quantity `name` (NaN when the case does not measure it).
    pub fn get(&self, name: &str) -> f64 {
        self.extra
            .iter()
            .find(|(k, _)| *k == name)
            .map_or(f64::NAN, |&(_, v)| v)
    }
}

/// One analytic case: how to build, run and measure one level.
#[derive(Clone, Copy)]
pub struct Case {
    /// Name on the command line and in the CSV, e.g. `macdonald`.
    pub name: &'static str,
    /// Scheme, e.g. `order 2` (the flow scheme) or `dt halving` (DEM).
    pub scheme: &'static str,
    pub kind: CaseKind,
    /// What the L1 and L∞ errors are of, with units.
    pub measures: &'static str,
    /// What the resolution number of a level is (`cells along`, `t_c/dt`, ...).
    pub resolution: &'static str,
    /// Resolutions of the full run; each the double of the one before.
    pub levels: &'static [usize],
    /// Resolutions of `--quick` (the whole quick suite runs in well under a minute).
    pub quick_levels: &'static [usize],
    /// Whether the error converges at a rate (false: exact to round-off or a bound; no order).
    pub has_order: bool,
    /// Builds, runs and measures the level of the given resolution.
    pub run_level: fn(usize) -> Result<LevelOutcome>,
}

impl std::fmt::Debug for Case {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Case")
            .field("name", &self.name)
            .field("scheme", &self.scheme)
            .finish_non_exhaustive()
    }
}

/// One row of a case table: (name, scheme, resolution, levels, quick levels, has order,
/// run level, measures), the fields of [`Case`] but its kind.
pub(crate) type CaseRow = (
    &'static str,
    &'static str,
    &'static str,
    &'static [usize],
    &'static [usize],
    bool,
    fn(usize) -> Result<LevelOutcome>,
    &'static str,
);

impl Case {
    /// The cases of `kind` of a table, one per row.
    pub fn table(kind: CaseKind, rows: &[CaseRow]) -> Vec<Case> {
        let case = |row: &CaseRow| {
            let &(name, scheme, resolution, levels, quick, has_order, run, measures) = row;
            Case {
                name,
                scheme,
                kind,
                measures,
                resolution,
                levels,
                quick_levels: quick,
                has_order,
                run_level: run,
            }
        };
        rows.iter().map(case).collect()
    }

    /// The resolutions of the full or the quick run.
    pub fn levels(&self, quick: bool) -> &'static [usize] {
        if quick {
            self.quick_levels
        } else {
            self.levels
        }
    }

    /// Runs one level and times it.
    pub fn run(&self, resolution: usize) -> Result<LevelOutcome> {
        let started = Instant::now();
        let mut out = (self.run_level)(resolution)?;
        if out.wall_s == 0.0 {
            out.wall_s = started.elapsed().as_secs_f64();
        }
        Ok(out)
    }
}

/// One row of the verification table: one level of one case, what it measured and the
/// observed order from the level before.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub case: &'static str,
    pub scheme: &'static str,
    /// Level index, 0 = coarsest.
    pub level: usize,
    /// Resolution number (cells along, t_c/dt, ...; see `Case::resolution`).
    pub resolution: usize,
    /// What the level measured.
    pub measured: LevelOutcome,
    /// Observed order of the L1 error from the level before (NaN on the first level and for
    /// cases without an order).
    pub order_l1: f64,
    /// The same of the L∞ error.
    pub order_linf: f64,
}

/// Every case, in the order of the table: flow, DEM, coupled.
pub fn cases() -> Vec<Case> {
    let mut all = flow::cases();
    all.extend(dem::cases());
    all.extend(coupled::cases());
    all
}

/// The distinct case names, in table order.
pub fn case_names() -> Vec<&'static str> {
    let mut names: Vec<&'static str> = vec![];
    for c in cases() {
        if !names.contains(&c.name) {
            names.push(c.name);
        }
    }
    names
}

/// The cases with the given names (every scheme of each), in table order; all cases when
/// `names` is empty. An unknown name is an error that lists the valid ones.
pub fn select(names: &[impl AsRef<str>]) -> Result<Vec<Case>> {
    let valid = case_names();
    for n in names {
        if !valid.contains(&n.as_ref()) {
            return Err(Error::arg("case", n.as_ref(), &valid.join(", ")));
        }
    }
    Ok(cases()
        .into_iter()
        .filter(|c| names.is_empty() || names.iter().any(|n| n.as_ref() == c.name))
        .collect())
}

/// Runs every level of each case, coarse to fine, and calls `on_row` with each row as soon as
/// it is measured; `on_row` returning false stops the run (`Error::Interrupted`).
pub fn run(cases: &[Case], quick: bool, mut on_row: impl FnMut(&Row) -> bool) -> Result<Vec<Row>> {
    let mut rows: Vec<Row> = vec![];
    for case in cases {
        let levels = case.levels(quick);
        let mut before: Option<(usize, f64, f64)> = None;
        for (level, &resolution) in levels.iter().enumerate() {
            let out = case.run(resolution)?;
            let (order_l1, order_linf) = match before {
                Some((r0, l1, linf)) if case.has_order => {
                    let ratio = resolution as f64 / r0 as f64;
                    (
                        crate::analytic::observed_order(l1, out.l1, ratio),
                        crate::analytic::observed_order(linf, out.linf, ratio),
                    )
                }
                _ => (f64::NAN, f64::NAN),
            };
            before = Some((resolution, out.l1, out.linf));
            let row = Row {
                case: case.name,
                scheme: case.scheme,
                level,
                resolution,
                measured: out,
                order_l1,
                order_linf,
            };
            let go_on = on_row(&row);
            rows.push(row);
            if !go_on {
                return Err(Error::Interrupted { time_s: 0.0 });
            }
        }
    }
    Ok(rows)
}

/// Column names of [`csv`].
pub(crate) const CSV_HEADER: &str =
    "case,scheme,level,resolution,cells_or_elements,steps,wall_s,l1,linf,order_l1,order_linf,extra";

/// A CSV field: quoted (RFC 4180) when it holds a comma, a quote or a line break.
fn csv_field(text: &str) -> std::borrow::Cow<'_, str> {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\"")).into()
    } else {
        text.into()
    }
}

/// The rows as CSV: a header line, one line per row; `extra` is `name=value` pairs separated
/// by spaces; NaN orders are empty fields; a case or scheme name with a comma is quoted.
pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from(CSV_HEADER);
    s.push('\n');
    let num = |v: f64| {
        if v.is_nan() {
            String::new()
        } else {
            format!("{v:e}")
        }
    };
    for r in rows {
        let extra: Vec<String> = r
            .measured
            .extra
            .iter()
            .map(|(k, v)| format!("{k}={v:e}"))
            .collect();
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{:.6},{},{},{},{},{}",
            csv_field(r.case),
            csv_field(r.scheme),
            r.level,
            r.resolution,
            r.measured.cells_or_elements,
            r.measured.steps,
            r.measured.wall_s,
            num(r.measured.l1),
            num(r.measured.linf),
            num(r.order_l1),
            num(r.order_linf),
            extra.join(" ")
        );
    }
    s
}

/// Header of the printed table ([`table_line`] gives its rows).
pub fn table_header() -> String {
    format!(
        "{:<22} {:<10} {:>5} {:>6} {:>9} {:>8} {:>9} {:>10} {:>10} {:>6}",
        "case", "scheme", "level", "res", "cells/el", "steps", "wall [s]", "L1", "Linf", "order"
    )
}

/// One printed line of the table.
pub fn table_line(r: &Row) -> String {
    let order = if r.order_l1.is_nan() {
        "-".to_string()
    } else {
        format!("{:.2}", r.order_l1)
    };
    format!(
        "{:<22} {:<10} {:>5} {:>6} {:>9} {:>8} {:>9.3} {:>10.3e} {:>10.3e} {:>6}",
        r.case,
        r.scheme,
        r.level,
        r.resolution,
        r.measured.cells_or_elements,
        r.measured.steps,
        r.measured.wall_s,
        r.measured.l1,
        r.measured.linf,
        order
    )
}

/// The description of every case: name, scheme, kind, what is measured, levels.
pub fn describe_cases() -> String {
    let mut s = String::new();
    for c in cases() {
        let _ = writeln!(
            s,
            "{} ({}, {:?}): {}; {} {:?} (quick {:?})",
            c.name, c.scheme, c.kind, c.measures, c.resolution, c.levels, c.quick_levels
        );
    }
    s
}

#[cfg(test)]
mod tests;
