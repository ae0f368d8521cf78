//! Colour segmentation: hue/saturation/value gating, a strided search for candidate blobs and a
//! full-resolution refinement inside the chosen blob's bounding box.
//!
//! ```
//! use cube_vision::hsv::rgb_to_hsv;
//! use cube_vision::segment::{otsu_threshold, ColorTarget, HsvGate};
//!
//! assert_eq!(ColorTarget::parse("RED"), Some(ColorTarget::Red));
//! assert_eq!(ColorTarget::parse("purple"), None);
//! let red = HsvGate { hue: ColorTarget::Red.hue_range(), s_min: 90, v_min: 40 };
//! assert!(red.accepts(rgb_to_hsv([200, 30, 35]))); // hue 179: wraps around 0
//! assert!(red.accepts(rgb_to_hsv([200, 40, 30]))); // hue 2
//! assert!(!red.accepts(rgb_to_hsv([30, 40, 200]))); // blue
//! assert!(!red.accepts(rgb_to_hsv([150, 120, 110]))); // too pale (S = 68)
//! assert!(!red.accepts(rgb_to_hsv([30, 4, 5]))); // too dark (V = 30)
//! assert_eq!(red.score(rgb_to_hsv([30, 40, 200])), 0);
//!
//! let mut hist = [0u64; 256];
//! hist[10] = 500; // background
//! hist[200] = 100; // cube
//! let t = otsu_threshold(&hist);
//! assert!(t > 10 && t <= 200, "{t}");
//! ```

use crate::components::label;
use crate::hsv::rgb_to_hsv;
use image::RgbImage;

/// Which cube colour to look for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum ColorTarget {
    /// OpenCV hue 170..=179 and 0..=10 (wraps around 0).
    Red,
    /// Hue 40..=85.
    Green,
    /// Hue 95..=130.
    Blue,
    /// Hue 20..=35.
    Yellow,
    /// Any hue: pixels whose saturation exceeds an Otsu threshold of the frame's saturation
    /// histogram (at least `s_min`); the blob's own dominant hue then gates the refinement.
    #[default]
    Auto,
}

impl ColorTarget {
    /// The inclusive OpenCV hue range `(lo, hi)` (wrapping when `lo > hi`), or `None` for Auto.
    pub fn hue_range(self) -> Option<(u8, u8)> {
        match self {
            ColorTarget::Red => Some((170, 10)),
            ColorTarget::Green => Some((40, 85)),
            ColorTarget::Blue => Some((95, 130)),
            ColorTarget::Yellow => Some((20, 35)),
            ColorTarget::Auto => None,
        }
    }

    /// Parses `red|green|blue|yellow|auto` (case-insensitive).
    pub fn parse(name: &str) -> Option<Self> {
        match name.to_ascii_lowercase().as_str() {
            "red" => Some(ColorTarget::Red),
            "green" => Some(ColorTarget::Green),
            "blue" => Some(ColorTarget::Blue),
            "yellow" => Some(ColorTarget::Yellow),
            "auto" => Some(ColorTarget::Auto),
            _ => None,
        }
    }
}

/// A pixel classifier on OpenCV 8-bit HSV.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HsvGate {
    /// Inclusive hue range `(lo, hi)`, wrapping around 0 when `lo > hi`; `None` accepts any hue.
    pub hue: Option<(u8, u8)>,
    /// Minimum saturation (inclusive).
    pub s_min: u8,
    /// Minimum value (inclusive).
    pub v_min: u8,
}

impl HsvGate {
    /// Whether the hue passes (saturation and value ignored).
    #[inline]
    pub fn hue_ok(&self, h: u8) -> bool {
        match self.hue {
            None => true,
            Some((lo, hi)) if lo <= hi => (lo..=hi).contains(&h),
            Some((lo, hi)) => h >= lo || h <= hi,
        }
    }

    /// The segmentation score of a pixel: its saturation when hue and value pass, else 0.
    #[inline]
    pub fn score(&self, hsv: [u8; 3]) -> u8 {
        if hsv[2] >= self.v_min && self.hue_ok(hsv[0]) {
            hsv[1]
        } else {
            0
        }
    }

    /// Whether a pixel passes all three tests.
    #[inline]
    pub fn accepts(&self, hsv: [u8; 3]) -> bool {
        hsv[1] >= self.s_min && self.score(hsv) >= self.s_min
    }
}

