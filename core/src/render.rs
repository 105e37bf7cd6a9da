//! Rendering a [`Scene`]: device-space triangles in, a [`Framebuffer`] (and optionally a
//! per-pixel shade map) out, on the plain path or the fast path.

use crate::raster::plain::{rasterize_triangle, FragmentSink};
use crate::raster::{Attrs, ATTR_Z};
use crate::scene::Scene;
use crate::Framebuffer;

/// What a render does besides rasterizing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RenderOptions {
    /// Keep the nearest fragment (`z >= zbuf`, depth cleared to -1). Off for 1B and 1D phase 1:
    /// every fragment overwrites, the later triangle wins.
    pub depth_test: bool,
    pub background: [u8; 3],
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            depth_test: true,
            background: [0, 0, 0],
        }
    }
}

/// The depth test and the pixel write, shared by every plain-path render.
struct DepthTestSink<'a, F: FnMut(usize, &Attrs)> {
    depth: &'a mut [f64],
    width: usize,
    depth_test: bool,
    write: F,
}

impl<F: FnMut(usize, &Attrs)> FragmentSink for DepthTestSink<'_, F> {
    #[inline]
    fn fragment(&mut self, col: usize, row: usize, attrs: &Attrs) {
        let idx = row * self.width + col;
        let z = attrs[ATTR_Z];
        // The later triangle wins a tie: `>=`.
        if !self.depth_test || z >= self.depth[idx] {
            self.depth[idx] = z;
            (self.write)(idx, attrs);
        }
    }
}

/// The plain path: every triangle in input order, every fragment depth-tested and, when it
/// passes, shaded and written. The executable specification of every image.
pub fn render_plain(scene: &Scene, opts: &RenderOptions) -> Framebuffer {
    let mut fb = Framebuffer::new(scene.width, scene.height);
    fb.clear(opts.background);
    let shader = scene.shader;
    let rgb = &mut fb.rgb;
    let mut sink = DepthTestSink {
        depth: &mut fb.depth,
        width: scene.width,
        depth_test: opts.depth_test,
        write: |idx: usize, attrs: &Attrs| {
            rgb[3 * idx..3 * idx + 3].copy_from_slice(&shader.color_of(attrs));
        },
    };
    for i in 0..scene.triangles.len() {
        rasterize_triangle(&scene.triangle(i), scene.width, scene.height, &mut sink);
    }
    fb
}

/// The total shade of the visible fragment at every pixel (NaN where nothing is drawn), row 0 at
/// the bottom: the lecture's "shading value for each pixel", from the same function as the image.
pub fn render_shade_map(scene: &Scene, opts: &RenderOptions) -> Vec<f32> {
    let mut depth = vec![-1.0; scene.width * scene.height];
    let mut shade = vec![f32::NAN; scene.width * scene.height];
    let shader = scene.shader;
    let mut sink = DepthTestSink {
        depth: &mut depth,
        width: scene.width,
        depth_test: opts.depth_test,
        write: |idx: usize, attrs: &Attrs| shade[idx] = shader.shade_of(attrs) as f32,
    };
    for i in 0..scene.triangles.len() {
        rasterize_triangle(&scene.triangle(i), scene.width, scene.height, &mut sink);
    }
    shade
}

/// Which rasterizer renders.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RenderPath {
    /// One triangle at a time on one thread (the specification).
    Plain,
    /// Bands in parallel, visibility first (same bytes). `threads: 0` means all cores.
    Fast { threads: usize },
}

/// Renders on the chosen path.
pub fn render(scene: &Scene, opts: &RenderOptions, path: RenderPath) -> Framebuffer {
    match path {
        RenderPath::Plain => render_plain(scene, opts),
        RenderPath::Fast { threads } => crate::raster::fast::render_fast(scene, opts, threads),
    }
}
