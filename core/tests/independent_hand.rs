//! Hand-worked pixels: tiny scenes in, through the library's presets and both render paths, a
//! few pixels' bytes and depths out, each compared with arithmetic done here from SPEC.md (the
//! derivation is in the comment above each value). One test per rule: the depth test's -1 start
//! and tie, the 1e-5 of the row, column and byte rules, the colour map's breakpoints and f32
//! cast, the 1E fixed mapping, the camera, and each edition's lighting.

use meshshot_core::course::{self, Edition};
use meshshot_core::mesh::{ArrayKind, DataArray, Mesh, ScalarType};
use meshshot_core::render::{render, RenderOptions, RenderPath};
use meshshot_core::scene::{build_scene, SceneOptions};
use meshshot_core::shade::ShadeTerm;
use meshshot_core::Framebuffer;

const PATHS: [RenderPath; 2] = [RenderPath::Plain, RenderPath::Fast { threads: 2 }];

/// One triangle per entry: three corners and one value for all three (a scalar, or a colour).
struct Tri {
    corners: [[f64; 3]; 3],
    scalar: f64,
    color: [f64; 3],
    normal: [f64; 3],
}

fn tri(corners: [[f64; 3]; 3], scalar: f64) -> Tri {
    Tri {
        corners,
        scalar,
        color: [0.0; 3],
        normal: [0.0, 0.0, 1.0],
    }
}

fn mesh_of(tris: &[Tri]) -> Mesh {
    let array = |name: &str, kind, components, values: Vec<f64>| DataArray {
        name: name.into(),
        kind,
        data_type: ScalarType::F64,
        components,
        values: values.into(),
    };
    let (mut positions, mut triangles) = (Vec::new(), Vec::new());
    let (mut scalars, mut colors, mut normals) = (Vec::new(), Vec::new(), Vec::new());
    for (i, t) in tris.iter().enumerate() {
        for c in t.corners {
            positions.push(c);
            scalars.push(t.scalar);
            colors.extend_from_slice(&t.color);
            normals.extend_from_slice(&t.normal);
        }
        let b = 3 * i as u32;
        triangles.push([b, b + 1, b + 2]);
    }
    Mesh {
        format: "hand-made".into(),
        positions: positions.into(),
        triangles,
        point_arrays: vec![
            array("hardyglobal", ArrayKind::Scalars, 1, scalars),
            array("color", ArrayKind::ColorScalars, 3, colors),
            array("Normals", ArrayKind::Normals, 3, normals),
        ],
        ..Mesh::default()
    }
}

/// Renders on both paths (which must agree) and returns the image.
fn draw(mesh: &Mesh, opts: &SceneOptions, ro: &RenderOptions) -> Framebuffer {
    let scene = build_scene(mesh, opts).unwrap();
    let plain = render(&scene, ro, PATHS[0]);
    let fast = render(&scene, ro, PATHS[1]);
    assert_eq!(plain.rgb, fast.rgb, "plain and fast paths differ");
    plain
}

fn px(fb: &Framebuffer, col: usize, row: usize) -> [u8; 3] {
    fb.get(col, row)
}

/// A right triangle with its right angle at `(x, y)` and legs of `size` along +x and +y.
fn right(x: f64, y: f64, z: f64, size: f64) -> [[f64; 3]; 3] {
    [[x, y, z], [x + size, y, z], [x, y + size, z]]
}

