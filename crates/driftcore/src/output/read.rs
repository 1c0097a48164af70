//! Reading a run file back: the layout of the [module docs](crate::output), as plain
//! vectors. Used by `driftwood plot` (and anything else that post-processes a run).
//!
//! [`RunFile::open`] reads the small, fixed parts (grid, time axes, log layout, the names of
//! the diagnostics) and checks their shapes; the large time-dependent fields are read one
//! saved step at a time ([`RunFile::flow_frame`], [`RunFile::log_frame`]). Every failure is
//! an [`Error::Output`] naming the file, the dataset and what is wrong; a step past the
//! length of its `time` dataset is never read (see "Crash safety" in the module docs).

use std::path::{Path, PathBuf};

use ::hdf5 as h5;
use h5::types::VarLenUnicode;

use crate::diagnostics::LogStatus;
use crate::error::{Error, Result};

/// The grid as stored under `/grid`: node arrays `(ni+1)*(nj+1)`, index `i*(nj+1)+j`;
/// cell arrays `ni*nj`, index `i*nj+j`.
#[derive(Debug, Clone, PartialEq)]
pub struct GridNodes {
    /// Cells along ξ (downstream).
    pub ni: usize,
    /// Cells along η (across).
    pub nj: usize,
    /// Node x [m].
    pub x: Vec<f64>,
    /// Node y [m].
    pub y: Vec<f64>,
    /// Bed elevation per cell [m].
    pub z_bed: Vec<f64>,
}

/// One saved flow step; cell arrays of `ni*nj` values, index `i*nj+j`.
#[derive(Debug, Clone, PartialEq)]
pub struct FlowStep {
    /// Simulated time [s].
    pub time_s: f64,
    /// Water depth h [m].
    pub depth: Vec<f64>,
    /// Velocity, x component [m/s].
    pub u: Vec<f64>,
    /// Velocity, y component [m/s].
    pub v: Vec<f64>,
    /// Water-surface elevation z_s [m].
    pub level: Vec<f64>,
}

/// One saved driftwood step.
#[derive(Debug, Clone, PartialEq)]
pub struct LogStep {
    /// Simulated time [s].
    pub time_s: f64,
    /// World (x, y) [m] of every element, in the order of `/logs/element_log`.
    pub element_xy: Vec<[f64; 2]>,
    /// Status of every log.
    pub state: Vec<LogStatus>,
}

/// A 1-D series with its units (the dataset's `units` attribute, empty when absent).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Full dataset path, e.g. `/diagnostics/accumulation_rate`.
    pub path: String,
    pub units: String,
    pub values: Vec<f64>,
}

/// The fixed description of the driftwood (present when the run has logs).
#[derive(Debug, Clone, PartialEq)]
pub struct LogInfo {
    pub n_logs: usize,
    /// The log each element belongs to.
    pub element_log: Vec<usize>,
    /// Element diameter of each log [m].
    pub element_diameter: Vec<f64>,
    /// Time of each saved log step [s].
    pub time_s: Vec<f64>,
}

/// A run file opened for reading.
pub struct RunFile {
    path: PathBuf,
    file: h5::File,
    grid: GridNodes,
    flow_time_s: Vec<f64>,
    logs: Option<LogInfo>,
    diagnostics_time_s: Vec<f64>,
    /// (name, units) of every `/diagnostics/<name>` with one value per diagnostics row.
    diagnostic_names: Vec<(String, String)>,
    scene_text: Option<String>,
    /// The folder the scene's relative paths were read from (attribute `scene_dir`; files
    /// written before it was recorded have none).
    scene_dir: Option<PathBuf>,
}

impl std::fmt::Debug for RunFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunFile")
            .field("path", &self.path)
            .field("ni", &self.grid.ni)
            .field("nj", &self.grid.nj)
            .field("flow_steps", &self.flow_time_s.len())
            .field("log_steps", &self.logs.as_ref().map(|l| l.time_s.len()))
            .finish()
    }
}

