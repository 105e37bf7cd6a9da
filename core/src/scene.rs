//! Scene: a [`Mesh`] plus a mapping or camera, a colour source and a shading setup in;
//! device-space triangles with per-vertex colour, normal and shade, ready to rasterize, out.
//!
//! This is the only place where "which course project" matters.

use crate::camera::{to_device, Camera};
use crate::color_map::{ColorMap, Lookup};
use crate::math::{normalize, scale, sub, Mat4, Vec3};
use crate::mesh::{ArrayKind, DataArray, Mesh, Point, Real, Slice, Values};
use crate::raster::{
    CellColors, DeviceScene, RasterVertex, ATTR_NX, ATTR_R, ATTR_SHADE, ATTR_Z, N_ATTRS,
};
use crate::shade::{
    shade_lights, shade_lights_term, three_point_lights, LightingParameters, Lights,
    ShadeComponents, ShadeTerm,
};
use crate::{with_coords, with_slice, with_values};
use rayon::prelude::*;
use std::mem::MaybeUninit;

pub use crate::raster::PixelShader;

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

/// Where each vertex's (or each cell's) colour comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum ColorSource {
    /// A one-component point scalar through a colour map. `name: None` takes the first scalar.
    /// (A named array with more components is read at its first component; [`ColorSource::Field`]
    /// picks the magnitude or any component.)
    Scalar {
        /// The array's name.
        name: Option<String>,
        /// The colour map.
        map: ColorMap,
        /// Course mode: cast the scalar to `f32` first and treat a value outside the map's range
        /// as an error naming the point.
        course: bool,
    },
    /// A point or cell array through a colour map, by its magnitude or one component (as
    /// ParaView colours by an array). Point data is interpolated across each primitive; cell
    /// data colours every triangle, segment and point of its cell flat, as VTK does.
    Field {
        /// The array's name.
        name: String,
        /// Point or cell data.
        association: Association,
        /// Which value of a tuple (a one-component array's value is its own magnitude).
        component: Component,
        /// The colour map.
        map: ColorMap,
    },
    /// A point array of colours in [0, 1] (3 or 4 components; the 4th is ignored). Byte-typed
    /// arrays (`unsigned_char`) are divided by 255, except `COLOR_SCALARS`, which the readers
    /// store in [0, 1] already.
    PointColors {
        /// The array's name.
        name: String,
    },
    /// A cell array of colours, read as [`ColorSource::PointColors`] reads point colours: every
    /// primitive of a cell drawn flat in the cell's colour.
    CellColors {
        /// The array's name.
        name: String,
    },
    /// One colour for every vertex.
    Constant([f64; 3]),
}

/// Whether an array holds one tuple per point or one per input cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Association {
    /// `POINT_DATA`: one tuple per position.
    #[default]
    Point,
    /// `CELL_DATA`: one tuple per input cell ([`Mesh::triangle_cells`], [`Mesh::line_cells`],
    /// [`Mesh::vertex_cells`] say which cell each primitive came from).
    Cell,
}

/// Which value of an array's tuple colours: its magnitude (the default, as ParaView) or one
/// component. Parsed from `magnitude` (or `mag`), `x`, `y`, `z` (components 0, 1, 2) or a
/// component number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Component {
    /// `sqrt(v0^2 + v1^2 + ...)`, summed in component order; for a one-component array the
    /// value itself (so negative scalars stay negative).
    #[default]
    Magnitude,
    /// Component `k` (0-based).
    Index(usize),
}

impl Component {
    /// The value of one tuple.
    #[inline]
    pub fn value(self, tuple: Slice<'_>) -> f64 {
        with_slice!(tuple, |t| self.value_of(t))
    }

    /// The value of one tuple in its storage width (read as `f64`).
    #[inline(always)]
    pub fn value_of<T: Real>(self, tuple: &[T]) -> f64 {
        match self {
            Component::Index(k) => tuple[k].wide(),
            Component::Magnitude if tuple.len() == 1 => tuple[0].wide(),
            Component::Magnitude => tuple
                .iter()
                .map(|v| {
                    let v = v.wide();
                    v * v
                })
                .sum::<f64>()
                .sqrt(),
        }
    }

    /// Smallest and largest finite value over `arr`'s tuples (`None`: none, or a component the
    /// array does not have).
    pub fn range(self, arr: &DataArray) -> Option<(f64, f64)> {
        if let Component::Index(k) = self {
            if k >= arr.components {
                return None;
            }
        }
        let (n, c) = (arr.tuples(), arr.components);
        with_values!(&arr.values, |values| {
            let mut out: Option<(f64, f64)> = None;
            for t in 0..n {
                let v = self.value_of(&values[t * c..(t + 1) * c]);
                if v.is_finite() {
                    out = Some(match out {
                        None => (v, v),
                        Some((lo, hi)) => (lo.min(v), hi.max(v)),
                    });
                }
            }
            out
        })
    }
}

/// A component that is not `magnitude`, `x`, `y`, `z` or a number.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown component {0:?} (expected magnitude, x, y, z or a component number)")]
pub struct ParseComponentError(pub String);

impl std::str::FromStr for Component {
    type Err = ParseComponentError;
    fn from_str(s: &str) -> Result<Component, ParseComponentError> {
        match s.to_ascii_lowercase().as_str() {
            "magnitude" | "mag" => Ok(Component::Magnitude),
            "x" => Ok(Component::Index(0)),
            "y" => Ok(Component::Index(1)),
            "z" => Ok(Component::Index(2)),
            n => n
                .parse()
                .map(Component::Index)
                .map_err(|_| ParseComponentError(s.to_string())),
        }
    }
}

impl std::fmt::Display for Component {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Component::Magnitude => f.write_str("magnitude"),
            Component::Index(k) => write!(f, "{k}"),
        }
    }
}

/// An array chosen by name and component, as `--color-by` writes it: `NAME`, `NAME:x`,
/// `NAME:2` or `NAME:magnitude`. The text after the last `:` is a component only when it
/// parses as one; otherwise the whole text is the name (names may contain `:`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArraySelector {
    /// The array's name.
    pub name: String,
    /// Which value of its tuples.
    pub component: Component,
}

impl ArraySelector {
    /// The array: the point array of that name, else the cell array of that name.
    pub fn find<'m>(&self, mesh: &'m Mesh) -> Option<(Association, &'m DataArray)> {
        if let Some(a) = mesh.point_array(&self.name) {
            return Some((Association::Point, a));
        }
        mesh.cell_arrays
            .iter()
            .find(|a| a.name == self.name)
            .map(|a| (Association::Cell, a))
    }
}

