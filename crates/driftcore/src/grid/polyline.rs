//! Polylines from GIS files: bank lines and centrelines, read from CSV or GeoJSON, checked and
//! resampled by arc length.
//!
//! - CSV: one vertex per line, `x,y` (a centreline may add a third column, the width [m]);
//!   commas, semicolons, tabs or spaces separate the numbers; `#` starts a comment; a first
//!   line that is not numbers is a header and is skipped.
//! - GeoJSON: a `LineString` geometry, a `Feature` holding one, or a `FeatureCollection`. In a
//!   collection with several lines, the one whose `properties.bank` (or `properties.name`)
//!   is the wanted name (`left`, `right`) is taken, so both banks can live in one file.
//!
//! Coordinates are in metres, in a projected CRS (the scene's); a third GeoJSON coordinate
//! (elevation) is ignored. Every error names the file and the vertex (from 1) or line.
use crate::error::{Error, Result};
use std::path::Path;

/// One polyline as read: vertices and, for a CSV with a third column, a value per vertex.
#[derive(Clone, Debug, PartialEq)]
pub struct Polyline {
    pub points: Vec<[f64; 2]>,
    /// Third CSV column (a centreline's width [m]), one per vertex, when every line has it.
    pub values: Option<Vec<f64>>,
    /// The file it came from, for messages.
    pub source: String,
}

/// A file error at a line (0: no line).
pub(crate) fn bad(path: &Path, line: usize, message: String) -> Error {
    Error::SceneSyntax {
        file: path.display().to_string(),
        line,
        message,
    }
}

/// Reads a polyline from a CSV or GeoJSON file (by extension `.geojson`/`.json`, else by a
/// first non-blank character `{`). `want` names the line in a collection of several.
pub(crate) fn read_polyline(path: &Path, want: &str) -> Result<Polyline> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let json = ext == "geojson" || ext == "json" || text.trim_start().starts_with('{');
    let line = if json {
        read_geojson(path, &text, want)?
    } else {
        read_csv(path, &text)?
    };
    check(&line, path)?;
    Ok(line)
}

/// The data lines of a CSV of numbers: (1-based line, text, the numbers or None when a field
/// is not a number). `#` starts a comment; commas, semicolons, tabs or spaces separate; the
/// first data line, when it is not numbers, is a header and is skipped.
pub(crate) fn csv_rows(text: &str) -> impl Iterator<Item = (usize, &str, Option<Vec<f64>>)> {
    text.lines()
        .enumerate()
        .map(|(k, raw)| (k + 1, raw.split('#').next().unwrap_or("").trim()))
        .filter(|(_, l)| !l.is_empty())
        .map(|(k, l)| {
            let nums: Option<Vec<f64>> = l
                .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
                .filter(|t| !t.is_empty())
                .map(|t| t.parse::<f64>().ok())
                .collect();
            (k, l, nums)
        })
        .enumerate()
        .filter(|(n, (_, _, nums))| !(*n == 0 && nums.is_none()))
        .map(|(_, row)| row)
}

fn read_csv(path: &Path, text: &str) -> Result<Polyline> {
    let mut points = vec![];
    let mut values = vec![];
    let mut columns = None;
    for (line, l, nums) in csv_rows(text) {
        let k = line - 1;
        let Some(nums) = nums else {
            return Err(bad(
                path,
                k + 1,
                format!("expected numbers `x,y` or `x,y,width_m`, found `{l}`"),
            ));
        };
        if !(2..=3).contains(&nums.len()) || columns.is_some_and(|c| c != nums.len()) {
            return Err(bad(
                path,
                k + 1,
                format!(
                    "expected {} numbers per line (`x,y`{}), found {} in `{l}`",
                    columns.unwrap_or(2),
                    if columns == Some(3) { ",width_m" } else { "" },
                    nums.len()
                ),
            ));
        }
        columns = Some(nums.len());
        if let Some(v) = nums.iter().find(|v| !v.is_finite()) {
            return Err(bad(path, k + 1, format!("{v} is not a finite number")));
        }
        points.push([nums[0], nums[1]]);
        if nums.len() == 3 {
            values.push(nums[2]);
        }
    }
    Ok(Polyline {
        points,
        values: (columns == Some(3)).then_some(values),
        source: path.display().to_string(),
    })
}

