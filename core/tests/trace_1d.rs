//! The 1D trace against the course's own: every fragment of the first ten triangles in
//! `2023/1d/first10.txt` has the same row, column and depth (6 decimals) in ours, and our colour
//! bytes equal SPEC's `ceil441(255 c)` of the trace's printed colours, worked out by the test's
//! own rule (`independent::byte_of`, not the library's `ceil441`), and by hand for one fragment.

mod common;
mod independent;

use common::refdata;
use meshshot_core::course;
use meshshot_core::scene::build_scene;
use meshshot_core::trace::render_traced;
use std::collections::BTreeMap;

#[derive(Debug, PartialEq)]
struct Frag {
    row: usize,
    col: usize,
    depth: String,
    color: [u8; 3],
}

fn number_after<'a>(s: &'a str, key: &str) -> &'a str {
    let start = s.find(key).unwrap_or_else(|| panic!("{key:?} in {s:?}")) + key.len();
    s[start..].split([',', ' ']).next().unwrap()
}

/// The course's trace: triangle number -> fragments in order.
fn parse_reference(text: &str) -> BTreeMap<usize, Vec<Frag>> {
    let mut out: BTreeMap<usize, Vec<Frag>> = BTreeMap::new();
    let mut current = None;
    for line in text.lines() {
        let line = line.trim();
        if let Some(rest) = line.strip_prefix("Working on triangle ") {
            current = Some(rest.trim().parse::<usize>().unwrap());
        } else if line.starts_with("Got fragment") {
            let colors: Vec<u8> = line
                .split("color = ")
                .nth(1)
                .unwrap()
                .split('/')
                .map(|c| independent::byte_of(c.trim().parse().unwrap()))
                .collect();
            out.entry(current.unwrap()).or_default().push(Frag {
                row: number_after(line, "r = ").parse().unwrap(),
                col: number_after(line, "c = ").parse().unwrap(),
                depth: number_after(line, "z = ").to_string(),
                color: [colors[0], colors[1], colors[2]],
            });
        }
    }
    out
}

/// Ours: `Triangle N: ...` then `Assigning pixel (C, R) with color B1, B2, B3 and depth Z`.
fn parse_ours(text: &str) -> BTreeMap<usize, Vec<Frag>> {
    let mut out: BTreeMap<usize, Vec<Frag>> = BTreeMap::new();
    let mut current = None;
    for line in text.lines() {
        if let Some(rest) = line.strip_prefix("Triangle ") {
            current = Some(rest.split(':').next().unwrap().parse::<usize>().unwrap());
        } else if let Some(rest) = line.strip_prefix("Assigning pixel (") {
            let (cr, rest) = rest.split_once(") with color ").unwrap();
            let (c, r) = cr.split_once(", ").unwrap();
            let (colors, depth) = rest.split_once(" and depth ").unwrap();
            let b: Vec<u8> = colors.split(", ").map(|v| v.parse().unwrap()).collect();
            out.entry(current.unwrap()).or_default().push(Frag {
                row: r.parse().unwrap(),
                col: c.parse().unwrap(),
                depth: depth.split(',').next().unwrap().to_string(),
                color: [b[0], b[1], b[2]],
            });
        }
    }
    out
}

#[test]
fn first_ten_triangles_match_the_course_trace() {
    let Some(reference) = refdata("2023/1d/first10.txt") else {
        return;
    };
    let Some(input) = refdata("2016/1d/proj1d_geometry.vtk") else {
        return;
    };
    let expected = parse_reference(&std::fs::read_to_string(reference).unwrap());
    assert_eq!(
        expected.len(),
        10,
        "the course's trace covers ten triangles"
    );
    let mesh = meshshot_core::io::read_mesh(&input).unwrap();
    let (opts, render_opts) = course::project_1d(3);
    let scene = build_scene(&mesh, &opts).unwrap();
    let mut text = Vec::new();
    render_traced(&scene, &render_opts, 0..10, &mut text).unwrap();
    let ours = parse_ours(&String::from_utf8(text).unwrap());
    let mut fragments = 0;
    for (tri, exp) in &expected {
        let mut got: Vec<&Frag> = ours
            .get(tri)
            .unwrap_or_else(|| panic!("triangle {tri} missing from our trace"))
            .iter()
            .collect();
        // The course splits each triangle at y_mid and draws the upper part first; the pixels are
        // the same, the order of rows is not, so compare in (row, column) order.
        let mut exp: Vec<&Frag> = exp.iter().collect();
        got.sort_by_key(|f| (f.row, f.col));
        exp.sort_by_key(|f| (f.row, f.col));
        assert_eq!(got.len(), exp.len(), "triangle {tri}: fragment count");
        for (g, e) in got.iter().zip(&exp) {
            assert_eq!(g, e, "triangle {tri}");
        }
        fragments += exp.len();
    }
    println!("{fragments} fragments of 10 triangles match");
    // SPEC §3 and the trace: the course's trace lists 1497 fragments for these ten triangles.
    assert_eq!(fragments, 1497);
    // By hand, the trace's first fragment (r = 865, c = 551, colour 0.100913/0.100913/0.538791):
    // 255 * 0.100913 = 25.7328 -> ceil(25.7328 - 1e-5) = 26; 255 * 0.538791 = 137.3917 -> 138.
    let first = &expected[&0][0];
    assert_eq!(
        (first.row, first.col, first.color),
        (865, 551, [26, 26, 138])
    );
    assert!(ours[&0].contains(first));

    // (The course's answer image cannot check these bytes: every pixel of these ten triangles
    // is drawn again by later ones, triangles 9329 to 9924, as the naive renderer shows.)
}

#[test]
fn trace_lists_rows_and_vertices_in_the_documented_format() {
    let Some(input) = refdata("2016/1d/proj1d_geometry.vtk") else {
        return;
    };
    let mesh = meshshot_core::io::read_mesh(&input).unwrap();
    let (opts, render_opts) = course::project_1d(3);
    let scene = build_scene(&mesh, &opts).unwrap();
    let mut text = Vec::new();
    render_traced(&scene, &render_opts, 0..1, &mut text).unwrap();
    let text = String::from_utf8(text).unwrap();
    let mut lines = text.lines();
    // SPEC §3's triangle 0.
    assert_eq!(
        lines.next().unwrap(),
        "Triangle 0: (551.020447, 877.551086, -0.953298) / (0.117997, 0.117997, 0.569589), \
         (539.305847, 877.551086, -0.938775) / (0.104866, 0.104866, 0.545917), \
         (551.020447, 864.702820, -0.938775) / (0.100532, 0.100532, 0.538104)"
    );
    // The course's first row: 865, from 550.749488 to 551.020447.
    assert_eq!(
        lines.next().unwrap(),
        "Scanline 865 with left intercept at 550.749488, depth -0.938775, and color 0.100633/0.100633/0.538285, \
         right intercept at 551.020447, depth -0.939111, and color 0.100936/0.100936/0.538833"
    );
}
