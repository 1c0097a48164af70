//! The one error type of the core. Every variant carries what went wrong and where:
//! the scene key and line, the file, the cell, the log, the simulated time.
use std::path::PathBuf;

/// Result alias used throughout the core.
pub type Result<T> = std::result::Result<T, Error>;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A scene or input file could not be read.
    #[error("cannot read {}: {}", one_line(&path.display().to_string()), one_line(message))]
    Io { path: PathBuf, message: String },

    /// The TOML text does not parse, or has a key that is not part of the schema.
    #[error("{}{}: {}", one_line(file), at_line(*line), one_line(message))]
    SceneSyntax {
        file: String,
        /// 1-based line in the user's own text; 0 when there is none (not printed).
        line: usize,
        message: String,
    },

    /// A key parsed but its value is not allowed.
    #[error("{}{}: `{}` = {}: {}", one_line(file), at_line(*line), one_line(key), one_line(value), one_line(allowed))]
    SceneValue {
        file: String,
        /// 1-based line in the user's own text; 0 when the key is not in it (a missing
        /// required key, or a value set by an override): then no line is printed.
        line: usize,
        key: String,
        value: String,
        allowed: String,
    },

    /// The grid is not usable (folded cells, wrong sizes).
    #[error("grid: {} (cell i={i}, j={j})", one_line(message))]
    Grid { i: usize, j: usize, message: String },

    /// The run blew up: a NaN or negative depth, a runaway velocity.
    #[error(
        "numerical failure at t = {time_s:.6} s in cell (i={i}, j={j}): {}",
        one_line(message)
    )]
    Numerical {
        time_s: f64,
        i: usize,
        j: usize,
        message: String,
    },

    /// The driftwood model failed (a NaN pose, an element inside an obstacle).
    #[error(
        "driftwood failure at t = {time_s:.6} s, log {log}: {}",
        one_line(message)
    )]
    Driftwood {
        time_s: f64,
        log: usize,
        message: String,
    },

    /// Writing or reading output failed.
    #[error("output {}: {}", one_line(&path.display().to_string()), one_line(message))]
    Output { path: PathBuf, message: String },

    /// An argument given through the API (not a scene file) is not allowed.
    #[error(
        "invalid argument `{}` = {}: {}",
        one_line(name),
        one_line(value),
        one_line(allowed)
    )]
    InvalidArgument {
        name: String,
        value: String,
        allowed: String,
    },

    /// The run was interrupted by the caller (Ctrl-C); the state is consistent.
    #[error("interrupted at t = {time_s:.6} s")]
    Interrupted { time_s: f64 },
}

/// `": line N"`, or nothing for line 0 (no line in the user's text).
fn at_line(line: usize) -> String {
    if line == 0 {
        String::new()
    } else {
        format!(": line {line}")
    }
}

/// The text with control characters escaped (`\n`, `\t`, `\u{..}`), so that every error
/// prints as one line whatever a file name, key or value holds.
pub(crate) fn one_line(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.chars().any(char::is_control) {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    std::borrow::Cow::Owned(out)
}

impl Error {
    /// Shorthand for an API argument error.
    /// A number whose plain form is long (1e308 prints 309 digits) is given as `1e308`.
    pub fn arg(name: &str, value: impl std::fmt::Display, allowed: &str) -> Self {
        let mut value = value.to_string();
        if value.len() > 24 {
            if let Ok(v) = value.parse::<f64>() {
                value = format!("{v:e}");
            }
        }
        Error::InvalidArgument {
            name: name.into(),
            value,
            allowed: allowed.into(),
        }
    }
}
