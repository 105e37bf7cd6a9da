//! Finishing a render: the rendered (possibly supersampled) [`Framebuffer`] in, the picture's
//! RGB or RGBA bytes (top row first, box-filtered down by the supersampling factor) out.
//!
//! The rules, exact in integers:
//! - **Coverage**: a rendered pixel is covered when some fragment landed on it, i.e. its depth
//!   left the cleared value -1. Its alpha sample is 255, else 0.
//! - **Supersampling** `N`: output pixel `(c, r)` takes the `N x N` rendered pixels
//!   `(N c + i, N r + j)`, and each output byte (R, G, B and, when transparent, A) is
//!   `(sum of its N² samples + N² / 2) / N²` in integer division. `N = 1` copies.
//! - **Transparency**: the RGB bytes are the opaque image's (uncovered pixels keep the
//!   background colour) and A is the filtered coverage.

use crate::Framebuffer;
use rayon::prelude::*;

/// A finished picture: `channels` (3: RGB, 4: RGBA) bytes per pixel, row 0 at the top.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Picture {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// 3 (RGB) or 4 (RGBA).
    pub channels: usize,
    /// The bytes, row by row from the top.
    pub pixels: Vec<u8>,
}

impl Picture {
    /// The picture as rows to encode (top row first).
    pub fn rows(&self) -> crate::io::image::PngRows<'_> {
        crate::io::image::PngRows {
            width: self.width,
            height: self.height,
            channels: self.channels,
            pixels: &self.pixels,
            order: crate::io::image::RowOrder::TopFirst,
        }
    }

    /// The bytes of pixel `(col, row)` (row 0 at the top).
    pub fn pixel(&self, col: usize, row: usize) -> &[u8] {
        let i = self.channels * (row * self.width + col);
        &self.pixels[i..i + self.channels]
    }
}

/// The picture of a framebuffer rendered at `ssaa` times the picture's size (see the module's
/// rules); `transparent` adds the alpha channel. The framebuffer's sides must be multiples of
/// `ssaa` (>= 1); leftover rows or columns are ignored.
pub fn finish(fb: &Framebuffer, ssaa: usize, transparent: bool) -> Picture {
    let n = ssaa.max(1);
    let (w, h) = (fb.width / n, fb.height / n);
    if n == 1 && !transparent {
        // One sample a pixel and no alpha: the rows top first, nothing to average.
        return Picture {
            width: w,
            height: h,
            channels: 3,
            pixels: crate::io::image::flip_rows(&fb.rgb, w, h),
        };
    }
    let channels = if transparent { 4 } else { 3 };
    let mut pixels = vec![0u8; w * h * channels];
    let samples = (n * n) as u32;
    let half = samples / 2;
    let row_bytes = w * channels;
    if row_bytes == 0 {
        return Picture {
            width: w,
            height: h,
            channels,
            pixels,
        };
    }
    pixels
        .par_chunks_mut(row_bytes)
        .enumerate()
        .for_each(|(top_row, out)| {
            // Picture row `top_row` from the top is rendered rows n·(h-1-top_row) .. + n.
            let base_row = n * (h - 1 - top_row);
            for col in 0..w {
                let mut sum = [0u32; 4];
                for j in 0..n {
                    let row = base_row + j;
                    for i in 0..n {
                        let k = row * fb.width + n * col + i;
                        let px = &fb.rgb[3 * k..3 * k + 3];
                        sum[0] += px[0] as u32;
                        sum[1] += px[1] as u32;
                        sum[2] += px[2] as u32;
                        sum[3] += if fb.depth[k] != -1.0 { 255 } else { 0 };
                    }
                }
                let o = &mut out[col * channels..(col + 1) * channels];
                for (c, byte) in o.iter_mut().enumerate() {
                    *byte = ((sum[c] + half) / samples) as u8;
                }
            }
        });
    Picture {
        width: w,
        height: h,
        channels,
        pixels,
    }
}
