//! The grid of an iRIC / Nays2DH project file (`kind = "cgns"`): CGNS in its HDF5 form.
//!
//! Each CGNS node is an HDF5 group; a node's values are its dataset `" data"` (a leading
//! space), arrays stored Fortran-ordered (the first index fastest). iRIC writes one base
//! (`iRIC`) with one structured zone (`iRICZone`), and in it:
//! - `GridCoordinates/CoordinateX`, `CoordinateY`: node coordinates [m], `isize × jsize`;
//! - `GridConditions/<name>/Value`: the grid attributes, `Elevation` at nodes [m] and, for
//!   Nays2DH, `roughness` (Manning n [s m^-1/3]) at nodes or cells; the roughness of a file
//!   made for another solver (`SolverInformation/Name`, e.g. FaSTMECH's drag coefficient) is
//!   not read.
//!
//! The reader takes the first zone that holds `GridCoordinates` in the first base that has one,
//! i (the first, fastest index) downstream, as iRIC's grid generators make it. The grid's j
//! runs from the left bank to the right; a file whose j runs the other way (cells clockwise in
//! driftwood's sense) is read with j reversed. Node elevations become cell elevations as for a
//! node file (the mean of the four nodes); node roughness is averaged the same way. A missing
//! `Elevation` leaves the bed to the scene (`[bed]`); a missing roughness leaves
//! `flow.manning_n`. Errors name the file and the HDF5 path.
use super::generators::{nodes_from_arrays, GeneratedNodes};
use crate::error::{Error, Result};
use std::path::Path;

fn fail(path: &Path, message: String) -> Error {
    super::polyline::bad(path, 0, message)
}

/// The first child group of `g` that satisfies `f`, in name order.
fn child_with(g: &hdf5::Group, f: impl Fn(&hdf5::Group) -> bool) -> Option<hdf5::Group> {
    let mut names = g.member_names().ok()?;
    names.sort();
    names.iter().filter_map(|n| g.group(n).ok()).find(|c| f(c))
}

/// A child group by name, case-insensitively.
fn child_named(g: &hdf5::Group, name: &str) -> Option<hdf5::Group> {
    let names = g.member_names().ok()?;
    let n = names.iter().find(|n| n.eq_ignore_ascii_case(name))?;
    g.group(n).ok()
}

/// The `" data"` values of a CGNS node as f64, with the shape HDF5 gives them.
fn data(path: &Path, g: &hdf5::Group) -> Result<(Vec<usize>, Vec<f64>)> {
    let ds = g
        .dataset(" data")
        .map_err(|e| fail(path, format!("{}: no \" data\" values ({e})", g.name())))?;
    let v = ds
        .read_raw::<f64>()
        .map_err(|e| fail(path, format!("{}/ data: not numbers ({e})", g.name())))?;
    Ok((ds.shape(), v))
}

/// Zone size (isize, jsize) in nodes from a coordinate array's shape or the zone's own data.
fn zone_size(path: &Path, zone: &hdf5::Group, shape: &[usize]) -> Result<(usize, usize)> {
    match shape {
        // Fortran order stored as C: (jsize, isize).
        [j, i] => Ok((*i, *j)),
        _ => {
            let (_, size) = data(path, zone)?;
            match size.as_slice() {
                [i, j, ..] if *i >= 2.0 && *j >= 2.0 => Ok((*i as usize, *j as usize)),
                _ => Err(fail(
                    path,
                    format!(
                        "{}: a structured 2D zone is needed (zone size {size:?})",
                        zone.name()
                    ),
                )),
            }
        }
    }
}

/// A grid attribute (`GridConditions/<name>/Value`), if the file has it.
fn attribute(path: &Path, zone: &hdf5::Group, name: &str) -> Result<Option<Vec<f64>>> {
    let Some(gc) = child_named(zone, "GridConditions") else {
        return Ok(None);
    };
    let Some(a) = child_named(&gc, name) else {
        return Ok(None);
    };
    let value =
        child_named(&a, "Value").ok_or_else(|| fail(path, format!("{}: no Value", a.name())))?;
    Ok(Some(data(path, &value)?.1))
}

