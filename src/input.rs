//! Reading input files within bounds, and the bounds themselves.
//!
//! Every input scanline reads has a size bound that is checked before
//! memory is allocated for it, so hostile input (a huge file, an endless
//! device such as `/dev/zero`, a count in the millions) is an
//! [`Error::Input`] naming the file, never an aborted allocation:
//!
//! | input | bound |
//! |---|---|
//! | a scene file | [`MAX_SCENE_BYTES`] |
//! | an OBJ file, an MTL library | [`MAX_OBJ_BYTES`] |
//! | a PNG file (`diff`, goldens, masks) | [`MAX_PNG_BYTES`], and [`MAX_PNG_PIXELS`] decoded |
//! | a scene's triangles (primitives and meshes together) | [`MAX_TRIANGLES`] |
//! | one primitive's triangles | [`MAX_PRIMITIVE_TRIANGLES`] |
//! | `[[objects]]` entries, objects, materials | [`MAX_OBJECTS`], [`MAX_MATERIALS`] |
//! | `[[lights]]` | [`MAX_LIGHTS`] |
//!
//! A file's size is taken from its metadata when it is a regular file
//! (rejected before reading); any other file (a FIFO, a device) is read
//! through the bound, so an endless one fails after `bound + 1` bytes.
//! Buffers are reserved fallibly (`try_reserve`): a bound the machine
//! cannot hold is still an error, not an abort.
//!
//! What it does not do: parse anything (modules `scene`, `diff`).

use std::io::Read;
use std::path::Path;

use crate::error::{Error, Location, Result};

/// The largest scene file (TOML) read: 16 MiB. Scene files are small
/// (meshes are files of their own); the bound keeps the TOML document
/// (a few hundred bytes of memory per table) within a few GiB.
pub const MAX_SCENE_BYTES: u64 = 16 << 20;

/// The largest OBJ file or MTL library read: 2 GiB. A 16M-triangle OBJ
/// with normals (`f a//a b//b c//c` faces, 8M vertices) is about 1.4 GB.
pub const MAX_OBJ_BYTES: u64 = 2 << 30;

/// The largest PNG file read: 1 GiB.
pub const MAX_PNG_BYTES: u64 = 1 << 30;

/// The most pixels a decoded PNG may have: 2²⁸, the largest image scanline
/// renders (16384 × 16384). Checked from the header, before decoding.
pub const MAX_PNG_PIXELS: u64 = 1 << 28;

/// The most triangles a scene may have, its primitives' tessellations and
/// its meshes together: 2²⁵ (33,554,432), so two 16M-triangle meshes fit.
pub const MAX_TRIANGLES: u64 = 1 << 25;

/// The most triangles one built-in primitive may be tessellated into:
/// 2²⁴ (16,777,216; a sphere of 4096 segments × 2049 rings).
pub const MAX_PRIMITIVE_TRIANGLES: u64 = 1 << 24;

/// The most `[[objects]]` entries, and objects (an OBJ file's parts each
/// count as one), a scene may have.
pub const MAX_OBJECTS: usize = 1 << 16;

/// The most materials a scene may have (its own and its OBJ files').
pub const MAX_MATERIALS: usize = 1 << 16;

/// The most `[[lights]]` a scene may have.
pub const MAX_LIGHTS: usize = 1024;