fn out_err(path: &Path, message: impl Into<String>) -> Error {
    Error::Output {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

impl RunFile {
    /// Opens a run file written by [`super::OutputWriter`] and reads its grid, time axes, log
    /// layout and the list of diagnostics. The file is opened read-only without HDF5's file
    /// lock, so a run that is still writing can be read (as of its last flush).
    pub fn open(path: &Path) -> Result<RunFile> {
        match std::fs::metadata(path) {
            Err(e) => return Err(out_err(path, format!("cannot read the file: {e}"))),
            Ok(m) if m.is_dir() => return Err(out_err(path, "is a directory, not a run file")),
            Ok(_) => {}
        }
        let file = h5::File::with_options()
            .with_fapl(|p| p.file_locking(false))
            .open(path)
            .map_err(|e| {
            out_err(
                path,
                format!("not an HDF5 file or cannot be opened ({e}); expected a .h5 file written by `driftwood run`"),
            )
        })?;
        let r = Reader { path, file: &file };
        let ni = r.attr_u64("/grid", "ni")? as usize;
        let nj = r.attr_u64("/grid", "nj")? as usize;
        let x = r.f64s("/grid/x", &[ni + 1, nj + 1])?;
        let y = r.f64s("/grid/y", &[ni + 1, nj + 1])?;
        let z_bed = r.f64s("/grid/z_b", &[ni, nj])?;
        let flow_time_s = r.f64s_1d("/flow/time")?;
        let logs = if file.link_exists("logs") {
            let n_logs = r.attr_u64("/logs", "n_logs")? as usize;
            let element_log: Vec<usize> = r
                .dataset("/logs/element_log")?
                .read_raw::<u64>()
                .map_err(|e| r.err("/logs/element_log", format!("cannot read: {e}")))?
                .into_iter()
                .map(|l| l as usize)
                .collect();
            if let Some(e) = element_log.iter().position(|&l| l >= n_logs) {
                return Err(r.err(
                    "/logs/element_log",
                    format!(
                        "element {e} belongs to log {}, but /logs has n_logs = {n_logs}",
                        element_log[e]
                    ),
                ));
            }
            let element_diameter = r.f64s("/logs/element_diameter", &[n_logs])?;
            let time_s = r.f64s_1d("/logs/time")?;
            Some(LogInfo {
                n_logs,
                element_log,
                element_diameter,
                time_s,
            })
        } else {
            None
        };
        let (diagnostics_time_s, diagnostic_names) = if file.link_exists("diagnostics") {
            let t = r.f64s_1d("/diagnostics/time")?;
            let g = file
                .group("diagnostics")
                .map_err(|e| r.err("/diagnostics", format!("is not a group: {e}")))?;
            let mut names = vec![];
            for name in g
                .member_names()
                .map_err(|e| r.err("/diagnostics", format!("cannot list: {e}")))?
            {
                if name == "time" {
                    continue;
                }
                let full = format!("/diagnostics/{name}");
                let Ok(ds) = file.dataset(&full) else {
                    continue; // a subgroup
                };
                // A time series has (at least) one value per row; a one-off series is
                // written once at the end (e.g. centreline_level) and is not listed here.
                if ds.ndim() == 1 && ds.is_chunked() && ds.size() >= t.len() {
                    names.push((name, units_of(&ds)));
                }
            }
            names.sort();
            (t, names)
        } else {
            (vec![], vec![])
        };
        let str_attr = |name: &str| {
            file.attr(name)
                .ok()
                .and_then(|a| a.read_scalar::<VarLenUnicode>().ok())
                .map(|s| s.as_str().to_string())
        };
        let scene_text = str_attr("scene");
        let scene_dir = str_attr("scene_dir").map(PathBuf::from);
        let grid = GridNodes {
            ni,
            nj,
            x,
            y,
            z_bed,
        };
        Ok(RunFile {
            path: path.to_path_buf(),
            file,
            grid,
            flow_time_s,
            logs,
            diagnostics_time_s,
            diagnostic_names,
            scene_text,
            scene_dir,
        })
    }

    /// The path the file was opened from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn grid(&self) -> &GridNodes {
        &self.grid
    }

    /// Time of each complete saved flow step [s].
    pub fn flow_times(&self) -> &[f64] {
        &self.flow_time_s
    }

    /// Index of the saved flow step nearest to `time_s` (the earlier one on a tie); `None`
    /// when the run saved no flow step.
    pub fn nearest_flow_step(&self, time_s: f64) -> Option<usize> {
        nearest(&self.flow_time_s, time_s)
    }

    /// Saved flow step `k` (`k < flow_times().len()`).
    pub fn flow_frame(&self, k: usize) -> Result<FlowStep> {
        let r = self.reader();
        let nt = self.flow_time_s.len();
        if k >= nt {
            return Err(r.err(
                "/flow/time",
                format!("flow step {k} requested, the file holds {nt} (0..{nt})"),
            ));
        }
        let (ni, nj) = (self.grid.ni, self.grid.nj);
        let field = |name: &str| r.frame(&format!("/flow/{name}"), k, nt, &[ni, nj]);
        Ok(FlowStep {
            time_s: self.flow_time_s[k],
            depth: field("h")?,
            u: field("u")?,
            v: field("v")?,
            level: field("z_s")?,
        })
    }

    /// The driftwood layout and log times; `None` when the run has no driftwood.
    pub fn logs(&self) -> Option<&LogInfo> {
        self.logs.as_ref()
    }

    /// Time of each complete saved log step [s] (empty without driftwood).
    pub(crate) fn log_times(&self) -> &[f64] {
        self.logs.as_ref().map_or(&[], |l| &l.time_s)
    }

    /// Index of the saved log step nearest to `time_s`; `None` without driftwood or steps.
    pub fn nearest_log_step(&self, time_s: f64) -> Option<usize> {
        nearest(self.log_times(), time_s)
    }

    /// Saved log step `k`.
    pub fn log_frame(&self, k: usize) -> Result<LogStep> {
        let r = self.reader();
        let Some(info) = &self.logs else {
            return Err(r.err("/logs", "missing: the run has no driftwood"));
        };
        let nt = info.time_s.len();
        if k >= nt {
            return Err(r.err(
                "/logs/time",
                format!("log step {k} requested, the file holds {nt} (0..{nt})"),
            ));
        }
        let n_elem = info.element_log.len();
        let xy = r.frame("/logs/elements", k, nt, &[n_elem, 2])?;
        let ds = r.dataset("/logs/state")?;
        r.check_frame_shape("/logs/state", &ds, nt, &[info.n_logs])?;
        let codes = ds
            .read_slice_1d::<u8, _>((k, ..))
            .map_err(|e| r.err("/logs/state", format!("cannot read step {k}: {e}")))?;
        let mut state = Vec::with_capacity(codes.len());
        for (l, &code) in codes.iter().enumerate() {
            state.push(LogStatus::from_code(code).ok_or_else(|| {
                r.err(
                    "/logs/state",
                    format!(
                        "step {k}, log {l}: state {code} is not one of 0..={} ({})",
                        LogStatus::ALL.len() - 1,
                        LogStatus::NAMES.join(", ")
                    ),
                )
            })?);
        }
        Ok(LogStep {
            time_s: info.time_s[k],
            element_xy: xy.chunks_exact(2).map(|p| [p[0], p[1]]).collect(),
            state,
        })
    }

    /// Time of each diagnostics row [s] (empty when the file has no `/diagnostics`).
    pub fn diagnostics_times(&self) -> &[f64] {
        &self.diagnostics_time_s
    }

    /// (name, units) of the diagnostics time series, sorted by name.
    #[cfg(test)]
    pub(crate) fn diagnostic_names(&self) -> &[(String, String)] {
        &self.diagnostic_names
    }

    /// The diagnostics time series `name`: one value per entry of
    /// [`diagnostics_times`](Self::diagnostics_times).
    pub fn diagnostic(&self, name: &str) -> Result<Series> {
        let path = format!("/diagnostics/{name}");
        if !self.diagnostic_names.iter().any(|(n, _)| n == name) {
            let have: Vec<&str> = self
                .diagnostic_names
                .iter()
                .map(|(n, _)| n.as_str())
                .collect();
            return Err(self.reader().err(
                &path,
                format!(
                    "missing; the diagnostics series in this file are: {}",
                    if have.is_empty() {
                        "none".to_string()
                    } else {
                        have.join(", ")
                    }
                ),
            ));
        }
        let mut s = self.series(&path)?;
        s.values.truncate(self.diagnostics_time_s.len());
        Ok(s)
    }

    /// Whether a dataset exists at `path` (e.g. `/diagnostics/centreline_level_reference`).
    pub fn has_dataset(&self, path: &str) -> bool {
        self.file.dataset(path).is_ok()
    }

    /// Any 1-D f64 dataset, e.g. the one-off `/diagnostics/centreline_level`.
    pub fn series(&self, path: &str) -> Result<Series> {
        let r = self.reader();
        let ds = r.dataset(path)?;
        if ds.ndim() != 1 {
            return Err(r.err(
                path,
                format!("has shape {:?}, expected a 1-D series", ds.shape()),
            ));
        }
        let values = ds
            .read_raw::<f64>()
            .map_err(|e| r.err(path, format!("cannot read as f64: {e}")))?;
        Ok(Series {
            path: path.to_string(),
            units: units_of(&ds),
            values,
        })
    }

    /// The scene TOML text stored in the root attribute `scene`.
    pub fn scene_text(&self) -> Option<&str> {
        self.scene_text.as_deref()
    }

    /// The folder the run's scene read its relative paths from, when the file records it.
    pub fn scene_dir(&self) -> Option<&Path> {
        self.scene_dir.as_deref()
    }

    /// The scene's `title`, when the scene text has one.
    pub fn title(&self) -> Option<String> {
        let table: toml::Table = self.scene_text.as_deref()?.parse().ok()?;
        table.get("title")?.as_str().map(str::to_string)
    }

    fn reader(&self) -> Reader<'_> {
        Reader {
            path: &self.path,
            file: &self.file,
        }
    }
}

