//! Where a hardware run's camera frames come from: none, or a directory of image files taken
//! in name order, one per grab (frames recorded on the robot, or from a camera process that
//! writes them), or a Video4Linux device (`--features v4l2`).

use std::path::{Path, PathBuf};

use image::GrayImage;

use crate::hal::{DriverError, DriverResult};

/// A camera's frames.
#[derive(Debug)]
pub enum FrameSource {
    /// No camera: a grab is not supported.
    None,
    /// The image files of a directory, in name order.
    Dir { dir: PathBuf, frames: Vec<PathBuf>, next: usize },
    /// A Video4Linux 2 device.
    #[cfg(all(feature = "v4l2", target_os = "linux"))]
    V4l2(crate::serial::v4l2::V4l2Camera),
}

impl FrameSource {
    /// The PNG files in `dir`, in name order; an error naming the directory when it cannot be
    /// read or holds none.
    pub fn dir(dir: &Path) -> Result<Self, String> {
        let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let mut frames: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("png")))
            .collect();
        if frames.is_empty() {
            return Err(format!("{}: no .png frames in the directory", dir.display()));
        }
        frames.sort();
        Ok(FrameSource::Dir { dir: dir.to_owned(), frames, next: 0 })
    }

    /// The next frame, as 8-bit grayscale.
    pub fn grab(&mut self) -> DriverResult<GrayImage> {
        match self {
            FrameSource::None => Err(DriverError::NotSupported("a camera (give --camera-dir)")),
            FrameSource::Dir { dir, frames, next } => {
                let Some(path) = frames.get(*next) else {
                    return Err(DriverError::Fault(format!(
                        "camera: all {} frames of {} used",
                        frames.len(),
                        dir.display()
                    )));
                };
                *next += 1;
                image::open(path)
                    .map(|i| i.to_luma8())
                    .map_err(|e| DriverError::Fault(format!("camera: {}: {e}", path.display())))
            }
            #[cfg(all(feature = "v4l2", target_os = "linux"))]
            FrameSource::V4l2(camera) => camera.grab(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("sparta-frames-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn frames_come_in_name_order_then_the_directory_is_used_up() {
        let dir = scratch("order");
        // Written out of order; grey levels tell them apart. A non-PNG file is not a frame.
        for (name, level) in [("frame_002.png", 20u8), ("frame_001.png", 10), ("frame_003.PNG", 30)] {
            GrayImage::from_pixel(4, 3, image::Luma([level])).save(dir.join(name)).unwrap();
        }
        std::fs::write(dir.join("notes.txt"), "not a frame").unwrap();
        let mut source = FrameSource::dir(&dir).unwrap();
        let levels: Vec<u8> = (0..3).map(|_| source.grab().unwrap().get_pixel(0, 0).0[0]).collect();
        assert_eq!(levels, [10, 20, 30]);
        let err = source.grab().unwrap_err().to_string();
        assert!(err.contains("all 3 frames") && err.contains("used"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_damaged_frame_fails_the_grab_naming_the_file_and_the_next_one_still_comes() {
        let dir = scratch("damaged");
        std::fs::write(dir.join("a.png"), b"\x89PNG\r\n\x1a\nnot really").unwrap();
        GrayImage::from_pixel(2, 2, image::Luma([7])).save(dir.join("b.png")).unwrap();
        let mut source = FrameSource::dir(&dir).unwrap();
        let err = source.grab().unwrap_err().to_string();
        assert!(err.contains("a.png"), "{err}");
        assert_eq!(source.grab().unwrap().get_pixel(1, 1).0[0], 7);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_directory_without_frames_or_that_is_missing_is_refused_naming_it() {
        let dir = scratch("empty");
        let err = FrameSource::dir(&dir).unwrap_err();
        assert!(err.contains("no .png frames") && err.contains(&*dir.to_string_lossy()), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
        let err = FrameSource::dir(&dir).unwrap_err();
        assert!(err.contains(&*dir.to_string_lossy()), "{err}");
    }

    #[test]
    fn without_a_camera_a_grab_is_not_supported() {
        assert!(matches!(FrameSource::None.grab(), Err(DriverError::NotSupported(_))));
    }
}
