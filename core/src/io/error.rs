//! The one error every mesh reader returns: file, section, location and what went wrong, with
//! the operating system's error kept as the source (not flattened into text).

use std::fmt;

/// Where in a file an error was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// 1-based line (text formats, and the text header of any file).
    Line(usize),
    /// 0-based byte offset (binary data; for compressed or base64 data, the offset in the file
    /// of the block that holds the problem).
    Byte(usize),
    /// The file as a whole (it could not be opened, or the problem has no single place).
    File,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Line(n) => write!(f, " at line {n}"),
            Location::Byte(n) => write!(f, " at byte {n}"),
            Location::File => Ok(()),
        }
    }
}

/// What went wrong.
#[derive(Debug)]
pub enum ReadErrorKind {
    /// The file could not be read (the OS error is the [`std::error::Error::source`]).
    Io(std::io::Error),
    /// The bytes are not valid for the format: what was expected or found.
    Invalid(String),
    /// The file is valid but holds nothing that can be drawn ("16 points, no cells").
    NoGeometry(String),
}

/// A mesh file that could not be read.
///
/// Displayed as one line, `file: SECTION at byte N: what` (or `at line N`); for an OS error the
/// line ends at `file: cannot read it` and the OS's words are the error's source, so that a chain
/// printer says them once.
#[derive(Debug)]
pub struct ReadError {
    /// The file as the caller named it (the readers use the path's `display()`; in-memory
    /// parsers take any name), the first word of the message.
    pub file: String,
    /// The part of the file being read (`POINTS`, `DataArray "Points"`, `facet 12`, `header`).
    pub section: String,
    /// Where in the file: a line, a byte offset, or the whole file.
    pub location: Location,
    /// What went wrong (an OS error, bad bytes, or nothing to draw).
    pub kind: ReadErrorKind,
}

impl ReadError {
    /// A format error.
    pub fn invalid(
        file: &str,
        section: impl Into<String>,
        location: Location,
        message: impl Into<String>,
    ) -> ReadError {
        ReadError {
            file: file.to_string(),
            section: section.into(),
            location,
            kind: ReadErrorKind::Invalid(message.into()),
        }
    }

    /// An OS error while reading `file`.
    pub fn io(file: &str, e: std::io::Error) -> ReadError {
        ReadError {
            file: file.to_string(),
            section: "file".into(),
            location: Location::File,
            kind: ReadErrorKind::Io(e),
        }
    }

    /// A valid file with nothing to draw.
    pub fn no_geometry(file: &str, what_it_holds: impl Into<String>) -> ReadError {
        ReadError {
            file: file.to_string(),
            section: "data set".into(),
            location: Location::File,
            kind: ReadErrorKind::NoGeometry(what_it_holds.into()),
        }
    }

    /// The message without file and place (for tests and for callers that add their own).
    pub fn message(&self) -> String {
        match &self.kind {
            ReadErrorKind::Io(_) => "cannot read it".to_string(),
            ReadErrorKind::Invalid(m) => m.clone(),
            ReadErrorKind::NoGeometry(m) => format!("nothing to draw: it holds {m}"),
        }
    }

    /// The OS error kind, when the file could not be read.
    pub fn io_kind(&self) -> Option<std::io::ErrorKind> {
        match &self.kind {
            ReadErrorKind::Io(e) => Some(e.kind()),
            _ => None,
        }
    }
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.kind {
            ReadErrorKind::Io(_) => write!(f, "{}: {}: cannot read it", self.file, self.section),
            _ => write!(
                f,
                "{}: {}{}: {}",
                self.file,
                self.section,
                self.location,
                self.message()
            ),
        }
    }
}

impl std::error::Error for ReadError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &self.kind {
            ReadErrorKind::Io(e) => Some(e),
            _ => None,
        }
    }
}
