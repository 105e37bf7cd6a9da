//! Bad VTK input in (truncated and bit-flipped course files, each kind of malformed file),
//! one clear error or a valid mesh out: never a panic, a hang or a huge allocation.

mod common;
use common::refdata;

use meshshot_core::io::vtk::{parse_vtk, read_vtk_file, Location, VtkError};
use meshshot_core::Mesh;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::Arc;
use std::time::Duration;

// --- the largest allocation made by this thread -----------------------------------------------

struct Counting;

thread_local! {
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = LARGEST.try_with(|l| l.set(l.get().max(layout.size())));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = LARGEST.try_with(|l| l.set(l.get().max(new_size)));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// Runs `f` and returns its result with the largest allocation it made on this thread.
fn largest_alloc<T>(f: impl FnOnce() -> T) -> (T, usize) {
    LARGEST.with(|l| l.set(0));
    let r = f();
    (r, LARGEST.with(|l| l.get()))
}

// --- helpers ------------------------------------------------------------------------------------

/// xorshift64*: a fixed-seed generator, no dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// A mesh is valid: indices in range, arrays of consistent lengths.
fn check_valid(m: &Mesh) -> Result<(), String> {
    let n = m.positions.len();
    if let Some(t) = m
        .triangles
        .iter()
        .find(|t| t.iter().any(|&i| i as usize >= n))
    {
        return Err(format!("triangle {t:?} with {n} points"));
    }
    for a in &m.point_arrays {
        if a.values.len() != n * a.components {
            return Err(format!(
                "point array {} has {} values",
                a.name,
                a.values.len()
            ));
        }
    }
    let cells = m.cell_arrays.first().map(|a| a.tuples());
    for a in m.cell_arrays.iter().chain(&m.field_arrays) {
        if a.components > 0 && a.values.len() % a.components != 0 {
            return Err(format!("array {} has {} values", a.name, a.values.len()));
        }
    }
    if m.cell_arrays.iter().any(|a| Some(a.tuples()) != cells) {
        return Err("cell arrays of different lengths".into());
    }
    Ok(())
}

/// Parses `bytes` (case `label`), failing the test on a panic or an invalid mesh.
fn parse_case(bytes: &[u8], label: &str) -> Result<Mesh, VtkError> {
    let r = std::panic::catch_unwind(|| parse_vtk(bytes, "case.vtk"));
    match r {
        Err(_) => panic!("{label}: the reader panicked"),
        Ok(Ok(m)) => {
            if let Err(e) = check_valid(&m) {
                panic!("{label}: invalid mesh: {e}");
            }
            Ok(m)
        }
        Ok(Err(e)) => {
            let s = e.to_string();
            assert!(!s.contains('\n'), "{label}: a multi-line message: {s}");
            assert!(s.starts_with("case.vtk: "), "{label}: {s}");
            Err(e)
        }
    }
}

/// Runs `f` on its own thread and waits at most `limit` for it: a hang fails the test (the
/// thread is left behind; the test binary ends with the test).
fn within<T: Send + 'static>(
    label: &str,
    limit: Duration,
    f: impl FnOnce() -> T + Send + 'static,
) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::Builder::new()
        .name(label.to_string())
        .spawn(move || {
            let _ = tx.send(f());
        })
        .unwrap();
    match rx.recv_timeout(limit) {
        Ok(v) => v,
        Err(RecvTimeoutError::Timeout) => panic!("{label}: no answer within {limit:?}: a hang"),
        Err(RecvTimeoutError::Disconnected) => panic!("{label}: the case panicked (see above)"),
    }
}

/// How long one parse may take. A whole course file parses in well under a second even on a
/// loaded machine; 30 s leaves room for a slow debug build and still catches a hang.
const CASE_LIMIT: Duration = Duration::from_secs(30);

