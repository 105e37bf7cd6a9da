//! Scene: a [`Mesh`] plus a mapping or camera, a colour source and a shading setup in;
//! device-space triangles with per-vertex colour, normal and shade, ready to rasterize, out.
//!
//! This is the only place where "which course project" matters.

use crate::camera::{to_device, Camera};
use crate::color_map::{ColorMap, Lookup};
use crate::math::{normalize, scale, sub, Mat4, Vec3};
use crate::mesh::{ArrayKind, DataArray, Mesh};
use crate::raster::{Attrs, RasterVertex, ATTR_NX, ATTR_R, ATTR_SHADE, ATTR_Z, N_ATTRS};
use crate::shade::{shade, LightingParameters, ShadeComponents, ShadeTerm};
use rayon::prelude::*;
use std::mem::MaybeUninit;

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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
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
    #[inline(always)]
    pub fn shade_of(&self, attrs: &Attrs) -> f64 {
        match self {
            PixelShader::Unlit => 1.0,
            PixelShader::Interpolated => attrs[ATTR_SHADE],
            PixelShader::Phong { .. } => self.components_of(attrs).map_or(1.0, |(c, t)| c.term(t)),
        }
    }

    /// Phong's components at a fragment (`None` unless per-pixel shading).
    #[inline(always)]
    pub fn components_of(&self, attrs: &Attrs) -> Option<(ShadeComponents, ShadeTerm)> {
        match self {
            PixelShader::Phong {
                params,
                light,
                view,
                term,
                renormalize,
            } => {
                let n = fragment_normal(attrs, *renormalize);
                Some((shade(params, n, *light, *view), *term))
            }
            _ => None,
        }
    }

    /// The pixel's bytes.
    #[inline(always)]
    pub fn color_of(&self, attrs: &Attrs) -> [u8; 3] {
        use crate::shade::{color_byte, phong_pixel, shaded_byte};
        let c = [attrs[ATTR_R], attrs[ATTR_R + 1], attrs[ATTR_R + 2]];
        match self {
            PixelShader::Unlit => [color_byte(c[0]), color_byte(c[1]), color_byte(c[2])],
            PixelShader::Interpolated => {
                let s = attrs[ATTR_SHADE];
                [
                    shaded_byte(c[0], s),
                    shaded_byte(c[1], s),
                    shaded_byte(c[2], s),
                ]
            }
            PixelShader::Phong {
                params,
                light,
                view,
                term,
                renormalize,
            } => {
                let n = fragment_normal(attrs, *renormalize);
                // The same bytes as shading with `shade` (see `phong_pixel`), mostly without pow.
                phong_pixel(params, n, *light, *view, *term, c)
            }
        }
    }
}

/// The interpolated normal of a fragment, renormalised when asked (not the course's way).
#[inline(always)]
fn fragment_normal(attrs: &Attrs, renormalize: bool) -> Vec3 {
    let n = [attrs[ATTR_NX], attrs[ATTR_NX + 1], attrs[ATTR_NX + 2]];
    if renormalize {
        normalize(n)
    } else {
        n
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
    #[error("triangle {triangle} refers to point {index}, but the mesh has {points} points")]
    IndexOutOfRange {
        triangle: usize,
        index: u32,
        points: usize,
    },
    #[error("image size {0}x{1} is not usable (each side must be 1 to 32768 pixels)")]
    BadSize(usize, usize),
}

/// Where each point's colour comes from, resolved once (the array looked up, the divisor chosen).
enum PointColors<'a> {
    Constant([f64; 3]),
    Array {
        arr: &'a DataArray,
        div: f64,
    },
    Scalar {
        arr: &'a DataArray,
        map: &'a ColorMap,
        course: bool,
    },
}

