//! The output paths of a run, checked before the run starts (see the [module docs](super)).
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The three files a run writes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputPaths {
    pub h5: PathBuf,
    pub xmf: PathBuf,
    pub csv: PathBuf,
}

fn err(path: &Path, message: impl Into<String>) -> Error {
    Error::Output {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// What a path refers to: the canonical path of an existing file, or the canonical
/// directory joined with the file name of a new one. Errors when the directory is missing.
fn identity(path: &Path) -> Result<PathBuf> {
    if let Ok(p) = path.canonicalize() {
        return Ok(p);
    }
    let name = path
        .file_name()
        .ok_or_else(|| err(path, "the output path has no file name"))?;
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let dir = parent.canonicalize().map_err(|e| {
        err(
            path,
            format!("its directory {} cannot be used: {e}", parent.display()),
        )
    })?;
    if !dir.is_dir() {
        return Err(err(
            path,
            format!("{} is not a directory", parent.display()),
        ));
    }
    Ok(dir.join(name))
}

/// Whether `path` can be written without changing anything now: an existing file is opened
/// for writing without truncation; for a new one, its directory is probed with a file that is
/// removed at once.
fn writable(path: &Path, id: &Path) -> Result<()> {
    if id.exists() {
        if id.is_dir() {
            return Err(err(path, "is a directory"));
        }
        return std::fs::OpenOptions::new()
            .write(true)
            .open(id)
            .map(drop)
            .map_err(|e| err(path, format!("cannot be written: {e}")));
    }
    let dir = id.parent().unwrap_or(Path::new("."));
    let probe = dir.join(format!(
        ".{}.driftwood-probe-{}",
        id.file_name().and_then(|n| n.to_str()).unwrap_or("out"),
        std::process::id()
    ));
    match std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
    {
        Ok(f) => {
            drop(f);
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(err(
            path,
            format!("cannot be created in {}: {e}", dir.display()),
        )),
    }
}

/// Checks files a command will write (`outputs`, each with what it is) against its `inputs`
/// and each other, before anything is written: distinct files, none an input, none a
/// directory, each writable. Nothing is changed on disk.
pub fn check_output_files(outputs: &[(&str, &Path)], inputs: &[PathBuf]) -> Result<()> {
    let mut ids: Vec<(&str, PathBuf)> = vec![];
    for &(what, p) in outputs {
        let id = identity(p)?;
        if let Some((other, _)) = ids.iter().find(|(_, o)| o == &id) {
            return Err(err(p, format!("{what} would be the same file as {other}")));
        }
        for input in inputs {
            if identity(input).ok().as_ref() == Some(&id) {
                return Err(err(
                    p,
                    format!(
                        "{what} would replace the input {}: choose another output name (-o)",
                        input.display()
                    ),
                ));
            }
        }
        ids.push((what, id));
    }
    for (&(what, p), (_, id)) in outputs.iter().zip(&ids) {
        writable(p, id).map_err(|e| match e {
            Error::Output { path, message } => Error::Output {
                path,
                message: format!("{what}: {message}"),
            },
            other => other,
        })?;
    }
    Ok(())
}

/// Checks the output of a run at `h5` (with its sidecars `.xmf` and `.csv`) against the
/// run's `inputs`, before anything is written. Nothing is changed on disk.
pub fn check_output_paths(h5: &Path, inputs: &[PathBuf]) -> Result<OutputPaths> {
    let paths = OutputPaths {
        h5: h5.to_path_buf(),
        xmf: h5.with_extension("xmf"),
        csv: h5.with_extension("csv"),
    };
    check_output_files(
        &[
            ("the HDF5 output", &paths.h5),
            ("the XDMF sidecar", &paths.xmf),
            ("the diagnostics CSV", &paths.csv),
        ],
        inputs,
    )
    .map_err(|e| match e {
        Error::Output { path, message } if message.contains("same file") => Error::Output {
            path,
            message: format!(
                "{message}: a run writes NAME.h5, NAME.xmf and NAME.csv; give the output a name ending in .h5"
            ),
        },
        other => other,
    })?;
    Ok(paths)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("driftwood-paths-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn an_output_that_would_replace_an_input_or_itself_is_refused_and_nothing_changes() {
        let d = dir("inputs");
        let scene = d.join("s.toml");
        std::fs::write(&scene, "x").unwrap();
        // -o SCENE.toml: the HDF5 output would be the scene.
        let e = check_output_paths(&scene, &[scene.clone()]).unwrap_err();
        assert!(e.to_string().contains("would replace the input"), "{e}");
        // The same file through another spelling.
        let other = d.join(".").join("s.toml");
        assert!(check_output_paths(&other, &[scene.clone()]).is_err());
        // -o out.csv: the HDF5 file and its CSV sidecar would be one file.
        let e = check_output_paths(&d.join("out.csv"), &[scene.clone()]).unwrap_err();
        assert!(e.to_string().contains("same file"), "{e}");
        let e = check_output_paths(&d.join("out.xmf"), &[]).unwrap_err();
        assert!(e.to_string().contains("same file"), "{e}");
        // A scene named like a sidecar of the output.
        let sidecar = d.join("run.csv");
        std::fs::write(&sidecar, "keep").unwrap();
        assert!(check_output_paths(&d.join("run.h5"), &[sidecar.clone()]).is_err());
        assert_eq!(std::fs::read_to_string(&scene).unwrap(), "x");
        assert_eq!(std::fs::read_to_string(&sidecar).unwrap(), "keep");
        assert!(!d.join("run.h5").exists() && !d.join("out.h5").exists());
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_sidecar_that_is_a_directory_or_a_missing_directory_is_refused_first() {
        let d = dir("dirs");
        let h5 = d.join("run.h5");
        std::fs::write(&h5, "old").unwrap();
        std::fs::create_dir_all(d.join("run.csv")).unwrap();
        let e = check_output_paths(&h5, &[]).unwrap_err();
        assert!(e.to_string().contains("directory"), "{e}");
        assert_eq!(std::fs::read_to_string(&h5).unwrap(), "old");
        assert!(!d.join("run.xmf").exists());
        let e = check_output_paths(&d.join("missing").join("run.h5"), &[]).unwrap_err();
        assert!(e.to_string().contains("cannot be used"), "{e}");
        // A good set passes and leaves no probe behind.
        let ok = check_output_paths(&d.join("fine.h5"), &[]).unwrap();
        assert_eq!(ok.csv, d.join("fine.csv"));
        let left: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left.len(), 2, "{left:?}");
        let _ = std::fs::remove_dir_all(&d);
    }
}
