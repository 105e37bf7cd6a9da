//! The opacity rule (`raster::blend`): scenes with per-primitive opacities in, blended colour
//! bytes and depth bits out, checked against hand-worked arithmetic from the stated formula,
//! against the opaque image when every opacity is 1, and the fast path against the plain path
//! on random scenes at several thread counts, band heights and SIMD choices.

use meshshot_core::bench::{course_1e_options, scale_for_size};
use meshshot_core::generate::torus::torus;
use meshshot_core::io::image::{write_image, PngCompression, RgbImage};
use meshshot_core::mesh::{ArrayKind, Mesh};
use meshshot_core::raster::blend::{is_blended, render_blended};
use meshshot_core::raster::plain::{rasterize_triangle, FragmentSink};
use meshshot_core::raster::{Attrs, DeviceScene, PixelShader, RasterVertex, ATTR_NX, N_ATTRS};
use meshshot_core::render::{render_plain, RenderOptions, Simd};
use meshshot_core::scene::{build_scene, ColorSource, Projection, SceneOptions, ShadingMode};
use meshshot_core::Framebuffer;
use proptest::prelude::*;
mod common;
use common::array;
use common::{first_difference, renderer};

/// A device-space corner with depth `z` and colour `rgb` (unlit scenes).
fn v(x: f64, y: f64, z: f64, rgb: [f64; 3]) -> RasterVertex {
    let mut attrs = [0.0; N_ATTRS];
    attrs[0] = z;
    attrs[1..4].copy_from_slice(&rgb);
    RasterVertex { x, y, attrs }
}

/// An unlit scene of the given triangles (three corners each), segments and points.
fn unlit_scene(
    w: usize,
    h: usize,
    tris: &[[RasterVertex; 3]],
    segs: &[[RasterVertex; 2]],
    dots: &[RasterVertex],
    opacity: Vec<f64>,
) -> DeviceScene {
    let mut points = Vec::new();
    let mut triangles = Vec::new();
    for t in tris {
        let b = points.len() as u32;
        points.extend_from_slice(t);
        triangles.push([b, b + 1, b + 2]);
    }
    let mut segments = Vec::new();
    for s in segs {
        let b = points.len() as u32;
        points.extend_from_slice(s);
        segments.push([b, b + 1]);
    }
    let mut dot_ids = Vec::new();
    for d in dots {
        dot_ids.push(points.len() as u32);
        points.push(*d);
    }
    DeviceScene {
        width: w,
        height: h,
        points,
        triangles,
        face_shade: None,
        segments,
        dots: dot_ids,
        flat_color: false,
        cell_colors: None,
        shader: PixelShader::Unlit,
        opacity: Some(opacity),
    }
}

/// A triangle covering every pixel of a small image, at depth `z`.
fn cover(z: f64, rgb: [f64; 3]) -> [RasterVertex; 3] {
    [
        v(-1.0, -1.0, z, rgb),
        v(40.0, -1.0, z, rgb),
        v(-1.0, 40.0, z, rgb),
    ]
}

const RED: [f64; 3] = [1.0, 0.0, 0.0];
const GREEN: [f64; 3] = [0.0, 1.0, 0.0];
const BLUE: [f64; 3] = [0.0, 0.0, 1.0];

const CONFIGS: [(usize, usize); 7] = [(1, 0), (2, 0), (3, 0), (2, 1), (3, 3), (1, 5), (2, 16)];

/// The plain blended image, and every fast configuration (both SIMD choices) the same bytes.
fn plain_and_fast(scene: &DeviceScene, opts: &RenderOptions) -> Framebuffer {
    let plain = render_blended(scene, opts);
    for simd in [Simd::Auto, Simd::Portable] {
        for &(threads, band_height) in &CONFIGS {
            let mut fast = Framebuffer::new(0, 0);
            renderer(threads, band_height, simd).render_blended(scene, opts, &mut fast);
            if let Some(d) = first_difference(&plain, &fast) {
                panic!("fast path differs at {threads} threads, band height {band_height}, {simd:?}, depth test {}: {d}", opts.depth_test);
            }
        }
    }
    plain
}

fn opts(bg: [u8; 3]) -> RenderOptions {
    RenderOptions {
        background: bg,
        ..RenderOptions::default()
    }
}

