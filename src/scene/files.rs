//! Where the files a scene names (OBJ meshes, their MTL libraries, terrain
//! CSVs) are read from: the disk ([`Disk`], what [`Scene::from_file`]
//! uses) or memory ([`MemoryFiles`], for a host without a filesystem such
//! as a browser page).
//!
//! The scene parser and the OBJ loader read every referenced file through
//! one [`FileSource`], so the same checks and the same located errors apply
//! wherever the bytes come from. What it does not do: parse anything, or
//! read the scene file itself (its text is given to
//! [`Scene::from_toml_str_with`]).
//!
//! [`Scene::from_file`]: super::Scene::from_file
//! [`Scene::from_toml_str_with`]: super::Scene::from_toml_str_with

use std::collections::BTreeMap;
use std::io;
use std::path::{Component, Path, PathBuf};

/// A source of the files a scene references, by path (the scene's
/// `base_dir` joined with the relative path the scene or OBJ file gives).
pub trait FileSource {
    /// The file's bytes; an error (`NotFound` for a missing file) otherwise.
    fn read(&self, path: &Path) -> io::Result<Vec<u8>>;

    /// Whether a file exists at `path` (used to split an MTL `mtllib` line
    /// into several file names).
    fn exists(&self, path: &Path) -> bool {
        self.read(path).is_ok()
    }

    /// Whether this is the filesystem, whose files are read through the
    /// crate's bounded reader (sizes checked before reading, endless
    /// devices cut at the bound); other sources' bytes are checked after
    /// [`FileSource::read`] by the same rules.
    fn is_disk(&self) -> bool {
        false
    }
}

/// Reads `path` from `files` within `bound` bytes holding `content`
/// (`what` names the kind of file in the message), by the rules of
/// [`crate::input`] whatever the source.
pub(crate) fn read_within(
    files: &dyn FileSource,
    path: &Path,
    bound: u64,
    what: &str,
    content: crate::input::Content,
) -> crate::Result<Vec<u8>> {
    if files.is_disk() {
        return crate::input::read_bounded(path, bound, what, content);
    }
    let bytes = files.read(path).map_err(|source| crate::Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    crate::input::check_bytes(path, &bytes, bound, what, content)?;
    Ok(bytes)
}

/// The filesystem.
#[derive(Debug, Clone, Copy, Default)]
pub struct Disk;

impl FileSource for Disk {
    fn read(&self, path: &Path) -> io::Result<Vec<u8>> {
        std::fs::read(path)
    }

    fn exists(&self, path: &Path) -> bool {
        path.exists()
    }

    fn is_disk(&self) -> bool {
        true
    }
}

/// Files held in memory by path. Paths are compared after lexical
/// normalisation ([`normalize`]: `.` dropped, `dir/..` removed), so
/// `scenes/../models/a.obj` finds a file added as `models/a.obj`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct MemoryFiles {
    files: BTreeMap<PathBuf, Vec<u8>>,
}

impl MemoryFiles {
    /// No files.
    #[must_use]
    pub fn new() -> MemoryFiles {
        MemoryFiles::default()
    }

    /// Adds (or replaces) the file at `path`.
    pub fn insert(&mut self, path: impl AsRef<Path>, bytes: impl Into<Vec<u8>>) {
        self.files.insert(normalize(path.as_ref()), bytes.into());
    }

    /// The number of files.
    #[must_use]
    pub fn len(&self) -> usize {
        self.files.len()
    }

    /// Whether there are no files.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.files.is_empty()
    }
}

impl FileSource for MemoryFiles {
    fn read(&self, path: &Path) -> io::Result<Vec<u8>> {
        self.files
            .get(&normalize(path))
            .cloned()
            .ok_or_else(|| io::Error::new(io::ErrorKind::NotFound, "no such file"))
    }

    fn exists(&self, path: &Path) -> bool {
        self.files.contains_key(&normalize(path))
    }
}

