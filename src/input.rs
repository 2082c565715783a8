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

/// What a file must hold, checked as it is read, so that a device such as
/// `/dev/zero` fails at its first bytes rather than at the bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Content {
    /// Text (a scene, an OBJ, an MTL library): no NUL byte.
    Text,
    /// Bytes starting with a signature (a PNG's), else the message (an
    /// empty signature takes anything).
    #[cfg_attr(not(feature = "png"), allow(dead_code))]
    Signed(&'static [u8], &'static str),
}

/// Reads the whole file at `path`, failing with an [`Error::Input`]
/// naming the file when it holds more than `bound` bytes (`what` names the
/// kind of file in the message), or, for [`Content::Text`], a NUL byte.
/// An unreadable file is [`Error::Io`].
pub(crate) fn read_bounded(
    path: &Path,
    bound: u64,
    what: &str,
    content: Content,
) -> Result<Vec<u8>> {
    let io = |source: std::io::Error| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let bad = |message: String| Error::input(Location::file(path), message);
    let limit = format!("the {bound} bytes {what} may have");
    let file = std::fs::File::open(path).map_err(io)?;
    let meta = file.metadata().map_err(io)?;
    if meta.is_dir() {
        return Err(bad("is a folder, not a file".into()));
    }
    let known = meta.is_file().then_some(meta.len());
    if let Some(len) = known.filter(|&len| len > bound) {
        return Err(bad(format!("the file has {len} bytes, more than {limit}")));
    }
    let no_memory = |n: usize| bad(format!("cannot allocate memory for its {n} bytes"));
    let mut bytes = Vec::new();
    let reserve = usize::try_from(known.unwrap_or(0)).unwrap_or(usize::MAX);
    bytes
        .try_reserve_exact(reserve)
        .map_err(|_| no_memory(reserve))?;
    // In chunks, growing the buffer fallibly; the `take` ends an endless
    // stream one byte past the bound.
    let mut reader = file.take(bound.saturating_add(1));
    let mut chunk = vec![0u8; 1 << 16];
    loop {
        let n = match reader.read(&mut chunk) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(io(e)),
        };
        match content {
            Content::Text => {
                if let Some(i) = chunk[..n].iter().position(|&b| b == 0) {
                    let at = bytes.len() + i;
                    return Err(bad(format!("not a text file (a NUL byte at offset {at})")));
                }
            }
            Content::Signed(magic, message) => {
                let (have, new) = (bytes.len().min(magic.len()), &chunk[..n]);
                let want = &magic[have..];
                let k = want.len().min(new.len());
                if new[..k] != want[..k] {
                    return Err(bad(message.to_owned()));
                }
            }
        }
        bytes
            .try_reserve(n)
            .map_err(|_| no_memory(bytes.len() + n))?;
        bytes.extend_from_slice(&chunk[..n]);
    }
    if bytes.len() as u64 > bound {
        return Err(bad(format!("holds more than {limit} (an endless stream?)")));
    }
    Ok(bytes)
}

/// The checks of [`read_bounded`] on bytes already in memory (a
/// [`crate::scene::MemoryFiles`] file): at most `bound` bytes, and the
/// `content` rule.
pub(crate) fn check_bytes(
    path: &Path,
    bytes: &[u8],
    bound: u64,
    what: &str,
    content: Content,
) -> Result<()> {
    let bad = |message: String| Err(Error::input(Location::file(path), message));
    let len = bytes.len() as u64;
    if len > bound {
        return bad(format!(
            "the file has {len} bytes, more than the {bound} bytes {what} may have"
        ));
    }
    match content {
        Content::Text => match bytes.iter().position(|&b| b == 0) {
            Some(at) => bad(format!("not a text file (a NUL byte at offset {at})")),
            None => Ok(()),
        },
        Content::Signed(magic, message) => {
            let k = magic.len().min(bytes.len());
            if bytes[..k] == magic[..k] {
                Ok(())
            } else {
                bad(message.to_owned())
            }
        }
    }
}

/// Reserves room for `n` more items in `v`, or fails with `message`
/// naming `path`: for buffers sized from input (a decoded image), so that
/// an allocation the machine cannot make is an error.
#[cfg_attr(not(feature = "png"), allow(dead_code))]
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
        let read = |bound| read_bounded(&p, bound, "a test file", Content::Text);
        assert_eq!(read(10).unwrap(), b"0123456789");
        let e = read(9).unwrap_err();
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
        let zero = Path::new("/dev/zero");
        let e = read_bounded(zero, 1 << 20, "a PNG file", Content::Signed(b"", "")).unwrap_err();
        let m = e.to_string();
        assert!(e.is_input() && m.starts_with("/dev/zero: "), "{m}");
        assert!(m.contains("endless"), "{m}");
        // As text, at its first byte.
        let e = read_bounded(zero, 1 << 30, "a scene file", Content::Text).unwrap_err();
        assert!(e.to_string().ends_with("(a NUL byte at offset 0)"), "{e}");
    }

    #[test]
    fn a_signature_is_checked_as_it_arrives() {
        let p = temp("signed.bin");
        let png = Content::Signed(b"\x89PNG", "not a PNG file");
        std::fs::write(&p, b"\x89PNG and more").unwrap();
        assert!(read_bounded(&p, 100, "x", png).is_ok());
        std::fs::write(&p, b"\x89PN").unwrap();
        assert!(
            read_bounded(&p, 100, "x", png).is_ok(),
            "short: left to the decoder"
        );
        std::fs::write(&p, b"GIF89a").unwrap();
        let e = read_bounded(&p, 100, "x", png).unwrap_err();
        assert!(e.to_string().ends_with(": not a PNG file"), "{e}");
        #[cfg(unix)]
        {
            let e = read_bounded(Path::new("/dev/zero"), 1 << 30, "x", png).unwrap_err();
            assert_eq!(e.to_string(), "/dev/zero: not a PNG file");
        }
    }

    #[test]
    fn a_nul_byte_ends_a_text_file() {
        let p = temp("nul.txt");
        let mut data = vec![b'x'; 70_000];
        data[69_999] = 0;
        std::fs::write(&p, &data).unwrap();
        let e = read_bounded(&p, 1 << 20, "x", Content::Text).unwrap_err();
        assert!(e.to_string().contains("offset 69999"), "{e}");
        assert_eq!(
            read_bounded(&p, 1 << 20, "x", Content::Signed(b"", "")).unwrap(),
            data
        );
    }

    #[test]
    fn folders_and_missing_files_are_errors() {
        let dir = temp("x").parent().unwrap().to_path_buf();
        assert!(read_bounded(&dir, 100, "x", Content::Text)
            .unwrap_err()
            .to_string()
            .contains("folder"));
        let missing = read_bounded(&temp("missing"), 100, "x", Content::Text).unwrap_err();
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
        assert!(tris <= MAX_PRIMITIVE_TRIANGLES && 2 * tris <= MAX_TRIANGLES);
    }
}
