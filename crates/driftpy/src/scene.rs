//! `driftwood.Scene`: a parsed scene (the core's `Scene`), from a TOML file, TOML text or a
//! Python dict. Every way in goes through `Scene::from_toml` (and later `Simulation::new`),
//! so the checks and messages are the CLI's.
//!
//! A dict is converted to a `toml::Table` value by value and written out as TOML text, which
//! becomes the scene's text: the lines that errors name refer to that text (`Scene.text`).
use crate::errors::CoreResultExt;
use crate::grid::PyGrid;
use driftcore::scene::OverrideFrom;
use driftcore::{Error, Scene};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A scene: the TOML text, where it came from, and the parsed sections.
///
/// Build one with ``Scene(path_or_dict)``, ``Scene.from_file(path)``,
/// ``Scene.from_toml(text)`` or ``Scene.from_dict(d)``. Scenes are immutable;
/// ``with_override`` and ``with_grid`` return new ones.
#[pyclass(module = "driftwood", name = "Scene", frozen)]
pub struct PyScene {
    pub scene: Scene,
    /// The node file written for a user grid (``with_grid``); removed when the last scene
    /// that names it is gone.
    pub grid_file: Option<Arc<tempfile::TempDir>>,
}

impl PyScene {
    fn derived(&self, scene: Scene) -> PyScene {
        PyScene {
            scene,
            grid_file: self.grid_file.clone(),
        }
    }

    /// A scene from what `Scene(...)` and `Simulation(...)` accept: a Scene, a path or a dict.
    pub fn from_any(source: &Bound<'_, PyAny>) -> PyResult<PyScene> {
        if let Ok(d) = source.downcast::<PyDict>() {
            return scene_from_dict(d, None, "<dict>");
        }
        if let Ok(s) = source.downcast::<PyScene>() {
            return Ok(s.get().derived(s.get().scene.clone()));
        }
        let path: PathBuf = source.extract().map_err(|_| {
            crate::errors::to_py(Error::arg("scene", repr(source), "a Scene, a scene file path (str or os.PathLike) or a dict; for TOML text use Scene.from_toml"))
        })?;
        if let Ok(text) = source.downcast::<PyString>() {
            let text = text.to_str()?;
            if !path.exists() && (text.contains('\n') || text.contains('=')) {
                let first = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
                return Err(crate::errors::to_py(Error::arg(
                    "scene",
                    format!("text starting {:?}", first.trim()),
                    "a scene file path or a dict; this looks like TOML text: use Scene.from_toml(text)",
                )));
            }
        }
        Ok(PyScene {
            scene: Scene::from_path(&path).py()?,
            grid_file: None,
        })
    }
}

/// Turns a Python value into a TOML value; `key` names it in errors.
pub fn to_toml(v: &Bound<'_, PyAny>, key: &str) -> PyResult<toml::Value> {
    let bad = || {
        Error::arg(
            key,
            repr(v),
            "a TOML value: bool, int, float, str, or a list or dict of them",
        )
    };
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return v.extract::<i64>().map(toml::Value::Integer).map_err(|_| {
            crate::errors::to_py(Error::arg(key, repr(v), "an integer that fits in 64 bits"))
        });
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if let Ok(s) = v.downcast::<PyString>() {
        return Ok(toml::Value::String(s.to_str()?.to_string()));
    }
    if let Ok(d) = v.downcast::<PyDict>() {
        return dict_to_table(d, key).map(toml::Value::Table);
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: PyResult<Vec<toml::Value>> = v
            .try_iter()?
            .enumerate()
            .map(|(k, item)| to_toml(&item?, &format!("{key}[{k}]")))
            .collect();
        return items.map(toml::Value::Array);
    }
    // numpy scalars and arrays: through their Python equivalents.
    if v.hasattr("tolist")? && v.hasattr("dtype")? {
        let plain = v.call_method0("tolist")?;
        if !plain.is(v) {
            return to_toml(&plain, key);
        }
    }
    Err(crate::errors::to_py(bad()))
}

fn dict_to_table(d: &Bound<'_, PyDict>, prefix: &str) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let name: String = k
            .extract()
            .map_err(|_| crate::errors::to_py(Error::arg(prefix, repr(&k), "string keys")))?;
        let key = if prefix.is_empty() {
            name.clone()
        } else {
            format!("{prefix}.{name}")
        };
        if v.is_none() {
            // An absent value: leave the key out (the scene's default applies).
            continue;
        }
        t.insert(name, to_toml(&v, &key)?);
    }
    Ok(t)
}

