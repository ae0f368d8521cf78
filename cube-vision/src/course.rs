//! The course's baseline pipeline, kept faithfully: raise a saturation threshold `t` from 0
//! until the pixels with `S > t` form exactly one 8-connected blob, run Canny on that mask,
//! keep the 4 strongest Shi-Tomasi corners, refine them to sub-pixel, back-project them onto the
//! top-face plane `z = table + size` and average. Its known faults (bottom corners taken for top
//! ones; stopping at `t = 0` when the background has any saturation) are reproduced on purpose.

use crate::camera::Camera;
use crate::canny::canny;
use crate::components::{UnionFind, label};
use crate::corners::{corner_sub_pix, good_features_to_track};
use crate::error::LocateError;
use crate::fit::{cube_corners_W, rigid_fit_2d, square_corner, wrap_quarter_turn};
use crate::hsv::rgb_to_hsv;
use crate::locate::{CubeEstimate, LocateConfig, LocateDebug, Method};
use image::{GrayImage, RgbImage};
use nalgebra::{Point2, Point3, Vector2};

/// Canny thresholds, corner count, quality and spacing of the course's code.
const CANNY_LOW: f64 = 100.0;
const CANNY_HIGH: f64 = 200.0;
const QUALITY: f64 = 0.01;
const MIN_DISTANCE: f64 = 10.0;

/// For every threshold `t` in 0..=255, the number of 8-connected components of `{S > t}`, in
/// one pass: pixels are added in decreasing saturation to a union-find forest, so the sets for
/// all thresholds are prefixes of one order.
pub fn component_counts_by_threshold(sat: &[u8], w: usize, h: usize) -> [usize; 256] {
    let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); 256];
    for (i, &s) in sat.iter().enumerate() {
        if s > 0 {
            buckets[s as usize].push(i as u32);
        }
    }
    let mut uf = UnionFind::new(w * h);
    let mut added = vec![false; w * h];
    let mut count = 0usize;
    let mut counts = [0usize; 256];
    // counts[t] = components of {S > t} = after adding all levels >= t + 1.
    for level in (1..=255usize).rev() {
        for &i in &buckets[level] {
            let i = i as usize;
            added[i] = true;
            count += 1;
            let (x, y) = (i % w, i / w);
            for (dx, dy) in [
                (-1isize, -1isize),
                (0, -1),
                (1, -1),
                (-1, 0),
                (1, 0),
                (-1, 1),
                (0, 1),
                (1, 1),
            ] {
                let (nx, ny) = (x as isize + dx, y as isize + dy);
                if nx < 0 || ny < 0 || nx >= w as isize || ny >= h as isize {
                    continue;
                }
                let j = ny as usize * w + nx as usize;
                if added[j] && uf.union(i as u32, j as u32) {
                    count -= 1;
                }
            }
        }
        counts[level - 1] = count;
    }
    counts[255] = 0;
    counts
}

/// The course's threshold: the smallest `t` with exactly one component in `{S > t}`.
pub fn course_threshold(sat: &[u8], w: usize, h: usize) -> Option<u8> {
    let counts = component_counts_by_threshold(sat, w, h);
    (0..=255u8).find(|&t| counts[t as usize] == 1)
}

/// The course's loop as written: re-label the image for t = 0, 1, ... (slow; for tests).
pub fn course_threshold_naive(sat: &[u8], w: usize, h: usize) -> Option<u8> {
    (0..=255u8).find(|&t| {
        let m: Vec<bool> = sat.iter().map(|&s| s > t).collect();
        label(&m, w, h).1.len() == 1
    })
}

