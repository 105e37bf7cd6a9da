//! General rendering setup: a mesh and a user's view choices (size, camera, shading, colouring,
//! light, material) in; the [`SceneOptions`] and [`RenderOptions`] that render it out.
//!
//! The same machinery as the course presets, with defaults a general user expects: the whole
//! mesh in view, lit from the camera, coloured by its first point scalar.

use crate::camera::{get_camera, Camera};
use crate::color_map::ColorMap;
use crate::math::{add, length, normalize, scale, sub, Vec3};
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

/// Errors in a view specification.
#[derive(Debug, thiserror::Error)]
pub enum FramingError {
    #[error("the mesh has no point or cell array named {0:?}")]
    NoSuchArray(String),
    #[error("the mesh has no finite points to frame")]
    Empty,
    #[error("the camera's eye and focus coincide")]
    EyeAtFocus,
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

/// The camera a spec asks for.
pub fn camera_for(mesh: &Mesh, spec: &ViewSpec) -> Result<Camera, FramingError> {
    match spec.camera {
        CameraSpec::Orbit { frame, frames } => {
            let (lo, hi) = mesh.bounds().ok_or(FramingError::Empty)?;
            let center = scale(add(lo, hi), 0.5);
            let radius = length(sub(hi, lo)) / 2.0;
            Ok(orbit_camera(center, radius, frame, frames))
        }
        CameraSpec::Explicit {
            eye,
            focus,
            up,
            angle,
        } => {
            if eye == focus {
                return Err(FramingError::EyeAtFocus);
            }
            let dist = length(sub(eye, focus));
            let radius = mesh
                .bounds()
                .map(|(lo, hi)| {
                    length(sub(hi, lo)) / 2.0 + length(sub(scale(add(lo, hi), 0.5), focus))
                })
                .unwrap_or(dist);
            Ok(Camera {
                near: (dist - radius * 1.5).max(dist * 1e-3),
                far: dist + radius * 1.5,
                angle: angle.to_radians(),
                position: eye,
                focus,
                up,
            })
        }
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

/// Scene and render options for a general render of `mesh`.
pub fn general_options(
    mesh: &Mesh,
    spec: &ViewSpec,
) -> Result<(SceneOptions, RenderOptions), FramingError> {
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