/// Otsu's threshold of a 256-bin histogram: the level `t` maximising the between-class variance
/// of `{< t}` and `{>= t}`.
pub fn otsu_threshold(hist: &[u64; 256]) -> u8 {
    let total: u64 = hist.iter().sum();
    let sum_all: f64 = hist
        .iter()
        .enumerate()
        .map(|(i, &c)| i as f64 * c as f64)
        .sum();
    let (mut w0, mut sum0) = (0u64, 0.0);
    let (mut best, mut best_t) = (-1.0, 0u8);
    for t in 1..256 {
        w0 += hist[t - 1];
        sum0 += (t - 1) as f64 * hist[t - 1] as f64;
        let w1 = total - w0;
        if w0 == 0 || w1 == 0 {
            continue;
        }
        let m0 = sum0 / w0 as f64;
        let m1 = (sum_all - sum0) / w1 as f64;
        let var = w0 as f64 * w1 as f64 * (m0 - m1) * (m0 - m1);
        if var > best {
            best = var;
            best_t = t as u8;
        }
    }
    best_t
}

/// A blob candidate from the strided pass, in full-resolution pixels.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Coarse {
    pub area_px: usize,
    /// Inclusive bounding box, already widened by one stride.
    pub bbox: (u32, u32, u32, u32),
}

/// HSV of every `stride`-th pixel of every `stride`-th row: `(pixels, grid width, grid height)`.
pub(crate) fn strided_hsv(img: &RgbImage, stride: u32) -> (Vec<[u8; 3]>, usize, usize) {
    let (w, h) = (img.width(), img.height());
    let gw = w.div_ceil(stride) as usize;
    let gh = h.div_ceil(stride) as usize;
    let raw = img.as_raw();
    let mut out = Vec::with_capacity(gw * gh);
    for gy in 0..gh {
        let row = gy * stride as usize * w as usize;
        for gx in 0..gw {
            let i = 3 * (row + gx * stride as usize);
            out.push(rgb_to_hsv([raw[i], raw[i + 1], raw[i + 2]]));
        }
    }
    (out, gw, gh)
}

/// Finds candidate blobs on the strided grid of [`strided_hsv`].
pub(crate) fn coarse_blobs(
    grid: &(Vec<[u8; 3]>, usize, usize),
    img_w: u32,
    img_h: u32,
    gate: &HsvGate,
    stride: u32,
) -> Vec<Coarse> {
    let (hsv, gw, gh) = grid;
    let mask: Vec<bool> = hsv.iter().map(|p| gate.accepts(*p)).collect();
    let (_, comps) = label(&mask, *gw, *gh);
    let s = stride as usize;
    comps
        .into_iter()
        .map(|c| Coarse {
            area_px: c.area * s * s,
            bbox: (
                (c.bbox.0 * stride).saturating_sub(stride),
                (c.bbox.1 * stride).saturating_sub(stride),
                ((c.bbox.2 + 1) * stride).min(img_w - 1),
                ((c.bbox.3 + 1) * stride).min(img_h - 1),
            ),
        })
        .collect()
}

/// The saturation histogram of the strided samples with `V >= v_min` (for [`ColorTarget::Auto`]).
pub(crate) fn saturation_histogram(hsv: &[[u8; 3]], v_min: u8) -> [u64; 256] {
    let mut hist = [0u64; 256];
    for p in hsv.iter().filter(|p| p[2] >= v_min) {
        hist[p[1] as usize] += 1;
    }
    hist
}

/// A blob at full resolution inside a region of interest.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Blob {
    /// Region of interest origin in the image.
    pub x0: u32,
    /// Region of interest origin in the image.
    pub y0: u32,
    /// Region width.
    pub w: usize,
    /// Region height.
    pub h: usize,
    /// Blob membership inside the region.
    pub mask: Vec<bool>,
    /// Segmentation score (gated saturation) inside the region.
    pub score: Vec<u8>,
    /// The level the mask was cut at: pixels with `score >= level` are in.
    pub level: u8,
    /// Pixel count.
    pub area_px: usize,
    /// Inclusive bounding box in image pixels.
    pub bbox: (u32, u32, u32, u32),
    /// Whether any blob pixel lies on the image's outermost rows or columns.
    pub touches_border: bool,
    /// The gate used (with the blob's hue filled in for Auto).
    pub gate: HsvGate,
}

