//! The course-style debug traces: a [`Scene`] (or a mesh and its scene options) and a triangle
//! range in, the image plus a text log out. Three formats ([`TraceFormat`]):
//! - `Meshshot`: every traced triangle's vertices, every row's intercepts and every fragment that
//!   passes the depth test (floats as `%.6f`, like the course's `printf`s);
//! - `Course2023`: the 2023 course's own text, line for line: `refdata/2023/1d/first10.txt` for
//!   rasterization (each triangle's upper part, from `y_mid` up, first) and
//!   `2023/1f/first_ten_shading.txt` for per-vertex shading (`%f`);
//! - `Course2021`: the 2021 course's per-vertex shading text, `2021/1f/first_ten_shading.txt`
//!   (`%g` numbers and a `shading = (0, 0, 0)` line per triangle).

use crate::math::{normalize, sub, Vec3};
use crate::mesh::Mesh;
use crate::raster::plain::{rasterize_triangle, sort_by_y, FragmentSink};
use crate::raster::{Attrs, Intercept, ATTR_NX, ATTR_R, ATTR_SHADE, ATTR_Z};
use crate::render::RenderOptions;
use crate::scene::{LightDirection, PixelShader, Projection, Scene, SceneOptions, ViewDirection};
use crate::shade::shade;
use crate::{ceil441, floor441, Framebuffer};
use std::io::Write;
use std::ops::Range;

/// Which text a trace is written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TraceFormat {
    /// meshshot's own: rows and the fragments that pass the depth test, per-vertex shading.
    #[default]
    Meshshot,
    /// The 2023 course's `printf`s (`%f`): rasterization (1D, camera-only 1E) and per-vertex
    /// shading (1F).
    Course2023,
    /// The 2021 course's per-vertex shading `printf`s (`%g`), 1F only.
    Course2021,
}

crate::named::named_enum!(TraceFormat, "trace format", {
    Meshshot => "meshshot",
    Course2023 => "2023",
    Course2021 => "2021",
});

/// Errors writing a trace.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    /// The chosen trace format has no form for the trace asked for.
    #[error("the {format} trace format has no {what} (the course printed none)")]
    Unsupported {
        /// The trace format's name (`meshshot`, `2021`, ...).
        format: &'static str,
        /// The kind of trace it lacks.
        what: &'static str,
    },
    /// Writing trace lines to the output failed.
    #[error("writing the trace")]
    Io(#[from] std::io::Error),
}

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
            sink.emit(format_args!("Triangle {id}: {}\n", corners_text(&tri)));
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

/// C's `%g` (6 significant digits, trailing zeros dropped, exponent form below 1e-4 and from
/// 1e6 on), as the 2021 course printed its numbers.
pub fn format_g(v: f64) -> String {
    if v == 0.0 {
        return if v.is_sign_negative() { "-0" } else { "0" }.into();
    }
    if !v.is_finite() {
        return if v.is_nan() {
            "nan".into()
        } else if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        };
    }
    // The decimal exponent after rounding to 6 significant digits decides the style.
    let sci = format!("{v:.5e}");
    let (mantissa, exp) = sci.split_once('e').expect("an exponent");
    let exp: i32 = exp.parse().expect("a decimal exponent");
    let strip = |s: &str| -> String {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s.to_string()
        }
    };
    if (-4..6).contains(&exp) {
        strip(&format!("{v:.*}", (5 - exp) as usize))
    } else {
        let sign = if exp < 0 { '-' } else { '+' };
        format!("{}e{sign}{:02}", strip(mantissa), exp.abs())
    }
}

/// A number as the format prints it: `%f` (2023) or `%g` (2021).
fn num(format: TraceFormat, v: f64) -> String {
    match format {
        TraceFormat::Course2021 => format_g(v),
        _ => format!("{v:.6}"),
    }
}

