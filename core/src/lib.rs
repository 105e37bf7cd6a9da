#![warn(missing_docs)]
//! meshshot: a fast, byte-exact CPU renderer for triangle meshes.
//!
//! It reproduces the CIS 441 "Project 1" software rasterizer (scanline conversion with
//! `ceil441`/`floor441`, a z-buffer where the later triangle wins a tie, Phong lighting, the
//! course's camera) pixel for pixel, and renders any VTK mesh headless, fast.
//!
//! # Layout
//! ```text
//! file -> reader (io, chosen by content from io::FORMATS) -> DataSet (dataset)
//!      -> geometry -> Mesh -> scene -> raster -> shade -> Framebuffer -> io::image
//! ```
//! What goes in and out of each module:
//! - [`io`]: a path or bytes in, [`dataset::DataSet`]s or the drawn [`Mesh`] ([`io::read_mesh`])
//!   out, the reader picked from [`io::FORMATS`] by the first bytes, then the extension; also
//!   the writers: legacy VTK ([`io::vtk_write`]), images ([`io::image`]: PNG / PNM; [`io::pfm`]).
//! - [`dataset`]: the file's content as it gives it: points, cells by VTK type, structured
//!   dimensions, point / cell / field arrays.
//! - [`geometry`]: `DataSet`s in, the drawable [`Mesh`] out (triangles, segments and points, each
//!   with its input cell); the one place that knows cell types.
//! - [`mesh`]: the [`Mesh`] type: positions, primitives, arrays, what the reader did.
//! - [`generate`]: a shape name and a size in, a procedural [`Mesh`] out.
//! - [`normals`]: positions and triangles in, one normal per point out.
//! - [`scene`]: a [`Mesh`] with a mapping or camera, a colour source and a shading setup in,
//!   device-space triangles with per-vertex attributes out.
//! - [`camera`]: a frame number in, the course's camera and its matrices out.
//! - [`math`]: `f64` vectors and 4x4 matrices in the course's operation order.
//! - [`color_map`]: a scalar in, an RGB triple in [0, 1] out.
//! - [`course`]: a project, an edition and a frame in, the options that reproduce the course's
//!   image out.
//! - [`framing`]: a mesh and a user's view choices in, scene and render options out.
//! - [`named`]: option enums in, their names (parsing and display) out.
//! - [`raster`]: device-space triangles in, fragments out ([`raster::plain`], [`raster::fast`]).
//! - [`shade`]: a normal, a light and a view direction in, the Phong shade out.
//! - [`render`]: a [`scene::Scene`] in, a [`Framebuffer`] out, on the plain or the fast path.
//! - [`framebuffer`]: RGB8 colour and `f64` depth, row 0 at the bottom.
//! - [`trace`]: a scene and a triangle range in, the image and a course-style debug log out.
//! - [`movie`]: a frame range and a per-frame scene in, frames, an animated PNG or a video out.
//! - [`diff`]: two images in, the differing pixels (count, largest difference, box, image) out.
//! - [`info`]: a [`Mesh`] in, `meshshot info`'s report out.
//! - [`bench`](mod@bench): the standard workloads in, per-stage timings and ratios to llvmpipe out.
//!
//! # Examples
//! Read a mesh from the bytes of a legacy VTK file:
//! ```
//! use meshshot_core::io::vtk::parse_vtk;
//!
//! let text = b"# vtk DataFile Version 3.0
//! one triangle
//! ASCII
//! DATASET POLYDATA
//! POINTS 3 float
//! 100 100 0
//! 300 100 0
//! 100 300 0
//! POLYGONS 1 4
//! 3 0 1 2
//! POINT_DATA 3
//! SCALARS hardyglobal float 1
//! LOOKUP_TABLE default
//! 1.5 2.5 3.5
//! ";
//! let mesh = parse_vtk(text, "triangle.vtk")?;
//! assert_eq!(mesh.triangles.len(), 1);
//! assert_eq!(mesh.triangles[0], [0, 1, 2]);
//! assert_eq!(mesh.point_array("hardyglobal").unwrap().values, [1.5, 2.5, 3.5]);
//! # Ok::<(), meshshot_core::io::ReadError>(())
//! ```
//!
//! Render it as the course's project 1D does: positions are pixel coordinates, colours come
//! from the point scalar `hardyglobal` (which must lie in [1, 6)) through the course's map.
//! ```
//! use meshshot_core::io::vtk::parse_vtk;
//! use meshshot_core::{render, scene};
//!
//! let text = b"# vtk DataFile Version 3.0
//! one triangle
//! ASCII
//! DATASET POLYDATA
//! POINTS 3 float
//! 100 100 0
//! 300 100 0
//! 100 300 0
//! POLYGONS 1 4
//! 3 0 1 2
//! POINT_DATA 3
//! SCALARS hardyglobal float 1
//! LOOKUP_TABLE default
//! 1.5 2.5 3.5
//! ";
//! let mesh = parse_vtk(text, "triangle.vtk")?;
//! let scene = scene::build_scene(&mesh, &scene::SceneOptions::course_1d())?;
//! let fb = render::render(&scene, &render::RenderOptions::default(), render::RenderPath::Plain);
//! assert_eq!((fb.width, fb.height), (1000, 1000));
//! // Rows 100..=300; row y covers columns 100..=400-y: 201 + 200 + ... + 1 pixels.
//! assert_eq!(fb.non_black(), 201 * 202 / 2);
//! // The corner (100, 100) has scalar 1.5, halfway from (71, 71, 219) at 1 to (0, 0, 91) at 2:
//! // ceil441(35.5) = 36 and 155.
//! assert_eq!(fb.get(100, 100), [36, 36, 155]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The exactness contract
//! Everything that decides a pixel is computed in `f64` in the course's operation order: no
//! `mul_add`, no reassociation. The plain path ([`raster::plain`]) is the executable
//! specification; the fast path ([`raster::fast`]) must give the same bytes at any thread count.

pub mod api;
pub mod bench;
pub mod camera;
pub mod chunked;
pub mod color_map;
pub mod composite;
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
pub mod overlay;
pub mod postprocess;
pub mod raster;
pub mod render;
pub mod scene;
pub mod shade;
pub mod storage;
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