/// The byte offsets where a section keyword starts a line (`POINTS`, `POLYGONS`, `FIELD`, ...),
/// and the file's length: the places where a file may legitimately end.
fn section_starts(data: &[u8]) -> Vec<usize> {
    const KEYWORDS: [&[u8]; 12] = [
        b"FIELD",
        b"POINTS",
        b"METADATA",
        b"VERTICES",
        b"LINES",
        b"POLYGONS",
        b"TRIANGLE_STRIPS",
        b"POINT_DATA",
        b"CELL_DATA",
        b"SCALARS",
        b"NORMALS",
        b"COLOR_SCALARS",
    ];
    let mut starts: Vec<usize> = (0..data.len())
        .filter(|&i| i == 0 || data[i - 1] == b'\n')
        .filter(|&i| {
            KEYWORDS.iter().any(|k| {
                data[i..].starts_with(k) && data.get(i + k.len()).is_some_and(|&c| c == b' ')
            })
        })
        .collect();
    starts.push(data.len());
    starts
}

/// Whether a file cut at `cut` must be refused: the cut falls inside a section and before that
/// section's last line (the last line of an ASCII section can be cut into a shorter, valid
/// number, and a binary block's last bytes share their line with nothing else), so at least one
/// declared value is missing.
fn cut_loses_declared_values(data: &[u8], starts: &[usize], cut: usize) -> bool {
    if starts.contains(&cut) || cut == 0 {
        return false;
    }
    let next = *starts.iter().find(|&&s| s > cut).unwrap();
    // The start of the section's last line: after the last newline before the one that ends it.
    let last_line = data[..next.saturating_sub(1)]
        .iter()
        .rposition(|&b| b == b'\n')
        .map_or(0, |j| j + 1);
    cut < last_line
}

/// Parses `data[..cut]` (or a flipped copy) under the time limit, on its own thread (so the
/// largest allocation is that thread's), and checks what comes back.
/// `Err((message, whether it names a line or byte))` when refused.
fn run_case(
    label: String,
    data: Arc<Vec<u8>>,
    edit: impl FnOnce(&[u8]) -> Vec<u8> + Send + 'static,
) -> Result<(), (String, bool)> {
    let limit_bytes = 4 * data.len() + (1 << 20);
    let l = label.clone();
    let (ok, big) = within(&label, CASE_LIMIT, move || {
        let bytes = edit(&data);
        let (r, big) = largest_alloc(|| parse_case(&bytes, &l));
        let ok = match r {
            Ok(_) => Ok(()),
            Err(e) => {
                let place = !matches!(e.location, Location::File);
                Err((e.to_string(), place))
            }
        };
        (ok, big)
    });
    assert!(big <= limit_bytes, "{label}: allocated {big} bytes");
    ok
}

fn corrupt_file(rel: &str, seed: u64) {
    let Some(path) = refdata(rel) else {
        return;
    };
    let data = Arc::new(std::fs::read(&path).unwrap());
    let starts = section_starts(&data);
    assert!(starts.len() >= 5, "{rel}: sections found at {starts:?}");
    let mut rng = Rng(seed);
    // Truncations: (must err and did, may go either way: Ok / Err).
    let (mut must_err, mut free_ok, mut free_err) = (0, 0, 0);
    let mut cuts: Vec<usize> = (0..200).map(|_| rng.below(data.len())).collect();
    // Every section boundary and a byte either side of it, too.
    for &s in &starts {
        cuts.extend([s.saturating_sub(1), s, (s + 1).min(data.len() - 1)]);
    }
    for cut in cuts {
        let label = format!("{rel} cut at {cut}");
        let r = run_case(label.clone(), data.clone(), move |d| d[..cut].to_vec());
        let lost = cut_loses_declared_values(&data, &starts, cut);
        println!(
            "{label}: {}",
            match &r {
                Ok(()) => "Ok".to_string(),
                Err((e, _)) => format!("Err: {e}"),
            }
        );
        if let Err((e, place)) = &r {
            assert!(place, "{label}: error without a place: {e}");
        }
        match (lost, &r) {
            (true, Err(_)) => must_err += 1,
            (true, Ok(())) => panic!("{label}: a section lost values but the file was accepted"),
            (false, Ok(())) => free_ok += 1,
            (false, Err(_)) => free_err += 1,
        }
    }
    // Bit flips: anything may happen but a panic, a hang or a huge allocation.
    let (mut flip_ok, mut flip_err) = (0, 0);
    for case in 0..200 {
        let flips = 1 + rng.below(8);
        let what: Vec<(usize, u8)> = (0..flips)
            .map(|_| (rng.below(data.len()), rng.next() as u8))
            .collect();
        let label = format!("{rel} flips {what:?} (case {case})");
        let r = run_case(label.clone(), data.clone(), move |d| {
            let mut d = d.to_vec();
            for &(at, v) in &what {
                d[at] = v;
            }
            d
        });
        println!("{label}: {}", if r.is_ok() { "Ok" } else { "Err" });
        match r {
            Ok(()) => flip_ok += 1,
            Err(_) => flip_err += 1,
        }
    }
    let summary = format!(
        "{rel}: truncations: {must_err} inside a section, all refused; {free_ok} accepted and \
         {free_err} refused at a section's end or last line; bit flips: {flip_ok} accepted, \
         {flip_err} refused"
    );
    println!("{summary}");
    // Plausibility: most random cuts land inside a section; some flips must be caught (a keyword,
    // a count, a digit turned into a letter in an ASCII file), and in a binary file most land
    // harmlessly inside a float.
    assert!(must_err >= 150, "{summary}");
    assert!(flip_err >= 1, "{summary}");
    if data.windows(7).take(256).any(|w| w == b"BINARY\n") {
        assert!(flip_ok >= 20, "{summary}");
    }
}

