//! An RGB image in memory and its PNG file.

use std::path::Path;

use plotters::backend::DrawingBackend;
use plotters::prelude::BitMapBackend;

use crate::error::{Error, Result};

/// 8-bit RGB pixels, row-major, 3 bytes per pixel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

impl Image {
    /// A `width × height` image filled with `rgb`.
    pub fn filled(width: u32, height: u32, rgb: [u8; 3]) -> Image {
        Image {
            width,
            height,
            rgb: rgb.repeat(width as usize * height as usize),
        }
    }

    /// The pixel at (x, y); `None` outside the image.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 3]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = 3 * (y as usize * self.width as usize + x as usize);
        Some([self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]])
    }

    /// Copies `src` with its top-left corner at (x, y) (clipped).
    pub fn blit(&mut self, src: &Image, x: u32, y: u32) {
        for sy in 0..src.height {
            let ty = y + sy;
            if ty >= self.height {
                break;
            }
            let w = src.width.min(self.width.saturating_sub(x)) as usize;
            let s = 3 * (sy as usize * src.width as usize);
            let t = 3 * (ty as usize * self.width as usize + x as usize);
            self.rgb[t..t + 3 * w].copy_from_slice(&src.rgb[s..s + 3 * w]);
        }
    }

    /// Writes a PNG atomically (temporary file in the same directory, then rename).
    pub fn write_png(&self, path: &Path) -> Result<()> {
        let name = path
            .file_name()
            .ok_or_else(|| Error::arg(path.display().to_string(), "not a file path"))?;
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create directory", e))?;
        // The encoder picks the format from the extension, so the temporary name ends in .png.
        let tmp = dir.join(format!(
            ".{}.tmp.{}.png",
            name.to_string_lossy(),
            std::process::id()
        ));
        let res = (|| {
            let mut b = BitMapBackend::new(&tmp, (self.width, self.height));
            b.blit_bitmap((0, 0), (self.width, self.height), &self.rgb)
                .map_err(|e| {
                    Error::arg(
                        path.display().to_string(),
                        format!("cannot encode PNG: {e}"),
                    )
                })?;
            b.present().map_err(|e| {
                Error::arg(path.display().to_string(), format!("cannot write PNG: {e}"))
            })?;
            drop(b);
            std::fs::rename(&tmp, path).map_err(|e| Error::io(path, "rename into place", e))
        })();
        if res.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        res
    }
}