/// The solver an iRIC project file was made for (`<base>/SolverInformation/Name`, a
/// NUL-terminated string stored as bytes), if it names one.
fn solver_name(zone: &hdf5::Group, file: &hdf5::File) -> Option<String> {
    let base = zone.name();
    let base = base.rsplit_once('/').map_or("", |(b, _)| b);
    let g = file.group(&format!("{base}/SolverInformation/Name")).ok()?;
    let bytes = g.dataset(" data").ok()?.read_raw::<i8>().ok()?;
    let text: String = bytes
        .iter()
        .take_while(|b| **b != 0)
        .map(|b| *b as u8 as char)
        .collect();
    Some(text.trim().to_string()).filter(|t| !t.is_empty())
}

/// Whether a file's `roughness` grid attribute is a Manning n: in the Nays family of solvers
/// (Nays2DH, Nays2D Flood) it is; other solvers use the name for other laws (FaSTMECH: a drag
/// coefficient C_d), so their roughness is not read. A file that names no solver is taken at
/// its word.
pub(crate) fn roughness_is_manning(solver: Option<&str>) -> bool {
    solver.is_none_or(|s| s.to_ascii_lowercase().starts_with("nays"))
}

/// Reads the grid, the node elevations and the cell roughness of an iRIC CGNS file.
pub(crate) fn read_cgns(path: &Path) -> Result<GeneratedNodes> {
    let file = hdf5::File::open(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        message: format!("not an HDF5 (CGNS) file: {e}"),
    })?;
    let has_coords = |z: &hdf5::Group| child_named(z, "GridCoordinates").is_some();
    let zone = child_with(&file, |b| child_with(b, has_coords).is_some())
        .and_then(|b| child_with(&b, has_coords))
        .ok_or_else(|| {
            fail(
                path,
                "no zone with GridCoordinates (an iRIC project file has /iRIC/iRICZone/GridCoordinates)".into(),
            )
        })?;
    let coords = child_named(&zone, "GridCoordinates").expect("found above");
    let read_coord = |name: &str| -> Result<(Vec<usize>, Vec<f64>)> {
        let g = child_named(&coords, name)
            .ok_or_else(|| fail(path, format!("{}: no {name}", coords.name())))?;
        data(path, &g)
    };
    let (shape, xs) = read_coord("CoordinateX")?;
    let (_, ys) = read_coord("CoordinateY")?;
    let (isize, jsize) = zone_size(path, &zone, &shape)?;
    let nn = isize * jsize;
    if isize < 2 || jsize < 2 || xs.len() != nn || ys.len() != nn {
        return Err(fail(
            path,
            format!(
                "{}: {} x and {} y values for {isize} × {jsize} nodes (at least 2 × 2)",
                coords.name(),
                xs.len(),
                ys.len()
            ),
        ));
    }
    let max = crate::scene::limits::MAX_CELLS_PER_DIRECTION;
    if isize - 1 > max || jsize - 1 > max {
        return Err(fail(
            path,
            format!("{isize} × {jsize} nodes: at most {max} cells in either direction"),
        ));
    }
    let limit = crate::scene::limits::MAX_COORDINATE_M;
    if let Some(k) = (0..nn).find(|&k| !(xs[k].abs() <= limit && ys[k].abs() <= limit)) {
        return Err(fail(
            path,
            format!(
                "node (i={}, j={}) at ({}, {}): coordinates within ±{limit:e} m",
                k % isize,
                k / isize,
                xs[k],
                ys[k]
            ),
        ));
    }
    let (ni, nj) = (isize - 1, jsize - 1);
    let src = |i: usize, j: usize| j * isize + i;
    // Signed area of the first cell in driftwood's node order: negative when j runs to the left.
    let p = |i: usize, j: usize| [xs[src(i, j)], ys[src(i, j)]];
    let quad = [p(0, 0), p(0, 1), p(1, 1), p(1, 0)];
    let mut area2 = 0.0;
    for k in 0..4 {
        let (a, b) = (quad[k], quad[(k + 1) % 4]);
        area2 += a[0] * b[1] - b[0] * a[1];
    }
    let flip = area2 < 0.0;
    let jj = |j: usize| if flip { nj - j } else { j };
    let reorder = |v: &[f64]| -> Vec<f64> {
        let mut out = Vec::with_capacity(nn);
        for i in 0..=ni {
            for j in 0..=nj {
                out.push(v[src(i, jj(j))]);
            }
        }
        out
    };
    let (x, y) = (reorder(&xs), reorder(&ys));
    let z = match attribute(path, &zone, "Elevation")? {
        None => None,
        Some(z) if z.len() == nn => {
            if let Some(k) = z.iter().position(|v| !v.is_finite()) {
                return Err(fail(
                    path,
                    format!(
                        "GridConditions/Elevation: node (i={}, j={}) is {}",
                        k % isize,
                        k / isize,
                        z[k]
                    ),
                ));
            }
            Some(reorder(&z))
        }
        Some(z) => {
            return Err(fail(
                path,
                format!(
                    "GridConditions/Elevation: {} values for {nn} nodes",
                    z.len()
                ),
            ))
        }
    };
    let manning = roughness_is_manning(solver_name(&zone, &file).as_deref());
    let roughness = match attribute(path, &zone, "roughness")? {
        _ if !manning => None,
        None => None,
        Some(n) => {
            let n_max = crate::scene::limits::MAX_MANNING_N;
            if let Some(k) = n
                .iter()
                .position(|v| !(v.is_finite() && *v >= 0.0 && *v <= n_max))
            {
                return Err(fail(
                    path,
                    format!(
                        "GridConditions/roughness: value {} at index {k}: a Manning n [s m^-1/3] in [0, {n_max}]",
                        n[k]
                    ),
                ));
            }
            let cells = ni * nj;
            Some(if n.len() == nn {
                let nodes = reorder(&n);
                let m = nj + 1;
                (0..cells)
                    .map(|c| {
                        let (i, j) = (c / nj, c % nj);
                        0.25 * (nodes[i * m + j]
                            + nodes[i * m + j + 1]
                            + nodes[(i + 1) * m + j]
                            + nodes[(i + 1) * m + j + 1])
                    })
                    .collect()
            } else if n.len() == cells {
                let (ci, cj) = (ni, nj);
                (0..cells)
                    .map(|c| {
                        let (i, j) = (c / nj, c % nj);
                        let j = if flip { cj - 1 - j } else { j };
                        n[j * ci + i]
                    })
                    .collect()
            } else {
                return Err(fail(
                    path,
                    format!(
                        "GridConditions/roughness: {} values, neither {nn} nodes nor {cells} cells",
                        n.len()
                    ),
                ));
            })
        }
    };
    let mut nodes = nodes_from_arrays(ni, nj, x, y, z);
    nodes.manning_n_cells = roughness;
    Ok(nodes)
}

