//! Light maps: RGB images read from PNG and sampled as continuous functions.
//!
//! A PNG is taken as sRGB-encoded (as image editors write them) and decoded to linear values
//! in [0, 1], which multiply a light's intensity per channel. Sampling is bilinear between
//! texel centres with clamp-to-edge, the same filtering a GPU sampler applies, so the CPU
//! reference and the GPU methods see the same function.
//!
//! Uses: `error`, `limits`; used by: `crate`, `light`, `scene::validate::contents`.

use crate::error::InputError;
use crate::Rgb;
use std::path::Path;

/// A linear RGB image. Texel (x, y) has x from the left and y from the top.
#[derive(Debug, Clone, PartialEq)]
pub struct Texture {
    pub width: usize,
    pub height: usize,
    /// Row-major linear RGB texels, `width * height` of them.
    pub texels: Vec<Rgb>,
}

/// The sRGB electro-optical transfer function (IEC 61966-2-1): encoded value in [0, 1] to
/// linear: `c / 12.92` below 0.04045, else `((c + 0.055) / 1.055)^2.4`.
pub fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

impl Texture {
    /// Reads a PNG (any bit depth or colour type the `image` crate reads) as linear RGB.
    /// `field` names the scene field that refers to it, for the error message.
    pub fn load_png(path: &Path, field: &str) -> Result<Texture, InputError> {
        let bytes = crate::limits::read_regular_file(path)
            .map_err(|e| InputError::new(path, field, format!("cannot read light map: {e}")))?;
        Texture::from_png(path, field, &bytes)
    }

    /// Decodes the PNG `bytes` (read from `path`, named in errors) as linear RGB.
    pub fn from_png(path: &Path, field: &str, bytes: &[u8]) -> Result<Texture, InputError> {
        use crate::limits::{past, MAX_LIGHT_MAP_PIXELS};
        let unreadable = |e: image::ImageError| InputError::new(path, field, format!("not a readable PNG: {e}"));
        let reader = || image::ImageReader::with_format(std::io::Cursor::new(bytes), image::ImageFormat::Png);
        // The declared size first: a small file may declare a huge image.
        let (w, h) = reader().into_dimensions().map_err(unreadable)?;
        let pixels = w as u64 * h as u64;
        if pixels > MAX_LIGHT_MAP_PIXELS {
            let size = format!("{w}x{h} ({pixels} pixels)");
            return Err(InputError::new(
                path,
                field,
                past("the light map", size, format!("{MAX_LIGHT_MAP_PIXELS} pixels")),
            ));
        }
        let img = reader().decode().map_err(unreadable)?;
        let rgb = img.to_rgb32f();
        let (width, height) = (rgb.width() as usize, rgb.height() as usize);
        if width == 0 || height == 0 {
            return Err(InputError::new(path, field, "the PNG has no pixels"));
        }
        let texels = rgb
            .pixels()
            .map(|p| Rgb::new(srgb_to_linear(p[0] as f64), srgb_to_linear(p[1] as f64), srgb_to_linear(p[2] as f64)))
            .collect();
        Ok(Texture { width, height, texels })
    }

    /// A texture from linear texels (used by tests and generated maps).
    pub fn from_texels(width: usize, height: usize, texels: Vec<Rgb>) -> Texture {
        assert_eq!(texels.len(), width * height, "texel count must be width * height");
        Texture { width, height, texels }
    }

    fn texel(&self, x: isize, y: isize) -> Rgb {
        let x = x.clamp(0, self.width as isize - 1) as usize;
        let y = y.clamp(0, self.height as isize - 1) as usize;
        self.texels[y * self.width + x]
    }

    /// Whether the four texels that `sample(s, t)` blends are all zero: then the map is zero on
    /// the whole cell between those texel centres.
    pub fn cell_is_zero(&self, s: f64, t: f64) -> bool {
        let x0 = (s * self.width as f64 - 0.5).floor() as isize;
        let y0 = (t * self.height as f64 - 0.5).floor() as isize;
        [(0, 0), (1, 0), (0, 1), (1, 1)].iter().all(|&(dx, dy)| self.texel(x0 + dx, y0 + dy) == Rgb::ZERO)
    }

    /// Bilinear sample at texture coordinates `(s, t)`, `s` from 0 (left edge) to 1 (right
    /// edge) and `t` from 0 (top edge) to 1 (bottom edge); texel centres sit at
    /// `((x + 0.5)/W, (y + 0.5)/H)` and the edge texels extend to the border.
    pub fn sample(&self, s: f64, t: f64) -> Rgb {
        let x = s * self.width as f64 - 0.5;
        let y = t * self.height as f64 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as isize, y0 as isize);
        let top = self.texel(x0, y0) * (1.0 - fx) + self.texel(x0 + 1, y0) * fx;
        let bottom = self.texel(x0, y0 + 1) * (1.0 - fx) + self.texel(x0 + 1, y0 + 1) * fx;
        top * (1.0 - fy) + bottom * fy
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_decoding_end_points_and_mid_grey() {
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-12);
        // sRGB 188/255 is about linear 0.5.
        assert!((srgb_to_linear(188.0 / 255.0) - 0.5).abs() < 0.005);
    }

    #[test]
    fn bilinear_hits_texel_centres_and_clamps() {
        let t = Texture::from_texels(2, 1, vec![Rgb::splat(0.0), Rgb::splat(1.0)]);
        assert_eq!(t.sample(0.25, 0.5).x, 0.0);
        assert_eq!(t.sample(0.75, 0.5).x, 1.0);
        assert!((t.sample(0.5, 0.5).x - 0.5).abs() < 1e-12);
        assert!(!t.cell_is_zero(0.5, 0.5));
        let z = Texture::from_texels(3, 1, vec![Rgb::splat(0.0), Rgb::splat(0.0), Rgb::splat(1.0)]);
        assert!(z.cell_is_zero(0.4, 0.5) && !z.cell_is_zero(0.6, 0.5));
        assert_eq!(t.sample(0.0, 0.5).x, 0.0);
        assert_eq!(t.sample(1.0, 0.5).x, 1.0);
    }
}
