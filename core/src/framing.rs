//! General rendering setup: one or several meshes and a user's view choices (size, camera,
//! shading, colouring, light, material, edges, opacity) in; the [`SceneOptions`] and
//! [`RenderOptions`] that render them out, or (for several inputs, edges and opacity) the
//! finished device scene.
//!
//! The same machinery as the course presets, with defaults a general user expects: the whole
//! mesh in view, lit from the camera, coloured by its first point scalar.

use crate::camera::{get_camera, Camera};
use crate::color_map::ColorMap;
use crate::math::{add, cross, dot, length, normalize, scale, sub, Vec3};
use crate::mesh::{ArrayKind, Mesh};
use crate::raster::{RasterVertex, ATTR_R, ATTR_SHADE, ATTR_Z};
use crate::render::RenderOptions;
use crate::scene::{
    build_scene, ArraySelector, Association, ColorSource, Component, LightDirection, Projection,
    Scene, SceneOptions, ShadingMode, ViewDirection,
};
use crate::shade::{LightingParameters, LightingPreset, ShadeTerm, Sidedness};

/// Where the camera is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CameraSpec {
    /// Frame `frame` of `frames` on the course's path, scaled to the mesh's bounding sphere.
    Orbit {
        /// Position on the path, `0..=frames` (0 and `frames` are the same place, one turn apart).
        frame: i64,
        /// Frames in one trip round the path (>= 1; default 1000), eased in and out at the ends.
        frames: i64,
    },
    /// An explicit camera; `angle` is the vertical field of view in degrees.
    Explicit {
        /// The camera's position, in world coordinates.
        eye: Vec3,
        /// The point the camera looks at (centre of the picture); must differ from `eye`.
        focus: Vec3,
        /// Which way is up in the picture; need not be unit length or perpendicular to the view,
        /// but must not be zero or parallel to `focus - eye`. Parsed default (0, 1, 0).
        up: Vec3,
        /// Vertical field of view in degrees, in (0, 180). Parsed default 30.
        angle: f64,
    },
}

impl std::str::FromStr for CameraSpec {
    type Err = String;

    /// `orbit:FRAME/N` (or `orbit`, frame 0 of 1000), or
    /// `eye=x,y,z:focus=x,y,z:up=x,y,z:angle=deg` (keys in any order; up and angle optional:
    /// (0,1,0) and 30).
    fn from_str(s: &str) -> Result<CameraSpec, String> {
        if let Some(rest) = s.strip_prefix("orbit") {
            let rest = match rest.strip_prefix(':') {
                Some(r) => r,
                None if rest.is_empty() => "0/1000",
                None => return Err(format!("expected orbit:FRAME/N, got {s:?}")),
            };
            let (f, n) = rest
                .split_once('/')
                .ok_or_else(|| format!("expected orbit:FRAME/N, got {s:?}"))?;
            let frame: i64 = f
                .trim()
                .parse()
                .map_err(|_| format!("bad frame in {s:?}"))?;
            let frames: i64 = n
                .trim()
                .parse()
                .map_err(|_| format!("bad frame count in {s:?}"))?;
            if frames < 1 || frame < 0 || frame > frames {
                return Err(format!("{s:?}: need 0 <= FRAME <= N and N >= 1"));
            }
            return Ok(CameraSpec::Orbit { frame, frames });
        }
        let (mut eye, mut focus, mut up, mut angle) = (None, None, [0.0, 1.0, 0.0], 30.0);
        for part in s.split(':') {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| format!("expected orbit:FRAME/N or key=value parts (eye=x,y,z:focus=x,y,z), got {part:?}"))?;
            match k.trim() {
                "eye" => eye = Some(parse_vec3(v)?),
                "focus" => focus = Some(parse_vec3(v)?),
                "up" => up = parse_vec3(v)?,
                "angle" => {
                    angle = v
                        .trim()
                        .parse()
                        .ok()
                        .filter(|a: &f64| *a > 0.0 && *a < 180.0)
                        .ok_or_else(|| format!("angle {v:?} must be in (0, 180) degrees"))?
                }
                other => {
                    return Err(format!(
                        "unknown camera key {other:?} (eye, focus, up, angle)"
                    ))
                }
            }
        }
        Ok(CameraSpec::Explicit {
            eye: eye.ok_or("the camera needs eye=x,y,z")?,
            focus: focus.ok_or("the camera needs focus=x,y,z")?,
            up,
            angle,
        })
    }
}

/// `x,y,z`: three finite numbers.
pub fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected x,y,z (three comma-separated numbers), got {s:?}"
        ));
    }
    let mut out = [0.0; 3];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = p
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| format!("{p:?} is not a finite number"))?;
    }
    Ok(out)
}

/// Named colour maps: the course's, and matplotlib's tables (each also reversed, `_r`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MapName {
    /// The course's map over [1, 6) (rescaled to --range when given).
    Course,
    #[default]
    /// matplotlib's `viridis` (the default for data outside [1, 6)).
    Viridis,
    /// matplotlib's `plasma`.
    Plasma,
    /// matplotlib's `inferno`.
    Inferno,
    /// matplotlib's `magma`.
    Magma,
    /// matplotlib's `cividis` (designed to read the same under colour-vision deficiency).
    Cividis,
    /// Google's `turbo` as matplotlib tabulates it (a smoother `jet`).
    Turbo,
    /// matplotlib's `coolwarm`: diverging blue to red through grey.
    Coolwarm,
    /// matplotlib's `jet`: blue, cyan, yellow, red.
    Jet,
    /// matplotlib's `gray`: black to white.
    Gray,
    /// `viridis_r`: [`MapName::Viridis`] reversed.
    ViridisR,
    /// `plasma_r`: [`MapName::Plasma`] reversed.
    PlasmaR,
    /// `inferno_r`: [`MapName::Inferno`] reversed.
    InfernoR,
    /// `magma_r`: [`MapName::Magma`] reversed.
    MagmaR,
    /// `cividis_r`: [`MapName::Cividis`] reversed.
    CividisR,
    /// `turbo_r`: [`MapName::Turbo`] reversed.
    TurboR,
    /// `coolwarm_r`: [`MapName::Coolwarm`] reversed.
    CoolwarmR,
    /// `jet_r`: [`MapName::Jet`] reversed.
    JetR,
    /// `gray_r`: [`MapName::Gray`] reversed.
    GrayR,
}

impl MapName {
    /// The map over [0, 1] (the course's over [1, 6)).
    pub fn color_map(self) -> ColorMap {
        use crate::named::Named;
        match self {
            MapName::Course => ColorMap::course(),
            other => ColorMap::matplotlib(other.name()).expect("every map name has a table"),
        }
    }
}

/// Perspective (the course's) or orthographic (parallel) projection.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ProjectionKind {
    /// The course's pinhole camera: farther things are smaller (the default).
    #[default]
    Perspective,
    /// Parallel rays: a world length maps to the same pixels at every depth.
    Orthographic,
}

/// The usual axis-aligned views, PyVista's conventions (`Plotter.view_xy()` ...): the first
/// axis points right, the second up, the eye on the positive side of the third (`xy`: looking
/// down -z with +y up). `iso` is PyVista's isometric view: the eye towards (1, 1, 1), +z up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViewPreset {
    /// `xy`: looking down -z, +x right, +y up.
    Xy,
    /// `xz`: the eye at -y, +x right, +z up.
    Xz,
    /// `yz`: the eye at +x, +y right, +z up.
    Yz,
    /// `yx`: the eye at -z, +y right, +x up.
    Yx,
    /// `zx`: the eye at +y, +z right, +x up.
    Zx,
    /// `zy`: the eye at -x, +z right, +y up.
    Zy,
    /// `iso`: the eye towards (1, 1, 1) from the centre, +z up.
    Iso,
}