fn repr(v: &Bound<'_, PyAny>) -> String {
    v.repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "<?>".into())
}

fn base_dir_or_cwd(base_dir: Option<PathBuf>) -> PathBuf {
    base_dir.unwrap_or_else(|| PathBuf::from("."))
}

/// A scene from a dict; a `Grid` object as the value of "grid" is written to a node file.
pub fn scene_from_dict(
    d: &Bound<'_, PyDict>,
    base_dir: Option<PathBuf>,
    source: &str,
) -> PyResult<PyScene> {
    let grid_obj = d.get_item("grid")?.filter(|g| g.is_instance_of::<PyGrid>());
    let table = match &grid_obj {
        Some(_) => {
            let copy = d.copy()?;
            copy.del_item("grid")?;
            dict_to_table(&copy, "")?
        }
        None => dict_to_table(d, "")?,
    };
    let text = toml::to_string(&table)
        .map_err(|e| crate::errors::to_py(Error::arg("scene dict", "?", &e.to_string())))?;
    let base = base_dir_or_cwd(base_dir);
    match grid_obj {
        None => Ok(PyScene {
            scene: Scene::from_toml(&text, source, &base).py()?,
            grid_file: None,
        }),
        Some(g) => {
            let grid = g.downcast::<PyGrid>()?.get();
            let (dir, node_file) = grid.write_temp_node_file()?;
            let scene = scene_with_grid_file(&table, source, &base, &node_file)?;
            Ok(PyScene {
                scene,
                grid_file: Some(Arc::new(dir)),
            })
        }
    }
}

/// The scene text with its `[grid]` replaced by `kind = "file"` and the node file's path.
fn scene_with_grid_file(
    table: &toml::Table,
    source: &str,
    base: &Path,
    node_file: &Path,
) -> PyResult<Scene> {
    let mut doc = table.clone();
    let mut grid = toml::Table::new();
    grid.insert("kind".into(), toml::Value::String("file".into()));
    grid.insert(
        "path".into(),
        toml::Value::String(node_file.display().to_string()),
    );
    doc.insert("grid".into(), toml::Value::Table(grid));
    let text = toml::to_string(&doc)
        .map_err(|e| crate::errors::to_py(Error::arg("scene", "?", &e.to_string())))?;
    Scene::from_toml(&text, source, base).py()
}

#[pymethods]
impl PyScene {
    /// Scene(source): from a TOML file (str or os.PathLike) or a dict of sections.
    ///
    /// To parse TOML text, use ``Scene.from_toml(text)``.
    #[new]
    fn new(source: &Bound<'_, PyAny>) -> PyResult<Self> {
        PyScene::from_any(source)
    }

