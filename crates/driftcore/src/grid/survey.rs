//! Surveyed beds: bed elevation from cross-sections or from a GeoTIFF raster, at cell centres.
//!
//! **Cross-sections** (`[bed.cross_sections]`): a CSV of `station_m, offset_m, elevation_m`,
//! rows of one section together, sections from upstream to downstream; the station s is the
//! distance along the grid's centreline (the middle node column), the offset n the signed
//! distance across it (+ = left bank, as everywhere in driftwood). Between two sections the
//! bed follows the thalweg: each section's lowest point n_t and its surveyed extents n_L (left)
//! and n_R (right) are interpolated linearly in s; a point (s, n) at the fraction r of the way
//! from the thalweg to the local extent on its side is taken to the same fraction on both
//! sections, and their elevations there are blended linearly in s. A prismatic channel (equal
//! sections on a slope) is reproduced exactly. A cell's n is the arc length across its
//! node row from the middle of the row. Beyond the first or last section the end section holds,
//! for at most 5 % of the reach length; further is an error.
//!
//! **Raster** (`[bed.raster]`): a single-band GeoTIFF, in the projected CRS the scene states
//! (`crs = "EPSG:code"`, metres) with the grid's coordinates in the same CRS; sampled
//! bilinearly between pixel centres at the cell centroids. A CRS in degrees (a geographic CRS
//! in the scene or in the file's GeoKeys), a unit other than the metre, a raster whose CRS
//! differs from the scene's, a cell outside the raster or on a no-data pixel are errors that
//! name the file and the cell.
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// A surveyed bed surface; replaces the plane bed (`bed.slope`, `bed.outlet_elevation_m`).
#[derive(Clone, Debug, PartialEq)]
pub enum BedSurface {
    CrossSections(CrossSections),
    Raster(Raster),
}

/// One surveyed cross-section: offsets increasing (right bank to left), elevations.
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    pub station_m: f64,
    pub offset_m: Vec<f64>,
    pub elevation_m: Vec<f64>,
}

impl Section {
    fn thalweg(&self) -> f64 {
        let k = (0..self.elevation_m.len())
            .min_by(|&a, &b| self.elevation_m[a].total_cmp(&self.elevation_m[b]))
            .expect("at least 2 points");
        self.offset_m[k]
    }
    fn left(&self) -> f64 {
        self.offset_m[self.offset_m.len() - 1]
    }
    fn right(&self) -> f64 {
        self.offset_m[0]
    }
    /// Elevation at offset n, linear between points, the end value beyond them.
    fn at(&self, n: f64) -> f64 {
        let o = &self.offset_m;
        let k = o.partition_point(|&v| v <= n);
        if k == 0 {
            return self.elevation_m[0];
        }
        if k == o.len() {
            return self.elevation_m[o.len() - 1];
        }
        let f = (n - o[k - 1]) / (o[k] - o[k - 1]);
        self.elevation_m[k - 1] + f * (self.elevation_m[k] - self.elevation_m[k - 1])
    }
}

/// Surveyed cross-sections, from upstream to downstream.
#[derive(Clone, Debug, PartialEq)]
pub struct CrossSections {
    pub sections: Vec<Section>,
    pub source: String,
}

use super::polyline::bad as syntax;