fn nearest(times: &[f64], t: f64) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (k, &tk) in times.iter().enumerate() {
        let d = (tk - t).abs();
        if best.is_none_or(|(_, bd)| d < bd) {
            best = Some((k, d));
        }
    }
    best.map(|(k, _)| k)
}

fn units_of(ds: &h5::Dataset) -> String {
    ds.attr("units")
        .ok()
        .and_then(|a| a.read_scalar::<VarLenUnicode>().ok())
        .map(|s| s.as_str().to_string())
        .unwrap_or_default()
}

/// Reads with errors naming the file and the dataset.
struct Reader<'a> {
    path: &'a Path,
    file: &'a h5::File,
}

impl Reader<'_> {
    fn err(&self, dataset: &str, what: impl std::fmt::Display) -> Error {
        out_err(self.path, format!("{dataset}: {what}"))
    }

    fn dataset(&self, name: &str) -> Result<h5::Dataset> {
        self.file.dataset(name).map_err(|_| {
            self.err(
                name,
                "missing (is this a file written by `driftwood run`? see the layout in driftcore::output)",
            )
        })
    }

    fn attr_u64(&self, group: &str, name: &str) -> Result<u64> {
        let g = self
            .file
            .group(group)
            .map_err(|_| self.err(group, "missing group"))?;
        g.attr(name)
            .and_then(|a| a.read_scalar::<u64>())
            .map_err(|e| {
                self.err(
                    group,
                    format!("attribute `{name}` missing or not an integer: {e}"),
                )
            })
    }

    /// A whole f64 dataset of exactly `shape`.
    fn f64s(&self, name: &str, shape: &[usize]) -> Result<Vec<f64>> {
        let ds = self.dataset(name)?;
        if ds.shape() != shape {
            return Err(self.err(
                name,
                format!("has shape {:?}, expected {shape:?}", ds.shape()),
            ));
        }
        ds.read_raw::<f64>()
            .map_err(|e| self.err(name, format!("cannot read as f64: {e}")))
    }

    fn f64s_1d(&self, name: &str) -> Result<Vec<f64>> {
        let ds = self.dataset(name)?;
        if ds.ndim() != 1 {
            return Err(self.err(name, format!("has shape {:?}, expected 1-D", ds.shape())));
        }
        ds.read_raw::<f64>()
            .map_err(|e| self.err(name, format!("cannot read as f64: {e}")))
    }

    /// Checks that a time-dependent dataset is `(>= nt, frame...)`.
    fn check_frame_shape(
        &self,
        name: &str,
        ds: &h5::Dataset,
        nt: usize,
        frame: &[usize],
    ) -> Result<()> {
        let shape = ds.shape();
        if shape.len() != frame.len() + 1 || shape[1..] != *frame || shape[0] < nt {
            return Err(self.err(
                name,
                format!(
                    "has shape {shape:?}, expected ({nt} or more, {})",
                    frame
                        .iter()
                        .map(|d| d.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        Ok(())
    }

    /// Time level `k` of a `(nt, a, b)` f64 dataset, C-ordered.
    fn frame(&self, name: &str, k: usize, nt: usize, frame: &[usize; 2]) -> Result<Vec<f64>> {
        let ds = self.dataset(name)?;
        self.check_frame_shape(name, &ds, nt, frame)?;
        let a = ds
            .read_slice_2d::<f64, _>((k, .., ..))
            .map_err(|e| self.err(name, format!("cannot read step {k}: {e}")))?;
        Ok(a.iter().copied().collect())
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{cell_value, flow_fields, flow_frame, layout, NI, NJ};
    use super::super::{GridData, LogFrame, OutputWriter};
    use super::*;
    use crate::diagnostics::Diagnostic;

    /// Writes a run with 3 flow steps, 2 log steps (2 logs, 3 + 2 elements), 3 diagnostics
    /// rows of two series and one one-off series.
    fn write_run(path: &Path, with_logs: bool) {
        let mut x = vec![];
        let mut y = vec![];
        for i in 0..=NI {
            for j in 0..=NJ {
                x.push(2.0 * i as f64);
                y.push(0.5 * j as f64);
            }
        }
        let cells: Vec<f64> = (0..NI * NJ).map(|c| -0.01 * c as f64).collect();
        let ones = vec![1.0; NI * NJ];
        let grid = GridData {
            ni: NI,
            nj: NJ,
            x_nodes: &x,
            y_nodes: &y,
            z_bed: &cells,
            area: &ones,
            x_cells: &ones,
            y_cells: &ones,
        };
        let classes = vec!["cedar".to_string(), "pine".to_string()];
        let layout = layout(&classes);
        let scene = "title = \"Two logs\"\n[grid]\nkind = \"straight\"\n";
        let mut w = OutputWriter::create(
            path,
            &grid,
            with_logs.then_some(&layout),
            scene,
            "test",
            &[("logs_trapped", "1"), ("accumulation_rate", "s-1")],
        )
        .unwrap();
        for k in 0..3 {
            let f = flow_fields(k);
            w.write_flow(&flow_frame(10.0 * k as f64, &f)).unwrap();
            let now = [
                Diagnostic::new("logs_trapped", "1", k as f64),
                Diagnostic::new("accumulation_rate", "s-1", 0.5 * k as f64),
            ];
            w.write_diagnostics(10.0 * k as f64, &now).unwrap();
        }
        if with_logs {
            for k in 0..2 {
                let kf = k as f64;
                let el: Vec<[f64; 2]> = (0..5).map(|e| [kf + e as f64, -(e as f64)]).collect();
                w.write_logs(&LogFrame {
                    time_s: 15.0 * kf,
                    x: &[kf, kf],
                    y: &[0.0, 0.0],
                    theta: &[0.0, 0.0],
                    vx: &[0.0, 0.0],
                    vy: &[0.0, 0.0],
                    omega: &[0.0, 0.0],
                    state: &[LogStatus::ALL[k], LogStatus::Trapped],
                    element_xy: &el,
                })
                .unwrap();
            }
        }
        w.write_series("diagnostics", "centreline_level", "m", &[1.0, 0.9, 0.8])
            .unwrap();
        w.close().unwrap();
    }

    /// A run written by [`write_run`] into a new temporary directory (removed when dropped).
    fn written_run(with_logs: bool) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.h5");
        write_run(&path, with_logs);
        (dir, path)
    }

    /// Removes the object `name` from the file at `path`.
    fn unlink(path: &Path, name: &str) {
        let f = h5::File::with_options()
            .with_fapl(|p| p.file_locking(false))
            .open_rw(path)
            .unwrap();
        f.unlink(name).unwrap();
    }

    fn message(e: Error) -> String {
        match e {
            Error::Output { message, .. } => message,
            other => panic!("expected Error::Output, got {other:?}"),
        }
    }

    #[test]
    fn reads_back_what_the_writer_wrote() {
        let (_dir, path) = written_run(true);
        let run = RunFile::open(&path).unwrap();
        assert_eq!(run.title().as_deref(), Some("Two logs"));
        let g = run.grid();
        assert_eq!((g.ni, g.nj), (NI, NJ));
        assert_eq!(g.x.len(), (NI + 1) * (NJ + 1));
        assert_eq!(g.x[2 * (NJ + 1) + 1], 4.0);
        assert_eq!(g.y[2 * (NJ + 1) + 1], 0.5);
        assert_eq!(g.z_bed[4], -0.04);
        assert_eq!(run.flow_times(), [0.0, 10.0, 20.0]);
        assert_eq!(run.nearest_flow_step(12.0), Some(1));
        let f = run.flow_frame(2).unwrap();
        assert_eq!(f.time_s, 20.0);
        for c in 0..NI * NJ {
            assert_eq!(f.depth[c], cell_value(0, 2, c));
            assert_eq!(f.u[c], cell_value(1, 2, c));
            assert_eq!(f.v[c], cell_value(2, 2, c));
            assert_eq!(f.level[c], cell_value(3, 2, c));
        }
        let logs = run.logs().unwrap();
        assert_eq!(logs.n_logs, 2);
        assert_eq!(logs.element_log, [0, 0, 0, 1, 1]);
        assert_eq!(logs.element_diameter, [0.02, 0.03]);
        assert_eq!(run.log_times(), [0.0, 15.0]);
        let l = run.log_frame(1).unwrap();
        assert_eq!(l.time_s, 15.0);
        assert_eq!(l.state, [LogStatus::Grounded, LogStatus::Trapped]);
        assert_eq!(l.element_xy[4], [5.0, -4.0]);
        assert_eq!(run.diagnostics_times(), [0.0, 10.0, 20.0]);
        let names: Vec<(&str, &str)> = run
            .diagnostic_names()
            .iter()
            .map(|(n, u)| (n.as_str(), u.as_str()))
            .collect();
        assert_eq!(names, [("accumulation_rate", "s-1"), ("logs_trapped", "1")]);
        let a = run.diagnostic("accumulation_rate").unwrap();
        assert_eq!(a.values, [0.0, 0.5, 1.0]);
        assert_eq!(a.units, "s-1");
        let c = run.series("/diagnostics/centreline_level").unwrap();
        assert_eq!((c.values, c.units.as_str()), (vec![1.0, 0.9, 0.8], "m"));
        assert!(run.has_dataset("/diagnostics/centreline_level"));
        assert!(!run.has_dataset("/diagnostics/centreline_level_reference"));
    }

    #[test]
    fn missing_parts_are_errors_naming_file_and_dataset() {
        let (dir, path) = written_run(false);
        let run = RunFile::open(&path).unwrap();
        assert!(run.logs().is_none());
        let m = message(run.log_frame(0).unwrap_err());
        assert!(m.contains("/logs") && m.contains("no driftwood"), "{m}");
        let m = message(run.flow_frame(3).unwrap_err());
        assert!(m.contains("step 3") && m.contains("holds 3"), "{m}");
        let m = message(run.diagnostic("backwater_rise").unwrap_err());
        assert!(
            m.contains("/diagnostics/backwater_rise") && m.contains("accumulation_rate"),
            "{m}"
        );
        let m = message(run.series("/diagnostics/nothing").unwrap_err());
        assert!(m.contains("/diagnostics/nothing: missing"), "{m}");
        drop(run);

        // Remove /flow/h: opening still works, reading a frame names the dataset.
        unlink(&path, "flow/h");
        let run = RunFile::open(&path).unwrap();
        let m = message(run.flow_frame(0).unwrap_err());
        assert!(m.contains("/flow/h: missing"), "{m}");
        drop(run);
        unlink(&path, "grid/y");
        let e = RunFile::open(&path).unwrap_err();
        assert!(e.to_string().contains("run.h5"), "{e}");
        assert!(message(e).contains("/grid/y: missing"));

        let absent = dir.path().join("absent.h5");
        let e = RunFile::open(&absent).unwrap_err();
        assert!(e.to_string().contains("absent.h5"), "{e}");
        let text = dir.path().join("notes.h5");
        std::fs::write(&text, "not hdf5").unwrap();
        let m = message(RunFile::open(&text).unwrap_err());
        assert!(m.contains("not an HDF5 file"), "{m}");
        let m = message(RunFile::open(dir.path()).unwrap_err());
        assert!(m.contains("directory"), "{m}");
    }

    #[test]
    fn nearest_picks_the_closest_and_the_earlier_on_a_tie() {
        let t = [0.0, 10.0, 20.0];
        assert_eq!(nearest(&t, -5.0), Some(0));
        assert_eq!(nearest(&t, 14.9), Some(1));
        assert_eq!(nearest(&t, 15.0), Some(1));
        assert_eq!(nearest(&t, 99.0), Some(2));
        assert_eq!(nearest(&[], 1.0), None);
    }
}