#[test]
fn depth_buffer_starts_at_minus_one_and_the_later_triangle_wins_a_tie() {
    // SPEC §2.4: zbuf starts at -1 and a fragment is kept when z >= zbuf.
    // Scalars at breakpoints give SPEC §4's colours exactly: 1 -> (71,71,219), 2 -> (0,0,91),
    // 3 -> (0,128,0), 4 -> (255,96,0), 5 -> (107,0,0); ceil441(255 * k/255) = k.
    let mesh = mesh_of(&[
        // A and B: the same corners at z = -0.5; B is later and wins the tie everywhere.
        tri(right(10.0, 10.0, -0.5, 20.0), 1.0),
        tri(right(10.0, 10.0, -0.5, 20.0), 2.0),
        // C at z = -1 exactly: equal to the cleared buffer, so kept (z >= -1).
        tri(right(50.0, 10.0, -1.0, 20.0), 3.0),
        // D at z = -0.2 before E at z = -0.3: D is nearer (larger z wins), E is rejected.
        tri(right(90.0, 10.0, -0.2, 20.0), 5.0),
        tri(right(90.0, 10.0, -0.3, 20.0), 4.0),
    ]);
    let (opts, ro) = course::project_1d(3);
    let fb = draw(&mesh, &opts, &ro);
    assert_eq!(px(&fb, 12, 12), [0, 0, 91], "tie: the later triangle B");
    assert_eq!(px(&fb, 52, 12), [0, 128, 0], "z = -1 is kept");
    assert_eq!(fb.depth[12 * 1000 + 52], -1.0);
    assert_eq!(px(&fb, 92, 12), [107, 0, 0], "the nearer triangle D");
    assert_eq!(fb.depth[12 * 1000 + 92], -0.2);
    // Without the depth test (1B, phase 1) the last triangle drawn wins: E.
    let fb = draw(&mesh, &opts, &course::no_depth_test());
    assert_eq!(px(&fb, 92, 12), [255, 96, 0], "no depth test: the later E");
}

#[test]
fn row_column_and_byte_rules_use_a_tolerance_of_1e_5() {
    // Right triangles with a vertical left edge at x = 100 + d and a horizontal bottom at
    // y = 100 + d (so every row's left end is exactly 100 + d: `x_a + t * 0`).
    // ceil441(100 + 5e-6) = ceil(99.999995) = 100: column 100 and row 100 are drawn.
    // ceil441(100 + 2e-5) = ceil(100.00001) = 101: they are not.
    // The apex at y = 100 + d + 20 - 2d: floor441(120 - 5e-6) = floor(120.000005) = 120 drawn;
    // floor441(120 - 2e-5) = floor(119.99999) = 119 not.
    // Colours (1B's point colours, no map): 255 c = 100.000005 -> ceil(99.999995) = 100;
    // 255 c = 100.00002 -> ceil(100.00001) = 101.
    let d_in = 5e-6;
    let d_out = 2e-5;
    let t = |x0: f64, d: f64| Tri {
        corners: [
            [x0 + d, 100.0 + d, 0.0],
            [x0 + 15.0, 100.0 + d, 0.0],
            [x0 + d, 120.0 - d, 0.0],
        ],
        scalar: 1.0,
        color: [(100.0 + d) / 255.0, 0.5, 1.0],
        normal: [0.0, 0.0, 1.0],
    };
    let mesh = mesh_of(&[t(100.0, d_in), t(200.0, d_out)]);
    let fb = draw(
        &mesh,
        &course::project_1b_options(),
        &course::no_depth_test(),
    );
    // 255 * 0.5 = 127.5 -> 128; 255 * 1 = 255.
    assert_eq!(px(&fb, 100, 100), [100, 128, 255], "inside by 5e-6");
    assert_eq!(
        px(&fb, 100, 120),
        [100, 128, 255],
        "apex row inside by 5e-6"
    );
    assert_eq!(
        px(&fb, 200, 100),
        [0, 0, 0],
        "outside by 2e-5 (column and row)"
    );
    assert_eq!(
        px(&fb, 201, 101),
        [101, 128, 255],
        "byte 100.00002 rounds up"
    );
    assert_eq!(px(&fb, 200, 119), [0, 0, 0], "column 200 outside by 2e-5");
    assert_eq!(
        px(&fb, 201, 119),
        [0, 0, 0],
        "apex row 120 - 2e-5 ends at row 119, col 200"
    );
    // Row 118 of the second triangle: t = 17.99998 / 19.99996 on the long edge from
    // (215, 100.00002) to (200.00002, 119.99998): x = 215 - 0.9 * 14.99998 = 201.5: columns
    // 201 ..= 201.
    assert_eq!(px(&fb, 201, 118), [101, 128, 255]);
    assert_eq!(px(&fb, 202, 118), [0, 0, 0]);
}

