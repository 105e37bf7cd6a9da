//! The course-style debug trace: a [`Scene`] and a triangle range in, the image plus a text log
//! of every traced triangle's vertices, every row's intercepts and every fragment that passes the
//! depth test out (floats as `%.6f`, like the course's `printf`s).

use crate::raster::plain::{rasterize_triangle, FragmentSink};
use crate::raster::{Attrs, Intercept, ATTR_NX, ATTR_R, ATTR_SHADE, ATTR_Z};
use crate::render::RenderOptions;
use crate::scene::{PixelShader, Scene};
use crate::Framebuffer;
use std::io::Write;
use std::ops::Range;

struct TraceSink<'a> {
    fb: &'a mut Framebuffer,
    shader: PixelShader,
    depth_test: bool,
    /// Writing this triangle's lines.
    tracing: bool,
    out: &'a mut dyn Write,
    error: Option<std::io::Error>,
}

impl TraceSink<'_> {
    fn emit(&mut self, args: std::fmt::Arguments) {
        if self.error.is_none() {
            if let Err(e) = self.out.write_fmt(args) {
                self.error = Some(e);
            }
        }
    }
}

fn fmt_end(i: &Intercept) -> String {
    let a = &i.attrs;
    format!(
        "{:.6}, depth {:.6}, and color {:.6}/{:.6}/{:.6}",
        i.x,
        a[ATTR_Z],
        a[ATTR_R],
        a[ATTR_R + 1],
        a[ATTR_R + 2]
    )
}

impl FragmentSink for TraceSink<'_> {
    fn row(&mut self, row: usize, left: &Intercept, right: &Intercept) {
        if self.tracing {
            let (l, r) = (fmt_end(left), fmt_end(right));
            self.emit(format_args!(
                "Scanline {row} with left intercept at {l}, right intercept at {r}\n"
            ));
        }
    }

    fn fragment(&mut self, col: usize, row: usize, attrs: &Attrs) {
        let idx = row * self.fb.width + col;
        let z = attrs[ATTR_Z];
        if self.depth_test && z < self.fb.depth[idx] {
            return;
        }
        self.fb.depth[idx] = z;
        let c = self.shader.color_of(attrs);
        self.fb.set(col, row, c);
        if self.tracing {
            self.emit(format_args!(
                "Assigning pixel ({col}, {row}) with color {}, {}, {} and depth {z:.6}",
                c[0], c[1], c[2]
            ));
            match self.shader {
                PixelShader::Unlit => {}
                PixelShader::Interpolated => {
                    self.emit(format_args!(", shade {:.6}", attrs[ATTR_SHADE]))
                }
                PixelShader::Phong { .. } => {
                    if let Some((s, _)) = self.shader.components_of(attrs) {
                        self.emit(format_args!(
                            ", normal {:.6}/{:.6}/{:.6}, ambient {:.6}, diffuse {:.6}, specular {:.6}, shade {:.6}",
                            attrs[ATTR_NX], attrs[ATTR_NX + 1], attrs[ATTR_NX + 2],
                            s.ambient, s.diffuse, s.specular, s.total
                        ));
                    }
                }
            }
            self.emit(format_args!("\n"));
        }
    }
}

/// Renders `scene` on the plain path and writes the trace of the triangles whose mesh index is
/// in `traced` (all others are drawn silently). `Triangle N` lines give the vertices in device
/// space; with per-vertex shading each vertex's components follow.
pub fn render_traced(
    scene: &Scene,
    opts: &RenderOptions,
    traced: Range<usize>,
    out: &mut dyn Write,
) -> std::io::Result<Framebuffer> {
    let mut fb = Framebuffer::new(scene.width, scene.height);
    fb.clear(opts.background);
    let mut sink = TraceSink {
        fb: &mut fb,
        shader: scene.shader,
        depth_test: opts.depth_test,
        tracing: false,
        out,
        error: None,
    };
    for i in 0..scene.triangles.len() {
        let id = scene.source_ids[i] as usize;
        let tri = scene.triangle(i);
        sink.tracing = traced.contains(&id);
        if sink.tracing {
            let corners: Vec<String> = tri
                .iter()
                .map(|v| {
                    let a = &v.attrs;
                    format!(
                        "({:.6}, {:.6}, {:.6}) / ({:.6}, {:.6}, {:.6})",
                        v.x,
                        v.y,
                        a[ATTR_Z],
                        a[ATTR_R],
                        a[ATTR_R + 1],
                        a[ATTR_R + 2]
                    )
                })
                .collect();
            sink.emit(format_args!("Triangle {id}: {}\n", corners.join(", ")));
            if let Some(vs) = &scene.vertex_shading {
                for (k, &p) in scene.triangles[i].iter().enumerate() {
                    let s = vs[p as usize];
                    let n = &tri[k].attrs[ATTR_NX..ATTR_NX + 3];
                    sink.emit(format_args!(
                        "  Vertex {k}: normal {:.6}/{:.6}/{:.6}, L.N {:.6}, R {:.6}/{:.6}/{:.6}, R.V {:.6}, ambient {:.6}, diffuse {:.6}, specular {:.6}, shade {:.6}\n",
                        n[0], n[1], n[2], s.l_dot_n, s.reflection[0], s.reflection[1], s.reflection[2],
                        s.r_dot_v, s.ambient, s.diffuse, s.specular, s.total
                    ));
                }
            }
        }
        rasterize_triangle(&tri, scene.width, scene.height, &mut sink);
        if let Some(e) = sink.error.take() {
            return Err(e);
        }
    }
    Ok(fb)
}

/// Parses `A..B` (half-open) or a single `N` into a range of triangle indices.
pub fn parse_range(s: &str) -> Result<Range<usize>, String> {
    let bad = || format!("expected a triangle range like 0..10 or 5, got {s:?}");
    if let Some((a, b)) = s.split_once("..") {
        let a: usize = if a.is_empty() {
            0
        } else {
            a.trim().parse().map_err(|_| bad())?
        };
        let b: usize = if b.is_empty() {
            usize::MAX
        } else {
            b.trim().parse().map_err(|_| bad())?
        };
        Ok(a..b)
    } else {
        let n: usize = s.trim().parse().map_err(|_| bad())?;
        Ok(n..n + 1)
    }
}