fn median_u8(values: impl Iterator<Item = u8>) -> Option<u8> {
    let mut hist = [0usize; 256];
    let mut n = 0;
    for v in values {
        hist[v as usize] += 1;
        n += 1;
    }
    if n == 0 {
        return None;
    }
    let mut acc = 0;
    for (i, c) in hist.iter().enumerate() {
        acc += c;
        if 2 * acc >= n {
            return Some(i as u8);
        }
    }
    None
}

/// Dominant hue (peak of a 180-bin histogram smoothed over +-3 bins, circular).
fn dominant_hue(hues: impl Iterator<Item = u8>) -> u8 {
    let mut hist = [0usize; 180];
    for h in hues {
        hist[(h as usize).min(179)] += 1;
    }
    (0i32..180)
        .max_by_key(|&i| {
            (-3i32..=3)
                .map(|d| hist[((i + d).rem_euclid(180)) as usize])
                .sum::<usize>()
        })
        .unwrap_or(0) as u8
}

/// Re-segments the region `bbox` (widened by `margin`) at full resolution and returns its largest
/// blob, cut at the level half-way between the blob's and the background's median score.
pub(crate) fn refine(
    img: &RgbImage,
    gate: &HsvGate,
    bbox: (u32, u32, u32, u32),
    margin: u32,
) -> Option<Blob> {
    let (iw, ih) = (img.width(), img.height());
    let x0 = bbox.0.saturating_sub(margin);
    let y0 = bbox.1.saturating_sub(margin);
    let x1 = (bbox.2 + margin).min(iw - 1);
    let y1 = (bbox.3 + margin).min(ih - 1);
    let (w, h) = ((x1 - x0 + 1) as usize, (y1 - y0 + 1) as usize);
    let raw = img.as_raw();
    let mut hsv = Vec::with_capacity(w * h);
    for y in y0..=y1 {
        let row = 3 * (y as usize * iw as usize);
        for x in x0..=x1 {
            let i = row + 3 * x as usize;
            hsv.push(rgb_to_hsv([raw[i], raw[i + 1], raw[i + 2]]));
        }
    }
    let first: Vec<bool> = hsv.iter().map(|p| gate.accepts(*p)).collect();
    let (labels, comps) = label(&first, w, h);
    let big = comps.iter().max_by_key(|c| c.area)?;
    let mut gate = *gate;
    if gate.hue.is_none() {
        let hue = dominant_hue(
            labels
                .iter()
                .zip(&hsv)
                .filter(|(l, _)| **l == big.label)
                .map(|(_, p)| p[0]),
        );
        gate.hue = Some((
            (hue as i32 - 15).rem_euclid(180) as u8,
            ((hue as i32 + 15).rem_euclid(180)) as u8,
        ));
    }
    let score: Vec<u8> = hsv.iter().map(|p| gate.score(*p)).collect();
    let s_in = median_u8(
        labels
            .iter()
            .zip(&score)
            .filter(|(l, _)| **l == big.label)
            .map(|(_, s)| *s),
    )?;
    let s_out = median_u8(
        first
            .iter()
            .zip(&score)
            .filter(|(m, _)| !**m)
            .map(|(_, s)| *s),
    )
    .unwrap_or(0);
    let level_f = (f64::from(s_in) + f64::from(s_out)) / 2.0;
    let level = (level_f.ceil() as u8).max(gate.s_min);
    let second: Vec<bool> = score.iter().map(|&s| s >= level).collect();
    let (labels, comps) = label(&second, w, h);
    let best = comps.iter().max_by_key(|c| c.area)?;
    let mask: Vec<bool> = labels.iter().map(|&l| l == best.label).collect();
    let bbox = (
        best.bbox.0 + x0,
        best.bbox.1 + y0,
        best.bbox.2 + x0,
        best.bbox.3 + y0,
    );
    let touches_border = bbox.0 == 0 || bbox.1 == 0 || bbox.2 == iw - 1 || bbox.3 == ih - 1;
    Some(Blob {
        x0,
        y0,
        w,
        h,
        mask,
        score,
        level,
        area_px: best.area,
        bbox,
        touches_border,
        gate,
    })
}