impl CrossSections {
    /// Reads the CSV described in the module docs.
    pub(crate) fn read(path: &Path) -> Result<CrossSections> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let mut sections: Vec<(usize, Section)> = vec![];
        for (line, l, nums) in super::polyline::csv_rows(&text) {
            let k = line - 1;
            let nums = match nums {
                Some(n) if n.len() == 3 && n.iter().all(|v: &f64| v.is_finite()) => n,
                _ => {
                    return Err(syntax(
                        path,
                        k + 1,
                        format!("expected `station_m, offset_m, elevation_m` (three finite numbers), found `{l}`"),
                    ))
                }
            };
            let (s, n, z) = (nums[0], nums[1], nums[2]);
            match sections.last_mut() {
                Some((_, sec)) if sec.station_m == s => {
                    sec.offset_m.push(n);
                    sec.elevation_m.push(z);
                }
                Some((_, sec)) if s < sec.station_m => {
                    return Err(syntax(
                        path,
                        k + 1,
                        format!(
                            "station {s} m after station {} m: give the sections from upstream to downstream, the rows of each together",
                            sec.station_m
                        ),
                    ))
                }
                _ => sections.push((
                    k + 1,
                    Section {
                        station_m: s,
                        offset_m: vec![n],
                        elevation_m: vec![z],
                    },
                )),
            }
        }
        if sections.len() < 2 {
            return Err(syntax(
                path,
                0,
                format!(
                    "too few points: {} cross-section(s); the bed needs at least 2 stations",
                    sections.len()
                ),
            ));
        }
        let mut out = Vec::with_capacity(sections.len());
        for (line, mut sec) in sections {
            if sec.offset_m.len() < 2 {
                return Err(syntax(
                    path,
                    line,
                    format!(
                        "too few points: the section at station {} m has {} point; a section needs at least 2 offsets",
                        sec.station_m,
                        sec.offset_m.len()
                    ),
                ));
            }
            let mut order: Vec<usize> = (0..sec.offset_m.len()).collect();
            order.sort_by(|&a, &b| sec.offset_m[a].total_cmp(&sec.offset_m[b]));
            let (o, z): (Vec<f64>, Vec<f64>) = order
                .iter()
                .map(|&k| (sec.offset_m[k], sec.elevation_m[k]))
                .unzip();
            if let Some(w) = o.windows(2).find(|w| w[0] == w[1]) {
                return Err(syntax(
                    path,
                    line,
                    format!(
                        "the section at station {} m has offset {} m twice",
                        sec.station_m, w[0]
                    ),
                ));
            }
            (sec.offset_m, sec.elevation_m) = (o, z);
            out.push(sec);
        }
        Ok(CrossSections {
            sections: out,
            source: path.display().to_string(),
        })
    }

    /// Elevation at channel coordinates (s, n), following the thalweg (module docs).
    pub(crate) fn elevation(&self, s: f64, n: f64) -> f64 {
        let secs = &self.sections;
        let k = secs.partition_point(|c| c.station_m <= s);
        let (a, b, w) = if k == 0 {
            (&secs[0], &secs[0], 0.0)
        } else if k == secs.len() {
            (&secs[k - 1], &secs[k - 1], 0.0)
        } else {
            let (a, b) = (&secs[k - 1], &secs[k]);
            (a, b, (s - a.station_m) / (b.station_m - a.station_m))
        };
        let lerp = |p: f64, q: f64| (1.0 - w) * p + w * q;
        let nt = lerp(a.thalweg(), b.thalweg());
        // The fraction of the way from the thalweg to the extent on n's side, and back.
        let (ext, ext_a, ext_b) = if n >= nt {
            (lerp(a.left(), b.left()), a.left(), b.left())
        } else {
            (lerp(a.right(), b.right()), a.right(), b.right())
        };
        let map = |sec: &Section, e: f64| {
            let t = sec.thalweg();
            if (ext - nt).abs() > 1e-12 {
                t + (n - nt) / (ext - nt) * (e - t)
            } else {
                t + (n - nt)
            }
        };
        lerp(a.at(map(a, ext_a)), b.at(map(b, ext_b)))
    }
}

/// A projected CRS stated in the scene.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Crs {
    /// The EPSG code, or None for `crs = "local"` (a local grid in metres, no GeoKeys).
    pub epsg: Option<u32>,
}

/// Geographic 2D CRSs (degrees) outside the EPSG 4000–4999 block that users meet.
const GEOGRAPHIC_EPSG: &[u32] = &[6668, 7844, 8545, 9782, 10328];

fn geographic(code: u32) -> bool {
    (4000..5000).contains(&code) || GEOGRAPHIC_EPSG.contains(&code)
}

impl Crs {
    /// Parses `EPSG:code` or `local`; a geographic CRS (degrees) is refused. `key` names the
    /// scene key in errors.
    pub(crate) fn parse(key: &str, text: &str) -> Result<Crs> {
        let t = text.trim();
        if t.eq_ignore_ascii_case("local") {
            return Ok(Crs { epsg: None });
        }
        let code = t
            .split_once(':')
            .filter(|(a, _)| a.eq_ignore_ascii_case("epsg"))
            .and_then(|(_, c)| c.trim().parse::<u32>().ok())
            .ok_or_else(|| {
                Error::arg(
                    key,
                    format!("{t:?}"),
                    "a projected CRS in metres as \"EPSG:code\" (e.g. \"EPSG:32654\", UTM zone 54N), or \"local\"",
                )
            })?;
        if geographic(code) {
            return Err(Error::arg(
                key,
                format!("{t:?}"),
                "a projected CRS in metres: EPSG:{code} is geographic, in degrees; reproject the data (e.g. gdalwarp -t_srs EPSG:<UTM zone>) and the grid",
            ));
        }
        Ok(Crs { epsg: Some(code) })
    }
}