#[test]
fn colour_map_breakpoints_midpoints_and_the_f32_cast() {
    // SPEC §4, one flat triangle per value (all corners share it, so every pixel has it):
    // p = (v - lo) / (hi - lo), channel = from + p (to - from), byte = ceil441(channel).
    let cases: [(f64, [u8; 3]); 12] = [
        (1.0, [71, 71, 219]),
        // [1,2) p = .5: (71 - 35.5, 71 - 35.5, 219 - 64) = (35.5, 35.5, 155) -> (36, 36, 155).
        (1.5, [36, 36, 155]),
        (2.0, [0, 0, 91]),
        // [2,2.5) p = .5: (0, 127.5, 91 + 82) -> (0, 128, 173).
        (2.25, [0, 128, 173]),
        // [2.5,3) p = .5: (0, 255 - 63.5, 255 - 127.5) -> (0, 192, 128).
        (2.75, [0, 192, 128]),
        // [3,3.5) p = .5: (127.5, 191.5, 0) -> (128, 192, 0).
        (3.25, [128, 192, 0]),
        // [3.5,4) p = .5: (255, 255 - 79.5, 0) -> (255, 176, 0).
        (3.75, [255, 176, 0]),
        // [4,5) p = .5: (255 - 74, 48, 0) -> (181, 48, 0).
        (4.5, [181, 48, 0]),
        // [5,6) p = .5: (107 + 58.5, 38, 38) -> (166, 38, 38).
        (5.5, [166, 38, 38]),
        // Below 1 in f64 but 1.0 as f32 (f32 spacing below 1 is 6e-8): inside the map.
        (1.0 - 1e-9, [71, 71, 219]),
        // f32(2.0019608616828917) = 2.0019607543945312 (= 2 + 8225 / 2^22): p = 0.00392150879,
        // green 255 p = 0.99998474 -> ceil(0.99997474) = 1; blue 91 + 164 p = 91.643 -> 92.
        // (In f64 the green would be 1.0000395 -> 2.)
        (2.0019608616828917, [0, 1, 92]),
        // 4.999999999 as f32 is 5.0: (107, 0, 0), not the end of [4, 5).
        (4.999999999, [107, 0, 0]),
    ];
    let tris: Vec<Tri> = cases
        .iter()
        .enumerate()
        .map(|(i, &(v, _))| tri(right(30.0 * i as f64, 500.0, -0.5, 20.0), v))
        .collect();
    let mesh = mesh_of(&tris);
    let (opts, ro) = course::project_1d(3);
    let fb = draw(&mesh, &opts, &ro);
    for (i, (v, want)) in cases.iter().enumerate() {
        assert_eq!(px(&fb, 30 * i + 2, 502), *want, "scalar {v}");
    }
    // 5.9999999999 is inside [1, 6) in f64 but 6.0 as f32: outside, an error in course mode.
    let bad = mesh_of(&[tri(right(10.0, 10.0, -0.5, 5.0), 5.9999999999)]);
    assert!(build_scene(&bad, &opts).is_err(), "f32(5.9999999999) = 6");
    let below = mesh_of(&[tri(right(10.0, 10.0, -0.5, 5.0), 0.9999)]);
    assert!(build_scene(&below, &opts).is_err(), "0.9999 < 1");
}

#[test]
fn phases_1_and_2_take_vertex_zero_colour() {
    // One triangle with scalars 1, 2, 3 at its corners (in input order): phases 1 and 2 colour
    // every pixel with corner 0's (71,71,219); phase 3 interpolates, and at corner 1 (40, 10),
    // the right end of row 10, it shows corner 1's own colour (0,0,91).
    let mut mesh = mesh_of(&[tri(right(10.0, 10.0, -0.5, 30.0), 1.0)]);
    mesh.point_arrays[0].values = vec![1.0, 2.0, 3.0].into();
    for phase in [1, 2] {
        let (opts, ro) = course::project_1d(phase);
        let fb = draw(&mesh, &opts, &ro);
        assert_eq!(px(&fb, 39, 10), [71, 71, 219], "phase {phase}");
        assert_eq!(px(&fb, 10, 39), [71, 71, 219], "phase {phase}");
    }
    let (opts, ro) = course::project_1d(3);
    let fb = draw(&mesh, &opts, &ro);
    // Row 10, column 40: the right end, at corner 1 exactly: scalar 2 -> (0, 0, 91).
    assert_eq!(px(&fb, 40, 10), [0, 0, 91]);
}

