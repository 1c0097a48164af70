//! Run output: one HDF5 file per run, readable by h5py, plus an XDMF sidecar so that
//! ParaView opens it as a time series.
//!
//! [`OutputWriter`] knows nothing of the solver. The caller hands it plain slices
//! ([`GridData`], [`FlowFrame`], [`LogLayout`], [`LogFrame`], diagnostics rows) and it checks
//! their sizes, appends them and flushes the file after every saved step.
//!
//! # File layout
//!
//! `ni × nj` cells, `(ni+1) × (nj+1)` nodes; `i` runs downstream, `j` from the left bank to
//! the right bank. Arrays are stored C-ordered (last index fastest), so `h[k, i, j]` in h5py
//! is time level `k`, cell `(i, j)`. Every dataset has a `units` attribute (UDUNITS
//! spelling: `m`, `m s-1`, `m2`, `s`, `rad`, `1` for dimensionless) and most a `long_name`.
//!
//! | path | shape | type | units | content |
//! |---|---|---|---|---|
//! | `/` attributes | | string | | `scene` (the scene TOML text), `scene_dir` (the folder its relative paths are read from, [`OutputWriter::write_scene_dir`]), `program_version`, `created_by`, and whatever the run adds with [`OutputWriter::set_attribute`] (e.g. a run summary) |
//! | `/` attribute `layout_version` | scalar | u32 | | version of this layout (currently 2) |
//! | `/i`, `/j`, `/i_node`, `/j_node` | (ni,), (nj,), (ni+1,), (nj+1,) | f32 | 1 | bare dimensions of cells and nodes (no values; see "netCDF view" below) |
//! | `/grid` attributes | scalar | u64 | | `ni`, `nj` |
//! | `/grid/x`, `/grid/y` | (ni+1, nj+1) | f64 | m | node coordinates |
//! | `/grid/z_b` | (ni, nj) | f64 | m | bed elevation per cell |
//! | `/grid/area` | (ni, nj) | f64 | m2 | cell area |
//! | `/grid/x_c`, `/grid/y_c` | (ni, nj) | f64 | m | cell centroids |
//! | `/flow/time` | (nt,) | f64 | s | time of each saved flow step |
//! | `/flow/x_c`, `/flow/y_c` | (ni, nj) | f64 | m | hard links to `/grid/x_c`, `/grid/y_c` (the same datasets) |
//! | `/flow/h` | (nt, ni, nj) | f64 | m | water depth |
//! | `/flow/u`, `/flow/v` | (nt, ni, nj) | f64 | m s-1 | depth-averaged velocity, Cartesian |
//! | `/flow/z_s` | (nt, ni, nj) | f64 | m | water-surface elevation z_b + h |
//! | `/flow/U`, `/flow/V` | (nt, ni, nj) | f64 | s-1 | contravariant velocity (eq. 14), ξ and η counted in cells |
//! | `/logs` attribute `n_logs` | scalar | u64 | | number of logs (all that will ever be supplied) |
//! | `/logs/element_offsets` | (n_elem, 2) | f64 | m | element centres in the body frame of their log, log after log |
//! | `/logs/first_element` | (n_logs+1,) | u64 | 1 | elements of log `l` are `first_element[l] .. first_element[l+1]` |
//! | `/logs/element_log` | (n_elem,) | u64 | 1 | the log each element belongs to |
//! | `/logs/element_diameter` | (n_logs,) | f64 | m | element diameter of each log |
//! | `/logs/class` | (n_logs,) | string | 1 | log class (scene name of the log type) |
//! | `/logs/log`, `/logs/log_edge`, `/logs/element`, `/logs/xy` | (n_logs,), (n_logs+1,), (n_elem,), (2,) | f32 | 1 | bare dimensions |
//! | `/logs/time` | (nt_logs,) | f64 | s | time of each saved log step |
//! | `/logs/x`, `/logs/y` | (nt_logs, n_logs) | f64 | m | centre of mass |
//! | `/logs/theta` | (nt_logs, n_logs) | f64 | rad | orientation, counter-clockwise from x |
//! | `/logs/vx`, `/logs/vy` | (nt_logs, n_logs) | f64 | m s-1 | velocity |
//! | `/logs/omega` | (nt_logs, n_logs) | f64 | rad s-1 | angular velocity |
//! | `/logs/state` | (nt_logs, n_logs) | u8 | 1 | 0 floating, 1 grounded, 2 trapped, 3 passed, 4 not yet supplied (attributes `flag_values`, `flag_meanings`) |
//! | `/logs/elements` | (nt_logs, n_elem, 2) | f64 | m | world (x, y) of every element |
//! | `/diagnostics/time` | (nd,) | f64 | s | time of each diagnostics row |
//! | `/diagnostics/<name>` | (nd,) | f64 | as given | one per diagnostic the run declares (budgets, counts, accumulation rate, ...) |
//! | `/<group>/<name>` | (n,) | f64 | as given | one-off series, e.g. `/diagnostics/centreline_level` ([`OutputWriter::write_series`]) |
//! | `/checkpoint` attributes | scalar | string, u32 | | `format` = "driftwood checkpoint", `format_version` |
//! | `/checkpoint/slot_0`, `/checkpoint/slot_1` | (n,) | u8 | | the run's state, framed, written in turn (the `checkpoint` module; [`crate::checkpoint`]) |
//!
//! `/logs` exists only when the run has driftwood. The series written at the end of a run
//! are `/diagnostics/centreline_s` (m, distance along the centreline) and, over it,
//! `centreline_level` and `centreline_level_reference`.
//!
//! # netCDF view
//!
//! Every axis of every dataset in `/grid`, `/flow`, `/logs` and `/diagnostics` carries an
//! HDF5 dimension scale (the `dims` module), so netCDF-4 readers see named dimensions:
//! `xr.open_dataset(path, group="flow", engine="h5netcdf")` gives `h`, `u`, `v`, `z_s`, `U`,
//! `V` over `(time, i, j)` with the coordinates `time` and `x_c`, `y_c` (the CF attribute
//! `coordinates = "x_c y_c"`), `/grid` has `x`, `y` over `(i_node, j_node)` and the cell
//! arrays over `(i, j)`, `/logs` has the pose series over `(time, log)` with the coordinate
//! `class`, `elements` over `(time, element, xy)`, and `/diagnostics` its series over `time`.
//! `time` is a coordinate variable in each of `/flow`, `/logs` and `/diagnostics` (they are
//! saved on different schedules); `i`, `j`, `i_node`, `j_node` live in the root group, where
//! every group sees them. Units follow UDUNITS, so xarray leaves `time` (units `s`) as
//! seconds. The time axes are resizable and the
//! datasets are chunked along time (one chunk per flow step; log and diagnostics chunks hold
//! several steps of about 64 KiB in all). No compression filter is used, so any HDF5
//! reader opens the file.
//!
//! # Crash safety
//!
//! Each `write_*` call writes the data, extends the step's `time` dataset last, flushes
//! (`H5Fflush`), and only then rewrites the sidecar. So:
//! - a run that is killed leaves a `.h5` file that opens and holds every finished step, and
//!   a sidecar that lists only those steps;
//! - the length of `/flow/time` (`/logs/time`, `/diagnostics/time`) is the number of
//!   complete steps. If a run dies inside a write, a data dataset may be one level longer
//!   than its `time`; ignore levels past `len(time)`.
//!
//! While a run is writing, HDF5's file lock keeps other programs from opening the file with
//! default settings. To watch a live run, open it without locking: h5py
//! `h5py.File(path, "r", locking=False)`, or set `HDF5_USE_FILE_LOCKING=FALSE` for
//! ParaView. What such a reader sees is consistent as of the last flush.
//!
//! # Resuming
//!
//! [`OutputWriter::reopen`] opens the file of an earlier run for appending: the time axes are
//! cut back to the steps of the checkpoint the run resumes from (a resize along time; the
//! steps after it are written again), the one-off series and `run_summary` of a finished run
//! are removed, the `scene` attribute is replaced (a resumed run may have a later end time).
//! `/checkpoint` is written only by `OutputWriter::write_checkpoint`, into the slot that does
//! not hold the latest state, so a killed write never spoils the state before it.
//!
//! # XDMF sidecar
//!
//! Next to `run.h5`, `run.xmf` (XDMF 3) holds a temporal collection `flow` with one
//! uniform grid per saved flow step: topology `2DSMesh`, geometry `X_Y` from `/grid/x` and
//! `/grid/y`, and cell attributes `z_b` and `h`, `u`, `v`, `z_s`, `U`, `V` read as
//! hyperslabs at time index `k`. With driftwood there is a second temporal collection
//! `logs` of `Polyvertex` grids, the points being `/logs/elements` at time index `k`. The
//! sidecar names the `.h5` file by its bare file name, so keep the two files together.
//! Open `run.xmf` in ParaView (the "Xdmf3 Reader" or "XDMF Reader").
//!
//! # Existing files
//!
//! [`OutputWriter::create`] overwrites an existing file at the path (and its sidecar), once
//! all arguments have been checked; it refuses when another program holds the file open.
//! See its docs for the details.
//!
//! A run checks all its output paths first, with [`check_output_paths`], before the spin-up
//! and before anything is written: the `.h5`, `.xmf` and `.csv` must be three different files,
//! none of them an input (the scene, its node file), none a directory, each in an existing
//! directory where it can be written. So a run that fails on its scene or its paths leaves
//! every existing file as it was. Once the run has started, the output is its record: a
//! failure or a kill leaves the steps saved so far (not the old file).

