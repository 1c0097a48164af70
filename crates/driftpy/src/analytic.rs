//! Exact solutions (`driftcore::analytic`) as numpy-vectorised functions. The arguments that
//! vary (x, t, ...) are array-likes broadcast against each other as numpy does; the result
//! has the broadcast shape (a float when every argument is a scalar). Parameters of a case
//! (depths, discharge, g) are scalars. The physics is all in the core: each function here
//! maps one core function over the broadcast elements.
use crate::errors::to_py;
use driftcore::analytic as an;
use driftcore::Error;
use numpy::ndarray::{ArrayD, ArrayViewD, IxDyn};
use numpy::{AllowTypeChange, PyArrayDyn, PyArrayLikeDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;

type In<'py> = PyArrayLikeDyn<'py, f64, AllowTypeChange>;

/// Gravity default of the Python API [m/s²] (the scene default, `flow.gravity_ms2`).
const G: f64 = 9.81;

fn broadcast_shape(shapes: &[&[usize]]) -> PyResult<Vec<usize>> {
    let nd = shapes.iter().map(|s| s.len()).max().unwrap_or(0);
    let mut out = vec![1usize; nd];
    for s in shapes {
        for (k, &d) in s.iter().rev().enumerate() {
            let o = &mut out[nd - 1 - k];
            if *o == 1 {
                *o = d;
            } else if d != 1 && d != *o {
                let all: Vec<String> = shapes.iter().map(|s| format!("{s:?}")).collect();
                return Err(to_py(Error::arg(
                    "array shapes",
                    all.join(", "),
                    "shapes that broadcast against each other (numpy rules)",
                )));
            }
        }
    }
    Ok(out)
}

/// Evaluates `f` on the broadcast elements of `inputs`; one array (or float) per output.
fn eval<const N: usize, const M: usize>(
    py: Python<'_>,
    inputs: [&In<'_>; N],
    f: impl Fn([f64; N]) -> [f64; M],
) -> PyResult<[PyObject; M]> {
    let shapes: Vec<&[usize]> = inputs.iter().map(|a| a.shape()).collect();
    let shape = broadcast_shape(&shapes)?;
    let bases: Vec<ArrayViewD<'_, f64>> = inputs.iter().map(|a| a.as_array()).collect();
    let views: Vec<ArrayViewD<'_, f64>> = bases
        .iter()
        .map(|a| a.broadcast(IxDyn(&shape)).expect("shapes checked"))
        .collect();
    let len: usize = shape.iter().product();
    let mut its: Vec<_> = views.iter().map(|v| v.iter()).collect();
    let mut outs: [Vec<f64>; M] = std::array::from_fn(|_| Vec::with_capacity(len));
    for _ in 0..len {
        let mut args = [0.0; N];
        for (a, it) in args.iter_mut().zip(its.iter_mut()) {
            *a = *it.next().expect("broadcast length");
        }
        for (o, r) in outs.iter_mut().zip(f(args)) {
            o.push(r);
        }
    }
    let mut result: [Option<PyObject>; M] = std::array::from_fn(|_| None);
    for (slot, o) in result.iter_mut().zip(outs) {
        *slot = Some(if shape.is_empty() {
            o[0].into_pyobject(py)?.into_any().unbind()
        } else {
            let a = ArrayD::from_shape_vec(IxDyn(&shape), o).expect("length matches shape");
            PyArrayDyn::from_owned_array(py, a).into_any().unbind()
        });
    }
    Ok(result.map(|r| r.expect("filled")))
}

fn one<const N: usize>(
    py: Python<'_>,
    inputs: [&In<'_>; N],
    f: impl Fn([f64; N]) -> f64,
) -> PyResult<PyObject> {
    let [r] = eval(py, inputs, |a| [f(a)])?;
    Ok(r)
}

/// Stoker's wet dam break (SWASHES): exact (h [m], u [m/s]) at x [m], t [s] for a dam at
/// x0 [m] between still water of depth h_left (x < x0) and h_right (x > x0) [m].
/// x and t broadcast; g [m/s²].
#[pyfunction]
#[pyo3(signature = (x, t, x0, h_left, h_right, g = G), text_signature = "(x, t, x0, h_left, h_right, g=9.81)")]
fn stoker(
    py: Python<'_>,
    x: In<'_>,
    t: In<'_>,
    x0: f64,
    h_left: f64,
    h_right: f64,
    g: f64,
) -> PyResult<(PyObject, PyObject)> {
    let state = an::stoker_state(h_left, h_right, g);
    let [h, u] = eval(py, [&x, &t], |[x, t]| {
        let (h, u) = state.sample(x, t, x0);
        [h, u]
    })?;
    Ok((h, u))
}

/// Ritter's dry dam break (SWASHES): exact (h [m], u [m/s]) at x [m], t [s] for still water
/// of depth h_left [m] for x < x0 [m] and a dry bed beyond. x and t broadcast; g [m/s²].
#[pyfunction]
#[pyo3(signature = (x, t, x0, h_left, g = G), text_signature = "(x, t, x0, h_left, g=9.81)")]
fn ritter(
    py: Python<'_>,
    x: In<'_>,
    t: In<'_>,
    x0: f64,
    h_left: f64,
    g: f64,
) -> PyResult<(PyObject, PyObject)> {
    let [h, u] = eval(py, [&x, &t], |[x, t]| {
        let (h, u) = an::ritter(x, t, x0, h_left, g);
        [h, u]
    })?;
    Ok((h, u))
}

/// Position [m] of Ritter's wet/dry front x0 + 2 t √(g h_left) at times t [s].
#[pyfunction]
#[pyo3(signature = (t, x0, h_left, g = G), text_signature = "(t, x0, h_left, g=9.81)")]
fn ritter_front(py: Python<'_>, t: In<'_>, x0: f64, h_left: f64, g: f64) -> PyResult<PyObject> {
    one(py, [&t], |[t]| an::ritter_front(t, x0, h_left, g))
}

/// Bed [m] of the SWASHES bump at x [m]: 0.2 − 0.05 (x − 10)² for 8 < x < 12, else 0.
#[pyfunction]
fn bump_bed(py: Python<'_>, x: In<'_>) -> PyResult<PyObject> {
    one(py, [&x], |[x]| an::bump_bed(x))
}

/// Depth [m] of the SWASHES subcritical flow over the bump at x [m], for discharge per unit
/// width q [m²/s] and outlet depth h_out [m] (SWASHES: q = 4.42, h_out = 2). NaN if the
/// case is not subcritical throughout.
#[pyfunction]
#[pyo3(signature = (x, q, h_out, g = G), text_signature = "(x, q, h_out, g=9.81)")]
fn subcritical_bump(py: Python<'_>, x: In<'_>, q: f64, h_out: f64, g: f64) -> PyResult<PyObject> {
    one(py, [&x], |[x]| an::subcritical_bump(x, q, h_out, g))
}

/// Depth [m] of the SWASHES transcritical flow with a hydraulic jump over the bump at x [m]
/// (SWASHES: q = 0.18 m²/s, h_out = 0.33 m). The jump position is found once per call.
#[pyfunction]
#[pyo3(signature = (x, q, h_out, g = G), text_signature = "(x, q, h_out, g=9.81)")]
fn transcritical_bump_shock(
    py: Python<'_>,
    x: In<'_>,
    q: f64,
    h_out: f64,
    g: f64,
) -> PyResult<PyObject> {
    let case = an::TranscriticalBump::new(q, h_out, g);
    one(py, [&x], |[x]| case.depth(x))
}

/// Critical depth (q²/g)^(1/3) [m] for discharge per unit width q [m²/s].
#[pyfunction]
#[pyo3(signature = (q, g = G), text_signature = "(q, g=9.81)")]
fn critical_depth(py: Python<'_>, q: In<'_>, g: f64) -> PyResult<PyObject> {
    one(py, [&q], |[q]| an::critical_depth(q, g))
}

/// Manning normal depth [m] of a rectangular channel: discharge q [m³/s], bottom width
/// width [m], bed slope slope [-], Manning n [s m^-1/3]; wide=True takes the hydraulic radius
/// as the depth (what the 2-D model with slip banks has). All four broadcast.
#[pyfunction]
#[pyo3(signature = (q, width, slope, manning_n, wide = false))]
fn normal_depth_rectangular(
    py: Python<'_>,
    q: In<'_>,
    width: In<'_>,
    slope: In<'_>,
    manning_n: In<'_>,
    wide: bool,
) -> PyResult<PyObject> {
    one(py, [&q, &width, &slope, &manning_n], |[q, w, s, n]| {
        an::normal_depth_rectangular(q, w, s, n, wide)
    })
}

/// Depth of a lake at rest, max(0, level − z) [m]; level and z [m] broadcast.
#[pyfunction]
fn lake_at_rest_depth(py: Python<'_>, level: In<'_>, z: In<'_>) -> PyResult<PyObject> {
    one(py, [&level, &z], |[l, z]| an::lake_at_rest_depth(l, z))
}

/// Weighted L1 and masked L∞ norms of numeric − exact (weights e.g. cell areas; zero weight
/// excludes an entry). Returns (l1, linf); NaN if no weight is positive.
#[pyfunction]
fn norms(numeric: In<'_>, exact: In<'_>, weights: In<'_>) -> PyResult<(f64, f64)> {
    let flat = |a: &In<'_>| a.as_array().iter().copied().collect::<Vec<f64>>();
    let (n, e, w) = (flat(&numeric), flat(&exact), flat(&weights));
    if n.len() != e.len() || n.len() != w.len() {
        return Err(to_py(Error::arg(
            "numeric, exact, weights",
            format!("{}, {}, {} values", n.len(), e.len(), w.len()),
            "the same number of values",
        )));
    }
    if let Some(bad) = w.iter().find(|v| v.is_nan() || **v < 0.0) {
        return Err(to_py(Error::arg("weights", bad, "weights ≥ 0")));
    }
    Ok(an::norms(&n, &e, &w))
}

/// Observed order of convergence ln(err_coarse / err_fine) / ln(ratio).
#[pyfunction]
#[pyo3(signature = (err_coarse, err_fine, ratio = 2.0))]
fn observed_order(err_coarse: f64, err_fine: f64, ratio: f64) -> f64 {
    an::observed_order(err_coarse, err_fine, ratio)
}

/// SWASHES transcritical flow with a shock over the bump, jump position precomputed.
#[pyclass(module = "driftwood.analytic", name = "TranscriticalBump", frozen)]
struct PyTranscriticalBump(an::TranscriticalBump);

pymethods_with_getters! {
    #[pymethods]
    impl PyTranscriticalBump {
        get(self, py, 'py) {
            /// Jump position [m] (NaN if there is none on the lee face).
            jump_position -> f64 = self.0.jump_position();
            /// Depths [m] just upstream and downstream of the jump.
            jump_depths -> (f64, f64) = self.0.jump_depths();
            /// Upstream energy head [m].
            upstream_head -> f64 = self.0.upstream_head();
            /// Outlet energy head [m].
            downstream_head -> f64 = self.0.downstream_head();
        }

        /// Case for discharge per unit width q [m²/s], outlet depth h_out [m], gravity g [m/s²].
        #[new]
        #[pyo3(signature = (q, h_out, g = G), text_signature = "(q, h_out, g=9.81)")]
        fn new(q: f64, h_out: f64, g: f64) -> Self {
            PyTranscriticalBump(an::TranscriticalBump::new(q, h_out, g))
        }
        /// Exact depth [m] at x [m].
        fn depth(&self, py: Python<'_>, x: In<'_>) -> PyResult<PyObject> {
            one(py, [&x], |[x]| self.0.depth(x))
        }
        fn __repr__(&self) -> String {
            format!(
                "TranscriticalBump(jump at x = {:.4} m)",
                self.0.jump_position()
            )
        }
    }
}

/// MacDonald steady flow with Manning friction over a manufactured bed (SWASHES long
/// channel): h(x) = s h_c (1 + ½ exp(−16 (x/L − ½)²)).
#[pyclass(module = "driftwood.analytic", name = "MacDonald", frozen)]
struct PyMacDonald(an::MacDonald);

pymethods_with_getters! {
    #[pymethods]
    impl PyMacDonald {
        get(self, py, 'py) {
            /// Outlet depth h(L) [m] (the downstream boundary condition).
            downstream_depth -> f64 = self.0.downstream_depth();
            /// Inlet depth h(0) [m].
            upstream_depth -> f64 = self.0.upstream_depth();
            /// Channel length [m].
            length_m -> f64 = self.0.length_m();
            /// Discharge per unit width [m²/s].
            q -> f64 = self.0.q();
        }

        /// Case of length length_m [m], discharge per unit width q [m²/s], Manning n
        /// [s m^-1/3], gravity g [m/s²], depth scale s [-] (1 = SWASHES). SWASHES:
        /// MacDonald(1000, 2, 0.033).
        #[new]
        #[pyo3(signature = (length_m, q, manning_n, g = G, depth_scale = 1.0), text_signature = "(length_m, q, manning_n, g=9.81, depth_scale=1.0)")]
        fn new(length_m: f64, q: f64, manning_n: f64, g: f64, depth_scale: f64) -> Self {
            PyMacDonald(an::MacDonald::with_depth_scale(
                length_m,
                q,
                manning_n,
                g,
                depth_scale,
            ))
        }
        /// Exact depth h(x) [m].
        fn depth(&self, py: Python<'_>, x: In<'_>) -> PyResult<PyObject> {
            one(py, [&x], |[x]| self.0.depth(x))
        }
        /// Bed elevation z(x) [m], z(L) = 0.
        fn bed(&self, py: Python<'_>, x: In<'_>) -> PyResult<PyObject> {
            one(py, [&x], |[x]| self.0.bed(x))
        }
        /// Bed slope z'(x) [-].
        fn bed_slope(&self, py: Python<'_>, x: In<'_>) -> PyResult<PyObject> {
            one(py, [&x], |[x]| self.0.bed_slope(x))
        }
        fn __repr__(&self) -> String {
            format!(
                "MacDonald(L = {} m, q = {} m²/s, n = {})",
                self.0.length_m(),
                self.0.q(),
                self.0.manning_n()
            )
        }
    }
}

/// Thacker's planar oscillation in a paraboloid (SWASHES), basin centred at (L/2, L/2).
#[pyclass(module = "driftwood.analytic", name = "ThackerPlanar", frozen)]
struct PyThackerPlanar(an::ThackerPlanar);

pymethods_with_getters! {
    #[pymethods]
    impl PyThackerPlanar {
        get(self, py, 'py) {
            /// Angular frequency ω [rad/s].
            omega -> f64 = self.0.omega();
            /// Period 2π/ω [s].
            period -> f64 = self.0.period();
            /// Water volume [m³] (constant).
            volume -> f64 = self.0.volume();
        }

        /// Basin radius a [m], centre depth h0 [m], orbit radius eta [m], domain side l [m],
        /// gravity g [m/s²]; the defaults are SWASHES'.
        #[new]
        #[pyo3(signature = (a = 1.0, h0 = 0.1, eta = 0.5, l = 4.0, g = G), text_signature = "(a=1.0, h0=0.1, eta=0.5, l=4.0, g=9.81)")]
        fn new(a: f64, h0: f64, eta: f64, l: f64, g: f64) -> Self {
            PyThackerPlanar(an::ThackerPlanar::new(a, 0.8, h0, eta, g, l))
        }
        /// Exact (h [m], u [m/s], v [m/s]) at x, y [m] and t [s] (broadcast).
        fn state(
            &self,
            py: Python<'_>,
            x: In<'_>,
            y: In<'_>,
            t: In<'_>,
        ) -> PyResult<(PyObject, PyObject, PyObject)> {
            let [h, u, v] = eval(py, [&x, &y, &t], |[x, y, t]| {
                let (h, u, v) = self.0.state(x, y, t);
                [h, u, v]
            })?;
            Ok((h, u, v))
        }
        /// Bed elevation [m] at x, y [m].
        fn bed(&self, py: Python<'_>, x: In<'_>, y: In<'_>) -> PyResult<PyObject> {
            one(py, [&x, &y], |[x, y]| self.0.bed(x, y))
        }
        /// Planar free-surface elevation [m] at x, y [m], t [s].
        fn free_surface(&self, py: Python<'_>, x: In<'_>, y: In<'_>, t: In<'_>) -> PyResult<PyObject> {
            one(py, [&x, &y, &t], |[x, y, t]| self.0.free_surface(x, y, t))
        }
        /// Wet disc (centre x [m], centre y [m], radius [m]) at time t [s].
        fn wet_disc(&self, t: f64) -> (f64, f64, f64) {
            self.0.wet_disc(t)
        }
        fn __repr__(&self) -> String {
            let c = &self.0;
            format!(
                "ThackerPlanar(a = {} m, h0 = {} m, eta = {} m, L = {} m, period {:.4} s)",
                c.a,
                c.h0,
                c.eta,
                c.l,
                c.period()
            )
        }
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(stoker, m)?)?;
    m.add_function(wrap_pyfunction!(ritter, m)?)?;
    m.add_function(wrap_pyfunction!(ritter_front, m)?)?;
    m.add_function(wrap_pyfunction!(bump_bed, m)?)?;
    m.add_function(wrap_pyfunction!(subcritical_bump, m)?)?;
    m.add_function(wrap_pyfunction!(transcritical_bump_shock, m)?)?;
    m.add_function(wrap_pyfunction!(critical_depth, m)?)?;
    m.add_function(wrap_pyfunction!(normal_depth_rectangular, m)?)?;
    m.add_function(wrap_pyfunction!(lake_at_rest_depth, m)?)?;
    m.add_function(wrap_pyfunction!(norms, m)?)?;
    m.add_function(wrap_pyfunction!(observed_order, m)?)?;
    m.add_class::<PyTranscriticalBump>()?;
    m.add_class::<PyMacDonald>()?;
    m.add_class::<PyThackerPlanar>()?;
    Ok(())
}