    /// Reads and parses a scene file. Relative paths in it (grid.path) are relative to
    /// the file's directory.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        Ok(PyScene {
            scene: Scene::from_path(&path).py()?,
            grid_file: None,
        })
    }

    /// Parses scene text; ``name`` names it in error messages, relative paths resolve
    /// against ``base_dir`` (default: the current directory).
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>", base_dir = None))]
    fn from_toml(text: &str, name: &str, base_dir: Option<PathBuf>) -> PyResult<Self> {
        Ok(PyScene {
            scene: Scene::from_toml(text, name, &base_dir_or_cwd(base_dir)).py()?,
            grid_file: None,
        })
    }

    /// A scene from a dict of sections, e.g.
    /// ``{"grid": {"kind": "straight", "length_m": 1000.0}, "time": {"end_s": 60.0}, ...}``.
    ///
    /// Values are bool, int, float, str, lists and dicts (numpy scalars and arrays are
    /// converted); None leaves a key out. The value of "grid" may be a ``Grid`` (see
    /// ``with_grid``). The dict is written as TOML text (``Scene.text``), which errors refer to.
    #[staticmethod]
    #[pyo3(signature = (d, base_dir = None, name = "<dict>"))]
    fn from_dict(d: &Bound<'_, PyDict>, base_dir: Option<PathBuf>, name: &str) -> PyResult<Self> {
        scene_from_dict(d, base_dir, name)
    }

    /// A copy with one value set by dotted key, e.g. ``with_override("time.end_s", 60.0)``
    /// or ``with_override("piers[0].width_m", 2)``; the same as the CLI's ``--set``.
    ///
    /// The result is validated (``validate``): a bad value raises here, not in
    /// ``Simulation()``.
    fn with_override(&self, py: Python<'_>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<Self> {
        let v = to_toml(value, key)?;
        let scene = self
            .scene
            .with_override_from(key, &v.to_string(), OverrideFrom::Python)
            .py()?;
        py.allow_threads(|| scene.validate()).py()?;
        Ok(self.derived(scene))
    }

    /// Runs every check ``Simulation(scene)`` makes that needs no flow — keys and values, the
    /// grid, bed, boundaries, piers, trees and logs built, the memory budget, the run
    /// control — and raises the same error (``SceneError`` with key and line, ...). Nothing
    /// is spun up or run. Only what depends on the spun-up flow is left to ``Simulation()``:
    /// supply regions wet, the initial logs placed, a fixed time step within the CFL limit.
    fn validate(&self, py: Python<'_>) -> PyResult<()> {
        let scene = &self.scene;
        py.allow_threads(|| scene.validate()).py()
    }

    /// A copy with several overrides applied in order: ``with_overrides({"time.end_s": 60})``;
    /// validated once all are applied.
    fn with_overrides(&self, py: Python<'_>, overrides: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut scene = self.scene.clone();
        for (k, v) in overrides.iter() {
            let key: String = k.extract()?;
            scene = scene
                .with_override_from(&key, &to_toml(&v, &key)?.to_string(), OverrideFrom::Python)
                .py()?;
        }
        py.allow_threads(|| scene.validate()).py()?;
        Ok(self.derived(scene))
    }

    /// A copy whose grid is ``grid`` (a ``Grid`` with node elevations, e.g. from
    /// ``Grid.from_arrays``): the nodes are written to a node file in a temporary directory
    /// (kept while a scene uses it) and ``[grid]`` becomes ``kind = "file"`` with its path.
    /// The scene's ``[bed]`` section is still added to the node elevations (slope, bars):
    /// leave it out for a surveyed bed.
    fn with_grid(&self, grid: &Bound<'_, PyGrid>) -> PyResult<Self> {
        let table: toml::Table = toml::from_str(&self.scene.text).map_err(|e| {
            crate::errors::to_py(Error::SceneSyntax {
                file: self.scene.source.clone(),
                line: 0,
                message: e.to_string(),
            })
        })?;
        let (dir, node_file) = grid.get().write_temp_node_file()?;
        let source = format!("{} (grid from a Grid object)", self.scene.source);
        let scene = scene_with_grid_file(&table, &source, &self.scene.base_dir, &node_file)?;
        Ok(PyScene {
            scene,
            grid_file: Some(Arc::new(dir)),
        })
    }

    /// Pickling (e.g. to send a scene to Dask workers): the scene is its text, name and base
    /// directory, rebuilt with ``Scene.from_toml`` (a grid from ``with_grid`` is a file path in
    /// the text, readable only on this machine).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(PyObject, (String, String, PathBuf))> {
        let s = &slf.get().scene;
        let from_toml = slf.get_type().getattr("from_toml")?.unbind();
        Ok((
            from_toml,
            (s.text.clone(), s.source.clone(), s.base_dir.clone()),
        ))
    }

    /// The scene's TOML text (for a dict scene, the text it was written as).
    #[getter]
    fn text(&self) -> &str {
        &self.scene.text
    }

    /// Where the scene came from: a path, "<string>" or "<dict>".
    #[getter]
    fn source(&self) -> &str {
        &self.scene.source
    }

    /// Directory that relative paths in the scene resolve against.
    #[getter]
    fn base_dir(&self) -> PathBuf {
        self.scene.base_dir.clone()
    }

    /// The scene's title ("" if none).
    #[getter]
    fn title(&self) -> &str {
        &self.scene.file.title
    }

    /// Simulated duration, time.end_s [s].
    #[getter]
    fn end_time(&self) -> f64 {
        self.scene.file.time.end_s
    }

    /// Interval between saved steps, output.interval_s [s].
    #[getter]
    fn output_interval(&self) -> f64 {
        self.scene.file.output.interval_s
    }

    /// The scene as a dict (parsed from ``text`` with tomllib).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("tomllib")?
            .call_method1("loads", (self.scene.text.as_str(),))
    }

    fn __repr__(&self) -> String {
        let f = &self.scene.file;
        let g = &f.grid;
        let grid = match g.kind {
            driftcore::scene::schema::GridKind::File => {
                format!("grid from file {}", g.path.as_deref().unwrap_or("?"))
            }
            kind => format!(
                "{} grid {} × {} cells",
                format!("{kind:?}").to_lowercase(),
                g.cells_along,
                g.cells_across
            ),
        };
        format!(
            "Scene({:?}: {grid}, end {} s, {} piers, {} tree zones)",
            self.scene.source,
            f.time.end_s,
            f.piers.len(),
            f.trees.len()
        )
    }
}