#[test]
fn three_overlapping_triangles_by_hand() {
    // T0 red z 0.2 a 0.5 and T2 blue z 0.4 a 0.5 cover everything; T1 green z 0.6 a 0.25 the
    // lower left (at row 5 its right edge is at x < 3.5: pixel (5, 5) is not covered).
    let t1 = [
        v(-1.0, -1.0, 0.6, GREEN),
        v(3.5, -1.0, 0.6, GREEN),
        v(-1.0, 30.0, 0.6, GREEN),
    ];
    let tris = [cover(0.2, RED), t1, cover(0.4, BLUE)];
    let scene = unlit_scene(8, 8, &tris, &[], &[], vec![0.5, 0.25, 0.5]);
    let fb = plain_and_fast(&scene, &opts([10, 20, 30]));
    // Far to near: T0, T2, T1. From (10, 20, 30):
    // T0: (0.5*255 + 0.5*10, 0.5*20, 0.5*30) = (132.5, 10, 15)
    // T2: (0.5*132.5, 0.5*10, 0.5*255 + 0.5*15) = (66.25, 5, 135)
    // T1: (0.75*66.25, 0.25*255 + 0.75*5, 0.75*135) = (49.6875, 67.5, 101.25) -> 50, 68, 101.
    assert_eq!(fb.get(0, 0), [50, 68, 101]);
    assert_eq!(fb.depth[0], 0.6);
    // Without T1: (66.25, 5, 135) -> 66, 5, 135; the depth is T2's.
    assert_eq!(fb.get(5, 5), [66, 5, 135]);
    assert_eq!(fb.depth[5 * 8 + 5], 0.4);
    // The submission order does not matter when the depths differ.
    let reversed = [tris[2], tris[1], tris[0]];
    let scene2 = unlit_scene(8, 8, &reversed, &[], &[], vec![0.5, 0.25, 0.5]);
    assert_eq!(plain_and_fast(&scene2, &opts([10, 20, 30])), fb);
    // And `render_plain` / `Renderer::render` dispatch to the rule.
    assert!(is_blended(&scene));
    assert_eq!(render_plain(&scene, &opts([10, 20, 30])), fb);
    assert_eq!(
        renderer(2, 0, Simd::Auto).render_new(&scene, &opts([10, 20, 30])),
        fb
    );
    // The colour-only render (movie frames) blends too, into a used buffer.
    let mut rgb = vec![7u8; 5];
    renderer(1, 0, Simd::Auto).render_rgb(&scene, &opts([10, 20, 30]), &mut rgb);
    assert_eq!(rgb, fb.rgb);
}

#[test]
fn ties_at_equal_depth_go_by_id() {
    // Equal z: the smaller id is blended first, the later one lies on top.
    // Red then green from black: (127.5, 0, 0) then (63.75, 127.5, 0) -> 64, 128, 0.
    let scene = unlit_scene(
        6,
        5,
        &[cover(0.5, RED), cover(0.5, GREEN)],
        &[],
        &[],
        vec![0.5, 0.5],
    );
    assert_eq!(
        plain_and_fast(&scene, &opts([0, 0, 0])).get(2, 2),
        [64, 128, 0]
    );
    let swapped = unlit_scene(
        6,
        5,
        &[cover(0.5, GREEN), cover(0.5, RED)],
        &[],
        &[],
        vec![0.5, 0.5],
    );
    assert_eq!(
        plain_and_fast(&swapped, &opts([0, 0, 0])).get(2, 2),
        [128, 64, 0]
    );
    // 0 and -0 tie too, and the depth written is the later one's, bit for bit.
    let signed = unlit_scene(
        6,
        5,
        &[cover(0.0, RED), cover(-0.0, GREEN)],
        &[],
        &[],
        vec![0.5, 0.5],
    );
    let fb = plain_and_fast(&signed, &opts([0, 0, 0]));
    assert_eq!(fb.get(2, 2), [64, 128, 0]);
    // The depth written is the opaque path's, bit for bit (the interpolation turns -0 into +0).
    let mut opaque = signed.clone();
    opaque.opacity = None;
    let want = render_plain(&opaque, &opts([0, 0, 0]));
    let bits = |d: &[f64]| d.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&fb.depth), bits(&want.depth));
}

