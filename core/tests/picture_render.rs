//! The picture features by their stated rules: supersampling against the N-times-larger render
//! box-filtered here, transparency against the opaque image and the depth buffer, orthographic
//! axis views against hand-worked projections, and the annotated picture against a golden image
//! (looked at once), the same on the plain path and at every thread count.

use meshshot_core::framing::{prepare, MapName, ProjectionKind, ViewPreset, ViewSpec};
use meshshot_core::mesh::{ArrayKind, DataArray, Mesh, ScalarType};
use meshshot_core::overlay::{BarPosition, Overlay, ScalarBar};
use meshshot_core::postprocess::{finish, Picture};
use meshshot_core::render::{render, RenderPath};
use meshshot_core::scene::{build_scene, ShadingMode};
use meshshot_core::Framebuffer;

fn render_spec(mesh: &Mesh, spec: &ViewSpec, path: RenderPath) -> Framebuffer {
    let p = prepare(mesh, spec).unwrap();
    let scene = build_scene(&p.mesh, &p.scene).unwrap();
    render(&scene, &p.render, path)
}

const FAST: RenderPath = RenderPath::Fast { threads: 2 };

fn small(width: usize, height: usize) -> ViewSpec {
    ViewSpec {
        width,
        height,
        ..ViewSpec::default()
    }
}

#[test]
fn ssaa_is_the_larger_render_box_filtered() {
    let mesh = meshshot_core::framing::demo_mesh(24);
    for n in [2usize, 3, 4] {
        let (w, h) = (64, 48);
        let spec = ViewSpec {
            ssaa: n,
            ..small(w, h)
        };
        let got = finish(&render_spec(&mesh, &spec, FAST), n, false);
        let big = render_spec(&mesh, &small(n * w, n * h), FAST);
        // The definition, written out: bytes (sum + n²/2) / n² over each n x n block, the
        // picture's top row first (the framebuffer's row 0 is the bottom).
        let mut want = Vec::new();
        for top in 0..h {
            let row = h - 1 - top;
            for col in 0..w {
                for c in 0..3 {
                    let mut sum = 0u32;
                    for j in 0..n {
                        for i in 0..n {
                            sum += big.get(n * col + i, n * row + j)[c] as u32;
                        }
                    }
                    want.push(((sum + (n * n / 2) as u32) / (n * n) as u32) as u8);
                }
            }
        }
        assert_eq!((got.width, got.height, got.channels), (w, h, 3));
        assert!(got.pixels == want, "ssaa {n}");
        let plain = finish(&render_spec(&mesh, &spec, RenderPath::Plain), n, false);
        assert!(plain == got, "ssaa {n}: plain and fast differ");
    }
}

#[test]
fn a_transparent_picture_is_the_opaque_one_with_coverage_as_alpha() {
    let mesh = meshshot_core::framing::demo_mesh(24);
    let opaque = ViewSpec {
        background: [255, 255, 255],
        ..small(80, 60)
    };
    let fb = render_spec(&mesh, &opaque, FAST);
    let clear = finish(
        &render_spec(
            &mesh,
            &ViewSpec {
                transparent: true,
                ..opaque.clone()
            },
            FAST,
        ),
        1,
        true,
    );
    let (mut zeros, mut full) = (0, 0);
    for top in 0..60 {
        for col in 0..80 {
            let px = clear.pixel(col, top);
            let row = 59 - top;
            assert_eq!(px[..3], fb.get(col, row), "({col}, {top})");
            let covered = fb.depth[row * 80 + col] != -1.0;
            assert_eq!(px[3], if covered { 255 } else { 0 }, "({col}, {top})");
            if covered {
                full += 1
            } else {
                zeros += 1;
                assert_eq!(px[..3], [255, 255, 255]);
            }
        }
    }
    assert!(zeros > 100 && full > 100, "{zeros} {full}");
}