/// `path` with `.` components dropped and each `name/..` pair removed,
/// lexically (no filesystem access; a leading `..` is kept).
#[must_use]
pub fn normalize(path: &Path) -> PathBuf {
    let mut out: Vec<Component<'_>> = Vec::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => match out.last() {
                Some(Component::Normal(_)) => {
                    out.pop();
                }
                Some(Component::RootDir | Component::Prefix(_)) => {}
                _ => out.push(c),
            },
            _ => out.push(c),
        }
    }
    out.iter().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalize_drops_dots_and_parent_pairs() {
        let n = |s: &str| normalize(Path::new(s));
        assert_eq!(n("scenes/../models/a.obj"), PathBuf::from("models/a.obj"));
        assert_eq!(n("./a/./b/../c"), PathBuf::from("a/c"));
        assert_eq!(n("../x"), PathBuf::from("../x"));
        assert_eq!(n("a/../../x"), PathBuf::from("../x"));
        assert_eq!(n("/../x"), PathBuf::from("/x"));
    }

    #[test]
    fn memory_files_find_by_normalised_path() {
        let mut files = MemoryFiles::new();
        assert!(files.is_empty());
        files.insert("examples/models/a.obj", "v 0 0 0\n");
        assert_eq!(files.len(), 1);
        let p = Path::new("examples/scenes/../models/a.obj");
        assert!(files.exists(p));
        assert_eq!(files.read(p).unwrap(), b"v 0 0 0\n");
        let missing = files.read(Path::new("examples/models/b.obj")).unwrap_err();
        assert_eq!(missing.kind(), io::ErrorKind::NotFound);
        assert!(!files.exists(Path::new("examples/models")));
    }

    /// Memory files are held to the bounds and content rules of the disk.
    #[test]
    fn memory_files_are_checked_like_the_disk() {
        use crate::input::Content;
        let mut files = MemoryFiles::new();
        files.insert("a.obj", "v 0 0 0\0\n");
        files.insert("b.obj", "v 0 0 0\n");
        let read =
            |p: &str, bound| read_within(&files, Path::new(p), bound, "an OBJ file", Content::Text);
        let e = read("a.obj", 100).unwrap_err().to_string();
        assert_eq!(e, "a.obj: not a text file (a NUL byte at offset 7)");
        let e = read("b.obj", 4).unwrap_err().to_string();
        assert_eq!(
            e,
            "b.obj: the file has 8 bytes, more than the 4 bytes an OBJ file may have"
        );
        assert_eq!(read("b.obj", 8).unwrap(), b"v 0 0 0\n");
        assert!(matches!(read("c.obj", 8), Err(crate::Error::Io { .. })));
    }

    /// Every example scene read with its models and CSVs from memory is
    /// the scene read from disk, and a missing model is the same located
    /// error either way.
    #[test]
    fn example_scenes_from_memory_equal_the_disk() {
        use crate::Scene;
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut files = MemoryFiles::new();
        let mut scenes = Vec::new();
        for dir in ["examples/models", "examples/scenes"] {
            for entry in std::fs::read_dir(root.join(dir)).unwrap() {
                let path = entry.unwrap().path();
                let name = Path::new(dir).join(path.file_name().unwrap());
                if path.extension().is_some_and(|e| e == "toml") {
                    scenes.push(name);
                } else {
                    files.insert(&name, std::fs::read(&path).unwrap());
                }
            }
        }
        scenes.sort();
        assert!(scenes.len() > 10 && files.len() > 5);
        let mut meshes = 0;
        for name in &scenes {
            let text = std::fs::read_to_string(root.join(name)).unwrap();
            let base = name.parent().unwrap();
            let from_memory = Scene::from_toml_str_with(&text, base, Some(name), &files);
            let from_disk = Scene::from_file(root.join(name));
            let (m, d) = (from_memory.unwrap(), from_disk.unwrap());
            meshes += m
                .objects
                .iter()
                .filter(|o| matches!(o.shape, crate::Shape::Mesh(_)))
                .count();
            assert_eq!(m, d, "{}", name.display());
        }
        assert!(meshes > 0, "some example scene loads an OBJ");
        let text = "[image]\nwidth = 4\nheight = 4\n[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\nfov_y = 40\n\
                    [[objects]]\nmesh = \"../models/none.obj\"\n";
        let base = Path::new("examples/scenes");
        let e = Scene::from_toml_str_with(text, base, Some(Path::new("s.toml")), &files);
        let e = e.unwrap_err().to_string();
        assert!(e.starts_with("s.toml:"), "{e}");
        assert!(e.contains("none.obj"), "{e}");
    }
}
