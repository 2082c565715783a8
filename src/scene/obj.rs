//! Loading Wavefront OBJ meshes and their MTL materials (feature `obj`).
//!
//! [`load_obj`] reads an OBJ file, and the MTL libraries it names with
//! `mtllib`, into one [`ObjPart`] per object / group / material run, each a
//! triangle [`Mesh`] with vertex normals and an optional [`Material`].
//! Parsing, triangulation (polygons as fans) and vertex merging are done by
//! the `tobj` crate; this module wraps it so that every error is located by
//! file, line and keyword, and no input can make it panic:
//!
//! * Before `tobj` sees anything, the OBJ text and every MTL library are
//!   scanned line by line here: numbers must parse and be finite as `f32`,
//!   face indices (positive or negative/relative, in the `v`, `v/vt`,
//!   `v//vn` and `v/vt/vn` forms) must be in range, a face needs 3 vertices,
//!   `usemtl` must name a material defined by an earlier `mtllib` (when the
//!   file has any `mtllib`), and a referenced MTL file must exist and parse.
//! * `tobj` then gets a normalised copy: trailing `#` comments, texture
//!   coordinates, vertex colours, lines (`l`), points and unknown keywords
//!   are dropped (none is used), so vertices are merged by position and
//!   normal only and UV seams do not split smooth shading.
//! * After loading, positions and normals are checked again for non-finite
//!   values.
//!
//! Normals: a part whose face vertices all carry `vn` normals uses them,
//! normalised; otherwise its normals are computed with
//! [`Mesh::compute_normals`] (angle-weighted), discarding any partial ones.
//! A `vn` of zero length or with a non-finite component (`nan`, `inf`, a
//! number beyond `f32`) is repaired from the geometry: a vertex using it
//! gets the angle-weighted normal of every face around its position, and
//! [`ObjData::warnings`] says how many were replaced and where the first
//! was (a vertex whose faces are all degenerate keeps a zero normal, and
//! the shader uses the face normal there).
//! Materials map `Ka`, `Kd`, `Ks`, `Ns` onto [`Material`] (`Ns` absent: 1),
//! and transparency: `d` (dissolve, the opacity) gives k_t = 1 − d, `Tr`
//! (transparency) gives k_t = Tr when there is no `d` (a material with both
//! uses `d`), `Ni` (optical density) gives the index of refraction. `d` and
//! `Tr` must be in [0, 1]; `Ni` must be > 0 in a transparent material (an
//! opaque one never uses it, and exporters often write `Ni 0` there).
//! Textures and other MTL statements are ignored. This module does not
//! place, transform or tessellate anything.

use std::cell::Cell;
use std::collections::{BTreeMap, HashSet};
use std::fmt::Write as _;
use std::path::Path;

use glam::DVec3;

use super::{Material, Mesh};
use crate::error::{Error, Location, Result};

/// The contents of an OBJ file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ObjData {
    /// The parts, in file order; never empty when returned by [`load_obj`].
    pub parts: Vec<ObjPart>,
    /// What was repaired while loading, one line each, located at the
    /// file (normals of zero length or not finite).
    pub warnings: Vec<String>,
}

/// One part of an OBJ file: the faces of one object or group that share a
/// material (`tobj` starts a new part at each `o`, `g` and material change).
#[derive(Debug, Clone, PartialEq)]
pub struct ObjPart {
    /// The part's triangles, with one normal per vertex (unit or zero).
    pub mesh: Mesh,
    /// The part's MTL material, named `"<obj file stem>:<mtl name>"`, or
    /// `None` if the faces follow no `usemtl`.
    pub material: Option<Material>,
}

/// Loads an OBJ file and the MTL libraries it references.
///
/// Errors: [`Error::Io`] (with the path) if the OBJ file cannot be read;
/// [`Error::Input`] located at the OBJ or MTL file, line and keyword (`v`,
/// `vn`, `vt`, `f`, `mtllib`, `usemtl`, `Kd`, …) for anything invalid,
/// including a missing or broken MTL library, and an OBJ with no faces.
pub fn load_obj(path: &Path) -> Result<ObjData> {
    let bytes = crate::input::read_bounded(
        path,
        crate::input::MAX_OBJ_BYTES,
        "an OBJ file",
        crate::input::Content::Text,
    )?;
    let scan = scan_obj(path, &bytes)?;
    if scan.faces == 0 {
        return Err(Error::input(
            Location::file(path),
            "no triangles (the file has no faces)",
        ));
    }

    // `..Default::default()` stays: with tobj's `merging` or `reordering`
    // features (which another crate could enable) the struct has more fields.
    #[allow(clippy::needless_update)]
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let next_library = Cell::new(0usize);
    let load = tobj::load_obj_buf(&mut scan.text.as_bytes(), &options, |_| {
        let i = next_library.get();
        next_library.set(i + 1);
        match scan.libraries.get(i) {
            Some(text) => tobj::load_mtl_buf(&mut text.as_bytes()),
            None => Err(tobj::LoadError::GenericFailure),
        }
    });
    let (models, materials) =
        load.map_err(|e| Error::input(Location::file(path), format!("invalid OBJ: {e}")))?;
    let materials = materials.map_err(|e| {
        Error::input(
            Location::file(path).field("mtllib"),
            format!("invalid material library: {e}"),
        )
    })?;

    let stem = path
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let mut parts = Vec::new();
    let mut repaired_vertices = 0;
    for model in models {
        let m = model.mesh;
        if m.indices.is_empty() {
            continue;
        }
        let (mesh, repaired) = convert_mesh(path, &m)?;
        repaired_vertices += repaired;
        let material = m
            .material_id
            .and_then(|id| materials.get(id))
            .map(|mtl| convert_material(&stem, mtl));
        parts.push(ObjPart { mesh, material });
    }
    if parts.is_empty() {
        return Err(Error::input(
            Location::file(path),
            "no triangles (the file has no faces)",
        ));
    }
    let mut warnings = Vec::new();
    if let Some(line) = scan.bad_normal_line {
        warnings.push(format!(
            "{}:{line}: vn: {} normals of zero length or not finite (the first here); the {repaired_vertices} vertices using them get normals computed from the faces",
            path.display(),
            scan.bad_normals
        ));
    }
    Ok(ObjData { parts, warnings })
}

