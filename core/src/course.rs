//! The course's projects as presets: a project (1A-1F), an edition and a frame in; the mesh,
//! scene options and render options that reproduce the course's image out (SPEC §3, §5-§7).

use crate::camera::{get_camera, Camera};
use crate::color_map::ColorMap;
use crate::math::{normalize, sub};
use crate::mesh::{ArrayKind, DataArray, Mesh};
use crate::render::RenderOptions;
use crate::scene::{
    ColorSource, LightDirection, Projection, SceneOptions, ShadingMode, ViewDirection,
};
use crate::shade::{LightingParameters, ShadeTerm, Sidedness};
use crate::Framebuffer;

/// The course's editions (SPEC's table), named by year.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Edition {
    /// 2013-2018: per-pixel Phong in 1E (screen space) and 1F (camera). The lecture's.
    #[default]
    E2016,
    /// 2019-2020: camera-only 1E; Gouraud 1F with Ks 2.3, alpha 2.5.
    E2019,
    /// 2021-2023: camera-only 1E; Gouraud 1F with Ks 2.8, alpha 50.5, light from the camera.
    E2021,
}

/// 1A: 27 stripes of 50 rows over 1024 columns (SPEC §3).
pub fn project_1a() -> Framebuffer {
    const L: [u8; 3] = [0, 128, 255];
    let mut fb = Framebuffer::new(1024, 1350);
    for s in 0..27 {
        let c = [L[s / 9], L[(s / 3) % 3], L[s % 3]];
        for row in 50 * s..50 * (s + 1) {
            for col in 0..1024 {
                fb.set(col, row, c);
            }
        }
    }
    fb
}

/// 1B: the 2016 edition's 100 generated triangles (SPEC §3), as a pixel-space mesh with one
/// colour array. Render it without a depth test.
pub fn project_1b_mesh() -> Mesh {
    const PALETTE: [[f64; 3]; 6] = [
        [255.0, 128.0, 0.0],
        [255.0, 0.0, 127.0],
        [0.0, 204.0, 204.0],
        [76.0, 153.0, 0.0],
        [255.0, 204.0, 204.0],
        [204.0, 204.0, 0.0],
    ];
    let mut positions = Vec::with_capacity(300);
    let mut colors = Vec::with_capacity(900);
    let mut triangles = Vec::with_capacity(100);
    for i in 0..100usize {
        let (a, b, k) = (i % 10, i / 10, i % 3);
        let x0 = 100.0 * a as f64;
        let y0 = 100.0 * b as f64;
        let mut slots = [[0.0; 3]; 3];
        slots[k] = [if i == 50 { -10.0 } else { x0 }, y0, 0.0];
        slots[(k + 1) % 3] = [x0 + 99.0, y0, 0.0];
        slots[(k + 2) % 3] = [
            x0 + i as f64,
            if i == 95 {
                1050.0
            } else {
                y0 + 10.0 * (b as f64 + 1.0)
            },
            0.0,
        ];
        let c = PALETTE[i % 6];
        for s in slots {
            positions.push(s);
            colors.extend_from_slice(&[c[0] / 255.0, c[1] / 255.0, c[2] / 255.0]);
        }
        let base = 3 * i as u32;
        triangles.push([base, base + 1, base + 2]);
    }
    Mesh {
        format: "course 1B generator (2016)".into(),
        positions: positions.into(),
        triangles,
        point_arrays: vec![color_array(colors)],
        ..Mesh::default()
    }
}

fn color_array(values: Vec<f64>) -> DataArray {
    DataArray {
        name: "color".into(),
        kind: ArrayKind::ColorScalars,
        data_type: crate::mesh::ScalarType::F64,
        components: 3,
        values: values.into(),
    }
}

/// Scene options for 1B: pixel space, the generated colours.
pub fn project_1b_options() -> SceneOptions {
    SceneOptions {
        colors: ColorSource::PointColors {
            name: "color".into(),
        },
        ..SceneOptions::course_1d()
    }
}

/// No depth test (1B, 1D phase 1): the later triangle overwrites.
pub fn no_depth_test() -> RenderOptions {
    RenderOptions {
        depth_test: false,
        ..RenderOptions::default()
    }
}