#[test]
fn edition_2016_1e_fixed_mapping_and_per_pixel_phong() {
    // World corners with X = (x+10)*50, Y = (y+10)*50, Z = (z-10)*0.05:
    // (-9.9, -9.9, 0) -> (5, 5, -0.5); (-9.1, -9.9, 0) -> (45, 5); (-9.9, -9.1, 0) -> (5, 45).
    // Normal (0, 0, 1) everywhere, scalar 1: c = (71, 71, 219)/255.
    // L = (-0.6, 0, -0.8), V = (0, 0, -1): L.N = -0.8, diffuse |L.N| = 0.8,
    // R = 2(-0.8)(0,0,1) - L = (0.6, 0, -0.8), R.V = 0.8,
    // spec = 5.3 * 0.8^7.5 = 5.3 * 0.187575 = 0.994147, shade = 0.3 + 0.56 + 0.994147 = 1.854147.
    // bytes: 255 * 0.278431 * 1.854147 = 131.644 -> 132; blue 0.858824 * 1.854 > 1 -> 255.
    // (alpha 8.5 would give 117.5 -> 118; V = (0,0,+1) gives R.V = -0.8, no specular: 61.06 -> 62.)
    // A second triangle with the normal (0, 0, 0.5) (not renormalised, SPEC §5):
    // L.N = -0.4, diffuse 0.4, R = (0, 0, -0.4) - L = (0.6, 0, 0.4), R.V = -0.4 -> no specular:
    // shade = 0.3 + 0.28 = 0.58: 255 * 0.278431 * 0.58 = 41.18 -> 42; blue 127.02 -> 128.
    // World z = -10 maps to Z = -1: still drawn (z >= -1).
    let at = |x: f64, y: f64, z: f64| [[x, y, z], [x + 0.8, y, z], [x, y + 0.8, z]];
    let mut half = tri(at(-8.9, -9.9, -10.0), 1.0);
    half.normal = [0.0, 0.0, 0.5];
    let mesh = mesh_of(&[tri(at(-9.9, -9.9, 0.0), 1.0), half]);
    let opts = course::project_1e(&mesh, Edition::E2016, 0, 1000);
    let ro = RenderOptions::default();
    let fb = draw(&mesh, &opts, &ro);
    assert_eq!(px(&fb, 6, 6), [132, 132, 255]);
    assert_eq!(fb.depth[6 * 1000 + 6], -0.5, "Z = (0 - 10) * 0.05");
    // The triangle spans X 5..=45: pixel 45 on row 5 is drawn, 46 is not; Y likewise.
    assert_ne!(px(&fb, 45, 5), [0, 0, 0]);
    assert_eq!(px(&fb, 46, 5), [0, 0, 0]);
    assert_ne!(px(&fb, 5, 45), [0, 0, 0]);
    assert_eq!(px(&fb, 5, 46), [0, 0, 0]);
    // (-8.9 + 10) * 50 = 55.
    assert_eq!(px(&fb, 56, 6), [42, 42, 128]);
    assert_eq!(fb.depth[6 * 1000 + 56], -1.0, "Z = (-10 - 10) * 0.05");
    // Each term alone (SPEC §5's component images): ambient 0.3 -> 255*0.278431*0.3 = 21.3 -> 22,
    // blue 65.7 -> 66; diffuse 0.56 -> 39.76 -> 40, blue 122.64 -> 123; specular 0.994147 ->
    // 70.58 -> 71, blue 217.7 -> 218.
    for (term, want) in [
        (ShadeTerm::Ambient, [22, 22, 66]),
        (ShadeTerm::Diffuse, [40, 40, 123]),
        (ShadeTerm::Specular, [71, 71, 218]),
    ] {
        let fb = draw(&mesh, &course::with_term(&opts, term), &ro);
        assert_eq!(px(&fb, 6, 6), want, "{term:?}");
    }
}

/// The camera of SPEC §6 at frame 0: O = (0, 40, 40), W = (0, 1, 1)/sqrt2, U = (1, 0, 0),
/// V = (0, 1, -1)/sqrt2. A point F + aU + bV (in the plane through the focus facing the camera,
/// at distance |O| = 40 sqrt2 = 56.5685) maps to x = 500 + 500 cot(pi/12) a / 56.5685 =
/// 500 + 32.98698 a (cot(pi/12) = 2 + sqrt3 = 3.7320508), y = 500 + 32.98698 b, and every such
/// point to z = (-56.5685 * 205/195 + 2*200*5/195) / 56.5685 = -0.8699726.
fn frame0_triangle(scale: f64) -> [[f64; 3]; 3] {
    let v = [
        0.0,
        std::f64::consts::FRAC_1_SQRT_2,
        -std::f64::consts::FRAC_1_SQRT_2,
    ];
    [
        [0.0, 0.0, 0.0],
        [scale, 0.0, 0.0],
        [0.0, scale * v[1], scale * v[2]],
    ]
}

