//! General rendering setup: a mesh and a user's view choices (size, camera, shading, colouring,
//! light, material) in; the [`SceneOptions`] and [`RenderOptions`] that render it out.
//!
//! The same machinery as the course presets, with defaults a general user expects: the whole
//! mesh in view, lit from the camera, coloured by its first point scalar.

use crate::camera::{get_camera, Camera};
use crate::color_map::ColorMap;
use crate::math::{add, cross, length, normalize, scale, sub, Vec3};
use crate::mesh::{ArrayKind, Mesh};
use crate::render::RenderOptions;
use crate::scene::{
    ArraySelector, Association, ColorSource, Component, LightDirection, Projection, SceneOptions,
    ShadingMode, ViewDirection,
};
use crate::shade::{LightingParameters, ShadeTerm, Sidedness};

/// Where the camera is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CameraSpec {
    /// Frame `frame` of `frames` on the course's path, scaled to the mesh's bounding sphere.
    Orbit { frame: i64, frames: i64 },
    /// An explicit camera; `angle` is the vertical field of view in degrees.
    Explicit {
        eye: Vec3,
        focus: Vec3,
        up: Vec3,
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

/// Named colour maps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MapName {
    /// The course's map over [1, 6) (rescaled to --range when given).
    Course,
    #[default]
    Viridis,
    Gray,
}

/// A general user's view choices.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewSpec {
    pub width: usize,
    pub height: usize,
    pub camera: CameraSpec,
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
    pub ka: f64,
    pub kd: f64,
    pub ks: f64,
    pub alpha: f64,
    pub two_sided: bool,
    pub renormalize: bool,
    pub background: [u8; 3],
    /// Width of segments in pixels.
    pub line_width: u32,
    /// Side of the square drawn for each point, in pixels.
    pub point_size: u32,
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
            ka: 0.3,
            kd: 0.7,
            ks: 0.5,
            alpha: 20.0,
            two_sided: true,
            renormalize: true,
            background: [0, 0, 0],
            line_width: 1,
            point_size: 1,
        }
    }
}

/// Errors in a view specification. The messages name the spec's fields (`ka`, `light`, ...),
/// never a program's options: a command line adds its own hints.
#[derive(Debug, thiserror::Error)]
pub enum FramingError {
    #[error("the mesh has no point or cell array named {0:?}")]
    NoSuchArray(String),
    #[error("the mesh has no finite points to frame")]
    Empty,
    #[error("the camera's eye and focus coincide (or are too close to tell apart)")]
    EyeAtFocus,
    #[error("the camera's up vector {up:?} is zero or parallel to its view direction: the picture would have no vertical")]
    UpParallel { up: Vec3 },
    #[error("{name} = {value}: {why}")]
    BadNumber {
        /// The field: `ka`, `kd`, `ks`, `alpha`, `angle`.
        name: &'static str,
        value: f64,
        why: &'static str,
    },
    #[error("the light direction {0:?} has no direction (zero length, or too small or large to normalise)")]
    BadLight(Vec3),
    #[error("the mesh's coordinates are out of the range meshshot can frame (bounding box {lo:?} to {hi:?}): {why}")]
    OutOfRange {
        lo: Vec3,
        hi: Vec3,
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
    match spec.camera {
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
    let (array, association, component, explicit) = match &spec.color_by {
        Some(text) => {
            let sel: ArraySelector = text
                .parse()
                .map_err(|_| FramingError::NoSuchArray(text.clone()))?;
            let (assoc, a) = sel
                .find(mesh)
                .ok_or_else(|| FramingError::NoSuchArray(sel.name.clone()))?;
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
        return Ok(ColorSource::Constant([0.8, 0.8, 0.8]));
    };
    if array.kind == ArrayKind::ColorScalars && array.components >= 3 && !explicit {
        let name = array.name.clone();
        return Ok(match association {
            Association::Point => ColorSource::PointColors { name },
            Association::Cell => ColorSource::CellColors { name },
        });
    }
    let data_range = component.range(array).unwrap_or((0.0, 1.0));
    let in_course_range = data_range.0 >= 1.0 && data_range.1 < 6.0;
    let map_name = spec
        .color_map
        .unwrap_or(if in_course_range && spec.range.is_none() {
            MapName::Course
        } else {
            MapName::Viridis
        });
    let base = match map_name {
        MapName::Course => ColorMap::course(),
        MapName::Viridis => ColorMap::viridis(),
        MapName::Gray => ColorMap::gray(),
    };
    let map = match (spec.range, map_name) {
        (Some((lo, hi)), _) => base.rescaled(lo, hi),
        (None, MapName::Course) => base,
        (None, _) => {
            let (lo, hi) = data_range;
            base.rescaled(lo, if hi > lo { hi } else { lo + 1.0 })
        }
    };
    Ok(ColorSource::Field {
        name: array.name.clone(),
        association,
        component,
        map,
    })
}

/// How many of the colouring scalars lie outside the colour map's range (NaN included), and
/// the range: the ones whose colour was clamped to an end of the map. A value equal to an end
/// maps to that end's colour exactly and is not counted (the data's own range never clamps).
pub fn clamped_scalars(
    mesh: &Mesh,
    spec: &ViewSpec,
) -> Result<Option<(usize, f64, f64)>, FramingError> {
    // The values the colour map sees, and the map: a named point scalar (course-style) or any
    // point / cell field by its component (magnitude by default).
    let (array, component, map) = match color_source(mesh, spec)? {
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
        _ => return Ok(None),
    };
    let Some(array) = array else {
        return Ok(None);
    };
    if let Component::Index(k) = component {
        if k >= array.components {
            return Ok(None);
        }
    }
    let (lo, hi) = map.range();
    let n = (0..array.tuples())
        .map(|t| component.value(array.tuple(t)))
        .filter(|v| v.is_nan() || *v < lo || *v > hi)
        .count();
    Ok(Some((n, lo, hi)))
}

/// Scene and render options for a general render of `mesh`.
pub fn general_options(
    mesh: &Mesh,
    spec: &ViewSpec,
) -> Result<(SceneOptions, RenderOptions), FramingError> {
    spec.validate()?;
    let camera = camera_for(mesh, spec)?;
    let opts = SceneOptions {
        width: spec.width,
        height: spec.height,
        projection: Projection::Camera(camera),
        colors: color_source(mesh, spec)?,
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
        light: if spec.light.is_some() {
            LightDirection::Fixed
        } else {
            LightDirection::FromCamera
        },
        view: ViewDirection::TowardEye,
        term: ShadeTerm::Total,
        renormalize: spec.renormalize,
        keep_vertex_shading: false,
    };
    let render = RenderOptions {
        depth_test: true,
        background: spec.background,
        line_width: spec.line_width,
        point_size: spec.point_size,
    };
    Ok((opts, render))
}

/// The built-in demo scene's mesh: an isosurface of a smooth procedural field, made in memory.
pub fn demo_mesh(resolution: usize) -> Mesh {
    crate::generate::isosurface(resolution)
}

crate::named::named_enum!(MapName, "colour map", {
    Course => "course",
    Viridis => "viridis",
    Gray => "gray",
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
            positions: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            triangles: vec![[0, 1, 2]],
            ..Mesh::default()
        };
        mesh.point_arrays.push(crate::mesh::DataArray {
            name: "s".into(),
            kind: ArrayKind::Scalars,
            data_type: crate::mesh::ScalarType::F64,
            components: 1,
            values: vec![1.0, 2.0, 3.0],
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
