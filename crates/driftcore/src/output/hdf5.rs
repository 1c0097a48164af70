//! The HDF5 writer. It knows nothing of the solver: it takes plain slices laid out as the
//! module docs of [`crate::output`] describe, checks their sizes, and appends them.

use std::fmt::Display;
use std::fs::TryLockError;
use std::path::{Path, PathBuf};

use ::hdf5 as h5;
use h5::types::VarLenUnicode;
use h5::{Dataset, Extent, Group};

use super::dims;
use super::xdmf::{self, Sidecar};
use crate::diagnostics::{Diagnostic, LogStatus};
use crate::error::{Error, Result};

/// Version of the file layout, stored as the root attribute `layout_version`. Bump it when a
/// dataset is renamed, removed or changes meaning (adding one is compatible).
pub(crate) const LAYOUT_VERSION: u32 = 2;

/// A time series of `/flow` or `/logs`: its dataset name, the field of the frame that holds
/// it, its units and long name.
struct Series {
    name: &'static str,
    field: &'static str,
    units: &'static str,
    long: &'static str,
}

const fn series(
    name: &'static str,
    field: &'static str,
    units: &'static str,
    long: &'static str,
) -> Series {
    Series {
        name,
        field,
        units,
        long,
    }
}

/// The time-dependent cell fields under `/flow`, in the order of [`FlowFrame::fields`].
const FLOW_FIELDS: [Series; 6] = [
    series("h", "depth", "m", "water depth"),
    series("u", "u", "m s-1", "depth-averaged velocity, x component"),
    series("v", "v", "m s-1", "depth-averaged velocity, y component"),
    series("z_s", "level", "m", "water-surface elevation z_b + h"),
    series(
        "U",
        "u_contra",
        "s-1",
        "contravariant velocity component along xi (eq. 14), xi counted in cells",
    ),
    series(
        "V",
        "v_contra",
        "s-1",
        "contravariant velocity component along eta (eq. 14), eta counted in cells",
    ),
];

/// Per-log time series under `/logs` besides `state`, in the order of [`LogFrame::fields`].
const LOG_FIELDS: [Series; 6] = [
    series("x", "x", "m", "log centre of mass, x"),
    series("y", "y", "m", "log centre of mass, y"),
    series(
        "theta",
        "theta",
        "rad",
        "log orientation, counter-clockwise from the x axis",
    ),
    series("vx", "vx", "m s-1", "log velocity, x component"),
    series("vy", "vy", "m s-1", "log velocity, y component"),
    series(
        "omega",
        "omega",
        "rad s-1",
        "log angular velocity, counter-clockwise",
    ),
];

/// Checks that each of `data`, the fields of a `frame` (`FlowFrame`, `LogFrame`) that `table`
/// describes, holds `n` values (`what`).
fn check_fields(
    path: &Path,
    frame: &str,
    table: &[Series],
    data: &[&[f64]],
    n: usize,
    what: &str,
) -> Result<()> {
    for (d, s) in data.iter().zip(table) {
        check_len(path, &format!("{frame}::{}", s.field), d.len(), n, what)?;
    }
    Ok(())
}

/// The `coordinates` attribute (CF) of the cell fields of `/grid` and `/flow`.
const CELL_COORDINATES: &str = "x_c y_c";

/// The `coordinates` attribute (CF) of the per-log series of `/logs`.
const LOG_COORDINATES: &str = "class";

/// Target size of one chunk of the small per-step datasets (time series, log poses).
const SMALL_CHUNK_BYTES: usize = 64 * 1024;
/// Upper bound on the number of steps in one chunk of a per-step dataset.
const MAX_STEPS_PER_CHUNK: usize = 1024;

/// The grid, written once to `/grid`. Node arrays have `(ni+1)*(nj+1)` values, index
/// `i*(nj+1)+j`; cell arrays have `ni*nj` values, index `i*nj+j`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GridData<'a> {
    /// Number of cells along ξ (downstream).
    pub ni: usize,
    /// Number of cells along η (across, left bank to right bank).
    pub nj: usize,
    /// Node x coordinates (m).
    pub x_nodes: &'a [f64],
    /// Node y coordinates (m).
    pub y_nodes: &'a [f64],
    /// Bed elevation per cell (m).
    pub z_bed: &'a [f64],
    /// Cell area (m²).
    pub area: &'a [f64],
    /// Cell centroid x (m).
    pub x_cells: &'a [f64],
    /// Cell centroid y (m).
    pub y_cells: &'a [f64],
}

/// One saved flow step: cell values, `ni*nj` each, index `i*nj+j`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FlowFrame<'a> {
    /// Simulated time (s).
    pub time_s: f64,
    /// Water depth h (m).
    pub depth: &'a [f64],
    /// Velocity x component (m/s).
    pub u: &'a [f64],
    /// Velocity y component (m/s).
    pub v: &'a [f64],
    /// Water-surface elevation z_s = z_b + h (m).
    pub level: &'a [f64],
    /// Contravariant velocity U (1/s, ξ counted in cells).
    pub u_contra: &'a [f64],
    /// Contravariant velocity V (1/s, η counted in cells).
    pub v_contra: &'a [f64],
}

impl FlowFrame<'_> {
    /// The cell fields, in the order of [`FLOW_FIELDS`].
    fn fields(&self) -> [&[f64]; 6] {
        [
            self.depth,
            self.u,
            self.v,
            self.level,
            self.u_contra,
            self.v_contra,
        ]
    }
}

/// The fixed description of the driftwood, written once to `/logs`.
#[derive(Debug, Clone, Copy)]
pub struct LogLayout<'a> {
    /// Number of logs, including those not supplied yet (all logs the run will ever have).
    pub n_logs: usize,
    /// Body-frame offsets (m) of all elements of all logs, concatenated log after log.
    pub element_offsets: &'a [[f64; 2]],
    /// `n_logs + 1` prefix offsets: the elements of log `l` are
    /// `first_element[l]..first_element[l+1]`.
    pub first_element: &'a [usize],
    /// Element diameter per log (m).
    pub element_diameter: &'a [f64],
    /// Class (scene name of the log type) per log.
    pub class_name: &'a [String],
}

