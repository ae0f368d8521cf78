//! A debug picture: the segmentation mask tinted over the image, the edges, the corners and the
//! fitted cube's wireframe reprojected through the camera.

use crate::camera::Camera;
use crate::fit::cube_corners_W;
use crate::locate::{CubeEstimate, LocateConfig, LocateDebug};
use image::{Rgb, RgbImage};
use nalgebra::Point2;

fn blend(p: &mut Rgb<u8>, c: [u8; 3], a: f32) {
    for (v, c) in p.0.iter_mut().zip(c) {
        *v = (f32::from(*v) * (1.0 - a) + f32::from(c) * a).round() as u8;
    }
}

fn put(img: &mut RgbImage, x: i64, y: i64, c: [u8; 3]) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, Rgb(c));
    }
}

/// Draws a straight segment (no anti-aliasing) between two pixel positions.
pub fn draw_line(img: &mut RgbImage, a: Point2<f64>, b: Point2<f64>, c: [u8; 3]) {
    let n = ((b - a).norm().ceil() as usize).clamp(1, 20_000);
    for i in 0..=n {
        let p = a + (b - a) * (i as f64 / n as f64);
        put(img, p.x.round() as i64, p.y.round() as i64, c);
    }
}

/// Draws a small cross centred on a pixel position.
pub fn draw_cross(img: &mut RgbImage, p: Point2<f64>, half: i64, c: [u8; 3]) {
    let (x, y) = (p.x.round() as i64, p.y.round() as i64);
    for d in -half..=half {
        put(img, x + d, y, c);
        put(img, x, y + d, c);
    }
}

/// The debug picture: mask in translucent magenta, edges in cyan, the silhouette polygon in
/// yellow, corners as green crosses and the fitted cube's 12 edges in red (top face) and orange.
pub fn overlay(
    image: &RgbImage,
    camera: &Camera,
    config: &LocateConfig,
    debug: &LocateDebug,
    estimate: Option<&CubeEstimate>,
) -> RgbImage {
    let mut out = image.clone();
    if let Some(m) = &debug.mask {
        for (p, q) in out.pixels_mut().zip(m.pixels()) {
            if q.0[0] > 0 {
                blend(p, [255, 0, 255], 0.35);
            }
        }
    }
    if let Some(e) = &debug.edges {
        for (p, q) in out.pixels_mut().zip(e.pixels()) {
            if q.0[0] > 0 {
                *p = Rgb([0, 255, 255]);
            }
        }
    }
    let n = debug.polygon_px.len();
    for i in 0..n {
        draw_line(
            &mut out,
            debug.polygon_px[i],
            debug.polygon_px[(i + 1) % n],
            [255, 255, 0],
        );
    }
    if let Some(est) = estimate {
        let yaw = est.yaw;
        let c = cube_corners_W(
            est.p_WCube.x,
            est.p_WCube.y,
            yaw,
            config.cube_size,
            config.table_z,
        );
        let px: Vec<Option<Point2<f64>>> = c.iter().map(|q| camera.project(q).ok()).collect();
        let mut seg = |i: usize, j: usize, col: [u8; 3]| {
            if let (Some(a), Some(b)) = (px[i], px[j]) {
                draw_line(&mut out, a, b, col);
            }
        };
        for k in 0..4 {
            seg(k + 4, (k + 1) % 4 + 4, [255, 140, 0]);
            seg(k, k + 4, [255, 140, 0]);
        }
        for k in 0..4 {
            seg(k, (k + 1) % 4, [255, 0, 0]);
        }
        for p in &est.corners_px {
            draw_cross(&mut out, *p, 5, [0, 255, 0]);
        }
    }
    out
}