#[test]
fn truncated_and_flipped_1d_file() {
    corrupt_file("2016/1d/proj1d_geometry.vtk", 0x9E37_79B9_7F4A_7C15);
}

#[test]
fn truncated_and_flipped_2021_file() {
    corrupt_file("2021/proj1f_geometry.vtk", 0x0123_4567_89AB_CDEF);
}

// --- each kind of bad input -------------------------------------------------------------------

fn err_of(bytes: &[u8]) -> VtkError {
    match parse_case(bytes, "error case") {
        Ok(m) => panic!(
            "expected an error, got a mesh of {} triangles",
            m.triangles.len()
        ),
        Err(e) => e,
    }
}

/// Asserts the message names `section` and `place` (`at line N` / `at byte N`).
fn assert_err(bytes: &[u8], section: &str, place: &str, words: &str) {
    let e = err_of(bytes);
    let s = e.to_string();
    assert!(
        s.starts_with(&format!("case.vtk: {section} {place}: ")),
        "expected `{section} {place}`, got: {s}"
    );
    assert!(s.contains(words), "expected `{words}` in: {s}");
}

const HEAD: &str = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\n";
const BHEAD: &str = "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\n";

fn be_f32(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_be_bytes()).collect()
}
fn be_i32(v: &[i32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_be_bytes()).collect()
}
fn cat(parts: &[&[u8]]) -> Vec<u8> {
    parts.concat()
}

#[test]
fn empty_file_missing_header_and_dataset_type() {
    assert_err(b"", "header", "at line 1", "empty file");
    assert_err(
        b"hello\nworld\n",
        "header",
        "at line 1",
        "not a legacy VTK file",
    );
    assert_err(
        b"# vtk DataFile Version 3.0\n",
        "header",
        "at line 2",
        "title",
    );
    assert_err(
        b"# vtk DataFile Version 3.0\nt\nTEXT\n",
        "header",
        "at line 3",
        "expected ASCII or BINARY, found 'TEXT'",
    );
    assert_err(
        b"# vtk DataFile Version 3.0\nt\nASCII\nDATASET GRAPH\nDIMENSIONS 2 2 2\n",
        "DATASET",
        "at line 4",
        "unsupported dataset type 'GRAPH'",
    );
    assert_err(
        b"# vtk DataFile Version 9.0\nt\nASCII\n",
        "header",
        "at line 1",
        "unsupported file version",
    );
}

