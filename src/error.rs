//! The one error type of the library, and where an error is located.
//!
//! User errors (a bad scene, a broken OBJ, an option out of range) are
//! [`Error::Input`] and carry a [`Location`]: file, line, column and field.
//! I/O and encoding failures name the path. [`Error::Internal`] is a bug in
//! scanline, never the user's fault. Nothing here formats multi-line text:
//! every error displays as one line.

use std::fmt;
use std::path::PathBuf;

/// Where in the input an error was found. Every part is optional; the
/// display is `FILE:LINE:COLUMN: FIELD` with the missing parts left out.
///
/// ```
/// use scanline::Location;
/// let loc = Location::file("scene.toml").at(3, 7).field("camera.fov_y");
/// assert_eq!(loc.to_string(), "scene.toml:3:7: camera.fov_y");
/// ```
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Location {
    /// The file at fault, if the input came from a file.
    pub path: Option<PathBuf>,
    /// 1-based line number.
    pub line: Option<usize>,
    /// 1-based column (in characters).
    pub column: Option<usize>,
    /// The field at fault, as a dotted path (`objects[2].material`), or an
    /// element such as `face 12` where no line is known.
    pub field: Option<String>,
}

impl Location {
    /// A location naming only a file.
    #[must_use]
    pub fn file(path: impl Into<PathBuf>) -> Self {
        Self {
            path: Some(path.into()),
            ..Self::default()
        }
    }

    /// The same location at a 1-based line and column.
    #[must_use]
    pub fn at(mut self, line: usize, column: usize) -> Self {
        self.line = Some(line);
        self.column = Some(column);
        self
    }

    /// The same location at a 1-based line, column unknown.
    #[must_use]
    pub fn at_line(mut self, line: usize) -> Self {
        self.line = Some(line);
        self
    }

    /// The same location naming a field.
    #[must_use]
    pub fn field(mut self, field: impl Into<String>) -> Self {
        self.field = Some(field.into());
        self
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut wrote = false;
        if let Some(path) = &self.path {
            write!(f, "{}", path.display())?;
            wrote = true;
        }
        if let Some(line) = self.line {
            if wrote {
                f.write_str(":")?;
            }
            write!(f, "{line}")?;
            if let Some(column) = self.column {
                write!(f, ":{column}")?;
            }
            wrote = true;
        }
        if let Some(field) = &self.field {
            if wrote {
                f.write_str(": ")?;
            }
            f.write_str(field)?;
            wrote = true;
        }
        if !wrote {
            f.write_str("<input>")?;
        }
        Ok(())
    }
}

/// Everything that can go wrong in scanline.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The input (scene, OBJ/MTL, option) is invalid. The CLI exits 2.
    #[error("{location}: {message}")]
    Input {
        /// Where the bad input is.
        location: Location,
        /// What is wrong with it, in one line.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// An image could not be encoded or decoded.
    #[error("{}: {message}", path.display())]
    Image {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A bug in scanline: an invariant did not hold.
    #[error("internal error (a bug in scanline): {0}")]
    Internal(String),
}

impl Error {
    /// An [`Error::Input`] at `location`.
    #[must_use]
    pub fn input(location: Location, message: impl Into<String>) -> Self {
        Error::Input {
            location,
            message: message.into(),
        }
    }

    /// Whether the error is caused by what the user gave (input files,
    /// values, output paths: exit code 2) rather than a bug in scanline.
    #[must_use]
    pub fn is_input(&self) -> bool {
        !matches!(self, Error::Internal(_))
    }
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
