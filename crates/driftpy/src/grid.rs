//! `driftwood.Grid`: the core's boundary-fitted grid, with its arrays as read-only numpy
//! arrays made once (the grid never changes) and handed out again on every access.
use crate::arrays::{readonly_1d, readonly_2d};
use crate::errors::{to_py, CoreResultExt};
use crate::scene::PyScene;
use driftcore::grid::Grid;
use driftcore::scene::build::{bed_spec, grid_spec};
use driftcore::Error;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::sync::GILOnceCell;
use pyo3::types::PyDict;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The `nodes` argument of [`PyGrid::array`]: a node array, a cell array.
const NODES: bool = true;
const CELLS: bool = false;

/// The read-only arrays of a grid, each made on first use.
#[derive(Default)]
pub struct GridArrays {
    x: GILOnceCell<Py<PyArray2<f64>>>,
    y: GILOnceCell<Py<PyArray2<f64>>>,
    xc: GILOnceCell<Py<PyArray2<f64>>>,
    yc: GILOnceCell<Py<PyArray2<f64>>>,
    z_b: GILOnceCell<Py<PyArray2<f64>>>,
    area: GILOnceCell<Py<PyArray2<f64>>>,
    z_nodes: GILOnceCell<Py<PyArray2<f64>>>,
    s: GILOnceCell<Py<PyArray1<f64>>>,
    n: GILOnceCell<Py<PyArray1<f64>>>,
}

/// A structured boundary-fitted grid: ``ni × nj`` cells, ``(ni+1) × (nj+1)`` nodes.
///
/// Index ``i`` runs downstream, ``j`` from the left bank (looking downstream) to the right
/// bank; cell arrays have shape ``(ni, nj)``, node arrays ``(ni+1, nj+1)``. All arrays are
/// read-only views made once; ``.copy()`` them to modify.
///
/// Build one with ``Grid.from_arrays(x, y, z_b)`` (your own nodes), ``Grid.from_file(path)``
/// (a node file), ``Grid.from_scene(scene)`` or ``Grid.generate(kind, ...)`` (the generators).
#[pyclass(module = "driftwood", name = "Grid", frozen)]
pub struct PyGrid {
    pub grid: Grid,
    /// Node bed elevations [m], when the grid came from nodes (arrays or a file).
    pub z_nodes: Option<Vec<f64>>,
    pub arrays: GridArrays,
}

