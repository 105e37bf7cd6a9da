//! Cell lists as the readers give them: a list of triangles in its compact form and drawn as
//! it is, mixed lists exactly as before, and a cell count memory cannot hold as an error.

use meshshot_core::dataset::CellType;
use meshshot_core::geometry::mesh_of;
use meshshot_core::io::vtk::parse_dataset;

/// A BINARY POLYDATA: `points` as big-endian floats, `POLYGONS` as classic `3 a b c` ints.
fn binary_triangles(points: &[[f32; 3]], tris: &[[i32; 3]]) -> Vec<u8> {
    let mut b = format!(
        "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\nPOINTS {} float\n",
        points.len()
    )
    .into_bytes();
    for p in points {
        for v in p {
            b.extend_from_slice(&v.to_be_bytes());
        }
    }
    b.extend_from_slice(format!("\nPOLYGONS {} {}\n", tris.len(), 4 * tris.len()).as_bytes());
    for t in tris {
        for v in [3, t[0], t[1], t[2]] {
            b.extend_from_slice(&v.to_be_bytes());
        }
    }
    b.push(b'\n');
    b
}

const SQUARE: [[f32; 3]; 5] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [1.0, 1.0, 0.0],
    [0.0, 1.0, 0.0],
    [2.0, 2.0, 0.0],
];

#[test]
fn a_triangle_list_is_compact_and_drawn_as_it_is() {
    let tris = [[0, 1, 2], [0, 2, 3], [2, 1, 4]];
    let ascii = b"# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 5 float\n\
                  0 0 0 1 0 0 1 1 0 0 1 0 2 2 0\nPOLYGONS 3 12\n3 0 1 2\n3 0 2 3\n3 2 1 4\n";
    let v5 = b"# vtk DataFile Version 5.1\nt\nASCII\nDATASET POLYDATA\nPOINTS 5 float\n\
               0 0 0 1 0 0 1 1 0 0 1 0 2 2 0\nPOLYGONS 4 9\nOFFSETS vtktypeint64\n0 3 6 9\n\
               CONNECTIVITY vtktypeint64\n0 1 2 0 2 3 2 1 4\n";
    let binary = binary_triangles(&SQUARE, &tris);
    for (what, bytes) in [
        ("ASCII", &ascii[..]),
        ("5.1", &v5[..]),
        ("BINARY", &binary[..]),
    ] {
        let set = parse_dataset(bytes, what).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_eq!(set.cells.uniform(), Some((CellType::TRIANGLE, 3)), "{what}");
        assert_eq!(set.cells.len(), 3, "{what}");
        assert_eq!(set.cells.cell(1), [0, 2, 3], "{what}");
        assert_eq!(
            set.cells.connectivity(),
            [0, 1, 2, 0, 2, 3, 2, 1, 4],
            "{what}"
        );
        let ids = set.cells.connectivity().as_ptr();
        let mesh = mesh_of(set);
        // Moved, not copied: the mesh's triangles are the cells' own buffer.
        assert_eq!(mesh.triangles.as_ptr().cast::<u32>(), ids, "{what}");
        assert_eq!(mesh.triangles, [[0, 1, 2], [0, 2, 3], [2, 1, 4]], "{what}");
        assert_eq!(mesh.triangle_cells, [0, 1, 2], "{what}");
        assert_eq!(mesh.source.cell_types, [(CellType::TRIANGLE, 3)], "{what}");
        assert_eq!(mesh.stats.polygons_split, 0, "{what}");
    }
}

#[test]
fn a_triangle_list_with_a_nonfinite_corner_keeps_the_cells_of_the_others() {
    let mut points = SQUARE;
    points[3] = [f32::NAN, 0.0, 0.0];
    let set = parse_dataset(
        &binary_triangles(&points, &[[0, 1, 2], [0, 2, 3], [2, 1, 4]]),
        "nan",
    )
    .unwrap();
    assert_eq!(set.cells.uniform(), Some((CellType::TRIANGLE, 3)));
    let mesh = mesh_of(set);
    // Triangle 1 uses point 3: dropped, the others keep their cells 0 and 2.
    assert_eq!(mesh.triangles, [[0, 1, 2], [2, 1, 4]]);
    assert_eq!(mesh.triangle_cells, [0, 2]);
    assert_eq!(mesh.stats.nonfinite_triangles, 1);
}

#[test]
fn mixed_polydata_lists_read_in_vtk_order() {
    // Sections in the file out of VTK's order: polygons, strips, vertices, lines.
    let text = b"# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 4 float\n\
                 0 0 0 1 0 0 1 1 0 0 1 0\n\
                 POLYGONS 2 9\n3 0 1 2\n4 0 1 2 3\n\
                 TRIANGLE_STRIPS 1 5\n4 0 1 2 3\n\
                 VERTICES 2 5\n1 0\n2 1 2\n\
                 LINES 2 7\n2 0 1\n3 1 2 3\n";
    let set = parse_dataset(text, "mixed").unwrap();
    assert_eq!(set.cells.uniform(), None);
    let cells: Vec<(CellType, Vec<u32>)> = (0..set.cells.len())
        .map(|c| (set.cells.cell_type(c), set.cells.cell(c).to_vec()))
        .collect();
    assert_eq!(
        cells,
        [
            (CellType::VERTEX, vec![0]),
            (CellType::POLY_VERTEX, vec![1, 2]),
            (CellType::LINE, vec![0, 1]),
            (CellType::POLY_LINE, vec![1, 2, 3]),
            (CellType::TRIANGLE, vec![0, 1, 2]),
            (CellType::POLYGON, vec![0, 1, 2, 3]),
            (CellType::TRIANGLE_STRIP, vec![0, 1, 2, 3]),
        ]
    );
    let mesh = mesh_of(set);
    assert_eq!(mesh.vertices, [0, 1, 2]);
    assert_eq!(mesh.vertex_cells, [0, 1, 1]);
    assert_eq!(mesh.lines, [[0, 1], [1, 2], [2, 3]]);
    assert_eq!(mesh.line_cells, [2, 3, 3]);
    // The convex quad as the fan (0,1,2), (0,2,3); the strip (0,1,2), then (2,1,3) swapped.
    assert_eq!(
        mesh.triangles,
        [[0, 1, 2], [0, 1, 2], [0, 2, 3], [0, 1, 2], [2, 1, 3]]
    );
    assert_eq!(mesh.triangle_cells, [4, 5, 5, 6, 6]);
}