/// Reads the whole file at `path`, failing with an [`Error::Input`]
/// naming the file when it holds more than `bound` bytes (`what` names the
/// kind of file in the message). An unreadable file is [`Error::Io`].
pub(crate) fn read_bounded(path: &Path, bound: u64, what: &str) -> Result<Vec<u8>> {
    let io = |source: std::io::Error| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let bad = |message: String| Error::input(Location::file(path), message);
    let limit = format!("the {bound} bytes {what} may have");
    let file = std::fs::File::open(path).map_err(io)?;
    let meta = file.metadata().map_err(io)?;
    if meta.is_dir() {
        return Err(Error::input(
            Location::file(path),
            "is a folder, not a file",
        ));
    }
    let known = meta.is_file().then(|| meta.len());
    if let Some(len) = known.filter(|&len| len > bound) {
        return Err(bad(format!("the file has {len} bytes, more than {limit}")));
    }
    let mut bytes = Vec::new();
    let reserve = usize::try_from(known.unwrap_or(0)).unwrap_or(usize::MAX);
    bytes
        .try_reserve_exact(reserve)
        .map_err(|_| bad(format!("cannot allocate memory for its {reserve} bytes")))?;
    // `read_to_end` grows the buffer with `try_reserve` (an out-of-memory
    // error, not an abort); the `take` ends an endless stream.
    file.take(bound.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > bound {
        return Err(bad(format!("holds more than {limit} (an endless stream?)")));
    }
    Ok(bytes)
}

/// Reserves room for `n` more items in `v`, or fails with `message`
/// naming `path`: for buffers sized from input (a decoded image), so that
/// an allocation the machine cannot make is an error.
pub(crate) fn try_reserve<T>(v: &mut Vec<T>, n: usize, path: &Path, what: &str) -> Result<()> {
    v.try_reserve_exact(n).map_err(|_| {
        Error::input(
            Location::file(path),
            format!("cannot allocate memory for {what}"),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("scanline-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[test]
    fn a_file_within_the_bound_is_read_whole() {
        let p = temp("small.txt");
        std::fs::write(&p, b"0123456789").unwrap();
        assert_eq!(read_bounded(&p, 10, "a test file").unwrap(), b"0123456789");
        let e = read_bounded(&p, 9, "a test file").unwrap_err();
        assert!(e.is_input());
        let m = e.to_string();
        assert!(
            m.contains("10 bytes") && m.contains("9 bytes a test file"),
            "{m}"
        );
    }

    #[cfg(unix)]
    #[test]
    fn an_endless_device_stops_at_the_bound() {
        // /dev/zero never ends: before the bound, `fs::read` grew its
        // buffer until the allocation aborted the process.
        let e = read_bounded(Path::new("/dev/zero"), 1 << 20, "a scene file").unwrap_err();
        let m = e.to_string();
        assert!(e.is_input() && m.starts_with("/dev/zero: "), "{m}");
        assert!(m.contains("endless"), "{m}");
    }

    #[test]
    fn folders_and_missing_files_are_errors() {
        let dir = temp("x").parent().unwrap().to_path_buf();
        assert!(read_bounded(&dir, 100, "x")
            .unwrap_err()
            .to_string()
            .contains("folder"));
        let missing = read_bounded(&temp("missing"), 100, "x").unwrap_err();
        assert!(matches!(missing, Error::Io { .. }));
    }

    #[test]
    fn an_impossible_reservation_is_an_error() {
        let mut v: Vec<u64> = Vec::new();
        let e = try_reserve(&mut v, usize::MAX / 4, Path::new("big.png"), "the pixels");
        assert!(e
            .unwrap_err()
            .to_string()
            .starts_with("big.png: cannot allocate"));
    }

    #[test]
    fn the_bounds_hold_a_16m_triangle_obj() {
        // A 16,777,216-triangle mesh of 8,388,610 vertices written with
        // normals: "v x y z" and "vn x y z" lines of about 30 bytes with six
        // decimals, faces "f a//a b//b c//c" with 7-digit indices (52
        // bytes): about 1.38 GB, within the OBJ bound, and the triangles
        // within the scene's bound.
        let (tris, verts) = (16_777_216u64, 8_388_610u64);
        let bytes = verts * 2 * 30 + tris * 52;
        assert!(bytes < MAX_OBJ_BYTES, "{bytes}");
        assert!(tris <= MAX_TRIANGLES && tris <= MAX_PRIMITIVE_TRIANGLES);
    }
}
