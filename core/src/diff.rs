//! Exact image comparison: two decoded RGB8 images in, the count of differing pixels, the largest
//! channel difference, their bounding box and a diff image out.

use crate::io::image::RgbImage;

/// How two images differ.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DiffReport {
    /// Width in pixels of both images (they must be the same size).
    pub width: usize,
    /// Height in pixels of both images.
    pub height: usize,
    /// Pixels compared (width x height).
    pub compared: usize,
    /// Pixels where any channel differs.
    pub differing: usize,
    /// Largest absolute difference of one channel.
    pub max_channel_diff: u8,
    /// Where that largest difference is (column, row from the top).
    pub max_at: Option<(usize, usize)>,
    /// Bounding box of the differing pixels: (min col, min row, max col, max row), rows from the top.
    pub bbox: Option<(usize, usize, usize, usize)>,
}

impl DiffReport {
    /// True when no pixel differs: the images are byte-for-byte equal.
    pub fn identical(&self) -> bool {
        self.differing == 0
    }
}

impl std::fmt::Display for DiffReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} of {} pixels differ ({}x{}); largest channel difference {}",
            self.differing, self.compared, self.width, self.height, self.max_channel_diff
        )?;
        if let Some((c, r)) = self.max_at {
            write!(f, " at ({c}, {r})")?;
        }
        if let Some((x0, y0, x1, y1)) = self.bbox {
            write!(f, "; differing pixels within columns {x0}..={x1}, rows {y0}..={y1} (rows from the top)")?;
        }
        Ok(())
    }
}

/// Errors comparing images of different sizes.
#[derive(Debug, thiserror::Error)]
#[error("the images have different sizes: {0}x{1} and {2}x{3}")]
pub struct SizeMismatch(pub usize, pub usize, pub usize, pub usize);

/// Compares `a` and `b` pixel by pixel.
pub fn diff_images(a: &RgbImage, b: &RgbImage) -> Result<DiffReport, SizeMismatch> {
    if a.width != b.width || a.height != b.height {
        return Err(SizeMismatch(a.width, a.height, b.width, b.height));
    }
    let mut report = DiffReport {
        width: a.width,
        height: a.height,
        compared: a.width * a.height,
        differing: 0,
        max_channel_diff: 0,
        max_at: None,
        bbox: None,
    };
    for (i, (pa, pb)) in a.rgb.chunks_exact(3).zip(b.rgb.chunks_exact(3)).enumerate() {
        if pa == pb {
            continue;
        }
        let (col, row) = (i % a.width, i / a.width);
        report.differing += 1;
        let d = (0..3).map(|k| pa[k].abs_diff(pb[k])).max().unwrap_or(0);
        if d > report.max_channel_diff {
            report.max_channel_diff = d;
            report.max_at = Some((col, row));
        }
        report.bbox = Some(match report.bbox {
            None => (col, row, col, row),
            Some((x0, y0, x1, y1)) => (x0.min(col), y0.min(row), x1.max(col), y1.max(row)),
        });
    }
    Ok(report)
}

/// A picture of the differences: identical pixels as a dim grey copy of `a`, differing ones in
/// red, brighter for larger differences.
pub fn diff_image(a: &RgbImage, b: &RgbImage) -> RgbImage {
    let mut rgb = Vec::with_capacity(a.rgb.len());
    for (pa, pb) in a.rgb.chunks_exact(3).zip(b.rgb.chunks_exact(3)) {
        if pa == pb {
            let g = ((pa[0] as u32 + pa[1] as u32 + pa[2] as u32) / 12) as u8;
            rgb.extend_from_slice(&[g, g, g]);
        } else {
            let d = (0..3).map(|k| pa[k].abs_diff(pb[k])).max().unwrap_or(0);
            rgb.extend_from_slice(&[128u8.saturating_add(d / 2).max(160), 0, 0]);
        }
    }
    RgbImage {
        width: a.width,
        height: a.height,
        rgb,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_locates_differences() {
        let a = RgbImage {
            width: 3,
            height: 2,
            rgb: vec![0; 18],
        };
        let mut b = a.clone();
        b.rgb[3 * 4 + 1] = 7; // (1, 1)
        b.rgb[3 * 2] = 2; // (2, 0)
        let r = diff_images(&a, &b).unwrap();
        assert_eq!(r.differing, 2);
        assert_eq!(r.max_channel_diff, 7);
        assert_eq!(r.max_at, Some((1, 1)));
        assert_eq!(r.bbox, Some((1, 0, 2, 1)));
        assert!(diff_images(&a, &a).unwrap().identical());
        assert!(diff_images(
            &a,
            &RgbImage {
                width: 2,
                height: 3,
                rgb: vec![0; 18]
            }
        )
        .is_err());
    }
}
