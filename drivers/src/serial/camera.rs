//! Where a hardware run's camera frames come from: none, or a directory of image files taken
//! in name order, one per grab (frames recorded on the robot, or from a camera process that
//! writes them).

use std::path::{Path, PathBuf};

use image::GrayImage;

use crate::hal::{DriverError, DriverResult};

/// A camera's frames.
#[derive(Debug, Clone)]
pub enum FrameSource {
    /// No camera: a grab is not supported.
    None,
    /// The image files of a directory, in name order.
    Dir { dir: PathBuf, frames: Vec<PathBuf>, next: usize },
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
        }
    }
}