/// A `tobj` mesh as ours: finite positions, normals given (zero ones
/// repaired, their number returned) or computed.
fn convert_mesh(path: &Path, m: &tobj::Mesh) -> Result<(Mesh, usize)> {
    let vec3 = |c: &[f32]| DVec3::new(f64::from(c[0]), f64::from(c[1]), f64::from(c[2]));
    let positions: Vec<DVec3> = m.positions.chunks_exact(3).map(vec3).collect();
    if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
        let message = format!("vertex {} of a part is not finite", i + 1);
        return Err(Error::input(Location::file(path).field("v"), message));
    }
    if m.indices.len() % 3 != 0 {
        return Err(Error::Internal(format!(
            "tobj returned {} indices, not triangles",
            m.indices.len()
        )));
    }
    let triangles = m
        .indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    let mut mesh = Mesh {
        positions,
        normals: Vec::new(),
        triangles,
    };
    if !m.normals.is_empty() && m.normals.len() == m.positions.len() {
        let given: Vec<DVec3> = m.normals.chunks_exact(3).map(vec3).collect();
        if let Some(i) = given.iter().position(|n| !n.is_finite()) {
            let message = format!("normal of vertex {} of a part is not finite", i + 1);
            return Err(Error::input(Location::file(path).field("vn"), message));
        }
        mesh.normals = given.into_iter().map(DVec3::normalize_or_zero).collect();
    } else {
        mesh.compute_normals();
    }
    let repaired = repair_normals(&mut mesh);
    mesh.validate()
        .map_err(|e| Error::Internal(format!("mesh loaded from {}: {e}", path.display())))?;
    Ok((mesh, repaired))
}

/// Gives every vertex with a zero normal the angle-weighted normal of all
/// the faces around its position (vertices at bit-identical positions
/// merged, so that a vertex split off by its bad `vn` still sees its
/// neighbours' faces); returns how many vertices had a zero normal.
fn repair_normals(mesh: &mut Mesh) -> usize {
    let bad: Vec<usize> = (0..mesh.normals.len())
        .filter(|&i| mesh.normals[i] == DVec3::ZERO)
        .collect();
    if bad.is_empty() {
        return 0;
    }
    let mut index: BTreeMap<[u64; 3], u32> = BTreeMap::new();
    let mut unique = Vec::new();
    let remap: Vec<u32> = mesh
        .positions
        .iter()
        .map(|p| {
            let key = p.to_array().map(f64::to_bits);
            *index.entry(key).or_insert_with(|| {
                unique.push(*p);
                (unique.len() - 1) as u32
            })
        })
        .collect();
    let triangles = mesh
        .triangles
        .iter()
        .map(|t| t.map(|i| remap.get(i as usize).copied().unwrap_or(0)))
        .collect();
    let merged = Mesh::with_computed_normals(unique, triangles);
    for &i in &bad {
        mesh.normals[i] = merged.normals[remap[i] as usize];
    }
    bad.len()
}

/// An MTL material as ours, named `"<stem>:<name>"`.
fn convert_material(stem: &str, mtl: &tobj::Material) -> Material {
    let rgb = |c: Option<[f32; 3]>| {
        c.map_or(DVec3::ZERO, |[r, g, b]| {
            DVec3::new(r.into(), g.into(), b.into())
        })
    };
    let mut m = Material::new(format!("{stem}:{}", mtl.name));
    m.ka = rgb(mtl.ambient);
    m.kd = rgb(mtl.diffuse);
    m.ks = rgb(mtl.specular);
    m.shininess = mtl.shininess.map_or(1.0, f64::from);
    // Checked by `scan_mtl`: d and Tr in [0, 1], Ni > 0 where transparent.
    let tr = mtl
        .unknown_param
        .get("Tr")
        .and_then(|v| v.split_whitespace().next())
        .and_then(|w| w.parse::<f32>().ok());
    m.kt = match (mtl.dissolve, tr) {
        (Some(d), _) => 1.0 - f64::from(d),
        (None, Some(tr)) => f64::from(tr),
        (None, None) => 0.0,
    };
    if let Some(ni) = mtl.optical_density.filter(|n| *n > 0.0) {
        m.ior = f64::from(ni);
    }
    m
}

/// The result of scanning an OBJ file.
struct ObjScan {
    /// The normalised text handed to `tobj`.
    text: String,
    /// The contents of each `mtllib` line's libraries, in file order (one
    /// entry per `mtllib` line, several files concatenated).
    libraries: Vec<String>,
    /// The number of faces.
    faces: usize,
    /// The `vn` statements of zero length or with a non-finite component
    /// (handed to `tobj` as `vn 0 0 0`, repaired after loading).
    bad_normals: usize,
    /// The line of the first of them.
    bad_normal_line: Option<usize>,
}

