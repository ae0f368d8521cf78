//! Canny edge detection with OpenCV's semantics (`cv::Canny(src, low, high, 3, false)`):
//! 3x3 Sobel gradients with replicated borders, L1 magnitude `|dx| + |dy|`, non-maximum
//! suppression in four sectors with OpenCV's fixed-point tan(22.5 deg) test and its asymmetric
//! `>` / `>=` comparisons, then hysteresis with 8-connectivity.
//!
//! ```
//! use image::GrayImage;
//! let mut img = GrayImage::new(16, 16);
//! for y in 4..12 { for x in 4..12 { img.put_pixel(x, y, image::Luma([255])); } }
//! let edges = cube_vision::canny::canny(&img, 100.0, 200.0);
//! // As in OpenCV, the edge lands on the dark side of the left step and the bright side of
//! // the right one (the `>` / `>=` asymmetry of the non-maximum suppression).
//! assert_eq!(edges.get_pixel(3, 8)[0], 255);
//! assert_eq!(edges.get_pixel(4, 8)[0], 0);
//! assert_eq!(edges.get_pixel(11, 8)[0], 255);
//! assert_eq!(edges.get_pixel(8, 8)[0], 0); // inside
//! ```

use image::GrayImage;

/// 3x3 Sobel derivatives `(dx, dy)` with replicated borders (as `cv::Sobel(.., CV_16S, .., BORDER_REPLICATE)`).
pub fn sobel_3x3(img: &GrayImage) -> (Vec<i16>, Vec<i16>) {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let p = img.as_raw();
    let at = |x: isize, y: isize| -> i32 {
        let xx = x.clamp(0, w as isize - 1) as usize;
        let yy = y.clamp(0, h as isize - 1) as usize;
        i32::from(p[yy * w + xx])
    };
    let mut dx = vec![0i16; w * h];
    let mut dy = vec![0i16; w * h];
    for y in 0..h as isize {
        for x in 0..w as isize {
            let gx = (at(x + 1, y - 1) + 2 * at(x + 1, y) + at(x + 1, y + 1))
                - (at(x - 1, y - 1) + 2 * at(x - 1, y) + at(x - 1, y + 1));
            let gy = (at(x - 1, y + 1) + 2 * at(x, y + 1) + at(x + 1, y + 1))
                - (at(x - 1, y - 1) + 2 * at(x, y - 1) + at(x + 1, y - 1));
            let i = y as usize * w + x as usize;
            dx[i] = gx as i16;
            dy[i] = gy as i16;
        }
    }
    (dx, dy)
}

/// Canny edges (255 = edge). `low` and `high` are the hysteresis thresholds on the L1 gradient
/// magnitude (swapped when given in the wrong order, floored to integers as OpenCV does).
pub fn canny(img: &GrayImage, low: f64, high: f64) -> GrayImage {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let (mut lo, mut hi) = (low, high);
    if lo > hi {
        std::mem::swap(&mut lo, &mut hi);
    }
    let (lo, hi) = (lo.floor() as i32, hi.floor() as i32);
    let (dx, dy) = sobel_3x3(img);
    let mag: Vec<i32> = dx
        .iter()
        .zip(&dy)
        .map(|(&a, &b)| i32::from(a).abs() + i32::from(b).abs())
        .collect();
    let m_at = |x: isize, y: isize| -> i32 {
        if x < 0 || y < 0 || x >= w as isize || y >= h as isize {
            0
        } else {
            mag[y as usize * w + x as usize]
        }
    };
    const TG22: i64 = 13573; // round(tan(22.5 deg) * 2^15)
    // 0 = candidate, 1 = not an edge, 2 = edge.
    let mut map = vec![1u8; w * h];
    let mut stack: Vec<usize> = Vec::new();
    for y in 0..h as isize {
        for x in 0..w as isize {
            let i = y as usize * w + x as usize;
            let m = mag[i];
            if m <= lo {
                continue;
            }
            let (xs, ys) = (i64::from(dx[i]), i64::from(dy[i]));
            let ax = xs.abs();
            let ay = ys.abs() << 15;
            let tg22x = ax * TG22;
            let keep = if ay < tg22x {
                m > m_at(x - 1, y) && m >= m_at(x + 1, y)
            } else {
                let tg67x = tg22x + (ax << 16);
                if ay > tg67x {
                    m > m_at(x, y - 1) && m >= m_at(x, y + 1)
                } else {
                    let s: isize = if (xs ^ ys) < 0 { -1 } else { 1 };
                    m > m_at(x - s, y - 1) && m > m_at(x + s, y + 1)
                }
            };
            if keep {
                if m > hi {
                    map[i] = 2;
                    stack.push(i);
                } else {
                    map[i] = 0;
                }
            }
        }
    }
    while let Some(i) = stack.pop() {
        let (x, y) = ((i % w) as isize, (i / w) as isize);
        for (ox, oy) in [
            (-1isize, -1isize),
            (0, -1),
            (1, -1),
            (-1, 0),
            (1, 0),
            (-1, 1),
            (0, 1),
            (1, 1),
        ] {
            let (nx, ny) = (x + ox, y + oy);
            if nx < 0 || ny < 0 || nx >= w as isize || ny >= h as isize {
                continue;
            }
            let j = ny as usize * w + nx as usize;
            if map[j] == 0 {
                map[j] = 2;
                stack.push(j);
            }
        }
    }
    let data = map.iter().map(|&v| if v == 2 { 255 } else { 0 }).collect();
    GrayImage::from_raw(w as u32, h as u32, data).expect("buffer has w * h bytes")
}