impl PyGrid {
    /// `data` as the read-only array in `cell` (made on first use): of shape (ni+1, nj+1) for
    /// a node array, (ni, nj) for a cell array.
    fn array<'py>(
        &self,
        py: Python<'py>,
        cell: &GILOnceCell<Py<PyArray2<f64>>>,
        data: &[f64],
        nodes: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let extra = usize::from(nodes);
        let (rows, cols) = (self.grid.ni + extra, self.grid.nj + extra);
        cached(py, cell, || readonly_2d(py, data, rows, cols))
    }

    pub fn new(grid: Grid, z_nodes: Option<Vec<f64>>) -> PyGrid {
        PyGrid {
            grid,
            z_nodes,
            arrays: GridArrays::default(),
        }
    }

    /// Writes the node file (format of `driftcore::grid::generators`) into a new temporary
    /// directory; returns the directory (removed when dropped) and the file's path.
    pub fn write_temp_node_file(&self) -> PyResult<(tempfile::TempDir, PathBuf)> {
        let dir = tempfile::Builder::new()
            .prefix("driftwood-grid-")
            .tempdir()
            .map_err(|e| {
                to_py(Error::Io {
                    path: std::env::temp_dir(),
                    message: format!("creating a directory for the node file: {e}"),
                })
            })?;
        let path = dir.path().join("nodes.txt");
        self.write_node_file(&path)?;
        Ok((dir, path))
    }

    fn write_node_file(&self, path: &Path) -> PyResult<()> {
        let Some(z) = &self.z_nodes else {
            return Err(to_py(Error::arg(
                "grid",
                "a generated grid",
                "a grid with node elevations (Grid.from_arrays or Grid.from_file); a generated grid is given by the scene's [grid] section",
            )));
        };
        let g = &self.grid;
        let io = |e: std::io::Error| {
            to_py(Error::Output {
                path: path.to_path_buf(),
                message: e.to_string(),
            })
        };
        let mut w = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
        // Rust prints the shortest decimal that reads back to the same f64: the file holds
        // the arrays exactly.
        writeln!(
            w,
            "# driftwood node file: `ni nj`, then (ni+1)(nj+1) lines `x y z_b` [m], i-major"
        )
        .map_err(io)?;
        writeln!(w, "{} {}", g.ni, g.nj).map_err(io)?;
        for ((x, y), z) in g.x.iter().zip(&g.y).zip(z) {
            writeln!(w, "{x:?} {y:?} {z:?}").map_err(io)?;
        }
        w.flush().map_err(io)
    }

    /// The grid of a scene's `[grid]` and `[bed]` sections given as dicts, as a scene builds
    /// it. `lines`: polylines (argument name, rows of 2 or 3 numbers) written as CSV files
    /// `NAME.csv` into a temporary directory the grid section's file names are relative to;
    /// an error about such a file names the argument instead.
    fn from_sections(
        py: Python<'_>,
        grid: Bound<'_, PyDict>,
        bed: Option<&Bound<'_, PyDict>>,
        lines: Option<&[(&str, Vec<Vec<f64>>)]>,
    ) -> PyResult<Self> {
        // The smallest complete scene around the two sections (the other sections are
        // required by the schema but do not touch the grid).
        let d = PyDict::new(py);
        d.set_item("grid", grid)?;
        d.set_item("bed", bed.cloned().unwrap_or_else(|| PyDict::new(py)))?;
        let initial = PyDict::new(py);
        initial.set_item("kind", "depth")?;
        initial.set_item("depth_m", 0.0)?;
        d.set_item("initial", initial)?;
        let wall = PyDict::new(py);
        wall.set_item("kind", "wall")?;
        let b = PyDict::new(py);
        b.set_item("upstream", wall.copy()?)?;
        b.set_item("downstream", wall)?;
        d.set_item("boundaries", b)?;
        let time = PyDict::new(py);
        time.set_item("end_s", 1.0)?;
        d.set_item("time", time)?;
        let Some(lines) = lines else {
            let scene = crate::scene::scene_from_dict(&d, None, "<Grid.generate>")?;
            return PyGrid::build_from_scene(&scene.scene);
        };
        let io = |e: std::io::Error| to_py(Error::arg("lines", "a temporary file", &e.to_string()));
        let dir = tempfile::Builder::new()
            .prefix("driftwood-lines-")
            .tempdir()
            .map_err(io)?;
        let mut renames = vec![];
        for (name, rows) in lines {
            let path = dir.path().join(format!("{name}.csv"));
            let mut w = std::io::BufWriter::new(std::fs::File::create(&path).map_err(io)?);
            for r in rows {
                let text: Vec<String> = r.iter().map(|v| format!("{v:?}")).collect();
                writeln!(w, "{}", text.join(",")).map_err(io)?;
            }
            w.flush().map_err(io)?;
            renames.push((path.display().to_string(), format!("`{name}` (the array)")));
        }
        let scene = crate::scene::scene_from_dict(
            &d,
            Some(dir.path().to_path_buf()),
            "<Grid.from_banks / from_centreline>",
        )?;
        let grid = PyGrid::build_core(&scene.scene)
            .map_err(|e| match e {
                Error::SceneSyntax {
                    file,
                    line,
                    message,
                } => {
                    let file = renames
                        .iter()
                        .find(|(p, _)| *p == file)
                        .map_or(file, |(_, n)| n.clone());
                    let message = renames
                        .iter()
                        .fold(message, |m, (p, n)| m.replace(p.as_str(), n));
                    Error::SceneSyntax {
                        file,
                        line,
                        message,
                    }
                }
                e => e,
            })
            .py()?;
        Ok(PyGrid::new(grid, None))
    }

    /// The grid of a scene, built as `Simulation::new` builds it.
    pub fn build_from_scene(scene: &driftcore::Scene) -> PyResult<PyGrid> {
        Ok(PyGrid::new(PyGrid::build_core(scene).py()?, None))
    }

    /// The grid of a scene's `[grid]` and `[bed]`, errors located in the scene's text.
    fn build_core(scene: &driftcore::Scene) -> driftcore::Result<Grid> {
        let f = &scene.file;
        let build = || -> driftcore::Result<Grid> {
            let spec = grid_spec(&f.grid, scene)?;
            let bed = bed_spec(&f.bed)?;
            Grid::build(&spec, &bed, f.flow.gravity_ms2)
        };
        build().map_err(|e| scene.locate_error(e))
    }
}