/// An empty array name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("an array name is needed (NAME, NAME:x|y|z|N|magnitude)")]
pub struct EmptyArrayName;

impl std::str::FromStr for ArraySelector {
    type Err = EmptyArrayName;
    fn from_str(s: &str) -> Result<ArraySelector, EmptyArrayName> {
        if let Some((name, comp)) = s.rsplit_once(':') {
            if let (false, Ok(component)) = (name.is_empty(), comp.parse::<Component>()) {
                return Ok(ArraySelector {
                    name: name.to_string(),
                    component,
                });
            }
        }
        if s.is_empty() {
            return Err(EmptyArrayName);
        }
        Ok(ArraySelector {
            name: s.to_string(),
            component: Component::Magnitude,
        })
    }
}

impl std::fmt::Display for ArraySelector {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}", self.name, self.component)
    }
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
    /// VTK's three-point light kit, fixed to the camera ([`crate::shade`]'s module docs); with
    /// no camera (pixel space) the device frame is the camera's.
    ThreePoint,
}

/// Everything that turns a mesh into a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneOptions {
    /// Image width in pixels (1 to 32768).
    pub width: usize,
    /// Image height in pixels (1 to 32768).
    pub height: usize,
    /// How positions become pixel coordinates.
    pub projection: Projection,
    /// Where each vertex's colour comes from.
    pub colors: ColorSource,
    /// Every triangle takes the colour of its first vertex (1C, 1D phases 1 and 2).
    pub flat_color: bool,
    /// How shade is computed and where.
    pub shading: ShadingMode,
    /// The material and light constants.
    pub lighting: LightingParameters,
    /// Where `L` comes from.
    pub light: LightDirection,
    /// Where `V` comes from.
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

/// What building the scene dropped.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SceneStats {
    /// Triangles in the mesh.
    pub input_triangles: usize,
    /// Triangles with a corner at or behind the eye (w <= 0).
    pub behind_eye: usize,
    /// Triangles with a non-finite device coordinate or attribute.
    pub nonfinite: usize,
    /// Scalars outside the colour map's range, clamped (general mode only): per point, or per
    /// primitive for cell data.
    pub clamped_scalars: usize,
    /// Segments in the mesh.
    pub input_segments: usize,
    /// Points to draw in the mesh (vertex cells).
    pub input_points: usize,
    /// Segments dropped: an end at or behind the eye, or not finite.
    pub dropped_segments: usize,
    /// Points dropped: at or behind the eye, or not finite.
    pub dropped_points: usize,
    /// Vertex normals computed because the mesh had none.
    pub computed_normals: bool,
}

/// Device-space triangles ready for the rasterizer, in input order, and what building them
/// dropped. Derefs to its [`DeviceScene`] (what the raster stage reads), so `scene.points`,
/// `scene.triangle(i)` and `render(&scene, ..)` work on it directly.
#[derive(Debug, Clone)]
pub struct Scene {
    /// What the rasterizer draws.
    pub device: DeviceScene,
    /// For each surviving triangle, its index in the mesh (for traces).
    pub source_ids: Vec<u32>,
    /// Per point shading components, when asked for (traces).
    pub vertex_shading: Option<Vec<ShadeComponents>>,
    /// What was dropped or computed.
    pub stats: SceneStats,
    /// What [`build_scene_into`] keeps from frame to frame to skip work that does not change
    /// (see [`SceneCache`]); `SceneCache::default()` is always correct.
    pub cache: SceneCache,
}

impl std::ops::Deref for Scene {
    type Target = DeviceScene;
    fn deref(&self) -> &DeviceScene {
        &self.device
    }
}

impl std::ops::DerefMut for Scene {
    fn deref_mut(&mut self) -> &mut DeviceScene {
        &mut self.device
    }
}

/// Errors building a scene: a missing array, or a course-mode scalar outside the map.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// No point scalar (of that name, with enough tuples).
    #[error("the mesh has no point scalar{}", .0.as_ref().map(|n| format!(" named {n:?}")).unwrap_or_default())]
    MissingScalar(Option<String>),
    /// No point colour array of that name with 3 or 4 components.
    #[error("the mesh has no point colour array named {0:?} with 3 or 4 components")]
    MissingColors(String),
    /// Course mode: a scalar outside the map's range.
    #[error("point {point}: scalar {name} = {value} is outside the course's colour map range [{lo}, {hi})")]
    ScalarOutOfRange {
        /// The point's index.
        point: usize,
        /// The scalar's name.
        name: String,
        /// Its value (as the map sees it).
        value: f64,
        /// The map's range.
        lo: f64,
        /// The end of the map's range (excluded).
        hi: f64,
    },
    /// A triangle with a corner index beyond the points.
    #[error("triangle {triangle} refers to point {index}, but the mesh has {points} points")]
    IndexOutOfRange {
        /// The triangle's index in the mesh.
        triangle: usize,
        /// The bad index.
        index: u32,
        /// How many points there are.
        points: usize,
    },
    /// Width or height 0 or beyond 32768.
    #[error("image size {0}x{1} is not usable (each side must be 1 to 32768 pixels)")]
    BadSize(usize, usize),
    /// No point (or cell) array of that name with a tuple for every point (or a tuple).
    #[error("the mesh has no {} array named {name:?}{}", assoc_name(*.association), if *.association == Association::Point { " with a tuple per point" } else { "" })]
    MissingArray {
        /// The array's name.
        name: String,
        /// Point or cell data.
        association: Association,
    },
    /// A component beyond the array's.
    #[error("array {name:?} has {components} components, so it has no component {component}")]
    NoSuchComponent {
        /// The array's name.
        name: String,
        /// The component asked for.
        component: usize,
        /// How many it has.
        components: usize,
    },
    /// Colouring by cell data, but the mesh does not say which cell a primitive came from, or
    /// names a cell the array has no tuple for.
    #[error("{kind} {index} has no cell in array {name:?} ({detail})")]
    NoCell {
        /// `triangle`, `segment` or `point`.
        kind: &'static str,
        /// The primitive's index in the mesh.
        index: usize,
        /// The cell array's name.
        name: String,
        /// What is missing.
        detail: String,
    },
    /// A segment or a drawn point with an index beyond the points.
    #[error("{kind} {primitive} refers to point {index}, but the mesh has {points} points")]
    PrimitiveIndexOutOfRange {
        /// `segment` or `point`.
        kind: &'static str,
        /// The primitive's index in the mesh.
        primitive: usize,
        /// The bad index.
        index: u32,
        /// How many points there are.
        points: usize,
    },
}

