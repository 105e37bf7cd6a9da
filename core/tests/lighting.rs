//! Lighting presets against their stated rules: VTK's light kit directions and intensities
//! worked by hand, one pixel of a three-point render shaded by hand, the several-light pixel
//! rule against its definition, and the single light's sum against the course's.

use meshshot_core::framing::{CameraSpec, ViewSpec};
use meshshot_core::math::normalize;
use meshshot_core::mesh::{ArrayKind, DataArray, Mesh, ScalarType};
use meshshot_core::render::{render, RenderPath};
use meshshot_core::scene::{build_scene, ShadingMode};
use meshshot_core::shade::{
    phong_pixel_lights, shade, shade_lights, shaded_byte, three_point_lights, Light,
    LightingParameters, LightingPreset, Lights, ShadeTerm, Sidedness,
};

/// The kit in the camera's own frame (u, v, w the axes): vtkLight::SetDirectionAngle's
/// `(cos e sin a, sin e, cos e cos a)`, worked with a calculator.
#[test]
fn three_point_kit_is_vtks_light_kit() {
    let kit = three_point_lights([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    let want = [
        // Key (50°, 10°): cos 50 sin 10 = 0.642788 * 0.173648, sin 50, cos 50 cos 10.
        ([0.111618897, 0.766044443, 0.633022222], 0.75),
        // Fill (-75°, -10°): cos 75 = 0.258819, sin -75 = -0.965926, cos 10 = 0.984808.
        ([-0.044943456, -0.965925826, 0.254887002], 0.25),
        // Back (0°, 110°): sin 110 = 0.939693, cos 110 = -0.342020; 0.75 / 3.5.
        ([0.939692621, 0.0, -0.342020143], 0.214285714),
    ];
    assert_eq!(kit.as_slice().len(), 3);
    for (light, (dir, intensity)) in kit.as_slice().iter().zip(want) {
        for k in 0..3 {
            assert!(
                (light.direction[k] - dir[k]).abs() < 1e-8,
                "{light:?} vs {dir:?}"
            );
        }
        assert!((light.intensity - intensity).abs() < 1e-8);
    }
    // In a turned camera the same lights turn with it: x·u + y·v + z·w.
    let (u, v, w) = ([0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]);
    let turned = three_point_lights(u, v, w);
    let key = turned.as_slice()[0].direction;
    // Key (x, y, z) = (0.111619, 0.766044, 0.633022) -> (z, y, -x).
    assert!((key[0] - 0.633022222).abs() < 1e-8);
    assert!((key[1] - 0.766044443).abs() < 1e-8);
    assert!((key[2] + 0.111618897).abs() < 1e-8);
}

/// A square facing the camera with normals (0, 0, 1), white, seen from (0, 0, 10): every light
/// is in the camera's frame, V = (0, 0, 1), and the centre pixel's shade is, by hand
/// (Ka 0.3, Kd 0.7, Ks 0.5, alpha 20, two-sided, R = 2 (L.N) N - L so R.V = L.N):
/// - key: L.N = cos 50 cos 10 = 0.633022; I Kd |L.N| = 0.75 * 0.7 * 0.633022 = 0.332337;
///   I Ks (R.V)^20 = 0.75 * 0.5 * 0.633022^20 = 0.375 * 1.06753e-4 = 4.00323e-5;
/// - fill: L.N = cos 75 cos 10 = 0.254887; 0.25 * 0.7 * 0.254887 = 0.0446052; its specular
///   0.25 * 0.5 * 0.254887^20 = 1.7e-13;
/// - back: L.N = cos 110 = -0.342020: diffuse 0.214286 * 0.7 * 0.342020 = 0.0513030; R.V =
///   -0.342020 < 0, no specular.
///
/// Sum: 0.3 + 0.332337 + 0.0000400 + 0.0446052 + 0 + 0.0513030 = 0.728285, and the byte is
/// ceil(255 * 0.728285 - 1e-5) = ceil(185.7127) = 186 in every channel.
#[test]
fn one_pixel_of_three_point_lighting_worked_by_hand() {
    let mut mesh = Mesh {
        positions: vec![
            [-5.0, -5.0, 0.0],
            [5.0, -5.0, 0.0],
            [5.0, 5.0, 0.0],
            [-5.0, 5.0, 0.0],
        ]
        .into(),
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        ..Mesh::default()
    };
    mesh.point_arrays.push(DataArray {
        name: "Normals".into(),
        kind: ArrayKind::Normals,
        data_type: ScalarType::F64,
        components: 3,
        values: [0.0, 0.0, 1.0].repeat(4).into(),
    });
    let spec = ViewSpec {
        width: 41,
        height: 41,
        camera: CameraSpec::Explicit {
            eye: [0.0, 0.0, 10.0],
            focus: [0.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
            angle: 30.0,
        },
        shading: ShadingMode::Phong,
        lighting: LightingPreset::ThreePoint,
        color: Some([255, 255, 255]),
        ..ViewSpec::default()
    };
    let p = meshshot_core::framing::prepare(&mesh, &spec).unwrap();
    let scene = build_scene(&p.mesh, &p.scene).unwrap();
    let hand = 0.3 + 0.3323367 + 0.0000400 + 0.0446052 + 0.0513030;
    for path in [
        RenderPath::Plain,
        RenderPath::Fast { threads: 1 },
        RenderPath::Fast { threads: 2 },
    ] {
        let fb = render(&scene, &p.render, path);
        assert_eq!(fb.get(20, 20), [186, 186, 186], "{path:?}");
    }
    let kit = three_point_lights([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    let params = LightingParameters {
        ka: 0.3,
        kd: 0.7,
        ks: 0.5,
        alpha: 20.0,
        diffuse: Sidedness::TwoSided,
        normalize_reflection: true,
        ..LightingParameters::default()
    };
    let s = shade_lights(&params, [0.0, 0.0, 1.0], &kit, [0.0, 0.0, 1.0]);
    assert!((s.total - hand).abs() < 1e-6, "{} vs {hand}", s.total);
    assert!((s.diffuse - (0.3323367 + 0.0446052 + 0.0513030)).abs() < 1e-6);
    assert!((s.specular - 0.0000400323).abs() < 1e-9);
    assert_eq!(s.ambient, 0.3);
    // The headlight alone: L = V = N, so 0.3 + 0.7 + 0.5 = 1.5, white saturates.
    let head = ViewSpec {
        lighting: LightingPreset::Headlight,
        ..spec
    };
    let p = meshshot_core::framing::prepare(&mesh, &head).unwrap();
    let fb = render(
        &build_scene(&p.mesh, &p.scene).unwrap(),
        &p.render,
        RenderPath::Plain,
    );
    assert_eq!(fb.get(20, 20), [255, 255, 255]);
}

/// A small deterministic generator.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn unit(&mut self) -> [f64; 3] {
        normalize([self.next() - 0.5, self.next() - 0.5, self.next() - 0.5])
    }
}

/// The pixel rule (mostly without `pow`) equals the bytes of the definition, for the kit and
/// random light sets, every term, both sidednesses; one light of intensity 1 is the course's.
#[test]
fn several_lights_pixel_rule_equals_its_definition() {
    let mut rng = Rng(0x9e3779b97f4a7c15);
    let terms = [
        ShadeTerm::Total,
        ShadeTerm::Ambient,
        ShadeTerm::Diffuse,
        ShadeTerm::Specular,
    ];
    for i in 0..200_000 {
        let params = LightingParameters {
            ka: [0.3, 0.1][i % 2],
            kd: 0.7,
            ks: [0.5, 5.3, 2.8][i % 3],
            alpha: [20.0, 7.5, 50.5, 7.3][(i / 3) % 4],
            diffuse: if i % 5 == 0 {
                Sidedness::OneSided
            } else {
                Sidedness::TwoSided
            },
            normalize_reflection: i % 7 != 0,
            ..LightingParameters::default()
        };
        let lights = if i % 4 == 0 {
            three_point_lights(rng.unit(), rng.unit(), rng.unit())
        } else {
            let n = 1 + i % 3;
            let list: Vec<Light> = (0..n)
                .map(|_| Light {
                    direction: rng.unit(),
                    intensity: [1.0, 0.75, 0.25, 2.0][(rng.next() * 4.0) as usize],
                })
                .collect();
            Lights::new(&list).unwrap()
        };
        let n = rng.unit();
        let v = rng.unit();
        let c = [(rng.next() * 255.0).floor() / 255.0, rng.next(), 1.0];
        let term = terms[i % 4];
        let s = shade_lights(&params, n, &lights, v).term(term);
        let want = [0, 1, 2].map(|k| shaded_byte(c[k], s));
        assert_eq!(
            phong_pixel_lights(&params, n, &lights, v, term, c),
            want,
            "case {i}"
        );
        // One light of intensity 1: exactly the course's sum.
        let l = lights.as_slice()[0].direction;
        let one = shade_lights(&params, n, &Lights::one(l), v);
        let course = shade(&params, n, l, v);
        assert_eq!(one.total.to_bits(), course.total.to_bits(), "case {i}");
        assert_eq!(one.diffuse.to_bits(), course.diffuse.to_bits());
        assert_eq!(one.specular.to_bits(), course.specular.to_bits());
    }
}

#[test]
fn a_light_direction_with_the_kit_is_refused() {
    let spec = ViewSpec {
        light: Some([1.0, 0.0, 0.0]),
        lighting: LightingPreset::ThreePoint,
        ..ViewSpec::default()
    };
    let e = spec.validate().unwrap_err().to_string();
    assert!(e.contains("three-point"), "{e}");
    assert_eq!(
        "three-point".parse::<LightingPreset>(),
        Ok(LightingPreset::ThreePoint)
    );
    assert!("studio".parse::<LightingPreset>().is_err());
}
