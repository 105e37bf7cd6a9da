//! Rendering a scene: device-space triangles ([`DeviceScene`], which a
//! [`crate::scene::Scene`] derefs to) and [`RenderOptions`] in, a [`Framebuffer`] (or a
//! per-pixel shade map) out, on the plain path or the fast path.
//!
//! For one image, [`render`] is enough. To render many, make one [`Renderer`] and keep it: it
//! owns the fast path's thread pool and memory pools, which a temporary one builds afresh.

pub use crate::raster::fast::{FastStats, Renderer, RendererConfig, RendererError, Simd};
pub use crate::raster::plain::{render_plain, render_shade_map};
pub use crate::raster::{DeviceScene, RenderOptions};
use crate::Framebuffer;

/// Which rasterizer renders.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RenderPath {
    /// One triangle at a time on one thread (the specification).
    Plain,
    /// Bands in parallel, visibility first (same bytes). `threads: 0` means all cores.
    Fast {
        /// Worker threads (0: the current rayon pool, 1: the calling thread only).
        threads: usize,
    },
}

/// Renders on the chosen path; the fast path through a temporary [`Renderer`].
///
/// A thread count equal to the current rayon pool's renders in that pool (no threads are
/// started); when a pool of the asked size cannot be started, the calling thread renders alone
/// (the bytes are the same at any thread count).
pub fn render(scene: &DeviceScene, opts: &RenderOptions, path: RenderPath) -> Framebuffer {
    match path {
        RenderPath::Plain => render_plain(scene, opts),
        RenderPath::Fast { threads } => renderer_for(threads).render_new(scene, opts),
    }
}

/// The fast path's renderer with `threads` workers, as [`render`] makes it: a count equal to
/// the current rayon pool's renders in that pool, and when a pool of the asked size cannot be
/// started the calling thread renders alone (the same bytes).
pub fn renderer_for(threads: usize) -> Renderer {
    let threads = if threads == rayon::current_num_threads() {
        0
    } else {
        threads
    };
    let config = RendererConfig {
        threads,
        ..RendererConfig::default()
    };
    Renderer::new(config).unwrap_or_else(|_| Renderer::single_threaded(config.simd))
}