/// The 1D steps of the 2023 course: phase 1 (vertex-0 colour, no depth test), phase 2
/// (vertex-0 colour with the z-buffer), phase 3 = the full 1D.
pub fn project_1d(phase: u8) -> (SceneOptions, RenderOptions) {
    let mut opts = SceneOptions::course_1d();
    opts.flat_color = phase < 3;
    let render = if phase == 1 {
        no_depth_test()
    } else {
        RenderOptions::default()
    };
    (opts, render)
}

/// 1C: 1786x1344, pixel space, flat colour from vertex 0 of the RGBA point array `color_nodal`.
pub fn project_1c() -> (SceneOptions, RenderOptions) {
    let opts = SceneOptions {
        width: 1786,
        height: 1344,
        colors: ColorSource::PointColors {
            name: "color_nodal".into(),
        },
        flat_color: true,
        ..SceneOptions::course_1d()
    };
    (opts, no_depth_test())
}

/// How a course mesh is coloured: its `hardyglobal` scalar through the course's map, else an
/// already-mapped colour array (the text format), else its first scalar through the map.
pub fn course_colors(mesh: &Mesh) -> ColorSource {
    if mesh.point_array("hardyglobal").is_some() {
        ColorSource::Scalar {
            name: Some("hardyglobal".into()),
            map: ColorMap::course(),
            course: true,
        }
    } else if let Some(a) = mesh
        .point_arrays
        .iter()
        .find(|a| a.kind == ArrayKind::ColorScalars && a.components >= 3)
    {
        ColorSource::PointColors {
            name: a.name.clone(),
        }
    } else {
        ColorSource::Scalar {
            name: None,
            map: ColorMap::course(),
            course: true,
        }
    }
}

/// 1E of an edition at `frame` of `frames`.
pub fn project_1e(mesh: &Mesh, edition: Edition, frame: i64, frames: i64) -> SceneOptions {
    let base = SceneOptions {
        colors: course_colors(mesh),
        ..SceneOptions::course_1d()
    };
    match edition {
        Edition::E2016 => SceneOptions {
            projection: Projection::Course1E,
            shading: ShadingMode::Phong,
            lighting: LightingParameters::default(),
            light: LightDirection::Fixed,
            view: ViewDirection::Constant([0.0, 0.0, -1.0]),
            ..base
        },
        Edition::E2019 | Edition::E2021 => SceneOptions {
            projection: Projection::Camera(get_camera(frame, frames)),
            shading: ShadingMode::None,
            ..base
        },
    }
}

/// 1F of an edition at `frame` of `frames`.
pub fn project_1f(mesh: &Mesh, edition: Edition, frame: i64, frames: i64) -> SceneOptions {
    let camera: Camera = get_camera(frame, frames);
    let base = SceneOptions {
        colors: course_colors(mesh),
        projection: Projection::Camera(camera),
        ..SceneOptions::course_1d()
    };
    match edition {
        Edition::E2016 => {
            let look = normalize(sub(camera.position, camera.focus));
            SceneOptions {
                shading: ShadingMode::Phong,
                lighting: LightingParameters::default(),
                light: LightDirection::Fixed,
                view: ViewDirection::Constant([-look[0], -look[1], -look[2]]),
                ..base
            }
        }
        Edition::E2019 => SceneOptions {
            shading: ShadingMode::Gouraud,
            lighting: LightingParameters {
                ks: 2.3,
                alpha: 2.5,
                ..LightingParameters::default()
            },
            light: LightDirection::Fixed,
            view: ViewDirection::TowardEye,
            ..base
        },
        Edition::E2021 => SceneOptions {
            shading: ShadingMode::Gouraud,
            lighting: LightingParameters {
                ks: 2.8,
                alpha: 50.5,
                diffuse: Sidedness::OneSided,
                normalize_reflection: true,
                ..LightingParameters::default()
            },
            light: LightDirection::FromCamera,
            view: ViewDirection::TowardEye,
            ..base
        },
    }
}

/// The same options showing one term alone (the course's component images).
pub fn with_term(opts: &SceneOptions, term: ShadeTerm) -> SceneOptions {
    SceneOptions {
        term,
        ..opts.clone()
    }
}

crate::named::named_enum!(Edition, "edition", {
    E2016 => "2016",
    E2019 => "2019",
    E2021 => "2021",
});