impl ViewPreset {
    /// The direction from the focus to the eye, and the up vector (PyVista 0.4x, measured:
    /// `view_xz` puts the eye at -y with +z up, `view_yz` at +x with +z up, `view_yx` at -z with
    /// +x up, `view_zx` at +y with +x up, `view_zy` at -x with +y up).
    pub fn eye_direction_and_up(self) -> (Vec3, Vec3) {
        match self {
            ViewPreset::Xy => ([0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
            ViewPreset::Xz => ([0.0, -1.0, 0.0], [0.0, 0.0, 1.0]),
            ViewPreset::Yz => ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
            ViewPreset::Yx => ([0.0, 0.0, -1.0], [1.0, 0.0, 0.0]),
            ViewPreset::Zx => ([0.0, 1.0, 0.0], [1.0, 0.0, 0.0]),
            ViewPreset::Zy => ([-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            ViewPreset::Iso => ([1.0, 1.0, 1.0], [0.0, 0.0, 1.0]),
        }
    }
}

/// A general user's view choices.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewSpec {
    /// Picture width in pixels (default 1000); the render itself is `ssaa` times larger.
    pub width: usize,
    /// Picture height in pixels (default 1000); the field of view is vertical.
    pub height: usize,
    /// Where the camera is (default: frame 0 of a 1000-frame orbit); ignored when `view` is set.
    pub camera: CameraSpec,
    /// Flat, Gouraud, Phong or none (colour only); default Phong.
    pub shading: ShadingMode,
    /// Array to colour by, `NAME` or `NAME:x|y|z|N|magnitude` (see [`ArraySelector`]): a point
    /// array of that name, else a cell array (`None`: the first point scalar; a colour array is
    /// used as is unless a component is asked for; vectors by magnitude by default).
    pub color_by: Option<String>,
    /// `None`: the course's map when the data lies in [1, 6), else viridis.
    pub color_map: Option<MapName>,
    /// Scalar range mapped onto the map (`None`: the data's range).
    pub range: Option<(f64, f64)>,
    /// Light direction `L` (pointing towards the light); `None` = from the camera (headlight).
    pub light: Option<Vec3>,
    /// Which lights: one headlight (default; `light` moves it) or VTK's three-point kit fixed
    /// to the camera (see [`crate::shade`]; not together with `light`).
    pub lighting: LightingPreset,
    /// Ambient weight `Ka`: the shade every lit surface gets (finite, >= 0; default 0.3).
    pub ka: f64,
    /// Diffuse weight `Kd`, times `L.N` (finite, >= 0; default 0.7).
    pub kd: f64,
    /// Specular weight `Ks`, times `(R.V)^alpha` (finite, >= 0; default 0.5).
    pub ks: f64,
    /// Specular exponent: larger gives smaller, sharper highlights (finite, >= 0; default 20).
    pub alpha: f64,
    /// Diffuse from `|L.N|`, lighting back faces too (default), rather than `max(0, L.N)`.
    pub two_sided: bool,
    /// Renormalise interpolated normals at every pixel (default true; the course does not,
    /// which darkens the middle of large triangles).
    pub renormalize: bool,
    /// RGB bytes of the pixels no fragment covers (default black).
    pub background: [u8; 3],
    /// One colour for the whole mesh (bytes), overriding its data (`None`: colour by data).
    pub color: Option<[u8; 3]>,
    /// Map log10 of the scalars (matplotlib's `LogNorm`); needs a positive range.
    pub log_scale: bool,
    /// Perspective or orthographic.
    pub projection: ProjectionKind,
    /// Orthographic only: half the picture's height in world units (`None`: the mesh fits).
    pub parallel_scale: Option<f64>,
    /// An axis-aligned view framing the mesh, in place of `camera` (`None`: `camera`).
    pub view: Option<ViewPreset>,
    /// Magnification of the framed views (orbit and `view`): the camera moves `zoom` times
    /// closer, or the parallel scale shrinks `zoom` times. 1: as framed.
    pub zoom: f64,
    /// Supersampling factor N (1 to 8): the picture is the N-times-larger render box-filtered.
    pub ssaa: usize,
    /// An RGBA picture whose alpha is 0 where no fragment landed (`background` gives their RGB).
    pub transparent: bool,
    /// Width of segments in pixels.
    pub line_width: u32,
    /// Side of the square drawn for each point, in pixels.
    pub point_size: u32,
    /// Draw the edges of the mesh's cells over its surface (ParaView's "Surface With Edges";
    /// see [`add_edges`]); `None`: the surface only.
    pub edges: Option<EdgeStyle>,
    /// Opacity of everything drawn, in `[0, 1]` (default 1: opaque); below 1 it fills
    /// [`crate::raster::DeviceScene::opacity`], which the raster stage blends by.
    pub opacity: f64,
}

/// How cell edges are drawn over a surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EdgeStyle {
    /// The edges' colour (bytes), drawn unlit.
    pub color: [u8; 3],
    /// Width of the edges in pixels (1 to 64). Segments share one width in a render
    /// ([`RenderOptions::line_width`]): with edges, the mesh's own lines are drawn this wide too.
    pub width: u32,
}

impl Default for EdgeStyle {
    /// ParaView's default edge colour, (0, 0, 0.5) as bytes, one pixel wide.
    fn default() -> Self {
        EdgeStyle {
            color: [0, 0, 128],
            width: 1,
        }
    }
}

impl Default for ViewSpec {
    fn default() -> Self {
        ViewSpec {
            width: 1000,
            height: 1000,
            camera: CameraSpec::Orbit {
                frame: 0,
                frames: 1000,
            },
            shading: ShadingMode::Phong,
            color_by: None,
            color_map: None,
            range: None,
            light: None,
            lighting: LightingPreset::Headlight,
            ka: 0.3,
            kd: 0.7,
            ks: 0.5,
            alpha: 20.0,
            two_sided: true,
            renormalize: true,
            background: [0, 0, 0],
            color: None,
            log_scale: false,
            projection: ProjectionKind::Perspective,
            parallel_scale: None,
            view: None,
            zoom: 1.0,
            ssaa: 1,
            transparent: false,
            line_width: 1,
            point_size: 1,
            edges: None,
            opacity: 1.0,
        }
    }
}

/// Errors in a view specification. The messages name the spec's fields (`ka`, `light`, ...),
/// never a program's options: a command line adds its own hints.
#[derive(Debug, thiserror::Error)]
pub enum FramingError {
    #[error("the mesh has no point or cell array named {0}")]
    /// `color_by` names no point or cell array of the mesh (or does not parse): the name, quoted,
    /// followed by the arrays the mesh has.
    NoSuchArray(String),
    #[error("the mesh has no finite points to frame")]
    /// No mesh was given, or none of its points is finite, so there is nothing to frame.
    Empty,
    #[error("the camera's eye and focus coincide (or are too close to tell apart)")]
    /// An explicit camera's eye equals its focus (or is so close the view direction is zero).
    EyeAtFocus,
    #[error("the camera's up vector {up:?} is zero or parallel to its view direction: the picture would have no vertical")]
    /// An explicit camera's up vector is zero or parallel to the view direction.
    UpParallel {
        /// The up vector given.
        up: Vec3,
    },
    /// A number no picture can come from (see [`ViewSpec::validate`]).
    #[error("{name} = {value}: {why}")]
    BadNumber {
        /// The field: `ka`, `kd`, `ks`, `alpha`, `zoom`, `parallel_scale`, `ssaa` or `angle`.
        name: &'static str,
        /// The value refused.
        value: f64,
        /// The rule it breaks.
        why: &'static str,
    },
    #[error("the light direction {0:?} has no direction (zero length, or too small or large to normalise)")]
    /// The light direction is not finite, or normalises to zero; the vector given.
    BadLight(Vec3),
    #[error("a light direction and three-point lighting together: the kit's lights are fixed to the camera (give one of them)")]
    /// `light` and [`LightingPreset::ThreePoint`] were both given.
    LightWithKit,
    #[error("the meshes together have more points than meshshot indexes (4294967295)")]
    /// [`combine`]'s meshes together have more points than a `u32` index can address.
    TooManyPoints,
    #[error("an orthographic view draws a transformed mesh: build it with framing::prepare")]
    /// [`general_options`] was asked for an orthographic view, which only [`prepare`] builds.
    NeedsPrepare,
    #[error("a log scale needs a positive range, and the range is [{lo}, {hi}]")]
    /// `log_scale` with a range that is not positive and increasing.
    LogScale {
        /// The range's low end.
        lo: f64,
        /// The range's high end.
        hi: f64,
    },
    #[error("the log scale is for matplotlib's maps, not the course's")]
    /// `log_scale` with the course's map, which is defined over [1, 6) only.
    LogScaleCourse,
    #[error("the mesh's coordinates are out of the range meshshot can frame (bounding box {lo:?} to {hi:?}): {why}")]
    /// The mesh is too large, too small or too far out for the camera's arithmetic (see
    /// [`HUGE_RADIUS`], [`TINY_RADIUS`]).
    OutOfRange {
        /// The bounding box's low corner (finite points only).
        lo: Vec3,
        /// The bounding box's high corner.
        hi: Vec3,
        /// Which limit it passes.
        why: &'static str,
    },
}

/// The course's camera path, moved and scaled so that a sphere of `radius` around `center`
/// fills the view: the direction of frame `frame` is the course's, the distance the one at which
/// the sphere nearly fits the 30° field of view (a bounding sphere is larger than most meshes it bounds).
pub fn orbit_camera(center: Vec3, radius: f64, frame: i64, frames: i64) -> Camera {
    let course = get_camera(frame, frames);
    let dir = normalize(course.position);
    let radius = if radius > 0.0 { radius } else { 1.0 };
    let distance = radius / (course.angle / 2.0).sin() * 0.85;
    Camera {
        near: (distance - radius * 1.5).max(distance * 1e-3),
        far: distance + radius * 1.5,
        angle: course.angle,
        position: add(center, scale(dir, distance)),
        focus: center,
        up: course.up,
    }
}

/// The camera a spec asks for. Refuses a camera that cannot make a picture: an up vector
/// parallel to the view, an eye on the focus, or a mesh too large (beyond about 1e150, where the
/// projection overflows) or too small (below about 1e-150, where squares underflow) to frame.
pub fn camera_for(mesh: &Mesh, spec: &ViewSpec) -> Result<Camera, FramingError> {
    let framed = spec.view.is_some() || matches!(spec.camera, CameraSpec::Orbit { .. });
    let mut camera = camera_unzoomed(mesh, spec)?;
    if framed && spec.zoom != 1.0 {
        // The eye moves along the view line: distance / zoom, the clip planes with it.
        let dist = length(sub(camera.position, camera.focus));
        let dir = normalize(sub(camera.position, camera.focus));
        let radius = (camera.far - dist) / 1.5;
        let d = dist / spec.zoom;
        camera.position = add(camera.focus, scale(dir, d));
        camera.near = (d - radius * 1.5).max(d * 1e-3);
        camera.far = d + radius * 1.5;
        if !camera_is_sound(&camera) {
            let (lo, hi) = mesh.bounds().ok_or(FramingError::Empty)?;
            return Err(FramingError::OutOfRange {
                lo,
                hi,
                why: "the zoomed camera's distances overflow or underflow",
            });
        }
    }
    Ok(camera)
}

fn camera_unzoomed(mesh: &Mesh, spec: &ViewSpec) -> Result<Camera, FramingError> {
    let camera_spec = match spec.view {
        Some(view) => {
            let (lo, hi) = mesh.bounds().ok_or(FramingError::Empty)?;
            let center = scale(add(lo, hi), 0.5);
            let (dir, up) = view.eye_direction_and_up();
            // The orbit's framing along the preset's direction (frame 0 of the orbit only
            // supplies the distance rule; the eye is placed below).
            let orbit = CameraSpec::Orbit {
                frame: 0,
                frames: 1000,
            };
            let base = camera_unzoomed(
                mesh,
                &ViewSpec {
                    camera: orbit,
                    view: None,
                    ..spec.clone()
                },
            )?;
            let dist = length(sub(base.position, base.focus));
            return Ok(Camera {
                position: add(center, scale(normalize(dir), dist)),
                focus: center,
                up,
                ..base
            });
        }
        None => spec.camera,
    };
    match camera_spec {
        CameraSpec::Orbit { frame, frames } => {
            let (lo, hi) = mesh.bounds().ok_or(FramingError::Empty)?;
            let center = scale(add(lo, hi), 0.5);
            let radius = length(sub(hi, lo)) / 2.0;
            let out_of_range = |why| FramingError::OutOfRange { lo, hi, why };
            // Beyond this the projection's products overflow (measured: a triangle of size
            // 1e152 renders, one of 1e153 comes out empty).
            if radius.is_nan() || radius > HUGE_RADIUS {
                return Err(out_of_range(
                    "it is too large to frame (sizes beyond about 1e150: the projection overflows)",
                ));
            }
            // Below this the camera's squared distances underflow f64 and the projection
            // collapses (1e-150 squared is 1e-300, near the smallest normal number).
            if radius < TINY_RADIUS && lo != hi {
                return Err(out_of_range(
                    "it is too small to frame (sizes below about 1e-150: their squares underflow)",
                ));
            }
            let camera = orbit_camera(center, radius, frame, frames);
            // A point-like mesh (radius 0) is framed at radius 1; a tiny one whose camera
            // vectors underflow cannot be.
            if !camera_is_sound(&camera) {
                return Err(out_of_range(if radius < 1.0 {
                    "it is too small to frame (coordinates and sizes below about 1e-150)"
                } else {
                    "it is too far out to frame (coordinates beyond about 1e154)"
                }));
            }
            Ok(camera)
        }
        CameraSpec::Explicit {
            eye,
            focus,
            up,
            angle,
        } => {
            if eye == focus || normalize(sub(eye, focus)) == [0.0; 3] {
                return Err(FramingError::EyeAtFocus);
            }
            if normalize(cross(up, sub(eye, focus))) == [0.0; 3] {
                return Err(FramingError::UpParallel { up });
            }
            let dist = length(sub(eye, focus));
            let radius = mesh
                .bounds()
                .map(|(lo, hi)| {
                    length(sub(hi, lo)) / 2.0 + length(sub(scale(add(lo, hi), 0.5), focus))
                })
                .unwrap_or(dist);
            let camera = Camera {
                near: (dist - radius * 1.5).max(dist * 1e-3),
                far: dist + radius * 1.5,
                angle: angle.to_radians(),
                position: eye,
                focus,
                up,
            };
            if !camera_is_sound(&camera) {
                let (lo, hi) = mesh.bounds().unwrap_or((eye, focus));
                return Err(FramingError::OutOfRange {
                    lo,
                    hi,
                    why: "the camera's distances overflow or underflow",
                });
            }
            Ok(camera)
        }
    }
}

/// The largest mesh radius [`camera_for`] frames.
pub const HUGE_RADIUS: f64 = 1e150;

/// The smallest mesh radius [`camera_for`] frames.
pub const TINY_RADIUS: f64 = 1e-150;

/// A camera whose frame vectors are unit vectors and whose clip planes are finite and ordered.
fn camera_is_sound(c: &Camera) -> bool {
    let f = c.frame();
    let unit = |v: Vec3| (length(v) - 1.0).abs() < 1e-6;
    unit(f.u)
        && unit(f.v)
        && unit(f.w)
        && c.near.is_finite()
        && c.far.is_finite()
        && c.near > 0.0
        && c.near < c.far
}

impl ViewSpec {
    /// Checks the numbers that no picture can come from: non-finite or negative material
    /// coefficients, a light without direction, a field of view outside (0, 180) degrees.
    pub fn validate(&self) -> Result<(), FramingError> {
        for (name, value) in [("ka", self.ka), ("kd", self.kd), ("ks", self.ks)] {
            if !value.is_finite() {
                return Err(FramingError::BadNumber {
                    name,
                    value,
                    why: "a lighting coefficient must be a finite number",
                });
            }
            if value < 0.0 {
                return Err(FramingError::BadNumber {
                    name,
                    value,
                    why: "a lighting coefficient must not be negative (it would take light away: the image darkens to black)",
                });
            }
        }
        if !self.alpha.is_finite() || self.alpha < 0.0 {
            return Err(FramingError::BadNumber {
                name: "alpha",
                value: self.alpha,
                why: "the specular exponent must be a finite number >= 0",
            });
        }
        if let Some(l) = self.light {
            if !l.iter().all(|v| v.is_finite()) || normalize(l) == [0.0; 3] {
                return Err(FramingError::BadLight(l));
            }
        }
        if self.light.is_some() && self.lighting == LightingPreset::ThreePoint {
            return Err(FramingError::LightWithKit);
        }
        let positive = |name: &'static str, value: f64, why: &'static str| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(FramingError::BadNumber { name, value, why })
            }
        };
        positive("zoom", self.zoom, "the zoom must be a finite number > 0")?;
        if let Some(ps) = self.parallel_scale {
            positive(
                "parallel_scale",
                ps,
                "the parallel scale must be a finite number > 0",
            )?;
        }
        if !(1..=8).contains(&self.ssaa) {
            return Err(FramingError::BadNumber {
                name: "ssaa",
                value: self.ssaa as f64,
                why: "the supersampling factor must be 1 to 8",
            });
        }
        if !(0.0..=1.0).contains(&self.opacity) {
            return Err(FramingError::BadNumber {
                name: "opacity",
                value: self.opacity,
                why: "the opacity must be a number from 0 to 1",
            });
        }
        if let Some(e) = self.edges {
            if !(1..=64).contains(&e.width) {
                return Err(FramingError::BadNumber {
                    name: "edge_width",
                    value: e.width as f64,
                    why: "the edge width must be 1 to 64 pixels",
                });
            }
        }
        if let CameraSpec::Explicit { angle, .. } = self.camera {
            if !(angle > 0.0 && angle < 180.0) {
                return Err(FramingError::BadNumber {
                    name: "angle",
                    value: angle,
                    why: "the field of view must lie in (0, 180) degrees",
                });
            }
        }
        Ok(())
    }
}