/// A bed raster: row-major elevations, pixel centres at x0 + c dx, y0 − r dy.
#[derive(Clone, Debug, PartialEq)]
pub struct Raster {
    pub width: usize,
    pub height: usize,
    pub elevation_m: Vec<f64>,
    /// Centre of pixel (row 0, column 0) [m].
    pub x0: f64,
    pub y0: f64,
    /// Pixel size [m], both > 0 (rows run towards −y).
    pub dx: f64,
    pub dy: f64,
    pub nodata: Option<f64>,
    pub source: String,
}

/// The GeoKeys a raster is read by, with their ids (GeoTIFF 1.1, OGC 19-008).
#[derive(Clone, Copy)]
#[repr(u16)]
enum GeoKey {
    ModelType = 1024,
    RasterType = 1025,
    GeographicType = 2048,
    ProjectedCsType = 3072,
    ProjLinearUnits = 3076,
}

/// ProjLinearUnitsGeoKey of the metre (EPSG:9001).
const METRE: u16 = 9001;

impl Raster {
    /// Reads a single-band GeoTIFF and checks its CRS against the scene's.
    pub(crate) fn read(path: &Path, crs: &Crs) -> Result<Raster> {
        use tiff::decoder::{Decoder, DecodingResult};
        use tiff::tags::Tag;
        let src = path.display().to_string();
        let fail = |m: String| syntax(path, 0, m);
        let file = std::fs::File::open(path).map_err(|e| Error::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let tiff_err = |e: tiff::TiffError| fail(format!("not a readable TIFF: {e}"));
        let mut d = Decoder::new(std::io::BufReader::new(file)).map_err(tiff_err)?;
        let (w, h) = d.dimensions().map_err(tiff_err)?;
        let (width, height) = (w as usize, h as usize);
        let keys = d
            .find_tag(Tag::GeoKeyDirectoryTag)
            .ok()
            .flatten()
            .and_then(|v| v.into_u16_vec().ok());
        let key = |id: GeoKey| -> Option<u16> {
            let k = keys.as_ref()?;
            // Header of 4 shorts, then (KeyID, TIFFTagLocation, Count, Value) entries; a
            // location of 0 holds the value in place.
            k.get(4..)?
                .chunks_exact(4)
                .find(|e| e[0] == id as u16 && e[1] == 0)
                .map(|e| e[3])
        };
        match key(GeoKey::ModelType) {
            Some(2) => {
                return Err(fail(format!(
                    "the raster's CRS is geographic (GTModelTypeGeoKey = 2{}): its coordinates are degrees; reproject it to a projected CRS in metres",
                    key(GeoKey::GeographicType)
                        .map(|c| format!(", EPSG:{c}"))
                        .unwrap_or_default()
                )))
            }
            Some(1) | None => {}
            Some(m) => {
                return Err(fail(format!(
                    "GTModelTypeGeoKey = {m}: a projected raster (1) is needed"
                )))
            }
        }
        if let Some(u) = key(GeoKey::ProjLinearUnits) {
            if u != METRE {
                return Err(fail(format!(
                    "the raster's linear unit is EPSG:{u}, not the metre (9001)"
                )));
            }
        }
        match (key(GeoKey::ProjectedCsType), crs.epsg) {
            (Some(f), Some(s)) if f != 32767 && u32::from(f) != s => {
                return Err(fail(format!(
                    "the raster is in EPSG:{f} and the scene states EPSG:{s} (bed.raster.crs): reproject the raster or state its CRS"
                )))
            }
            (Some(f), None) if f != 32767 => {
                return Err(fail(format!(
                    "the raster is in EPSG:{f} and the scene states \"local\" (bed.raster.crs): state \"EPSG:{f}\""
                )))
            }
            _ => {}
        }
        let scale = d
            .find_tag(Tag::ModelPixelScaleTag)
            .ok()
            .flatten()
            .and_then(|v| v.into_f64_vec().ok());
        let tie = d
            .find_tag(Tag::ModelTiepointTag)
            .ok()
            .flatten()
            .and_then(|v| v.into_f64_vec().ok());
        let (Some(scale), Some(tie)) = (scale, tie) else {
            return Err(fail(
                "no georeference: a GeoTIFF with ModelPixelScale and ModelTiepoint tags is needed (rotated rasters are not read)".into(),
            ));
        };
        if scale.len() < 2 || tie.len() < 6 || !(scale[0] > 0.0 && scale[1] > 0.0) {
            return Err(fail(format!(
                "a ModelPixelScale of two positive sizes and a ModelTiepoint of six numbers are needed, found {scale:?} and {tie:?}"
            )));
        }
        // PixelIsArea (1, the default): pixel (c, r) covers [c, c + 1) × [r, r + 1), its centre
        // at c + ½; PixelIsPoint (2): the pixel is at (c, r).
        let half = if key(GeoKey::RasterType) == Some(2) {
            0.0
        } else {
            0.5
        };
        let (dx, dy) = (scale[0], scale[1]);
        let x0 = tie[3] + (half - tie[0]) * dx;
        let y0 = tie[4] - (half - tie[1]) * dy;
        let nodata = d
            .get_tag_ascii_string(Tag::GdalNodata)
            .ok()
            .and_then(|s| s.trim().trim_end_matches('\0').parse::<f64>().ok());
        let data: Vec<f64> =
            match d.read_image().map_err(tiff_err)? {
                DecodingResult::F32(v) => v.into_iter().map(f64::from).collect(),
                DecodingResult::F64(v) => v,
                DecodingResult::I16(v) => v.into_iter().map(f64::from).collect(),
                DecodingResult::U16(v) => v.into_iter().map(f64::from).collect(),
                DecodingResult::I32(v) => v.into_iter().map(f64::from).collect(),
                DecodingResult::U8(v) => v.into_iter().map(f64::from).collect(),
                _ => return Err(fail(
                    "a single band of 8-, 16- or 32-bit integers or 32- or 64-bit floats is needed"
                        .into(),
                )),
            };
        if data.len() != width * height {
            return Err(fail(format!(
                "{} samples for {width} × {height} pixels: a single-band raster is needed",
                data.len()
            )));
        }
        Ok(Raster {
            width,
            height,
            elevation_m: data,
            x0,
            y0,
            dx,
            dy,
            nodata,
            source: src,
        })
    }

    /// Bilinear elevation at (x, y), or why there is none.
    pub(crate) fn elevation(&self, x: f64, y: f64) -> std::result::Result<f64, String> {
        let c = (x - self.x0) / self.dx;
        let r = (self.y0 - y) / self.dy;
        let (cmax, rmax) = ((self.width - 1) as f64, (self.height - 1) as f64);
        // Within half a pixel of the outer pixel centres counts as covered (the pixels' area).
        if !(c >= -0.5 && c <= cmax + 0.5 && r >= -0.5 && r <= rmax + 0.5) {
            return Err(format!(
                "outside the raster, which covers x {:.3} .. {:.3} m, y {:.3} .. {:.3} m",
                self.x0 - 0.5 * self.dx,
                self.x0 + (cmax + 0.5) * self.dx,
                self.y0 - (rmax + 0.5) * self.dy,
                self.y0 + 0.5 * self.dy
            ));
        }
        let (c, r) = (c.clamp(0.0, cmax), r.clamp(0.0, rmax));
        let (c0, r0) = (
            (c.floor() as usize).min(self.width.saturating_sub(2)),
            (r.floor() as usize).min(self.height.saturating_sub(2)),
        );
        let (c1, r1) = ((c0 + 1).min(self.width - 1), (r0 + 1).min(self.height - 1));
        let (fc, fr) = (c - c0 as f64, r - r0 as f64);
        let z = |r: usize, c: usize| self.elevation_m[r * self.width + c];
        let corners = [z(r0, c0), z(r0, c1), z(r1, c0), z(r1, c1)];
        if corners
            .iter()
            .any(|v| !v.is_finite() || self.nodata.is_some_and(|nd| *v == nd))
        {
            return Err("on a no-data pixel of the raster".into());
        }
        Ok((1.0 - fr) * ((1.0 - fc) * corners[0] + fc * corners[1])
            + fr * ((1.0 - fc) * corners[2] + fc * corners[3]))
    }
}

impl BedSurface {
    /// The file it came from.
    pub(crate) fn source(&self) -> &str {
        match self {
            BedSurface::CrossSections(c) => &c.source,
            BedSurface::Raster(r) => &r.source,
        }
    }

