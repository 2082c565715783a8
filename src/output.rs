//! Encoding and files: PNG bytes from raw samples, every write the crate
//! makes, and the check of output paths before any work is done.
//!
//! The leaf of the crate: it knows pixels only as raw samples (and
//! [`to_byte`], byte = round(255·I), the default display's conversion), and
//! files as paths. [`write_atomic`] follows one rule for what is at the
//! output path, so that writing never destroys what the path names:
//!
//! - a regular file, a path that does not exist yet, or a symbolic link to
//!   either (followed to the end of its chain; a dangling link creates its
//!   target): written atomically, encoded to a temporary file in the
//!   target's own folder and renamed over the target, so a failure never
//!   leaves a half-written file. An existing file keeps its permissions;
//! - anything else that is not a folder (a FIFO, a device such as
//!   `/dev/null` or `/dev/stdout`): opened once for writing and written to
//!   directly, never replaced;
//! - a folder: an error (`is a folder, not a file`).
//!
//! [`check_outputs`] applies the same rules to every output a command
//! will write before it starts, using metadata and a test of each folder's
//! writability only (a FIFO is never opened to test it: that would hand its
//! reader an empty stream), so a command that would fail to write one of
//! its outputs fails before it writes any.
//!
//! What it does not do: know frames, display stages or scenes (those call
//! in here: `render::Frame`, `display::DisplayImage`), or create folders
//! (the commands do, after rendering).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, AtomicU8, Ordering};

#[cfg(feature = "png")]
use image::{ImageEncoder, RgbImage};

use crate::error::{Error, Location, Result};

/// byte = round(255·clamp(I, 0, 1)).
#[inline]
#[must_use]
pub fn to_byte(v: f32) -> u8 {
    // p = 255·v is exact in f64 (24 + 8 bits) and never a tie: p = k + ½
    // would need v = (2k + 1)/510, which no float is. So rounding p to
    // the nearest integer is round-half-up. Adding 1.5·2⁵² rounds it so
    // (the sum's unit in the last place is 1) and leaves the integer in
    // the low mantissa bits: no float-to-integer conversion, and the loop
    // over an image vectorises. `max` before `min` sends NaN to 0. Checked
    // against floor(p + ½) for all 2³² bit patterns once; the unit test
    // checks a spread of them and every boundary.
    const ROUND: f64 = 6_755_399_441_055_744.0; // 1.5·2^52
    #[allow(clippy::manual_clamp)] // clamp would keep NaN
    let p = f64::from(v.max(0.0).min(1.0)) * 255.0;
    (p + ROUND).to_bits() as u8
}

/// How hard the PNG encoder works: the decoded pixels are the same for
/// every level, only the file's size and the time to write it change.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PngCompression {
    /// The fastest deflate (the default): a 1080p render is written in a
    /// few milliseconds, at a larger file.
    #[default]
    Fast,
    /// The encoder's balanced level.
    Default,
    /// The smallest file the encoder makes, slowest.
    Best,
}

/// The process's PNG compression (0 fast, 1 default, 2 best).
static PNG_COMPRESSION: AtomicU8 = AtomicU8::new(0);

/// Sets the compression of every PNG this process writes from now on
/// (`--png-compression` of every command). Only the files' size and the
/// time to write them change, never a pixel.
pub fn set_png_compression(c: PngCompression) {
    let v = match c {
        PngCompression::Fast => 0,
        PngCompression::Default => 1,
        PngCompression::Best => 2,
    };
    PNG_COMPRESSION.store(v, Ordering::Relaxed);
}

/// The compression [`set_png_compression`] set ([`PngCompression::Fast`]
/// unless it was called).
#[must_use]
pub fn png_compression() -> PngCompression {
    match PNG_COMPRESSION.load(Ordering::Relaxed) {
        0 => PngCompression::Fast,
        1 => PngCompression::Default,
        _ => PngCompression::Best,
    }
}

