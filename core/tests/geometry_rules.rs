//! The geometry stage's rules on data sets built by hand, with hand-worked answers: which faces
//! of volume cells are drawn and in which order, structured surfaces, what "nothing to draw"
//! says, and a million tetrahedra (counts by formula, time printed).

use meshshot_core::dataset::{CellType, Cells, DataSet, DataSetKind};
use meshshot_core::geometry::{mesh_from_datasets, mesh_of};
use meshshot_core::io::error::ReadErrorKind;
use std::time::Instant;

fn grid(points: Vec<[f64; 3]>, cells: Cells) -> DataSet {
    DataSet {
        kind: DataSetKind::UnstructuredGrid,
        points: points.into(),
        cells,
        ..DataSet::default()
    }
}

/// Two tetrahedra sharing face (1, 2, 3): tetra 0's faces 0, 2, 3 and tetra 1's faces 0, 1, 2
/// are drawn, each starting at its smallest id, in that order.
#[test]
fn two_tetra_draw_six_faces_in_cell_order() {
    let points = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
    ];
    let mut cells = Cells::new();
    cells.push(CellType::TETRA, &[0, 1, 2, 3]);
    cells.push(CellType::TETRA, &[1, 3, 2, 4]);
    let m = mesh_of(grid(points, cells));
    // vtkTetra faces (0,1,3) (1,2,3) (2,0,3) (0,2,1) on tetra 0 = points 0 1 2 3, and on
    // tetra 1 = points 1 3 2 4: (1,3,4) (3,2,4) (2,1,4) (1,2,3) — the last one is shared.
    // Rotated to start at their smallest id: (2,0,3) is drawn as (0,3,2), (3,2,4) as (2,4,3).
    assert_eq!(
        m.triangles,
        vec![
            [0, 1, 3],
            [0, 3, 2],
            [0, 2, 1],
            [1, 3, 4],
            [2, 4, 3],
            [1, 4, 2]
        ]
    );
    assert_eq!(m.triangle_cells, vec![0, 0, 0, 1, 1, 1]);
    assert_eq!((m.stats.exterior_faces, m.stats.interior_faces), (6, 1));
}

/// A 2x2x2 block of hexahedra: 24 outer quads (48 triangles), 12 shared faces hidden, every
/// drawn triangle on the block's boundary.
#[test]
fn hex_block_draws_its_24_outer_quads() {
    let id = |i: u32, j: u32, k: u32| i + 3 * j + 9 * k;
    let mut points = Vec::new();
    for k in 0..3 {
        for j in 0..3 {
            for i in 0..3 {
                points.push([i as f64, j as f64, k as f64]);
            }
        }
    }
    let mut cells = Cells::new();
    for k in 0..2 {
        for j in 0..2 {
            for i in 0..2 {
                let c = [
                    id(i, j, k),
                    id(i + 1, j, k),
                    id(i + 1, j + 1, k),
                    id(i, j + 1, k),
                    id(i, j, k + 1),
                    id(i + 1, j, k + 1),
                    id(i + 1, j + 1, k + 1),
                    id(i, j + 1, k + 1),
                ];
                cells.push(CellType::HEXAHEDRON, &c);
            }
        }
    }
    let m = mesh_of(grid(points.clone(), cells));
    assert_eq!(m.triangles.len(), 48);
    assert_eq!((m.stats.exterior_faces, m.stats.interior_faces), (24, 12));
    for t in &m.triangles {
        let on_boundary = (0..3).any(|a| {
            let v: Vec<f64> = t.iter().map(|&p| points[p as usize][a]).collect();
            v.iter().all(|&x| x == 0.0) || v.iter().all(|&x| x == 2.0)
        });
        assert!(on_boundary, "{t:?} is inside the block");
    }
    // Each cell draws 3 faces (one per outer side it touches): 6 triangles per cell.
    for c in 0..8 {
        assert_eq!(m.triangle_cells.iter().filter(|&&x| x == c).count(), 6);
    }
}

