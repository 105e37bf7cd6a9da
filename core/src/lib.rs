#![warn(missing_docs)]
//! meshshot: a fast, byte-exact CPU renderer for triangle meshes.
//!
//! It reproduces the CIS 441 "Project 1" software rasterizer (scanline conversion with
//! `ceil441`/`floor441`, a z-buffer where the later triangle wins a tie, Phong lighting, the
//! course's camera) pixel for pixel, and renders any VTK mesh headless, fast.
//!
//! # The pipeline
//! `io` (file -> [`Mesh`]) -> [`scene`] (Mesh + mapping or camera + colour map -> device-space
//! triangles) -> [`raster`] (exact spans, depth test) -> [`shade`] (Phong) -> [`Framebuffer`]
//! -> `io::image` (PNG / PNM).
//!
//! # The exactness contract
//! Everything that decides a pixel is computed in `f64` in the course's operation order: no
//! `mul_add`, no reassociation. The plain path ([`raster::plain`]) is the executable
//! specification; the fast path ([`raster::fast`]) must give the same bytes at any thread count.

pub mod bench;
pub mod camera;
pub mod color_map;
pub mod course;
pub mod dataset;
pub mod diff;
pub mod framebuffer;
pub mod framing;
pub mod generate;
pub mod geometry;
pub mod info;
pub mod io;
pub mod math;
pub mod mesh;
pub mod movie;
pub mod named;
pub mod normals;
pub mod raster;
pub mod render;
pub mod scene;
pub mod shade;
pub mod text;
pub mod trace;

pub use framebuffer::Framebuffer;
pub use mesh::Mesh;

/// The course's rounding up: `ceil(f - 1e-5)`.
#[inline]
pub fn ceil441(f: f64) -> f64 {
    (f - 0.00001).ceil()
}

/// The course's rounding down: `floor(f + 1e-5)`.
#[inline]
pub fn floor441(f: f64) -> f64 {
    (f + 0.00001).floor()
}