pub(crate) fn course_method(
    image: &RgbImage,
    camera: &Camera,
    config: &LocateConfig,
    debug: Option<&mut LocateDebug>,
) -> Result<CubeEstimate, LocateError> {
    let (w, h) = (image.width() as usize, image.height() as usize);
    let sat: Vec<u8> = image
        .as_raw()
        .chunks_exact(3)
        .map(|p| rgb_to_hsv([p[0], p[1], p[2]])[1])
        .collect();
    let t = course_threshold(&sat, w, h).ok_or_else(|| {
        LocateError::NoBlob("no saturation threshold leaves exactly one blob".into())
    })?;
    let mask_bits: Vec<bool> = sat.iter().map(|&s| s > t).collect();
    let area = mask_bits.iter().filter(|&&m| m).count();
    let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
    for (i, _) in mask_bits.iter().enumerate().filter(|(_, m)| **m) {
        let (x, y) = (i % w, i / w);
        x0 = x0.min(x);
        y0 = y0.min(y);
        x1 = x1.max(x);
        y1 = y1.max(y);
    }
    let bbox = (x0 as u32, y0 as u32, x1 as u32, y1 as u32);
    let mut dbg = debug;
    let mask_img = GrayImage::from_raw(
        w as u32,
        h as u32,
        mask_bits.iter().map(|&m| if m { 255 } else { 0 }).collect(),
    )
    .expect("w * h bytes");
    if let Some(d) = dbg.as_mut() {
        d.mask = Some(mask_img.clone());
    }
    if x0 == 0 || y0 == 0 || x1 == w - 1 || y1 == h - 1 {
        return Err(LocateError::CutByBorder { bbox });
    }
    if area < config.min_area_px {
        return Err(LocateError::NoBlob(format!(
            "the threshold loop stopped at t = {t} with a {area} px blob, expected >= {} px",
            config.min_area_px
        )));
    }
    // Everything outside the blob is zero, so working in its padded bounding box gives the
    // same edges and corners as the full frame, much faster.
    let pad = 12usize;
    let (cx0, cy0) = (x0.saturating_sub(pad), y0.saturating_sub(pad));
    let (cx1, cy1) = ((x1 + pad).min(w - 1), (y1 + pad).min(h - 1));
    let crop = image::imageops::crop_imm(
        &mask_img,
        cx0 as u32,
        cy0 as u32,
        (cx1 - cx0 + 1) as u32,
        (cy1 - cy0 + 1) as u32,
    )
    .to_image();
    let edges = canny(&crop, CANNY_LOW, CANNY_HIGH);
    let found = good_features_to_track(&edges, 4, QUALITY, MIN_DISTANCE, 3);
    if let Some(d) = dbg {
        let mut e = GrayImage::new(w as u32, h as u32);
        image::imageops::replace(&mut e, &edges, cx0 as i64, cy0 as i64);
        d.edges = Some(e);
    }
    if found.len() < 4 {
        return Err(LocateError::TooFewCorners {
            found: found.len(),
            needed: 4,
        });
    }
    let mut pts: Vec<(f64, f64)> = found
        .iter()
        .map(|c| (f64::from(c.x), f64::from(c.y)))
        .collect();
    corner_sub_pix(&crop, &mut pts, 5, 30, 0.01);
    let corners_px: Vec<Point2<f64>> = pts
        .iter()
        .map(|p| Point2::new(p.0 + cx0 as f64, p.1 + cy0 as f64))
        .collect();
    let z_top = config.table_z + config.cube_size;
    let mut on_plane = Vec::with_capacity(4);
    for p in &corners_px {
        let q = camera
            .intersect_plane_z(*p, z_top)
            .map_err(|e| LocateError::DegenerateGeometry(e.to_string()))?;
        on_plane.push(q.xy().coords);
    }
    let centre: Vector2<f64> = on_plane.iter().sum::<Vector2<f64>>() / 4.0;
    // Order the points around their centre so they can be matched to a square's corners.
    let mut order: Vec<usize> = (0..4).collect();
    order.sort_by(|&a, &b| {
        let (da, db) = (on_plane[a] - centre, on_plane[b] - centre);
        da.y.atan2(da.x).total_cmp(&db.y.atan2(db.x))
    });
    let obs: Vec<Vector2<f64>> = order.iter().map(|&i| on_plane[i]).collect();
    let model: Vec<Vector2<f64>> = (0..4)
        .map(|j| square_corner(0.0, 0.0, 0.0, config.cube_size, j))
        .collect();
    let (yaw_fit, t_fit, _, scale) = rigid_fit_2d(&model, &obs);
    let yaw = wrap_quarter_turn(yaw_fit);
    let corners = cube_corners_W(centre.x, centre.y, yaw, config.cube_size, config.table_z);
    let top_corners_W = [corners[0], corners[1], corners[2], corners[3]];
    // Residual: detected corners against the fitted known-size square, reprojected.
    let fitted: Vec<Point3<f64>> = (0..4)
        .map(|j| {
            let c = square_corner(t_fit.x, t_fit.y, yaw_fit, config.cube_size, j);
            Point3::new(c.x, c.y, z_top)
        })
        .collect();
    let mut se = 0.0;
    for (k, &i) in order.iter().enumerate() {
        let p = camera.project(&fitted[k])?;
        se += (p - corners_px[i]).norm_squared();
    }
    Ok(CubeEstimate {
        p_WCube: Point3::new(centre.x, centre.y, config.table_z + 0.5 * config.cube_size),
        yaw,
        top_corners_W,
        corners_px,
        residual_px: (se / 4.0).sqrt(),
        edge_length_m: scale * config.cube_size,
        method: Method::Course,
        blob_area_px: area,
    })
}
