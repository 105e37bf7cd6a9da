//! The fast path: a [`Scene`] in, the same [`Framebuffer`] as the plain path out, faster
//! (interim: delegates to the plain path until the band-parallel renderer lands).

use crate::render::{render_plain, RenderOptions};
use crate::scene::Scene;
use crate::Framebuffer;

/// Renders `scene` with `threads` workers (0 = all cores); byte-identical to the plain path.
pub fn render_fast(scene: &Scene, opts: &RenderOptions, _threads: usize) -> Framebuffer {
    render_plain(scene, opts)
}