fn assoc_name(a: Association) -> &'static str {
    match a {
        Association::Point => "point",
        Association::Cell => "cell",
    }
}

/// How one tuple of an array becomes a colour, resolved once (the divisor chosen, the component
/// checked).
enum TupleColor<'a> {
    /// Colours as stored (divided by 255 for bytes).
    Rgb { arr: &'a DataArray, div: f64 },
    /// A value through a colour map.
    Mapped {
        arr: &'a DataArray,
        map: &'a ColorMap,
        component: Component,
    },
}

impl<'a> TupleColor<'a> {
    /// A colour array (3 or 4 components): bytes are divided by 255, except `COLOR_SCALARS`,
    /// which the readers store in [0, 1] already.
    fn rgb(arr: &'a DataArray) -> Option<TupleColor<'a>> {
        if arr.components != 3 && arr.components != 4 {
            return None;
        }
        let bytes = matches!(
            arr.data_type,
            crate::mesh::ScalarType::U8 | crate::mesh::ScalarType::I8
        );
        let div = if bytes && arr.kind != ArrayKind::ColorScalars {
            255.0
        } else {
            1.0
        };
        Some(TupleColor::Rgb { arr, div })
    }

    fn mapped(
        arr: &'a DataArray,
        map: &'a ColorMap,
        component: Component,
    ) -> Result<TupleColor<'a>, SceneError> {
        match component {
            Component::Index(k) if k >= arr.components => Err(SceneError::NoSuchComponent {
                name: arr.name.clone(),
                component: k,
                components: arr.components,
            }),
            _ if arr.components == 0 => Err(SceneError::NoSuchComponent {
                name: arr.name.clone(),
                component: 0,
                components: 0,
            }),
            _ => Ok(TupleColor::Mapped {
                arr,
                map,
                component,
            }),
        }
    }

    /// Tuple `i`'s colour in [0, 1], and whether its value was outside the map (clamped).
    #[inline(always)]
    fn at(&self, i: usize) -> ([f64; 3], bool) {
        with_values!(&self.array().values, |v| self.at_in(v, i))
    }

    /// [`TupleColor::at`] with the array's values given in their storage width (`values` is
    /// `self.array().values`), so that a loop matches on the storage once.
    #[inline(always)]
    fn at_in<T: Real>(&self, values: &[T], i: usize) -> ([f64; 3], bool) {
        match self {
            TupleColor::Rgb { arr, div } => {
                let b = i * arr.components;
                let t = [values[b].wide(), values[b + 1].wide(), values[b + 2].wide()];
                if *div == 1.0 {
                    (t, false)
                } else {
                    ([t[0] / div, t[1] / div, t[2] / div], false)
                }
            }
            TupleColor::Mapped {
                arr,
                map,
                component,
            } => {
                let c = arr.components;
                match map.lookup(component.value_of(&values[i * c..(i + 1) * c])) {
                    Lookup::Inside(c) => (c, false),
                    Lookup::Clamped(c) => (c, true),
                }
            }
        }
    }

    fn array(&self) -> &'a DataArray {
        match self {
            TupleColor::Rgb { arr, .. } | TupleColor::Mapped { arr, .. } => arr,
        }
    }
}

/// Where each point's colour comes from, resolved once (the array looked up, the divisor chosen).
enum PointColors<'a> {
    Constant([f64; 3]),
    /// A colour array (`TupleColor::Rgb`'s fields; flat here, so that the per-point match
    /// stays one level).
    Rgb {
        arr: &'a DataArray,
        div: f64,
    },
    /// A value through a map (`TupleColor::Mapped`'s fields).
    Mapped {
        arr: &'a DataArray,
        map: &'a ColorMap,
        component: Component,
    },
    Scalar {
        arr: &'a DataArray,
        map: &'a ColorMap,
        course: bool,
    },
}

impl<'a> From<TupleColor<'a>> for PointColors<'a> {
    fn from(t: TupleColor<'a>) -> PointColors<'a> {
        match t {
            TupleColor::Rgb { arr, div } => PointColors::Rgb { arr, div },
            TupleColor::Mapped {
                arr,
                map,
                component,
            } => PointColors::Mapped {
                arr,
                map,
                component,
            },
        }
    }
}

