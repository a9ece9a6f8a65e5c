//! HDR images and their files: float32 OpenEXR of linear radiance (the reference format) and a
//! tone-mapped sRGB PNG display copy. Every file is written atomically: to a temporary file in
//! the same folder, then renamed over the target, so a crash or Ctrl-C never leaves half a file.
//!
//! Uses: nothing; used by: `crate`, `metrics`, `ray_selection`, `reference`.

use crate::Rgb;
use std::path::{Path, PathBuf};

/// A linear-radiance image (W/(m^2 sr) per channel), row-major, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub struct HdrImage {
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<Rgb>,
}

impl HdrImage {
    pub fn new(width: usize, height: usize) -> HdrImage {
        HdrImage { width, height, pixels: vec![Rgb::ZERO; width * height] }
    }

    pub fn get(&self, x: usize, y: usize) -> Rgb {
        self.pixels[y * self.width + x]
    }

    pub fn set(&mut self, x: usize, y: usize, v: Rgb) {
        self.pixels[y * self.width + x] = v;
    }

    /// Writes float32 RGB OpenEXR, atomically.
    pub fn write_exr(&self, path: &Path) -> std::io::Result<()> {
        atomic_write(path, |tmp| self.encode_exr(tmp))
    }

    /// Writes the EXR at `exr` and the PNG display copy at `png` as a pair: both are written to
    /// temporary files and renamed into place only when both were written, so a failure leaves
    /// neither (and no temporary file). An image with a non-finite pixel is refused before
    /// anything is written.
    pub fn write_pair(&self, exr: &Path, png: &Path, ev: f64, tonemap: ToneMap) -> std::io::Result<()> {
        if let Some(i) = self.pixels.iter().position(|p| !p.is_finite()) {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!(
                    "pixel ({}, {}) is not a finite number ({:?}); nothing was written",
                    i % self.width,
                    i / self.width,
                    self.pixels[i].to_array()
                ),
            ));
        }
        let (exr_tmp, png_tmp) = (temporary_path(exr), temporary_path(png));
        let result = self
            .encode_exr(&exr_tmp)
            .map_err(|e| std::io::Error::new(e.kind(), format!("{}: {e}", exr.display())))
            .and_then(|_| {
                self.encode_png(&png_tmp, ev, tonemap)
                    .map_err(|e| std::io::Error::new(e.kind(), format!("{}: {e}", png.display())))
            })
            .and_then(|_| std::fs::rename(&exr_tmp, exr))
            .and_then(|_| {
                std::fs::rename(&png_tmp, png).inspect_err(|_| {
                    let _ = std::fs::remove_file(exr);
                })
            });
        if result.is_err() {
            let _ = std::fs::remove_file(&exr_tmp);
            let _ = std::fs::remove_file(&png_tmp);
        }
        result
    }

    fn encode_exr(&self, tmp: &Path) -> std::io::Result<()> {
        {
            use exr::prelude::*;
            // Lossless ZIP compression of float32 RGB: exact values, about half the size.
            let channels = SpecificChannels::rgb(|pos: Vec2<usize>| {
                let p = self.get(pos.x(), pos.y());
                (p.x as f32, p.y as f32, p.z as f32)
            });
            let layer = Layer::new(
                (self.width, self.height),
                LayerAttributes::named("radiance"),
                Encoding::SMALL_LOSSLESS,
                channels,
            );
            Image::from_layer(layer).write().to_file(tmp).map_err(std::io::Error::other)
        }
    }

    /// Reads the first RGB(A) layer of an OpenEXR file.
    pub fn read_exr(path: &Path) -> std::io::Result<HdrImage> {
        use exr::prelude::*;
        let image = read_first_rgba_layer_from_file(
            path,
            |res, _| HdrImage::new(res.width(), res.height()),
            |img: &mut HdrImage, pos, (r, g, b, _a): (f32, f32, f32, f32)| {
                img.set(pos.x(), pos.y(), Rgb::new(r as f64, g as f64, b as f64))
            },
        )
        .map_err(std::io::Error::other)?;
        Ok(image.layer_data.channel_data.pixels)
    }

    /// The display copy as 8-bit sRGB: exposure `2^ev`, then the tone map, then the sRGB
    /// encoding.
    pub fn to_display(&self, ev: f64, tonemap: ToneMap) -> image::RgbImage {
        let scale = 2f64.powf(ev);
        image::RgbImage::from_fn(self.width as u32, self.height as u32, |x, y| {
            let c = self.get(x as usize, y as usize) * scale;
            let enc = |v: f64| (linear_to_srgb(tonemap.apply(v)) * 255.0 + 0.5).clamp(0.0, 255.0) as u8;
            image::Rgb([enc(c.x), enc(c.y), enc(c.z)])
        })
    }

    /// Writes the PNG display copy, atomically.
    pub fn write_png(&self, path: &Path, ev: f64, tonemap: ToneMap) -> std::io::Result<()> {
        atomic_write(path, |tmp| self.encode_png(tmp, ev, tonemap))
    }

    fn encode_png(&self, tmp: &Path, ev: f64, tonemap: ToneMap) -> std::io::Result<()> {
        let img = self.to_display(ev, tonemap);
        let file = std::fs::File::create(tmp)?;
        let mut w = std::io::BufWriter::new(file);
        img.write_to(&mut w, image::ImageFormat::Png).map_err(std::io::Error::other)?;
        use std::io::Write;
        w.flush()
    }
}

