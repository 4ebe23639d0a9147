//! Camera frames from a Video4Linux 2 device (`--features v4l2`, Linux only): the device is set
//! to the profile camera's resolution, in 8-bit grey when it offers it and YUYV otherwise (its
//! luma bytes are the grey image), and streamed through memory-mapped buffers.

use image::GrayImage;
use v4l::buffer::Type;
use v4l::io::mmap::Stream;
use v4l::io::traits::CaptureStream;
use v4l::video::Capture;
use v4l::{Device, FourCC};

use crate::hal::{DriverError, DriverResult};
use crate::profile::CameraModel;

/// Buffers the driver fills while the host works.
const BUFFERS: u32 = 4;

/// A capture device, streaming.
pub struct V4l2Camera {
    path: String,
    stream: Stream<'static>,
    width: u32,
    height: u32,
    fourcc: FourCC,
}

impl std::fmt::Debug for V4l2Camera {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "V4l2Camera({}, {}×{} {})", self.path, self.width, self.height, self.fourcc)
    }
}

impl V4l2Camera {
    /// Open `path` at `model`'s resolution; an error naming the device when it cannot be
    /// opened, cannot stream, or will not give that resolution in grey or YUYV.
    pub fn open(path: &str, model: &CameraModel) -> Result<Self, String> {
        let fail = |e: std::io::Error| format!("{path}: {e}");
        let dev = Device::with_path(path).map_err(fail)?;
        let mut format = dev.format().map_err(fail)?;
        format.width = model.width as u32;
        format.height = model.height as u32;
        let mut chosen = None;
        for fourcc in [FourCC::new(b"GREY"), FourCC::new(b"YUYV")] {
            format.fourcc = fourcc;
            let got = dev.set_format(&format).map_err(fail)?;
            if got.fourcc == fourcc {
                chosen = Some(got);
                break;
            }
        }
        let Some(format) = chosen else {
            return Err(format!("{path}: the device offers neither 8-bit grey (GREY) nor YUYV"));
        };
        if (format.width as usize, format.height as usize) != (model.width, model.height) {
            return Err(format!(
                "{path}: the device gives {}×{} frames, the camera model is {}×{}",
                format.width, format.height, model.width, model.height
            ));
        }
        let stream = Stream::with_buffers(&dev, Type::VideoCapture, BUFFERS).map_err(fail)?;
        Ok(Self {
            path: path.to_owned(),
            stream,
            width: format.width,
            height: format.height,
            fourcc: format.fourcc,
        })
    }

    /// The next frame, as 8-bit grayscale.
    pub fn grab(&mut self) -> DriverResult<GrayImage> {
        let (data, _) =
            self.stream.next().map_err(|e| DriverError::Fault(format!("camera: {}: {e}", self.path)))?;
        let pixels = (self.width * self.height) as usize;
        let grey: Vec<u8> = if self.fourcc == FourCC::new(b"YUYV") {
            data.iter().step_by(2).take(pixels).copied().collect()
        } else {
            data.iter().take(pixels).copied().collect()
        };
        GrayImage::from_raw(self.width, self.height, grey).ok_or_else(|| {
            DriverError::Fault(format!("camera: {}: a short frame ({} bytes)", self.path, data.len()))
        })
    }
}
