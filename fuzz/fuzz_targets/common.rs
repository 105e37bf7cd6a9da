//! What every mesh target does: bytes in, the named reader of `meshshot_core::io::FORMATS` and
//! the geometry stage run on them, any `Result` out. A panic, an abort (allocation failure) or
//! a hang is a bug; an `Err` is the right answer to bad input.

use meshshot_core::io::FORMATS;
use std::path::Path;

/// Reads `data` with the format named `name` (as in `FORMATS`), then builds the mesh.
pub fn read_as(name: &str, data: &[u8]) {
    let format = FORMATS
        .iter()
        .find(|f| f.name == name)
        .unwrap_or_else(|| panic!("no format named {name:?} in meshshot_core::io::FORMATS"));
    read_with(format, data);
}

/// Reads `data` with one format; the file name carries its first extension.
pub fn read_with(format: &meshshot_core::io::Format, data: &[u8]) {
    let ext = format.extensions.first().copied().unwrap_or("bin");
    let name = format!("fuzz.{ext}");
    let path = Path::new(&name);
    let _ = (format.sniff)(&data[..data.len().min(meshshot_core::io::SNIFF_LEN)]);
    if let Ok(sets) = (format.read)(data, path) {
        let _ = meshshot_core::geometry::mesh_from_datasets(sets, &name);
    }
}