/// Tone maps for the display copy, applied per channel to exposed linear radiance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ToneMap {
    /// Narkowicz (2015)'s fit of the ACES filmic curve:
    /// `x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14)`, clamped to [0, 1].
    Aces,
    /// Reinhard et al. (2002): `x / (1 + x)`.
    Reinhard,
    /// No curve: values above 1 clip.
    Clamp,
}

impl ToneMap {
    pub fn from_name(name: &str) -> Option<ToneMap> {
        match name {
            "aces" => Some(ToneMap::Aces),
            "reinhard" => Some(ToneMap::Reinhard),
            "clamp" => Some(ToneMap::Clamp),
            _ => None,
        }
    }

    pub fn apply(&self, x: f64) -> f64 {
        let x = x.max(0.0);
        match self {
            ToneMap::Aces => (x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0),
            ToneMap::Reinhard => x / (1.0 + x),
            ToneMap::Clamp => x.min(1.0),
        }
    }
}

/// The sRGB encoding (IEC 61966-2-1): `12.92 c` below 0.0031308, else `1.055 c^(1/2.4) - 0.055`.
pub fn linear_to_srgb(c: f64) -> f64 {
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Writes a file by calling `write` on a temporary path beside `path`, then renaming it over
/// `path`; on failure the temporary file is removed and `path` is untouched.
pub fn atomic_write(path: &Path, write: impl FnOnce(&Path) -> std::io::Result<()>) -> std::io::Result<()> {
    let tmp = temporary_path(path);
    let result = write(&tmp).and_then(|_| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

fn temporary_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exr_round_trip_and_atomic_png() {
        let dir = std::env::temp_dir().join(format!("airlight-image-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut img = HdrImage::new(3, 2);
        img.set(0, 0, Rgb::new(1.5, 0.25, 1e-3));
        img.set(2, 1, Rgb::new(100.0, 0.0, 7.0));
        let exr = dir.join("a.exr");
        img.write_exr(&exr).unwrap();
        let back = HdrImage::read_exr(&exr).unwrap();
        assert_eq!((back.width, back.height), (3, 2));
        for (a, b) in img.pixels.iter().zip(&back.pixels) {
            assert!((*a - *b).abs().max_element() <= 1e-6 * a.abs().max_element().max(1.0));
        }
        let png = dir.join("a.png");
        img.write_png(&png, 0.0, ToneMap::Aces).unwrap();
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 2, "no temporary files left: {names:?}");
        let decoded = image::open(&png).unwrap().to_rgb8();
        assert_eq!(decoded.get_pixel(2, 1)[0], 255);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn tone_maps_are_monotonic_and_bounded() {
        for tm in [ToneMap::Aces, ToneMap::Reinhard, ToneMap::Clamp] {
            let mut prev = 0.0;
            for i in 0..1000 {
                let y = tm.apply(i as f64 * 0.02);
                assert!(y >= prev && y <= 1.0);
                prev = y;
            }
        }
        assert!((linear_to_srgb(0.5) - 0.7354).abs() < 1e-3);
    }
}
