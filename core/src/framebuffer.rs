//! Framebuffer: RGB8 colour and f64 depth, row 0 at the bottom of the picture (SPEC §1).

/// Colour and depth of one image. `rgb[3 * (row * width + col)..][..3]`; row 0 is the bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct Framebuffer {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// RGB bytes, row by row from the bottom.
    pub rgb: Vec<u8>,
    /// Depth per pixel (-1 where nothing is drawn).
    pub depth: Vec<f64>,
}

impl Framebuffer {
    /// A black image with every depth at -1 (the course's far value).
    pub fn new(width: usize, height: usize) -> Framebuffer {
        Framebuffer {
            width,
            height,
            rgb: vec![0; width * height * 3],
            depth: vec![-1.0; width * height],
        }
    }

    /// Fills the colour with `bg` and resets depth to -1.
    pub fn clear(&mut self, bg: [u8; 3]) {
        for px in self.rgb.chunks_exact_mut(3) {
            px.copy_from_slice(&bg);
        }
        self.depth.fill(-1.0);
    }

    /// Sets pixel `(col, row)`'s colour.
    #[inline]
    pub fn set(&mut self, col: usize, row: usize, c: [u8; 3]) {
        let i = 3 * (row * self.width + col);
        self.rgb[i..i + 3].copy_from_slice(&c);
    }

    /// Pixel `(col, row)`'s colour.
    #[inline]
    pub fn get(&self, col: usize, row: usize) -> [u8; 3] {
        let i = 3 * (row * self.width + col);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// Number of pixels that are not pure black.
    pub fn non_black(&self) -> usize {
        self.rgb.chunks_exact(3).filter(|p| p != &[0, 0, 0]).count()
    }
}

impl Framebuffer {
    /// Bytes of one pixel: RGB8 colour and an f64 depth.
    pub const BYTES_PER_PIXEL: usize = 3 + 8;

    /// Like [`Framebuffer::new`], but a failed allocation is an error, not an abort: `Err` holds
    /// the bytes asked for (`width * height * 11`).
    pub fn try_new(width: usize, height: usize) -> Result<Framebuffer, usize> {
        let pixels = width.checked_mul(height).ok_or(usize::MAX)?;
        let bytes = pixels
            .checked_mul(Self::BYTES_PER_PIXEL)
            .ok_or(usize::MAX)?;
        let (mut rgb, mut depth) = (Vec::new(), Vec::new());
        rgb.try_reserve_exact(pixels * 3).map_err(|_| bytes)?;
        depth.try_reserve_exact(pixels).map_err(|_| bytes)?;
        rgb.resize(pixels * 3, 0);
        depth.resize(pixels, -1.0);
        Ok(Framebuffer {
            width,
            height,
            rgb,
            depth,
        })
    }
}
