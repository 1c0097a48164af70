//! A rendered figure (RGB, 8 bits per channel) and its atomic PNG output.
use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// An RGB image, row-major, 3 bytes per pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

impl Image {
    /// The colour of pixel (x, y), (0, 0) at the top left.
    pub fn pixel(&self, x: u32, y: u32) -> (u8, u8, u8) {
        let k = 3 * (y as usize * self.width as usize + x as usize);
        (self.rgb[k], self.rgb[k + 1], self.rgb[k + 2])
    }

    /// The image as PNG bytes.
    pub fn encode_png(&self) -> Result<Vec<u8>> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc
                .write_header()
                .map_err(|e| Error::Draw(format!("PNG header: {e}")))?;
            w.write_image_data(&self.rgb)
                .map_err(|e| Error::Draw(format!("PNG data: {e}")))?;
        }
        Ok(out)
    }

    /// Writes the PNG to `path` atomically: to a temporary file in the same directory, which
    /// is then renamed over `path`. A failure leaves an existing file at `path` untouched.
    pub fn save_png(&self, path: &Path) -> Result<()> {
        let bytes = self.encode_png()?;
        let werr = |message: String| Error::Write {
            path: path.to_path_buf(),
            message,
        };
        let name = path
            .file_name()
            .ok_or_else(|| werr("the path has no file name".into()))?;
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        };
        if path.is_dir() {
            return Err(werr("is a directory".into()));
        }
        let tmp = dir.join(format!(
            ".{}.{}.tmp",
            name.to_string_lossy(),
            std::process::id()
        ));
        let result = (|| {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(&bytes)?;
            f.sync_all()?;
            std::fs::rename(&tmp, path)
        })();
        if let Err(e) = result {
            let _ = std::fs::remove_file(&tmp);
            return Err(werr(e.to_string()));
        }
        Ok(())
    }
}