/// The lines of a file, 1-based, without `\n` / `\r\n`, as UTF-8.
fn lines<'a>(
    path: &'a Path,
    bytes: &'a [u8],
) -> impl Iterator<Item = Result<(usize, &'a str)>> + 'a {
    let bytes = bytes.strip_suffix(b"\n").unwrap_or(bytes);
    bytes
        .split(|&b| b == b'\n')
        .enumerate()
        .map(move |(i, line)| {
            let line = line.strip_suffix(b"\r").unwrap_or(line);
            std::str::from_utf8(line)
                .map(|s| (i + 1, s))
                .map_err(|_| Error::input(Location::file(path).at_line(i + 1), "not valid UTF-8"))
        })
}

/// `(keyword, rest)` of a trimmed line, or `None` for a blank line.
fn split_keyword(line: &str) -> Option<(&str, &str)> {
    let line = line.trim();
    if line.is_empty() {
        return None;
    }
    Some(match line.find(char::is_whitespace) {
        Some(i) => (&line[..i], line[i..].trim()),
        None => (line, ""),
    })
}

/// A number of an OBJ/MTL statement: parses and is finite as an `f32`.
fn finite_f32(word: &str, what: &str) -> std::result::Result<f32, String> {
    match word.parse::<f32>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("{what} {word:?} is not finite")),
        Err(_) => Err(format!("{what} {word:?} is not a number")),
    }
}

/// Checks the OBJ text line by line and builds the normalised copy for
/// `tobj` (see the module documentation).
fn scan_obj(path: &Path, bytes: &[u8]) -> Result<ObjScan> {
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut scan = ObjScan {
        text: String::with_capacity(bytes.len()),
        libraries: Vec::new(),
        faces: 0,
        bad_normals: 0,
        bad_normal_line: None,
    };
    let (mut n_v, mut n_vt, mut n_vn) = (0usize, 0usize, 0usize);
    let mut material_names: HashSet<String> = HashSet::new();
    // The first `usemtl` before any `mtllib`: an error if one follows.
    let mut early_usemtl: Option<Error> = None;
    for line in lines(path, bytes) {
        let (number, line) = line?;
        let Some((keyword, rest)) = split_keyword(line) else {
            continue;
        };
        let err = |message: String| {
            Error::input(Location::file(path).at_line(number).field(keyword), message)
        };
        // Statements with numbers may end in a `#` comment.
        let data = rest.split('#').next().unwrap_or("");
        let words: Vec<&str> = data.split_whitespace().collect();
        match keyword {
            "v" => {
                let xyz = check_vertex(&words).map_err(err)?;
                n_v += 1;
                let _ = writeln!(scan.text, "v {} {} {}", xyz[0], xyz[1], xyz[2]);
            }
            "vt" => {
                if words.is_empty() {
                    return Err(err("expected 1 to 3 texture coordinates".into()));
                }
                for w in &words {
                    finite_f32(w, "texture coordinate").map_err(err)?;
                }
                n_vt += 1;
            }
            "vn" => {
                if words.len() != 3 {
                    return Err(err(format!(
                        "expected 3 normal components, got {}",
                        words.len()
                    )));
                }
                let mut n = [0f32; 3];
                for (c, w) in n.iter_mut().zip(&words) {
                    *c = w
                        .parse::<f32>()
                        .map_err(|_| err(format!("normal component {w:?} is not a number")))?;
                }
                n_vn += 1;
                if n.iter().all(|c| c.is_finite()) && n.iter().any(|&c| c != 0.0) {
                    let _ = writeln!(scan.text, "vn {} {} {}", words[0], words[1], words[2]);
                } else {
                    scan.bad_normals += 1;
                    scan.bad_normal_line.get_or_insert(number);
                    scan.text.push_str("vn 0 0 0\n");
                }
            }
            "f" => {
                if words.len() < 3 {
                    return Err(err(format!(
                        "a face needs at least 3 vertices, got {}",
                        words.len()
                    )));
                }
                scan.text.push('f');
                for w in &words {
                    let (v, vn) = check_face_vertex(w, [n_v, n_vt, n_vn]).map_err(err)?;
                    let _ = match vn {
                        Some(vn) => write!(scan.text, " {v}//{vn}"),
                        None => write!(scan.text, " {v}"),
                    };
                }
                scan.text.push('\n');
                scan.faces += 1;
            }
            "o" | "g" => {
                let _ = writeln!(scan.text, "{keyword} {rest}");
            }
            "mtllib" => {
                let text = read_libraries(path, dir, rest, number, &mut material_names)?;
                scan.libraries.push(text);
                scan.text.push_str("mtllib library\n");
            }
            "usemtl" => {
                if rest.is_empty() {
                    return Err(err("expected a material name".into()));
                }
                if !material_names.contains(rest) {
                    let e = err(format!(
                        "material {rest:?} is not defined by an earlier mtllib"
                    ));
                    if !scan.libraries.is_empty() {
                        return Err(e);
                    }
                    early_usemtl.get_or_insert(e);
                }
                let _ = writeln!(scan.text, "usemtl {rest}");
            }
            // Comments, `vp`, `l`, `p`, `s`, curves and the like: not used.
            _ => {}
        }
    }
    match early_usemtl {
        Some(e) if !scan.libraries.is_empty() => Err(e),
        _ => Ok(scan),
    }
}

/// Checks a `v` statement's numbers (`x y z`, `x y z w` or `x y z r g b`)
/// and returns `x y z` as written (divided by `w` if given).
fn check_vertex(words: &[&str]) -> std::result::Result<[f32; 3], String> {
    if !matches!(words.len(), 3 | 4 | 6) {
        let message = "expected 3 coordinates, optionally followed by w or by 3 colour components";
        return Err(format!("{message}, got {} numbers", words.len()));
    }
    let mut xyz = [0f32; 3];
    for (c, w) in xyz.iter_mut().zip(words) {
        *c = finite_f32(w, "vertex coordinate")?;
    }
    if let [_, _, _, w] = words {
        let w = finite_f32(w, "vertex weight")?;
        if w == 0.0 {
            return Err("vertex weight w is 0".into());
        }
        for c in &mut xyz {
            *c /= w;
            if !c.is_finite() {
                return Err("vertex coordinate divided by w is not finite".into());
            }
        }
    }
    if let [_, _, _, colour @ ..] = words {
        if colour.len() == 3 {
            for w in colour {
                finite_f32(w, "vertex colour component")?;
            }
        }
    }
    Ok(xyz)
}

