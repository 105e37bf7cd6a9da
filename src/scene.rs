//! Scene: a [`Mesh`] plus a mapping or camera, a colour source and a shading setup in;
//! device-space triangles with per-vertex colour, normal and shade, ready to rasterize, out.
//!
//! This is the only place where "which course project" matters.

use crate::camera::{to_device, Camera};
use crate::color_map::{ColorMap, Lookup};
use crate::math::{normalize, scale, sub, Mat4, Vec3};
use crate::mesh::{ArrayKind, Mesh};
use crate::raster::{Attrs, RasterVertex, ATTR_NX, ATTR_R, ATTR_SHADE, ATTR_Z, N_ATTRS};
use crate::shade::{shade, LightingParameters, ShadeComponents, ShadeTerm};

/// How world positions become pixel coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// Positions are already pixel coordinates (1B, 1C, 1D).
    Identity,
    /// The 1E (2016) fixed mapping: `X = (x+10)*50`, `Y = (y+10)*50`, `Z = (z-10)*0.05`.
    Course1E,
    /// A perspective camera; triangles with a corner at or behind the eye are dropped.
    Camera(Camera),
}

/// Where each vertex's colour comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum ColorSource {
    /// A one-component point scalar through a colour map. `name: None` takes the first scalar.
    Scalar {
        name: Option<String>,
        map: ColorMap,
        /// Course mode: cast the scalar to `f32` first and treat a value outside the map's range
        /// as an error naming the point.
        course: bool,
    },
    /// A point array of colours in [0, 1] (3 or 4 components; the 4th is ignored). Byte-typed
    /// arrays (`unsigned_char`) are divided by 255.
    PointColors { name: String },
    /// One colour for every vertex.
    Constant([f64; 3]),
}

/// How shade is computed and where.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum ShadingMode {
    /// Colour only (1D, camera-only 1E).
    #[default]
    None,
    /// One shade per triangle, from its face normal `(C-A) x (B-A)`.
    Flat,
    /// Per vertex, shade interpolated separately from colour (Gouraud).
    Gouraud,
    /// Per pixel: normals interpolated like colours, Phong at every covered pixel.
    Phong,
}

/// The view direction used in the specular term.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ViewDirection {
    /// The same V everywhere (2016 editions: (0,0,-1) in 1E, the look direction in 1F).
    Constant(Vec3),
    /// `V = norm(O - P)` per vertex (2019 and 2021 1F); with per-pixel shading the constant
    /// `norm(O - F)` is used instead.
    TowardEye,
}

/// The light direction `L` of the formulas.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightDirection {
    /// `LightingParameters::light_dir`.
    Fixed,
    /// `L = norm(O - F)`, recomputed for each camera (2021 edition; a headlight).
    FromCamera,
}

/// Everything that turns a mesh into a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneOptions {
    pub width: usize,
    pub height: usize,
    pub projection: Projection,
    pub colors: ColorSource,
    /// Every triangle takes the colour of its first vertex (1C, 1D phases 1 and 2).
    pub flat_color: bool,
    pub shading: ShadingMode,
    pub lighting: LightingParameters,
    pub light: LightDirection,
    pub view: ViewDirection,
    /// Which term the image shows (full shade or one component).
    pub term: ShadeTerm,
    /// Renormalise interpolated normals per pixel (not the course's way; better for coarse meshes).
    pub renormalize: bool,
    /// Keep each point's shading components (for traces).
    pub keep_vertex_shading: bool,
}

impl SceneOptions {
    /// Unshaded colours through the course's colour map in pixel space (the 1D setup).
    pub fn course_1d() -> SceneOptions {
        SceneOptions {
            width: 1000,
            height: 1000,
            projection: Projection::Identity,
            colors: ColorSource::Scalar {
                name: Some("hardyglobal".into()),
                map: ColorMap::course(),
                course: true,
            },
            flat_color: false,
            shading: ShadingMode::None,
            lighting: LightingParameters::default(),
            light: LightDirection::Fixed,
            view: ViewDirection::Constant([0.0, 0.0, -1.0]),
            term: ShadeTerm::Total,
            renormalize: false,
            keep_vertex_shading: false,
        }
    }
}

/// How each pixel's colour is computed from its interpolated attributes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PixelShader {
    /// `ceil441(255 c)`.
    Unlit,
    /// `ceil441(255 min(1, c * shade))` with the interpolated per-vertex (or per-face) shade.
    Interpolated,
    /// Phong at the pixel from the interpolated normal, then as `Interpolated`.
    Phong {
        params: LightingParameters,
        light: Vec3,
        view: Vec3,
        term: ShadeTerm,
        renormalize: bool,
    },
}