    /// Elevations at the cells of a grid with nodes `x`, `y`, node-row stations `s_rows` and
    /// centroids `xc`, `yc`. Errors name the file and the cell.
    pub(crate) fn elevations(
        &self,
        ni: usize,
        nj: usize,
        x: &[f64],
        y: &[f64],
        s_rows: &[f64],
        centroids: (&[f64], &[f64]),
    ) -> Result<Vec<f64>> {
        let at = |c: usize, message: String| Error::Grid {
            i: c / nj,
            j: c % nj,
            message: format!("{}: {message}", self.source()),
        };
        match self {
            BedSurface::Raster(r) => (0..ni * nj)
                .map(|c| {
                    let (px, py) = (centroids.0[c], centroids.1[c]);
                    r.elevation(px, py)
                        .map_err(|m| at(c, format!("cell centre ({px:.3}, {py:.3}) is {m}")))
                })
                .collect(),
            BedSurface::CrossSections(cs) => {
                let length = s_rows[ni];
                let (first, last) = (
                    cs.sections[0].station_m,
                    cs.sections[cs.sections.len() - 1].station_m,
                );
                let slack = 0.05 * length;
                if first > slack || last < length - slack {
                    let c = if first > slack { 0 } else { (ni - 1) * nj };
                    return Err(at(
                        c,
                        format!(
                            "the cross-sections cover stations {first} .. {last} m and the reach runs 0 .. {length:.3} m: add sections within 5 % of the reach length ({slack:.3} m) of both ends"
                        ),
                    ));
                }
                let nn = nj + 1;
                // Offsets of the nodes: arc length across the row, from its middle (+ = left).
                let mut n_nodes = vec![0.0; (ni + 1) * nn];
                for i in 0..=ni {
                    let mut a = vec![0.0; nn];
                    for j in 1..nn {
                        let (p, q) = (i * nn + j - 1, i * nn + j);
                        a[j] = a[j - 1] + (x[q] - x[p]).hypot(y[q] - y[p]);
                    }
                    for j in 0..nn {
                        n_nodes[i * nn + j] = 0.5 * a[nj] - a[j];
                    }
                }
                Ok((0..ni * nj)
                    .map(|c| {
                        let (i, j) = (c / nj, c % nj);
                        let s = 0.5 * (s_rows[i] + s_rows[i + 1]);
                        let n = 0.25
                            * (n_nodes[i * nn + j]
                                + n_nodes[i * nn + j + 1]
                                + n_nodes[(i + 1) * nn + j]
                                + n_nodes[(i + 1) * nn + j + 1]);
                        cs.elevation(s, n)
                    })
                    .collect())
            }
        }
    }
}

/// Where a surveyed bed comes from, as the scene gives it (paths resolved).
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum SurfaceSource {
    CrossSections(PathBuf),
    Raster(PathBuf, Crs),
}

impl SurfaceSource {
    pub(crate) fn load(&self) -> Result<BedSurface> {
        Ok(match self {
            SurfaceSource::CrossSections(p) => BedSurface::CrossSections(CrossSections::read(p)?),
            SurfaceSource::Raster(p, crs) => BedSurface::Raster(Raster::read(p, crs)?),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir() -> PathBuf {
        let d = std::env::temp_dir().join(format!("driftwood_survey_{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// A trapezoid 2 m deep, bottom 10 m, banks 1:2, on a slope of 1/500 from z = 1 at s = 0.
    fn prismatic(s: f64, n: f64) -> f64 {
        let bottom = 1.0 - s / 500.0 - 2.0;
        let d = (n.abs() - 5.0).max(0.0);
        bottom + (d / 2.0).min(2.0)
    }

    #[test]
    fn cross_sections_of_a_prismatic_channel_are_interpolated_exactly() {
        let mut text = String::from("station_m,offset_m,elevation_m\n");
        for s in [0.0, 120.0, 300.0] {
            for n in [-9.0, -5.0, 0.0, 5.0, 9.0] {
                text += &format!("{s},{n},{}\n", prismatic(s, n));
            }
        }
        let p = dir().join("prism.csv");
        std::fs::write(&p, text).unwrap();
        let cs = CrossSections::read(&p).unwrap();
        for s in [0.0, 33.3, 120.0, 250.0, 300.0] {
            for n in [-8.7, -6.1, -2.0, 0.0, 4.9, 7.5] {
                let (z, want) = (cs.elevation(s, n), prismatic(s, n));
                assert!((z - want).abs() < 1e-12, "({s}, {n}): {z} vs {want}");
            }
        }
    }

    #[test]
    fn the_thalweg_is_followed_between_sections() {
        // A V-shaped section whose low point moves from n = -4 to n = +4: half way, the low
        // point is at n = 0 and as deep as both.
        let p = dir().join("thalweg.csv");
        std::fs::write(
            &p,
            "0,-10,2\n0,-4,0\n0,10,2\n100,-10,2\n100,4,0\n100,10,2\n",
        )
        .unwrap();
        let cs = CrossSections::read(&p).unwrap();
        assert!(cs.elevation(50.0, 0.0).abs() < 1e-12);
        assert!(cs.elevation(50.0, 5.0) > 0.5);
    }

    #[test]
    fn bad_cross_sections_name_the_file_and_line() {
        let p = dir().join("few.csv");
        std::fs::write(&p, "0,0,1\n0,5,1\n").unwrap();
        let e = CrossSections::read(&p).unwrap_err().to_string();
        assert!(e.contains("few.csv") && e.contains("too few points"), "{e}");
        std::fs::write(&p, "0,0,1\n0,5,1\n100,3,1\n200,0,1\n200,1,1\n").unwrap();
        let e = CrossSections::read(&p).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("station 100"), "{e}");
    }

    #[test]
    fn geographic_crs_is_refused_with_the_key() {
        let e = Crs::parse("bed.raster.crs", "EPSG:4326")
            .unwrap_err()
            .to_string();
        assert!(e.contains("bed.raster.crs") && e.contains("degrees"), "{e}");
        assert_eq!(
            Crs::parse("k", "epsg:32654").unwrap(),
            Crs { epsg: Some(32654) }
        );
        assert!(Crs::parse("k", "WGS84").is_err());
    }

    /// Writes a GeoTIFF of `f(x, y)` with pixel centres at x0 + c dx, y0 − r dy.
    pub(crate) fn write_geotiff(
        path: &Path,
        (w, h): (u32, u32),
        (x0, y0, dx): (f64, f64, f64),
        epsg: u16,
        model: u16,
        f: impl Fn(f64, f64) -> f32,
    ) {
        use tiff::encoder::{colortype::Gray32Float, TiffEncoder};
        use tiff::tags::Tag;
        let mut data = vec![];
        for r in 0..h {
            for c in 0..w {
                data.push(f(x0 + c as f64 * dx, y0 - r as f64 * dx));
            }
        }
        let file = std::fs::File::create(path).unwrap();
        let mut enc = TiffEncoder::new(file).unwrap();
        let mut img = enc.new_image::<Gray32Float>(w, h).unwrap();
        let e = img.encoder();
        e.write_tag(Tag::ModelPixelScaleTag, &[dx, dx, 0.0][..])
            .unwrap();
        // Pixel (0, 0)'s corner at (x0 − dx/2, y0 + dx/2) (PixelIsArea).
        e.write_tag(
            Tag::ModelTiepointTag,
            &[0.0, 0.0, 0.0, x0 - 0.5 * dx, y0 + 0.5 * dx, 0.0][..],
        )
        .unwrap();
        let key = if model == 2 { 2048 } else { 3072 };
        e.write_tag(
            Tag::GeoKeyDirectoryTag,
            &[
                1u16, 1, 0, 3, 1024, 0, 1, model, 1025, 0, 1, 1, key, 0, 1, epsg,
            ][..],
        )
        .unwrap();
        img.write_data(&data).unwrap();
    }

    #[test]
    fn a_geotiff_plane_is_sampled_exactly_and_its_crs_checked() {
        let p = dir().join("plane.tif");
        let plane = |x: f64, y: f64| (10.0 + 0.01 * x - 0.02 * y) as f32;
        write_geotiff(&p, (40, 30), (500.0, 800.0, 2.0), 32654, 1, plane);
        let r = Raster::read(&p, &Crs { epsg: Some(32654) }).unwrap();
        for (x, y) in [(500.0, 800.0), (531.3, 771.9), (577.0, 743.0)] {
            let z = r.elevation(x, y).unwrap();
            assert!((z - plane(x, y) as f64).abs() < 1e-4, "({x}, {y}): {z}");
        }
        let e = r.elevation(700.0, 780.0).unwrap_err();
        assert!(e.contains("outside the raster"), "{e}");
        let e = Raster::read(&p, &Crs { epsg: Some(32653) })
            .unwrap_err()
            .to_string();
        assert!(e.contains("plane.tif") && e.contains("EPSG:32654"), "{e}");
        let g = dir().join("degrees.tif");
        write_geotiff(&g, (4, 4), (135.0, 35.0, 0.001), 4326, 2, plane);
        let e = Raster::read(&g, &Crs { epsg: Some(32654) })
            .unwrap_err()
            .to_string();
        assert!(e.contains("degrees.tif") && e.contains("degrees"), "{e}");
    }
}
