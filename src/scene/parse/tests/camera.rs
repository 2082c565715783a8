//! `[camera]`: the field of view and the camera geometry.

use super::*;

#[test]
fn fov_out_of_range() {
    assert_eq!(
        err(&min_with("fov_y = 45", "fov_y = 200.0")),
        "s.toml:9:9: camera.fov_y: must be in (0, 180) degrees, got 200"
    );
    assert_eq!(
        err(&min_with("fov_y = 45", "fov_y = 0")),
        "s.toml:9:9: camera.fov_y: must be in (0, 180) degrees, got 0"
    );
}

#[test]
fn camera_geometry() {
    assert_eq!(
        err(&min_with("target = 0", "target = [0, 0, 5]")),
        "s.toml:6:10: camera.target: must differ from camera.eye"
    );
    assert_eq!(
        err(&min_with("up = [0, 1, 0]", "up = [0, 0, 2]")),
        "s.toml:7:6: camera.up: must be non-zero and not parallel to the view direction"
    );
    assert_eq!(
        err(&min_with("up = [0, 1, 0]", "up = 0")),
        "s.toml:7:6: camera.up: must be non-zero and not parallel to the view direction"
    );
    let e = err(&min_with(
        "eye = [0, 0, 5]\ntarget = 0\nup = [0, 1, 0]",
        "eye = [0, 5, 0]\ntarget = 0",
    ));
    assert_eq!(
        e,
        "s.toml:4:1: camera.up: the default +Y is parallel to the view direction; set camera.up"
    );
    assert_eq!(
        err(&min_with("near = 0.1", "near = 0")),
        "s.toml:8:8: camera.near: must be > 0, got 0"
    );
    assert_eq!(
        err(&min_with("near = 0.1", "near = 2\nfar = 2")),
        "s.toml:9:7: camera.far: must be > near (2), got 2"
    );
    assert!(err(&min_with("near = 0.1", "near = 200"))
        .starts_with("s.toml:4:1: camera.far: the default 100"));
}