fn color_source(mesh: &Mesh, spec: &ViewSpec) -> Result<ColorSource, FramingError> {
    color_choice(mesh, spec)?.resolve(spec, None)
}

/// What a spec colours a mesh by, before the colour map's range is settled.
enum ColorChoice {
    /// A solid colour or a colour array: no map.
    Done(ColorSource),
    /// An array through a map, with the data's range of the value drawn.
    Field {
        name: String,
        association: Association,
        component: Component,
        data_range: (f64, f64),
    },
}

impl ColorChoice {
    /// The colour source, the map over `shared_range` when given (several inputs coloured by
    /// one array share one map), else over the data's range.
    fn resolve(
        self,
        spec: &ViewSpec,
        shared_range: Option<(f64, f64)>,
    ) -> Result<ColorSource, FramingError> {
        Ok(match self {
            ColorChoice::Done(c) => c,
            ColorChoice::Field {
                name,
                association,
                component,
                data_range,
            } => ColorSource::Field {
                name,
                association,
                component,
                map: scalar_map(spec, shared_range.unwrap_or(data_range))?,
            },
        })
    }
}

fn color_choice(mesh: &Mesh, spec: &ViewSpec) -> Result<ColorChoice, FramingError> {
    if let Some(c) = spec.color {
        return Ok(ColorChoice::Done(ColorSource::Constant(
            c.map(|b| b as f64 / 255.0),
        )));
    }
    let (array, association, component, explicit) = match &spec.color_by {
        Some(text) => {
            let sel: ArraySelector = text
                .parse()
                .map_err(|_| FramingError::NoSuchArray(with_arrays(text, mesh)))?;
            let (assoc, a) = sel
                .find(mesh)
                .ok_or_else(|| FramingError::NoSuchArray(with_arrays(&sel.name, mesh)))?;
            (
                Some(a),
                assoc,
                sel.component,
                sel.component != Component::Magnitude,
            )
        }
        None => (
            mesh.default_scalar().or_else(|| {
                mesh.point_arrays
                    .iter()
                    .find(|a| a.kind == ArrayKind::ColorScalars && a.components >= 3)
            }),
            Association::Point,
            Component::Magnitude,
            false,
        ),
    };
    let Some(array) = array else {
        return Ok(ColorChoice::Done(ColorSource::Constant([0.8, 0.8, 0.8])));
    };
    if array.kind == ArrayKind::ColorScalars && array.components >= 3 && !explicit {
        let name = array.name.clone();
        return Ok(ColorChoice::Done(match association {
            Association::Point => ColorSource::PointColors { name },
            Association::Cell => ColorSource::CellColors { name },
        }));
    }
    Ok(ColorChoice::Field {
        name: array.name.clone(),
        association,
        component,
        data_range: component.range(array).unwrap_or((0.0, 1.0)),
    })
}