#[test]
fn without_the_depth_test_the_order_is_the_id() {
    // The near red first, the far green second.
    let scene = unlit_scene(
        6,
        5,
        &[cover(0.9, RED), cover(0.1, GREEN)],
        &[],
        &[],
        vec![0.5, 0.5],
    );
    let off = RenderOptions {
        depth_test: false,
        ..RenderOptions::default()
    };
    let fb = plain_and_fast(&scene, &off);
    assert_eq!(fb.get(1, 1), [64, 128, 0]);
    assert_eq!(fb.depth[6 + 1], 0.1);
    // With it: green (far) first, then red: (127.5, 63.75, 0) -> 128, 64, 0 at depth 0.9.
    let fb = plain_and_fast(&scene, &opts([0, 0, 0]));
    assert_eq!(fb.get(1, 1), [128, 64, 0]);
    assert_eq!(fb.depth[6 + 1], 0.9);
}

#[test]
fn fragments_below_minus_one_do_not_count() {
    // z -1.5 never passes the opaque test, so it is not blended; z -1 is.
    let scene = unlit_scene(
        4,
        4,
        &[cover(-1.5, RED), cover(-1.0, GREEN)],
        &[],
        &[],
        vec![0.5, 0.5],
    );
    let fb = plain_and_fast(&scene, &opts([100, 100, 100]));
    // Only green over grey: (50, 127.5 + 50, 50) -> 50, 178, 50.
    assert_eq!(fb.get(3, 3), [50, 178, 50]);
    assert_eq!(fb.depth[15], -1.0);
    let alone = unlit_scene(4, 4, &[cover(-1.5, RED)], &[], &[], vec![0.5]);
    let fb = plain_and_fast(&alone, &opts([100, 100, 100]));
    assert!(fb.rgb.iter().all(|&b| b == 100) && fb.depth.iter().all(|&d| d == -1.0));
}

#[test]
fn segments_and_points_blend_by_the_same_rule() {
    // An opaque red triangle at z 0, a white segment along row 3 at z 0.5 (a 0.5), a blue
    // point at (5, 5) z 0.7 (a 0.25) and a black point on the segment at (2, 3), z 0.3 (a 0.5).
    let white = [1.0, 1.0, 1.0];
    let scene = unlit_scene(
        8,
        8,
        &[cover(0.0, RED)],
        &[[v(0.0, 3.0, 0.5, white), v(7.0, 3.0, 0.5, white)]],
        &[v(5.0, 5.0, 0.7, BLUE), v(2.0, 3.0, 0.3, [0.0; 3])],
        vec![1.0, 0.5, 0.25, 0.5],
    );
    let fb = plain_and_fast(&scene, &opts([0, 0, 0]));
    // Off the segment and points: the opaque red.
    assert_eq!(fb.get(1, 1), [255, 0, 0]);
    // Segment over red: (255, 127.5, 127.5) -> 255, 128, 128.
    assert_eq!(fb.get(6, 3), [255, 128, 128]);
    assert_eq!(fb.depth[3 * 8 + 6], 0.5);
    // Blue point over red: (0.75*255, 0, 0.25*255) = (191.25, 0, 63.75) -> 191, 0, 64.
    assert_eq!(fb.get(5, 5), [191, 0, 64]);
    // Red, then the black point (127.5, 0, 0), then the segment:
    // (127.5 + 63.75, 127.5, 127.5) -> 191, 128, 128.
    assert_eq!(fb.get(2, 3), [191, 128, 128]);
}

#[test]
fn a_transparent_primitive_changes_nothing_but_the_depth() {
    // Opacity 0: the colour is the background's, the depth is still the fragment's (coverage).
    let scene = unlit_scene(5, 5, &[cover(0.25, RED)], &[], &[], vec![0.0]);
    let fb = plain_and_fast(&scene, &opts([1, 2, 3]));
    assert_eq!(fb.get(2, 2), [1, 2, 3]);
    assert_eq!(fb.depth[12], 0.25);
}