pymethods_with_getters! {
    #[pymethods]
    impl PyGrid {
        get(self, py, 'py) {
            /// Number of cells along the channel (i).
            ni -> usize = self.grid.ni;
            /// Number of cells across the channel (j).
            nj -> usize = self.grid.nj;
            /// Shape of the cell arrays, (ni, nj).
            shape -> (usize, usize) = (self.grid.ni, self.grid.nj);
            /// Centreline distance of each node row [m], shape (ni+1,).
            s -> PyResult<Bound<'py, PyArray1<f64>>> = cached(py, &self.arrays.s, || readonly_1d(py, &self.grid.s_rows));
            /// Offset of each node column from the centreline [m] (+ = left bank), shape (nj+1,).
            n -> PyResult<Bound<'py, PyArray1<f64>>> = cached(py, &self.arrays.n, || readonly_1d(py, &self.grid.n_cols));
            /// Centreline length [m].
            length -> f64 = self.grid.length();
            /// Node x coordinates [m], shape (ni+1, nj+1).
            x -> PyResult<Bound<'py, PyArray2<f64>>> = self.array(py, &self.arrays.x, &self.grid.x, NODES);
            /// Node y coordinates [m], shape (ni+1, nj+1).
            y -> PyResult<Bound<'py, PyArray2<f64>>> = self.array(py, &self.arrays.y, &self.grid.y, NODES);
            /// Cell centroid x [m], shape (ni, nj).
            xc -> PyResult<Bound<'py, PyArray2<f64>>> = self.array(py, &self.arrays.xc, &self.grid.metrics.xc, CELLS);
            /// Cell centroid y [m], shape (ni, nj).
            yc -> PyResult<Bound<'py, PyArray2<f64>>> = self.array(py, &self.arrays.yc, &self.grid.metrics.yc, CELLS);
            /// Bed elevation per cell [m], shape (ni, nj).
            z_b -> PyResult<Bound<'py, PyArray2<f64>>> = self.array(py, &self.arrays.z_b, &self.grid.z_bed, CELLS);
            /// Cell area [m²], shape (ni, nj).
            area -> PyResult<Bound<'py, PyArray2<f64>>> = self.array(py, &self.arrays.area, &self.grid.metrics.area, CELLS);
            /// Node bed elevations [m], shape (ni+1, nj+1), for grids made from nodes; None for a
            /// generated grid (its bed is defined per cell).
            z_nodes -> PyResult<Option<Bound<'py, PyArray2<f64>>>> =
                self.z_nodes.as_ref().map(|z| self.array(py, &self.arrays.z_nodes, z, NODES)).transpose();
        }

        /// A grid from node arrays: ``x``, ``y`` [m] and bed elevation ``z_b`` [m], each of shape
        /// ``(ni+1, nj+1)``, ``i`` downstream and ``j`` from the left to the right bank (from
        /// ``numpy.meshgrid(s, n, indexing="ij")``, not the default ``"xy"``). Cell bed elevations
        /// are the mean of their four nodes. A wrong shape or a NaN raises ArgumentError naming
        /// the array (and the node (i, j)); arrays that are transposed or run from the right bank
        /// raise GridError saying so; folded cells raise GridError with the cell.
        #[staticmethod]
        fn from_arrays(
            x: &Bound<'_, PyAny>,
            y: &Bound<'_, PyAny>,
            z_b: &Bound<'_, PyAny>,
        ) -> PyResult<Self> {
            let x = node_array("x", x, None)?;
            let shape = x.dim();
            let y = node_array("y", y, Some(shape))?;
            let z = node_array("z_b", z_b, Some(shape))?;
            let (ni, nj) = (shape.0 - 1, shape.1 - 1);
            let flat = |a: numpy::ndarray::Array2<f64>| a.iter().copied().collect::<Vec<f64>>();
            let z = flat(z);
            let grid = Grid::from_node_arrays(ni, nj, flat(x), flat(y), z.clone()).py()?;
            Ok(PyGrid::new(grid, Some(z)))
        }

        /// Reads a node file: ``ni nj`` on the first data line, then ``(ni+1)(nj+1)`` lines
        /// ``x y z_b`` [m], i-major; ``#`` starts a comment (the format of ``grid.kind = "file"``).
        #[staticmethod]
        fn from_file(path: PathBuf) -> PyResult<Self> {
            let nodes = driftcore::grid::generators::read_grid_file(&path).py()?;
            let z = nodes.z_nodes.clone().unwrap_or_default();
            let grid = Grid::from_node_arrays(nodes.ni, nodes.nj, nodes.x, nodes.y, z.clone()).py()?;
            Ok(PyGrid::new(grid, Some(z)))
        }

        /// The grid of a scene's ``[grid]`` and ``[bed]`` sections, exactly as a simulation of
        /// the scene has it (without building the rest).
        #[staticmethod]
        fn from_scene(scene: &Bound<'_, PyScene>) -> PyResult<Self> {
            PyGrid::build_from_scene(&scene.get().scene)
        }

        /// A generated channel: ``kind`` is "straight", "meander" or "kinoshita", the keyword
        /// arguments are the keys of a scene's ``[grid]`` section (``length_m``, ``width_m``,
        /// ``cells_along``, ``cells_across``, ``theta0_deg``, ``wavelength_m``, ``bends``, ...)
        /// and ``bed`` a dict of ``[bed]`` keys (``slope``, ``point_bar``, ...). Validated as a
        /// scene is; errors name the scene key (``grid.width_m``).
        #[staticmethod]
        #[pyo3(signature = (kind, *, bed = None, **keys))]
        fn generate(
            py: Python<'_>,
            kind: &str,
            bed: Option<&Bound<'_, PyDict>>,
            keys: Option<&Bound<'_, PyDict>>,
        ) -> PyResult<Self> {
            let grid = PyDict::new(py);
            grid.set_item("kind", kind)?;
            if let Some(k) = keys {
                grid.update(k.as_mapping())?;
            }
            PyGrid::from_sections(py, grid, bed, None)
        }

        /// A grid fitted between two bank lines (``grid.kind = "banks"``): ``left`` and ``right``
        /// are arrays of shape (n, 2) of x, y [m] (n ≥ 2; ``left`` is the left bank looking
        /// downstream), both from upstream to downstream. The keyword arguments are the other
        /// keys of a scene's ``[grid]`` section (``cells_along`` and ``cells_across``, or
        /// ``cell_size_m``; ``smoothing_iterations``, ``cluster_along``, ...) and ``bed`` a dict of
        /// ``[bed]`` keys. Errors are those of the scene (banks that cross, too few points, ...),
        /// naming ``left`` or ``right``.
        #[staticmethod]
        #[pyo3(signature = (left, right, *, bed = None, **keys))]
        fn from_banks(
            py: Python<'_>,
            left: &Bound<'_, PyAny>,
            right: &Bound<'_, PyAny>,
            bed: Option<&Bound<'_, PyDict>>,
            keys: Option<&Bound<'_, PyDict>>,
        ) -> PyResult<Self> {
            let lines = [
                ("left", line_array("left", left, 2)?),
                ("right", line_array("right", right, 2)?),
            ];
            let grid = PyDict::new(py);
            grid.set_item("kind", "banks")?;
            if let Some(k) = keys {
                grid.update(k.as_mapping())?;
            }
            grid.set_item("left_bank", "left.csv")?;
            grid.set_item("right_bank", "right.csv")?;
            PyGrid::from_sections(py, grid, bed, Some(&lines))
        }

        /// A grid fitted around a centreline (``grid.kind = "centreline"``): ``centreline`` is an
        /// array of shape (n, 2) of x, y [m] from upstream to downstream, or (n, 3) with the
        /// width [m] at each vertex; else give ``width_m`` (constant) or ``widths_m``
        /// ([[station_m, width_m], ...]) among the keyword arguments, which are the other keys of
        /// a scene's ``[grid]`` section, as for ``from_banks``.
        #[staticmethod]
        #[pyo3(signature = (centreline, *, bed = None, **keys))]
        fn from_centreline(
            py: Python<'_>,
            centreline: &Bound<'_, PyAny>,
            bed: Option<&Bound<'_, PyDict>>,
            keys: Option<&Bound<'_, PyDict>>,
        ) -> PyResult<Self> {
            let line = line_array("centreline", centreline, 3)?;
            let grid = PyDict::new(py);
            grid.set_item("kind", "centreline")?;
            if let Some(k) = keys {
                grid.update(k.as_mapping())?;
            }
            grid.set_item("path", "centreline.csv")?;
            PyGrid::from_sections(py, grid, bed, Some(&[("centreline", line)]))
        }

        /// Writes the node file (readable by ``Grid.from_file`` and ``grid.kind = "file"``).
        /// Only for grids with node elevations (from arrays or a file).
        fn to_file(&self, path: PathBuf) -> PyResult<()> {
            self.write_node_file(&path)
        }

        /// The cell containing the point (x, y) [m] as (i, j), or None if outside the grid.
        fn locate(&self, x: f64, y: f64) -> Option<(usize, usize)> {
            self.grid
                .locate(x, y, usize::MAX)
                .map(|(c, _, _)| (c / self.grid.nj, c % self.grid.nj))
        }

        /// World position (x, y) [m] of channel coordinates s (along the centreline) and
        /// n (across, + = left) [m].
        fn channel_to_world(&self, s: f64, n: f64) -> (f64, f64) {
            let p = self.grid.channel_to_world(s, n);
            (p[0], p[1])
        }

        fn __repr__(&self) -> String {
            let g = &self.grid;
            let area: f64 = g.metrics.area.iter().sum();
            format!(
                "Grid({} × {} cells, {} × {} nodes, centreline {:.1} m, area {:.1} m²{})",
                g.ni,
                g.nj,
                g.ni + 1,
                g.nj + 1,
                g.length(),
                area,
                if self.z_nodes.is_some() {
                    ", from nodes"
                } else {
                    ""
                }
            )
        }
    }
}

