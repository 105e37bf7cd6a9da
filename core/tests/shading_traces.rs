//! Per-vertex shading against the course's traces: `2021/1f` and `2023/1f` `first_ten_shading.txt`
//! (2021 edition, from the VTK file's full-precision points and normals) and `2019/1f` (2019
//! edition, from the printed points and normals: its input file is not available).

mod common;

use common::refdata;
use meshshot_core::camera::get_camera;
use meshshot_core::course::{project_1f, Edition};
use meshshot_core::math::{normalize, sub};
use meshshot_core::shade::shade;

/// How the trace printed its numbers.
#[derive(Clone, Copy)]
enum Printed {
    /// `%g`: 6 significant digits.
    Significant6,
    /// `%f`: 6 decimals.
    Fixed6,
}

/// Half a unit in the last printed digit of `printed`, times `units`.
fn tolerance(printed: f64, how: Printed, units: f64) -> f64 {
    let unit = match how {
        Printed::Fixed6 => 1e-6,
        Printed::Significant6 if printed == 0.0 => 0.0,
        Printed::Significant6 => 10f64.powi(printed.abs().log10().floor() as i32 - 5),
    };
    0.5 * unit * units + 1e-15
}

fn check(what: &str, got: f64, printed: f64, how: Printed, units: f64) {
    let tol = tolerance(printed, how, units);
    assert!(
        (got - printed).abs() <= tol,
        "{what}: ours {got:e}, the course printed {printed:e} (tolerance {tol:e})"
    );
}

fn floats(s: &str) -> Vec<f64> {
    s.split([',', ' ', '(', ')'])
        .filter_map(|t| t.trim().parse::<f64>().ok())
        .collect()
}

/// Checks every printed value of a 2021-edition trace; returns how many printed specular values
/// were not zero (the only ones that can tell the exponent and Ks apart), or `None` when skipped.
fn check_2021_trace(rel: &str, input: &str, how: Printed) -> Option<usize> {
    let trace = refdata(rel)?;
    let input = refdata(input)?;
    let mesh = meshshot_core::io::read_mesh(&input).unwrap();
    let opts = project_1f(&mesh, Edition::E2021, 0, 1000);
    let cam = get_camera(0, 1000);
    let light = normalize(sub(cam.position, cam.focus));
    let normals = mesh.point_normals().unwrap();
    let text = std::fs::read_to_string(trace).unwrap();
    let (mut tri, mut vert, mut checked) = (0usize, 0usize, 0usize);
    let mut nonzero_specular = 0;
    let mut comps = None;
    for line in text.lines() {
        let line = line.trim();
        if let Some(rest) = line.strip_prefix("Calling GetLighting and got a light direction of ") {
            let l = floats(rest);
            for k in 0..3 {
                check("light", light[k], l[k], how, 1.0);
            }
        } else if let Some(rest) = line.strip_prefix("Working on triangle ") {
            tri = rest.parse().unwrap();
        } else if let Some(rest) = line.strip_prefix("Working on vertex ") {
            vert = rest.parse().unwrap();
            let p = mesh.triangles[tri][vert] as usize;
            let pos = mesh.positions.get(p);
            let n = normals.tuple(p);
            let view = normalize(sub(cam.position, pos));
            comps = Some((
                view,
                [n.get(0), n.get(1), n.get(2)],
                shade(&opts.lighting, [n.get(0), n.get(1), n.get(2)], light, view),
            ));
        } else if let Some((view, n, s)) = comps {
            let what = format!("triangle {tri} vertex {vert}: {line}");
            let pairs: Vec<(&str, Vec<f64>)> = vec![
                ("View dir for pt", view.to_vec()),
                ("Normal is", n.to_vec()),
                ("LdotN is", vec![s.l_dot_n]),
                ("Diffuse is", vec![s.diffuse]),
                ("Reflection vector R is", s.reflection.to_vec()),
                ("RdotV is", vec![s.r_dot_v]),
                ("Specular component is", vec![s.specular]),
                ("Total value for vertex is", vec![s.total]),
            ];
            for (key, ours) in pairs {
                if let Some(rest) = line.strip_prefix(key) {
                    // "View dir for pt X, Y, Z is a, b, c": the values after the last " is ".
                    let printed = floats(rest.rsplit(" is ").next().unwrap());
                    let printed = &printed[printed.len() - ours.len()..];
                    for (o, p) in ours.iter().zip(printed) {
                        check(&what, *o, *p, how, 1.0);
                        checked += 1;
                        if key == "Specular component is" && *p != 0.0 {
                            nonzero_specular += 1;
                        }
                    }
                }
            }
        }
    }
    println!(
        "{rel}: {checked} values reproduced to the printed precision, {nonzero_specular} of them \
         non-zero specular terms"
    );
    assert!(
        checked >= 10 * 3 * 14,
        "{rel}: only {checked} values checked"
    );
    Some(nonzero_specular)
}

