//! The course's own trace text, line for line: `--trace-format 2023` against
//! `refdata/2023/1d/first10.txt` (rasterization) and `2023/1f/first_ten_shading.txt` (per-vertex
//! shading), `--trace-format 2021` against `2021/1f/first_ten_shading.txt` (`%g` numbers). The
//! expected text is the course's files; trailing blanks aside, nothing may differ.

mod common;

use common::refdata;
use meshshot_core::course::{self, Edition};
use meshshot_core::scene::build_scene;
use meshshot_core::trace::{format_g, render_traced_as, write_vertex_shading_trace, TraceFormat};

/// Compares line by line (trailing blanks ignored) and names the first difference.
fn assert_same_text(ours: &str, course: &str, what: &str) {
    let a: Vec<&str> = ours.lines().map(str::trim_end).collect();
    let b: Vec<&str> = course.lines().map(str::trim_end).collect();
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        assert_eq!(x, y, "{what}: line {} differs", i + 1);
    }
    assert_eq!(a.len(), b.len(), "{what}: line count");
    println!("{what}: {} lines identical", a.len());
}

#[test]
fn the_2023_rasterization_trace_is_the_course_text() {
    let (Some(expected), Some(input)) = (
        refdata("2023/1d/first10.txt"),
        refdata("2016/1d/proj1d_geometry.vtk"),
    ) else {
        return;
    };
    let mesh = meshshot_core::io::read_mesh(&input).unwrap();
    let (mut opts, render_opts) = course::project_1d(3);
    opts.colors = course::course_colors(&mesh);
    let scene = build_scene(&mesh, &opts).unwrap();
    let mut text = Vec::new();
    render_traced_as(
        &scene,
        &render_opts,
        0..10,
        TraceFormat::Course2023,
        &mut text,
    )
    .unwrap();
    assert_same_text(
        &String::from_utf8(text).unwrap(),
        &std::fs::read_to_string(expected).unwrap(),
        "2023/1d/first10.txt",
    );
}

fn shading_trace(input: &str, format: TraceFormat) -> Option<String> {
    let input = refdata(input)?;
    let mesh = meshshot_core::io::read_mesh(&input).unwrap();
    let opts = course::project_1f(&mesh, Edition::E2021, 0, 1000);
    let scene = build_scene(&mesh, &opts).unwrap();
    let mut text = Vec::new();
    write_vertex_shading_trace(&mesh, &opts, &scene, 0..10, format, &mut text).unwrap();
    Some(String::from_utf8(text).unwrap())
}

#[test]
fn the_2023_shading_trace_is_the_course_text() {
    let Some(expected) = refdata("2023/1f/first_ten_shading.txt") else {
        return;
    };
    let Some(ours) = shading_trace("2023/ws_tris.txt", TraceFormat::Course2023) else {
        return;
    };
    assert_same_text(
        &ours,
        &std::fs::read_to_string(expected).unwrap(),
        "2023/1f/first_ten_shading.txt",
    );
}

#[test]
fn the_2021_shading_trace_is_the_course_text() {
    let Some(expected) = refdata("2021/1f/first_ten_shading.txt") else {
        return;
    };
    let Some(ours) = shading_trace("2021/proj1f_geometry.vtk", TraceFormat::Course2021) else {
        return;
    };
    assert_same_text(
        &ours,
        &std::fs::read_to_string(expected).unwrap(),
        "2021/1f/first_ten_shading.txt",
    );
}

#[test]
fn percent_g_matches_hand_worked_cases() {
    // C's printf("%g") (C11 7.21.6.1): 6 significant digits, trailing zeros removed, exponent
    // form when the exponent is < -4 or >= 6, at least two exponent digits.
    for (v, want) in [
        (0.0, "0"),
        (-0.0, "-0"),
        (0.3, "0.3"),
        (0.0755054, "0.0755054"),
        (-0.0125246, "-0.0125246"),
        (2.74667e-38, "2.74667e-38"),
        (123456.0, "123456"),
        (1234567.0, "1.23457e+06"),
        (0.0001, "0.0001"),
        (0.00001234, "1.234e-05"),
        (999999.5, "1e+06"),
        (6.75384, "6.75384"),
        (100.0, "100"),
    ] {
        assert_eq!(format_g(v), want, "{v:e}");
    }
}

#[test]
fn percent_g_matches_python_printf() {
    let Some(python) = std::env::var_os("MESHSHOT_PYTHON") else {
        println!("skipped: MESHSHOT_PYTHON not set (Python's '%g' is the reference)");
        return;
    };
    // Values across the exponent boundaries and rounding edges, from a fixed generator.
    let mut values = vec![
        0.5,
        1.5,
        2.5,
        0.000099999949,
        0.00009999995,
        999999.4,
        999999.6,
    ];
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    for _ in 0..3000 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let mantissa = (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
        let exp = ((x >> 3) % 24) as i32 - 12;
        values.push(mantissa * 10f64.powi(exp));
    }
    let input: String = values.iter().map(|v| format!("{v:e}\n")).collect();
    let script = "import sys\nfor l in sys.stdin.read().split():\n    print('%g' % float(l))\n";
    let mut child = std::process::Command::new(python)
        .args(["-c", script])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("MESHSHOT_PYTHON runs");
    use std::io::Write;
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    let theirs = String::from_utf8(out.stdout).unwrap();
    let theirs: Vec<&str> = theirs.lines().collect();
    assert_eq!(theirs.len(), values.len());
    for (v, t) in values.iter().zip(theirs) {
        assert_eq!(format_g(*v), t, "{v:e}");
    }
}