/// The cached array, made by `make` on first use.
pub fn cached<'py, T, F>(
    py: Python<'py>,
    cell: &GILOnceCell<Py<T>>,
    make: F,
) -> PyResult<Bound<'py, T>>
where
    F: FnOnce() -> PyResult<Bound<'py, T>>,
{
    cell.get_or_try_init(py, || make().map(Bound::unbind))
        .map(|a| a.bind(py).clone())
}

/// The node array `name` as (ni+1, nj+1) floats: any array-like of numbers (converted as
/// ``numpy.asarray(a, dtype=float)``), two-dimensional, at least 2 × 2 nodes, and of `shape`
/// when given (that of ``x``); otherwise an ArgumentError naming the array and both shapes.
fn node_array(
    name: &str,
    a: &Bound<'_, PyAny>,
    shape: Option<(usize, usize)>,
) -> PyResult<numpy::ndarray::Array2<f64>> {
    let py = a.py();
    let expected = match shape {
        None => "a 2-D array of shape (ni+1, nj+1), ni, nj ≥ 1: i downstream, j from the left bank"
            .to_string(),
        Some((r, c)) => format!("shape ({r}, {c}), that of x"),
    };
    let np = py.import("numpy")?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", np.getattr("float64")?)?;
    let arr = np
        .call_method("asarray", (a,), Some(&kwargs))
        .map_err(|e| {
            to_py(Error::arg(
                name,
                describe(a),
                &format!("an array of numbers ({e})"),
            ))
        })?;
    let dims: Vec<usize> = arr.getattr("shape")?.extract()?;
    let shape_text = shape_text(&dims);
    let ok = dims.len() == 2
        && match shape {
            None => dims[0] >= 2 && dims[1] >= 2,
            Some((r, c)) => dims == [r, c],
        };
    if !ok {
        return Err(to_py(Error::arg(name, shape_text, &expected)));
    }
    let arr = arr.downcast_into::<PyArray2<f64>>()?;
    Ok(arr.readonly().as_array().to_owned())
}