pub(crate) mod checkpoint;
mod csv;
mod dims;
mod hdf5;
mod paths;
mod read;
mod xdmf;

pub(crate) use self::csv::CsvWriter;
pub use self::hdf5::LogLayout;
pub(crate) use self::hdf5::{
    FlowFrame, GridData, KeptSteps, LogFrame, OutputWriter, LAYOUT_VERSION,
};
pub use self::paths::{check_output_files, check_output_paths, OutputPaths};
pub use self::read::{FlowStep, GridNodes, LogInfo, LogStep, RunFile, Series};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::{Diagnostic, LogStatus};
    use ::hdf5 as h5;
    use h5::types::VarLenUnicode;
    use std::path::{Path, PathBuf};
    use std::sync::{RwLock, RwLockReadGuard, RwLockWriteGuard};

    /// HDF5 opens files without `O_CLOEXEC`, so a child process spawned by one test inherits
    /// the descriptors (and the locks) of the files other tests have open at that moment.
    /// Tests that touch HDF5 files share this lock; the test that spawns a child takes it
    /// exclusively.
    static SPAWN: RwLock<()> = RwLock::new(());

    fn shared() -> RwLockReadGuard<'static, ()> {
        SPAWN.read().unwrap_or_else(|e| e.into_inner())
    }

    /// The path `name` in a new temporary directory (removed when it is dropped), with the
    /// [`shared`] lock held.
    fn temp_file(name: &str) -> (RwLockReadGuard<'static, ()>, tempfile::TempDir, PathBuf) {
        let serial = shared();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(name);
        (serial, dir, path)
    }

    fn exclusive() -> RwLockWriteGuard<'static, ()> {
        SPAWN.write().unwrap_or_else(|e| e.into_inner())
    }

    // Shared with the tests of `read.rs`.
    pub(super) const NI: usize = 3;
    pub(super) const NJ: usize = 2;

    struct Grid {
        x: Vec<f64>,
        y: Vec<f64>,
        zb: Vec<f64>,
        area: Vec<f64>,
        xc: Vec<f64>,
        yc: Vec<f64>,
    }

    fn grid() -> Grid {
        let mut g = Grid {
            x: vec![],
            y: vec![],
            zb: vec![],
            area: vec![],
            xc: vec![],
            yc: vec![],
        };
        for i in 0..=NI {
            for j in 0..=NJ {
                g.x.push(2.0 * i as f64);
                g.y.push(0.5 * j as f64 + 0.1 * i as f64);
            }
        }
        for i in 0..NI {
            for j in 0..NJ {
                g.zb.push(-0.01 * i as f64 + 0.001 * j as f64);
                g.area.push(1.0);
                g.xc.push(2.0 * i as f64 + 1.0);
                g.yc.push(0.5 * j as f64 + 0.25 + 0.1 * i as f64 + 0.05);
            }
        }
        g
    }

    /// A writer of the test grid without logs, title or diagnostics.
    fn flow_only(path: &Path, g: &Grid) -> crate::Result<OutputWriter> {
        OutputWriter::create(path, &grid_data(g), None, "", "t", &[])
    }

    fn grid_data(g: &Grid) -> GridData<'_> {
        GridData {
            ni: NI,
            nj: NJ,
            x_nodes: &g.x,
            y_nodes: &g.y,
            z_bed: &g.zb,
            area: &g.area,
            x_cells: &g.xc,
            y_cells: &g.yc,
        }
    }

    /// Distinct value per (field, step, cell) so any mix-up shows.
    pub(super) fn cell_value(field: usize, k: usize, c: usize) -> f64 {
        100.0 * field as f64 + 10.0 * k as f64 + 0.01 * c as f64
    }

    pub(super) fn flow_fields(k: usize) -> Vec<Vec<f64>> {
        (0..6)
            .map(|f| (0..NI * NJ).map(|c| cell_value(f, k, c)).collect())
            .collect()
    }

    /// The frame of the six fields `f` ([`flow_fields`]) at `time_s`.
    pub(super) fn flow_frame(time_s: f64, f: &[Vec<f64>]) -> FlowFrame<'_> {
        FlowFrame {
            time_s,
            depth: &f[0],
            u: &f[1],
            v: &f[2],
            level: &f[3],
            u_contra: &f[4],
            v_contra: &f[5],
        }
    }

    fn write_flow_step(w: &mut OutputWriter, k: usize) {
        let f = flow_fields(k);
        w.write_flow(&flow_frame(0.5 * k as f64, &f)).unwrap();
    }

    // Two logs: 3 and 2 elements.
    const FIRST: [usize; 3] = [0, 3, 5];
    const OFFSETS: [[f64; 2]; 5] = [
        [-0.1, 0.0],
        [0.0, 0.0],
        [0.1, 0.0],
        [-0.05, 0.0],
        [0.05, 0.0],
    ];

    pub(super) fn layout(classes: &[String]) -> LogLayout<'_> {
        LogLayout {
            n_logs: 2,
            element_offsets: &OFFSETS,
            first_element: &FIRST,
            element_diameter: &[0.02, 0.03],
            class_name: classes,
        }
    }

    fn write_log_step(w: &mut OutputWriter, k: usize) -> crate::error::Result<()> {
        let kf = k as f64;
        let elements: Vec<[f64; 2]> = (0..5).map(|e| [kf + e as f64, -(e as f64)]).collect();
        w.write_logs(&LogFrame {
            time_s: 0.25 * kf,
            x: &[kf, kf + 1.0],
            y: &[0.5, 0.6],
            theta: &[0.1 * kf, 0.2],
            vx: &[1.0, 1.1],
            vy: &[0.0, -0.1],
            omega: &[0.0, 0.01],
            state: &[LogStatus::ALL[k % 5], LogStatus::NotSupplied],
            element_xy: &elements,
        })
    }

    fn str_attr(loc: &h5::Location, name: &str) -> String {
        loc.attr(name)
            .unwrap()
            .read_scalar::<VarLenUnicode>()
            .unwrap()
            .as_str()
            .to_string()
    }

    /// All values of the dataset `name` of `g`.
    fn read<T: h5::H5Type>(g: &h5::Group, name: &str) -> Vec<T> {
        g.dataset(name).unwrap().read_raw::<T>().unwrap()
    }

    /// Every dataset in the file, by full path.
    fn all_datasets(g: &h5::Group, out: &mut Vec<h5::Dataset>) {
        out.extend(g.datasets().unwrap());
        for sub in g.groups().unwrap() {
            all_datasets(&sub, out);
        }
    }

    /// (declared Dimensions, dataset path) of every `Format="HDF"` data item in the sidecar,
    /// checking that each refers to `h5_name`.
    fn hdf_items(xmf: &str, h5_name: &str) -> Vec<(Vec<usize>, String)> {
        let mut items = Vec::new();
        for line in xmf.lines().filter(|l| l.contains("Format=\"HDF\"")) {
            let dims = line
                .split("Dimensions=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap();
            let dims = dims.split(' ').map(|d| d.parse().unwrap()).collect();
            let text = line.split('>').nth(1).unwrap().split('<').next().unwrap();
            let (file, path) = text.split_once(':').unwrap();
            assert_eq!(file, h5_name);
            items.push((dims, path.to_string()));
        }
        items
    }

    /// The sidecar lists exactly `flow` flow steps and `logs` log steps, and every dataset it
    /// names exists in the file with the declared shape.
    fn check_sidecar(h5_path: &Path, flow: usize, logs: Option<usize>) {
        let xmf = std::fs::read_to_string(h5_path.with_extension("xmf")).unwrap();
        let (flow_part, log_part) = match xmf.split_once("<Grid Name=\"logs\"") {
            Some((a, b)) => (a, Some(b)),
            None => (xmf.as_str(), None),
        };
        assert_eq!(flow_part.matches("<Time Value=").count(), flow);
        assert_eq!(flow_part.matches("TopologyType=\"2DSMesh\"").count(), flow);
        assert_eq!(log_part.map(|p| p.matches("<Time Value=").count()), logs);
        assert!(xmf.trim_end().ends_with("</Xdmf>"));
        let name = h5_path.file_name().unwrap().to_str().unwrap();
        let file = h5::File::open(h5_path).unwrap();
        let items = hdf_items(&xmf, name);
        assert_eq!(items.len(), flow * 9 + logs.unwrap_or(0));
        for (dims, path) in items {
            let ds = file
                .dataset(&path)
                .unwrap_or_else(|e| panic!("{path}: {e}"));
            assert_eq!(ds.shape(), dims, "{path}");
        }
    }

    #[test]
    fn round_trip_of_grid_flow_logs_and_diagnostics() {
        let (_serial, _dir, path) = temp_file("run.h5");
        let g = grid();
        let classes = vec!["cedar".to_string(), "pine".to_string()];
        // Large enough to need the global heap / dense attribute storage.
        let scene = format!("[grid]\nni = 3\n# {}\n", "x".repeat(200_000));
        let mut w = OutputWriter::create(
            &path,
            &grid_data(&g),
            Some(&layout(&classes)),
            &scene,
            "0.1.0-test",
            &[("water_volume", "m3"), ("n_trapped", "1")],
        )
        .unwrap();
        assert_eq!(w.path(), path.as_path());
        check_sidecar(&path, 0, Some(0));
        for k in 0..3 {
            write_flow_step(&mut w, k);
            let now = [
                Diagnostic::new("water_volume", "m3", 10.0 + k as f64),
                Diagnostic::new("n_trapped", "1", k as f64),
            ];
            w.write_diagnostics(0.5 * k as f64, &now).unwrap();
        }
        for k in 0..2 {
            write_log_step(&mut w, k).unwrap();
        }
        w.set_attribute("summary", "first").unwrap();
        w.set_attribute("summary", "steps = 3").unwrap();
        w.write_series("diagnostics", "centreline_level", "m", &[1.0, 0.9, 0.8])
            .unwrap();
        w.write_series("/extra/deep/", "s", "1", &[]).unwrap();
        w.close().unwrap();

        let file = h5::File::open(&path).unwrap();
        assert_eq!(str_attr(&file, "scene"), scene);
        assert_eq!(str_attr(&file, "program_version"), "0.1.0-test");
        assert!(str_attr(&file, "created_by").contains("0.1.0-test"));
        assert_eq!(str_attr(&file, "summary"), "steps = 3");
        assert_eq!(
            file.attr("layout_version")
                .unwrap()
                .read_scalar::<u32>()
                .unwrap(),
            LAYOUT_VERSION
        );

        let grid_g = file.group("grid").unwrap();
        assert_eq!(
            grid_g.attr("ni").unwrap().read_scalar::<u64>().unwrap(),
            NI as u64
        );
        for (name, want, shape) in [
            ("x", &g.x, [NI + 1, NJ + 1]),
            ("y", &g.y, [NI + 1, NJ + 1]),
            ("z_b", &g.zb, [NI, NJ]),
            ("area", &g.area, [NI, NJ]),
            ("x_c", &g.xc, [NI, NJ]),
            ("y_c", &g.yc, [NI, NJ]),
        ] {
            let ds = grid_g.dataset(name).unwrap();
            assert_eq!(ds.shape(), shape, "{name}");
            assert_eq!(&ds.read_raw::<f64>().unwrap(), want, "{name}");
        }
        // Index convention: /grid/y[i, j] is node i*(nj+1)+j.
        let y = grid_g.dataset("y").unwrap().read_2d::<f64>().unwrap();
        assert_eq!(y[[2, 1]], g.y[2 * (NJ + 1) + 1]);

        let flow = file.group("flow").unwrap();
        assert_eq!(read::<f64>(&flow, "time"), vec![0.0, 0.5, 1.0]);
        for (f, name) in ["h", "u", "v", "z_s", "U", "V"].into_iter().enumerate() {
            let ds = flow.dataset(name).unwrap();
            assert_eq!(ds.shape(), [3, NI, NJ], "{name}");
            assert_eq!(ds.chunk(), Some(vec![1, NI, NJ]), "{name}");
            let all = ds.read_raw::<f64>().unwrap();
            for k in 0..3 {
                for c in 0..NI * NJ {
                    assert_eq!(
                        all[k * NI * NJ + c],
                        cell_value(f, k, c),
                        "{name} k={k} c={c}"
                    );
                }
            }
        }
        assert_eq!(str_attr(&flow.dataset("u").unwrap(), "units"), "m s-1");

        let logs = file.group("logs").unwrap();
        assert_eq!(
            logs.attr("n_logs").unwrap().read_scalar::<u64>().unwrap(),
            2
        );
        assert_eq!(read::<f64>(&logs, "time"), vec![0.0, 0.25]);
        for name in ["x", "y", "theta", "vx", "vy", "omega", "state"] {
            assert_eq!(logs.dataset(name).unwrap().shape(), [2, 2], "{name}");
        }
        assert_eq!(read::<f64>(&logs, "x"), vec![0.0, 1.0, 1.0, 2.0]);
        assert_eq!(read::<u8>(&logs, "state"), vec![0, 4, 1, 4]);
        assert_eq!(
            str_attr(&logs.dataset("state").unwrap(), "flag_meanings"),
            "floating grounded trapped passed not_supplied"
        );
        let el = logs.dataset("elements").unwrap();
        assert_eq!(el.shape(), [2, 5, 2]);
        let el = el.read_raw::<f64>().unwrap();
        assert_eq!(&el[10..14], &[1.0, 0.0, 2.0, -1.0]); // step 1, elements 0 and 1
        let offs = logs.dataset("element_offsets").unwrap();
        assert_eq!(offs.shape(), [5, 2]);
        assert_eq!(offs.read_raw::<f64>().unwrap()[4], 0.1);
        assert_eq!(read::<u64>(&logs, "first_element"), vec![0, 3, 5]);
        assert_eq!(read::<u64>(&logs, "element_log"), vec![0, 0, 0, 1, 1]);
        assert_eq!(read::<f64>(&logs, "element_diameter"), vec![0.02, 0.03]);
        let cls = read::<VarLenUnicode>(&logs, "class");
        assert_eq!(
            cls.iter().map(|c| c.as_str()).collect::<Vec<_>>(),
            ["cedar", "pine"]
        );

        let diag = file.group("diagnostics").unwrap();
        assert_eq!(read::<f64>(&diag, "time"), vec![0.0, 0.5, 1.0]);
        assert_eq!(read::<f64>(&diag, "water_volume"), vec![10.0, 11.0, 12.0]);
        assert_eq!(
            str_attr(&diag.dataset("water_volume").unwrap(), "units"),
            "m3"
        );
        assert_eq!(read::<f64>(&diag, "n_trapped"), vec![0.0, 1.0, 2.0]);
        assert_eq!(read::<f64>(&diag, "centreline_level"), vec![1.0, 0.9, 0.8]);
        assert_eq!(file.dataset("extra/deep/s").unwrap().shape(), [0]);

        let mut sets = Vec::new();
        all_datasets(&file, &mut sets);
        assert!(sets.len() >= 30, "{}", sets.len());
        for ds in &sets {
            assert!(ds.attr("units").is_ok(), "{} has no units", ds.name());
        }
        drop(file);
        check_sidecar(&path, 3, Some(2));
    }

    /// The full path of the dataset an object reference points to.
    fn target(file: &h5::File, r: &h5::ObjectReference1) -> String {
        match file.dereference(r).unwrap() {
            h5::ReferencedObject::Dataset(ds) => ds.name(),
            other => panic!("a reference to {other:?}"),
        }
    }

    /// The scales attached to each axis of `path` (from its `DIMENSION_LIST`).
    fn dimension_list(file: &h5::File, path: &str) -> Vec<String> {
        let ds = file.dataset(path).unwrap();
        ds.attr("DIMENSION_LIST")
            .unwrap()
            .read_raw::<h5::types::VarLenArray<h5::ObjectReference1>>()
            .unwrap()
            .iter()
            .map(|refs| {
                assert_eq!(refs.len(), 1, "{path}: one scale per axis");
                target(file, &refs[0])
            })
            .collect()
    }

    fn fixed_attr(loc: &h5::Location, name: &str) -> String {
        loc.attr(name)
            .unwrap()
            .read_scalar::<h5::types::FixedAscii<80>>()
            .unwrap()
            .as_str()
            .to_string()
    }

    /// The netCDF-4 view (what xarray's h5netcdf engine reads): every dataset of `/grid`,
    /// `/flow`, `/logs` and `/diagnostics` has a dimension scale on every axis, each scale
    /// lists the datasets attached to it back, and the cell fields name their coordinates.
    #[test]
    fn dimension_scales_and_coordinates_label_every_axis() {
        let (_serial, _dir, path) = temp_file("dims.h5");
        let g = grid();
        let classes = vec!["cedar".to_string(), "pine".to_string()];
        let mut w = OutputWriter::create(
            &path,
            &grid_data(&g),
            Some(&layout(&classes)),
            "",
            "t",
            &[("water_volume", "m3")],
        )
        .unwrap();
        write_flow_step(&mut w, 0);
        write_log_step(&mut w, 0).unwrap();
        w.write_diagnostics(0.0, &[Diagnostic::new("water_volume", "m3", 1.0)])
            .unwrap();
        w.write_series("diagnostics", "centreline_s", "m", &[0.0, 1.0])
            .unwrap();
        w.write_series_along(
            "diagnostics",
            "centreline_level",
            "m",
            &[2.0, 1.5],
            "centreline_s",
        )
        .unwrap();
        assert!(w
            .write_series_along("diagnostics", "bad", "m", &[1.0], "centreline_s")
            .unwrap_err()
            .to_string()
            .contains("with 1 values"));
        w.close().unwrap();

        let file = h5::File::open(&path).unwrap();
        let expect: &[(&str, &[&str])] = &[
            ("/grid/x", &["/i_node", "/j_node"]),
            ("/grid/z_b", &["/i", "/j"]),
            ("/grid/y_c", &["/i", "/j"]),
            ("/flow/h", &["/flow/time", "/i", "/j"]),
            ("/flow/V", &["/flow/time", "/i", "/j"]),
            ("/flow/x_c", &["/i", "/j"]),
            ("/logs/theta", &["/logs/time", "/logs/log"]),
            ("/logs/state", &["/logs/time", "/logs/log"]),
            (
                "/logs/elements",
                &["/logs/time", "/logs/element", "/logs/xy"],
            ),
            ("/logs/element_offsets", &["/logs/element", "/logs/xy"]),
            ("/logs/first_element", &["/logs/log_edge"]),
            ("/logs/class", &["/logs/log"]),
            ("/diagnostics/water_volume", &["/diagnostics/time"]),
            (
                "/diagnostics/centreline_level",
                &["/diagnostics/centreline_s"],
            ),
        ];
        for (ds, scales) in expect {
            assert_eq!(dimension_list(&file, ds), *scales, "{ds}");
        }
        // the lengths are those of the axes
        for (name, len) in [("i", NI), ("j", NJ), ("i_node", NI + 1), ("j_node", NJ + 1)] {
            let d = file.dataset(name).unwrap();
            assert_eq!(d.shape(), [len], "{name}");
            assert_eq!(fixed_attr(&d, "CLASS"), "DIMENSION_SCALE");
            assert_eq!(
                fixed_attr(&d, "NAME"),
                format!("{}{len:10}", dims::NOT_A_VARIABLE),
                "{name} is a bare dimension"
            );
        }
        let time = file.dataset("flow/time").unwrap();
        assert_eq!(fixed_attr(&time, "NAME"), "time", "a coordinate variable");
        let refs = time
            .attr("REFERENCE_LIST")
            .unwrap()
            .read_raw::<dims::Attachment>()
            .unwrap();
        let back: Vec<(String, i32)> = refs
            .iter()
            .map(|a| (target(&file, &a.dataset), a.dimension))
            .collect();
        let want: Vec<(String, i32)> = ["h", "u", "v", "z_s", "U", "V"]
            .iter()
            .map(|n| (format!("/flow/{n}"), 0))
            .collect();
        assert_eq!(back, want);
        let j_refs = file
            .dataset("j")
            .unwrap()
            .attr("REFERENCE_LIST")
            .unwrap()
            .read_raw::<dims::Attachment>()
            .unwrap();
        // z_b, area, x_c, y_c on axis 1, the six flow fields on axis 2
        assert_eq!(j_refs.len(), 10);
        assert_eq!(j_refs.iter().filter(|a| a.dimension == 2).count(), 6);

        assert_eq!(
            str_attr(&file.dataset("flow/h").unwrap(), "coordinates"),
            "x_c y_c"
        );
        assert_eq!(
            str_attr(&file.dataset("grid/z_b").unwrap(), "coordinates"),
            "x_c y_c"
        );
        assert_eq!(
            str_attr(&file.dataset("logs/x").unwrap(), "coordinates"),
            "class"
        );
        assert_eq!(str_attr(&file.dataset("flow/h").unwrap(), "units"), "m");
        assert_eq!(
            read::<f64>(&file, "flow/y_c"),
            g.yc,
            "the centroids under /flow are those of /grid"
        );
        let series = file.dataset("diagnostics/centreline_s").unwrap();
        assert_eq!(fixed_attr(&series, "NAME"), "centreline_s");
    }

    #[test]
    fn every_step_is_on_disk_while_the_writer_is_alive() {
        // A second HDF5 handle in this process would share the writer's cache and prove
        // nothing; a byte copy of the file (no lock involved) shows what is on disk.
        let (_serial, dir, path) = temp_file("live.h5");
        let g = grid();
        let mut w = flow_only(&path, &g).unwrap();
        for k in 0..3 {
            write_flow_step(&mut w, k);
            let copy = dir.path().join(format!("copy{k}.h5"));
            std::fs::copy(&path, &copy).unwrap();
            std::fs::copy(path.with_extension("xmf"), copy.with_extension("xmf")).unwrap();
            let xmf = std::fs::read_to_string(copy.with_extension("xmf")).unwrap();
            std::fs::write(
                copy.with_extension("xmf"),
                xmf.replace("live.h5:", &format!("copy{k}.h5:")),
            )
            .unwrap();
            {
                let f = h5::File::open(&copy).unwrap();
                assert_eq!(f.dataset("flow/time").unwrap().shape(), [k + 1]);
                let h = read::<f64>(&f, "flow/h");
                assert_eq!(h.len(), (k + 1) * NI * NJ);
                assert_eq!(h[k * NI * NJ + 5], cell_value(0, k, 5));
                assert!(f.group("logs").is_err());
            }
            check_sidecar(&copy, k + 1, None);
        }
        // The in-process second handle the writer allows: read-only, shared.
        let f = h5::File::open(&path).unwrap();
        assert_eq!(f.dataset("flow/V").unwrap().shape(), [3, NI, NJ]);
        drop(f);
        write_flow_step(&mut w, 3);
        assert_eq!(w.flow_steps(), 4);
    }

    const CHILD_ENV: &str = "DRIFTWOOD_OUTPUT_TEST_ABORT_PATH";

    /// Runs only inside the child process of `a_killed_run_leaves_a_readable_file`.
    #[test]
    fn child_writes_two_steps_then_aborts() {
        let Ok(path) = std::env::var(CHILD_ENV) else {
            return;
        };
        let g = grid();
        let classes = vec!["a".to_string(), "b".to_string()];
        let mut w = OutputWriter::create(
            Path::new(&path),
            &grid_data(&g),
            Some(&layout(&classes)),
            "s",
            "t",
            &[],
        )
        .unwrap();
        write_flow_step(&mut w, 0);
        write_log_step(&mut w, 0).unwrap();
        write_flow_step(&mut w, 1);
        std::process::abort(); // no destructor, no H5Fclose
    }

    #[test]
    fn a_killed_run_leaves_a_readable_file() {
        let _serial = exclusive();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("killed.h5");
        let test_name = format!(
            "{}::child_writes_two_steps_then_aborts",
            module_path!().split_once("::").unwrap().1
        );
        let status = std::process::Command::new(std::env::current_exe().unwrap())
            .args([
                test_name.as_str(),
                "--exact",
                "--test-threads=1",
                "--nocapture",
            ])
            .env(CHILD_ENV, &path)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()
            .unwrap();
        assert!(!status.success(), "the child should have aborted");
        let f = h5::File::open(&path).unwrap();
        assert_eq!(read::<f64>(&f, "flow/time"), vec![0.0, 0.5]);
        let h = read::<f64>(&f, "flow/h");
        assert_eq!(h[NI * NJ + 3], cell_value(0, 1, 3));
        assert_eq!(f.dataset("logs/x").unwrap().shape(), [1, 2]);
        drop(f);
        check_sidecar(&path, 2, Some(1));
    }

    #[test]
    fn a_failed_create_leaves_nothing_and_bad_arguments_keep_an_existing_file() {
        let _serial = shared();
        let dir = tempfile::tempdir().unwrap();
        let g = grid();

        let missing = dir.path().join("no/such/dir/run.h5");
        let err = flow_only(&missing, &g).unwrap_err();
        assert!(matches!(err, crate::error::Error::Output { .. }), "{err}");
        assert!(!missing.exists() && !missing.with_extension("xmf").exists());

        let existing = dir.path().join("old.h5");
        std::fs::write(&existing, b"precious").unwrap();
        std::fs::write(existing.with_extension("xmf"), b"old sidecar").unwrap();
        let mut bad = grid_data(&g);
        bad.z_bed = &g.zb[1..];
        let err = OutputWriter::create(&existing, &bad, None, "", "t", &[]).unwrap_err();
        assert!(
            err.to_string().contains("z_bed has 5 values, expected 6"),
            "{err}"
        );
        let classes = vec!["a".to_string()]; // one class for two logs
        let err = OutputWriter::create(
            &existing,
            &grid_data(&g),
            Some(&layout(&classes)),
            "",
            "t",
            &[],
        )
        .unwrap_err();
        assert!(err.to_string().contains("class_name"), "{err}");
        for names in [
            &[("time", "s")][..],
            &[("a", "1"), ("a", "1")],
            &[("a/b", "1")],
            &[("", "1")],
        ] {
            assert!(OutputWriter::create(&existing, &grid_data(&g), None, "", "t", names).is_err());
        }
        assert!(OutputWriter::create(&existing, &grid_data(&g), None, "nul\0", "t", &[]).is_err());
        assert_eq!(std::fs::read(&existing).unwrap(), b"precious");
        assert_eq!(
            std::fs::read(existing.with_extension("xmf")).unwrap(),
            b"old sidecar"
        );

        let err = OutputWriter::create(
            &dir.path().join("run.xmf"),
            &grid_data(&g),
            None,
            "",
            "t",
            &[],
        )
        .unwrap_err();
        assert!(err.to_string().contains(".xmf"), "{err}");
        assert!(!dir.path().join("run.xmf").exists());

        // Good arguments: the old file and sidecar are replaced.
        let w = flow_only(&existing, &g).unwrap();
        drop(w);
        assert!(h5::File::open(&existing).unwrap().group("grid").is_ok());
        check_sidecar(&existing, 0, None);
    }

    #[test]
    fn create_refuses_a_file_that_is_open_for_writing() {
        let (_serial, _dir, path) = temp_file("busy.h5");
        let g = grid();
        let mut first = flow_only(&path, &g).unwrap();
        write_flow_step(&mut first, 0);
        assert!(flow_only(&path, &g).is_err());
        write_flow_step(&mut first, 1);
        first.close().unwrap();
        let f = h5::File::open(&path).unwrap();
        assert_eq!(f.dataset("flow/h").unwrap().shape(), [2, NI, NJ]);
    }

    #[test]
    fn misuse_is_reported_not_written() {
        let (_serial, dir, path) = temp_file("m.h5");
        let g = grid();
        let mut w =
            OutputWriter::create(&path, &grid_data(&g), None, "", "t", &[("a", "1")]).unwrap();
        assert!(write_log_step(&mut w, 0)
            .unwrap_err()
            .to_string()
            .contains("without logs"));
        let f = flow_fields(0);
        let short = &f[1][1..];
        let frame = FlowFrame {
            time_s: 0.0,
            depth: &f[0],
            u: short,
            v: &f[2],
            level: &f[3],
            u_contra: &f[4],
            v_contra: &f[5],
        };
        assert!(w
            .write_flow(&frame)
            .unwrap_err()
            .to_string()
            .contains("FlowFrame::u has 5 values"));
        let frame = FlowFrame {
            u: &f[1],
            time_s: f64::NAN,
            ..frame
        };
        assert!(w.write_flow(&frame).is_err());
        let a = Diagnostic::new("a", "1", 1.0);
        assert!(w
            .write_diagnostics(0.0, &[a, a])
            .unwrap_err()
            .to_string()
            .contains("has 2 values, expected 1"));
        let wrong = Diagnostic::new("b", "1", 1.0);
        assert!(w
            .write_diagnostics(0.0, &[wrong])
            .unwrap_err()
            .to_string()
            .contains("\"b\" where /diagnostics has \"a\""));
        w.write_series("diagnostics", "z", "m", &[1.0]).unwrap();
        assert!(w.write_series("diagnostics", "z", "m", &[1.0]).is_err());
        assert!(w.write_series("diagnostics", "a", "m", &[1.0]).is_err());
        assert!(w.write_series("", "q", "m", &[1.0]).is_err());
        assert_eq!(w.flow_steps(), 0);
        drop(w);
        check_sidecar(&path, 0, None);

        let classes = vec!["a".to_string(), "b".to_string()];
        let path = dir.path().join("s.h5");
        let mut w =
            OutputWriter::create(&path, &grid_data(&g), Some(&layout(&classes)), "", "t", &[])
                .unwrap();
        for k in 0..5 {
            write_log_step(&mut w, k).unwrap();
        }
        let el = [[0.0; 2]; 5];
        let frame = LogFrame {
            time_s: 9.0,
            x: &[0.0; 2],
            y: &[0.0; 2],
            theta: &[0.0; 2],
            vx: &[0.0; 2],
            vy: &[0.0; 2],
            omega: &[0.0; 2],
            state: &[LogStatus::Floating],
            element_xy: &el,
        };
        assert!(w
            .write_logs(&frame)
            .unwrap_err()
            .to_string()
            .contains("LogFrame::state"));
        assert!(w
            .write_logs(&LogFrame {
                state: &[LogStatus::Floating, LogStatus::Grounded],
                element_xy: &el[1..],
                ..frame
            })
            .is_err());
        assert_eq!(w.log_steps(), 5);
        drop(w);
        check_sidecar(&path, 0, Some(5));
    }
}