#[test]
fn missing_file_and_directory() {
    let e = read_vtk_file(Path::new("/definitely/not/here.vtk")).unwrap_err();
    let s = e.to_string();
    assert!(
        s.starts_with("/definitely/not/here.vtk: file: cannot read it"),
        "{s}"
    );
    let dir = std::env::temp_dir();
    let e = read_vtk_file(&dir).unwrap_err();
    assert!(e.to_string().contains("cannot read it"), "{e}");
}

#[test]
fn counts_larger_than_the_file_fail_fast_without_allocating() {
    let ascii = format!("{HEAD}POINTS 4000000000 float\n0 0 0\n");
    let (e, big) = largest_alloc(|| err_of(ascii.as_bytes()));
    assert!(big < 4096, "allocated {big} bytes");
    let s = e.to_string();
    assert!(s.starts_with("case.vtk: POINTS at line 5: "), "{s}");
    assert!(s.contains("cannot fit"), "{s}");

    let bin = cat(&[
        BHEAD.as_bytes(),
        b"POINTS 4000000000 float\n",
        &be_f32(&[0.0; 9]),
    ]);
    let (e, big) = largest_alloc(|| err_of(&bin));
    assert!(big < 4096, "allocated {big} bytes");
    assert!(
        e.to_string().starts_with("case.vtk: POINTS at byte 77: "),
        "{e}"
    );

    let huge = format!("{HEAD}POINTS 18446744073709551615 double\n");
    let (_, big) = largest_alloc(|| err_of(huge.as_bytes()));
    assert!(big < 4096);
    let cells =
        format!("{HEAD}POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 1000000 4000000\n3 0 1 2\n");
    assert_err(cells.as_bytes(), "POLYGONS", "at line 7", "cannot fit");
    let field = format!("{HEAD}FIELD f 1\na 3000000 3000000 double\n1\n");
    let (_, big) = largest_alloc(|| err_of(field.as_bytes()));
    assert!(big < 4096);
    let lut =
        format!("{HEAD}POINTS 1 float\n0 0 0\nPOINT_DATA 1\nLOOKUP_TABLE t 999999999\n0 0 0 0\n");
    assert_err(lut.as_bytes(), "LOOKUP_TABLE t", "at line 8", "cannot fit");
}

#[test]
fn truncated_data() {
    let ascii = format!("{HEAD}POINTS 3 float\n0 0 0 1 0 0 0 1\n");
    assert_err(
        ascii.as_bytes(),
        "POINTS",
        "at line 7",
        "after 8 of 9 values",
    );
    let bin = cat(&[
        BHEAD.as_bytes(),
        b"POINTS 3 float\n",
        &be_f32(&[0.0; 9]),
        b"\nPOLYGONS 1 4\n",
        &be_i32(&[3, 0, 1]),
    ]);
    // The data of POLYGONS starts right after its header line.
    let at = bin.len() - 12;
    assert_err(
        &bin,
        "POLYGONS",
        &format!("at byte {at}"),
        "4 values need 16 bytes, only 12 are left",
    );
    let scal = format!(
        "{HEAD}POINTS 2 float\n0 0 0 1 1 1\nPOINT_DATA 2\nSCALARS s float 1\nLOOKUP_TABLE default\n1\n"
    );
    assert_err(
        scal.as_bytes(),
        "SCALARS s",
        "at line 11",
        "after 1 of 2 values",
    );
}