/// Checks one face vertex (`v`, `v/vt`, `v//vn` or `v/vt/vn`) against the
/// numbers of positions, texture coordinates and normals defined so far, and
/// returns its absolute 1-based position and normal indices.
fn check_face_vertex(
    word: &str,
    counts: [usize; 3],
) -> std::result::Result<(usize, Option<usize>), String> {
    const WHAT: [(&str, &str); 3] = [
        ("face index", "vertices"),
        ("face texture coordinate index", "texture coordinates"),
        ("face normal index", "normals"),
    ];
    let parts: Vec<&str> = word.split('/').collect();
    if parts.len() > 3 || parts[0].is_empty() {
        return Err(format!(
            "face vertex {word:?} is not of the form v, v/vt, v//vn or v/vt/vn"
        ));
    }
    let mut resolved = [None; 3];
    for (k, part) in parts.iter().enumerate() {
        if part.is_empty() {
            continue;
        }
        let (what, plural) = WHAT[k];
        let n = counts[k];
        let index: i64 = part
            .parse()
            .map_err(|_| format!("{what} {part:?} is not an integer"))?;
        let absolute = if index > 0 {
            usize::try_from(index).ok().filter(|&i| i <= n)
        } else if index < 0 {
            usize::try_from(index.unsigned_abs())
                .ok()
                .filter(|&back| back <= n)
                .map(|back| n - back + 1)
        } else {
            return Err(format!("{what} 0 is invalid (indices start at 1)"));
        };
        let Some(absolute) = absolute else {
            return Err(format!("{what} {index} out of range ({n} {plural})"));
        };
        resolved[k] = Some(absolute);
    }
    let v = resolved[0].ok_or_else(|| format!("face vertex {word:?} has no position index"))?;
    Ok((v, resolved[2]))
}

/// Reads and checks the MTL file(s) of an `mtllib` statement; adds their
/// material names to `names` and returns their concatenated text.
///
/// The rest of the line is one file name (names may contain spaces), unless
/// no such file exists and its words all name existing files.
fn read_libraries(
    obj: &Path,
    dir: &Path,
    rest: &str,
    line: usize,
    names: &mut HashSet<String>,
) -> Result<String> {
    let at = || Location::file(obj).at_line(line).field("mtllib");
    if rest.is_empty() {
        return Err(Error::input(at(), "expected a material library file name"));
    }
    let words: Vec<&str> = rest.split_whitespace().collect();
    let files = if words.len() > 1
        && !dir.join(rest).exists()
        && words.iter().all(|w| dir.join(w).exists())
    {
        words
    } else {
        vec![rest]
    };
    let mut text = String::new();
    for file in files {
        let mtl = dir.join(file);
        let bytes = crate::input::read_bounded(
            &mtl,
            crate::input::MAX_OBJ_BYTES,
            "an MTL file",
            crate::input::Content::Text,
        )
        .map_err(|e| {
            let e = match e {
                Error::Io { source, .. } => source.to_string(),
                Error::Input { message, .. } => message,
                other => other.to_string(),
            };
            Error::input(
                at(),
                format!("cannot read material library {}: {e}", mtl.display()),
            )
        })?;
        scan_mtl(&mtl, &bytes, names)?;
        // Checked as UTF-8 by `scan_mtl`.
        text.push_str(&String::from_utf8_lossy(&bytes));
        text.push('\n');
    }
    Ok(text)
}

/// Checks an MTL file line by line so that `tobj` will accept it (and
/// cannot panic on it), and collects its material names.
fn scan_mtl(path: &Path, bytes: &[u8], names: &mut HashSet<String>) -> Result<()> {
    let mut current = MtlTransparency::default();
    for line in lines(path, bytes) {
        let (number, line) = line?;
        let Some((keyword, rest)) = split_keyword(line) else {
            continue;
        };
        let err = |message: String| {
            Error::input(Location::file(path).at_line(number).field(keyword), message)
        };
        let words: Vec<&str> = rest.split_whitespace().collect();
        match keyword {
            "newmtl" => {
                if rest.is_empty() {
                    return Err(err("expected a material name".into()));
                }
                std::mem::take(&mut current).check(path)?;
                names.insert(rest.to_owned());
            }
            "d" | "Tr" => {
                let Some(w) = words.first() else {
                    return Err(err("expected a number".into()));
                };
                let v = finite_f32(w, "value").map_err(err)?;
                if !(0.0..=1.0).contains(&v) {
                    let what = if keyword == "d" {
                        "dissolve"
                    } else {
                        "transparency"
                    };
                    return Err(err(format!("{what} {w:?} is not in [0, 1]")));
                }
                if keyword == "d" {
                    current.dissolve = Some(v);
                } else {
                    current.tr = Some(v);
                }
            }
            "Ni" => {
                let Some(w) = words.first() else {
                    return Err(err("expected a number".into()));
                };
                current.ni = Some((number, finite_f32(w, "value").map_err(err)?));
            }
            "Ka" | "Kd" | "Ks" | "Ke" => {
                if words.len() < 3 {
                    return Err(err(format!(
                        "expected 3 colour components, got {}",
                        words.len()
                    )));
                }
                for w in &words[..3] {
                    let v = finite_f32(w, "colour component").map_err(err)?;
                    if v < 0.0 && keyword != "Ke" {
                        return Err(err(format!("colour component {w:?} is negative")));
                    }
                }
            }
            "Ns" => {
                let Some(w) = words.first() else {
                    return Err(err("expected a number".into()));
                };
                let v = finite_f32(w, "value").map_err(err)?;
                if keyword == "Ns" && v < 0.0 {
                    return Err(err(format!("shininess {w:?} is negative")));
                }
            }
            "illum" if words.first().and_then(|w| w.parse::<u8>().ok()).is_none() => {
                return Err(err("expected an illumination model number 0..=255".into()));
            }
            "map_Ka" | "map_Kd" | "map_Ks" | "map_Bump" | "map_bump" | "map_Ns" | "map_ns"
            | "map_NS" | "bump" | "map_d"
                if rest.is_empty() =>
            {
                return Err(err("expected a texture file name".into()));
            }
            _ => {}
        }
    }
    current.check(path)
}