/// A random mesh in pixel coordinates: triangles of every size at depths with many ties,
/// segments and points, colours per point and per cell.
#[derive(Debug, Clone)]
struct RandomCase {
    width: usize,
    height: usize,
    positions: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
    lines: Vec<[u32; 2]>,
    vertices: Vec<u32>,
    shading: ShadingMode,
    cell_colors: bool,
    flat_color: bool,
    depth_test: bool,
    line_width: u32,
    point_size: u32,
    opacity_seed: Vec<u8>,
}

fn coord(size: usize) -> impl Strategy<Value = f64> {
    let s = size as f64;
    prop_oneof![
        4 => -0.3 * s..1.3 * s,
        2 => (0..=size as i64).prop_map(|k| k as f64),
        1 => prop_oneof![Just(-1e6), Just(1e6), Just(1e300)],
    ]
}

fn depth() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => prop_oneof![Just(-0.5), Just(0.0), Just(-0.0), Just(0.5), Just(-1.0)],
        2 => -1.2..1.0f64,
        1 => prop_oneof![Just(-3.0), Just(2.0)],
    ]
}

fn random_case() -> impl Strategy<Value = RandomCase> {
    (1usize..=40, 1usize..=36).prop_flat_map(|(w, h)| {
        let point = move || (coord(w), coord(h), depth()).prop_map(|(x, y, z)| [x, y, z]);
        (
            prop::collection::vec((point(), point(), point()), 0..80),
            prop::collection::vec((point(), point()), 0..12),
            prop::collection::vec(point(), 0..12),
            prop_oneof![
                Just(ShadingMode::None),
                Just(ShadingMode::Flat),
                Just(ShadingMode::Gouraud),
                Just(ShadingMode::Phong)
            ],
            (any::<bool>(), any::<bool>(), prop::bool::weighted(0.75)),
            (0u32..=4, 0u32..=4),
            prop::collection::vec(any::<u8>(), 1..64),
        )
            .prop_map(
                move |(
                    tris,
                    segs,
                    dots,
                    shading,
                    (cell_colors, flat_color, depth_test),
                    (lw, ps),
                    opacity_seed,
                )| {
                    let mut positions = Vec::new();
                    let mut triangles = Vec::new();
                    for (a, b, c) in tris {
                        let k = positions.len() as u32;
                        positions.extend([a, b, c]);
                        triangles.push([k, k + 1, k + 2]);
                    }
                    let mut lines = Vec::new();
                    for (a, b) in segs {
                        let k = positions.len() as u32;
                        positions.extend([a, b]);
                        lines.push([k, k + 1]);
                    }
                    let mut vertices = Vec::new();
                    for p in dots {
                        vertices.push(positions.len() as u32);
                        positions.push(p);
                    }
                    RandomCase {
                        width: w,
                        height: h,
                        positions,
                        triangles,
                        lines,
                        vertices,
                        shading,
                        cell_colors,
                        flat_color,
                        depth_test,
                        line_width: lw,
                        point_size: ps,
                        opacity_seed,
                    }
                },
            )
    })
}