#[test]
fn indices_out_of_range() {
    let ascii =
        format!("{HEAD}POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 2 8\n3 0 1 2\n3 0 3 2\n");
    assert_err(
        ascii.as_bytes(),
        "POLYGONS",
        "at line 9",
        "point index 3 is out of range (the file has 3 points)",
    );
    let bin = cat(&[
        BHEAD.as_bytes(),
        b"POINTS 3 float\n",
        &be_f32(&[0.0; 9]),
        b"\nPOLYGONS 1 4\n",
        &be_i32(&[3, 0, -1, 2]),
        b"\n",
    ]);
    let at = bin.len() - 1 - 8;
    assert_err(
        &bin,
        "POLYGONS",
        &format!("at byte {at}"),
        "point index -1 is out of range",
    );
    // A cell claiming more corners than the list holds.
    let over = format!("{HEAD}POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n7 0 1 2\n");
    assert_err(over.as_bytes(), "POLYGONS", "at line 8", "has 7 corners");
    // Cells before POINTS: checked at the end, located at the start of their list.
    let late = format!("{HEAD}POLYGONS 1 4\n3 0 1 2\nPOINTS 3 float\n0 0 0 1 0 0 0 1 0\n");
    assert_eq!(
        parse_case(late.as_bytes(), "late").unwrap().triangles,
        vec![[0, 1, 2]]
    );
    let late = format!("{HEAD}POLYGONS 1 4\n3 0 1 5\nPOINTS 3 float\n0 0 0 1 0 0 0 1 0\n");
    assert_err(
        late.as_bytes(),
        "POLYGONS",
        "at line 6",
        "point index 5 is out of range",
    );
    // 5.x offsets that go backwards.
    let v5 = "# vtk DataFile Version 5.1\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 1 0 0 0 1 0\n\
        POLYGONS 3 3\nOFFSETS vtktypeint64\n0 3 2\nCONNECTIVITY vtktypeint64\n0 1 2\n";
    assert_err(
        v5.as_bytes(),
        "POLYGONS",
        "at line 9",
        "smaller than offset 1",
    );
}

#[test]
fn unknown_keywords_and_bad_tokens() {
    let kw = format!("{HEAD}POINTS 1 float\n0 0 0\nSPLINES 3\n");
    assert_err(
        kw.as_bytes(),
        "POLYDATA",
        "at line 7",
        "unknown keyword 'SPLINES'",
    );
    let kw = format!("{HEAD}POINTS 1 float\n0 0 0\nPOINT_DATA 1\nCOLOURS c 3\n");
    assert_err(
        kw.as_bytes(),
        "POINT_DATA",
        "at line 8",
        "unknown keyword 'COLOURS'",
    );
    let wrong = format!("{HEAD}POINTS 1 float\n0 0 0\nCELLS 1 2\n1 0\n");
    assert_err(
        wrong.as_bytes(),
        "POLYDATA",
        "at line 7",
        "not valid in POLYDATA",
    );
    let num = format!("{HEAD}POINTS 2 float\n0 0 0\n1 zero 0\n");
    assert_err(
        num.as_bytes(),
        "POINTS",
        "at line 7",
        "'zero' is not a valid number",
    );
    let int = format!("{HEAD}POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n3 0 1.5 2\n");
    assert_err(
        int.as_bytes(),
        "POLYGONS",
        "at line 8",
        "'1.5' is not a non-negative integer",
    );
    let count = format!("{HEAD}POINTS many float\n");
    assert_err(
        count.as_bytes(),
        "POINTS",
        "at line 5",
        "expected the number of points",
    );
    let ty = format!("{HEAD}POINTS 1 quad\n0 0 0\n");
    assert_err(
        ty.as_bytes(),
        "POINTS",
        "at line 5",
        "unsupported data type 'quad'",
    );
    let range = format!("{HEAD}POINTS 1 unsigned_char\n0 0 300\n");
    assert_err(
        range.as_bytes(),
        "POINTS",
        "at line 6",
        "'300' is not a valid integer",
    );
    let outside = format!("{HEAD}POINTS 1 float\n0 0 0\nNORMALS n float\n0 0 1\n");
    assert_err(
        outside.as_bytes(),
        "NORMALS",
        "at line 7",
        "outside POINT_DATA",
    );
    let pd = format!("{HEAD}POINTS 2 float\n0 0 0 1 1 1\nPOINT_DATA 3\n");
    assert_err(
        pd.as_bytes(),
        "POINT_DATA",
        "at line 7",
        "POINT_DATA 3 but the file has 2 points",
    );
    let bin = cat(&[
        BHEAD.as_bytes(),
        b"POINTS 1 float\n",
        &be_f32(&[0.0; 3]),
        b"\nGARBAGE\n",
    ]);
    assert_err(&bin, "POLYDATA", "at byte 81", "unknown keyword 'GARBAGE'");
}