impl<'a> PointColors<'a> {
    fn new(mesh: &'a Mesh, source: &'a ColorSource) -> Result<PointColors<'a>, SceneError> {
        let n = mesh.positions.len();
        match source {
            ColorSource::Constant(c) => Ok(PointColors::Constant(*c)),
            ColorSource::PointColors { name } => {
                let arr = mesh
                    .point_array(name)
                    .filter(|a| (a.components == 3 || a.components == 4) && a.tuples() >= n)
                    .ok_or_else(|| SceneError::MissingColors(name.clone()))?;
                let div = if matches!(
                    arr.data_type,
                    crate::mesh::ScalarType::U8 | crate::mesh::ScalarType::I8
                ) && arr.kind != ArrayKind::ColorScalars
                {
                    255.0
                } else {
                    1.0
                };
                Ok(PointColors::Array { arr, div })
            }
            ColorSource::Scalar { name, map, course } => {
                let arr = match name {
                    Some(nm) => mesh.point_array(nm).filter(|a| a.components >= 1),
                    None => mesh.default_scalar(),
                }
                .filter(|a| a.tuples() >= n)
                .ok_or_else(|| SceneError::MissingScalar(name.clone()))?;
                Ok(PointColors::Scalar {
                    arr,
                    map,
                    course: *course,
                })
            }
        }
    }

    /// The scalar as the map sees it (course mode reads it as a float).
    #[inline]
    fn scalar(arr: &DataArray, course: bool, i: usize) -> f64 {
        let raw = arr.values[i * arr.components];
        if course {
            raw as f32 as f64
        } else {
            raw
        }
    }

    /// Point `i`'s colour in [0, 1], and whether its scalar was outside the map (clamped).
    #[inline]
    fn at(&self, i: usize) -> ([f64; 3], bool) {
        match self {
            PointColors::Constant(c) => (*c, false),
            PointColors::Array { arr, div } => {
                let t = arr.tuple(i);
                if *div == 1.0 {
                    ([t[0], t[1], t[2]], false)
                } else {
                    ([t[0] / div, t[1] / div, t[2] / div], false)
                }
            }
            PointColors::Scalar { arr, map, course } => {
                match map.lookup(Self::scalar(arr, *course, i)) {
                    Lookup::Inside(c) => (c, false),
                    Lookup::Clamped(c) => (c, true),
                }
            }
        }
    }

    /// Course mode: the first point whose scalar is outside the map is an error.
    fn course_error(&self, first_clamped: usize) -> Option<SceneError> {
        match self {
            PointColors::Scalar {
                arr,
                map,
                course: true,
            } => {
                let (lo, hi) = map.range();
                Some(SceneError::ScalarOutOfRange {
                    point: first_clamped,
                    name: arr.name.clone(),
                    value: Self::scalar(arr, true, first_clamped),
                    lo,
                    hi,
                })
            }
            _ => None,
        }
    }
}

/// How positions become device coordinates, resolved once (the camera's matrix built).
enum DeviceMap {
    Identity,
    Course1E,
    Camera(Mat4),
}

impl DeviceMap {
    fn new(opts: &SceneOptions) -> DeviceMap {
        match opts.projection {
            Projection::Identity => DeviceMap::Identity,
            Projection::Course1E => DeviceMap::Course1E,
            Projection::Camera(cam) => {
                DeviceMap::Camera(cam.total_transform(opts.width, opts.height))
            }
        }
    }

    /// The device position of `p`; `None` for a point at or behind the eye or non-finite.
    #[inline]
    fn map(&self, p: Vec3) -> Option<Vec3> {
        match self {
            DeviceMap::Identity => p.iter().all(|v| v.is_finite()).then_some(p),
            DeviceMap::Course1E => {
                let d = [
                    (p[0] + 10.0) * 50.0,
                    (p[1] + 10.0) * 50.0,
                    (p[2] - 10.0) * 0.05,
                ];
                d.iter().all(|v| v.is_finite()).then_some(d)
            }
            DeviceMap::Camera(m) => to_device(m, p),
        }
    }
}

/// Per-point flags of the point pass.
const PT_CLAMPED: u8 = 1;
/// At or behind the eye, or a non-finite device position.
const PT_NO_DEVICE: u8 = 2;
/// A non-finite value among the point's device position and attributes.
const PT_NONFINITE: u8 = 4;

/// Below this many points or triangles the passes run on the calling thread.
const PAR_MIN: usize = 1 << 14;
/// Points or triangles per parallel task.
const CHUNK: usize = 1 << 13;