/// Raw samples (row-major, `color`'s layout, 16-bit samples in native byte
/// order) encoded as PNG at [`png_compression`]: the one place the crate
/// calls the encoder.
#[cfg(feature = "png")]
pub(crate) fn png_bytes(
    raw: &[u8],
    width: u32,
    height: u32,
    color: image::ExtendedColorType,
) -> image::ImageResult<Vec<u8>> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let (compression, filter) = match png_compression() {
        PngCompression::Fast => (CompressionType::Fast, FilterType::Adaptive),
        PngCompression::Default => (CompressionType::Default, FilterType::Adaptive),
        PngCompression::Best => (CompressionType::Best, FilterType::Adaptive),
    };
    let mut data = Vec::new();
    PngEncoder::new_with_quality(&mut data, compression, filter)
        .write_image(raw, width, height, color)?;
    Ok(data)
}

/// [`png_bytes`] written to `path` atomically; an encoding error names
/// the file.
#[cfg(feature = "png")]
pub(crate) fn save_png(
    raw: &[u8],
    width: u32,
    height: u32,
    color: image::ExtendedColorType,
    path: &Path,
) -> Result<()> {
    let data = png_bytes(raw, width, height, color).map_err(|e| Error::Image {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    write_atomic(path, &data)
}

/// Writes an RGB image as PNG atomically (temporary file, then rename).
#[cfg(feature = "png")]
pub fn save_rgb8_png(img: &RgbImage, path: &Path) -> Result<()> {
    save_png(
        img.as_raw(),
        img.width(),
        img.height(),
        image::ExtendedColorType::Rgb8,
        path,
    )
}

/// Writes `data` to `path` by the module's rule: atomically (temporary
/// file in the target's folder, then rename) for a regular file, a new
/// path or a symbolic link to either (followed; an existing file keeps its
/// permissions); directly, opened once, for a FIFO or a device; an error
/// for a folder.
pub fn write_atomic(path: &Path, data: &[u8]) -> Result<()> {
    let io = |source: std::io::Error| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let target = resolve_links(path).map_err(io)?;
    match Existing::of(&target).map_err(io)? {
        Existing::Folder => Err(not_a_file(path)),
        Existing::File(perms) => replace(&target, data, Some(perms)).map_err(io),
        Existing::Nothing => {
            if target.file_name().is_none() {
                return Err(not_a_file(path));
            }
            replace(&target, data, None).map_err(io)
        }
        Existing::Special => std::fs::OpenOptions::new()
            .write(true)
            .open(&target)
            .and_then(|mut f| {
                f.write_all(data)?;
                f.flush()
            })
            .map_err(io),
    }
}

/// What is at a path (links already followed).
enum Existing {
    /// Nothing (a new file, or a dangling link's target).
    Nothing,
    /// A regular file, with its permissions.
    File(std::fs::Permissions),
    /// A folder.
    Folder,
    /// Anything else: a FIFO, a device, a socket.
    Special,
}

impl Existing {
    fn of(path: &Path) -> std::io::Result<Existing> {
        match std::fs::metadata(path) {
            Ok(m) if m.is_dir() => Ok(Existing::Folder),
            Ok(m) if m.is_file() => Ok(Existing::File(m.permissions())),
            Ok(_) => Ok(Existing::Special),
            // Nothing can be there when a folder above is a file (the
            // callers name that file).
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::NotFound | std::io::ErrorKind::NotADirectory
                ) =>
            {
                Ok(Existing::Nothing)
            }
            Err(e) => Err(e),
        }
    }
}

fn not_a_file(path: &Path) -> Error {
    Error::input(Location::file(path), "is a folder, not a file")
}

/// The end of `path`'s chain of symbolic links (`path` itself when it is
/// none); a relative link is resolved against the folder of the link.
fn resolve_links(path: &Path) -> std::io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    // Linux's own limit on a chain (ELOOP).
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let to = std::fs::read_link(&p)?;
                p = match p.parent() {
                    Some(dir) if to.is_relative() => dir.join(to),
                    _ => to,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(std::io::Error::other("too many levels of symbolic links"))
}

/// Writes `data` to a temporary file beside `target` and renames it over
/// `target`, giving it `perms` (an existing file's) first.
fn replace(target: &Path, data: &[u8], perms: Option<std::fs::Permissions>) -> std::io::Result<()> {
    let tmp = temp_path(target);
    let result = (|| {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        f.write_all(data)?;
        if let Some(p) = perms {
            f.set_permissions(p)?;
        }
        f.sync_all()?;
        std::fs::rename(&tmp, target)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// A name for a temporary file beside `path`, unique in this process.
fn temp_path(path: &Path) -> PathBuf {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.{n}.tmp", std::process::id()))
}

/// An output a command will write, for [`check_outputs`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Output {
    /// One file (`-o`, `--out`): its path and the flag that named it.
    File {
        /// The path as given.
        path: PathBuf,
        /// The flag, for the message (`--output`).
        flag: String,
    },
    /// A folder the command creates if missing and writes files into
    /// (`--layers`, `--masks`, `--frames`, `--report`): its path, the flag
    /// and the names of the files it will write there.
    Folder {
        /// The path as given.
        path: PathBuf,
        /// The flag, for the message.
        flag: String,
        /// The files to be written into it (names, not paths).
        files: Vec<String>,
    },
}

impl Output {
    /// A file output named by `flag`.
    #[must_use]
    pub fn file(path: impl Into<PathBuf>, flag: &str) -> Output {
        Output::File {
            path: path.into(),
            flag: flag.to_owned(),
        }
    }

    /// A folder output named by `flag`, with the files to go into it.
    #[must_use]
    pub fn folder(path: impl Into<PathBuf>, flag: &str, files: Vec<String>) -> Output {
        Output::Folder {
            path: path.into(),
            flag: flag.to_owned(),
            files,
        }
    }
}

/// Checks, before anything is written, that every output can be written
/// by [`write_atomic`]'s rule, from metadata and a test of each folder's
/// writability (a temporary file created and removed in it) only: a file
/// output must not be a folder and its folder must exist and be
/// writable; a folder output must be a folder (or be creatable: its
/// nearest existing ancestor a writable folder), and none of the files to
/// go into it a folder. Nothing at the outputs themselves is opened. The
/// error is one line naming the path and the flag.
pub fn check_outputs(outputs: &[Output]) -> Result<()> {
    for o in outputs {
        match o {
            Output::File { path, flag } => check_file(path, flag)?,
            Output::Folder { path, flag, files } => check_folder(path, flag, files)?,
        }
    }
    Ok(())
}

fn bad_output(path: &Path, flag: &str, message: impl Into<String>) -> Error {
    Error::input(Location::file(path).field(flag), message)
}

/// One file output: not a folder, in a writable folder.
fn check_file(path: &Path, flag: &str) -> Result<()> {
    let io = |source: std::io::Error| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    if path.as_os_str().is_empty() {
        return Err(bad_output(path, flag, "the output path is empty"));
    }
    let target = resolve_links(path).map_err(io)?;
    match Existing::of(&target).map_err(io)? {
        Existing::Folder => Err(bad_output(path, flag, "is a folder, not a file")),
        Existing::Special => Ok(()),
        Existing::File(_) | Existing::Nothing => {
            if target.file_name().is_none() {
                return Err(bad_output(path, flag, "is a folder, not a file"));
            }
            let dir = folder_of(&target);
            match Existing::of(dir).map_err(io)? {
                Existing::Folder => writable(dir).map_err(|e| {
                    bad_output(path, flag, format!("cannot write into {}: {e}", shown(dir)))
                }),
                Existing::Nothing => Err(bad_output(
                    path,
                    flag,
                    format!("the folder {} does not exist", shown(dir)),
                )),
                _ => Err(bad_output(
                    path,
                    flag,
                    format!("{} is not a folder", shown(dir)),
                )),
            }
        }
    }
}

/// One folder output: a writable folder or one that can be created, with
/// no folder where one of its files goes.
fn check_folder(path: &Path, flag: &str, files: &[String]) -> Result<()> {
    let io = |source: std::io::Error| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    if path.as_os_str().is_empty() {
        return Err(bad_output(path, flag, "the output folder is empty"));
    }
    let target = resolve_links(path).map_err(io)?;
    match Existing::of(&target).map_err(io)? {
        Existing::Folder => {
            writable(&target)
                .map_err(|e| bad_output(path, flag, format!("cannot write into it: {e}")))?;
            for name in files {
                let file = path.join(name);
                let end = resolve_links(&file).map_err(io)?;
                if matches!(Existing::of(&end).map_err(io)?, Existing::Folder) {
                    return Err(bad_output(&file, flag, "is a folder, not a file"));
                }
            }
            Ok(())
        }
        Existing::Nothing => {
            // Created later: its nearest existing ancestor must be a
            // writable folder.
            let mut up: &Path = &target;
            loop {
                up = folder_of(up);
                let end = resolve_links(up).map_err(io)?;
                match Existing::of(&end).map_err(io)? {
                    Existing::Folder => {
                        return writable(&end).map_err(|e| {
                            let at = shown(up);
                            bad_output(path, flag, format!("cannot create it in {at}: {e}"))
                        });
                    }
                    Existing::Nothing if up != Path::new(".") => {}
                    Existing::Nothing => {
                        return Err(bad_output(path, flag, "no existing folder above it"));
                    }
                    _ => {
                        let message = format!("{} is not a folder", shown(up));
                        return Err(bad_output(path, flag, message));
                    }
                }
            }
        }
        _ => Err(bad_output(path, flag, "is not a folder")),
    }
}

/// The folder a file path is in (`.` for a bare name).
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

fn shown(p: &Path) -> String {
    p.display().to_string()
}

/// Whether files can be created in `dir`: a temporary file is created in
/// it and removed (a permission check from the mode bits alone would be
/// wrong for root, ACLs and read-only mounts).
fn writable(dir: &Path) -> std::io::Result<()> {
    let probe = temp_path(&dir.join("scanline-check"));
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)?;
    std::fs::remove_file(&probe)
}

/// Writes a grey image as PNG atomically.
#[cfg(feature = "png")]
pub fn save_gray_png(img: &image::GrayImage, path: &Path) -> Result<()> {
    save_png(
        img.as_raw(),
        img.width(),
        img.height(),
        image::ExtendedColorType::L8,
        path,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The definition: floor(255·clamp(v) + ½) in f64.
    fn by_floor(v: f32) -> u8 {
        (f64::from(v.clamp(0.0, 1.0)) * 255.0 + 0.5) as u8
    }

    #[test]
    fn to_byte_is_round_half_up_of_255_v() {
        // A spread of bit patterns over all of f32 (negative, NaN,
        // infinite, subnormal included) ...
        let mut b = 0u32;
        loop {
            let v = f32::from_bits(b);
            assert_eq!(to_byte(v), by_floor(v), "{v:e} ({b:#x})");
            match b.checked_add(40_961) {
                Some(n) => b = n,
                None => break,
            }
        }
        // ... and the floats on either side of every boundary (k + ½)/255.
        for k in 0..255u32 {
            let t = (f64::from(k) + 0.5) / 255.0;
            let c = (t as f32).to_bits();
            for bits in c - 4..=c + 4 {
                let v = f32::from_bits(bits);
                assert_eq!(to_byte(v), by_floor(v), "{v:e} near {t}");
            }
        }
    }

    #[test]
    fn bytes_round_to_nearest() {
        assert_eq!(to_byte(0.0), 0);
        assert_eq!(to_byte(1.0), 255);
        assert_eq!(to_byte(0.5), 128);
        assert_eq!(to_byte(2.0), 255);
        assert_eq!(to_byte(-1.0), 0);
        assert_eq!(to_byte(f32::NAN), 0);
        assert_eq!(to_byte(0.8), 204);
    }
}