/// A square of side 2 in the plane of the view's two axes (scalar 0) and a small triangle in
/// front of its upper-right quarter (scalar 1), both given in (right, up, toward-eye) terms.
fn marker_mesh(to_world: impl Fn([f64; 3]) -> [f64; 3]) -> Mesh {
    let local = [
        [-1.0, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
        [0.5, 0.5, 0.1],
        [0.9, 0.5, 0.1],
        [0.9, 0.9, 0.1],
    ];
    let mut mesh = Mesh {
        positions: local.iter().map(|&p| to_world(p)).collect(),
        triangles: vec![[0, 1, 2], [0, 2, 3], [4, 5, 6]],
        ..Mesh::default()
    };
    mesh.point_arrays.push(DataArray {
        name: "s".into(),
        kind: ArrayKind::Scalars,
        data_type: ScalarType::F64,
        components: 1,
        values: vec![0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0].into(),
    });
    mesh
}

#[test]
fn orthographic_axis_views_project_as_worked_by_hand() {
    // Parallel scale 1.25 on a 100-pixel-high picture: s = 50 / 1.25 = 40 pixels per unit
    // around the bounding box's centre (right/up 0, the depth shift does not matter). The
    // square spans columns 10..90; the marker columns 70..86 and, from the top, rows 14..30.
    // Each view: (right, up, toward the eye) in world axes, PyVista's conventions.
    type ToWorld = fn([f64; 3]) -> [f64; 3];
    let views: [(ViewPreset, ToWorld); 6] = [
        (ViewPreset::Xy, |[r, u, e]| [r, u, e]),
        (ViewPreset::Xz, |[r, u, e]| [r, -e, u]),
        (ViewPreset::Yz, |[r, u, e]| [e, r, u]),
        (ViewPreset::Yx, |[r, u, e]| [u, r, -e]),
        (ViewPreset::Zx, |[r, u, e]| [u, e, r]),
        (ViewPreset::Zy, |[r, u, e]| [-e, u, r]),
    ];
    let low = MapName::Viridis.color_map().lookup(0.0).color();
    let high = MapName::Viridis.color_map().lookup(1.0).color();
    let byte = |c: [f64; 3]| c.map(meshshot_core::shade::color_byte);
    for (view, to_world) in views {
        let mesh = marker_mesh(to_world);
        let spec = ViewSpec {
            view: Some(view),
            projection: ProjectionKind::Orthographic,
            parallel_scale: Some(1.25),
            shading: ShadingMode::None,
            color_map: Some(MapName::Viridis),
            ..small(100, 100)
        };
        let pic: Picture = finish(&render_spec(&mesh, &spec, FAST), 1, false);
        let at = |c, r| pic.pixel(c, r).to_vec();
        assert_eq!(at(80, 20), byte(high), "{view:?}: marker upper right");
        assert_eq!(at(20, 80), byte(low), "{view:?}: square lower left");
        assert_eq!(at(80, 80), byte(low), "{view:?}: square lower right");
        assert_eq!(at(20, 20), byte(low), "{view:?}: square upper left");
        for (c, r) in [(5, 50), (95, 50), (50, 5), (50, 95), (8, 8)] {
            assert_eq!(at(c, r), [0, 0, 0], "{view:?}: outside at ({c}, {r})");
        }
        for (c, r) in [(11, 50), (89, 50), (50, 11), (50, 89)] {
            assert_ne!(at(c, r), [0, 0, 0], "{view:?}: inside at ({c}, {r})");
        }
        // The marker's hypotenuse runs from (70, 30) to (86, 14) (top rows): below-right of it
        // is marker, above-left square.
        assert_eq!(at(84, 27), byte(high), "{view:?}");
        assert_eq!(at(72, 16), byte(low), "{view:?}");
    }
}

fn annotated(path: RenderPath) -> Picture {
    let mesh = meshshot_core::framing::demo_mesh(24);
    let spec = ViewSpec {
        ssaa: 2,
        color_map: Some(MapName::Plasma),
        ..small(240, 160)
    };
    let mut pic = finish(&render_spec(&mesh, &spec, path), 2, false);
    let (name, map) = meshshot_core::framing::scalar_bar_source(&mesh, &spec)
        .unwrap()
        .unwrap();
    let overlay = Overlay {
        title: Some("Isosurface (ssaa 2)".into()),
        scalar_bar: Some(ScalarBar {
            title: name,
            map,
            position: BarPosition::Right,
            ticks: 5,
        }),
        text_color: [255, 255, 255],
    };
    meshshot_core::overlay::draw(&mut pic, &overlay);
    pic
}

#[test]
fn the_annotated_picture_matches_its_golden_image_on_every_path() {
    let golden =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/picture_annotated.png");
    let pic = annotated(RenderPath::Plain);
    for path in [
        RenderPath::Fast { threads: 1 },
        RenderPath::Fast { threads: 2 },
        RenderPath::Fast { threads: 3 },
    ] {
        assert!(
            annotated(path) == pic,
            "{path:?} differs from the plain path"
        );
    }
    if std::env::var_os("MESHSHOT_BLESS").is_some() {
        meshshot_core::io::image::write_picture(&pic, &golden, Default::default()).unwrap();
    }
    let want = meshshot_core::io::image::read_image(&golden).unwrap();
    assert_eq!((want.width, want.height), (pic.width, pic.height));
    assert!(
        want.rgb == pic.pixels,
        "the annotated picture differs from {}",
        golden.display()
    );
}