/// One saved driftwood step: `n_logs` values per pose field, `n_elements` world positions.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LogFrame<'a> {
    /// Simulated time (s).
    pub time_s: f64,
    /// Centre of mass x (m).
    pub x: &'a [f64],
    /// Centre of mass y (m).
    pub y: &'a [f64],
    /// Orientation (rad), counter-clockwise from the x axis.
    pub theta: &'a [f64],
    /// Velocity x component (m/s).
    pub vx: &'a [f64],
    /// Velocity y component (m/s).
    pub vy: &'a [f64],
    /// Angular velocity (rad/s), counter-clockwise.
    pub omega: &'a [f64],
    /// Status of each log, stored as its code ([`LogStatus::code`]).
    pub state: &'a [LogStatus],
    /// World positions (m) of all elements, in the order of `LogLayout::element_offsets`.
    /// These are the XDMF points: keep them finite also for logs not supplied yet or passed
    /// (e.g. their last or planned pose), since NaN points upset ParaView's bounds.
    pub element_xy: &'a [[f64; 2]],
}

impl LogFrame<'_> {
    /// The per-log series but the state, in the order of [`LOG_FIELDS`].
    fn fields(&self) -> [&[f64]; 6] {
        [self.x, self.y, self.theta, self.vx, self.vy, self.omega]
    }
}

/// Steps of an output file that a resumed run keeps ([`OutputWriter::reopen`]): the numbers
/// of saved flow steps, log steps and diagnostics rows of the checkpoint it resumes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct KeptSteps {
    pub flow: usize,
    pub logs: usize,
    pub diagnostics: usize,
}

/// Appends a run's output to one HDF5 file and keeps its XDMF sidecar up to date.
///
/// See the [module docs](crate::output) for the layout. Every `write_*` call flushes the file
/// before it returns; dropping the writer closes the file (use [`OutputWriter::close`] to see
/// errors from the final close).
pub(crate) struct OutputWriter {
    path: PathBuf,
    xmf_path: PathBuf,
    file: h5::File,
    ni: usize,
    nj: usize,
    flow: FlowSets,
    logs: Option<LogSets>,
    diag: DiagSets,
    sidecar: Sidecar,
    flow_times: Vec<f64>,
    log_times: Vec<f64>,
}

struct FlowSets {
    time: Dataset,
    /// In the order of [`FLOW_FIELDS`].
    fields: Vec<Dataset>,
}

struct LogSets {
    n_logs: usize,
    n_elements: usize,
    time: Dataset,
    /// In the order of [`LOG_FIELDS`].
    fields: Vec<Dataset>,
    state: Dataset,
    elements: Dataset,
}

struct DiagSets {
    time: Dataset,
    names: Vec<String>,
    series: Vec<Dataset>,
    rows: usize,
}

impl std::fmt::Debug for OutputWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OutputWriter")
            .field("path", &self.path)
            .field("ni", &self.ni)
            .field("nj", &self.nj)
            .field("flow_steps", &self.flow_times.len())
            .field("log_steps", &self.log_times.len())
            .field("diagnostic_rows", &self.diag.rows)
            .finish()
    }
}