#[test]
fn camera_frame_0_maps_the_focus_plane_by_hand() {
    // Corners (0,0,0), 3U, 3V -> (500, 500), (598.96094, 500), (500, 598.96094): a right
    // triangle; row 500 + k covers columns 500 ..= floor441(598.96094 - k) = 598 - k, for k in
    // 0..=98: sum of 99 - k = 4950 pixels. Camera-only (2021 edition 1E): scalar 2 -> (0, 0, 91).
    let mesh = mesh_of(&[tri(frame0_triangle(3.0), 2.0)]);
    let opts = course::project_1e(&mesh, Edition::E2021, 0, 1000);
    let fb = draw(&mesh, &opts, &RenderOptions::default());
    assert_eq!(fb.non_black(), 4950);
    assert_eq!(px(&fb, 500, 500), [0, 0, 91]);
    assert_eq!(px(&fb, 598, 500), [0, 0, 91]);
    assert_eq!(px(&fb, 599, 500), [0, 0, 0]);
    assert_eq!(px(&fb, 500, 598), [0, 0, 91]);
    assert_eq!(px(&fb, 500, 599), [0, 0, 0]);
    assert_eq!(px(&fb, 549, 549), [0, 0, 91]);
    assert_eq!(px(&fb, 550, 549), [0, 0, 0]);
    let z = fb.depth[520 * 1000 + 540];
    assert!((z - -0.8699726).abs() < 1e-6, "z = {z}");
}

#[test]
fn camera_frames_on_each_branch_of_sine_parameterize_by_hand() {
    // SPEC §6 with N = 1000, r = 100: nNonRamp = 800, h = 1 / (800 + 400/pi) = 0.00107837180.
    // - frame 250 (middle): t = 150 h + 200 h / pi = 0.2304071; 2 pi t = 1.4476902;
    //   O = (40 sin, 40 cos, 40) = (39.697280, 4.911817, 40).
    // - frame 37 (ramp up): t = (1 - cos(pi/2 * 37/100)) * 200 h / pi = (1 - 0.8375280) *
    //   0.0686510 = 0.0112720; O = (2.830604, 39.899720, 40).
    // - frame 950 (ramp down): t = 1 - (1 - cos(pi/2 * 50/100)) * 200 h / pi = 1 - 0.2928932 *
    //   0.0686510 = 0.9798925; O = (-5.040132, 39.681193, 40).
    // U = norm(up x O) = norm((40, 0, -O_x)); V = norm(O x U); to 7 decimals:
    let frames: [(i64, [f64; 3], [f64; 3]); 3] = [
        (
            250,
            [0.7097875, 0.0, -0.7044158],
            [-0.0611641, 0.9962232, -0.0616305],
        ),
        (
            37,
            [0.9975055, 0.0, -0.0705886],
            [-0.0497885, 0.7088751, -0.7035746],
        ),
        (
            950,
            [0.9921549, 0.0, 0.1250148],
            [0.0876942, 0.7126980, -0.6959679],
        ),
    ];
    for (frame, u, v) in frames {
        // Corners F + aU + bV for (a, b) = (0.2, 0.2), (3.2, 0.2), (0.2, 3.2): in the plane through
        // the focus facing the eye, so (frame 0's comment above) they map to 500 + 32.98698 a:
        // (506.5974, 506.5974), (605.5583, 506.5974), (506.5974, 605.5583). Rows 507..=605; on row
        // r the right end is 605.5583 - (r - 506.5974) = 1112.1557 - r, so columns 507..=1112 - r:
        // 606 - r pixels, 99 + 98 + ... + 1 = 4950 in all. (The 7-decimal U, V move a corner by
        // under 1e-5 pixel; the nearest pixel boundary is 0.155 away.)
        let at = |a: f64, b: f64| {
            [
                a * u[0] + b * v[0],
                a * u[1] + b * v[1],
                a * u[2] + b * v[2],
            ]
        };
        let mesh = mesh_of(&[tri([at(0.2, 0.2), at(3.2, 0.2), at(0.2, 3.2)], 2.0)]);
        let opts = course::project_1e(&mesh, Edition::E2019, frame, 1000);
        let fb = draw(&mesh, &opts, &RenderOptions::default());
        assert_eq!(fb.non_black(), 4950, "frame {frame}");
        for (c, r, lit) in [
            (507, 507, true),
            (506, 507, false),
            (507, 506, false),
            (605, 507, true),
            (606, 507, false),
            (507, 605, true),
            (507, 606, false),
        ] {
            assert_eq!(
                px(&fb, c, r) != [0, 0, 0],
                lit,
                "frame {frame}: pixel ({c}, {r})"
            );
        }
    }
}