#[test]
fn edition_2021_vertex_shading_matches_the_2021_trace() {
    // Printed with 6 significant digits, the trace's specular terms (as small as 5e-48) are not
    // zero at 18 of its 30 vertices: those tell Ks 2.8 and alpha 50.5 apart from other values.
    let nonzero = check_2021_trace(
        "2021/1f/first_ten_shading.txt",
        "2021/proj1f_geometry.vtk",
        Printed::Significant6,
    );
    if let Some(n) = nonzero {
        assert_eq!(n, 18, "non-zero specular values checked");
    }
}

#[test]
fn edition_2021_vertex_shading_matches_the_2023_trace() {
    // The 2023 course worked from the rounded text file, as its answers did. Its trace prints 6
    // decimals, so every specular term shows as 0.000000: this trace checks the light, view,
    // L.N, diffuse, R and R.V; the specular's constants are checked by the 2021 trace above and
    // by independent_hand.rs / independent_render.rs.
    check_2021_trace(
        "2023/1f/first_ten_shading.txt",
        "2023/ws_tris.txt",
        Printed::Fixed6,
    );
}

#[test]
fn edition_2019_vertex_shading_matches_the_2019_trace() {
    let Some(trace) = refdata("2019/1f/first_ten_shading.txt") else {
        return;
    };
    let text = std::fs::read_to_string(trace).unwrap();
    let mesh = meshshot_core::Mesh::default();
    let opts = project_1f(&mesh, Edition::E2019, 0, 1000);
    let cam = get_camera(0, 1000);
    let (mut pos, mut normal, mut checked) = (None, None, 0);
    for line in text.lines() {
        if let Some(rest) = line.strip_prefix("Working on vertex ") {
            let p = floats(rest);
            pos = Some([p[0], p[1], p[2]]);
        } else if let Some(rest) = line.trim().strip_prefix("Normal is ") {
            let n = floats(rest);
            normal = Some([n[0], n[1], n[2]]);
        } else if let Some(rest) = line.strip_prefix("Shading is ") {
            let v = floats(
                &rest
                    .replace("AMB =", "")
                    .replace("DIFF =", "")
                    .replace("SPEC =", ""),
            );
            let (p, n) = (pos.take().unwrap(), normal.take().unwrap());
            let s = shade(
                &opts.lighting,
                n,
                opts.lighting.light_dir,
                normalize(sub(cam.position, p)),
            );
            // The points and normals are the trace's own 6-digit prints (the 2019 input is not
            // available), so the inputs carry a rounding of 5e-7 in each normal component: that
            // moves the diffuse term by < 1e-6 (allow 2 units in the last digit), and R.V (about
            // 0.1 where the specular is not 0) by ~1e-6, i.e. ~1e-5 relative, which the power 2.5
            // makes 2.5e-5 relative in the specular: allow 5e-5 relative there.
            let what = format!("vertex {p:?}: {line}");
            for (ours, printed) in [s.total, s.ambient, s.diffuse].iter().zip(&v) {
                check(&what, *ours, *printed, Printed::Significant6, 4.0);
                checked += 1;
            }
            let tol = 5e-5 * v[3].abs() + 1e-15;
            assert!(
                (s.specular - v[3]).abs() <= tol,
                "{what}: specular ours {:e}",
                s.specular
            );
            checked += 1;
        }
    }
    println!("2019: {checked} values reproduced");
    assert!(checked >= 30 * 4, "only {checked} values checked");
}
