//! The pinhole camera (eq. 5.1) in the image coordinates of the camera file (FORMATS.md): image
//! x grows to the right, y downwards, a pixel's centre at integer coordinates, row `cy` the
//! horizon. Bearings are positive to the left (counter-clockwise seen from above).

use sparta_drivers::profile::CameraModel;

/// Bearing of image column `x` from the optical axis, radians, positive to the left:
/// atan((cx − x)/fx) (eq. 5.1 inverted along the horizon).
pub fn bearing_of_column(camera: &CameraModel, x: f64) -> f64 {
    ((camera.cx - x) / camera.fx).atan()
}

/// Image column of a bearing (eq. 5.1): cx − fx·tan φ.
pub fn column_of_bearing(camera: &CameraModel, bearing: f64) -> f64 {
    camera.cx - camera.fx * bearing.tan()
}

/// Image point of a camera-frame point `forward` ahead, `left` to the left and `up` above the
/// optical centre (eq. 5.1): (cx − fx·left/forward, cy − fy·up/forward); `None` behind the camera.
pub fn project(camera: &CameraModel, forward: f64, left: f64, up: f64) -> Option<(f64, f64)> {
    (forward > 1e-9).then(|| (camera.cx - camera.fx * left / forward, camera.cy - camera.fy * up / forward))
}

/// Image column `x` on the horizon as seen by a camera turned by `turn` radians to the left
/// (a virtual camera with the same intrinsics): how a point off the axis looks once the camera
/// faces it.
pub fn rotate_column(camera: &CameraModel, x: f64, turn: f64) -> f64 {
    column_of_bearing(camera, bearing_of_column(camera, x) - turn)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pinhole_by_hand() {
        let c = sparta_drivers::sim::vision_scenes::camera_model();
        // 1 m to the left at 4 m: 800/4 = 200 px left of the principal point.
        assert_eq!(project(&c, 4.0, 1.0, 0.5), Some((119.5, 139.5)));
        assert_eq!(project(&c, -1.0, 0.0, 0.0), None);
        assert!((bearing_of_column(&c, 119.5) - 0.25f64.atan()).abs() < 1e-12);
        assert!((column_of_bearing(&c, 0.25f64.atan()) - 119.5).abs() < 1e-9);
        // Turning to face the point puts it on the principal point.
        assert!((rotate_column(&c, 119.5, 0.25f64.atan()) - 319.5).abs() < 1e-9);
    }
}