impl<'a> PointColors<'a> {
    fn new(mesh: &'a Mesh, source: &'a ColorSource) -> Result<PointColors<'a>, SceneError> {
        let n = mesh.positions.len();
        let point_array = |name: &str| mesh.point_array(name).filter(|a| a.tuples() >= n);
        match source {
            ColorSource::Constant(c) => Ok(PointColors::Constant(*c)),
            // Cell colours replace these on every primitive; the points keep black.
            ColorSource::CellColors { .. }
            | ColorSource::Field {
                association: Association::Cell,
                ..
            } => Ok(PointColors::Constant([0.0; 3])),
            ColorSource::PointColors { name } => point_array(name)
                .and_then(TupleColor::rgb)
                .map(PointColors::from)
                .ok_or_else(|| SceneError::MissingColors(name.clone())),
            ColorSource::Field {
                name,
                association: Association::Point,
                component,
                map,
            } => {
                let arr = point_array(name).ok_or_else(|| SceneError::MissingArray {
                    name: name.clone(),
                    association: Association::Point,
                })?;
                TupleColor::mapped(arr, map, *component).map(PointColors::from)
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
        with_values!(&arr.values, |v| Self::scalar_in(
            v,
            arr.components,
            course,
            i
        ))
    }

    /// [`PointColors::scalar`] with the array's values in their storage width.
    #[inline(always)]
    fn scalar_in<T: Real>(values: &[T], components: usize, course: bool, i: usize) -> f64 {
        let raw = values[i * components].wide();
        if course {
            raw as f32 as f64
        } else {
            raw
        }
    }

    /// The colours of points `start..start + out.len()` into `out`, as [`PointColors::at`]
    /// gives them, with one `match` (colour kind, storage width) for the run; returns how many
    /// were clamped.
    fn batch(&self, start: usize, out: &mut [[f64; 3]]) -> usize {
        #[inline(always)]
        fn run(
            out: &mut [[f64; 3]],
            start: usize,
            at: impl Fn(usize) -> ([f64; 3], bool),
        ) -> usize {
            let mut clamped = 0;
            for (k, o) in out.iter_mut().enumerate() {
                let (c, cl) = at(start + k);
                *o = c;
                clamped += usize::from(cl);
            }
            clamped
        }
        match self {
            PointColors::Constant(c) => {
                out.fill(*c);
                0
            }
            PointColors::Rgb { arr, div } => {
                let t = TupleColor::Rgb { arr, div: *div };
                with_values!(&arr.values, |v| run(out, start, |i| t.at_in(v, i)))
            }
            PointColors::Mapped {
                arr,
                map,
                component,
            } => {
                let t = TupleColor::Mapped {
                    arr,
                    map,
                    component: *component,
                };
                with_values!(&arr.values, |v| run(out, start, |i| t.at_in(v, i)))
            }
            PointColors::Scalar { arr, map, course } => {
                let (c, course) = (arr.components, *course);
                with_values!(&arr.values, |v| run(out, start, |i| {
                    match map.lookup(Self::scalar_in(v, c, course, i)) {
                        Lookup::Inside(c) => (c, false),
                        Lookup::Clamped(c) => (c, true),
                    }
                }))
            }
        }
    }

    /// Point `i`'s colour in [0, 1], and whether its scalar was outside the map (clamped).
    #[inline(always)]
    fn at(&self, i: usize) -> ([f64; 3], bool) {
        match self {
            PointColors::Constant(c) => (*c, false),
            PointColors::Rgb { arr, div } => TupleColor::Rgb { arr, div: *div }.at(i),
            PointColors::Mapped {
                arr,
                map,
                component,
            } => TupleColor::Mapped {
                arr,
                map,
                component: *component,
            }
            .at(i),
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

/// What [`build_scene_into`] keeps in a [`Scene`] between frames: the points' colours through a
/// colour map, which a movie's frames share (the mesh, its scalar and the map stay; only the
/// camera moves). The colours are reused only when everything they are computed from is the
/// same, compared bit for bit: the map, the course flag or the component, and every value the
/// lookups read (a copy is kept). So a reused scene given another mesh, another array, changed
/// values or another map computes its colours afresh: the cache cannot go stale. The table is
/// made on the second frame of the same array (its address and length, a hint only), so a scene
/// built once holds no copy.
#[derive(Clone, Default)]
pub struct SceneCache {
    /// The address, length and point count of the array the last frame coloured from.
    hint: Option<(usize, usize, usize)>,
    table: Option<ColorTable>,
}

impl std::fmt::Debug for SceneCache {
    /// A summary: the table holds a value and a colour per point.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SceneCache")
            .field("colors", &self.table.as_ref().map(|t| t.colors.len()))
            .finish()
    }
}

/// The colours of every point and what they were computed from.
#[derive(Debug, Clone)]
struct ColorTable {
    key: ColorKey,
    /// The array's values the lookups read (`values[..points * components]`), in their
    /// storage width.
    values: Values,
    colors: Vec<[f64; 3]>,
    /// How many points were clamped by the map.
    clamped: usize,
}

/// The lookup a colour table was made by, besides the array's values.
#[derive(Debug, Clone)]
struct ColorKey {
    points: usize,
    components: usize,
    /// `Some(course)` for [`PointColors::Scalar`], `None` for [`PointColors::Mapped`].
    course: Option<bool>,
    component: Component,
    map: ColorMap,
}

impl ColorKey {
    /// The same lookup: every field equal, the map's numbers bit for bit as well (`==` alone
    /// takes 0 for -0; it is kept so that a field the map may gain is compared too).
    fn same(&self, other: &ColorKey) -> bool {
        let bits = |a: &[f64], b: &[f64]| same_bits(a, b);
        let rows = |a: &[[f64; 3]], b: &[[f64; 3]]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| bits(x, y))
        };
        self.points == other.points
            && self.components == other.components
            && self.course == other.course
            && self.component == other.component
            && self.map.scheme == other.map.scheme
            && self.map.log == other.map.log
            && bits(&self.map.breakpoints, &other.map.breakpoints)
            && rows(&self.map.colors, &other.map.colors)
            && self.map == other.map
    }
}

/// The same storage width, equal lengths and equal bits (a copy in another width is not the
/// same: the colours are then computed afresh).
fn same_stored(a: &Values, b: Slice<'_>) -> bool {
    match (a, b) {
        (Values::F64(a), Slice::F64(b)) => same_bits(a, b),
        (Values::F32(a), Slice::F32(b)) => {
            a.len() == b.len() && a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits())
        }
        _ => false,
    }
}

/// Equal lengths and equal bits (so NaN equals the same NaN, and 0 differs from -0).
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.chunks(64).zip(b.chunks(64)).all(|(x, y)| {
            x.iter()
                .zip(y)
                .fold(true, |eq, (p, q)| eq & (p.to_bits() == q.to_bits()))
        })
}

impl SceneCache {
    /// The colour table for `colors` over `n` points: the kept one when it was made from the same
    /// lookup and values, a new one on the second frame of the same array, else `None` (the
    /// point pass looks the colours up itself).
    fn colors_for(&mut self, colors: &PointColors, n: usize) -> Option<&ColorTable> {
        let (arr, key) = match *colors {
            PointColors::Scalar { arr, map, course } => (
                arr,
                ColorKey {
                    points: n,
                    components: arr.components,
                    course: Some(course),
                    component: Component::Index(0),
                    map: map.clone(),
                },
            ),
            PointColors::Mapped {
                arr,
                map,
                component,
            } => (
                arr,
                ColorKey {
                    points: n,
                    components: arr.components,
                    course: None,
                    component,
                    map: map.clone(),
                },
            ),
            PointColors::Constant(_) | PointColors::Rgb { .. } => {
                *self = SceneCache::default();
                return None;
            }
        };
        // `PointColors::new` checked that the array has a tuple per point.
        let values = arr.values.slice(0..n * arr.components);
        let address = with_slice!(values, |v| v.as_ptr() as usize);
        let hint = Some((address, values.len(), n));
        let fresh = self
            .table
            .as_ref()
            .is_some_and(|t| t.key.same(&key) && same_stored(&t.values, values));
        if !fresh {
            let second = self.hint == hint;
            self.hint = hint;
            if !second {
                self.table = None;
                return None;
            }
            let mut table = self.table.take().unwrap_or(ColorTable {
                key: key.clone(),
                values: Values::new(),
                colors: Vec::new(),
                clamped: 0,
            });
            table.key = key;
            table.values = values.to_values();
            table.colors.clear();
            table.colors.resize(n, [0.0; 3]);
            let fill = |(k, chunk): (usize, &mut [[f64; 3]])| {
                chunk
                    .chunks_mut(BATCH)
                    .enumerate()
                    .map(|(j, run)| colors.batch(k * CHUNK + j * BATCH, run))
                    .sum::<usize>()
            };
            table.clamped = if n < PAR_MIN {
                table.colors.chunks_mut(CHUNK).enumerate().map(fill).sum()
            } else {
                table
                    .colors
                    .par_chunks_mut(CHUNK)
                    .enumerate()
                    .map(fill)
                    .sum()
            };
            self.table = Some(table);
        }
        self.table.as_ref()
    }
}

