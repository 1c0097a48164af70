//! The diagnostics time series as CSV, beside the HDF5 file: one header line of series names
//! (`time` first; units as in `/diagnostics/<name>`), one row per diagnostics record, each
//! value in Rust's shortest round-trip form, so a row reads back to the same f64. The file is
//! flushed after every row, so a killed run leaves every finished row.
use crate::error::{Error, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

#[derive(Debug)]
pub(crate) struct CsvWriter {
    path: PathBuf,
    file: BufWriter<File>,
    columns: usize,
}

impl CsvWriter {
    /// Creates (or truncates) `path` and writes the header `time,<name>,...`.
    pub(crate) fn create(path: &Path, names: &[(&str, &str)]) -> Result<CsvWriter> {
        let err = |e: std::io::Error| Error::Output {
            path: path.to_path_buf(),
            message: format!("cannot write the diagnostics CSV: {e}"),
        };
        let mut file = BufWriter::new(File::create(path).map_err(err)?);
        let header: Vec<&str> = std::iter::once("time")
            .chain(names.iter().map(|(n, _)| *n))
            .collect();
        writeln!(file, "{}", header.join(",")).map_err(err)?;
        file.flush().map_err(err)?;
        Ok(CsvWriter {
            path: path.to_path_buf(),
            file,
            columns: names.len(),
        })
    }

    /// Appends one row (time, then the values in header order) and flushes it.
    pub(crate) fn append(&mut self, time_s: f64, values: &[f64]) -> Result<()> {
        if values.len() != self.columns {
            return Err(Error::Output {
                path: self.path.clone(),
                message: format!(
                    "a diagnostics row has {} values, the header {}",
                    values.len(),
                    self.columns
                ),
            });
        }
        let mut line = number(time_s);
        for &v in values {
            line.push(',');
            line.push_str(&number(v));
        }
        line.push('\n');
        let path = &self.path;
        let err = |e: std::io::Error| Error::Output {
            path: path.clone(),
            message: format!("cannot write the diagnostics CSV: {e}"),
        };
        self.file.write_all(line.as_bytes()).map_err(err)?;
        self.file.flush().map_err(err)
    }
}

/// Shortest round-trip text of `v`: plain between 1e-4 and 1e15, scientific outside.
fn number(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || !a.is_finite() || (1e-4..1e15).contains(&a) {
        v.to_string()
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_read_back_exactly_and_a_wrong_row_length_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("d.csv");
        let mut w = CsvWriter::create(
            &p,
            &[("dt", "s"), ("volume", "m3"), ("rise", "m"), ("level", "m")],
        )
        .unwrap();
        let vals = [0.1 + 0.2, 1.0 / 3.0 * 1e-17, -2.5e20, f64::NAN];
        w.append(1.5, &vals).unwrap();
        assert!(w.append(2.0, &[1.0]).is_err());
        let text = std::fs::read_to_string(&p).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 2, "{text}");
        assert_eq!(lines[0], "time,dt,volume,rise,level");
        assert!(
            lines[1].contains("e-18") && lines[1].contains("e20"),
            "{}",
            lines[1]
        );
        let back: Vec<f64> = lines[1].split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(back[..4], [1.5, vals[0], vals[1], vals[2]]);
        assert!(back[4].is_nan());
    }
}
