//! Procedural meshes: a shape name and a size in, an indexed [`Mesh`] with `hardyglobal` scalars and unit `Normals` out.
//!
//! Every generator returns a [`Mesh`] whose point arrays are, in this order:
//! - `hardyglobal`: [`ArrayKind::Scalars`], `double`, one component, values in [1, 6) so the
//!   course's colour map applies unchanged;
//! - `Normals`: [`ArrayKind::Normals`], `float`, three components, unit length (to 1e-9).
//!
//! Values are kept at full `f64` precision in memory; the declared `data_type`s are what a VTK
//! writer casts them to on disk (the same types gen_mesh.py writes).
//!
//! # Winding
//! All shapes are wound counter-clockwise seen from outside (the stored normal `n` satisfies
//! `n · ((B - A) x (C - A)) > 0`), which is what gen_mesh.py's torus and height field do.
//! The lecture's face normal [`crate::normals::face_normal`], `(C - A) x (B - A)`, therefore
//! points *inward* on every generated mesh.
//!
//! # Shapes and their resolution parameter
//! | kind | resolution | triangles |
//! |---|---|---|
//! | `torus` | `nv` (tube segments; `2 nv` around) | exactly `4 nv²` |
//! | `height-field` (`heightfield`) | `n` (grid points per side) | exactly `2 (n - 1)²` |
//! | `sphere` | stacks `s` (UV sphere, `2 s` slices) | exactly `4 s (s - 1)` |
//! | `isosurface` | cells per axis `r` | about [`isosurface::TRIANGLES_PER_RES2`]` · r²` |
//!
//! [`by_name`] picks the resolution from a triangle count with [`Kind::resolution_for_triangles`]:
//! the nearest exact count for the torus, the height field and the sphere (the torus and height
//! field reproduce gen_mesh.py's size table: 10k → nv 50 / n 72, 100k → 158 / 225,
//! 1m → 500 / 708, 4m → 1000 / 1415), an estimate (typically within a few percent) for the
//! isosurface, whose count depends on the surface.

pub mod height_field;
pub mod isosurface;
pub mod marching_cubes;
pub mod sphere;
pub mod torus;

pub use height_field::{height_field, height_field_with_triangles};
pub use isosurface::{isosurface, isosurface_with_triangles};
pub use sphere::{sphere, sphere_with_triangles};
pub use torus::{torus, torus_with_triangles};

use crate::mesh::{ArrayKind, DataArray, Mesh};

/// The largest mesh [`by_name`] / [`by_resolution`] will make (about 3.6 GB of memory).
pub const MAX_TRIANGLES: u64 = 100_000_000;

/// Why a mesh could not be generated.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum GenerateError {
    /// The name is none of [`Kind::parse`]'s; holds the name as given.
    #[error("unknown mesh kind '{0}' (expected isosurface, torus, height-field or sphere)")]
    UnknownKind(String),
    /// A triangle count of 0 was asked for.
    #[error("--triangles must be at least 1")]
    ZeroTriangles,
    /// The resolution is outside [`Kind::resolution_range`].
    #[error("{kind} resolution {resolution} is out of range (expected {min}..={max})")]
    BadResolution {
        /// The kind's canonical name ([`Kind::name`]).
        kind: &'static str,
        /// The resolution asked for.
        resolution: usize,
        /// The smallest accepted resolution.
        min: usize,
        /// The largest accepted resolution.
        max: usize,
    },
    /// The resolution would make more than [`MAX_TRIANGLES`] triangles.
    #[error("{kind} with {triangles} triangles is too large (at most {max})", max = MAX_TRIANGLES)]
    TooLarge {
        /// The kind's canonical name ([`Kind::name`]).
        kind: &'static str,
        /// The triangle count the resolution would give (an estimate for the isosurface).
        triangles: u64,
    },
}

/// The shapes `meshshot generate` knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Marching-cubes surface of a sum of Gaussians ([`isosurface`](mod@isosurface));
    /// resolution: cells per axis.
    Isosurface,
    /// gen_mesh.py's tilted torus ([`torus`](mod@torus)); resolution: tube segments `nv`.
    Torus,
    /// gen_mesh.py's height field ([`height_field`](mod@height_field)); resolution: grid points
    /// per side.
    HeightField,
    /// A UV sphere ([`sphere`](mod@sphere)); resolution: stacks (with twice as many slices).
    Sphere,
}