/// The colour map a spec draws scalars of `data_range` with (its range: `spec.range`, else the
/// data's; the course's map keeps [1, 6) unless a range is given).
pub fn scalar_map(spec: &ViewSpec, data_range: (f64, f64)) -> Result<ColorMap, FramingError> {
    let in_course_range = data_range.0 >= 1.0 && data_range.1 < 6.0;
    let map_name = spec.color_map.unwrap_or(
        if in_course_range && spec.range.is_none() && !spec.log_scale {
            MapName::Course
        } else {
            MapName::Viridis
        },
    );
    let base = map_name.color_map();
    let map = match (spec.range, map_name) {
        (Some((lo, hi)), _) => base.rescaled(lo, hi),
        (None, MapName::Course) => base,
        (None, _) => {
            let (lo, hi) = data_range;
            base.rescaled(lo, if hi > lo { hi } else { lo + 1.0 })
        }
    };
    if !spec.log_scale {
        return Ok(map);
    }
    if map_name == MapName::Course {
        return Err(FramingError::LogScaleCourse);
    }
    let (lo, hi) = map.range();
    if !(lo > 0.0 && hi > lo) {
        return Err(FramingError::LogScale { lo, hi });
    }
    Ok(map.log_scaled())
}

/// The scalar bar's subject: the colouring array's name and the map it is drawn with (`None`
/// when the mesh is coloured by a solid colour or a colour array).
pub fn scalar_bar_source(
    mesh: &Mesh,
    spec: &ViewSpec,
) -> Result<Option<(String, ColorMap)>, FramingError> {
    Ok(match color_source(mesh, spec)? {
        ColorSource::Field { name, map, .. } => Some((name, map)),
        _ => None,
    })
}

