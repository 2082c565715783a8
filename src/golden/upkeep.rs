//! Suite upkeep: golden images that no scene produces any more.
//!
//! An orphan is a `*.png` file directly in the golden folder whose file
//! stem is not the stem of any scene (a scene `a.toml` produces `a.png`).
//! Listing is sorted by file name; pruning removes exactly the files
//! listed. What it does not do: look into subfolders, or at other files.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// The orphans among the PNGs directly in `golden_dir`, sorted; none if
/// the folder does not exist.
pub fn orphans(golden_dir: &Path, produced: &[String]) -> Result<Vec<PathBuf>> {
    if !golden_dir.is_dir() {
        return Ok(Vec::new());
    }
    let entries = std::fs::read_dir(golden_dir).map_err(|source| Error::Io {
        path: golden_dir.to_path_buf(),
        source,
    })?;
    let mut out: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == "png"))
        .filter(|p| {
            p.file_stem()
                .map(|s| s.to_string_lossy())
                .is_some_and(|s| !produced.iter().any(|n| *n == s))
        })
        .collect();
    out.sort();
    Ok(out)
}

/// Removes the files.
pub fn prune(files: &[PathBuf]) -> Result<()> {
    for f in files {
        std::fs::remove_file(f).map_err(|source| Error::Io {
            path: f.clone(),
            source,
        })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orphans_are_unproduced_pngs() {
        let dir = std::env::temp_dir().join(format!("scanline-upkeep-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        for f in [
            "a.png",
            "old.png",
            "b.png",
            "notes.txt",
            "sub/c.png",
            "zz.png",
        ] {
            std::fs::write(dir.join(f), b"x").unwrap();
        }
        let produced = vec!["a".to_string(), "b".to_string()];
        let found = orphans(&dir, &produced).unwrap();
        assert_eq!(found, vec![dir.join("old.png"), dir.join("zz.png")]);
        prune(&found).unwrap();
        assert!(orphans(&dir, &produced).unwrap().is_empty());
        assert!(dir.join("a.png").exists() && dir.join("notes.txt").exists());
        assert!(prune(&found).is_err(), "already gone");
        assert!(orphans(&dir.join("none"), &produced).unwrap().is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