impl PixelShader {
    /// The shade of a fragment (1 when unlit): the value the pixel's colour is multiplied by.
    #[inline]
    pub fn shade_of(&self, attrs: &Attrs) -> f64 {
        match self {
            PixelShader::Unlit => 1.0,
            PixelShader::Interpolated => attrs[ATTR_SHADE],
            PixelShader::Phong { .. } => self.components_of(attrs).map_or(1.0, |(c, t)| c.term(t)),
        }
    }

    /// Phong's components at a fragment (`None` unless per-pixel shading).
    #[inline]
    pub fn components_of(&self, attrs: &Attrs) -> Option<(ShadeComponents, ShadeTerm)> {
        match self {
            PixelShader::Phong {
                params,
                light,
                view,
                term,
                renormalize,
            } => {
                let mut n = [attrs[ATTR_NX], attrs[ATTR_NX + 1], attrs[ATTR_NX + 2]];
                if *renormalize {
                    n = normalize(n);
                }
                Some((shade(params, n, *light, *view), *term))
            }
            _ => None,
        }
    }

    /// The pixel's bytes.
    #[inline]
    pub fn color_of(&self, attrs: &Attrs) -> [u8; 3] {
        use crate::shade::{color_byte, shaded_byte};
        let c = [attrs[ATTR_R], attrs[ATTR_R + 1], attrs[ATTR_R + 2]];
        match self {
            PixelShader::Unlit => [color_byte(c[0]), color_byte(c[1]), color_byte(c[2])],
            _ => {
                let s = self.shade_of(attrs);
                [
                    shaded_byte(c[0], s),
                    shaded_byte(c[1], s),
                    shaded_byte(c[2], s),
                ]
            }
        }
    }
}

/// What building the scene dropped.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SceneStats {
    pub input_triangles: usize,
    /// Triangles with a corner at or behind the eye (w <= 0).
    pub behind_eye: usize,
    /// Triangles with a non-finite device coordinate or attribute.
    pub nonfinite: usize,
    /// Scalars outside the colour map's range, clamped (general mode only).
    pub clamped_scalars: usize,
    /// Vertex normals computed because the mesh had none.
    pub computed_normals: bool,
}

/// Device-space triangles ready for the rasterizer, in input order.
#[derive(Debug, Clone)]
pub struct Scene {
    pub width: usize,
    pub height: usize,
    /// Per point: device x, y and attributes (z, colour, normal, shade).
    pub points: Vec<RasterVertex>,
    /// Triangles that survived (indices into `points`), in input order.
    pub triangles: Vec<[u32; 3]>,
    /// For each surviving triangle, its index in the mesh (for traces).
    pub source_ids: Vec<u32>,
    /// Per surviving triangle, its face shade (flat shading only).
    pub face_shade: Option<Vec<f64>>,
    /// Every triangle takes its first corner's colour.
    pub flat_color: bool,
    pub shader: PixelShader,
    /// Per point shading components, when asked for (traces).
    pub vertex_shading: Option<Vec<ShadeComponents>>,
    pub stats: SceneStats,
}

impl Scene {
    /// Triangle `i`'s three corners, with the per-triangle rules (flat colour, face shade)
    /// applied. Both raster paths read triangles through this one function.
    #[inline]
    pub fn triangle(&self, i: usize) -> [RasterVertex; 3] {
        let [a, b, c] = self.triangles[i];
        let mut tri = [
            self.points[a as usize],
            self.points[b as usize],
            self.points[c as usize],
        ];
        if self.flat_color {
            let c0 = [
                tri[0].attrs[ATTR_R],
                tri[0].attrs[ATTR_R + 1],
                tri[0].attrs[ATTR_R + 2],
            ];
            for v in &mut tri[1..] {
                v.attrs[ATTR_R..ATTR_R + 3].copy_from_slice(&c0);
            }
        }
        if let Some(face) = &self.face_shade {
            for v in &mut tri {
                v.attrs[ATTR_SHADE] = face[i];
            }
        }
        tri
    }
}