/// The per-vertex shading trace of 1F (the 2019-2023 editions' Gouraud shading), in the
/// course's text: the light, then for each traced triangle of the mesh its corners (world
/// space) and colours, and each corner's view direction, normal, `L.N`, diffuse, `R`, `R.V`,
/// specular and total. `scene` is the scene built from `mesh` with `opts` (its colours and
/// normals are the ones printed).
pub fn write_vertex_shading_trace(
    mesh: &Mesh,
    opts: &SceneOptions,
    scene: &Scene,
    traced: Range<usize>,
    format: TraceFormat,
    out: &mut dyn Write,
) -> Result<(), TraceError> {
    if format == TraceFormat::Meshshot {
        return Err(TraceError::Unsupported {
            format: "meshshot",
            what: "separate shading trace (its shading lines come with the rasterization)",
        });
    }
    let eye = match opts.projection {
        Projection::Camera(c) => Some((c.position, normalize(sub(c.position, c.focus)))),
        _ => None,
    };
    let toward_eye = eye.map_or([0.0, 0.0, 1.0], |e| e.1);
    let light = match opts.light {
        LightDirection::Fixed => opts.lighting.light_dir,
        LightDirection::FromCamera => toward_eye,
        // The course's traces have one light.
        LightDirection::ThreePoint => {
            return Err(TraceError::Unsupported {
                format: crate::named::Named::name(format),
                what: "shading trace of three-point lighting (the course's traces have one light)",
            })
        }
    };
    let view_of = |p: Vec3| match (opts.view, eye) {
        (ViewDirection::TowardEye, Some((o, _))) => normalize(sub(o, p)),
        (ViewDirection::TowardEye, None) => toward_eye,
        (ViewDirection::Constant(v), _) => v,
    };
    let n = |v: f64| num(format, v);
    let v3 = |v: &[f64]| format!("{}, {}, {}", n(v[0]), n(v[1]), n(v[2]));
    writeln!(
        out,
        "Calling GetLighting and got a light direction of {}",
        v3(&light)
    )?;
    let end = traced.end.min(mesh.triangles.len());
    for t in traced.start.min(end)..end {
        writeln!(out, "Working on triangle {t}")?;
        let corners = mesh.triangles[t].map(|p| p as usize);
        for &p in &corners {
            let c = &scene.points[p].attrs[ATTR_R..ATTR_R + 3];
            writeln!(
                out,
                "\t({}), color = ({},{},{})",
                v3(&mesh.positions.get(p)),
                n(c[0]),
                n(c[1]),
                n(c[2])
            )?;
        }
        if format == TraceFormat::Course2021 {
            // The course printed its triangle's shading array before filling it in.
            writeln!(out, "\tshading = (0, 0, 0)")?;
        }
        for (k, &p) in corners.iter().enumerate() {
            let pos = mesh.positions.get(p);
            let a = &scene.points[p].attrs;
            let normal = [a[ATTR_NX], a[ATTR_NX + 1], a[ATTR_NX + 2]];
            let view = view_of(pos);
            let s = shade(&opts.lighting, normal, light, view);
            writeln!(out, " Working on vertex {k}")?;
            writeln!(out, "\t\tView dir for pt {} is {}", v3(&pos), v3(&view))?;
            writeln!(out, "\t\tNormal is {}", v3(&normal))?;
            writeln!(out, "\t\tLdotN is {}", n(s.l_dot_n))?;
            writeln!(out, "\tDiffuse is {}", n(s.diffuse))?;
            writeln!(out, "\t\tReflection vector R is {}", v3(&s.reflection))?;
            writeln!(out, "\t\tRdotV is {}", n(s.r_dot_v))?;
            writeln!(out, "\tSpecular component is {}", n(s.specular))?;
            writeln!(out, "\tTotal value for vertex is {}", n(s.total))?;
        }
    }
    Ok(())
}

/// One traced triangle's rows, kept until the triangle is done so that they can be printed in
/// the course's order.
struct CourseRows<'a> {
    fb: &'a mut Framebuffer,
    shader: PixelShader,
    depth_test: bool,
    tracing: bool,
    /// (row, its lines).
    rows: Vec<(usize, String)>,
}