/// The same block as a structured 3x3x3 image: 24 lattice quads in VTK's sheet order; the
/// x-min sheet comes first: quad (j, k) = (0, 0) is p(0,0,0) p(0,0,1) p(0,1,1) p(0,1,0), i.e.
/// points 0, 9, 12, 3, of cell 0.
#[test]
fn structured_block_draws_six_sheets() {
    let mut points = Vec::new();
    for k in 0..3 {
        for j in 0..3 {
            for i in 0..3 {
                points.push([i as f64, j as f64, k as f64]);
            }
        }
    }
    let set = DataSet {
        kind: DataSetKind::ImageData,
        points: points.into(),
        dims: [3, 3, 3],
        ..DataSet::default()
    };
    let m = mesh_of(set);
    assert_eq!(m.triangles.len(), 48);
    assert_eq!(&m.triangles[..2], &[[0, 9, 12], [0, 12, 3]]);
    // Quad (j=1, k=0) of the x-min sheet: cell (0, 1, 0) = 2.
    assert_eq!(m.triangle_cells[2], 2);
    // The x-max sheet starts at p(2,0,0) = 2 with cell (1, 0, 0) = 1: 2, 5, 14, 11.
    assert_eq!(&m.triangles[8..10], &[[2, 5, 14], [2, 14, 11]]);
    assert_eq!(m.triangle_cells[8], 1);
    assert_eq!((m.stats.exterior_faces, m.stats.interior_faces), (24, 12));
}

/// Higher-order cells draw by their corners; 1-D ones as their end points' segment.
#[test]
fn higher_order_cells_draw_their_corners() {
    let points: Vec<[f64; 3]> = (0..20)
        .map(|i| [(i % 4) as f64, (i / 4) as f64, (i % 3) as f64])
        .collect();
    let mut cells = Cells::new();
    cells.push(CellType::QUADRATIC_TRIANGLE, &[0, 1, 5, 2, 3, 4]);
    cells.push(CellType::QUADRATIC_EDGE, &[6, 7, 8]);
    cells.push(CellType::LAGRANGE_CURVE, &[9, 10, 11, 12]);
    let m = mesh_of(grid(points, cells));
    assert_eq!(m.triangles, vec![[0, 1, 5]]);
    assert_eq!(m.lines, vec![[6, 7], [9, 10]]);
    assert_eq!(m.line_cells, vec![1, 2]);
}