/// The cell array a colour source reads, if it reads one.
fn cell_source<'a>(
    mesh: &'a Mesh,
    source: &'a ColorSource,
) -> Result<Option<TupleColor<'a>>, SceneError> {
    let cell_array = |name: &str| mesh.cell_arrays.iter().find(|a| a.name == name);
    match source {
        ColorSource::CellColors { name } => cell_array(name)
            .and_then(TupleColor::rgb)
            .map(Some)
            .ok_or_else(|| SceneError::MissingColors(name.clone())),
        ColorSource::Field {
            name,
            association: Association::Cell,
            component,
            map,
        } => {
            let arr = cell_array(name).ok_or_else(|| SceneError::MissingArray {
                name: name.clone(),
                association: Association::Cell,
            })?;
            TupleColor::mapped(arr, map, *component).map(Some)
        }
        _ => Ok(None),
    }
}

/// The colour of each kept primitive from its input cell: `cells[ids[i]]` is primitive `i`'s
/// cell. Returns the colours and how many were clamped by the map.
fn primitive_colors(
    colors: &TupleColor,
    kind: &'static str,
    cells: &[u32],
    ids: &[u32],
) -> Result<(Vec<[f64; 3]>, usize), SceneError> {
    let arr = colors.array();
    let no_cell = |index: usize, detail: String| SceneError::NoCell {
        kind,
        index,
        name: arr.name.clone(),
        detail,
    };
    let mut out = Vec::with_capacity(ids.len());
    let mut clamped = 0;
    with_values!(&arr.values, |values| for &id in ids {
        let id = id as usize;
        let cell = *cells.get(id).ok_or_else(|| {
            no_cell(
                id,
                format!("the mesh gives the cells of {} {kind}s", cells.len()),
            )
        })? as usize;
        if cell >= arr.tuples() {
            return Err(no_cell(
                id,
                format!("its cell is {cell}, the array has {} tuples", arr.tuples()),
            ));
        }
        let (c, cl) = colors.at_in(values, cell);
        clamped += usize::from(cl);
        out.push(c);
    });
    Ok((out, clamped))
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

/// Per-point flags of the point pass: a clamped scalar.
const PT_CLAMPED: u8 = 1;
/// At or behind the eye, or a non-finite device position.
const PT_NO_DEVICE: u8 = 2;
/// A non-finite value among the point's device position and attributes.
const PT_NONFINITE: u8 = 4;

/// Below this many points or triangles the passes run on the calling thread.
const PAR_MIN: usize = 1 << 14;
/// Points or triangles per parallel task, at least.
const CHUNK: usize = 1 << 13;

/// The normals the shading reads, resolved once: the file's, computed ones, or none.
enum Normals<'a> {
    File(&'a DataArray),
    Computed(Vec<Vec3>),
    None,
}

impl<'a> Normals<'a> {
    fn new(mesh: &'a Mesh, needed: bool) -> Normals<'a> {
        let n = mesh.positions.len();
        match mesh.point_normals().filter(|a| a.tuples() >= n) {
            Some(a) => Normals::File(a),
            None if needed => Normals::Computed(crate::normals::vertex_normals(
                &mesh.positions,
                &mesh.triangles,
            )),
            None => Normals::None,
        }
    }

    #[inline(always)]
    fn at(&self, i: usize) -> Vec3 {
        match self {
            Normals::File(a) => a.tuple(i).xyz(),
            Normals::Computed(c) => c[i],
            Normals::None => [0.0; 3],
        }
    }
}

/// The light and view directions of the formulas, resolved once for the projection.
struct Lighting {
    /// The eye of a camera projection.
    eye: Option<Vec3>,
    lights: Lights,
    /// The view direction where one constant is used (and per pixel).
    constant_view: Vec3,
    toward_eye: bool,
}

impl Lighting {
    fn new(opts: &SceneOptions) -> Lighting {
        let (eye, toward_eye) = match opts.projection {
            Projection::Camera(c) => (Some(c.position), normalize(sub(c.position, c.focus))),
            _ => (None, [0.0, 0.0, 1.0]),
        };
        Lighting {
            eye,
            lights: match opts.light {
                LightDirection::Fixed => Lights::one(opts.lighting.light_dir),
                LightDirection::FromCamera => Lights::one(toward_eye),
                LightDirection::ThreePoint => match opts.projection {
                    Projection::Camera(c) => {
                        let f = c.frame();
                        three_point_lights(f.u, f.v, f.w)
                    }
                    _ => three_point_lights([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
                },
            },
            constant_view: match opts.view {
                ViewDirection::Constant(v) => v,
                ViewDirection::TowardEye => toward_eye,
            },
            toward_eye: opts.view == ViewDirection::TowardEye,
        }
    }

    /// The view direction at world position `p`.
    #[inline]
    fn view_at(&self, p: Vec3) -> Vec3 {
        match (self.toward_eye, self.eye) {
            (true, Some(o)) => normalize(sub(o, p)),
            _ => self.constant_view,
        }
    }
}

/// `f(i)` for every `i` in `0..n` into `out`, whose allocation is reused: on the calling thread
/// when `n` is small, else in parallel (rayon writes each result in place: no temporary, no
/// unsafe).
fn map_indices_into<T: Send>(out: &mut Vec<T>, n: usize, f: impl Fn(usize) -> T + Sync + Send) {
    if n < PAR_MIN {
        out.clear();
        out.extend((0..n).map(f));
    } else {
        (0..n)
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(f)
            .collect_into_vec(out);
    }
}

/// `f(i)` for every `i` in `0..n`, in a new vector.
fn map_indices<T: Send>(n: usize, f: impl Fn(usize) -> T + Sync + Send) -> Vec<T> {
    let mut out = Vec::new();
    map_indices_into(&mut out, n, f);
    out
}

/// A point the point pass could not map (at or behind the eye, or a non-finite device
/// position): the pass writes NaN for its x, and a mapped point's x is finite
/// (`DeviceMap::map` returns finite coordinates only), so this is `PT_NO_DEVICE`.
#[inline]
fn unmapped(v: &RasterVertex) -> bool {
    v.x.is_nan()
}

/// A point that cannot be drawn: unmapped, or a non-finite attribute (`PT_NONFINITE`, which
/// every unmapped point also has).
#[inline]
fn undrawable(v: &RasterVertex) -> bool {
    !v.is_finite()
}

/// Points per batch of the point pass: each stage (device position, normal, colour, shade,
/// assembly) runs over a batch with its variant chosen once, so the per-point loops carry no
/// `match` and the `pow` calls run back to back.
const BATCH: usize = 64;

/// What the point pass reads, resolved once per frame.
struct PointPass<'a> {
    opts: &'a SceneOptions,
    device: DeviceMap,
    colors: &'a PointColors<'a>,
    /// The colours from the scene's cache, when it holds them for this frame.
    table: Option<&'a ColorTable>,
    normals: &'a Normals<'a>,
    lighting: &'a Lighting,
}

/// True when every value is finite: `v * 0` is ±0 for a finite `v` and NaN otherwise, so the sum
/// is 0 exactly when all are finite (branch-free, unlike a chain of `is_finite`).
#[inline(always)]
fn all_finite(values: &[f64]) -> bool {
    values.iter().fold(0.0, |sum, &v| sum + v * 0.0) == 0.0
}

impl PointPass<'_> {
    /// Points `start..start + out.len()` (at most [`BATCH`]) into `out`: each one's device
    /// position (NaN when unmapped), colour, normal and shade, as `point_pass` documents.
    /// Returns the union of their flags.
    #[inline(always)]
    fn batch<P: Point>(
        &self,
        positions: &[P],
        start: usize,
        out: &mut [MaybeUninit<RasterVertex>],
    ) -> u8 {
        let len = out.len();
        let pos = &positions[start..start + len];
        let mut all = 0;

        let mut xyz = [[f64::NAN; 3]; BATCH];
        let mut put = |o: &mut Vec3, d: Option<Vec3>| match d {
            Some(d) => *o = d,
            None => all |= PT_NO_DEVICE,
        };
        match &self.device {
            DeviceMap::Camera(m) => {
                for (o, &p) in xyz.iter_mut().zip(pos) {
                    put(o, to_device(m, p.wide()));
                }
            }
            device => {
                for (o, &p) in xyz.iter_mut().zip(pos) {
                    put(o, device.map(p.wide()));
                }
            }
        }

        let mut nrm = [[0.0; 3]; BATCH];
        match self.normals {
            // `Normals::new` checked that the array has a tuple of three per point.
            Normals::File(a) => a.values.copy_into(3 * start, nrm[..len].as_flattened_mut()),
            Normals::Computed(c) => nrm[..len].copy_from_slice(&c[start..start + len]),
            Normals::None => {}
        }

        let mut rgb = [[0.0; 3]; BATCH];
        match (self.table, self.colors) {
            (Some(t), _) => {
                rgb[..len].copy_from_slice(&t.colors[start..start + len]);
                if t.clamped > 0 {
                    // Some point of the mesh is clamped: the union's bit, as its batch gives it.
                    all |= PT_CLAMPED;
                }
            }
            (None, PointColors::Constant(c)) => rgb[..len].fill(*c),
            (None, colors) => {
                if colors.batch(start, &mut rgb[..len]) > 0 {
                    all |= PT_CLAMPED;
                }
            }
        }

        let mut shade = [1.0; BATCH];
        if self.opts.shading == ShadingMode::Gouraud {
            let (l, o) = (self.lighting, &self.opts);
            let term =
                |n: Vec3, view: Vec3| shade_lights_term(&o.lighting, n, &l.lights, view, o.term);
            match (l.toward_eye, l.eye) {
                (true, Some(eye)) => {
                    for k in 0..len {
                        shade[k] = term(nrm[k], normalize(sub(eye, pos[k].wide())));
                    }
                }
                _ => {
                    for k in 0..len {
                        shade[k] = term(nrm[k], l.constant_view);
                    }
                }
            }
        }

        for (k, slot) in out.iter_mut().enumerate() {
            let [x, y, z] = xyz[k];
            let mut attrs = [0.0; N_ATTRS];
            attrs[ATTR_Z] = z;
            attrs[ATTR_R..ATTR_R + 3].copy_from_slice(&rgb[k]);
            attrs[ATTR_NX..ATTR_NX + 3].copy_from_slice(&nrm[k]);
            attrs[ATTR_SHADE] = shade[k];
            // `RasterVertex::is_finite`, branch-free.
            if !(all_finite(&[x, y]) & all_finite(&attrs)) {
                all |= PT_NONFINITE;
            }
            slot.write(RasterVertex { x, y, attrs });
        }
        all
    }
}

/// Every point's device position, colour, normal and (Gouraud) shade, written into `points`
/// (its allocation reused from the previous frame); the colours from `table` when given.
/// Returns the union of the points' flags; each point's own flags are read back from its vertex
/// ([`unmapped`], [`undrawable`]) or, for a clamped scalar, from its colour, so no per-point
/// array is kept.
fn point_pass(
    mesh: &Mesh,
    opts: &SceneOptions,
    (colors, table): (&PointColors, Option<&ColorTable>),
    normals: &Normals,
    lighting: &Lighting,
    points: &mut Vec<RasterVertex>,
) -> u8 {
    let pass = PointPass {
        opts,
        device: DeviceMap::new(opts),
        colors,
        table,
        normals,
        lighting,
    };
    let n = mesh.positions.len();
    points.clear();
    points.reserve(n);
    let spare = &mut points.spare_capacity_mut()[..n];
    // One body per storage width of the positions (the batches read them without a `match`).
    let all = with_coords!(&mesh.positions, |positions| pass.all(positions, spare));
    // SAFETY: the chunks cover `0..n`, the batches each chunk, and `batch` writes every slot of
    // its batch.
    unsafe { points.set_len(n) };
    all
}

impl PointPass<'_> {
    /// Every point into `spare` (`positions.len()` slots), chunk by chunk (in parallel when
    /// there are many), the chunks' flags folded beside them.
    fn all<P: Point>(&self, positions: &[P], spare: &mut [MaybeUninit<RasterVertex>]) -> u8 {
        let chunk = |(k, chunk): (usize, &mut [MaybeUninit<RasterVertex>])| {
            chunk.chunks_mut(BATCH).enumerate().fold(0, |all, (j, b)| {
                all | self.batch(positions, k * CHUNK + j * BATCH, b)
            })
        };
        if spare.len() < PAR_MIN {
            spare
                .chunks_mut(CHUNK)
                .enumerate()
                .map(chunk)
                .fold(0, |a, b| a | b)
        } else {
            spare
                .par_chunks_mut(CHUNK)
                .enumerate()
                .map(chunk)
                .reduce(|| 0, |a, b| a | b)
        }
    }
}

/// The triangles that can be drawn and their mesh indices, into `triangles` and `source_ids`
/// (their allocations reused); counts the others in `stats`.
fn triangle_pass(
    mesh: &Mesh,
    opts: &SceneOptions,
    points: &[RasterVertex],
    all_flags: u8,
    stats: &mut SceneStats,
    (triangles, source_ids): (&mut Vec<[u32; 3]>, &mut Vec<u32>),
) -> Result<(), SceneError> {
    let n = points.len();
    let nt = mesh.triangles.len();
    // Every point drawable (the common case): all triangles are kept, copied in parallel once
    // their largest index is known to be in range (otherwise the loop below reports it).
    if all_flags & (PT_NO_DEVICE | PT_NONFINITE) == 0 {
        let top = |t: &[u32; 3]| t[0].max(t[1]).max(t[2]);
        let largest = if nt < PAR_MIN {
            mesh.triangles.iter().map(top).max()
        } else {
            mesh.triangles.par_iter().with_min_len(CHUNK).map(top).max()
        };
        if largest.is_none_or(|k| (k as usize) < n) {
            map_indices_into(source_ids, nt, |i| i as u32);
            if nt < PAR_MIN {
                triangles.clear();
                triangles.extend_from_slice(&mesh.triangles);
            } else {
                mesh.triangles
                    .par_iter()
                    .with_min_len(CHUNK)
                    .copied()
                    .collect_into_vec(triangles);
            }
            return Ok(());
        }
    }
    triangles.clear();
    source_ids.clear();
    for (id, tri) in mesh.triangles.iter().enumerate() {
        if let Some(&index) = tri.iter().find(|&&k| k as usize >= n) {
            return Err(SceneError::IndexOutOfRange {
                triangle: id,
                index,
                points: n,
            });
        }
        let corners = tri.map(|k| &points[k as usize]);
        if corners.iter().any(|v| unmapped(v)) {
            // Behind the eye (camera) or not finite.
            let behind = matches!(opts.projection, Projection::Camera(_))
                && tri
                    .iter()
                    .all(|&k| mesh.positions.get(k as usize).iter().all(|v| v.is_finite()));
            if behind {
                stats.behind_eye += 1;
            } else {
                stats.nonfinite += 1;
            }
            continue;
        }
        if corners.iter().any(|v| undrawable(v)) {
            stats.nonfinite += 1;
            continue;
        }
        triangles.push(*tri);
        source_ids.push(id as u32);
    }
    Ok(())
}

/// The mesh indices of the kept segments and of the kept points.
type KeptIds = (Vec<u32>, Vec<u32>);

/// The segments and points that can be drawn, into `segments` and `dots` (their allocations
/// reused); returns their mesh indices and counts the others.
fn line_and_point_pass(
    mesh: &Mesh,
    points: &[RasterVertex],
    stats: &mut SceneStats,
    (segments, dots): (&mut Vec<[u32; 2]>, &mut Vec<u32>),
) -> Result<KeptIds, SceneError> {
    let n = points.len();
    let out_of_range = |kind, primitive, index| SceneError::PrimitiveIndexOutOfRange {
        kind,
        primitive,
        index,
        points: n,
    };
    segments.clear();
    let mut segment_ids = Vec::new();
    for (id, seg) in mesh.lines.iter().enumerate() {
        if let Some(&index) = seg.iter().find(|&&k| k as usize >= n) {
            return Err(out_of_range("segment", id, index));
        }
        if seg.iter().any(|&k| undrawable(&points[k as usize])) {
            stats.dropped_segments += 1;
            continue;
        }
        segments.push(*seg);
        segment_ids.push(id as u32);
    }
    dots.clear();
    let mut dot_ids = Vec::new();
    for (id, &k) in mesh.vertices.iter().enumerate() {
        if k as usize >= n {
            return Err(out_of_range("point", id, k));
        }
        if undrawable(&points[k as usize]) {
            stats.dropped_points += 1;
            continue;
        }
        dots.push(k);
        dot_ids.push(id as u32);
    }
    Ok((segment_ids, dot_ids))
}

/// Flat shading: each triangle's shade from its face normal `(C-A) x (B-A)`, seen from its
/// centroid, into `out` (its allocation reused).
fn face_shades(
    mesh: &Mesh,
    opts: &SceneOptions,
    lighting: &Lighting,
    triangles: &[[u32; 3]],
    out: &mut Vec<f64>,
) {
    with_coords!(&mesh.positions, |positions| {
        face_shades_in(positions, opts, lighting, triangles, out)
    })
}

/// [`face_shades`] with the positions in their storage width.
fn face_shades_in<P: Point>(
    positions: &[P],
    opts: &SceneOptions,
    lighting: &Lighting,
    triangles: &[[u32; 3]],
    out: &mut Vec<f64>,
) {
    let face = |i: usize| {
        let [a, b, c] = triangles[i].map(|k| positions[k as usize].wide());
        let n = crate::normals::face_normal(a, b, c);
        let centroid = scale(
            [a[0] + b[0] + c[0], a[1] + b[1] + c[1], a[2] + b[2] + c[2]],
            1.0 / 3.0,
        );
        shade_lights(
            &opts.lighting,
            n,
            &lighting.lights,
            lighting.view_at(centroid),
        )
        .term(opts.term)
    };
    map_indices_into(out, triangles.len(), face);
}

/// How the scene's pixels are shaded.
fn pixel_shader(opts: &SceneOptions, lighting: &Lighting) -> PixelShader {
    match opts.shading {
        ShadingMode::None => PixelShader::Unlit,
        ShadingMode::Flat | ShadingMode::Gouraud => PixelShader::Interpolated,
        ShadingMode::Phong => PixelShader::Phong {
            params: opts.lighting,
            lights: lighting.lights,
            view: lighting.constant_view,
            term: opts.term,
            renormalize: opts.renormalize,
        },
    }
}

impl Default for Scene {
    /// An empty 0x0 scene: nothing to draw, no memory held (a start for [`build_scene_into`]).
    fn default() -> Scene {
        Scene {
            device: DeviceScene {
                width: 0,
                height: 0,
                points: Vec::new(),
                triangles: Vec::new(),
                face_shade: None,
                segments: Vec::new(),
                dots: Vec::new(),
                flat_color: false,
                cell_colors: None,
                shader: PixelShader::Unlit,
                opacity: None,
            },
            source_ids: Vec::new(),
            vertex_shading: None,
            stats: SceneStats::default(),
            cache: SceneCache::default(),
        }
    }
}

/// Builds the scene: maps every point, colours it, computes its shade when shading per vertex,
/// and keeps the triangles, segments and points that can be drawn (with one colour each when
/// colouring by cell data).
///
/// The points and the triangles are processed in parallel (rayon) when there are many; every
/// value is computed by the same expression as one at a time, so the scene is the same.
/// For a sequence of frames, [`build_scene_into`] reuses the previous frame's memory.
pub fn build_scene(mesh: &Mesh, opts: &SceneOptions) -> Result<Scene, SceneError> {
    let mut scene = Scene::default();
    build_scene_into(&mut scene, mesh, opts)?;
    Ok(scene)
}

/// [`build_scene`] into `scene`, replacing all of its contents but keeping its allocations: the
/// point array, the triangle list and the other large buffers of the previous frame are
/// overwritten in place, so a frame sequence touches no fresh memory after its first frame
/// (fresh pages cost about 2 µs each; a 4M-triangle scene is 200 MB). The result is the one
/// `build_scene` gives. On an error `scene` draws nothing (its buffers are kept).
pub fn build_scene_into(
    scene: &mut Scene,
    mesh: &Mesh,
    opts: &SceneOptions,
) -> Result<(), SceneError> {
    let built = fill_scene(scene, mesh, opts);
    if built.is_err() {
        // The points may be this mesh's and the triangles the previous one's: drop the
        // primitives, so that no index can point past the points.
        let dev = &mut scene.device;
        dev.triangles.clear();
        dev.segments.clear();
        dev.dots.clear();
        dev.face_shade = None;
        dev.cell_colors = None;
        dev.opacity = None;
        scene.source_ids.clear();
        scene.vertex_shading = None;
    }
    built
}

/// [`build_scene_into`]'s work; on an error the scene is left half built.
fn fill_scene(scene: &mut Scene, mesh: &Mesh, opts: &SceneOptions) -> Result<(), SceneError> {
    if opts.width == 0 || opts.height == 0 || opts.width > 32768 || opts.height > 32768 {
        return Err(SceneError::BadSize(opts.width, opts.height));
    }
    let mut stats = SceneStats {
        input_triangles: mesh.triangles.len(),
        input_segments: mesh.lines.len(),
        input_points: mesh.vertices.len(),
        ..SceneStats::default()
    };
    let colors = PointColors::new(mesh, &opts.colors)?;
    let cell_colors = cell_source(mesh, &opts.colors)?;
    let normals = Normals::new(mesh, opts.shading != ShadingMode::None);
    stats.computed_normals = matches!(normals, Normals::Computed(_));
    let lighting = Lighting::new(opts);

    let table = scene.cache.colors_for(&colors, mesh.positions.len());
    let dev = &mut scene.device;
    let all_flags = point_pass(
        mesh,
        opts,
        (&colors, table),
        &normals,
        &lighting,
        &mut dev.points,
    );
    if all_flags & PT_CLAMPED != 0 {
        let n = mesh.positions.len();
        let clamped = |i: &usize| colors.at(*i).1;
        let first = (0..n).find(clamped);
        if let Some(err) = first.and_then(|i| colors.course_error(i)) {
            return Err(err);
        }
        stats.clamped_scalars = (0..n).filter(clamped).count();
    }
    scene.vertex_shading = opts.keep_vertex_shading.then(|| {
        with_coords!(&mesh.positions, |positions| {
            map_indices(positions.len(), |i| {
                let view = lighting.view_at(positions[i].wide());
                shade_lights(&opts.lighting, normals.at(i), &lighting.lights, view)
            })
        })
    });
    let kept = (&mut dev.triangles, &mut scene.source_ids);
    triangle_pass(mesh, opts, &dev.points, all_flags, &mut stats, kept)?;
    let kept = (&mut dev.segments, &mut dev.dots);
    let (segment_ids, dot_ids) = line_and_point_pass(mesh, &dev.points, &mut stats, kept)?;
    dev.face_shade = match (opts.shading == ShadingMode::Flat, dev.face_shade.take()) {
        (false, _) => None,
        (true, old) => {
            let mut shades = old.unwrap_or_default();
            face_shades(mesh, opts, &lighting, &dev.triangles, &mut shades);
            Some(shades)
        }
    };
    dev.cell_colors = match cell_colors {
        None => None,
        Some(c) => {
            let (t, ct) =
                primitive_colors(&c, "triangle", &mesh.triangle_cells, &scene.source_ids)?;
            let (s, cs) = primitive_colors(&c, "segment", &mesh.line_cells, &segment_ids)?;
            let (d, cd) = primitive_colors(&c, "point", &mesh.vertex_cells, &dot_ids)?;
            stats.clamped_scalars += ct + cs + cd;
            Some(CellColors {
                triangles: t,
                segments: s,
                dots: d,
            })
        }
    };
    dev.width = opts.width;
    dev.height = opts.height;
    dev.flat_color = opts.flat_color;
    dev.shader = pixel_shader(opts, &lighting);
    dev.opacity = None;
    scene.stats = stats;
    Ok(())
}

crate::named::named_enum!(ShadingMode, "shading mode", {
    None => "none",
    Flat => "flat",
    Gouraud => "gouraud",
    Phong => "phong",
});

/// The point-colour checks of a scene of `mesh`, without building it: its error for a missing
/// colour array or a course-mode scalar outside the map (the first such point), else how many
/// points' colours it clamps ([`SceneStats::clamped_scalars`] for point colours). For
/// [`crate::chunked`], whose chunks each see only some of the points.
pub(crate) fn check_point_colors(mesh: &Mesh, opts: &SceneOptions) -> Result<usize, SceneError> {
    let colors = PointColors::new(mesh, &opts.colors)?;
    let clamped = |i: &usize| colors.at(*i).1;
    let n = mesh.positions.len();
    if let Some(err) = (0..n).find(clamped).and_then(|i| colors.course_error(i)) {
        return Err(err);
    }
    Ok((0..n).filter(clamped).count())
}