/// The transparency statements of the MTL material being scanned.
#[derive(Default)]
struct MtlTransparency {
    dissolve: Option<f32>,
    tr: Option<f32>,
    /// Line and value of `Ni`.
    ni: Option<(usize, f32)>,
}

impl MtlTransparency {
    /// A transparent material (by `d`, or by `Tr` without `d`, as
    /// `convert_material` reads them) needs an index of refraction > 0.
    fn check(self, path: &Path) -> Result<()> {
        let transparent = match (self.dissolve, self.tr) {
            (Some(d), _) => d < 1.0,
            (None, Some(tr)) => tr > 0.0,
            (None, None) => false,
        };
        match self.ni {
            Some((line, ni)) if transparent && ni <= 0.0 => Err(Error::input(
                Location::file(path).at_line(line).field("Ni"),
                format!("index of refraction {ni} of a transparent material must be > 0"),
            )),
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;
    use std::sync::atomic::{AtomicUsize, Ordering};

    use super::*;

    /// A fresh directory under the system temp dir, removed on drop.
    struct TempDir(PathBuf);

    impl TempDir {
        fn new() -> Self {
            static NEXT: AtomicUsize = AtomicUsize::new(0);
            let n = NEXT.fetch_add(1, Ordering::Relaxed);
            let dir =
                std::env::temp_dir().join(format!("scanline-obj-test-{}-{n}", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            TempDir(dir)
        }

        fn write(&self, name: &str, text: &str) -> PathBuf {
            let p = self.0.join(name);
            std::fs::write(&p, text).unwrap();
            p
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    fn load(text: &str) -> Result<ObjData> {
        let dir = TempDir::new();
        load_obj(&dir.write("model.obj", text))
    }

    /// The location and message of an input error.
    fn input_error(r: Result<ObjData>) -> (Location, String) {
        match r {
            Err(Error::Input { location, message }) => (location, message),
            other => panic!("expected an input error, got {other:?}"),
        }
    }

    fn at(line: usize, field: &str) -> (Option<usize>, Option<String>) {
        (Some(line), Some(field.to_owned()))
    }

    const QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nf 1 4 3 2\n";

    #[test]
    fn quad() {
        let data = load(QUAD).unwrap();
        assert_eq!(data.parts.len(), 1);
        let part = &data.parts[0];
        assert_eq!(part.material, None);
        let m = &part.mesh;
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.triangles.len(), 2);
        assert_eq!(m.validate(), Ok(()));
        // Counter-clockwise seen from +Y: computed normals are +Y.
        for n in &m.normals {
            assert!((*n - DVec3::Y).length() < 1e-12, "{n}");
        }
    }

    #[test]
    fn comments_crlf_tabs_negative_indices_and_polygons() {
        let text = "# a pentagon\r\nv\t0 0 0 # origin\r\nv 1 0 0\r\nv 1 1 0\r\nv 0.5 1.5 0\r\nv 0 1 0\r\n\r\nf -5 -4 -3 -2 -1\r\n";
        let m = &load(text).unwrap().parts[0].mesh;
        assert_eq!(m.triangles.len(), 3);
        assert!(m.normals.iter().all(|n| (*n - DVec3::Z).length() < 1e-12));
    }

    #[test]
    fn weight_is_applied() {
        let m = &load("v 2 0 0 2\nv 0 4 0 2\nv 0 0 0\nf 3 1 2\n")
            .unwrap()
            .parts[0]
            .mesh;
        let mut xs: Vec<_> = m.positions.iter().map(|p| p.x + p.y).collect();
        xs.sort_by(f64::total_cmp);
        assert_eq!(xs, vec![0.0, 1.0, 2.0]);
    }

    #[test]
    fn nan_and_inf_are_located() {
        let (loc, msg) = input_error(load("v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n"));
        assert_eq!((loc.line, loc.field), at(2, "v"));
        assert_eq!(msg, "vertex coordinate \"nan\" is not finite");
        assert!(loc.path.unwrap().ends_with("model.obj"));
        let (loc, _) = input_error(load("v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n"));
        assert_eq!((loc.line, loc.field), at(2, "v"));
        let (loc, msg) = input_error(load("v 1e38 0 0 1e-10\nv 0 0 0\nv 0 1 0\nf 1 2 3\n"));
        assert_eq!((loc.line, loc.field), at(1, "v"));
        assert!(msg.contains("not finite"), "{msg}");
        let (loc, msg) = input_error(load("v 0 0 0\nvn 0 x 0\n"));
        assert_eq!((loc.line, loc.field), at(2, "vn"));
        assert_eq!(msg, "normal component \"x\" is not a number");
        let (loc, _) = input_error(load("vt 0.5 NaN\n"));
        assert_eq!((loc.line, loc.field), at(1, "vt"));
        let (loc, msg) = input_error(load("v 0 0 zero\n"));
        assert_eq!((loc.line, loc.field), at(1, "v"));
        assert_eq!(msg, "vertex coordinate \"zero\" is not a number");
        let (_, msg) = input_error(load("v 0 0\n"));
        assert!(msg.starts_with("expected 3 coordinates"), "{msg}");
    }

    #[test]
    fn out_of_range_indices_are_located() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 17\n";
        let (loc, msg) = input_error(load(text));
        assert_eq!((loc.line, loc.field), at(5, "f"));
        assert_eq!(msg, "face index 17 out of range (3 vertices)");
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 -2 -1\n";
        assert_eq!(
            input_error(load(text)).1,
            "face index -4 out of range (3 vertices)"
        );
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//2\n";
        assert_eq!(
            input_error(load(text)).1,
            "face normal index 2 out of range (1 normals)"
        );
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/1 3/1\n";
        assert_eq!(
            input_error(load(text)).1,
            "face texture coordinate index 1 out of range (0 texture coordinates)"
        );
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n";
        assert!(input_error(load(text)).1.contains("0 is invalid"));
        // A face may only use vertices defined before it.
        let text = "v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n";
        assert_eq!(input_error(load(text)).0.line, Some(3));
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n";
        assert_eq!(
            input_error(load(text)).1,
            "a face needs at least 3 vertices, got 2"
        );
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n";
        assert_eq!(
            input_error(load(text)).1,
            "face index \"x\" is not an integer"
        );
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/1/1/1\n";
        assert!(input_error(load(text)).1.contains("not of the form"));
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -99999999999999999999\n";
        assert!(input_error(load(text)).1.contains("not an integer"));
    }

    #[test]
    fn missing_file_and_no_faces() {
        let dir = TempDir::new();
        let missing = dir.0.join("nothing.obj");
        match load_obj(&missing) {
            Err(Error::Io { path, .. }) => assert_eq!(path, missing),
            other => panic!("{other:?}"),
        }
        let (loc, msg) = input_error(load("v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\n"));
        assert_eq!(loc.line, None);
        assert!(msg.starts_with("no triangles"), "{msg}");
        assert!(input_error(load("")).1.starts_with("no triangles"));
    }

    #[test]
    fn invalid_utf8_is_located() {
        let dir = TempDir::new();
        let p = dir.0.join("bad.obj");
        std::fs::write(&p, b"v 0 0 0\nv 1 \xff 0\n").unwrap();
        let (loc, msg) = input_error(load_obj(&p));
        assert_eq!(loc.line, Some(2));
        assert_eq!(msg, "not valid UTF-8");
    }

    #[test]
    fn given_normals_are_normalised_and_bad_ones_repaired_with_a_warning() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 3\nvn 0 0 0\nf 1//1 2//1 3//2\n";
        let data = load(text).unwrap();
        let m = &data.parts[0].mesh;
        assert_eq!(m.positions.len(), 3);
        // The zero normal is the face's (+Z, counter-clockwise), from the
        // geometry.
        assert!(m.normals.iter().all(|n| (*n - DVec3::Z).length() < 1e-12));
        assert_eq!(data.warnings.len(), 1, "{:?}", data.warnings);
        let w = &data.warnings[0];
        assert!(
            w.contains("model.obj:5: vn: 1 normals") && w.contains("1 vertices"),
            "{w}"
        );
        // NaN, infinite and beyond-f32 components: the same repair.
        for bad in ["nan 0 0", "0 inf 0", "0 0 1e39", "-0 0 0"] {
            let text = format!("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn {bad}\nf 1//1 2//1 3//2\n");
            let data = load(&text).unwrap();
            let m = &data.parts[0].mesh;
            assert!(
                m.normals.iter().all(|n| (*n - DVec3::Z).length() < 1e-12),
                "{bad}"
            );
            assert_eq!(data.warnings.len(), 1, "{bad}");
        }
        // Good normals: no warning.
        let good = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n";
        assert!(load(good).unwrap().warnings.is_empty());
    }

    #[test]
    fn a_repaired_normal_sees_every_face_around_its_position() {
        // A vertex split off by its own bad normal: its repaired normal is
        // that of both faces (a ridge: the average of +Z and +X), not of
        // the one face that uses the split copy.
        let text = "v 0 0 0\nv 0 1 0\nv -1 0 0\nv 0 0 -1\n\
                    vn 0 0 1\nvn 1 0 0\nvn nan nan nan\n\
                    f 3//1 1//3 2//1\nf 1//2 4//2 2//2\n";
        let data = load(text).unwrap();
        let m = &data.parts[0].mesh;
        let fixed = m
            .positions
            .iter()
            .zip(&m.normals)
            .filter(|(p, _)| **p == DVec3::ZERO)
            .map(|(_, n)| *n)
            .collect::<Vec<_>>();
        // Two copies of the origin: one with the bad normal, repaired, one
        // with +X.
        assert_eq!(fixed.len(), 2, "{fixed:?}");
        let want = (DVec3::Z + DVec3::X).normalize();
        assert!(
            fixed.iter().any(|n| (*n - want).length() < 1e-12),
            "{fixed:?}"
        );
    }

    #[test]
    fn partial_normals_are_recomputed() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 1 0 0\nf 1//1 2 3\n";
        let m = &load(text).unwrap().parts[0].mesh;
        assert_eq!(m.normals.len(), 3);
        assert!(m.normals.iter().all(|n| (*n - DVec3::Z).length() < 1e-12));
    }

    #[test]
    fn texture_coordinates_do_not_split_vertices() {
        let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0.5\n\
                    f 1/1 2/2 3/3\nf 1/4 3/1 4/2\n";
        let m = &load(text).unwrap().parts[0].mesh;
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.triangles.len(), 2);
    }

    #[test]
    fn mtl_colours_are_mapped() {
        let dir = TempDir::new();
        dir.write(
            "colours.mtl",
            "# two\nnewmtl red\nKa 0.1 0 0\nKd 0.8 0.1 0.1\nKs 0.5 0.5 0.5\nNs 32\nillum 2\nmap_Kd red.png\n\n\
             newmtl blue\nKd 0 0 1\n",
        );
        let obj = dir.write(
            "gem.obj",
            "mtllib colours.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n\
             usemtl red\nf 1 3 2\nf 1 2 4\nusemtl blue\nf 1 4 3\nf 2 3 4\n",
        );
        let data = load_obj(&obj).unwrap();
        assert_eq!(data.parts.len(), 2);
        let red = data.parts[0].material.as_ref().unwrap();
        assert_eq!(red.name, "gem:red");
        assert_eq!(red.ka, DVec3::new(0.1f32.into(), 0.0, 0.0));
        assert_eq!(
            red.kd,
            DVec3::new(0.8f32.into(), 0.1f32.into(), 0.1f32.into())
        );
        assert_eq!(red.ks, DVec3::splat(0.5));
        assert_eq!(red.shininess, 32.0);
        assert_eq!(red.diffuse_color, DVec3::ONE);
        let blue = data.parts[1].material.as_ref().unwrap();
        assert_eq!(blue.name, "gem:blue");
        assert_eq!(
            (blue.ka, blue.kd, blue.ks),
            (DVec3::ZERO, DVec3::Z, DVec3::ZERO)
        );
        assert_eq!(blue.shininess, 1.0);
        assert_eq!(data.parts[0].mesh.triangles.len(), 2);
        assert_eq!(data.parts[1].mesh.triangles.len(), 2);
    }

    #[test]
    fn mtl_transparency_is_mapped() {
        let dir = TempDir::new();
        dir.write(
            "glass.mtl",
            "newmtl glass\nKd 0.1 0.2 0.3\nd 0.25\nNi 1.5\n\
             newmtl film\nTr 0.5\n\
             newmtl both\nd 0.75\nTr 0.9\nNi 1.33\n\
             newmtl opaque\nKd 1 1 1\nNi 0\n",
        );
        let obj = dir.write(
            "m.obj",
            "mtllib glass.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n\
             usemtl glass\nf 1 2 3\nusemtl film\nf 1 2 3\nusemtl both\nf 1 2 3\nusemtl opaque\nf 1 2 3\n",
        );
        let data = load_obj(&obj).unwrap();
        let m: Vec<&Material> = data
            .parts
            .iter()
            .map(|p| p.material.as_ref().unwrap())
            .collect();
        assert_eq!((m[0].kt, m[0].ior), (0.75, 1.5));
        assert_eq!((m[1].kt, m[1].ior), (0.5, 1.0));
        // `d` wins over `Tr`.
        assert_eq!((m[2].kt, m[2].ior), (0.25, f64::from(1.33f32)));
        assert_eq!((m[3].kt, m[3].ior), (0.0, 1.0));
        assert!(!m[3].is_transparent() && m[0].is_transparent());
    }

    #[test]
    fn bad_mtl_transparency_is_located() {
        for (mtl, line, field, message) in [
            (
                "newmtl x\nd 1.5\n",
                2,
                "d",
                "dissolve \"1.5\" is not in [0, 1]",
            ),
            (
                "newmtl x\nTr -0.5\n",
                2,
                "Tr",
                "transparency \"-0.5\" is not in [0, 1]",
            ),
            ("newmtl x\nd\n", 2, "d", "expected a number"),
            ("newmtl x\nd nan\n", 2, "d", "value \"nan\" is not finite"),
            (
                "newmtl x\nNi 0\nd 0.5\nnewmtl y\n",
                2,
                "Ni",
                "index of refraction 0 of a transparent material must be > 0",
            ),
            (
                "newmtl x\nTr 0.1\n\nNi -1\n",
                4,
                "Ni",
                "index of refraction -1 of a transparent material must be > 0",
            ),
        ] {
            let dir = TempDir::new();
            dir.write("bad.mtl", mtl);
            let obj = dir.write("m.obj", &format!("mtllib bad.mtl\n{QUAD}"));
            let (loc, msg) = input_error(load_obj(&obj));
            assert!(loc.path.as_ref().unwrap().ends_with("bad.mtl"), "{loc}");
            assert_eq!((loc.line, loc.field), at(line, field), "{mtl:?}: {msg}");
            assert_eq!(msg, message);
        }
    }

    #[test]
    fn mtllib_with_several_files_and_spaces() {
        let dir = TempDir::new();
        dir.write("a.mtl", "newmtl a\nKd 1 0 0\n");
        dir.write("b.mtl", "newmtl b\nKd 0 1 0\n");
        dir.write("my lib.mtl", "newmtl c\nKd 0 0 1\n");
        let obj = dir.write(
            "m.obj",
            "mtllib a.mtl b.mtl\nmtllib my lib.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n\
             usemtl b\nf 1 2 3\nusemtl c\nf 1 2 3\nusemtl a\nf 1 2 3\n",
        );
        let data = load_obj(&obj).unwrap();
        let names: Vec<_> = data
            .parts
            .iter()
            .map(|p| p.material.as_ref().unwrap().name.as_str())
            .collect();
        assert_eq!(names, ["m:b", "m:c", "m:a"]);
    }

    #[test]
    fn missing_mtl_is_an_error_naming_it() {
        let (loc, msg) = input_error(load(&format!("mtllib nothere.mtl\n{QUAD}")));
        assert_eq!((loc.line, loc.field), at(1, "mtllib"));
        assert!(msg.contains("nothere.mtl"), "{msg}");
        assert!(input_error(load(&format!("mtllib\n{QUAD}")))
            .1
            .contains("file name"));
    }

    #[test]
    fn broken_mtl_is_located_in_the_mtl() {
        for (mtl, line, field) in [
            ("newmtl x\nKd 0.5\n", 2, "Kd"),
            ("newmtl x\nKd 0.5 nan 0\n", 2, "Kd"),
            ("newmtl x\n\nKs 1 1 -1\n", 3, "Ks"),
            ("newmtl x\nNs\n", 2, "Ns"),
            ("newmtl x\nNs -3\n", 2, "Ns"),
            ("newmtl\n", 1, "newmtl"),
            ("newmtl x\nillum two\n", 2, "illum"),
            ("newmtl x\nmap_Kd\n", 2, "map_Kd"),
        ] {
            let dir = TempDir::new();
            dir.write("broken.mtl", mtl);
            let obj = dir.write("m.obj", &format!("mtllib broken.mtl\n{QUAD}"));
            let (loc, msg) = input_error(load_obj(&obj));
            assert!(loc.path.as_ref().unwrap().ends_with("broken.mtl"), "{loc}");
            assert_eq!((loc.line, loc.field), at(line, field), "{mtl:?}: {msg}");
        }
    }

    #[test]
    fn unknown_material_names() {
        // With a library, an unknown name is an error ...
        let dir = TempDir::new();
        dir.write("lib.mtl", "newmtl red\nKd 1 0 0\n");
        let obj = dir.write("m.obj", &format!("mtllib lib.mtl\nusemtl green\n{QUAD}"));
        let (loc, msg) = input_error(load_obj(&obj));
        assert_eq!((loc.line, loc.field), at(2, "usemtl"));
        assert!(msg.contains("\"green\""), "{msg}");
        // ... without any, `usemtl` is ignored.
        let data = load(&format!("usemtl green\n{QUAD}")).unwrap();
        assert_eq!(data.parts[0].material, None);
        // A `usemtl` before the `mtllib` defining it is an error too.
        let obj = dir.write("late.obj", &format!("usemtl red\nmtllib lib.mtl\n{QUAD}"));
        let (loc, _) = input_error(load_obj(&obj));
        assert_eq!((loc.line, loc.field), at(1, "usemtl"));
    }

    #[test]
    fn groups_become_parts() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\ng a\nf 1 2 3\ng b\nf 1 2 4\nf 1 4 3\n";
        let data = load(text).unwrap();
        assert_eq!(data.parts.len(), 2);
        assert_eq!(data.parts[1].mesh.triangles.len(), 2);
    }