impl Kind {
    /// All kinds, in the order the help text lists them.
    pub const ALL: [Kind; 4] = [
        Kind::Isosurface,
        Kind::Torus,
        Kind::HeightField,
        Kind::Sphere,
    ];

    /// `isosurface`, `torus`, `height-field` (also `heightfield`, `height_field`), `sphere`;
    /// ASCII case is ignored.
    pub fn parse(name: &str) -> Result<Kind, GenerateError> {
        match name.to_ascii_lowercase().as_str() {
            "isosurface" => Ok(Kind::Isosurface),
            "torus" => Ok(Kind::Torus),
            "height-field" | "heightfield" | "height_field" => Ok(Kind::HeightField),
            "sphere" => Ok(Kind::Sphere),
            _ => Err(GenerateError::UnknownKind(name.to_string())),
        }
    }

    /// The canonical name (`height-field` for the height field).
    pub fn name(self) -> &'static str {
        match self {
            Kind::Isosurface => "isosurface",
            Kind::Torus => "torus",
            Kind::HeightField => "height-field",
            Kind::Sphere => "sphere",
        }
    }

    /// The resolution used when neither a triangle count nor a resolution is given
    /// (isosurface 64 cells per axis; the others about 100k triangles).
    pub fn default_resolution(self) -> usize {
        match self {
            Kind::Isosurface => isosurface::DEFAULT_RESOLUTION,
            Kind::Torus => 158,
            Kind::HeightField => 225,
            Kind::Sphere => 158,
        }
    }

    /// The smallest and largest accepted resolution.
    pub fn resolution_range(self) -> (usize, usize) {
        match self {
            Kind::Isosurface => (isosurface::MIN_RESOLUTION, isosurface::MAX_RESOLUTION),
            // Up to what u32 point indices allow; MAX_TRIANGLES bounds them further.
            Kind::Torus => (1, 46_340),
            Kind::HeightField => (2, 65_535),
            Kind::Sphere => (2, 46_340),
        }
    }

    /// The triangle count this resolution gives (exact except for the isosurface, where it
    /// is the estimate [`isosurface::TRIANGLES_PER_RES2`]` · r²`).
    pub fn triangles_for_resolution(self, r: usize) -> u64 {
        let r = r as u64;
        match self {
            Kind::Isosurface => (isosurface::TRIANGLES_PER_RES2 * (r * r) as f64).round() as u64,
            Kind::Torus => 4 * r * r,
            Kind::HeightField => 2 * r.saturating_sub(1).pow(2),
            Kind::Sphere => 4 * r * r.saturating_sub(1),
        }
    }

    /// The resolution whose triangle count is nearest `triangles` (see the module docs),
    /// clamped to [`Kind::resolution_range`].
    pub fn resolution_for_triangles(self, triangles: usize) -> usize {
        let t = triangles as f64;
        let r = match self {
            Kind::Torus => torus::nv_for_triangles(triangles),
            Kind::HeightField => height_field::n_for_triangles(triangles),
            Kind::Sphere => sphere::stacks_for_triangles(triangles),
            Kind::Isosurface => (t / isosurface::TRIANGLES_PER_RES2).sqrt().round() as usize,
        };
        let (lo, hi) = self.resolution_range();
        r.clamp(lo, hi)
    }
}

/// The mesh of `kind` with about `triangles` triangles (see the module docs for how exact).
pub fn by_name(kind: &str, triangles: usize) -> Result<Mesh, GenerateError> {
    let kind = Kind::parse(kind)?;
    if triangles == 0 {
        return Err(GenerateError::ZeroTriangles);
    }
    by_resolution(kind, kind.resolution_for_triangles(triangles))
}