/// A convex quad keeps the course's fan; a dart (concave quad) is ear-clipped through its
/// reflex corner, so it covers its own area: the fan from p0 would use the diagonal outside it.
#[test]
fn quads_fan_unless_concave() {
    let points = vec![
        [0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [2.0, 2.0, 0.0],
        [0.0, 2.0, 0.0],
        [1.5, 1.5, 0.0],
    ];
    let mut cells = Cells::new();
    cells.push(CellType::QUAD, &[0, 1, 2, 3]);
    // The dart 1 2 3 4: reflex at 4 (1.5, 1.5), inside the triangle 1 2 3.
    cells.push(CellType::QUAD, &[1, 2, 3, 4]);
    let m = mesh_of(DataSet {
        points: points.into(),
        cells,
        ..DataSet::default()
    });
    assert_eq!(&m.triangles[..2], &[[0, 1, 2], [0, 2, 3]]);
    // Ear clipping cuts the dart along 2-4: both triangles use the reflex corner 4.
    assert_eq!(m.triangles.len(), 4);
    assert!(m.triangles[2..]
        .iter()
        .all(|t| t.contains(&4) && t.contains(&2)));
    assert_eq!(m.stats.polygons_ear_clipped, 1);
}

fn no_geometry(sets: Vec<DataSet>) -> String {
    let e = mesh_from_datasets(sets, "x.vtk").unwrap_err();
    assert!(matches!(e.kind, ReadErrorKind::NoGeometry(_)), "{e}");
    e.to_string()
}

#[test]
fn nothing_to_draw_says_what_there_is() {
    let set = DataSet {
        points: vec![[0.0; 3]; 16].into(),
        ..DataSet::default()
    };
    assert!(no_geometry(vec![set]).ends_with("it holds 16 points, no cells"));
    let mut cells = Cells::new();
    cells.push(CellType::EMPTY, &[]);
    cells.push(CellType(99), &[0]);
    cells.push(CellType::POLYGON, &[0, 1]);
    cells.push(CellType::HEXAHEDRON, &[0, 1, 2]);
    let msg = no_geometry(vec![grid(vec![[0.0; 3]; 3], cells)]);
    assert!(
        msg.ends_with(
            "3 points, 4 cells (1 Empty, 1 Polygon, 1 Hexahedron, 1 of unknown type 99) that \
             draw nothing (2 of a type not drawn, 2 with too few points)"
        ),
        "{msg}"
    );
    let lattice = DataSet {
        kind: DataSetKind::ImageData,
        points: vec![[0.0; 3]; 10].into(),
        dims: [4, 4, 4],
        ..DataSet::default()
    };
    let msg = no_geometry(vec![lattice]);
    assert!(
        msg.ends_with("an ImageData of 4 x 4 x 4 points with 10 points"),
        "{msg}"
    );
    // Volume cells now draw.
    let mut cells = Cells::new();
    let ids: Vec<u32> = (0..20).collect();
    cells.push(CellType::QUADRATIC_HEXAHEDRON, &ids);
    let pts: Vec<[f64; 3]> = (0..20).map(|i| [i as f64, (i * i) as f64, 1.0]).collect();
    assert!(mesh_from_datasets(vec![grid(pts, cells)], "x.vtk").is_ok());
}

/// A cube lattice of n³ cubes, each split into the 6 tetrahedra of Freudenthal's (Kuhn's)
/// triangulation around its main diagonal: neighbouring cubes split their shared squares alike.
fn kuhn_tetra(n: usize) -> DataSet {
    let m = n + 1;
    let mut points = Vec::with_capacity(m * m * m);
    for k in 0..m {
        for j in 0..m {
            for i in 0..m {
                points.push([i as f64, j as f64, k as f64]);
            }
        }
    }
    let id = |i: usize, j: usize, k: usize| (i + m * (j + m * k)) as u32;
    let mut cells = Cells::new();
    cells
        .try_reserve(6 * n * n * n, 24 * n * n * n)
        .expect("room for the cells");
    let perms = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                for p in perms {
                    let mut at = [i, j, k];
                    let mut tet = [id(i, j, k); 4];
                    for (s, &axis) in p.iter().enumerate() {
                        at[axis] += 1;
                        tet[s + 1] = id(at[0], at[1], at[2]);
                    }
                    cells.push(CellType::TETRA, &tet);
                }
            }
        }
    }
    grid(points, cells)
}

/// A million tetrahedra (n = 55: 998 250): the outside is 6 n² squares of 2 triangles; every
/// other face is shared by two tetrahedra.
#[test]
fn a_million_tetra() {
    let n = 55;
    let t0 = Instant::now();
    let set = kuhn_tetra(n);
    let built = t0.elapsed();
    let cells = set.cells.len();
    let t1 = Instant::now();
    let m = mesh_of(set);
    let took = t1.elapsed();
    println!(
        "{cells} tetrahedra: built in {built:?}, exterior faces found and drawn in {took:?} \
         ({} threads)",
        rayon::current_num_threads()
    );
    assert_eq!(cells, 6 * n * n * n);
    assert_eq!(m.stats.exterior_faces, 12 * n * n);
    assert_eq!(m.triangles.len(), 12 * n * n);
    assert_eq!(m.stats.interior_faces, (24 * n * n * n - 12 * n * n) / 2);
}

/// The points of an n³-cube lattice over [-1, 1]³ and the distance to the origin at each.
fn ball_lattice(n: usize) -> (Vec<[f64; 3]>, Vec<f64>) {
    let m = n + 1;
    let mut points = Vec::new();
    for k in 0..m {
        for j in 0..m {
            for i in 0..m {
                let c = |t: usize| -1.0 + 2.0 * t as f64 / n as f64;
                points.push([c(i), c(j), c(k)]);
            }
        }
    }
    let d = points
        .iter()
        .map(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt())
        .collect();
    (points, d)
}