    #[test]
    fn shipped_example_models_load() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/models");
        let ico = load_obj(&dir.join("icosphere.obj")).unwrap();
        assert_eq!(ico.parts.len(), 1);
        let m = &ico.parts[0].mesh;
        assert_eq!(m.triangles.len(), 320);
        for &t in &m.triangles {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            let g = (b - a).cross(c - a);
            assert!(
                g.dot(a + b + c) > 0.0,
                "icosphere faces must wind CCW from outside"
            );
            for i in t {
                assert!(g.dot(m.normals[i as usize]) > 0.0);
            }
        }
        let gem = load_obj(&dir.join("gem.obj")).unwrap();
        assert_eq!(gem.parts.len(), 2);
        for part in &gem.parts {
            assert!(part.material.as_ref().unwrap().name.starts_with("gem:"));
            assert!(part
                .mesh
                .normals
                .iter()
                .all(|n| (n.length() - 1.0).abs() < 1e-9));
            for &t in &part.mesh.triangles {
                let [a, b, c] = t.map(|i| part.mesh.positions[i as usize]);
                let g = (b - a).cross(c - a);
                let centroid = (a + b + c) / 3.0 - DVec3::new(0.0, centroid_y(&gem), 0.0);
                assert!(
                    g.dot(centroid) > 0.0,
                    "gem faces must wind CCW from outside"
                );
            }
        }
    }

    #[test]
    fn shipped_checker_floor_loads_as_two_materials() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/models");
        let board = load_obj(&dir.join("checker.obj")).unwrap();
        let names: Vec<_> = board
            .parts
            .iter()
            .map(|p| p.material.as_ref().unwrap().name.as_str())
            .collect();
        assert_eq!(names, ["checker:ivory", "checker:slate"]);
        let tris: usize = board.parts.iter().map(|p| p.mesh.triangles.len()).sum();
        assert_eq!(tris, 24 * 24 * 2);
        for part in &board.parts {
            assert!(part.mesh.normals.iter().all(|n| *n == DVec3::Y));
            for &t in &part.mesh.triangles {
                let [a, b, c] = t.map(|i| part.mesh.positions[i as usize]);
                assert!((b - a).cross(c - a).y > 0.0, "faces wind CCW seen from +Y");
            }
            assert!(!part.material.as_ref().unwrap().is_transparent());
        }
    }

    /// The mid-height of all parts.
    fn centroid_y(d: &ObjData) -> f64 {
        let (lo, hi) = d
            .parts
            .iter()
            .map(|p| p.mesh.bounds())
            .fold((f64::MAX, f64::MIN), |(lo, hi), (a, b)| {
                (lo.min(a.y), hi.max(b.y))
            });
        (lo + hi) / 2.0
    }
}
