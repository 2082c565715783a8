//! `[[objects]]`: required objects, shapes and their parameters, placement, meshes.

use super::*;

#[test]
fn objects_required() {
    let none = min_with(
        "[[objects]]\nsphere = { radius = 1 }\nmaterial = \"m\"\n",
        "",
    );
    assert_eq!(
        err(&none),
        "s.toml:1:1: objects: the scene needs at least one [[objects]] entry"
    );
    // A key after a table header belongs to that table.
    assert_eq!(
        err(&min_plus("objects = []\n")),
        "s.toml:15:1: objects[0].objects: unknown key \"objects\" (expected one of: mesh, sphere, plane, \
         cube, cylinder, torus, terrain, polygon, material, translate, rotate, scale, two_sided)"
    );
    let empty = format!("objects = []\n{none}");
    assert_eq!(
        err(&empty),
        "s.toml:1:11: objects: the scene needs at least one [[objects]] entry"
    );
    let e = err(&format!("objects = 1\n{none}"));
    assert_eq!(
        e,
        "s.toml:1:11: objects: expected an array of tables ([[objects]]), found an integer"
    );
    let e = err(&format!("objects = [1]\n{none}"));
    assert_eq!(
        e,
        "s.toml:1:12: objects[0]: expected a table, found an integer"
    );
}

#[test]
fn shapes() {
    let shape = |s: &str| min_with("sphere = { radius = 1 }", s);
    assert_eq!(
        err(&shape("sphere = { radius = 0 }")),
        "s.toml:13:21: objects[0].sphere.radius: must be > 0, got 0"
    );
    assert_eq!(
        err(&shape("sphere = { radius = 1, rings = 1 }")),
        "s.toml:13:32: objects[0].sphere.rings: must be >= 2, got 1"
    );
    assert_eq!(
        err(&shape("sphere = { radius = 1, segments = 2 }")),
        "s.toml:13:35: objects[0].sphere.segments: must be >= 3, got 2"
    );
    assert_eq!(
        err(&shape("plane = { size = [1, 0] }")),
        "s.toml:13:22: objects[0].plane.size[1]: must be > 0, got 0"
    );
    assert_eq!(
        err(&shape("plane = { size = [1, 2, 3] }")),
        "s.toml:13:18: objects[0].plane.size: expected 2 numbers, found 3"
    );
    assert_eq!(
        err(&shape("plane = {}")),
        "s.toml:13:9: objects[0].plane.size: missing required key"
    );
    assert_eq!(
        err(&shape("cube = { size = -1 }")),
        "s.toml:13:17: objects[0].cube.size: must be > 0, got -1"
    );
    assert_eq!(
        err(&shape("cylinder = { radius = 1 }")),
        "s.toml:13:12: objects[0].cylinder.height: missing required key"
    );
    assert_eq!(
        err(&shape("cylinder = { radius = 1, height = -2 }")),
        "s.toml:13:35: objects[0].cylinder.height: must be > 0, got -2"
    );
    assert_eq!(
        err(&shape("torus = { major_radius = 1, minor_radius = 0 }")),
        "s.toml:13:44: objects[0].torus.minor_radius: must be > 0, got 0"
    );
    assert_eq!(
        err(&shape("sphere = 1")),
        "s.toml:13:10: objects[0].sphere: expected a table, found an integer"
    );
    assert_eq!(
        err(&shape("sphere = { radius = 1 }\ncube = {}")),
        "s.toml:14:1: objects[0].cube: more than one shape (\"sphere\" and \"cube\"); an object has exactly one"
    );
    assert_eq!(
        err(&shape("")),
        "s.toml:12:1: objects[0]: no shape (expected exactly one of: mesh, sphere, plane, cube, cylinder, torus, terrain, polygon)"
    );
    assert_eq!(
        err(&min_with(
            "material = \"m\"",
            "material = \"m\"\nscale = [1, 0, 1]"
        )),
        "s.toml:15:13: objects[0].scale[1]: must be non-zero"
    );
    assert_eq!(
        err(&min_with("material = \"m\"", "material = \"m\"\nscale = 0")),
        "s.toml:15:9: objects[0].scale: must be non-zero"
    );
    let e = err(&min_plus(
        "[[objects]]\ncube = {}\nmaterial = \"m\"\nrotate = [1, 2]\n",
    ));
    assert_eq!(
        e,
        format!(
            "s.toml:{}:10: objects[1].rotate: expected 3 numbers, found 2",
            AFTER + 3
        )
    );
}

#[cfg(feature = "obj")]
#[test]
fn meshes() {
    let dir = temp_dir("meshes");
    std::fs::create_dir_all(dir.join("models")).unwrap();
    std::fs::write(
        dir.join("models/tri.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::write(dir.join("models/red.mtl"), "newmtl red\nKd 1 0 0\n").unwrap();
    std::fs::write(
        dir.join("models/redtri.obj"),
        "mtllib red.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n",
    )
    .unwrap();
    let objects = "[[objects]]\nmesh = \"models/tri.obj\"\ntranslate = 1\ntwo_sided = true\n\
                   [[objects]]\nmesh = \"models/tri.obj\"\nmaterial = \"m\"\n\
                   [[objects]]\nmesh = \"models/redtri.obj\"\n[[objects]]\nmesh = \"models/redtri.obj\"\n";
    let text = min_plus(objects);
    let s = Scene::from_toml_str(&text, &dir, Some(Path::new("s.toml"))).unwrap();
    assert_eq!(s.objects.len(), 5);
    // [materials.m], the grey default, then the MTL material once.
    assert_eq!(s.materials.len(), 3, "{:?}", s.materials);
    let grey = &s.materials[1];
    assert_eq!(grey.name, "default");
    assert_eq!(
        (grey.ka, grey.kd, grey.ks),
        (DVec3::splat(0.1), DVec3::splat(0.7), DVec3::ZERO)
    );
    assert!(
        s.materials[2].name.ends_with(":red"),
        "{}",
        s.materials[2].name
    );
    let o = &s.objects[1];
    assert!(matches!(&o.shape, Shape::Mesh(m) if m.triangles.len() == 1));
    assert_eq!(
        (o.material, o.translate, o.two_sided),
        (1, DVec3::ONE, true)
    );
    assert_eq!(s.objects[2].material, 0);
    assert_eq!((s.objects[3].material, s.objects[4].material), (2, 2));
    // A missing mesh file is an error naming it.
    let bad = min_plus("[[objects]]\nmesh = \"models/none.obj\"\n");
    let e = Scene::from_toml_str(&bad, &dir, Some(Path::new("s.toml"))).unwrap_err();
    assert!(e.to_string().contains("none.obj"), "{e}");
    let e = err(&min_plus("[[objects]]\nmesh = \"\"\n"));
    assert_eq!(
        e,
        format!("s.toml:{}:8: objects[1].mesh: must not be empty", AFTER + 1)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[cfg(not(feature = "obj"))]
#[test]
fn meshes_need_the_obj_feature() {
    let e = err(&min_plus("[[objects]]\nmesh = \"a.obj\"\n"));
    assert_eq!(
        e,
        format!("s.toml:{}:8: objects[1].mesh: OBJ support is not compiled in (enable the `obj` feature)", AFTER + 1)
    );
}