fn read_geojson(path: &Path, text: &str, want: &str) -> Result<Polyline> {
    let v: serde_json::Value = serde_json::from_str(text)
        .map_err(|e| bad(path, e.line(), format!("not valid GeoJSON: {e}")))?;
    // Every LineString in the file with the name its feature gives it.
    let mut lines: Vec<(Option<String>, &serde_json::Value)> = vec![];
    fn collect<'a>(
        v: &'a serde_json::Value,
        name: Option<String>,
        out: &mut Vec<(Option<String>, &'a serde_json::Value)>,
    ) {
        match v.get("type").and_then(|t| t.as_str()) {
            Some("FeatureCollection") => {
                for f in v
                    .get("features")
                    .and_then(|f| f.as_array())
                    .into_iter()
                    .flatten()
                {
                    collect(f, None, out);
                }
            }
            Some("Feature") => {
                let props = v.get("properties");
                let name = ["bank", "name", "side"].iter().find_map(|k| {
                    props
                        .and_then(|p| p.get(*k))
                        .and_then(|n| n.as_str())
                        .map(str::to_string)
                });
                if let Some(g) = v.get("geometry") {
                    collect(g, name, out);
                }
            }
            Some("LineString") => {
                if let Some(c) = v.get("coordinates") {
                    out.push((name, c));
                }
            }
            Some("MultiLineString") => {
                if let Some(parts) = v.get("coordinates").and_then(|c| c.as_array()) {
                    if parts.len() == 1 {
                        out.push((name, &parts[0]));
                    }
                }
            }
            _ => {}
        }
    }
    collect(&v, None, &mut lines);
    let coords = match lines.len() {
        0 => {
            return Err(bad(
                path,
                0,
                "no LineString in the file (a LineString geometry, a Feature with one, or a FeatureCollection)".into(),
            ))
        }
        1 => lines[0].1,
        _ => {
            let named: Vec<_> = lines
                .iter()
                .filter(|(n, _)| n.as_deref().is_some_and(|n| n.eq_ignore_ascii_case(want)))
                .collect();
            match named.as_slice() {
                [one] => one.1,
                _ => {
                    return Err(bad(
                        path,
                        0,
                        format!(
                            "{} LineStrings and {} of them named `{want}`: give each feature a property `bank` = \"left\" or \"right\" (found names {:?})",
                            lines.len(),
                            named.len(),
                            lines.iter().map(|(n, _)| n.clone().unwrap_or_default()).collect::<Vec<_>>()
                        ),
                    ))
                }
            }
        }
    };
    let arr = coords.as_array().cloned().unwrap_or_default();
    let mut points = Vec::with_capacity(arr.len());
    for (k, c) in arr.iter().enumerate() {
        let xy = c.as_array().and_then(|p| {
            Some([p.first()?.as_f64()?, p.get(1)?.as_f64()?]).filter(|_| p.len() <= 3)
        });
        match xy {
            Some(p) => points.push(p),
            None => {
                return Err(bad(
                    path,
                    0,
                    format!("vertex {}: expected [x, y] (numbers), found {c}", k + 1),
                ))
            }
        }
    }
    Ok(Polyline {
        points,
        values: None,
        source: path.display().to_string(),
    })
}

/// At least two distinct vertices, within the coordinate bound, not crossing itself.
fn check(line: &Polyline, path: &Path) -> Result<()> {
    let limit = crate::scene::limits::MAX_COORDINATE_M;
    if let Some(k) = line
        .points
        .iter()
        .position(|p| !(p[0].abs() <= limit && p[1].abs() <= limit))
    {
        return Err(bad(
            path,
            0,
            format!(
                "vertex {}: ({}, {}) is not a coordinate within ±{limit:e} m",
                k + 1,
                line.points[k][0],
                line.points[k][1]
            ),
        ));
    }
    let length = arc_length(&line.points);
    if line.points.len() < 2 || !(*length.last().unwrap_or(&0.0) > 0.0) {
        return Err(bad(
            path,
            0,
            format!(
                "too few points: {} vertices{}; a line needs at least 2 distinct vertices",
                line.points.len(),
                if line.points.len() >= 2 {
                    ", all at one place"
                } else {
                    ""
                }
            ),
        ));
    }
    if let Some((a, b, p)) = first_crossing(&line.points, &line.points) {
        return Err(bad(
            path,
            0,
            format!(
                "the line crosses itself: segment {} (vertices {}–{}) crosses segment {} at ({:.3}, {:.3})",
                a + 1,
                a + 1,
                a + 2,
                b + 1,
                p[0],
                p[1]
            ),
        ));
    }
    Ok(())
}

/// Cumulative arc length at each vertex [m].
pub(crate) fn arc_length(p: &[[f64; 2]]) -> Vec<f64> {
    let mut s = Vec::with_capacity(p.len());
    let mut acc = 0.0;
    for k in 0..p.len() {
        if k > 0 {
            acc += (p[k][0] - p[k - 1][0]).hypot(p[k][1] - p[k - 1][1]);
        }
        s.push(acc);
    }
    s
}

/// The point at arc length `t` (clamped) along `p` with cumulative lengths `s`.
pub(crate) fn point_at(p: &[[f64; 2]], s: &[f64], t: f64) -> [f64; 2] {
    let n = p.len() - 1;
    let k = s.partition_point(|&v| v <= t).clamp(1, n) - 1;
    let ds = s[k + 1] - s[k];
    let f = if ds > 0.0 {
        ((t - s[k]) / ds).clamp(0.0, 1.0)
    } else {
        0.0
    };
    [
        p[k][0] + f * (p[k + 1][0] - p[k][0]),
        p[k][1] + f * (p[k + 1][1] - p[k][1]),
    ]
}