/// The case's scene (through the real scene builder) and render options; opacities from the
/// seed: 1, 0, 0.5, 0.25 or a byte's fraction.
fn build(c: &RandomCase, all_opaque: bool) -> (DeviceScene, RenderOptions) {
    let np = c.positions.len();
    let colors = (0..3 * np)
        .map(|k| ((k as f64) * 0.37).sin().abs())
        .collect();
    let (nt, nl, nv) = (c.triangles.len(), c.lines.len(), c.vertices.len());
    let mesh = Mesh {
        positions: c.positions.clone().into(),
        triangles: c.triangles.clone(),
        lines: c.lines.clone(),
        vertices: c.vertices.clone(),
        triangle_cells: (0..nt as u32).map(|i| i % 3).collect(),
        line_cells: (0..nl as u32).map(|i| i % 3).collect(),
        vertex_cells: (0..nv as u32).map(|i| (i + 1) % 3).collect(),
        point_arrays: vec![array("rgb", ArrayKind::ColorScalars, 3, colors)],
        cell_arrays: vec![array(
            "crgb",
            ArrayKind::ColorScalars,
            3,
            vec![0.9, 0.1, 0.4, 0.2, 0.8, 0.3, 0.5, 0.5, 1.0],
        )],
        ..Mesh::default()
    };
    let so = SceneOptions {
        width: c.width,
        height: c.height,
        projection: Projection::Identity,
        colors: if c.cell_colors {
            ColorSource::CellColors {
                name: "crgb".into(),
            }
        } else {
            ColorSource::PointColors { name: "rgb".into() }
        },
        flat_color: c.flat_color,
        shading: c.shading,
        ..SceneOptions::course_1d()
    };
    let mut scene = build_scene(&mesh, &so).unwrap().device;
    let n = scene.primitives();
    let s = &c.opacity_seed;
    scene.opacity = Some(
        (0..n)
            .map(|k| {
                if all_opaque {
                    return 1.0;
                }
                match s[k % s.len()] % 6 {
                    0 | 1 => 1.0,
                    2 => 0.0,
                    3 => 0.5,
                    4 => 0.25,
                    _ => f64::from(s[(k + 1) % s.len()]) / 255.0,
                }
            })
            .collect(),
    );
    let ro = RenderOptions {
        depth_test: c.depth_test,
        background: [3, 7, 11],
        line_width: c.line_width,
        point_size: c.point_size,
    };
    (scene, ro)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// The fast path gives the plain path's bytes at every thread count and band height, with
    /// the AVX2 and the portable code.
    #[test]
    fn fast_matches_plain_on_random_scenes(c in random_case()) {
        let (scene, ro) = build(&c, false);
        let plain = plain_and_fast(&scene, &ro);
        // The entry points dispatch to the rule whenever an opacity is below 1.
        if is_blended(&scene) {
            prop_assert_eq!(render_plain(&scene, &ro), plain.clone());
            prop_assert_eq!(renderer(3, 0, Simd::Auto).render_new(&scene, &ro), plain);
        }
    }

    /// Every opacity 1: the rule reproduces the opaque z-buffer image, colour and depth.
    #[test]
    fn all_opaque_is_the_opaque_image(c in random_case()) {
        let (mut scene, ro) = build(&c, true);
        let blended = plain_and_fast(&scene, &ro);
        scene.opacity = None;
        let opaque = render_plain(&scene, &ro);
        if let Some(d) = first_difference(&opaque, &blended) {
            panic!("all-opaque blend differs from the opaque image: {d}");
        }
    }
}

/// Counts the fragments at each pixel that count under the depth test (z >= -1).
struct Layers {
    width: usize,
    count: Vec<u32>,
}

impl FragmentSink for Layers {
    fn fragment(&mut self, col: usize, row: usize, attrs: &Attrs) {
        if attrs[0] >= -1.0 {
            self.count[row * self.width + col] += 1;
        }
    }
}

/// The number of counted triangle fragments at each pixel, by the scan rule.
fn layer_counts(scene: &DeviceScene) -> Vec<u32> {
    let (w, h) = (scene.width, scene.height);
    let mut layers = Layers {
        width: w,
        count: vec![0; w * h],
    };
    for i in 0..scene.triangles.len() {
        rasterize_triangle(&scene.triangle(i), w, h, &mut layers);
    }
    layers.count
}

/// The invariants of a blend at opacity 0.5 against the opaque image: uncovered pixels keep
/// the background; one-layer pixels are exactly `0.5 s + 0.5 bg` of the opaque bytes `s`; deeper
/// ones lie within `[0.5 s, 0.5 s + 127.5]`, rounded. At least `min_single` one-layer pixels
/// and `min_deeper` deeper ones.
fn check_half_opacity(
    fb: &Framebuffer,
    opaque: &Framebuffer,
    layers: &[u32],
    bg: [u8; 3],
    min_single: usize,
    min_deeper: usize,
) {
    let (mut one, mut deeper) = (0, 0);
    for (p, &n) in layers.iter().enumerate() {
        let (got, s) = (&fb.rgb[3 * p..3 * p + 3], &opaque.rgb[3 * p..3 * p + 3]);
        match n {
            0 => assert_eq!(got, bg),
            1 => {
                one += 1;
                for k in 0..3 {
                    assert_eq!(got[k], layered(bg[k], s[k], 1), "pixel {p}");
                }
            }
            _ => {
                deeper += 1;
                for k in 0..3 {
                    let lo = 0.5 * f64::from(s[k]);
                    let g = f64::from(got[k]);
                    assert!(g + 0.5 >= lo && g - 0.5 <= lo + 127.5, "pixel {p}");
                }
            }
        }
    }
    assert!(
        one >= min_single && deeper >= min_deeper,
        "{one} single, {deeper} deeper pixels"
    );
}