/// Errors building a scene: a missing array, or a course-mode scalar outside the map.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("the mesh has no point scalar{}", .0.as_ref().map(|n| format!(" named {n:?}")).unwrap_or_default())]
    MissingScalar(Option<String>),
    #[error("the mesh has no point colour array named {0:?} with 3 or 4 components")]
    MissingColors(String),
    #[error("point {point}: scalar {name} = {value} is outside the course's colour map range [{lo}, {hi})")]
    ScalarOutOfRange {
        point: usize,
        name: String,
        value: f64,
        lo: f64,
        hi: f64,
    },
    #[error("image size {0}x{1} is not usable (each side must be 1 to 32768 pixels)")]
    BadSize(usize, usize),
}

/// Per point colours in [0, 1].
fn point_colors(
    mesh: &Mesh,
    source: &ColorSource,
    stats: &mut SceneStats,
) -> Result<Vec<[f64; 3]>, SceneError> {
    let n = mesh.positions.len();
    match source {
        ColorSource::Constant(c) => Ok(vec![*c; n]),
        ColorSource::PointColors { name } => {
            let arr = mesh
                .point_array(name)
                .filter(|a| (a.components == 3 || a.components == 4) && a.tuples() >= n)
                .ok_or_else(|| SceneError::MissingColors(name.clone()))?;
            let div = if arr.data_type.contains("char") && arr.kind != ArrayKind::ColorScalars {
                255.0
            } else {
                1.0
            };
            Ok((0..n)
                .map(|i| {
                    let t = arr.tuple(i);
                    if div == 1.0 {
                        [t[0], t[1], t[2]]
                    } else {
                        [t[0] / div, t[1] / div, t[2] / div]
                    }
                })
                .collect())
        }
        ColorSource::Scalar { name, map, course } => {
            let arr = match name {
                Some(nm) => mesh.point_array(nm).filter(|a| a.components >= 1),
                None => mesh.default_scalar(),
            }
            .filter(|a| a.tuples() >= n)
            .ok_or_else(|| SceneError::MissingScalar(name.clone()))?;
            let (lo, hi) = map.range();
            let mut out = Vec::with_capacity(n);
            for i in 0..n {
                let raw = arr.values[i * arr.components];
                // The course reads its scalar as a float.
                let v = if *course { raw as f32 as f64 } else { raw };
                match map.lookup(v) {
                    Lookup::Inside(c) => out.push(c),
                    Lookup::Clamped(c) => {
                        if *course {
                            return Err(SceneError::ScalarOutOfRange {
                                point: i,
                                name: arr.name.clone(),
                                value: v,
                                lo,
                                hi,
                            });
                        }
                        stats.clamped_scalars += 1;
                        out.push(c);
                    }
                }
            }
            Ok(out)
        }
    }
}

/// Maps positions to device space; `None` for a point at or behind the eye or non-finite.
fn device_positions(mesh: &Mesh, opts: &SceneOptions) -> Vec<Option<Vec3>> {
    match opts.projection {
        Projection::Identity => mesh
            .positions
            .iter()
            .map(|p| p.iter().all(|v| v.is_finite()).then_some(*p))
            .collect(),
        Projection::Course1E => mesh
            .positions
            .iter()
            .map(|p| {
                let d = [
                    (p[0] + 10.0) * 50.0,
                    (p[1] + 10.0) * 50.0,
                    (p[2] - 10.0) * 0.05,
                ];
                d.iter().all(|v| v.is_finite()).then_some(d)
            })
            .collect(),
        Projection::Camera(cam) => {
            let m: Mat4 = cam.total_transform(opts.width, opts.height);
            mesh.positions.iter().map(|p| to_device(&m, *p)).collect()
        }
    }
}

/// The eye position and `norm(O - F)` of the projection (a default for the fixed mappings).
fn eye_and_toward_eye(opts: &SceneOptions) -> (Option<Vec3>, Vec3) {
    match opts.projection {
        Projection::Camera(c) => (Some(c.position), normalize(sub(c.position, c.focus))),
        _ => (None, [0.0, 0.0, 1.0]),
    }
}