/// How many of the colouring scalars lie outside the colour map's range (NaN included), and
/// the range: the ones whose colour was clamped to an end of the map. A value equal to an end
/// maps to that end's colour exactly and is not counted (the data's own range never clamps).
pub fn clamped_scalars(
    mesh: &Mesh,
    spec: &ViewSpec,
) -> Result<Option<(usize, f64, f64)>, FramingError> {
    Ok(clamped_by(mesh, color_source(mesh, spec)?))
}

/// [`clamped_scalars`] for a colour source already chosen (an input of several, whose map may be
/// shared with the others: see [`input_color_sources`]).
pub fn clamped_by(mesh: &Mesh, source: ColorSource) -> Option<(usize, f64, f64)> {
    // The values the colour map sees, and the map: a named point scalar (course-style) or any
    // point / cell field by its component (magnitude by default).
    let (array, component, map) = match source {
        ColorSource::Scalar {
            name: Some(name),
            map,
            ..
        } => (mesh.point_array(&name), Component::Magnitude, map),
        ColorSource::Field {
            name,
            association,
            component,
            map,
        } => {
            let arrays = match association {
                Association::Point => &mesh.point_arrays,
                Association::Cell => &mesh.cell_arrays,
            };
            (arrays.iter().find(|a| a.name == name), component, map)
        }
        _ => return None,
    };
    let array = array?;
    if let Component::Index(k) = component {
        if k >= array.components {
            return None;
        }
    }
    let (lo, hi) = map.range();
    let c = array.components;
    let n = crate::with_values!(&array.values, |values| (0..array.tuples())
        .map(|t| component.value_of(&values[t * c..(t + 1) * c]))
        .filter(|v| v.is_nan() || *v < lo || *v > hi)
        .count());
    Some((n, lo, hi))
}

/// `"name" (point arrays: "a", "b"; cell arrays: none)`: what `--color-by` could have named.
fn with_arrays(name: &str, mesh: &Mesh) -> String {
    let list = |arrays: &[crate::mesh::DataArray]| {
        if arrays.is_empty() {
            "none".to_string()
        } else {
            let names: Vec<String> = arrays.iter().map(|a| format!("{:?}", a.name)).collect();
            names.join(", ")
        }
    };
    format!(
        "{name:?} (point arrays: {}; cell arrays: {})",
        list(&mesh.point_arrays),
        list(&mesh.cell_arrays)
    )
}

/// Scene and render options for a general render of `mesh`.
///
/// An orthographic spec draws a transformed copy of the mesh: use [`prepare`], which returns
/// it with the options (this function refuses one).
pub fn general_options(
    mesh: &Mesh,
    spec: &ViewSpec,
) -> Result<(SceneOptions, RenderOptions), FramingError> {
    if spec.projection == ProjectionKind::Orthographic {
        return Err(FramingError::NeedsPrepare);
    }
    spec.validate()?;
    let colors = color_source(mesh, spec)?;
    general_options_at(mesh, colors, spec, spec.width, spec.height)
}

/// [`general_options`] at a given image size (the supersampled one), framed on `frame` (the
/// mesh, or the bounds of every input), with the colours given.
fn general_options_at(
    frame: &Mesh,
    colors: ColorSource,
    spec: &ViewSpec,
    width: usize,
    height: usize,
) -> Result<(SceneOptions, RenderOptions), FramingError> {
    spec.validate()?;
    let camera = camera_for(frame, spec)?;
    let opts = SceneOptions {
        width,
        height,
        projection: Projection::Camera(camera),
        colors,
        flat_color: false,
        shading: spec.shading,
        lighting: LightingParameters {
            light_dir: spec.light.map(normalize).unwrap_or([0.0, 0.0, 1.0]),
            ka: spec.ka,
            kd: spec.kd,
            ks: spec.ks,
            alpha: spec.alpha,
            diffuse: if spec.two_sided {
                Sidedness::TwoSided
            } else {
                Sidedness::OneSided
            },
            normalize_reflection: true,
        },
        light: match (spec.light, spec.lighting) {
            (Some(_), _) => LightDirection::Fixed,
            (None, LightingPreset::Headlight) => LightDirection::FromCamera,
            (None, LightingPreset::ThreePoint) => LightDirection::ThreePoint,
        },
        view: ViewDirection::TowardEye,
        term: ShadeTerm::Total,
        renormalize: spec.renormalize,
        keep_vertex_shading: false,
    };
    let render = RenderOptions {
        depth_test: true,
        background: spec.background,
        line_width: spec.edges.map_or(spec.line_width, |e| e.width),
        point_size: spec.point_size,
    };
    Ok((opts, render))
}

/// What [`prepare`] returns: the mesh to build the scene from (the input, or for an orthographic
/// view its copy in device coordinates) and the options, at the rendered size (the picture's
/// size times `ssaa`).
#[derive(Debug, Clone)]
pub struct Prepared<'a> {
    /// The mesh to draw: borrowed for perspective, an owned device-space copy for orthographic.
    pub mesh: std::borrow::Cow<'a, Mesh>,
    /// Scene options at the rendered size (`Projection::Identity` for orthographic).
    pub scene: SceneOptions,
    /// Depth test, background, line width and point size.
    pub render: RenderOptions,
}

/// The mesh and options that render `spec`'s picture at `ssaa` times its size.
///
/// Orthographic: with the camera's frame `(u, v, w)` at eye `O`, far distance `f` and
/// `s = (H / 2) / parallel_scale` (H the rendered height), point `P` goes to device
/// `(W/2 + s·((P-O)·u), H/2 + s·((P-O)·v), s·((P-O)·w + f) - 1)` -- a rotation, a uniform scale
/// and a shift, so normals keep their directions -- and is drawn with the identity projection;
/// file normals `N` become `(N·u, N·v, N·w)`, the headlight is `(0, 0, 1)`, a fixed light is
/// rotated like a normal, and the view direction is `(0, 0, 1)` everywhere. The default
/// parallel scale is the perspective view's half-height at the focus, over `zoom`.
pub fn prepare<'a>(mesh: &'a Mesh, spec: &ViewSpec) -> Result<Prepared<'a>, FramingError> {
    spec.validate()?;
    let colors = color_source(mesh, spec)?;
    prepare_framed(mesh, mesh, colors, spec)
}

/// [`prepare`] with the camera framed on `frame` and the colours given.
fn prepare_framed<'a>(
    mesh: &'a Mesh,
    frame: &Mesh,
    colors: ColorSource,
    spec: &ViewSpec,
) -> Result<Prepared<'a>, FramingError> {
    let view = view_framed(frame, colors, spec)?;
    let mesh = match &view.ortho {
        None => std::borrow::Cow::Borrowed(mesh),
        Some(ortho) => {
            let mut out = mesh.clone();
            ortho.apply(&mut out);
            std::borrow::Cow::Owned(out)
        }
    };
    Ok(Prepared {
        mesh,
        scene: view.scene,
        render: view.render,
    })
}

/// [`prepare`] without the mesh: the options, and for an orthographic view the map that takes
/// a mesh (the input, or any part of it) to the device coordinates the options expect, so that
/// a caller drawing the mesh in parts ([`crate::chunked`]) maps each part instead of copying
/// the whole mesh.
#[derive(Debug, Clone)]
pub struct PreparedView {
    /// Scene options at the rendered size (`Projection::Identity` for orthographic).
    pub scene: SceneOptions,
    /// Depth test, background, line width and point size.
    pub render: RenderOptions,
    /// Orthographic: what [`prepare`] applies to its copy of the mesh.
    pub ortho: Option<OrthoMap>,
}

/// The orthographic view's map to device coordinates ([`prepare`]'s formula): positions
/// rotated into the camera's frame, scaled and shifted; three-component normals rotated.
#[derive(Debug, Clone, Copy)]
pub struct OrthoMap {
    frame: crate::camera::CameraFrame,
    scale: f64,
    half_width: f64,
    half_height: f64,
    far: f64,
}