/// `m + 1` points at equal arc-length steps from the first vertex to the last.
pub(crate) fn resample(p: &[[f64; 2]], m: usize) -> Vec<[f64; 2]> {
    let s = arc_length(p);
    let total = s[s.len() - 1];
    (0..=m)
        .map(|k| point_at(p, &s, total * k as f64 / m as f64))
        .collect()
}

/// Intersection point of segments ab and cd when they cross or touch (not merely collinear
/// end to end).
fn segment_intersection(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> Option<[f64; 2]> {
    let r = [b[0] - a[0], b[1] - a[1]];
    let q = [d[0] - c[0], d[1] - c[1]];
    let den = r[0] * q[1] - r[1] * q[0];
    if den == 0.0 {
        return None;
    }
    let ac = [c[0] - a[0], c[1] - a[1]];
    let t = (ac[0] * q[1] - ac[1] * q[0]) / den;
    let u = (ac[0] * r[1] - ac[1] * r[0]) / den;
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u))
        .then(|| [a[0] + t * r[0], a[1] + t * r[1]])
}

/// The first pair of segments (index in `p`, index in `q`) that cross, and where. When `p`
/// and `q` are the same line, neighbouring segments (which share a vertex) are skipped.
pub(crate) fn first_crossing(p: &[[f64; 2]], q: &[[f64; 2]]) -> Option<(usize, usize, [f64; 2])> {
    let same = std::ptr::eq(p, q);
    // Bounding boxes of runs of segments prune the O(n m) search on long lines.
    for a in 0..p.len().saturating_sub(1) {
        let (pa, pb) = (p[a], p[a + 1]);
        let (lo_x, hi_x) = (pa[0].min(pb[0]), pa[0].max(pb[0]));
        let (lo_y, hi_y) = (pa[1].min(pb[1]), pa[1].max(pb[1]));
        let start = if same { a + 2 } else { 0 };
        for b in start..q.len().saturating_sub(1) {
            if same && a == 0 && b + 2 == q.len() && p[0] == p[p.len() - 1] {
                continue; // a closed ring's last and first segment share the vertex
            }
            let (qa, qb) = (q[b], q[b + 1]);
            if qa[0].max(qb[0]) < lo_x
                || qa[0].min(qb[0]) > hi_x
                || qa[1].max(qb[1]) < lo_y
                || qa[1].min(qb[1]) > hi_y
            {
                continue;
            }
            if let Some(x) = segment_intersection(pa, pb, qa, qb) {
                return Some((a, b, x));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("driftwood_polyline_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn csv_and_geojson_read_the_same_line() {
        let c = write("a.csv", "x,y\n0,0\n10,0 # a comment\n20,5\n");
        let g = write(
            "a.geojson",
            r#"{"type":"FeatureCollection","features":[
              {"type":"Feature","properties":{"bank":"right"},"geometry":{"type":"LineString","coordinates":[[0,-9],[20,-9]]}},
              {"type":"Feature","properties":{"bank":"left"},"geometry":{"type":"LineString","coordinates":[[0,0,1.5],[10,0,1.5],[20,5,1.5]]}}]}"#,
        );
        let a = read_polyline(&c, "left").unwrap();
        let b = read_polyline(&g, "left").unwrap();
        assert_eq!(a.points, b.points);
        assert_eq!(a.points, vec![[0.0, 0.0], [10.0, 0.0], [20.0, 5.0]]);
        assert_eq!(read_polyline(&g, "right").unwrap().points[1], [20.0, -9.0]);
    }

    #[test]
    fn bad_lines_name_the_file_and_the_place() {
        let p = write("one.csv", "0,0\n");
        let e = read_polyline(&p, "left").unwrap_err().to_string();
        assert!(e.contains("one.csv") && e.contains("too few points"), "{e}");
        let p = write("loop.csv", "0,0\n10,0\n10,10\n5,-5\n");
        let e = read_polyline(&p, "left").unwrap_err().to_string();
        assert!(
            e.contains("loop.csv") && e.contains("crosses itself") && e.contains("segment 1"),
            "{e}"
        );
        let p = write("text.csv", "x,y\n0,0\n1,zero\n");
        let e = read_polyline(&p, "left").unwrap_err().to_string();
        assert!(e.contains("text.csv: line 3"), "{e}");
    }

    #[test]
    fn resampling_keeps_the_ends_and_spacing() {
        let p = vec![[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]];
        let r = resample(&p, 7);
        assert_eq!(r.len(), 8);
        assert_eq!(r[0], [0.0, 0.0]);
        assert!((r[7][0] - 3.0).abs() < 1e-12 && (r[7][1] - 4.0).abs() < 1e-12);
        assert!((r[3][0] - 3.0).abs() < 1e-12 && (r[3][1]).abs() < 1e-12);
    }
}
