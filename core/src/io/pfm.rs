//! PFM (portable float map) output: one f32 per pixel in, a greyscale `Pf` file out.

use crate::io::atomic::write_atomic;
use crate::io::image::ImageError;
use std::path::Path;

/// Writes a greyscale PFM atomically. `values` has row 0 at the bottom, which is PFM's own row
/// order; the negative scale in the header marks little-endian data. Errors name the file.
pub fn write_pfm(
    path: &Path,
    width: usize,
    height: usize,
    values: &[f32],
) -> Result<(), ImageError> {
    assert_eq!(values.len(), width * height, "one value per pixel");
    let result = write_atomic(path, |w| {
        write!(w, "Pf\n{width} {height}\n-1.0\n")?;
        let mut bytes = Vec::with_capacity(values.len() * 4);
        for v in values {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        w.write_all(&bytes)
    });
    result.map_err(|source| ImageError::Io {
        file: path.display().to_string(),
        source,
    })
}

/// Reads a greyscale little-endian PFM written by [`write_pfm`]: (width, height, values).
pub fn read_pfm(bytes: &[u8]) -> Option<(usize, usize, Vec<f32>)> {
    let mut lines = bytes.splitn(4, |&b| b == b'\n');
    if lines.next()? != b"Pf" {
        return None;
    }
    let dims = std::str::from_utf8(lines.next()?).ok()?;
    let mut it = dims.split_whitespace();
    let w: usize = it.next()?.parse().ok()?;
    let h: usize = it.next()?.parse().ok()?;
    let scale: f64 = std::str::from_utf8(lines.next()?)
        .ok()?
        .trim()
        .parse()
        .ok()?;
    if scale >= 0.0 {
        return None;
    }
    let data = lines.next()?;
    if data.len() != w.checked_mul(h)?.checked_mul(4)? {
        return None;
    }
    let values = data
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    Some((w, h, values))
}