impl OrthoMap {
    /// Maps `mesh`'s positions and its three-component normals arrays in place.
    pub fn apply(&self, mesh: &mut Mesh) {
        let f = &self.frame;
        let rotate = |n: Vec3| [dot(n, f.u), dot(n, f.v), dot(n, f.w)];
        let (s, hw, hh) = (self.scale, self.half_width, self.half_height);
        // The pixel positions are any `f64`: `f64` storage whatever the input's.
        for p in mesh.positions.make_f64_mut() {
            let c = rotate(sub(*p, f.o));
            *p = [hw + s * c[0], hh + s * c[1], s * (c[2] + self.far) - 1.0];
        }
        for a in &mut mesh.point_arrays {
            if a.kind == ArrayKind::Normals && a.components == 3 {
                for t in a.values.make_f64_mut().chunks_exact_mut(3) {
                    let r = rotate([t[0], t[1], t[2]]);
                    t.copy_from_slice(&r);
                }
            }
        }
    }
}

/// [`prepare`]'s options and map, without touching the mesh.
pub fn prepare_view(mesh: &Mesh, spec: &ViewSpec) -> Result<PreparedView, FramingError> {
    spec.validate()?;
    let colors = color_source(mesh, spec)?;
    view_framed(mesh, colors, spec)
}

/// [`prepare_view`] with the camera framed on `frame` and the colours given.
fn view_framed(
    frame: &Mesh,
    colors: ColorSource,
    spec: &ViewSpec,
) -> Result<PreparedView, FramingError> {
    let width = spec.width * spec.ssaa;
    let height = spec.height * spec.ssaa;
    let (mut scene, render) = general_options_at(frame, colors, spec, width, height)?;
    if spec.projection == ProjectionKind::Perspective {
        return Ok(PreparedView {
            scene,
            render,
            ortho: None,
        });
    }
    let Projection::Camera(camera) = scene.projection else {
        unreachable!("general options use a camera")
    };
    let f = camera.frame();
    let dist = length(sub(camera.position, camera.focus));
    let framed = spec.view.is_some() || matches!(spec.camera, CameraSpec::Orbit { .. });
    let half_height = match spec.parallel_scale {
        Some(ps) if framed => ps / spec.zoom,
        Some(ps) => ps,
        // The zoom is already in the camera's distance.
        None => dist * (camera.angle / 2.0).tan(),
    };
    let s = (height as f64 / 2.0) / half_height;
    let (hw, hh) = (width as f64 / 2.0, height as f64 / 2.0);
    let rotate = |n: Vec3| [dot(n, f.u), dot(n, f.v), dot(n, f.w)];
    scene.projection = Projection::Identity;
    if let Some(l) = spec.light {
        scene.lighting.light_dir = normalize(rotate(normalize(l)));
    }
    Ok(PreparedView {
        scene,
        render,
        ortho: Some(OrthoMap {
            frame: f,
            scale: s,
            half_width: hw,
            half_height: hh,
            far: camera.far,
        }),
    })
}

/// The meshes drawn together as one, in the order given: points appended, triangles, lines and
/// vertices re-indexed, and each point array kept when every mesh has one of that name with the
/// same components (a mesh that lacks it drops it). Cell arrays are dropped, but which triangles
/// came from one cell is kept (each mesh's cell ids moved past the previous meshes'; a mesh
/// without cells gives each triangle its own), so [`add_edges`] draws the same edges.
pub fn combine(meshes: &[Mesh]) -> Result<Mesh, FramingError> {
    let Some(first) = meshes.first() else {
        return Err(FramingError::Empty);
    };
    if meshes.len() == 1 {
        return Ok(first.clone());
    }
    let mut out = Mesh {
        format: first.format.clone(),
        // `f32` storage stays so while every mesh has it (`extend_from` widens otherwise).
        positions: first.positions.empty_like(),
        ..Mesh::default()
    };
    for m in meshes {
        let base = u32::try_from(out.positions.len())
            .ok()
            .filter(|b| {
                b.checked_add(m.positions.len() as u32).is_some()
                    && m.positions.len() < u32::MAX as usize
            })
            .ok_or(FramingError::TooManyPoints)?;
        out.positions.extend_from(&m.positions);
        out.triangles
            .extend(m.triangles.iter().map(|t| t.map(|k| k + base)));
        out.lines
            .extend(m.lines.iter().map(|l| l.map(|k| k + base)));
        out.vertices.extend(m.vertices.iter().map(|k| k + base));
        let next_cell = out.triangle_cells.iter().max().map_or(0, |c| c + 1);
        if m.triangle_cells.len() == m.triangles.len() {
            out.triangle_cells
                .extend(m.triangle_cells.iter().map(|c| c.saturating_add(next_cell)));
        } else {
            out.triangle_cells
                .extend((0..m.triangles.len() as u32).map(|t| t.saturating_add(next_cell)));
        }
    }
    for a in &first.point_arrays {
        let parts: Option<Vec<&crate::mesh::DataArray>> = meshes
            .iter()
            .map(|m| {
                m.point_arrays
                    .iter()
                    .find(|b| b.name == a.name && b.components == a.components && b.kind == a.kind)
            })
            .collect();
        if let Some(parts) = parts {
            let mut merged = a.clone();
            merged.values = a.values.empty_like();
            for p in &parts {
                merged.values.extend_from(p.values.as_slice());
            }
            out.point_arrays.push(merged);
        }
    }
    Ok(out)
}

/// Draws `edges` (indices into the mesh the scene was built from, e.g. from
/// [`crate::geometry::edges::cell_edges`]) over the scene: each becomes a segment after the
/// scene's own segments, between two new points in `style`'s colour, lifted towards the viewer.
///
/// # The depth offset
/// Each edge's two ends keep their device x and y; their depth is `z + d` (larger z is nearer),
/// with one `d` per edge:
/// `d = (w / 2 + 1) * max(s_a, s_b) + 1e-9 * max(1, |z_a|, |z_b|)`, where `w` is the edge width
/// and `s_p` the steepest depth slope (`max(|dz/dx|, |dz/dy|)` of the device plane) of the drawn
/// triangles at point `p` (0 when none). A width-`w` segment's fragments lie at most `w / 2`
/// pixels across the edge's line, where a surface of slope `s` is at most `s w / 2` nearer:
/// so an edge shows over the triangles around it, at every angle (the `+ 1` pixel of margin
/// covers the other triangles at its ends, the last term the rounding of a face seen
/// head-on), and a surface more than `d` in front of it hides it. It is ParaView's
/// polygon-offset idea (the surface pushed back by its slope and a constant) applied to the
/// edges instead. An edge with an end that has no finite device position (behind the eye, or
/// not finite) is left out.
///
/// The edges are unlit (as every segment), opaque in a scene that has an opacity vector
/// ([`dress_scene`] sets the opacity after adding them, so there they take the spec's), and with
/// cell colours get the edge colour as their cell colour.
pub fn add_edges(scene: &mut Scene, edges: &[[u32; 2]], style: &EdgeStyle) {
    let device = &mut scene.device;
    let n = device.points.len();
    // The steepest depth slope of the drawn triangles at each point.
    let mut slope = vec![0.0f64; n];
    for t in &device.triangles {
        let [p0, p1, p2] = t.map(|k| device.points[k as usize]);
        let (ax, ay, az) = (
            p1.x - p0.x,
            p1.y - p0.y,
            p1.attrs[ATTR_Z] - p0.attrs[ATTR_Z],
        );
        let (bx, by, bz) = (
            p2.x - p0.x,
            p2.y - p0.y,
            p2.attrs[ATTR_Z] - p0.attrs[ATTR_Z],
        );
        let det = ax * by - bx * ay;
        if det == 0.0 {
            continue;
        }
        let dzdx = (az * by - bz * ay) / det;
        let dzdy = (ax * bz - bx * az) / det;
        let s = dzdx.abs().max(dzdy.abs());
        if !s.is_finite() {
            continue;
        }
        for &k in t {
            let k = k as usize;
            if s > slope[k] {
                slope[k] = s;
            }
        }
    }
    let color = style.color.map(|b| b as f64 / 255.0);
    let half = style.width as f64 / 2.0 + 1.0;
    let first_new = device.segments.len();
    device.points.reserve(2 * edges.len());
    device.segments.reserve(edges.len());
    for &[a, b] in edges {
        let (a, b) = (a as usize, b as usize);
        if a >= n || b >= n {
            continue;
        }
        let (pa, pb) = (device.points[a], device.points[b]);
        if !(pa.is_finite() && pb.is_finite()) {
            continue;
        }
        let (za, zb) = (pa.attrs[ATTR_Z], pb.attrs[ATTR_Z]);
        let d = half * slope[a].max(slope[b]) + 1e-9 * za.abs().max(zb.abs()).max(1.0);
        let base = device.points.len() as u32;
        for (p, z) in [(pa, za), (pb, zb)] {
            let mut attrs = p.attrs;
            attrs[ATTR_Z] = z + d;
            attrs[ATTR_R..ATTR_R + 3].copy_from_slice(&color);
            attrs[ATTR_SHADE] = 1.0;
            device.points.push(RasterVertex {
                x: p.x,
                y: p.y,
                attrs,
            });
        }
        device.segments.push([base, base + 1]);
    }
    let added = device.segments.len() - first_new;
    if let Some(cells) = &mut device.cell_colors {
        cells.segments.extend(std::iter::repeat_n(color, added));
    }
    if let Some(op) = &mut device.opacity {
        // Segments come after every triangle and before every point in the id order.
        let at = device.triangles.len() + first_new;
        op.splice(at..at, std::iter::repeat_n(1.0, added));
    }
}