/// The blend of `n` layers of bytes `s` at opacity 0.5 over `bg`, by the formula.
fn layered(bg: u8, s: u8, n: u32) -> u8 {
    let mut c = f64::from(bg);
    for _ in 0..n {
        c = 0.5 * f64::from(s) + 0.5 * c;
    }
    (c + 0.5).floor().min(255.0) as u8
}

/// A torus at opacity 0.5 (the golden image, looked at once: target/tmp/blend_torus_*.png).
/// Exact invariants instead of stored bytes: the plain and fast paths agree; the depth is the
/// opaque render's; where one layer covers a pixel its bytes are `0.5 s + 0.5 bg` of the opaque
/// bytes `s`; deeper pixels lie between the nearest layer's half and that plus half the
/// background's range; and an unlit one-colour torus has, at every pixel, exactly the blend of
/// as many layers as the scan rule puts there.
#[test]
fn golden_torus_at_half_opacity() {
    let size = 320;
    let mut mesh = torus(60);
    scale_for_size(&mut mesh, size);
    let so = course_1e_options(&mesh, size);
    let mut scene = build_scene(&mesh, &so).unwrap().device;
    let bg = [20u8, 30, 60];
    let ro = opts(bg);
    let opaque = render_plain(&scene, &ro);
    scene.opacity = Some(vec![0.5; scene.primitives()]);
    let fb = plain_and_fast(&scene, &ro);
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    write_image(
        &RgbImage::from_framebuffer(&fb),
        &dir.join("blend_torus_half.png"),
        PngCompression::Fast,
    )
    .unwrap();
    write_image(
        &RgbImage::from_framebuffer(&opaque),
        &dir.join("blend_torus_opaque.png"),
        PngCompression::Fast,
    )
    .unwrap();
    let bits = |d: &[f64]| d.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&fb.depth), bits(&opaque.depth));

    let layers = layer_counts(&scene);
    check_half_opacity(&fb, &opaque, &layers, bg, 0, 10_000);

    // Only the triangles whose first normal points to +z: a shell with many one-layer pixels.
    let mut shell = scene.clone();
    let front = |t: &[u32; 3]| shell.points[t[0] as usize].attrs[ATTR_NX + 2] > 0.0;
    let kept: Vec<[u32; 3]> = scene.triangles.iter().copied().filter(front).collect();
    assert!(shell.face_shade.is_none() && shell.cell_colors.is_none());
    shell.triangles = kept;
    shell.opacity = None;
    let shell_opaque = render_plain(&shell, &ro);
    shell.opacity = Some(vec![0.5; shell.primitives()]);
    let shell_fb = plain_and_fast(&shell, &ro);
    check_half_opacity(
        &shell_fb,
        &shell_opaque,
        &layer_counts(&shell),
        bg,
        10_000,
        100,
    );
    write_image(
        &RgbImage::from_framebuffer(&shell_fb),
        &dir.join("blend_torus_shell_half.png"),
        PngCompression::Fast,
    )
    .unwrap();

    // One colour, unlit: order cannot matter, so every pixel is the blend of its layer count.
    scene.shader = PixelShader::Unlit;
    for pt in &mut scene.points {
        pt.attrs[1..4].copy_from_slice(&[0.8, 0.4, 1.0]);
    }
    let fb = plain_and_fast(&scene, &ro);
    let s = [204u8, 102, 255]; // ceil441(255 c)
    for (p, &n) in layers.iter().enumerate() {
        for k in 0..3 {
            assert_eq!(fb.rgb[3 * p + k], layered(bg[k], s[k], n), "pixel {p}");
        }
    }
    let max_layers = layers.iter().max().copied().unwrap_or(0);
    assert!(
        max_layers >= 4,
        "the torus shows {max_layers} layers at most"
    );
}