/// A polyline argument: an array of shape (n, 2) of x, y [m], or (n, 3) when `max_cols` is 3
/// (a centreline with its width), n ≥ 2, finite; otherwise an ArgumentError naming it.
fn line_array(name: &str, a: &Bound<'_, PyAny>, max_cols: usize) -> PyResult<Vec<Vec<f64>>> {
    let py = a.py();
    let expected = if max_cols == 3 {
        "an array of shape (n, 2) of x, y [m], or (n, 3) with the width [m], n ≥ 2, from upstream to downstream"
    } else {
        "an array of shape (n, 2) of x, y [m], n ≥ 2, from upstream to downstream"
    };
    let np = py.import("numpy")?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", np.getattr("float64")?)?;
    let arr = np
        .call_method("asarray", (a,), Some(&kwargs))
        .map_err(|_| to_py(Error::arg(name, describe(a), expected)))?;
    let dims: Vec<usize> = arr.getattr("shape")?.extract()?;
    if !(dims.len() == 2 && dims[0] >= 2 && (2..=max_cols).contains(&dims[1])) {
        return Err(to_py(Error::arg(name, shape_text(&dims), expected)));
    }
    let arr = arr.downcast_into::<PyArray2<f64>>()?;
    let rows: Vec<Vec<f64>> = arr
        .readonly()
        .as_array()
        .rows()
        .into_iter()
        .map(|r| r.to_vec())
        .collect();
    if let Some(k) = rows.iter().position(|r| !r.iter().all(|v| v.is_finite())) {
        return Err(to_py(Error::arg(
            &format!("{name}[{k}]"),
            format!("{:?}", rows[k]),
            "finite coordinates [m]",
        )));
    }
    Ok(rows)
}

/// numpy's spelling of a shape: "shape (11,)", "shape (3, 4)".
fn shape_text(dims: &[usize]) -> String {
    let dims: Vec<String> = dims.iter().map(usize::to_string).collect();
    let comma = if dims.len() == 1 { "," } else { "" };
    format!("shape ({}{comma})", dims.join(", "))
}

fn describe(a: &Bound<'_, PyAny>) -> String {
    let ty = a
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into());
    format!("a {ty}")
}