/// The finishing touches a spec asks of a scene built from `mesh`: its cell edges (when
/// `spec.edges` is set; see [`add_edges`]) and its opacity (`spec.opacity` below 1 fills
/// [`crate::raster::DeviceScene::opacity`] with it for every primitive, edges included).
pub fn dress_scene(scene: &mut Scene, mesh: &Mesh, spec: &ViewSpec) {
    if let Some(style) = &spec.edges {
        let edges = crate::geometry::edges::cell_edges(mesh);
        add_edges(scene, &edges, style);
    }
    scene.device.opacity = (spec.opacity < 1.0).then(|| vec![spec.opacity; scene.primitives()]);
}

/// One input's own choices in a picture of several, over the shared view's (`None`: the
/// shared view's).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct InputStyle {
    /// One colour for this mesh (bytes).
    pub color: Option<[u8; 3]>,
    /// The array this mesh is coloured by (as [`ViewSpec::color_by`]); it overrides a shared
    /// solid colour.
    pub color_by: Option<String>,
    /// This mesh's opacity, in `[0, 1]`.
    pub opacity: Option<f64>,
    /// This mesh's edges: `Some(None)` none, `Some(Some(colour))` in that colour (at the shared
    /// edge width, else 1 pixel).
    pub edges: Option<Option<[u8; 3]>>,
}

impl InputStyle {
    /// The shared view with this input's choices put in; an input's own edge colour is drawn
    /// at the shared edges' width (1 pixel without shared edges).
    pub fn apply(&self, spec: &ViewSpec) -> ViewSpec {
        self.apply_with_width(spec, spec.edges.map_or(1, |e| e.width))
    }

    /// [`InputStyle::apply`] with the edge width a front end was given (`--edge-width`,
    /// `edge_width=`), which the shared view carries only when it draws edges itself: an
    /// input's own `edges` colour is drawn that wide, with or without the shared edges.
    pub fn apply_with_width(&self, spec: &ViewSpec, edge_width: u32) -> ViewSpec {
        let mut out = spec.clone();
        if let Some(by) = &self.color_by {
            out.color_by = Some(by.clone());
            out.color = None;
        }
        if let Some(c) = self.color {
            out.color = Some(c);
        }
        if let Some(a) = self.opacity {
            out.opacity = a;
        }
        match self.edges {
            None => {}
            Some(None) => out.edges = None,
            Some(Some(color)) => {
                out.edges = Some(EdgeStyle {
                    color,
                    width: edge_width,
                })
            }
        }
        out
    }
}

