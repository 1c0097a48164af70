//! The error type of the figure library.
use std::path::PathBuf;

pub type Result<T> = std::result::Result<T, Error>;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The data cannot be drawn as asked (no finite point, a non-positive value on a log
    /// axis only, arrays of the wrong length).
    #[error("{0}")]
    Data(String),

    /// Drawing failed inside plotters.
    #[error("drawing failed: {0}")]
    Draw(String),

    /// The PNG could not be written.
    #[error("cannot write {path}: {message}")]
    Write { path: PathBuf, message: String },
}

pub(crate) fn draw_err<E: std::fmt::Debug>(e: E) -> Error {
    Error::Draw(format!("{e:?}"))
}
