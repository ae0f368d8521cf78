//! Shi-Tomasi corners with OpenCV's `goodFeaturesToTrack` semantics, and `cornerSubPix`
//! refinement.
//!
//! `min_eigen_val` follows `cv::cornerMinEigenVal(src, dst, blockSize, 3)`: 3x3 Sobel
//! derivatives scaled by `1 / (4 * blockSize * 255)`, the structure tensor summed (not averaged)
//! over a `blockSize` window, reflect-101 borders, response = the smaller eigenvalue of the
//! tensor halved. `good_features_to_track` keeps responses above `qualityLevel * max`, local maxima
//! of a 3x3 dilation (image border excluded), strongest first (ties: later pixel first), then
//! greedily drops any corner closer than `minDistance` to a stronger kept one.
//!
//! ```
//! use image::GrayImage;
//! let mut img = GrayImage::new(32, 32);
//! for y in 8..24 { for x in 8..24 { img.put_pixel(x, y, image::Luma([200])); } }
//! let c = cube_vision::corners::good_features_to_track(&img, 4, 0.01, 5.0, 3);
//! assert_eq!(c.len(), 4);
//! for p in &c { assert!((p.x - 7.5).abs() < 1.1 || (p.x - 23.5).abs() < 1.1); }
//! ```

use image::GrayImage;

/// A detected corner: pixel position and its min-eigenvalue response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corner {
    /// Column, pixels.
    pub x: f32,
    /// Row, pixels.
    pub y: f32,
    /// Min-eigenvalue response.
    pub response: f32,
}

fn reflect101(i: isize, n: usize) -> usize {
    let n = n as isize;
    if n == 1 {
        return 0;
    }
    let mut i = i;
    while i < 0 || i >= n {
        if i < 0 {
            i = -i;
        }
        if i >= n {
            i = 2 * n - 2 - i;
        }
    }
    i as usize
}

/// The min-eigenvalue response image (row-major, `f32`), as `cv::cornerMinEigenVal` with aperture 3.
pub fn min_eigen_val(img: &GrayImage, block_size: u32) -> Vec<f32> {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let p = img.as_raw();
    let at = |x: isize, y: isize| f32::from(p[reflect101(y, h) * w + reflect101(x, w)]);
    let scale = (1.0 / (4.0 * f64::from(block_size) * 255.0)) as f32;
    let mut cov = vec![[0f32; 3]; w * h];
    for y in 0..h as isize {
        for x in 0..w as isize {
            let gx = (at(x + 1, y - 1) - at(x - 1, y - 1))
                + 2.0 * (at(x + 1, y) - at(x - 1, y))
                + (at(x + 1, y + 1) - at(x - 1, y + 1));
            let gy = (at(x - 1, y + 1) - at(x - 1, y - 1))
                + 2.0 * (at(x, y + 1) - at(x, y - 1))
                + (at(x + 1, y + 1) - at(x + 1, y - 1));
            let (gx, gy) = (gx * scale, gy * scale);
            cov[y as usize * w + x as usize] = [gx * gx, gx * gy, gy * gy];
        }
    }
    let r = (block_size / 2) as isize;
    let mut out = vec![0f32; w * h];
    for y in 0..h as isize {
        for x in 0..w as isize {
            let mut s = [0f32; 3];
            for oy in -r..=r {
                for ox in -r..=r {
                    let c = cov[reflect101(y + oy, h) * w + reflect101(x + ox, w)];
                    s[0] += c[0];
                    s[1] += c[1];
                    s[2] += c[2];
                }
            }
            let (a, b, c) = (s[0] * 0.5, s[1], s[2] * 0.5);
            out[y as usize * w + x as usize] = (a + c) - ((a - c) * (a - c) + b * b).sqrt();
        }
    }
    out
}

