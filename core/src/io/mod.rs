//! File formats in and out: a table of mesh readers chosen by content (then extension), mesh
//! writers, and images (PNG / PNM).

pub mod atomic;
pub mod error;
pub mod image;
pub mod obj;
pub mod pfm;
pub mod ply;
pub mod png_encode;
pub mod stl;
pub mod tris_txt;
pub mod vtk;
pub mod vtk_write;
pub mod vtk_xml;
pub mod vtk_xml_write;

pub use error::{Location, ReadError, ReadErrorKind};

use crate::dataset::DataSet;
use crate::Mesh;
use std::path::Path;

/// One mesh file format: how to recognise it and how to decode it.
pub struct Format {
    /// A short name (`legacy VTK`, `STL`, ...), for messages and `meshshot info`.
    pub name: &'static str,
    /// File name endings, lower case, without the dot.
    pub extensions: &'static [&'static str],
    /// True when the first bytes of a file (up to [`SNIFF_LEN`]) are this format's.
    pub sniff: fn(head: &[u8]) -> bool,
    /// Decodes a whole file. `path` names it in errors and locates the files a summary file
    /// (`.pvtu`, `.vtm`) refers to. Returns the file's data sets (blocks, pieces) in order.
    pub read: fn(bytes: &[u8], path: &Path) -> Result<Vec<DataSet>, ReadError>,
    /// [`Format::read`] for a file as [`read_file_bytes`] gives it, when the reader gives a
    /// mapped file's pages back as it consumes them ([`FileBytes::release`]); `None`: `read`.
    pub read_file: Option<ReadFile>,
}

/// A reader of a file as [`read_file_bytes`] gives it ([`Format::read_file`]).
pub type ReadFile = fn(bytes: &FileBytes, path: &Path) -> Result<Vec<DataSet>, ReadError>;

/// How many leading bytes [`Format::sniff`] sees.
pub const SNIFF_LEN: usize = 1024;

/// Every mesh format, in the order they are tried: content first (the first whose `sniff`
/// accepts the head), then extension.
pub static FORMATS: &[Format] = &[
    Format {
        name: "legacy VTK",
        extensions: &["vtk"],
        sniff: vtk::sniff,
        read: vtk::read_datasets,
        read_file: Some(vtk::read_datasets_mapped),
    },
    Format {
        name: "VTK XML",
        extensions: &[
            "vti", "vtr", "vts", "vtp", "vtu", "pvti", "pvtr", "pvts", "pvtp", "pvtu", "vtm",
        ],
        sniff: vtk_xml::sniff,
        read: vtk_xml::read_datasets,
        read_file: None,
    },
    Format {
        name: "triangle text",
        extensions: &["txt"],
        sniff: tris_txt::sniff,
        read: tris_txt::read_datasets,
        read_file: None,
    },
    Format {
        name: "STL",
        extensions: &["stl"],
        sniff: stl::sniff,
        read: stl::read_datasets,
        read_file: None,
    },
    Format {
        name: "PLY",
        extensions: &["ply"],
        sniff: ply::sniff,
        read: ply::read_datasets,
        read_file: None,
    },
    Format {
        name: "Wavefront OBJ",
        extensions: &["obj"],
        sniff: obj::sniff,
        read: obj::read_datasets,
        read_file: None,
    },
];

/// The format of a file: by its first bytes, else by its extension.
pub fn detect(head: &[u8], path: &Path) -> Option<&'static Format> {
    FORMATS.iter().find(|f| (f.sniff)(head)).or_else(|| {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        FORMATS
            .iter()
            .find(|f| f.extensions.contains(&ext.as_str()))
    })
}

/// A file's bytes as [`read_file_bytes`] gives them: mapped into memory (read-only, the pages
/// of the kernel's file cache, so no copy and no fresh memory), or read into a vector where a
/// map is not possible (an empty file, a file system without maps).
pub enum FileBytes {
    /// The file mapped, not pre-faulted: a reader that knows its blocks faults each in one call
    /// ([`FileBytes::prefault`]) and gives it back once consumed ([`FileBytes::release`]).
    Mapped(memmap2::Mmap),
    /// The file read.
    Read(Vec<u8>),
}

impl FileBytes {
    /// Makes bytes `range` of a mapped file resident in one call (Linux's
    /// `MADV_POPULATE_READ`), before a block of them is decoded: one call instead of a page
    /// fault every few pages. Nothing for a read file, or where the kernel lacks the advice.
    pub fn prefault(&self, range: std::ops::Range<usize>) {
        let FileBytes::Mapped(map) = self else {
            return;
        };
        let end = range.end.min(map.len());
        if range.start >= end {
            return;
        }
        #[cfg(target_os = "linux")]
        let _ = map.advise_range(
            memmap2::Advice::PopulateRead,
            range.start,
            end - range.start,
        );
    }

    /// Tells the kernel that bytes `range` of a mapped file are not needed any more: their
    /// pages leave this process's memory (they stay in the file cache). A read file (a vector)
    /// is left as it is.
    ///
    /// Sound for any range: the map is a read-only shared map of a file, so a dropped page
    /// holds nothing that is not in the file, and touching it again reads it back from the
    /// file (the kernel's `MADV_DONTNEED` on a file map); the bytes seen through the map are
    /// the same as before, under the one condition every map has (the file is not changed
    /// while it is mapped). Nothing writes through the map. A failed advice changes nothing.
    pub fn release(&self, range: std::ops::Range<usize>) {
        let FileBytes::Mapped(map) = self else {
            return;
        };
        let end = range.end.min(map.len());
        if range.start >= end {
            return;
        }
        // SAFETY: see above: DONTNEED on a read-only file map only drops pages the file holds.
        #[cfg(unix)]
        let _ = unsafe {
            map.unchecked_advise_range(
                memmap2::UncheckedAdvice::DontNeed,
                range.start,
                end - range.start,
            )
        };
    }
}