/// Why a picture of several inputs could not be set up: which input, and what.
#[derive(Debug, thiserror::Error)]
pub enum PictureError {
    /// The shared view or input `input`'s choices do not make a picture.
    #[error("{source}")]
    Framing {
        /// The input (0-based) the error is about, `None` for the shared view.
        input: Option<usize>,
        /// What is wrong.
        #[source]
        source: FramingError,
    },
    /// Input `input`'s scene could not be built.
    #[error("{source}")]
    Scene {
        /// The input (0-based).
        input: usize,
        /// What is wrong.
        #[source]
        source: crate::scene::SceneError,
    },
    /// The scenes could not be joined.
    #[error(transparent)]
    Concat(#[from] crate::raster::ConcatError),
}

/// A mesh holding only the corners of the bounding box of every input's finite points: what
/// the camera frames (`None` when no input has a finite point).
fn union_frame(meshes: &[&Mesh]) -> Option<Mesh> {
    let mut out: Option<(Vec3, Vec3)> = None;
    for m in meshes {
        if let Some((lo, hi)) = m.bounds() {
            out = Some(match out {
                None => (lo, hi),
                Some((l, h)) => (
                    [l[0].min(lo[0]), l[1].min(lo[1]), l[2].min(lo[2])],
                    [h[0].max(hi[0]), h[1].max(hi[1]), h[2].max(hi[2])],
                ),
            });
        }
    }
    out.map(|(lo, hi)| Mesh {
        positions: vec![lo, hi].into(),
        ..Mesh::default()
    })
}

/// Each input's colour source in a picture of several: its own array or colour, where inputs
/// coloured by arrays of one name and component share one map, over the union of their data
/// ranges (as ParaView shares one lookup table per array), unless a range is given.
pub fn input_color_sources(inputs: &[(&Mesh, ViewSpec)]) -> Result<Vec<ColorSource>, PictureError> {
    let choices = inputs
        .iter()
        .enumerate()
        .map(|(i, (m, s))| {
            color_choice(m, s).map_err(|source| PictureError::Framing {
                input: Some(i),
                source,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let key = |c: &ColorChoice| match c {
        ColorChoice::Field {
            name, component, ..
        } => Some((name.clone(), *component)),
        ColorChoice::Done(_) => None,
    };
    let mut shared: Vec<((String, Component), (f64, f64))> = Vec::new();
    for c in &choices {
        if let (Some(k), ColorChoice::Field { data_range, .. }) = (key(c), c) {
            match shared.iter_mut().find(|(sk, _)| *sk == k) {
                Some((_, r)) => *r = (r.0.min(data_range.0), r.1.max(data_range.1)),
                None => shared.push((k, *data_range)),
            }
        }
    }
    choices
        .into_iter()
        .zip(inputs)
        .enumerate()
        .map(|(i, (c, (_, spec)))| {
            let range = key(&c).and_then(|k| shared.iter().find(|(sk, _)| *sk == k).map(|x| x.1));
            c.resolve(spec, range)
                .map_err(|source| PictureError::Framing {
                    input: Some(i),
                    source,
                })
        })
        .collect()
}

/// The scene of several inputs drawn together, each with its own view spec (the shared one with
/// its [`InputStyle`] applied): the camera frames the union of every input's bounds (as
/// [`combine`] would), each input is built into its own scene ([`prepare`], the scene stage,
/// [`dress_scene`]), and the scenes are joined by [`crate::raster::DeviceScene::concat`] in the
/// order given. The shared view decides everything but the colour, opacity and edges. With the
/// same choices for every input, the image is the one of the [`combine`]d mesh, byte for byte
/// (edges and lines aside: there each input's edges follow its own lines).
pub fn scene_of_inputs(
    inputs: &[(&Mesh, ViewSpec)],
    spec: &ViewSpec,
) -> Result<(Scene, RenderOptions), PictureError> {
    let shared = |source| PictureError::Framing {
        input: None,
        source,
    };
    spec.validate().map_err(shared)?;
    for (i, (_, s)) in inputs.iter().enumerate() {
        s.validate().map_err(|source| PictureError::Framing {
            input: Some(i),
            source,
        })?;
    }
    let meshes: Vec<&Mesh> = inputs.iter().map(|(m, _)| *m).collect();
    let frame = union_frame(&meshes).ok_or(shared(FramingError::Empty))?;
    let colors = input_color_sources(inputs)?;
    let mut scenes = Vec::with_capacity(inputs.len());
    let mut render = None;
    for (i, ((mesh, ispec), colors)) in inputs.iter().zip(colors).enumerate() {
        let prepared = prepare_framed(mesh, &frame, colors, ispec).map_err(|source| {
            PictureError::Framing {
                input: Some(i),
                source,
            }
        })?;
        let mut scene = build_scene(&prepared.mesh, &prepared.scene)
            .map_err(|source| PictureError::Scene { input: i, source })?;
        dress_scene(&mut scene, &prepared.mesh, ispec);
        render.get_or_insert(prepared.render);
        scenes.push(scene);
    }
    let mut render = render.ok_or(shared(FramingError::Empty))?;
    // One segment width for the whole render: the widest any input asks for.
    render.line_width = inputs
        .iter()
        .map(|(_, s)| s.edges.map_or(s.line_width, |e| e.width))
        .max()
        .unwrap_or(render.line_width);
    let parts: Vec<crate::raster::DeviceScene> = scenes.iter().map(|s| s.device.clone()).collect();
    let device = crate::raster::DeviceScene::concat(&parts)?;
    let mut source_ids = Vec::new();
    let mut stats = crate::scene::SceneStats::default();
    let mut offset = 0u32;
    for (s, (m, _)) in scenes.iter().zip(inputs) {
        source_ids.extend(s.source_ids.iter().map(|k| k.saturating_add(offset)));
        offset = offset.saturating_add(m.triangles.len() as u32);
        let t = &s.stats;
        stats.input_triangles += t.input_triangles;
        stats.behind_eye += t.behind_eye;
        stats.nonfinite += t.nonfinite;
        stats.clamped_scalars += t.clamped_scalars;
        stats.input_segments += t.input_segments;
        stats.input_points += t.input_points;
        stats.dropped_segments += t.dropped_segments;
        stats.dropped_points += t.dropped_points;
        stats.computed_normals |= t.computed_normals;
    }
    Ok((
        Scene {
            device,
            source_ids,
            vertex_shading: None,
            stats,
            cache: Default::default(),
        },
        render,
    ))
}

/// The built-in demo scene's mesh: an isosurface of a smooth procedural field, made in memory.
pub fn demo_mesh(resolution: usize) -> Mesh {
    crate::generate::isosurface(resolution)
}

crate::named::named_enum!(MapName, "colour map", {
    Course => "course",
    Viridis => "viridis",
    Plasma => "plasma",
    Inferno => "inferno",
    Magma => "magma",
    Cividis => "cividis",
    Turbo => "turbo",
    Coolwarm => "coolwarm",
    Jet => "jet",
    Gray => "gray",
    ViridisR => "viridis_r",
    PlasmaR => "plasma_r",
    InfernoR => "inferno_r",
    MagmaR => "magma_r",
    CividisR => "cividis_r",
    TurboR => "turbo_r",
    CoolwarmR => "coolwarm_r",
    JetR => "jet_r",
    GrayR => "gray_r",
});

crate::named::named_enum!(ProjectionKind, "projection", {
    Perspective => "perspective",
    Orthographic => "orthographic",
});

crate::named::named_enum!(ViewPreset, "view", {
    Xy => "xy",
    Xz => "xz",
    Yz => "yz",
    Yx => "yx",
    Zx => "zx",
    Zy => "zy",
    Iso => "iso",
});

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camera_text_forms() {
        let p = |s: &str| s.parse::<CameraSpec>();
        assert_eq!(
            p("orbit:5/10"),
            Ok(CameraSpec::Orbit {
                frame: 5,
                frames: 10
            })
        );
        assert_eq!(
            p("orbit"),
            Ok(CameraSpec::Orbit {
                frame: 0,
                frames: 1000
            })
        );
        assert_eq!(
            p("focus=0,0,0:eye=1,2,3:angle=45"),
            Ok(CameraSpec::Explicit {
                eye: [1.0, 2.0, 3.0],
                focus: [0.0; 3],
                up: [0.0, 1.0, 0.0],
                angle: 45.0
            })
        );
        for bad in [
            "orbit:11/10",
            "orbitx",
            "eye=1,2,3",
            "eye=1,2:focus=0,0,0",
            "eye=nan,0,0:focus=0,0,0",
            "eye=0,0,1:focus=0,0,0:angle=180",
            "lens=1",
        ] {
            assert!(p(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn views_without_a_picture_are_refused() {
        let mesh = crate::generate::sphere(4);
        let ok = ViewSpec::default();
        assert!(general_options(&mesh, &ok).is_ok());
        let bad = [
            ViewSpec {
                ka: f64::NAN,
                ..ok.clone()
            },
            ViewSpec {
                ks: -1.0,
                ..ok.clone()
            },
            ViewSpec {
                alpha: f64::INFINITY,
                ..ok.clone()
            },
            ViewSpec {
                light: Some([0.0; 3]),
                ..ok.clone()
            },
            ViewSpec {
                camera: CameraSpec::Explicit {
                    eye: [0.0, 0.0, 50.0],
                    focus: [0.0; 3],
                    up: [0.0, 0.0, 2.0],
                    angle: 30.0,
                },
                ..ok.clone()
            },
        ];
        for spec in bad {
            let e = general_options(&mesh, &spec).unwrap_err();
            assert!(!e.to_string().contains("--"), "{e}");
        }
    }

    #[test]
    fn only_values_outside_the_closed_range_count_as_clamped() {
        // Scalars 1, 2, 3 on three points: their own range [1, 3] clamps none; [1, 2.5] clamps
        // the 3; [1.5, 2.5] clamps the 1 and the 3.
        let mut mesh = Mesh {
            positions: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]].into(),
            triangles: vec![[0, 1, 2]],
            ..Mesh::default()
        };
        mesh.point_arrays.push(crate::mesh::DataArray {
            name: "s".into(),
            kind: ArrayKind::Scalars,
            data_type: crate::mesh::ScalarType::F64,
            components: 1,
            values: vec![1.0, 2.0, 3.0].into(),
        });
        let count = |range| {
            let spec = ViewSpec {
                range,
                color_map: Some(MapName::Viridis),
                ..ViewSpec::default()
            };
            clamped_scalars(&mesh, &spec).unwrap().unwrap().0
        };
        assert_eq!(count(None), 0);
        assert_eq!(count(Some((1.0, 2.5))), 1);
        assert_eq!(count(Some((1.5, 2.5))), 2);
    }
}