impl FragmentSink for CourseRows<'_> {
    fn row(&mut self, row: usize, left: &Intercept, right: &Intercept) {
        if self.tracing {
            let end = |i: &Intercept| {
                let a = &i.attrs;
                format!(
                    "{:.6} (Z: {:.6}, RGB = {:.6}/{:.6}/{:.6})",
                    i.x,
                    a[ATTR_Z],
                    a[ATTR_R],
                    a[ATTR_R + 1],
                    a[ATTR_R + 2]
                )
            };
            self.rows.push((
                row,
                format!(
                    "\tRasterizing along row {row} with left end = {} and right end = {}\n",
                    end(left),
                    end(right)
                ),
            ));
        }
    }

    fn fragment(&mut self, col: usize, row: usize, attrs: &Attrs) {
        if self.tracing {
            if let Some((_, text)) = self.rows.last_mut() {
                use std::fmt::Write as _;
                let _ = writeln!(
                    text,
                    "\t\tGot fragment r = {row}, c = {col}, z = {:.6}, color = {:.6}/{:.6}/{:.6}",
                    attrs[ATTR_Z],
                    attrs[ATTR_R],
                    attrs[ATTR_R + 1],
                    attrs[ATTR_R + 2]
                );
            }
        }
        let idx = row * self.fb.width + col;
        let z = attrs[ATTR_Z];
        if self.depth_test && z < self.fb.depth[idx] {
            return;
        }
        self.fb.depth[idx] = z;
        let c = self.shader.color_of(attrs);
        self.fb.set(col, row, c);
    }
}

/// Renders `scene` on the plain path, tracing the triangles whose mesh index is in `traced` in
/// the chosen format. `Meshshot` is [`render_traced`]; `Course2023` is the 2023 course's
/// rasterization text (unshaded scenes: the course traced 1D so); `Course2021` has no
/// rasterization text.
pub fn render_traced_as(
    scene: &Scene,
    opts: &RenderOptions,
    traced: Range<usize>,
    format: TraceFormat,
    out: &mut dyn Write,
) -> Result<Framebuffer, TraceError> {
    match format {
        TraceFormat::Meshshot => Ok(render_traced(scene, opts, traced, out)?),
        TraceFormat::Course2021 => Err(TraceError::Unsupported {
            format: "2021",
            what: "rasterization trace (only 1F's per-vertex shading)",
        }),
        TraceFormat::Course2023 => render_traced_2023(scene, opts, traced, out),
    }
}

/// The 2023 course's rasterization trace: per triangle its corners, then each part of the
/// triangle split at `y_mid` (the upper part first) with its row range, every row's ends and
/// every fragment (before the depth test).
fn render_traced_2023(
    scene: &Scene,
    opts: &RenderOptions,
    traced: Range<usize>,
    out: &mut dyn Write,
) -> Result<Framebuffer, TraceError> {
    let mut fb = Framebuffer::try_new(scene.width, scene.height).map_err(|bytes| {
        std::io::Error::other(format!("cannot allocate the {bytes}-byte image"))
    })?;
    fb.clear(opts.background);
    let mut sink = CourseRows {
        fb: &mut fb,
        shader: scene.shader,
        depth_test: opts.depth_test,
        tracing: false,
        rows: Vec::new(),
    };
    for i in 0..scene.triangles.len() {
        let id = scene.source_ids[i] as usize;
        let tri = scene.triangle(i);
        sink.tracing = traced.contains(&id);
        sink.rows.clear();
        rasterize_triangle(&tri, scene.width, scene.height, &mut sink);
        if !sink.tracing {
            continue;
        }
        writeln!(out, "Working on triangle {id}")?;
        writeln!(out, "Triangle: {}", corners_text(&tri))?;
        if !tri.iter().all(|v| v.is_finite()) {
            continue;
        }
        // The parts: from y_mid up (first), then below y_mid; a part without height is none.
        let [lo, mid, hi] = sort_by_y(&tri);
        let rows_of = |a: f64, b: f64| {
            let first = ceil441(a).max(0.0);
            let last = floor441(b).min(scene.height as f64 - 1.0);
            (first, last)
        };
        // Every row goes to one part: from ceil441(y_mid) up to the upper one, unless a part
        // has no height (then the other has them all).
        let split = ceil441(mid.y);
        let (upper_has, lower_has) = (hi.y != mid.y, mid.y != lo.y);
        for (bottom, top, upper) in [(mid.y, hi.y, true), (lo.y, mid.y, false)] {
            if top == bottom {
                continue;
            }
            let (first, last) = rows_of(bottom, top);
            writeln!(out, "Scanlines go from {first} to {last}")?;
            for (row, text) in &sink.rows {
                let in_upper = (*row as f64 >= split && upper_has) || !lower_has;
                if in_upper == upper {
                    out.write_all(text.as_bytes())?;
                }
            }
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

/// A triangle's corners as the trace prints them: `(x, y, z) / (r, g, b)`, 6 decimals, `, `-joined.
fn corners_text(tri: &[crate::raster::RasterVertex; 3]) -> String {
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
    corners.join(", ")
}