/// The mesh of `kind` at `resolution` (nv, n, stacks or cells per axis; see the module docs).
pub fn by_resolution(kind: Kind, resolution: usize) -> Result<Mesh, GenerateError> {
    let (min, max) = kind.resolution_range();
    if resolution < min || resolution > max {
        return Err(GenerateError::BadResolution {
            kind: kind.name(),
            resolution,
            min,
            max,
        });
    }
    let estimate = kind.triangles_for_resolution(resolution);
    if estimate > MAX_TRIANGLES {
        return Err(GenerateError::TooLarge {
            kind: kind.name(),
            triangles: estimate,
        });
    }
    Ok(match kind {
        Kind::Isosurface => isosurface(resolution),
        Kind::Torus => torus(resolution),
        Kind::HeightField => height_field(resolution),
        Kind::Sphere => sphere(resolution),
    })
}

/// Rounds `mesh` to what a file of gen_mesh.py's layout holds: positions to `f32`
/// (`POINTS n float`) and every point array declared `float` (the `Normals`) to `f32`;
/// `double` arrays are left alone. A VTK writer that keeps exactly-representable values in
/// their declared type then writes the same types (and, in BINARY, the same data bytes) as
/// gen_mesh.py. Rounded normals are unit only to about 1e-7. The rounded values are stored as
/// `f32`, as a reader stores the file's.
pub fn round_to_file_types(mesh: &mut Mesh) {
    mesh.positions =
        crate::mesh::Coords::F32(mesh.positions.iter().map(|p| p.map(|v| v as f32)).collect());
    for a in &mut mesh.point_arrays {
        if a.data_type == crate::mesh::ScalarType::F32 {
            a.values = crate::mesh::Values::F32(a.values.iter().map(|v| v as f32).collect());
        }
    }
}

/// Builds the mesh every generator returns: `hardyglobal` then `Normals` (flat `x y z`).
pub(crate) fn assemble(
    format: String,
    positions: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
    scalars: Vec<f64>,
    normals: Vec<f64>,
) -> Mesh {
    debug_assert_eq!(scalars.len(), positions.len());
    debug_assert_eq!(normals.len(), 3 * positions.len());
    Mesh {
        format,
        positions: positions.into(),
        triangles,
        point_arrays: vec![
            DataArray {
                name: "hardyglobal".to_string(),
                kind: ArrayKind::Scalars,
                data_type: crate::mesh::ScalarType::F64,
                components: 1,
                values: scalars.into(),
            },
            DataArray {
                name: "Normals".to_string(),
                kind: ArrayKind::Normals,
                data_type: crate::mesh::ScalarType::F32,
                components: 3,
                values: normals.into(),
            },
        ],
        ..Mesh::default()
    }
}

/// `1 + 4.999 s` for `s` in [0, 1]: gen_mesh.py's map of a unit value into [1, 6).
#[inline]
pub(crate) fn to_hardyglobal(s: f64) -> f64 {
    1.0 + 4.999 * s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_parse_and_round_trip() {
        for k in Kind::ALL {
            assert_eq!(Kind::parse(k.name()), Ok(k));
        }
        assert_eq!(Kind::parse("HeightField"), Ok(Kind::HeightField));
        assert_eq!(Kind::parse("height_field"), Ok(Kind::HeightField));
        assert!(matches!(
            Kind::parse("cube"),
            Err(GenerateError::UnknownKind(_))
        ));
    }

    #[test]
    fn gen_mesh_size_table() {
        for (t, nv, n) in [
            (10_000, 50, 72),
            (100_000, 158, 225),
            (1_000_000, 500, 708),
            (4_000_000, 1000, 1415),
        ] {
            assert_eq!(Kind::Torus.resolution_for_triangles(t), nv);
            assert_eq!(Kind::HeightField.resolution_for_triangles(t), n);
        }
    }

    #[test]
    fn errors() {
        assert_eq!(by_name("torus", 0), Err(GenerateError::ZeroTriangles));
        assert!(matches!(
            by_resolution(Kind::HeightField, 1),
            Err(GenerateError::BadResolution { .. })
        ));
        assert!(matches!(
            by_resolution(Kind::Torus, 6_000),
            Err(GenerateError::TooLarge { .. })
        ));
    }
}