/// Strongest corners, OpenCV `goodFeaturesToTrack(img, max_corners, quality_level, min_distance,
/// noArray(), block_size, false)` semantics. `max_corners = 0` means no limit.
pub fn good_features_to_track(
    img: &GrayImage,
    max_corners: usize,
    quality_level: f64,
    min_distance: f64,
    block_size: u32,
) -> Vec<Corner> {
    let (w, h) = (img.width() as usize, img.height() as usize);
    if w < 3 || h < 3 {
        return Vec::new();
    }
    let eig = min_eigen_val(img, block_size);
    let max = eig.iter().copied().fold(f32::MIN, f32::max);
    let thresh = (f64::from(max) * quality_level) as f32;
    let v = |x: usize, y: usize| {
        let e = eig[y * w + x];
        if e > thresh { e } else { 0.0 }
    };
    let mut cand: Vec<(f32, usize)> = Vec::new();
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let e = v(x, y);
            if e == 0.0 {
                continue;
            }
            let mut dil = e;
            for oy in 0..3 {
                for ox in 0..3 {
                    dil = dil.max(v(x + ox - 1, y + oy - 1));
                }
            }
            if e == dil {
                cand.push((e, y * w + x));
            }
        }
    }
    cand.sort_by(|a, b| b.0.total_cmp(&a.0).then(b.1.cmp(&a.1)));
    let mut kept: Vec<Corner> = Vec::new();
    let md2 = (min_distance * min_distance) as f32;
    for (e, i) in cand {
        let (x, y) = ((i % w) as f32, (i / w) as f32);
        if min_distance >= 1.0
            && kept
                .iter()
                .any(|k| (k.x - x).powi(2) + (k.y - y).powi(2) < md2)
        {
            continue;
        }
        kept.push(Corner { x, y, response: e });
        if max_corners > 0 && kept.len() >= max_corners {
            break;
        }
    }
    kept
}

fn bilinear(img: &GrayImage, x: f64, y: f64) -> f64 {
    let (w, h) = (img.width() as isize, img.height() as isize);
    let p = img.as_raw();
    let (fx, fy) = (x.floor(), y.floor());
    let (ax, ay) = (x - fx, y - fy);
    let g =
        |xx: isize, yy: isize| f64::from(p[(yy.clamp(0, h - 1) * w + xx.clamp(0, w - 1)) as usize]);
    let (x0, y0) = (fx as isize, fy as isize);
    (1.0 - ay) * ((1.0 - ax) * g(x0, y0) + ax * g(x0 + 1, y0))
        + ay * ((1.0 - ax) * g(x0, y0 + 1) + ax * g(x0 + 1, y0 + 1))
}

/// Refines corner positions to sub-pixel accuracy in place, as `cv::cornerSubPix(img, corners,
/// Size(half_win, half_win), Size(-1, -1), {max_iter, eps})`: each corner moves to the point
/// where the Gaussian-weighted image gradients in its window are orthogonal to the vectors from
/// it. A corner that would move further than the window is left where it was.
pub fn corner_sub_pix(
    img: &GrayImage,
    corners: &mut [(f64, f64)],
    half_win: u32,
    max_iter: u32,
    eps: f64,
) {
    let wn = half_win as isize;
    let coeff = 1.0 / (f64::from(half_win) * f64::from(half_win));
    let (wf, hf) = (f64::from(img.width()), f64::from(img.height()));
    for c in corners.iter_mut() {
        let start = *c;
        let mut ci = *c;
        for _ in 0..max_iter {
            let (mut a, mut b, mut cc, mut bb1, mut bb2) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for i in -wn..=wn {
                for j in -wn..=wn {
                    let (px, py) = (j as f64, i as f64);
                    let m = (-(px * px) * coeff).exp() * (-(py * py) * coeff).exp();
                    let (x, y) = (ci.0 + px, ci.1 + py);
                    let tgx = bilinear(img, x + 1.0, y) - bilinear(img, x - 1.0, y);
                    let tgy = bilinear(img, x, y + 1.0) - bilinear(img, x, y - 1.0);
                    let (gxx, gxy, gyy) = (tgx * tgx * m, tgx * tgy * m, tgy * tgy * m);
                    a += gxx;
                    b += gxy;
                    cc += gyy;
                    bb1 += gxx * px + gxy * py;
                    bb2 += gxy * px + gyy * py;
                }
            }
            let det = a * cc - b * b;
            if det.abs() <= f64::EPSILON * f64::EPSILON {
                break;
            }
            let s = 1.0 / det;
            let next = (
                ci.0 + cc * s * bb1 - b * s * bb2,
                ci.1 - b * s * bb1 + a * s * bb2,
            );
            let err = (next.0 - ci.0).powi(2) + (next.1 - ci.1).powi(2);
            ci = next;
            if ci.0 < 0.0 || ci.0 >= wf || ci.1 < 0.0 || ci.1 >= hf || err <= eps * eps {
                break;
            }
        }
        if (ci.0 - start.0).abs() > f64::from(half_win)
            || (ci.1 - start.1).abs() > f64::from(half_win)
        {
            ci = start;
        }
        *c = ci;
    }
}