/// Builds the scene: maps every point, colours it, computes its shade when shading per vertex,
/// and keeps the triangles that can be drawn.
pub fn build_scene(mesh: &Mesh, opts: &SceneOptions) -> Result<Scene, SceneError> {
    if opts.width == 0 || opts.height == 0 || opts.width > 32768 || opts.height > 32768 {
        return Err(SceneError::BadSize(opts.width, opts.height));
    }
    let mut stats = SceneStats {
        input_triangles: mesh.triangles.len(),
        ..SceneStats::default()
    };
    let colors = point_colors(mesh, &opts.colors, &mut stats)?;
    let device = device_positions(mesh, opts);

    let needs_normals = opts.shading != ShadingMode::None;
    let normals: Vec<Vec3> = match mesh.point_normals() {
        Some(a) if a.tuples() >= mesh.positions.len() => (0..mesh.positions.len())
            .map(|i| {
                let t = a.tuple(i);
                [t[0], t[1], t[2]]
            })
            .collect(),
        _ if needs_normals => {
            stats.computed_normals = true;
            crate::normals::vertex_normals(&mesh.positions, &mesh.triangles)
        }
        _ => vec![[0.0; 3]; mesh.positions.len()],
    };

    let (eye, toward_eye) = eye_and_toward_eye(opts);
    let light = match opts.light {
        LightDirection::Fixed => opts.lighting.light_dir,
        LightDirection::FromCamera => toward_eye,
    };
    let constant_view = match opts.view {
        ViewDirection::Constant(v) => v,
        ViewDirection::TowardEye => toward_eye,
    };
    let vertex_view = |p: Vec3| -> Vec3 {
        match (opts.view, eye) {
            (ViewDirection::TowardEye, Some(o)) => normalize(sub(o, p)),
            _ => constant_view,
        }
    };

    let per_vertex = opts.shading == ShadingMode::Gouraud;
    let mut vertex_shading = opts
        .keep_vertex_shading
        .then(|| Vec::with_capacity(mesh.positions.len()));
    let mut points = Vec::with_capacity(mesh.positions.len());
    for (i, d) in device.iter().enumerate() {
        let (x, y, z) = match d {
            Some(d) => (d[0], d[1], d[2]),
            None => (f64::NAN, f64::NAN, f64::NAN),
        };
        let n = normals[i];
        let c = colors[i];
        let mut attrs = [0.0; N_ATTRS];
        attrs[ATTR_Z] = z;
        attrs[ATTR_R..ATTR_R + 3].copy_from_slice(&c);
        attrs[ATTR_NX..ATTR_NX + 3].copy_from_slice(&n);
        attrs[ATTR_SHADE] = 1.0;
        if per_vertex || vertex_shading.is_some() {
            let comps = shade(&opts.lighting, n, light, vertex_view(mesh.positions[i]));
            if per_vertex {
                attrs[ATTR_SHADE] = comps.term(opts.term);
            }
            if let Some(vs) = vertex_shading.as_mut() {
                vs.push(comps);
            }
        }
        points.push(RasterVertex { x, y, attrs });
    }

    let mut triangles = Vec::with_capacity(mesh.triangles.len());
    let mut source_ids = Vec::with_capacity(mesh.triangles.len());
    let mut face_shade = (opts.shading == ShadingMode::Flat).then(Vec::new);
    for (id, tri) in mesh.triangles.iter().enumerate() {
        let corners = tri.map(|k| &device[k as usize]);
        if corners.iter().any(|d| d.is_none()) {
            // Behind the eye (camera) or not finite.
            let behind = matches!(opts.projection, Projection::Camera(_))
                && tri
                    .iter()
                    .all(|&k| mesh.positions[k as usize].iter().all(|v| v.is_finite()));
            if behind {
                stats.behind_eye += 1;
            } else {
                stats.nonfinite += 1;
            }
            continue;
        }
        if !tri.iter().all(|&k| points[k as usize].is_finite()) {
            stats.nonfinite += 1;
            continue;
        }
        if let Some(face) = face_shade.as_mut() {
            let [a, b, c] = tri.map(|k| mesh.positions[k as usize]);
            let n = crate::normals::face_normal(a, b, c);
            let centroid = scale(
                [a[0] + b[0] + c[0], a[1] + b[1] + c[1], a[2] + b[2] + c[2]],
                1.0 / 3.0,
            );
            face.push(shade(&opts.lighting, n, light, vertex_view(centroid)).term(opts.term));
        }
        triangles.push(*tri);
        source_ids.push(id as u32);
    }

    let shader = match opts.shading {
        ShadingMode::None => PixelShader::Unlit,
        ShadingMode::Flat | ShadingMode::Gouraud => PixelShader::Interpolated,
        ShadingMode::Phong => PixelShader::Phong {
            params: opts.lighting,
            light,
            view: constant_view,
            term: opts.term,
            renormalize: opts.renormalize,
        },
    };
    Ok(Scene {
        width: opts.width,
        height: opts.height,
        points,
        triangles,
        source_ids,
        face_shade,
        flat_color: opts.flat_color,
        shader,
        vertex_shading,
        stats,
    })
}