#[test]
fn an_unstructured_grid_of_several_types_and_a_polyhedron() {
    // A tetra, a triangle, the same tetra as a polyhedron (4 faces), a vertex, a quad.
    let text = b"# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n\
                 POINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\n\
                 CELLS 5 34\n4 0 1 2 3\n3 0 1 2\n\
                 17 4 3 0 1 2 3 0 1 3 3 1 2 3 3 0 2 3\n1 3\n4 0 1 3 2\n\
                 CELL_TYPES 5\n10\n5\n42\n1\n9\n";
    let set = parse_dataset(text, "grid").unwrap();
    let cells: Vec<(CellType, Vec<u32>)> = (0..set.cells.len())
        .map(|c| (set.cells.cell_type(c), set.cells.cell(c).to_vec()))
        .collect();
    assert_eq!(
        cells,
        [
            (CellType::TETRA, vec![0, 1, 2, 3]),
            (CellType::TRIANGLE, vec![0, 1, 2]),
            (CellType::POLYHEDRON, vec![0, 1, 2, 3]),
            (CellType::VERTEX, vec![3]),
            (CellType::QUAD, vec![0, 1, 3, 2]),
        ]
    );
    assert_eq!(set.cells.polyhedron_faces.len(), 1);
    assert_eq!(
        set.cells.polyhedron_faces[&2],
        [vec![0, 1, 2], vec![0, 1, 3], vec![1, 2, 3], vec![0, 2, 3]]
    );
    assert_eq!(
        set.cells.count_by_type(),
        [
            (CellType::VERTEX, 1),
            (CellType::TRIANGLE, 1),
            (CellType::QUAD, 1),
            (CellType::TETRA, 1),
            (CellType::POLYHEDRON, 1)
        ]
    );
}

/// A file that says it holds more cells than memory can: its bytes are a huge anonymous map
/// (zeros past the header, never written, so it costs no memory), the cell list fits in them,
/// and the room asked for it (12 bytes a triangle, three times the list's bytes) cannot exist.
#[test]
fn a_cell_count_memory_cannot_hold_is_an_error_not_an_abort() {
    const HEADER: &str = "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\n";
    // The largest map the machine allows, from 32 TiB down (address space limits differ).
    let mut len = 1usize << 45;
    let mut map = loop {
        match memmap2::MmapOptions::new()
            .len(len)
            .no_reserve_swap()
            .map_anon()
        {
            Ok(m) => break m,
            Err(_) if len > 1 << 24 => len /= 2,
            Err(e) => panic!("no anonymous map of even {len} bytes: {e}"),
        }
    };
    let n = (len - 128) / 4;
    let head = format!("{HEADER}POLYGONS {n} {n}\n");
    map[..head.len()].copy_from_slice(head.as_bytes());
    // The first cell's count is 32 (`00 00 00 20`): a blank ends the token the reader peeks at
    // (for `OFFSETS`) right there, instead of at the end of 32 TiB of zeros.
    map[head.len() + 3] = b' ';
    let err = parse_dataset(&map, "huge.vtk").expect_err("the cells cannot be held");
    let msg = err.to_string();
    assert!(
        msg.starts_with(&format!(
            "huge.vtk: POLYGONS at byte {}: not enough memory for {n} cells",
            head.len()
        )),
        "{msg}"
    );
}

/// A mapped file read through the format table (its pages given back as the parser goes, in
/// steps of 4 MB, so this file of ~10 MB has some) gives the same data set as its bytes parsed
/// from a vector; pages given back read back the same bytes.
#[test]
fn a_mapped_file_whose_pages_are_given_back_reads_the_same() {
    let n = 600_000usize;
    let points: Vec<[f32; 3]> = (0..n + 2)
        .map(|i| [i as f32, (i % 7) as f32, 0.5 * (i % 3) as f32])
        .collect();
    let tris: Vec<[i32; 3]> = (0..n as i32).map(|i| [i, i + 1, i + 2]).collect();
    let bytes = binary_triangles(&points, &tris);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big.vtk");
    std::fs::write(&path, &bytes).unwrap();
    let from_vec = parse_dataset(&bytes, &path.display().to_string()).unwrap();
    let mapped = meshshot_core::io::read_datasets(&path).unwrap();
    assert_eq!(mapped.len(), 1);
    assert_eq!(mapped[0], from_vec);
    assert_eq!(
        mapped[0].cells.cell(n - 1),
        [n as u32 - 1, n as u32, n as u32 + 1]
    );

    let file = meshshot_core::io::read_file_bytes(&path).unwrap();
    assert!(matches!(file, meshshot_core::io::FileBytes::Mapped(_)));
    file.release(4096..bytes.len() - 4096);
    file.release(0..usize::MAX);
    assert!(file[..] == bytes[..]);
}