#[test]
fn nonfinite_coordinates_are_not_errors() {
    let bin = cat(&[
        BHEAD.as_bytes(),
        b"POINTS 4 float\n",
        &be_f32(&[0., 0., 0., 1., 0., 0., 0., 1., 0., f32::NAN, 0., 0.]),
        b"\nPOLYGONS 2 8\n",
        &be_i32(&[3, 0, 1, 2, 3, 0, 1, 3]),
        b"\n",
    ]);
    let m = parse_case(&bin, "nan").unwrap();
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
    assert_eq!(m.stats.nonfinite_triangles, 1);
}

mod random_small_inputs {
    use super::*;
    use proptest::prelude::*;

    const WORDS: &[&str] = &[
        "POINTS",
        "POLYGONS",
        "TRIANGLE_STRIPS",
        "VERTICES",
        "LINES",
        "POINT_DATA",
        "CELL_DATA",
        "SCALARS",
        "LOOKUP_TABLE",
        "default",
        "COLOR_SCALARS",
        "NORMALS",
        "VECTORS",
        "FIELD",
        "METADATA",
        "INFORMATION",
        "OFFSETS",
        "CONNECTIVITY",
        "vtktypeint64",
        "float",
        "double",
        "int",
        "bit",
        "unsigned_char",
        "0",
        "1",
        "2",
        "3",
        "4",
        "-1",
        "nan",
        "1e9",
        "x",
        "\n",
        "\n\n",
        "9999999999",
    ];

    proptest! {
        #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

        #[test]
        fn never_panics(words in prop::collection::vec(0..WORDS.len(), 0..60), binary in any::<bool>()) {
            let mut text = String::from(if binary { BHEAD } else { HEAD });
            for w in words {
                text.push_str(WORDS[w]);
                text.push(' ');
            }
            let _ = parse_case(text.as_bytes(), &format!("{text:?}"));
        }

        #[test]
        fn random_bytes_after_a_header_never_panic(tail in prop::collection::vec(any::<u8>(), 0..200), binary in any::<bool>()) {
            let mut bytes = Vec::from(if binary { BHEAD } else { HEAD });
            bytes.extend_from_slice(b"POINTS 3 float\n");
            bytes.extend_from_slice(&tail);
            let _ = parse_case(&bytes, "random tail");
        }
    }
}

#[test]
fn names_cannot_break_the_one_line_message() {
    let t = format!(
        "{HEAD}POINTS 1 float\n0 0 0\nPOINT_DATA 1\nSCALARS a%0Ab float\nLOOKUP_TABLE default\nx\n"
    );
    let e = err_of(t.as_bytes());
    assert!(
        e.to_string()
            .starts_with("case.vtk: SCALARS a\\nb at line 10: "),
        "{e}"
    );
}

#[test]
fn binary_scalars_without_a_lookup_table_line_are_refused() {
    // What VTK's vtkDataReader refuses ("Lookup table must be specified with scalar"): a
    // BINARY SCALARS header followed directly by the values.
    let mut f = BHEAD.as_bytes().to_vec();
    f.extend_from_slice(b"POINTS 3 float\n");
    f.extend_from_slice(&be_f32(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]));
    f.extend_from_slice(b"\nPOLYGONS 1 4\n");
    for v in [3i32, 0, 1, 2] {
        f.extend_from_slice(&v.to_be_bytes());
    }
    f.extend_from_slice(b"\nPOINT_DATA 3\nSCALARS s float 1\n");
    let values_at = f.len();
    f.extend_from_slice(&be_f32(&[1.0, 2.0, 3.0]));
    let e = err_of(&f).to_string();
    assert!(
        e.starts_with(&format!(
            "case.vtk: SCALARS s at byte {values_at}: expected a LOOKUP_TABLE line"
        )),
        "{e}"
    );
    // With the line it reads.
    let mut ok = f[..values_at].to_vec();
    ok.extend_from_slice(b"LOOKUP_TABLE default\n");
    ok.extend_from_slice(&be_f32(&[1.0, 2.0, 3.0]));
    assert!(parse_case(&ok, "with table").is_ok());
}