fn scalar(values: Vec<f64>) -> meshshot_core::mesh::DataArray {
    meshshot_core::mesh::DataArray {
        name: "d".into(),
        kind: meshshot_core::mesh::ArrayKind::Scalars,
        data_type: meshshot_core::mesh::ScalarType::F64,
        components: 1,
        values: values.into(),
    }
}

/// Every directed edge once and its reverse once: closed and consistently wound. Returns the
/// area.
fn closed_oriented_area(m: &meshshot_core::Mesh) -> f64 {
    let mut edges: std::collections::HashMap<(u32, u32), i32> = Default::default();
    let mut area = 0.0;
    for t in &m.triangles {
        for k in 0..3 {
            *edges.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
        }
        let [a, b, c] = t.map(|i| m.positions.get(i as usize));
        let (u, v) = (
            [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
            [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
        );
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        area += (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt() / 2.0;
        // Inside (d > 0.7) is outside the sphere: normals point to the centre.
        assert!(
            n[0] * a[0] + n[1] * a[1] + n[2] * a[2] < 0.0,
            "outward normal"
        );
    }
    for (&(a, b), &count) in &edges {
        assert_eq!(count, 1, "edge {a}-{b} used {count} times one way");
        assert_eq!(edges.get(&(b, a)), Some(&1), "edge {a}-{b} has no twin");
    }
    area
}

/// The sphere |p| = 0.7 from the same lattice as an image (marching cubes), as hexahedra
/// (marching cubes), as tetrahedra (marching tetrahedra) and as wedges (tetrahedra around their
/// centroids): each a closed surface, wound from inside to outside, of area close to 4π r².
#[test]
fn contours_are_closed_and_oriented() {
    use meshshot_core::geometry::contour::contour;
    let n = 16;
    let (points, d) = ball_lattice(n);
    let m = n + 1;
    let id = |i: usize, j: usize, k: usize| (i + m * (j + m * k)) as u32;
    let sphere = 4.0 * std::f64::consts::PI * 0.49;
    let image = DataSet {
        kind: DataSetKind::ImageData,
        points: points.clone().into(),
        dims: [m, m, m],
        point_arrays: vec![scalar(d.clone())],
        ..DataSet::default()
    };
    let mut hexes = Cells::new();
    let mut wedges = Cells::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let c = [
                    id(i, j, k),
                    id(i + 1, j, k),
                    id(i + 1, j + 1, k),
                    id(i, j + 1, k),
                    id(i, j, k + 1),
                    id(i + 1, j, k + 1),
                    id(i + 1, j + 1, k + 1),
                    id(i, j + 1, k + 1),
                ];
                hexes.push(CellType::HEXAHEDRON, &c);
                wedges.push(CellType::WEDGE, &[c[0], c[1], c[2], c[4], c[5], c[6]]);
                wedges.push(CellType::WEDGE, &[c[0], c[2], c[3], c[4], c[6], c[7]]);
            }
        }
    }
    let mut tets = kuhn_tetra(n);
    tets.points = tets
        .points
        .iter()
        .map(|p| p.map(|v| -1.0 + 2.0 * v / n as f64))
        .collect();
    tets.point_arrays = vec![scalar(d.clone())];
    let with = |cells: Cells| DataSet {
        point_arrays: vec![scalar(d.clone())],
        ..grid(points.clone(), cells)
    };
    for (name, set) in [
        ("image", image),
        ("hexahedra", with(hexes)),
        ("tetrahedra", tets),
        ("wedges", with(wedges)),
    ] {
        let c = contour(&set, "d", &[0.7]).unwrap();
        let area = closed_oriented_area(&c);
        println!(
            "{name}: {} triangles, area {area:.4} (sphere {sphere:.4})",
            c.triangles.len()
        );
        assert!((area - sphere).abs() < 0.03 * sphere, "{name}: area {area}");
        // The scalar interpolated onto the contour is the iso-value.
        let s = c.point_array("d").unwrap();
        assert!(s.values.iter().all(|v| (v - 0.7).abs() < 1e-12));
    }
}
