//! `render --contour` as a process: a scalar field file in, the image of its isosurface out,
//! covering the same pixels as VTK's own vtkContourFilter surface drawn from a legacy file.

mod common;
use common::meshshot;

use std::path::PathBuf;
use std::process::Command;

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("meshshot-cli-contour-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn coverage(path: &std::path::Path) -> Vec<bool> {
    let img = meshshot_core::io::image::read_image(path).unwrap();
    img.rgb.chunks_exact(3).map(|p| p != [0, 0, 0]).collect()
}

#[test]
fn contour_of_image_data_covers_what_vtks_contour_covers() {
    let Some(python) = std::env::var_os("MESHSHOT_PYTHON") else {
        println!("skipped: MESHSHOT_PYTHON not set (needed to make the field and VTK's contour)");
        return;
    };
    let dir = temp_dir("wavelet");
    let d = dir.to_str().unwrap();
    // VTK's wavelet source as .vti, and VTK's own isosurface of it at 150 as legacy POLYDATA.
    let script = r#"
import sys, vtk
d = sys.argv[1]
src = vtk.vtkRTAnalyticSource()
src.SetWholeExtent(-10, 10, -10, 10, -10, 10)
src.Update()
w = vtk.vtkXMLImageDataWriter(); w.SetFileName(d + "/wavelet.vti"); w.SetInputData(src.GetOutput()); w.Write()
c = vtk.vtkContourFilter(); c.SetInputData(src.GetOutput()); c.SetValue(0, 150.0); c.ComputeNormalsOff(); c.Update()
p = vtk.vtkPolyDataWriter(); p.SetFileName(d + "/contour.vtk"); p.SetInputData(c.GetOutput()); p.Write()
print(c.GetOutput().GetNumberOfCells())
"#;
    let out = Command::new(python)
        .args(["-c", script, d])
        .output()
        .expect("run python");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let vtk_cells: usize = String::from_utf8_lossy(&out.stdout).trim().parse().unwrap();
    assert!(vtk_cells > 1000, "VTK's contour has {vtk_cells} cells");
    let camera = "eye=40,30,50:focus=0,0,0:up=0,1,0:angle=30";
    let ours = format!("{d}/ours.png");
    let theirs = format!("{d}/theirs.png");
    let o = meshshot(&[
        "render",
        &format!("{d}/wavelet.vti"),
        "--contour",
        "150",
        "--contour-by",
        "RTData",
        "--camera",
        camera,
        "--size",
        "400x400",
        "-o",
        &ours,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = meshshot(&[
        "render",
        &format!("{d}/contour.vtk"),
        "--camera",
        camera,
        "--size",
        "400x400",
        "-o",
        &theirs,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (a, b) = (coverage(ours.as_ref()), coverage(theirs.as_ref()));
    let differing = a.iter().zip(&b).filter(|(x, y)| x != y).count();
    let covered = b.iter().filter(|&&c| c).count();
    println!("contour: {differing} of {covered} covered pixels differ from VTK's");
    assert!(covered > 10_000, "VTK's contour covers {covered} pixels");
    // Marching cubes and VTK's synchronized templates cut the same cubes at the same edge points
    // but may split a cube's polygon into triangles differently: only pixels on silhouette
    // edges can differ.
    assert!(
        differing * 200 <= covered,
        "{differing} of {covered} covered pixels differ from VTK's contour"
    );
}

#[test]
fn contour_needs_an_input_and_a_scalar() {
    let o = meshshot(&["render", "--contour", "1", "-o", "/tmp/x.png"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--contour needs an input file"));
    let dir = temp_dir("noscalar");
    let f = dir.join("t.vtk");
    std::fs::write(
        &f,
        "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n3 0 1 2\n",
    )
    .unwrap();
    let o = meshshot(&[
        "render",
        f.to_str().unwrap(),
        "--contour",
        "1",
        "-o",
        dir.join("x.png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("needs a point scalar"), "{err}");
}