impl std::ops::Deref for FileBytes {
    type Target = [u8];
    fn deref(&self) -> &[u8] {
        match self {
            FileBytes::Mapped(m) => m,
            FileBytes::Read(v) => v,
        }
    }
}

/// Below this size a file is read, not mapped (a map costs more than a copy of a few pages).
const MAP_MIN: u64 = 1 << 20;

/// Reads a file's bytes: refuses what is not a regular file (a FIFO, a device, a folder).
/// Files of a megabyte or more are mapped ([`FileBytes::Mapped`]): a 128 MB file read into a
/// vector is a 128 MB copy and ~31k first-touch page faults (~2 µs each here). The map is not
/// populated up front (`MAP_POPULATE` made the whole file resident at once: 640 MB of a 640 MB
/// file while its arrays were being built; measured, the legacy VTK reader's per-block
/// [`FileBytes::prefault`] reads as fast and keeps only the block being decoded). A mapped file
/// must not be truncated by another program while it is being parsed (the operating system
/// stops a process that reads a mapped page that no longer exists), as with every program that
/// maps its input.
pub fn read_file_bytes(path: &Path) -> Result<FileBytes, ReadError> {
    let name = path.display().to_string();
    let meta = std::fs::metadata(path).map_err(|e| ReadError::io(&name, e))?;
    if !meta.is_file() {
        let what = if meta.is_dir() {
            "a folder"
        } else {
            "not a regular file (a pipe, socket or device)"
        };
        return Err(ReadError::invalid(
            &name,
            "file",
            Location::File,
            format!("cannot read it: {what}; meshshot reads regular files only"),
        ));
    }
    if meta.len() >= MAP_MIN {
        let file = std::fs::File::open(path).map_err(|e| ReadError::io(&name, e))?;
        // SAFETY: the map is read-only; see the doc comment for the one condition
        // (the file is not truncated while it is mapped).
        if let Ok(map) = unsafe { memmap2::MmapOptions::new().map(&file) } {
            return Ok(FileBytes::Mapped(map));
        }
    }
    std::fs::read(path)
        .map(FileBytes::Read)
        .map_err(|e| ReadError::io(&name, e))
}

/// Reads a file's data sets with the reader [`detect`] picks.
pub fn read_datasets(path: &Path) -> Result<Vec<DataSet>, ReadError> {
    let bytes = read_file_bytes(path)?;
    let head = &bytes[..bytes.len().min(SNIFF_LEN)];
    let Some(format) = detect(head, path) else {
        let names: Vec<String> = FORMATS
            .iter()
            .map(|f| format!("{} (.{})", f.name, f.extensions.join(", .")))
            .collect();
        return Err(ReadError::invalid(
            &path.display().to_string(),
            "header",
            Location::Byte(0),
            format!(
                "not a mesh file meshshot reads (neither its first bytes nor its extension are \
                 those of: {})",
                names.join("; ")
            ),
        ));
    };
    match format.read_file {
        Some(read) => read(&bytes, path),
        None => (format.read)(&bytes, path),
    }
}

/// Reads a mesh file: the reader [`detect`] picks, then the geometry stage.
pub fn read_mesh(path: &Path) -> Result<Mesh, ReadError> {
    let sets = read_datasets(path)?;
    crate::geometry::mesh_from_datasets(sets, &path.display().to_string())
}

/// The mesh's cell arrays with one tuple per drawn primitive, in the order a POLYDATA writer
/// lists them (points, then segments, then triangles: VTK's vertices, lines, polygons), each
/// primitive taking its input cell's tuple. A mesh without cell ids (generated, triangle text)
/// keeps the arrays whose tuples already match its triangles.
pub fn drawn_cell_arrays(mesh: &Mesh) -> Vec<crate::mesh::DataArray> {
    let n_prims = mesh.vertices.len() + mesh.lines.len() + mesh.triangles.len();
    let has_ids = mesh.triangle_cells.len() == mesh.triangles.len()
        && mesh.line_cells.len() == mesh.lines.len()
        && mesh.vertex_cells.len() == mesh.vertices.len()
        && (!mesh.triangle_cells.is_empty()
            || !mesh.line_cells.is_empty()
            || !mesh.vertex_cells.is_empty());
    let mut out = Vec::new();
    for a in &mesh.cell_arrays {
        let k = a.components;
        if k == 0 || a.values.len() != a.tuples() * k {
            continue;
        }
        if !has_ids {
            if mesh.vertices.is_empty() && mesh.lines.is_empty() && a.tuples() == n_prims {
                out.push(a.clone());
            }
            continue;
        }
        let ids = mesh
            .vertex_cells
            .iter()
            .chain(&mesh.line_cells)
            .chain(&mesh.triangle_cells);
        if ids.clone().any(|&c| c as usize >= a.tuples()) {
            continue;
        }
        let mut values = a.values.empty_like();
        for &c in ids {
            values.extend_from(a.tuple(c as usize));
        }
        out.push(crate::mesh::DataArray {
            values,
            ..a.clone()
        });
    }
    out
}