/// Cell counts (ni, nj) of a CGNS file's grid, read without the attributes.
pub(crate) fn cgns_cells(path: &Path) -> Result<(usize, usize)> {
    let n = read_cgns(path)?;
    Ok((n.ni, n.nj))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use hdf5::types::FixedAscii;

    /// A CGNS node: a group with iRIC's name/label/type attributes and optional `" data"`.
    fn node(
        parent: &hdf5::Group,
        name: &str,
        label: &str,
        values: Option<(&[f64], &[usize])>,
    ) -> hdf5::Group {
        let g = parent.create_group(name).unwrap();
        for (attr, text) in [
            ("name", name),
            ("label", label),
            ("type", if values.is_some() { "R8" } else { "MT" }),
        ] {
            let v = FixedAscii::<33>::from_ascii(text.as_bytes()).unwrap();
            g.new_attr::<FixedAscii<33>>()
                .create(attr)
                .unwrap()
                .write_scalar(&v)
                .unwrap();
        }
        if let Some((v, shape)) = values {
            g.new_dataset::<f64>()
                .shape(shape)
                .create(" data")
                .unwrap()
                .write_raw(v)
                .unwrap();
        }
        g
    }

    /// Writes an iRIC-layout CGNS file: `isize × jsize` nodes from `xy(i, j)`, node
    /// `Elevation` and node `roughness` when given, and the solver's name when given.
    pub(crate) fn write_iric(
        path: &Path,
        (isize, jsize): (usize, usize),
        xy: impl Fn(usize, usize) -> [f64; 2],
        z: Option<&dyn Fn(usize, usize) -> f64>,
        n: Option<&dyn Fn(usize, usize) -> f64>,
        solver: Option<&str>,
    ) {
        let f = hdf5::File::create(path).unwrap();
        let base = node(&f, "iRIC", "CGNSBase_t", Some((&[2.0, 2.0], &[2])));
        if let Some(name) = solver {
            let info = node(&base, "SolverInformation", "UserDefinedData_t", None);
            let g = node(&info, "Name", "DataArray_t", None);
            let mut bytes: Vec<i8> = name.bytes().map(|b| b as i8).collect();
            bytes.push(0);
            g.new_dataset::<i8>()
                .shape([bytes.len()])
                .create(" data")
                .unwrap()
                .write_raw(&bytes)
                .unwrap();
        }
        let size = [
            isize as f64,
            jsize as f64,
            (isize - 1) as f64,
            (jsize - 1) as f64,
            0.0,
            0.0,
        ];
        let zone = node(&base, "iRICZone", "Zone_t", Some((&size, &[3, 2])));
        let coords = node(&zone, "GridCoordinates", "GridCoordinates_t", None);
        let field = |f: &dyn Fn(usize, usize) -> f64| -> Vec<f64> {
            let mut v = vec![];
            for j in 0..jsize {
                for i in 0..isize {
                    v.push(f(i, j));
                }
            }
            v
        };
        let shape = [jsize, isize];
        node(
            &coords,
            "CoordinateX",
            "DataArray_t",
            Some((&field(&|i, j| xy(i, j)[0]), &shape)),
        );
        node(
            &coords,
            "CoordinateY",
            "DataArray_t",
            Some((&field(&|i, j| xy(i, j)[1]), &shape)),
        );
        let gc = node(&zone, "GridConditions", "UserDefinedData_t", None);
        for (name, f) in [("Elevation", z), ("roughness", n)] {
            if let Some(f) = f {
                let a = node(&gc, name, "UserDefinedData_t", None);
                node(&a, "Value", "DataArray_t", Some((&field(f), &shape)));
            }
        }
    }

    /// A project file written by iRIC itself, e.g. iriclib's
    /// `unittests_cgnsfile/case_read_hdf5.cgn` (a Nays2DH result, 72 × 43 nodes), named by
    /// `DRIFTWOOD_IRIC_CGNS`: its nodes, read with the raw HDF5 arrays, are the reader's
    /// (with j reversed when iRIC's j runs from the right bank), node elevations and roughness
    /// included.
    #[test]
    #[ignore = "needs an iRIC project file: DRIFTWOOD_IRIC_CGNS=FILE.cgn cargo test --release --workspace --lib real_iric -- --ignored"]
    fn a_real_iric_project_file_is_read_node_for_node() {
        let path = std::path::PathBuf::from(
            std::env::var_os("DRIFTWOOD_IRIC_CGNS")
                .expect("DRIFTWOOD_IRIC_CGNS names no iRIC project file"),
        );
        let f = hdf5::File::open(&path).unwrap();
        let raw = |name: &str| -> Vec<f64> {
            f.dataset(&format!("iRIC/iRICZone/{name}/ data"))
                .unwrap()
                .read_raw::<f64>()
                .unwrap()
        };
        let (xs, ys) = (
            raw("GridCoordinates/CoordinateX"),
            raw("GridCoordinates/CoordinateY"),
        );
        let g = read_cgns(&path).unwrap();
        let (isize, jsize) = (g.ni + 1, g.nj + 1);
        assert_eq!(xs.len(), isize * jsize);
        // the raw arrays are Fortran-ordered: node (i, j) at j * isize + i
        let at = |v: &[f64], i: usize, j: usize| v[j * isize + i];
        let same = (0..isize).all(|i| (0..jsize).all(|j| g.x[i * jsize + j] == at(&xs, i, j)));
        let flip = |j: usize| if same { j } else { jsize - 1 - j };
        for i in 0..isize {
            for j in 0..jsize {
                let k = i * jsize + flip(j);
                assert_eq!(
                    [g.x[k], g.y[k]],
                    [at(&xs, i, j), at(&ys, i, j)],
                    "node ({i}, {j})"
                );
            }
        }
        if f.group("iRIC/iRICZone/GridConditions/Elevation").is_ok() {
            let z = raw("GridConditions/Elevation/Value");
            let zn = g.z_nodes.as_ref().expect("the file has Elevation");
            for i in 0..isize {
                for j in 0..jsize {
                    assert_eq!(
                        zn[i * jsize + flip(j)],
                        at(&z, i, j),
                        "elevation ({i}, {j})"
                    );
                }
            }
        }
        let zone = f.group("iRIC/iRICZone").unwrap();
        let manning = roughness_is_manning(solver_name(&zone, &f).as_deref());
        assert_eq!(
            g.manning_n_cells.is_some(),
            manning && f.group("iRIC/iRICZone/GridConditions/roughness").is_ok()
        );
        if manning && f.group("iRIC/iRICZone/GridConditions/roughness").is_ok() {
            let n = raw("GridConditions/roughness/Value");
            let nc = g.manning_n_cells.as_ref().expect("the file has roughness");
            let (lo, hi) = n
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
            assert!(
                nc.iter().all(|v| *v >= lo && *v <= hi),
                "cell roughness outside the nodes'"
            );
        }
        eprintln!(
            "{}: {isize} x {jsize} nodes, j {}, solver {:?}, roughness read: {}",
            path.display(),
            if same { "as in the file" } else { "reversed" },
            solver_name(&zone, &f),
            g.manning_n_cells.is_some()
        );
    }

    #[test]
    fn an_iric_file_is_read_back_node_for_node() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("Case1.cgn");
        // iRIC's j from the right bank to the left (j = 0 at y = −10): read with j reversed.
        let (isize, jsize) = (7, 4);
        let xy = |i: usize, j: usize| {
            [
                5.0 * i as f64 + 0.3 * j as f64,
                -10.0 + 20.0 * j as f64 / 3.0,
            ]
        };
        let z = |i: usize, j: usize| 3.0 - 0.01 * i as f64 + 0.1 * j as f64;
        let n = |i: usize, _j: usize| 0.02 + 0.001 * i as f64;
        write_iric(&p, (isize, jsize), xy, Some(&z), Some(&n), Some("Nays2DH"));
        let g = read_cgns(&p).unwrap();
        assert_eq!((g.ni, g.nj), (6, 3));
        let zn = g.z_nodes.as_ref().unwrap();
        for i in 0..isize {
            for j in 0..jsize {
                let k = i * jsize + (jsize - 1 - j);
                assert_eq!([g.x[k], g.y[k]], xy(i, j), "node ({i}, {j})");
                assert_eq!(zn[k], z(i, j));
            }
        }
        let nc = g.manning_n_cells.as_ref().unwrap();
        assert!((nc[0] - 0.0205).abs() < 1e-15 && (nc[5 * 3] - 0.0255).abs() < 1e-15);
        // Driftwood's order: the left bank (y = +10) is j = 0.
        assert_eq!(g.y[0], 10.0);
    }

    #[test]
    fn roughness_is_read_as_manning_n_only_for_the_nays_solvers() {
        let dir = tempfile::tempdir().unwrap();
        let xy = |i: usize, j: usize| [5.0 * i as f64, 10.0 - 5.0 * j as f64];
        let n = |_: usize, _: usize| 0.003;
        for (solver, read) in [
            (Some("Nays2DH"), true),
            (Some("naysflood"), true),
            (None, true),
            (Some("fastmech"), false),
        ] {
            let p = dir.path().join(format!("{}.cgn", solver.unwrap_or("none")));
            write_iric(&p, (4, 3), xy, None, Some(&n), solver);
            let g = read_cgns(&p).unwrap();
            assert_eq!(g.manning_n_cells.is_some(), read, "{solver:?}");
            assert_eq!((g.ni, g.nj), (3, 2));
        }
    }

    #[test]
    fn files_that_are_not_iric_grids_are_errors_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("empty.cgn");
        hdf5::File::create(&p).unwrap();
        let e = read_cgns(&p).unwrap_err().to_string();
        assert!(
            e.contains("empty.cgn") && e.contains("GridCoordinates"),
            "{e}"
        );
        let q = dir.path().join("text.cgn");
        std::fs::write(&q, "not hdf5").unwrap();
        let e = read_cgns(&q).unwrap_err().to_string();
        assert!(e.contains("text.cgn"), "{e}");
    }
}