#[test]
fn gouraud_shading_of_the_2019_and_2021_editions_by_hand() {
    // Frame 0, the vertex at the origin (device (500, 500)); its view direction
    // V = norm(O - P) = (0, 1, 1)/sqrt2. Pixel (500, 500) sits on that vertex (t ~ 1e-13), so it
    // shows that vertex's shade. Colour: scalar 1 -> (71, 71, 219)/255.
    //
    // 2019: L = (-0.6, 0, -0.8), Ks 2.3, alpha 2.5, two-sided. Normal (0, 1, 0): L.N = 0,
    // diffuse 0; R = -L = (0.6, 0, 0.8); R.V = 0.8/sqrt2 = 0.565685; spec = 2.3 * 0.565685^2.5 =
    // 2.3 * 0.240678 = 0.553561; shade = 0.853561. Bytes: 255 * 0.278431 * 0.853561 = 60.60 -> 61,
    // blue 255 * 0.858824 * 0.853561 = 186.93 -> 187.
    // (alpha 3.5: shade 0.613 -> 44, 135; Ks 2.4: 0.8776 -> 63, 193.)
    //
    // 2021: L = norm(O - F) = (0, 1, 1)/sqrt2, Ks 2.8, alpha 50.5, one-sided, R normalised.
    // Normal (0, 0.88, 0.66) (length 1.1, as the file gives it): L.N = 1.54/sqrt2 = 1.088944;
    // Kd * diffuse = 0.7 * 1.088944 = 0.762261; R = 2 * 1.088944 * (0, 0.88, 0.66) - L =
    // (0, 1.209435, 0.730300), |R| = 1.412819, normalised (0, 0.856041, 0.516908);
    // R.V = 1.372949 / sqrt2 = 0.970821; spec = 2.8 * 0.970821^50.5 = 2.8 * 0.224150 = 0.627620;
    // shade = 0.3 + 0.762261 + 0.627620 = 1.689881. 255 * 0.278431 * 1.689881 = 119.98 -> 120;
    // blue clamps at 1 -> 255. (alpha 50: spec 0.636981, 120.65 -> 121; R not normalised:
    // R.V = 1.3716 and the pixel clamps to 255.)
    for (edition, normal, want) in [
        (Edition::E2019, [0.0, 1.0, 0.0], [61, 61, 187]),
        (Edition::E2021, [0.0, 0.88, 0.66], [120, 120, 255]),
    ] {
        let mut t = tri(frame0_triangle(3.0), 1.0);
        t.normal = normal;
        let mesh = mesh_of(&[t]);
        let opts = course::project_1f(&mesh, edition, 0, 1000);
        let fb = draw(&mesh, &opts, &RenderOptions::default());
        assert_eq!(px(&fb, 500, 500), want, "{edition:?}");
    }
}

#[test]
fn edition_2016_1f_per_pixel_phong_looks_along_the_camera() {
    // SPEC §7: per pixel, L = (-0.6, 0, -0.8), constant V = -norm(O - F) = (0, -1, -1)/sqrt2 at
    // frame 0. Normal (0, 0, 1): L.N = -0.8, diffuse 0.8; R = (0.6, 0, -0.8); R.V = 0.565685;
    // spec = 5.3 * 0.565685^7.5 = 5.3 * 0.0139416 = 0.0738904; shade = 0.3 + 0.56 + 0.0738904 =
    // 0.9338904. Bytes: 255 * 0.278431 * 0.93389 = 66.31 -> 67; blue 204.52 -> 205.
    // (V = +norm(O - F): R.V = -0.5657, no specular: 0.86 -> 61.06 -> 62, 188.34 -> 189.)
    let mesh = mesh_of(&[tri(frame0_triangle(3.0), 1.0)]);
    let opts = course::project_1f(&mesh, Edition::E2016, 0, 1000);
    let fb = draw(&mesh, &opts, &RenderOptions::default());
    assert_eq!(px(&fb, 540, 520), [67, 67, 205]);
}

