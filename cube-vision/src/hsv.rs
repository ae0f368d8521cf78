//! 8-bit HSV conversion bit-exact to OpenCV's `cvtColor(.., COLOR_BGR2HSV)`.
//!
//! OpenCV computes H in 0..=179 (degrees / 2), S and V in 0..=255 with 12-bit fixed-point
//! reciprocal tables: `S = round(diff * round((255 << 12) / V) / 4096)` and
//! `H = round(h6 * round((180 << 12) / (6 diff)) / 4096)` where `h6` is the hue numerator of the
//! sector that holds the maximum channel. This module reproduces those tables and the rounding,
//! so every one of the 2^24 colours matches (the test suite checks all of them).

use image::RgbImage;

const HSV_SHIFT: u32 = 12;

/// `round_half_even(num / den)` for positive integers, the rounding OpenCV's `saturate_cast<int>`
/// applies to the exactly representable double quotient.
const fn div_round_even(num: i64, den: i64) -> i32 {
    let q = num / den;
    let r = num % den;
    let q = if 2 * r > den || (2 * r == den && q % 2 == 1) {
        q + 1
    } else {
        q
    };
    q as i32
}

const fn sdiv_table() -> [i32; 256] {
    let mut t = [0i32; 256];
    let mut i = 1;
    while i < 256 {
        t[i] = div_round_even(255 << HSV_SHIFT, i as i64);
        i += 1;
    }
    t
}

const fn hdiv_table() -> [i32; 256] {
    let mut t = [0i32; 256];
    let mut i = 1;
    while i < 256 {
        t[i] = div_round_even(180 << HSV_SHIFT, 6 * i as i64);
        i += 1;
    }
    t
}

static SDIV: [i32; 256] = sdiv_table();
static HDIV: [i32; 256] = hdiv_table();

/// Converts one RGB pixel to OpenCV 8-bit HSV `[h, s, v]` (h in 0..=179).
///
/// Identical to OpenCV's `COLOR_BGR2HSV` applied to the pixel stored as `(b, g, r)`.
///
/// ```
/// use cube_vision::hsv::rgb_to_hsv;
/// assert_eq!(rgb_to_hsv([255, 0, 0]), [0, 255, 255]); // red
/// assert_eq!(rgb_to_hsv([0, 255, 0]), [60, 255, 255]); // green: 120 deg / 2
/// assert_eq!(rgb_to_hsv([10, 20, 200]), [118, 242, 200]);
/// ```
#[inline]
pub fn rgb_to_hsv(rgb: [u8; 3]) -> [u8; 3] {
    let (r, g, b) = (i32::from(rgb[0]), i32::from(rgb[1]), i32::from(rgb[2]));
    let v = r.max(g).max(b);
    let vmin = r.min(g).min(b);
    let diff = v - vmin;
    let round = 1 << (HSV_SHIFT - 1);
    let s = (diff * SDIV[v as usize] + round) >> HSV_SHIFT;
    // OpenCV's sector order: max in R first, then G, then B.
    let h6 = if v == r {
        g - b
    } else if v == g {
        b - r + 2 * diff
    } else {
        r - g + 4 * diff
    };
    let mut h = (h6 * HDIV[diff as usize] + round) >> HSV_SHIFT;
    if h < 0 {
        h += 180;
    }
    [h as u8, s as u8, v as u8]
}

/// An HSV image: `data[y * width + x] = [h, s, v]`.
#[derive(Debug, Clone, PartialEq)]
pub struct HsvImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Row-major pixels.
    pub data: Vec<[u8; 3]>,
}

impl HsvImage {
    /// The pixel at column `x`, row `y` (panics when out of range, like slice indexing).
    pub fn get(&self, x: u32, y: u32) -> [u8; 3] {
        self.data[(y * self.width + x) as usize]
    }
}

/// Converts a whole RGB image (as loaded by the `image` crate) to HSV.
pub fn convert_image(img: &RgbImage) -> HsvImage {
    let data = img
        .as_raw()
        .chunks_exact(3)
        .map(|p| rgb_to_hsv([p[0], p[1], p[2]]))
        .collect();
    HsvImage {
        width: img.width(),
        height: img.height(),
        data,
    }
}