impl OutputWriter {
    /// Creates the output file at `path` and its XDMF sidecar (`path` with the extension
    /// `.xmf`), writes `/grid`, the static part of `/logs` (when `logs` is given), the empty
    /// time-dependent datasets, and the root attributes `scene` (the scene TOML text),
    /// `program_version`, `created_by` and `layout_version`.
    ///
    /// `diagnostic_names` lists the time series [`write_diagnostics`](Self::write_diagnostics)
    /// will append to, as `(name, units)`; each becomes `/diagnostics/<name>`.
    ///
    /// **An existing file at `path` is overwritten**, and so is an existing sidecar. In detail:
    /// - all arguments are checked first; a bad argument (wrong slice length, a bad
    ///   diagnostic name, a path ending in `.xmf`, ...) returns an error and leaves the
    ///   file system untouched;
    /// - if the existing file is held open by another program that locks it (h5py, ParaView,
    ///   another run: HDF5 locks the files it opens), `create` refuses with an error and
    ///   leaves the file alone, instead of letting HDF5 truncate it before it notices the
    ///   lock;
    /// - otherwise the file is truncated and rewritten. If anything fails after that point
    ///   (disk full, ...) the partial file and the sidecar are removed, so a failed `create`
    ///   never leaves a file behind; the previous contents of `path` are then lost.
    /// - if the directory does not exist or is not writable, HDF5 fails before anything is
    ///   written and nothing changes.
    pub(crate) fn create(
        path: &Path,
        grid: &GridData,
        logs: Option<&LogLayout>,
        scene_text: &str,
        program_version: &str,
        diagnostic_names: &[(&str, &str)],
    ) -> Result<Self> {
        let xmf_path = check_path(path)?;
        check_grid(path, grid)?;
        if let Some(layout) = logs {
            check_layout(path, layout)?;
        }
        check_diagnostic_names(path, diagnostic_names)?;
        for (what, text) in [
            ("scene text", scene_text),
            ("program version", program_version),
        ] {
            vlu(path, what, text)?;
        }
        refuse_if_locked(path)?;

        let file = h5::File::create(path).ctx(path, "cannot create the HDF5 file")?;
        match Self::build(
            file,
            path,
            xmf_path.clone(),
            grid,
            logs,
            scene_text,
            program_version,
            diagnostic_names,
        ) {
            Ok(writer) => Ok(writer),
            Err(e) => {
                // `build` owned the file handle, so it is closed by now.
                let _ = std::fs::remove_file(path);
                let _ = std::fs::remove_file(&xmf_path);
                let _ = std::fs::remove_file(xdmf::temp_path(&xmf_path));
                Err(e)
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn build(
        file: h5::File,
        path: &Path,
        xmf_path: PathBuf,
        grid: &GridData,
        logs: Option<&LogLayout>,
        scene_text: &str,
        program_version: &str,
        diagnostic_names: &[(&str, &str)],
    ) -> Result<Self> {
        let (ni, nj) = (grid.ni, grid.nj);
        let (maj, min, rel) = h5::library_version();
        let created_by = format!(
            "driftwood {program_version} (driftcore output layout {LAYOUT_VERSION}, \
             HDF5 {maj}.{min}.{rel})"
        );
        for (name, text) in [
            ("scene", scene_text),
            ("program_version", program_version),
            ("created_by", created_by.as_str()),
        ] {
            write_str_attr(path, &file, name, text)?;
        }
        file.new_attr::<u32>()
            .shape(())
            .create("layout_version")
            .and_then(|a| a.write_scalar(&LAYOUT_VERSION))
            .ctx(path, "writing the attribute layout_version")?;

        // the dimensions /grid and /flow share
        let dim = |name: &str, len: usize, long: &str| {
            dims::create_dimension(&file, name, len, long)
                .ctx_with(path, || format!("creating the dimension /{name}"))
        };
        let dim_i = dim("i", ni, "cell index along xi (downstream)")?;
        let dim_j = dim("j", nj, "cell index along eta (left bank to right bank)")?;
        let dim_in = dim("i_node", ni + 1, "node index along xi (downstream)")?;
        let dim_jn = dim(
            "j_node",
            nj + 1,
            "node index along eta (left bank to right bank)",
        )?;
        let attach = |ds: &Dataset, scales: &[&Dataset]| {
            dims::attach(&file, ds, scales).ctx_with(path, || {
                format!("attaching the dimensions of {}", ds.name())
            })
        };

        // /grid
        let g = create_group(path, &file, "grid")?;
        for (name, n) in [("ni", ni), ("nj", nj)] {
            g.new_attr::<u64>()
                .shape(())
                .create(name)
                .and_then(|a| a.write_scalar(&(n as u64)))
                .ctx_with(path, || format!("writing the attribute /grid/{name}"))?;
        }
        let node_sets = [
            ("x", grid.x_nodes, "m", "node x coordinate"),
            ("y", grid.y_nodes, "m", "node y coordinate"),
        ];
        for (name, data, units, long) in node_sets {
            let ds = fixed_2d(path, &g, name, ni + 1, nj + 1, units, long)?;
            write_rows(&ds, None, data, nj + 1)
                .ctx_with(path, || format!("writing /grid/{name}"))?;
            attach(&ds, &[&dim_in, &dim_jn])?;
        }
        let cell_sets = [
            ("z_b", grid.z_bed, "m", "bed elevation"),
            ("area", grid.area, "m2", "cell area"),
            ("x_c", grid.x_cells, "m", "cell centroid x"),
            ("y_c", grid.y_cells, "m", "cell centroid y"),
        ];
        for (name, data, units, long) in cell_sets {
            let ds = fixed_2d(path, &g, name, ni, nj, units, long)?;
            write_rows(&ds, None, data, nj).ctx_with(path, || format!("writing /grid/{name}"))?;
            attach(&ds, &[&dim_i, &dim_j])?;
            if !name.ends_with("_c") {
                write_str_attr(path, &ds, "coordinates", CELL_COORDINATES)?;
            }
        }

        // /flow
        let g = create_group(path, &file, "flow")?;
        let time = time_axis(path, &g, "saved flow step")?;
        // The cell centroids once more under /flow (hard links: the same datasets), so that
        // the fields' `coordinates` attribute finds them in their own group.
        for name in ["x_c", "y_c"] {
            g.link_hard(&format!("/grid/{name}"), name)
                .ctx_with(path, || format!("linking /flow/{name} to /grid/{name}"))?;
        }
        let plane_bytes = ni * nj * std::mem::size_of::<f64>();
        let mut fields = Vec::with_capacity(FLOW_FIELDS.len());
        for Series {
            name, units, long, ..
        } in FLOW_FIELDS
        {
            let ds = g
                .new_dataset::<f64>()
                .shape([Extent::resizable(0), Extent::fixed(ni), Extent::fixed(nj)])
                .chunk((1, ni, nj))
                // Rows are written one by one: keep a whole chunk (one time level) in the
                // cache so that each row is a memory copy, not a read-modify-write on disk.
                .chunk_cache(521, (2 * plane_bytes).max(1 << 20), 1.0)
                .create(name)
                .ctx_with(path, || format!("creating /flow/{name}"))?;
            set_units(path, &ds, units, long)?;
            write_str_attr(path, &ds, "coordinates", CELL_COORDINATES)?;
            attach(&ds, &[&time, &dim_i, &dim_j])?;
            fields.push(ds);
        }
        let flow = FlowSets { time, fields };

        // /logs
        let logs = match logs {
            None => None,
            Some(layout) => Some(Self::build_logs(path, &file, layout)?),
        };

        // /diagnostics
        let g = create_group(path, &file, "diagnostics")?;
        let time = time_axis(path, &g, "diagnostics row")?;
        let mut series = Vec::with_capacity(diagnostic_names.len());
        for (name, units) in diagnostic_names {
            let ds = growing_1d::<f64>(path, &g, name, units, "")?;
            attach(&ds, &[&time])?;
            series.push(ds);
        }
        let diag = DiagSets {
            time,
            names: diagnostic_names
                .iter()
                .map(|(n, _)| n.to_string())
                .collect(),
            series,
            rows: 0,
        };

        OutputWriter::with_sidecar(
            path,
            xmf_path,
            file,
            (ni, nj),
            (flow, logs, diag),
            (Vec::new(), Vec::new()),
        )
    }

    /// The writer of an open file and its datasets, with the sidecar of its layout, flushed
    /// and the sidecar written.
    fn with_sidecar(
        path: &Path,
        xmf_path: PathBuf,
        file: h5::File,
        (ni, nj): (usize, usize),
        (flow, logs, diag): (FlowSets, Option<LogSets>, DiagSets),
        (flow_times, log_times): (Vec<f64>, Vec<f64>),
    ) -> Result<OutputWriter> {
        let h5_name = path
            .file_name()
            .and_then(|n| n.to_str())
            .expect("check_path guarantees a UTF-8 file name");
        let field_names: Vec<&'static str> = FLOW_FIELDS.iter().map(|f| f.name).collect();
        let sidecar = Sidecar::new(
            h5_name,
            ni,
            nj,
            &field_names,
            logs.as_ref().map(|l| l.n_elements),
        );
        let writer = OutputWriter {
            path: path.to_path_buf(),
            xmf_path,
            file,
            ni,
            nj,
            flow,
            logs,
            diag,
            sidecar,
            flow_times,
            log_times,
        };
        writer.flush_and_sidecar()?;
        Ok(writer)
    }

    fn build_logs(path: &Path, file: &h5::File, layout: &LogLayout) -> Result<LogSets> {
        let n_logs = layout.n_logs;
        let n_elements = layout.element_offsets.len();
        let g = create_group(path, file, "logs")?;
        g.new_attr::<u64>()
            .shape(())
            .create("n_logs")
            .and_then(|a| a.write_scalar(&(n_logs as u64)))
            .ctx(path, "writing the attribute /logs/n_logs")?;
        let dim = |name: &str, len: usize, long: &str| {
            dims::create_dimension(&g, name, len, long)
                .ctx_with(path, || format!("creating the dimension /logs/{name}"))
        };
        let dim_log = dim("log", n_logs, "log slot (every log the run will supply)")?;
        let dim_edge = dim(
            "log_edge",
            n_logs + 1,
            "bounds of the element ranges of the logs",
        )?;
        let dim_el = dim("element", n_elements, "element, log after log")?;
        let dim_xy = dim("xy", 2, "x, y")?;
        let attach = |ds: &Dataset, scales: &[&Dataset]| {
            dims::attach(file, ds, scales).ctx_with(path, || {
                format!("attaching the dimensions of {}", ds.name())
            })
        };

        // The fixed datasets, each made and filled by `create` (called with its name).
        let write = |name: &str,
                     create: &dyn Fn(&str) -> h5::Result<Dataset>,
                     (units, long): (&str, &str),
                     scales: &[&Dataset]| {
            let ds = create(name).ctx_with(path, || format!("writing /logs/{name}"))?;
            set_units(path, &ds, units, long)?;
            attach(&ds, scales)
        };
        let offsets = |name: &str| {
            g.new_dataset_builder()
                .with_data::<_, f64, _>(layout.element_offsets)
                .create(name)
        };
        let long = "element centre in the body frame of its log";
        write(
            "element_offsets",
            &offsets,
            ("m", long),
            &[&dim_el, &dim_xy],
        )?;
        let first: Vec<u64> = layout.first_element.iter().map(|&e| e as u64).collect();
        let first = |name: &str| g.new_dataset_builder().with_data(&first[..]).create(name);
        let long = "elements of log l are first_element[l] .. first_element[l+1]";
        write("first_element", &first, ("1", long), &[&dim_edge])?;
        let mut element_log = Vec::with_capacity(n_elements);
        for l in 0..n_logs {
            let count = layout.first_element[l + 1] - layout.first_element[l];
            element_log.extend(std::iter::repeat_n(l as u64, count));
        }
        let element_log = |name: &str| {
            g.new_dataset_builder()
                .with_data(&element_log[..])
                .create(name)
        };
        let long = "index of the log each element belongs to";
        write("element_log", &element_log, ("1", long), &[&dim_el])?;
        let diameter = |name: &str| {
            g.new_dataset_builder()
                .with_data(layout.element_diameter)
                .create(name)
        };
        let long = "element diameter of each log";
        write("element_diameter", &diameter, ("m", long), &[&dim_log])?;
        let classes = layout
            .class_name
            .iter()
            .map(|c| vlu(path, "log class name", c))
            .collect::<Result<Vec<_>>>()?;
        let class = |name: &str| {
            g.new_dataset::<VarLenUnicode>()
                .shape(n_logs)
                .create(name)
                .and_then(|ds| ds.write_raw(classes.as_slice()).map(|()| ds))
        };
        let long = "log class (scene name of the log type)";
        write("class", &class, ("1", long), &[&dim_log])?;

        let time = time_axis(path, &g, "saved log step")?;
        let steps = steps_per_chunk(n_logs * 8);
        let mut fields = Vec::with_capacity(LOG_FIELDS.len());
        for Series {
            name, units, long, ..
        } in LOG_FIELDS
        {
            let ds = growing_2d::<f64>(path, &g, name, n_logs, steps, units, long)?;
            write_str_attr(path, &ds, "coordinates", LOG_COORDINATES)?;
            attach(&ds, &[&time, &dim_log])?;
            fields.push(ds);
        }
        let state = growing_2d::<u8>(
            path,
            &g,
            "state",
            n_logs,
            steps_per_chunk(n_logs),
            "1",
            "log state",
        )?;
        state
            .new_attr::<u8>()
            .shape(LogStatus::ALL.len())
            .create("flag_values")
            .and_then(|a| a.write_raw(&LogStatus::ALL.map(LogStatus::code)[..]))
            .ctx(path, "writing the attribute /logs/state/flag_values")?;
        write_str_attr(path, &state, "flag_meanings", &LogStatus::NAMES.join(" "))?;
        write_str_attr(path, &state, "coordinates", LOG_COORDINATES)?;
        attach(&state, &[&time, &dim_log])?;

        let steps = steps_per_chunk(n_elements * 16);
        let elements = g
            .new_dataset::<f64>()
            .shape([
                Extent::resizable(0),
                Extent::fixed(n_elements),
                Extent::fixed(2),
            ])
            .chunk((steps, n_elements, 2))
            .create("elements")
            .ctx(path, "creating /logs/elements")?;
        set_units(path, &elements, "m", "world (x, y) of every element")?;
        attach(&elements, &[&time, &dim_el, &dim_xy])?;
        Ok(LogSets {
            n_logs,
            n_elements,
            time,
            fields,
            state,
            elements,
        })
    }

    /// Appends one time level to `/flow/{h,u,v,z_s,U,V}` and `/flow/time`, flushes the file
    /// and rewrites the sidecar. `/flow/time` is extended last, so its length is always the
    /// number of complete flow steps, even if a write fails half-way.
    pub(crate) fn write_flow(&mut self, frame: &FlowFrame) -> Result<()> {
        let n = self.ni * self.nj;
        check_time(&self.path, "flow frame", frame.time_s)?;
        let data = frame.fields();
        check_fields(&self.path, "FlowFrame", &FLOW_FIELDS, &data, n, "ni*nj")?;
        let k = self.flow_times.len();
        for ((ds, d), Series { name, .. }) in self.flow.fields.iter().zip(data).zip(FLOW_FIELDS) {
            ds.resize((k + 1, self.ni, self.nj))
                .and_then(|()| write_rows(ds, Some(k), d, self.nj))
                .ctx_with(&self.path, || format!("writing /flow/{name} step {k}"))?;
        }
        append_scalar(&self.flow.time, k, frame.time_s).ctx(&self.path, "writing /flow/time")?;
        self.flow_times.push(frame.time_s);
        self.flush_and_sidecar()
    }

    /// Appends one step to `/logs/{x,y,theta,vx,vy,omega,state,elements}` and `/logs/time`,
    /// flushes the file and rewrites the sidecar. `/logs/time` is extended last.
    /// Fails if the writer was created without a [`LogLayout`].
    pub(crate) fn write_logs(&mut self, frame: &LogFrame) -> Result<()> {
        let Some(logs) = &self.logs else {
            return Err(out_err(
                &self.path,
                "write_logs: the file was created without logs",
            ));
        };
        check_time(&self.path, "log frame", frame.time_s)?;
        let n = logs.n_logs;
        let data = frame.fields();
        check_fields(&self.path, "LogFrame", &LOG_FIELDS, &data, n, "n_logs")?;
        check_len(
            &self.path,
            "LogFrame::state",
            frame.state.len(),
            n,
            "n_logs",
        )?;
        check_len(
            &self.path,
            "LogFrame::element_xy",
            frame.element_xy.len(),
            logs.n_elements,
            "the number of elements",
        )?;
        let k = self.log_times.len();
        for ((ds, d), Series { name, .. }) in logs.fields.iter().zip(data).zip(LOG_FIELDS) {
            ds.resize((k + 1, n))
                .and_then(|()| ds.write_slice(d, (k, ..)))
                .ctx_with(&self.path, || format!("writing /logs/{name} step {k}"))?;
        }
        let codes: Vec<u8> = frame.state.iter().map(|s| s.code()).collect();
        logs.state
            .resize((k + 1, n))
            .and_then(|()| logs.state.write_slice(&codes, (k, ..)))
            .ctx_with(&self.path, || format!("writing /logs/state step {k}"))?;
        logs.elements
            .resize((k + 1, logs.n_elements, 2))
            .and_then(|()| {
                logs.elements
                    .write_slice::<_, f64, _, _>(frame.element_xy, (k, .., ..))
            })
            .ctx_with(&self.path, || format!("writing /logs/elements step {k}"))?;
        append_scalar(&logs.time, k, frame.time_s).ctx(&self.path, "writing /logs/time")?;
        self.log_times.push(frame.time_s);
        self.flush_and_sidecar()
    }

    /// Appends one row: each record's value to `/diagnostics/<name>` and `time_s` to
    /// `/diagnostics/time` (extended last), then flushes. The records must be those of
    /// `diagnostic_names`, in that order (an error names the first that is not). The sidecar
    /// does not show diagnostics, so it is not rewritten.
    pub(crate) fn write_diagnostics(&mut self, time_s: f64, records: &[Diagnostic]) -> Result<()> {
        check_time(&self.path, "diagnostics row", time_s)?;
        check_len(
            &self.path,
            "diagnostics records",
            records.len(),
            self.diag.series.len(),
            "diagnostic_names.len()",
        )?;
        if let Some((d, name)) = records
            .iter()
            .zip(&self.diag.names)
            .find(|(d, name)| d.name != name.as_str())
        {
            return Err(out_err(
                &self.path,
                format!(
                    "a diagnostics record is {:?} where /diagnostics has {name:?}",
                    d.name
                ),
            ));
        }
        let k = self.diag.rows;
        for (ds, d) in self.diag.series.iter().zip(records) {
            append_scalar(ds, k, d.value)
                .ctx_with(&self.path, || format!("writing /diagnostics/{}", d.name))?;
        }
        append_scalar(&self.diag.time, k, time_s).ctx(&self.path, "writing /diagnostics/time")?;
        self.diag.rows += 1;
        self.flush()
    }

    /// Sets a string attribute on the root group (e.g. a run summary), replacing an attribute
    /// of the same name, then flushes.
    pub(crate) fn set_attribute(&mut self, name: &str, value: &str) -> Result<()> {
        if name.is_empty() || name.contains('\0') {
            return Err(out_err(
                &self.path,
                format!("attribute name {name:?}: must be non-empty, without NUL"),
            ));
        }
        let value = vlu(&self.path, &format!("attribute {name}"), value)?;
        if self
            .file
            .attr_names()
            .ctx(&self.path, "listing root attributes")?
            .iter()
            .any(|n| n == name)
        {
            self.file
                .delete_attr(name)
                .ctx_with(&self.path, || format!("replacing the attribute {name}"))?;
        }
        self.file
            .new_attr::<VarLenUnicode>()
            .shape(())
            .create(name)
            .and_then(|a| a.write_scalar(&value))
            .ctx_with(&self.path, || format!("writing the attribute {name}"))?;
        self.flush()
    }

    /// Writes a one-off 1-D dataset `/<group>/<name>` with a `units` attribute, creating the
    /// group (and its parents: `group` may be `"diagnostics/backwater"`) as needed, then
    /// flushes. Fails if a dataset or group of that name exists already.
    ///
    /// The series is the coordinate variable of its own dimension (named after it); see
    /// [`write_series_along`](Self::write_series_along) for a series over another one.
    pub(crate) fn write_series(
        &mut self,
        group: &str,
        name: &str,
        units: &str,
        data: &[f64],
    ) -> Result<()> {
        self.series(group, name, units, data, None)
    }

    /// As [`write_series`](Self::write_series), for a series over the dimension of the
    /// series `along` of the same group (written before with `write_series`, of the same
    /// length): e.g. `centreline_level` along `centreline_s`.
    pub(crate) fn write_series_along(
        &mut self,
        group: &str,
        name: &str,
        units: &str,
        data: &[f64],
        along: &str,
    ) -> Result<()> {
        self.series(group, name, units, data, Some(along))
    }

    fn series(
        &mut self,
        group: &str,
        name: &str,
        units: &str,
        data: &[f64],
        along: Option<&str>,
    ) -> Result<()> {
        let parts: Vec<&str> = group.trim_matches('/').split('/').collect();
        if parts.iter().any(|p| p.is_empty() || p.contains('\0')) {
            return Err(out_err(
                &self.path,
                format!("write_series: group {group:?} is not a valid group path"),
            ));
        }
        check_name(&self.path, "write_series: dataset name", name)?;
        let mut g: Group = self.file.group("/").ctx(&self.path, "opening /")?;
        let mut at = String::new();
        for part in parts {
            at.push('/');
            at.push_str(part);
            g = if g.link_exists(part) {
                g.group(part)
                    .ctx_with(&self.path, || format!("{at} exists and is not a group"))?
            } else {
                g.create_group(part)
                    .ctx_with(&self.path, || format!("creating {at}"))?
            };
        }
        if g.link_exists(name) {
            return Err(out_err(
                &self.path,
                format!("write_series: {at}/{name} exists already"),
            ));
        }
        let scale = match along {
            None => None,
            Some(a) => {
                let scale = g.dataset(a).ok().filter(|s| s.shape() == [data.len()]);
                let is_scale = scale.as_ref().is_some_and(|s| s.attr("CLASS").is_ok());
                if !is_scale {
                    return Err(out_err(
                        &self.path,
                        format!(
                            "write_series: {at}/{name} along {a:?}: that must be a series of                              {at} written before, with {} values",
                            data.len()
                        ),
                    ));
                }
                scale
            }
        };
        let ds = g
            .new_dataset_builder()
            .with_data(data)
            .create(name)
            .ctx_with(&self.path, || format!("writing {at}/{name}"))?;
        set_units(&self.path, &ds, units, "")?;
        match &scale {
            None => dims::make_coordinate(&ds),
            Some(s) => dims::attach(&self.file, &ds, &[s]),
        }
        .ctx_with(&self.path, || format!("the dimension of {at}/{name}"))?;
        self.flush()
    }

    /// Flushes HDF5's buffers to the operating system (`H5Fflush`): after it returns, a
    /// killed process leaves a readable file with everything written so far.
    pub(crate) fn flush(&mut self) -> Result<()> {
        self.file.flush().ctx(&self.path, "flushing")
    }

    /// Flushes and closes the file, reporting errors that dropping the writer would hide.
    pub(crate) fn close(self) -> Result<()> {
        let OutputWriter {
            path,
            file,
            flow,
            logs,
            diag,
            ..
        } = self;
        file.flush().ctx(&path, "flushing")?;
        drop((flow, logs, diag));
        file.close().ctx(&path, "closing")
    }

    /// The `.h5` file.
    /// Opens the output of an earlier run for appending, for a resumed run: every
    /// time-dependent dataset is cut back to the steps in `kept` (the steps saved after the
    /// checkpoint the run resumes from are written again), the one-off series (other members of
    /// `/diagnostics`) and the `run_summary` attribute of a finished run are removed, the
    /// `scene` attribute is replaced by `scene_text`, and the sidecar is rewritten. Returns the
    /// writer and the kept diagnostics rows: the time, then the values in the order of
    /// `diagnostic_names`.
    ///
    /// Everything is checked (datasets present, long enough, of the file's grid) before the
    /// first change; `/checkpoint` is never touched here.
    pub(crate) fn reopen(
        path: &Path,
        scene_text: &str,
        diagnostic_names: &[(&str, &str)],
        kept: KeptSteps,
    ) -> Result<(Self, Vec<Vec<f64>>)> {
        let xmf_path = check_path(path)?;
        let scene = vlu(path, "scene text", scene_text)?;
        refuse_if_locked(path)?;
        let file = h5::File::open_rw(path).ctx(path, "cannot open the file to resume it")?;
        let grid = file.group("grid").ctx(path, "opening /grid")?;
        let attr = |name: &str| {
            grid.attr(name)
                .and_then(|a| a.read_scalar::<u64>())
                .ctx_with(path, || format!("reading the attribute /grid/{name}"))
                .map(|v| v as usize)
        };
        let (ni, nj) = (attr("ni")?, attr("nj")?);
        let long_enough = |ds: &Dataset, n: usize| -> Result<()> {
            let have = ds.shape().first().copied().unwrap_or(0);
            if have < n {
                return Err(out_err(
                    path,
                    format!(
                        "{} holds {have} steps, fewer than the {n} of its checkpoint",
                        ds.name()
                    ),
                ));
            }
            Ok(())
        };
        let open = |g: &Group, name: &str| {
            g.dataset(name)
                .ctx_with(path, || format!("opening {}/{name}", g.name()))
        };

        let g = file.group("flow").ctx(path, "opening /flow")?;
        let flow = FlowSets {
            time: open(&g, "time")?,
            fields: FLOW_FIELDS
                .iter()
                .map(|s| open(&g, s.name))
                .collect::<Result<_>>()?,
        };
        for ds in std::iter::once(&flow.time).chain(&flow.fields) {
            long_enough(ds, kept.flow)?;
        }
        let logs = if file.link_exists("logs") {
            let g = file.group("logs").ctx(path, "opening /logs")?;
            let n_logs = g
                .attr("n_logs")
                .and_then(|a| a.read_scalar::<u64>())
                .ctx(path, "reading the attribute /logs/n_logs")? as usize;
            let elements = open(&g, "elements")?;
            let n_elements = elements.shape().get(1).copied().unwrap_or(0);
            let sets = LogSets {
                n_logs,
                n_elements,
                time: open(&g, "time")?,
                fields: LOG_FIELDS
                    .iter()
                    .map(|s| open(&g, s.name))
                    .collect::<Result<_>>()?,
                state: open(&g, "state")?,
                elements,
            };
            for ds in [&sets.time, &sets.state, &sets.elements]
                .into_iter()
                .chain(&sets.fields)
            {
                long_enough(ds, kept.logs)?;
            }
            Some(sets)
        } else if kept.logs > 0 {
            return Err(out_err(
                path,
                "has no /logs, but its checkpoint has log steps",
            ));
        } else {
            None
        };
        let g = file
            .group("diagnostics")
            .ctx(path, "opening /diagnostics")?;
        let diag = DiagSets {
            time: open(&g, "time")?,
            names: diagnostic_names
                .iter()
                .map(|(n, _)| n.to_string())
                .collect(),
            series: diagnostic_names
                .iter()
                .map(|(name, _)| open(&g, name))
                .collect::<Result<_>>()?,
            rows: kept.diagnostics,
        };
        let mut rows = vec![Vec::with_capacity(diag.series.len() + 1); kept.diagnostics];
        for ds in std::iter::once(&diag.time).chain(&diag.series) {
            long_enough(ds, kept.diagnostics)?;
        }
        for ds in std::iter::once(&diag.time).chain(&diag.series) {
            let v = ds
                .read_slice_1d::<f64, _>(0..kept.diagnostics)
                .ctx_with(path, || format!("reading {}", ds.name()))?;
            for (row, x) in rows.iter_mut().zip(v.iter()) {
                row.push(*x);
            }
        }

        // Checked: now the changes.
        for ds in &flow.fields {
            ds.resize((kept.flow, ni, nj))
                .ctx_with(path, || format!("cutting {} back", ds.name()))?;
        }
        flow.time
            .resize(kept.flow)
            .ctx(path, "cutting /flow/time back")?;
        let flow_times = flow
            .time
            .read_raw::<f64>()
            .ctx(path, "reading /flow/time")?;
        let mut log_times = Vec::new();
        if let Some(l) = &logs {
            for ds in &l.fields {
                ds.resize((kept.logs, l.n_logs))
                    .ctx_with(path, || format!("cutting {} back", ds.name()))?;
            }
            l.state
                .resize((kept.logs, l.n_logs))
                .ctx(path, "cutting /logs/state back")?;
            l.elements
                .resize((kept.logs, l.n_elements, 2))
                .ctx(path, "cutting /logs/elements back")?;
            l.time
                .resize(kept.logs)
                .ctx(path, "cutting /logs/time back")?;
            log_times = l.time.read_raw::<f64>().ctx(path, "reading /logs/time")?;
        }
        for ds in std::iter::once(&diag.time).chain(&diag.series) {
            ds.resize(kept.diagnostics)
                .ctx_with(path, || format!("cutting {} back", ds.name()))?;
        }
        let members = g.member_names().ctx(path, "listing /diagnostics")?;
        for name in members {
            if name != "time" && !diag.names.contains(&name) {
                g.unlink(&name)
                    .ctx_with(path, || format!("removing /diagnostics/{name}"))?;
            }
        }
        let attrs = file.attr_names().ctx(path, "listing root attributes")?;
        for name in ["run_summary", "scene"] {
            if attrs.iter().any(|n| n == name) {
                file.delete_attr(name)
                    .ctx_with(path, || format!("replacing the attribute {name}"))?;
            }
        }
        file.new_attr::<VarLenUnicode>()
            .shape(())
            .create("scene")
            .and_then(|a| a.write_scalar(&scene))
            .ctx(path, "writing the attribute scene")?;

        let writer = OutputWriter::with_sidecar(
            path,
            xmf_path,
            file,
            (ni, nj),
            (flow, logs, diag),
            (flow_times, log_times),
        )?;
        Ok((writer, rows))
    }

    /// Rows written to `/diagnostics`.
    pub(crate) fn diagnostic_rows(&self) -> usize {
        self.diag.rows
    }

    /// The open HDF5 file (the checkpoint store writes into it).
    pub(crate) fn h5_file(&self) -> &h5::File {
        &self.file
    }

    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// Number of flow steps written so far.
    pub(crate) fn flow_steps(&self) -> usize {
        self.flow_times.len()
    }

    /// Number of log steps written so far.
    pub(crate) fn log_steps(&self) -> usize {
        self.log_times.len()
    }

    /// Flushes the file, then (and only then) rewrites the sidecar, so the sidecar never
    /// lists a step the file does not hold.
    fn flush_and_sidecar(&self) -> Result<()> {
        self.file.flush().ctx(&self.path, "flushing")?;
        let text = self.sidecar.render(&self.flow_times, &self.log_times);
        xdmf::write_atomic(&self.xmf_path, &text).map_err(|e| Error::Output {
            path: self.xmf_path.clone(),
            message: format!("writing the XDMF sidecar: {e}"),
        })
    }
}

// ---------------------------------------------------------------------------------------
// checks (all run before the file system is touched)

fn check_path(path: &Path) -> Result<PathBuf> {
    let Some(name) = path.file_name() else {
        return Err(out_err(path, "the output path has no file name"));
    };
    let Some(name) = name.to_str() else {
        return Err(out_err(
            path,
            "the output file name must be valid UTF-8 (the XDMF sidecar refers to it)",
        ));
    };
    if name.contains(':') {
        return Err(out_err(
            path,
            "the output file name must not contain ':' (XDMF uses it to separate file and dataset)",
        ));
    }
    let xmf = path.with_extension("xmf");
    if xmf == path {
        return Err(out_err(
            path,
            "the output file must not end in .xmf: that name is taken by the XDMF sidecar",
        ));
    }
    if path.is_dir() {
        return Err(out_err(path, "is a directory"));
    }
    Ok(xmf)
}

fn check_grid(path: &Path, g: &GridData) -> Result<()> {
    if g.ni == 0 || g.nj == 0 {
        return Err(out_err(
            path,
            format!(
                "grid: ni = {}, nj = {}: both must be at least 1",
                g.ni, g.nj
            ),
        ));
    }
    let nodes = (g.ni + 1) * (g.nj + 1);
    let cells = g.ni * g.nj;
    check_len(
        path,
        "GridData::x_nodes",
        g.x_nodes.len(),
        nodes,
        "(ni+1)*(nj+1)",
    )?;
    check_len(
        path,
        "GridData::y_nodes",
        g.y_nodes.len(),
        nodes,
        "(ni+1)*(nj+1)",
    )?;
    check_len(path, "GridData::z_bed", g.z_bed.len(), cells, "ni*nj")?;
    check_len(path, "GridData::area", g.area.len(), cells, "ni*nj")?;
    check_len(path, "GridData::x_cells", g.x_cells.len(), cells, "ni*nj")?;
    check_len(path, "GridData::y_cells", g.y_cells.len(), cells, "ni*nj")
}

fn check_layout(path: &Path, l: &LogLayout) -> Result<()> {
    if l.n_logs == 0 {
        return Err(out_err(
            path,
            "LogLayout::n_logs = 0: pass no layout when the run has no driftwood",
        ));
    }
    check_len(
        path,
        "LogLayout::first_element",
        l.first_element.len(),
        l.n_logs + 1,
        "n_logs + 1",
    )?;
    check_len(
        path,
        "LogLayout::element_diameter",
        l.element_diameter.len(),
        l.n_logs,
        "n_logs",
    )?;
    check_len(
        path,
        "LogLayout::class_name",
        l.class_name.len(),
        l.n_logs,
        "n_logs",
    )?;
    if l.first_element[0] != 0 {
        return Err(out_err(
            path,
            format!(
                "LogLayout::first_element[0] = {}: must be 0",
                l.first_element[0]
            ),
        ));
    }
    if let Some(w) = l.first_element.windows(2).position(|w| w[1] <= w[0]) {
        return Err(out_err(
            path,
            format!(
                "LogLayout::first_element is not increasing at log {w}: \
                 every log needs at least one element"
            ),
        ));
    }
    check_len(
        path,
        "LogLayout::element_offsets",
        l.element_offsets.len(),
        l.first_element[l.n_logs],
        "first_element[n_logs]",
    )
}

fn check_diagnostic_names(path: &Path, names: &[(&str, &str)]) -> Result<()> {
    for (i, (name, units)) in names.iter().enumerate() {
        check_name(path, "diagnostic name", name)?;
        if *name == "time" {
            return Err(out_err(
                path,
                "diagnostic name \"time\" is reserved for /diagnostics/time",
            ));
        }
        if names[..i].iter().any(|(n, _)| n == name) {
            return Err(out_err(
                path,
                format!("diagnostic name {name:?} is listed twice"),
            ));
        }
        vlu(path, &format!("units of {name}"), units)?;
    }
    Ok(())
}

fn check_name(path: &Path, what: &str, name: &str) -> Result<()> {
    if name.is_empty() || name == "." || name.contains('/') || name.contains('\0') {
        return Err(out_err(
            path,
            format!("{what} {name:?}: must be non-empty, not \".\", without '/' or NUL"),
        ));
    }
    Ok(())
}

fn check_len(path: &Path, what: &str, got: usize, want: usize, rule: &str) -> Result<()> {
    if got != want {
        return Err(out_err(
            path,
            format!("{what} has {got} values, expected {want} ({rule})"),
        ));
    }
    Ok(())
}

fn check_time(path: &Path, what: &str, t: f64) -> Result<()> {
    if !t.is_finite() {
        return Err(out_err(path, format!("{what}: time {t} is not finite")));
    }
    Ok(())
}

/// HDF5 opens a file for writing with `O_TRUNC` and only then tries to lock it, so creating
/// over a file another process holds open destroys it even though the create then fails.
/// Ask first: HDF5's lock is `flock(2)`, the same lock `File::try_lock` takes.
pub(crate) fn refuse_if_locked(path: &Path) -> Result<()> {
    let Ok(existing) = std::fs::File::open(path) else {
        return Ok(()); // absent or unreadable: HDF5 reports what is wrong
    };
    match existing.try_lock() {
        Ok(()) => Ok(()), // released when `existing` is dropped
        Err(TryLockError::WouldBlock) => Err(out_err(
            path,
            "the file is open in another program (h5py, ParaView, another run); close it first, \
             or choose another output path",
        )),
        Err(TryLockError::Error(_)) => Ok(()), // locking unsupported here: nothing to learn
    }
}

// ---------------------------------------------------------------------------------------
// HDF5 helpers

/// Writes the rows of a C-ordered plane `data` (`row_len` values per row) into a 2-D
/// dataset (`k = None`) or into time level `k` of a 3-D dataset. Row by row because
/// hdf5-metno takes multi-dimensional input only as `ndarray` views, which this crate does
/// not depend on; the chunk cache makes each row a memory copy.
fn write_rows(ds: &Dataset, k: Option<usize>, data: &[f64], row_len: usize) -> h5::Result<()> {
    for (i, row) in data.chunks_exact(row_len).enumerate() {
        match k {
            None => ds.write_slice(row, (i, ..))?,
            Some(k) => ds.write_slice(row, (k, i, ..))?,
        }
    }
    Ok(())
}

fn append_scalar(ds: &Dataset, k: usize, value: f64) -> h5::Result<()> {
    ds.resize(k + 1)?;
    ds.write_slice(&[value][..], k..k + 1)
}

fn create_group(path: &Path, parent: &h5::File, name: &str) -> Result<Group> {
    parent
        .create_group(name)
        .ctx_with(path, || format!("creating /{name}"))
}

fn fixed_2d(
    path: &Path,
    g: &Group,
    name: &str,
    n0: usize,
    n1: usize,
    units: &str,
    long: &str,
) -> Result<Dataset> {
    let b = g.new_dataset::<f64>().shape((n0, n1));
    created(path, g, name, b, units, long)
}

fn growing_1d<T: h5::H5Type>(
    path: &Path,
    g: &Group,
    name: &str,
    units: &str,
    long: &str,
) -> Result<Dataset> {
    let b = g
        .new_dataset::<T>()
        .shape([Extent::resizable(0)])
        .chunk(steps_per_chunk(std::mem::size_of::<T>()));
    created(path, g, name, b, units, long)
}

#[allow(clippy::too_many_arguments)]
fn growing_2d<T: h5::H5Type>(
    path: &Path,
    g: &Group,
    name: &str,
    n: usize,
    steps: usize,
    units: &str,
    long: &str,
) -> Result<Dataset> {
    let b = g
        .new_dataset::<T>()
        .shape([Extent::resizable(0), Extent::fixed(n)])
        .chunk((steps, n));
    created(path, g, name, b, units, long)
}

/// Creates the dataset `b` describes as `name` in `g`, with its units and long name.
fn created(
    path: &Path,
    g: &Group,
    name: &str,
    b: h5::DatasetBuilderEmptyShape,
    units: &str,
    long: &str,
) -> Result<Dataset> {
    let ds = b
        .create(name)
        .ctx_with(path, || format!("creating {}/{name}", g.name()))?;
    set_units(path, &ds, units, long)?;
    Ok(ds)
}

/// The growing `time` dataset of group `g` (simulated time of each `row`), made its
/// dimension scale.
fn time_axis(path: &Path, g: &Group, row: &str) -> Result<Dataset> {
    let long = format!("simulated time of each {row}");
    let time = growing_1d::<f64>(path, g, "time", "s", &long)?;
    dims::make_coordinate(&time)
        .ctx_with(path, || format!("making {}/time a dimension", g.name()))?;
    Ok(time)
}

/// How many steps of `bytes_per_step` fit in one chunk of about [`SMALL_CHUNK_BYTES`].
fn steps_per_chunk(bytes_per_step: usize) -> usize {
    (SMALL_CHUNK_BYTES / bytes_per_step.max(1)).clamp(1, MAX_STEPS_PER_CHUNK)
}

/// `units` always; `long_name` when not empty.
fn set_units(path: &Path, ds: &Dataset, units: &str, long: &str) -> Result<()> {
    write_str_attr(path, ds, "units", units)?;
    if !long.is_empty() {
        write_str_attr(path, ds, "long_name", long)?;
    }
    Ok(())
}

impl OutputWriter {
    /// Records the folder the scene's relative paths (node files, bank lines, sections,
    /// rasters) are read from, as the root attribute `scene_dir` (absolute when it can be
    /// made so), replacing an earlier one: `driftwood plot` rebuilds the stored scene from
    /// there to draw its piers and trees, wherever the output was written.
    pub(crate) fn write_scene_dir(&self, dir: &Path) -> Result<()> {
        let dir = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
        if self.file.attr("scene_dir").is_ok() {
            self.file
                .delete_attr("scene_dir")
                .ctx(&self.path, "replacing the attribute scene_dir")?;
        }
        write_str_attr(&self.path, &self.file, "scene_dir", &dir.to_string_lossy())
    }
}

fn write_str_attr(path: &Path, loc: &h5::Location, name: &str, text: &str) -> Result<()> {
    let value = vlu(path, name, text)?;
    loc.new_attr::<VarLenUnicode>()
        .shape(())
        .create(name)
        .and_then(|a| a.write_scalar(&value))
        .ctx_with(path, || {
            format!("writing the attribute {}:{name}", loc.name())
        })
}

fn vlu(path: &Path, what: &str, text: &str) -> Result<VarLenUnicode> {
    text.parse::<VarLenUnicode>().map_err(|e| {
        out_err(
            path,
            format!("{what}: cannot be stored as an HDF5 string: {e}"),
        )
    })
}

fn out_err(path: &Path, message: impl Into<String>) -> Error {
    Error::Output {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Attaches the output path and what was being done to an HDF5 (or any) error.
/// (`ctx_with` builds its message only on failure.)
trait Ctx<T> {
    fn ctx(self, path: &Path, what: &str) -> Result<T>;
    fn ctx_with<S: Display>(self, path: &Path, what: impl FnOnce() -> S) -> Result<T>;
}

impl<T, E: Display> Ctx<T> for std::result::Result<T, E> {
    fn ctx(self, path: &Path, what: &str) -> Result<T> {
        self.map_err(|e| out_err(path, format!("{what}: {e}")))
    }

    fn ctx_with<S: Display>(self, path: &Path, what: impl FnOnce() -> S) -> Result<T> {
        self.map_err(|e| out_err(path, format!("{}: {e}", what())))
    }
}