/// The eye position and `norm(O - F)` of the projection (a default for the fixed mappings).
fn eye_and_toward_eye(opts: &SceneOptions) -> (Option<Vec3>, Vec3) {
    match opts.projection {
        Projection::Camera(c) => (Some(c.position), normalize(sub(c.position, c.focus))),
        _ => (None, [0.0, 0.0, 1.0]),
    }
}

/// Builds the scene: maps every point, colours it, computes its shade when shading per vertex,
/// and keeps the triangles that can be drawn.
///
/// The points and the triangles are processed in parallel (rayon) when there are many; every
/// value is computed by the same expression as one at a time, so the scene is the same.
pub fn build_scene(mesh: &Mesh, opts: &SceneOptions) -> Result<Scene, SceneError> {
    if opts.width == 0 || opts.height == 0 || opts.width > 32768 || opts.height > 32768 {
        return Err(SceneError::BadSize(opts.width, opts.height));
    }
    let mut stats = SceneStats {
        input_triangles: mesh.triangles.len(),
        ..SceneStats::default()
    };
    let n = mesh.positions.len();
    let colors = PointColors::new(mesh, &opts.colors)?;
    let device = DeviceMap::new(opts);

    let needs_normals = opts.shading != ShadingMode::None;
    let file_normals = mesh.point_normals().filter(|a| a.tuples() >= n);
    let computed_normals: Option<Vec<Vec3>> = if file_normals.is_none() && needs_normals {
        stats.computed_normals = true;
        Some(crate::normals::vertex_normals(
            &mesh.positions,
            &mesh.triangles,
        ))
    } else {
        None
    };
    let normal_of = |i: usize| -> Vec3 {
        match (file_normals, &computed_normals) {
            (Some(a), _) => {
                let t = a.tuple(i);
                [t[0], t[1], t[2]]
            }
            (None, Some(c)) => c[i],
            (None, None) => [0.0; 3],
        }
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
    // One point: its device position, colour, normal and (Gouraud) shade, and its flags.
    let point = |i: usize| -> (RasterVertex, u8) {
        let d = device.map(mesh.positions[i]);
        let (x, y, z) = match d {
            Some(d) => (d[0], d[1], d[2]),
            None => (f64::NAN, f64::NAN, f64::NAN),
        };
        let n = normal_of(i);
        let (c, clamped) = colors.at(i);
        let mut attrs = [0.0; N_ATTRS];
        attrs[ATTR_Z] = z;
        attrs[ATTR_R..ATTR_R + 3].copy_from_slice(&c);
        attrs[ATTR_NX..ATTR_NX + 3].copy_from_slice(&n);
        attrs[ATTR_SHADE] = 1.0;
        if per_vertex {
            let comps = shade(&opts.lighting, n, light, vertex_view(mesh.positions[i]));
            attrs[ATTR_SHADE] = comps.term(opts.term);
        }
        let v = RasterVertex { x, y, attrs };
        let flags = if clamped { PT_CLAMPED } else { 0 }
            | if d.is_none() { PT_NO_DEVICE } else { 0 }
            | if v.is_finite() { 0 } else { PT_NONFINITE };
        (v, flags)
    };
    // Points and flags written in place, chunk by chunk; each chunk reports whether it has an
    // undrawable point and its first clamped scalar.
    let bad = PT_NO_DEVICE | PT_NONFINITE;
    let mut points: Vec<RasterVertex> = Vec::with_capacity(n);
    let mut flags = vec![0u8; n];
    let fill = |base: usize, out: &mut [MaybeUninit<RasterVertex>], fl: &mut [u8]| {
        let (mut any_bad, mut first_clamped) = (false, None);
        for (k, (o, f)) in out.iter_mut().zip(fl.iter_mut()).enumerate() {
            let (v, fv) = point(base + k);
            o.write(v);
            *f = fv;
            any_bad |= fv & bad != 0;
            if fv & PT_CLAMPED != 0 && first_clamped.is_none() {
                first_clamped = Some(base + k);
            }
        }
        (any_bad, first_clamped)
    };
    let spare = &mut points.spare_capacity_mut()[..n];
    let (any_bad, first_clamped) = if n < PAR_MIN {
        fill(0, spare, &mut flags)
    } else {
        spare
            .par_chunks_mut(CHUNK)
            .zip(flags.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(c, (o, f))| fill(c * CHUNK, o, f))
            .reduce(|| (false, None), |a, b| (a.0 | b.0, a.1.or(b.1)))
    };
    // SAFETY: `fill` wrote every one of the `n` points.
    unsafe { points.set_len(n) };
    if let Some(i) = first_clamped {
        if let Some(err) = colors.course_error(i) {
            return Err(err);
        }
        stats.clamped_scalars = flags.iter().filter(|&&f| f & PT_CLAMPED != 0).count();
    }
    let vertex_shading = opts.keep_vertex_shading.then(|| {
        let comps = |i: usize| {
            shade(
                &opts.lighting,
                normal_of(i),
                light,
                vertex_view(mesh.positions[i]),
            )
        };
        if n < PAR_MIN {
            (0..n).map(comps).collect()
        } else {
            (0..n).into_par_iter().map(comps).collect()
        }
    });

    let nt = mesh.triangles.len();
    // Every point drawable (the common case): all triangles are kept, copied in parallel while
    // their indices are checked (an invalid one sends us to the loop below, which reports it).
    let copied = if any_bad {
        None
    } else {
        let mut tris: Vec<[u32; 3]> = Vec::with_capacity(nt);
        let mut ids: Vec<u32> = Vec::with_capacity(nt);
        let copy = |base: usize, t: &mut [MaybeUninit<[u32; 3]>], d: &mut [MaybeUninit<u32>]| {
            let mut valid = true;
            for (k, (t, d)) in t.iter_mut().zip(d.iter_mut()).enumerate() {
                let tri = mesh.triangles[base + k];
                valid &= tri.iter().all(|&i| (i as usize) < n);
                t.write(tri);
                d.write((base + k) as u32);
            }
            valid
        };
        let (t, d) = (
            &mut tris.spare_capacity_mut()[..nt],
            &mut ids.spare_capacity_mut()[..nt],
        );
        let valid = if nt < PAR_MIN {
            copy(0, t, d)
        } else {
            t.par_chunks_mut(CHUNK)
                .zip(d.par_chunks_mut(CHUNK))
                .enumerate()
                .map(|(c, (t, d))| copy(c * CHUNK, t, d))
                .reduce(|| true, |a, b| a & b)
        };
        valid.then(|| {
            // SAFETY: `copy` wrote all `nt` triangles and ids.
            unsafe {
                tris.set_len(nt);
                ids.set_len(nt);
            }
            (tris, ids)
        })
    };
    let (triangles, source_ids) = if let Some(copied) = copied {
        copied
    } else {
        let mut triangles = Vec::with_capacity(nt);
        let mut source_ids = Vec::with_capacity(nt);
        for (id, tri) in mesh.triangles.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&k| k as usize >= n) {
                return Err(SceneError::IndexOutOfRange {
                    triangle: id,
                    index,
                    points: n,
                });
            }
            let f = tri.map(|k| flags[k as usize]);
            if f.iter().any(|f| f & PT_NO_DEVICE != 0) {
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
            if f.iter().any(|f| f & PT_NONFINITE != 0) {
                stats.nonfinite += 1;
                continue;
            }
            triangles.push(*tri);
            source_ids.push(id as u32);
        }
        (triangles, source_ids)
    };
    let face_shade = (opts.shading == ShadingMode::Flat).then(|| {
        let face = |tri: &[u32; 3]| {
            let [a, b, c] = tri.map(|k| mesh.positions[k as usize]);
            let n = crate::normals::face_normal(a, b, c);
            let centroid = scale(
                [a[0] + b[0] + c[0], a[1] + b[1] + c[1], a[2] + b[2] + c[2]],
                1.0 / 3.0,
            );
            shade(&opts.lighting, n, light, vertex_view(centroid)).term(opts.term)
        };
        if triangles.len() < PAR_MIN {
            triangles.iter().map(face).collect()
        } else {
            triangles.par_iter().map(face).collect()
        }
    });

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

crate::named::named_enum!(ShadingMode, "shading mode", {
    None => "none",
    Flat => "flat",
    Gouraud => "gouraud",
    Phong => "phong",
});
