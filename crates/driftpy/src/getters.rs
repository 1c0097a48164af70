//! [`pymethods_with_getters!`]: a `#[pymethods]` block whose read-only properties are one
//! expression each, written one line each.

/// `#[pymethods] impl Type { ... }` with a `get(self, py, 'py) { ... }` section first: each of
/// its lines `name -> Type = expr;` (optionally `name as PyName -> ...`) becomes
///
/// ```ignore
/// #[getter] // #[getter(PyName)] with `as PyName`
/// fn name<'py>(&self, py: Python<'py>) -> Type { expr }
/// ```
///
/// with its doc comment as the Python docstring. The methods after the section are copied
/// as they are. (One `#[pymethods]` block per class, so the section cannot be a block of its
/// own: pyo3 is built without `multiple-pymethods`.) The `#[pymethods]` attribute and the
/// `impl` keyword are passed on as the caller's tokens, so that the names pyo3 generates from
/// them resolve where the methods are written (`**kwargs` arguments need this).
macro_rules! pymethods_with_getters {
    (
        $hash:tt $pymethods:tt
        $impl:tt $ty:ident {
            get($self_:ident, $py:ident, $lt:lifetime) {
                $( $(#[$doc:meta])* $name:ident $(as $pyname:ident)? -> $ret:ty = $body:expr; )*
            }
            $($rest:tt)*
        }
    ) => {
        $hash $pymethods
        $impl $ty {
            $(
                $(#[$doc])*
                #[getter $(($pyname))?]
                fn $name<$lt>(&$self_, $py: ::pyo3::Python<$lt>) -> $ret {
                    let _ = $py;
                    $body
                }
            )*
            $($rest)*
        }
    };
}