#[test]
fn a_colour_on_a_byte_boundary_gets_the_exact_powers_byte() {
    // The library's per-pixel Phong avoids `pow` when a bracket around it gives the same bytes at
    // both ends; at a byte boundary it must fall back to the exact power. Here the red channel is
    // chosen (by bisection over f64) as the smallest c whose byte is 101 under SPEC §5's formula
    // with the exact `powf`: 255 c shade - 1e-5 lies above 100 by less than 1e-12 relative, so any
    // approximation of the power below it gives 100. Normal (0, 0, 1), 2016 1E: L.N = -0.8,
    // diffuse 0.8, R.V = 0.8, shade = (0.3 + 0.7 * 0.8) + 5.3 * 0.8^7.5 (as above: 1.854147).
    let spec = 5.3 * 0.8f64.powf(7.5);
    let shade = 0.3 + 0.7 * 0.8 + spec;
    let byte = |c: f64| (255.0 * (c * shade).min(1.0) - 1e-5).ceil();
    let (mut lo, mut hi) = (100.0 / (255.0 * shade), 101.5 / (255.0 * shade));
    assert_eq!((byte(lo), byte(hi)), (100.0, 102.0));
    while f64::from_bits(lo.to_bits() + 1) < hi {
        let mid = lo + (hi - lo) / 2.0;
        if byte(mid) >= 101.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    assert_eq!((byte(lo), byte(hi)), (100.0, 101.0));
    let c = hi;
    let mut t = tri(
        [[-9.9, -9.9, 0.0], [-9.1, -9.9, 0.0], [-9.9, -9.1, 0.0]],
        1.0,
    );
    t.color = [c, 0.5, 0.25];
    let mut mesh = mesh_of(&[t]);
    // No scalar: the course's presets then take the colour array.
    mesh.point_arrays.remove(0);
    let opts = course::project_1e(&mesh, Edition::E2016, 0, 1000);
    let fb = draw(&mesh, &opts, &RenderOptions::default());
    // Green 255 * 0.5 * 1.854147 = 236.40 -> 237; blue 255 * 0.25 * 1.854147 = 118.20 -> 119.
    assert_eq!(px(&fb, 6, 6), [101, 237, 119]);
}

#[test]
fn a_wide_camera_image_keeps_square_pixels() {
    // Beyond SPEC (whose images are square): at 2000x1000 the library keeps the vertical angle
    // and scales x by 1/aspect, so a unit in the focus plane is still 32.98698 pixels both ways
    // (x: 1000 * cot / 2 / 56.5685 = 32.98698; y: 500 * cot / 56.5685). Frame 0's triangle
    // F + aU + bV at (0.2, 0.2), (3.2, 0.2), (0.2, 3.2) is then the 4950 pixels of the square
    // case, moved right by 500: rows 507..=605, columns 1007..=1612 - r.
    let u = [1.0, 0.0, 0.0];
    let v = [
        0.0,
        std::f64::consts::FRAC_1_SQRT_2,
        -std::f64::consts::FRAC_1_SQRT_2,
    ];
    let at = |a: f64, b: f64| {
        [
            a * u[0] + b * v[0],
            a * u[1] + b * v[1],
            a * u[2] + b * v[2],
        ]
    };
    let mesh = mesh_of(&[tri([at(0.2, 0.2), at(3.2, 0.2), at(0.2, 3.2)], 2.0)]);
    let opts = SceneOptions {
        width: 2000,
        ..course::project_1e(&mesh, Edition::E2021, 0, 1000)
    };
    let fb = draw(&mesh, &opts, &RenderOptions::default());
    assert_eq!(fb.non_black(), 4950);
    assert_ne!(px(&fb, 1007, 507), [0, 0, 0]);
    assert_ne!(px(&fb, 1105, 507), [0, 0, 0]);
    assert_eq!(px(&fb, 1106, 507), [0, 0, 0]);
    assert_eq!(px(&fb, 1006, 507), [0, 0, 0]);
}
