//! The entry point: [`locate`] a cube in an image, by the correct contour method or the
//! course's baseline.

#![allow(non_snake_case)]

use crate::camera::Camera;
use crate::contour::{
    blob_colour_direction, convex_hull, simplify_closed, subpixel_boundary_unmixed, trace_outer,
};
use crate::error::LocateError;
use crate::fit::{SilhouetteFit, cube_corners_W, identify_top_face, wrap_quarter_turn};
use crate::segment::{
    Blob, ColorTarget, HsvGate, coarse_blobs, otsu_threshold, refine, saturation_histogram,
    strided_hsv,
};
use image::{GrayImage, RgbImage};
use nalgebra::{Point2, Point3, Vector2};

/// Which pipeline [`locate`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Method {
    /// Colour gating, blob contour, polygon, top-face identification, ray/plane intersection and
    /// a known-size fit of `(x, y, yaw)` refined against the sub-pixel silhouette.
    #[default]
    Contour,
    /// The course's recipe, kept as a baseline: saturation threshold loop, Canny, 4 Shi-Tomasi
    /// corners back-projected onto the top-face plane.
    Course,
}

impl Method {
    /// `"contour"` or `"course"`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Contour => "contour",
            Method::Course => "course",
        }
    }
}

/// What to look for and how.
#[derive(Debug, Clone, PartialEq)]
pub struct LocateConfig {
    /// Cube edge length, metres.
    pub cube_size: f64,
    /// Height of the table plane in W, metres.
    pub table_z: f64,
    /// Cube colour (contour method only: the course method thresholds saturation alone).
    pub color: ColorTarget,
    /// Pipeline.
    pub method: Method,
    /// Minimum blob area, pixels.
    pub min_area_px: usize,
    /// Maximum blob area as a fraction of the image.
    pub max_area_fraction: f64,
    /// Minimum saturation of a cube pixel (OpenCV 0..=255 scale).
    pub s_min: u8,
    /// Minimum value (brightness) of a cube pixel.
    pub v_min: u8,
    /// Pixel stride of the coarse blob search (1 = every pixel).
    pub stride: u32,
}

impl Default for LocateConfig {
    fn default() -> Self {
        Self {
            cube_size: 0.05,
            table_z: 0.0,
            color: ColorTarget::Auto,
            method: Method::Contour,
            min_area_px: 150,
            max_area_fraction: 0.25,
            s_min: 90,
            v_min: 40,
            stride: 4,
        }
    }
}

/// A located cube.
#[derive(Debug, Clone, PartialEq)]
pub struct CubeEstimate {
    /// Centre of the cube in W, metres.
    pub p_WCube: Point3<f64>,
    /// Rotation about the world z axis, radians, in `[-pi/4, pi/4)` (the cube's symmetry).
    pub yaw: f64,
    /// The four top-face corners in W, metres (counter-clockwise seen from above).
    pub top_corners_W: [Point3<f64>; 4],
    /// The corners in the image the estimate rests on, pixels: the projected top-face corners
    /// (contour method) or the four Shi-Tomasi corners (course method).
    pub corners_px: Vec<Point2<f64>>,
    /// Reprojection residual, pixels: RMS distance of the silhouette points from the fitted
    /// cube's outline (contour), or of the corners from the fitted square's (course).
    pub residual_px: f64,
    /// Consistency check: the edge length the image supports when the size is left free,
    /// metres; compare with the known cube size.
    pub edge_length_m: f64,
    /// Which pipeline produced it.
    pub method: Method,
    /// Area of the segmented blob, pixels.
    pub blob_area_px: usize,
}

/// Intermediate results for drawing a debug picture.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LocateDebug {
    /// The segmentation mask (255 = blob), full image size; empty when segmentation failed early.
    pub mask: Option<GrayImage>,
    /// Edge pixels (Canny for the course method, the traced contour for the contour method).
    pub edges: Option<GrayImage>,
    /// The simplified silhouette polygon, pixels (contour method).
    pub polygon_px: Vec<Point2<f64>>,
    /// Sub-pixel silhouette points, pixels (contour method).
    pub boundary_px: Vec<Point2<f64>>,
}

/// Locates the cube.
pub fn locate(
    image: &RgbImage,
    camera: &Camera,
    config: &LocateConfig,
) -> Result<CubeEstimate, LocateError> {
    locate_with_debug(image, camera, config, None)
}

/// Locates the cube and, when `debug` is given, fills it with intermediate results.
pub fn locate_with_debug(
    image: &RgbImage,
    camera: &Camera,
    config: &LocateConfig,
    debug: Option<&mut LocateDebug>,
) -> Result<CubeEstimate, LocateError> {
    check_inputs(image, camera, config)?;
    match config.method {
        Method::Contour => contour_method(image, camera, config, debug),
        Method::Course => crate::course::course_method(image, camera, config, debug),
    }
}

fn check_inputs(image: &RgbImage, camera: &Camera, c: &LocateConfig) -> Result<(), LocateError> {
    if (image.width(), image.height()) != (camera.width(), camera.height()) {
        return Err(LocateError::BadInput(format!(
            "image is {}x{} but the camera is calibrated for {}x{}",
            image.width(),
            image.height(),
            camera.width(),
            camera.height()
        )));
    }
    if !(c.cube_size.is_finite() && c.cube_size > 0.0) {
        return Err(LocateError::BadInput(format!(
            "cube size must be > 0 and finite, got {} m",
            c.cube_size
        )));
    }
    if !c.table_z.is_finite() {
        return Err(LocateError::BadInput(format!(
            "table height must be finite, got {}",
            c.table_z
        )));
    }
    if !(c.max_area_fraction > 0.0 && c.max_area_fraction <= 1.0) {
        return Err(LocateError::BadInput(format!(
            "max_area_fraction must be in (0, 1], got {}",
            c.max_area_fraction
        )));
    }
    if c.stride == 0 || c.stride > 16 {
        return Err(LocateError::BadInput(format!(
            "stride must be in 1..=16, got {}",
            c.stride
        )));
    }
    Ok(())
}

/// RMS silhouette residual below which no further top-face labelling is tried, pixels.
const GOOD_FIT_PX: f64 = 0.5;

/// Candidates below this fraction of the largest candidate's area are clutter, not cubes.
const SMALL_BLOB_RATIO: f64 = 0.25;

/// Segments the image and returns the single cube blob, or the typed reason there is none.
pub(crate) fn find_blob(image: &RgbImage, config: &LocateConfig) -> Result<Blob, LocateError> {
    let stride = config.stride;
    let mut gate = HsvGate {
        hue: config.color.hue_range(),
        s_min: config.s_min,
        v_min: config.v_min,
    };
    let grid = strided_hsv(image, stride);
    if gate.hue.is_none() {
        let hist = saturation_histogram(&grid.0, config.v_min);
        gate.s_min = otsu_threshold(&hist).max(config.s_min);
    }
    let total = image.width() as usize * image.height() as usize;
    let max_area = (config.max_area_fraction * total as f64) as usize;
    let coarse = coarse_blobs(&grid, image.width(), image.height(), &gate, stride);
    let largest_coarse = coarse.iter().map(|c| c.area_px).max().unwrap_or(0);
    let mut blobs: Vec<Blob> = coarse
        .iter()
        .filter(|c| c.area_px * 2 >= config.min_area_px && c.area_px <= 2 * max_area)
        .filter_map(|c| refine(image, &gate, c.bbox, stride + 2))
        .filter(|b| b.area_px >= config.min_area_px && b.area_px <= max_area)
        .collect();
    blobs.sort_by_key(|b| std::cmp::Reverse(b.area_px));
    // Two coarse blobs can refine to the same full-resolution blob.
    blobs.dedup_by(|a, b| a.bbox == b.bbox);
    if let Some(big) = blobs.first().map(|b| b.area_px) {
        blobs.retain(|b| b.area_px as f64 >= SMALL_BLOB_RATIO * big as f64);
    }
    let (inside, cut): (Vec<Blob>, Vec<Blob>) = blobs.into_iter().partition(|b| !b.touches_border);
    match inside.len() {
        1 => Ok(inside.into_iter().next().expect("len 1")),
        0 => match cut.first() {
            Some(b) => Err(LocateError::CutByBorder { bbox: b.bbox }),
            None => Err(LocateError::NoBlob(format!(
                "largest {:?} blob is about {} px, expected {}..={} px",
                config.color, largest_coarse, config.min_area_px, max_area
            ))),
        },
        n => Err(LocateError::SeveralBlobs {
            count: n,
            areas_px: inside.iter().map(|b| b.area_px).collect(),
        }),
    }
}

pub(crate) fn full_mask(image: &RgbImage, blob: &Blob) -> GrayImage {
    let mut m = GrayImage::new(image.width(), image.height());
    for y in 0..blob.h {
        for x in 0..blob.w {
            if blob.mask[y * blob.w + x] {
                m.put_pixel(blob.x0 + x as u32, blob.y0 + y as u32, image::Luma([255]));
            }
        }
    }
    m
}

fn contour_method(
    image: &RgbImage,
    camera: &Camera,
    config: &LocateConfig,
    debug: Option<&mut LocateDebug>,
) -> Result<CubeEstimate, LocateError> {
    let s = config.cube_size;
    let blob = find_blob(image, config)?;
    let chain = trace_outer(&blob.mask, blob.w, blob.h);
    let (ox, oy) = (f64::from(blob.x0), f64::from(blob.y0));
    let rgb: Vec<[u8; 3]> = (0..blob.h)
        .flat_map(|y| {
            (0..blob.w).map(move |x| image.get_pixel(blob.x0 + x as u32, blob.y0 + y as u32).0)
        })
        .collect();
    let face = blob_colour_direction(&blob.mask, &rgb, blob.w, blob.h)
        .ok_or_else(|| LocateError::NoBlob("the cube blob is black".into()))?;
    let boundary: Vec<Point2<f64>> =
        subpixel_boundary_unmixed(&chain, &blob.mask, &rgb, blob.w, blob.h, face)
            .into_iter()
            .map(|p| Point2::new(p.x + ox, p.y + oy))
            .collect();
    let hull = convex_hull(&boundary);
    let tol = (0.04 * (blob.area_px as f64).sqrt()).max(1.5);
    let polygon = simplify_closed(&hull, 4, 6, tol);
    if let Some(d) = debug {
        d.mask = Some(full_mask(image, &blob));
        let mut e = GrayImage::new(image.width(), image.height());
        for &(x, y) in &chain {
            e.put_pixel(blob.x0 + x as u32, blob.y0 + y as u32, image::Luma([255]));
        }
        d.edges = Some(e);
        d.polygon_px = polygon.clone();
        d.boundary_px = boundary.clone();
    }
    if polygon.len() < 4 {
        return Err(LocateError::TooFewCorners {
            found: polygon.len(),
            needed: 4,
        });
    }
    let hyps = identify_top_face(&polygon, camera, s, config.table_z).ok_or_else(|| {
        LocateError::DegenerateGeometry(format!(
            "no silhouette vertex ray meets the planes z = {} m and z = {} m in front of the camera",
            config.table_z,
            config.table_z + s
        ))
    })?;
    let points_n: Vec<Vector2<f64>> = boundary
        .iter()
        .filter_map(|p| camera.pixel_to_normalized(*p).ok())
        .collect();
    let k = camera.intrinsics();
    let fit = SilhouetteFit {
        cam: camera,
        points_n: &points_n,
        table_z: config.table_z,
        f: 0.5 * (k.fx + k.fy),
    };
    // Refine the few best labellings (they differ when vertices are nearly collinear) and
    // keep the one whose model outline explains the silhouette best.
    let mut best: Option<crate::fit::FitResult> = None;
    let mut tried: Vec<[f64; 3]> = Vec::new();
    for h in hyps.iter() {
        if tried.len() >= 4 {
            break;
        }
        let dup = tried.iter().any(|t| {
            (t[0] - h.pose[0]).hypot(t[1] - h.pose[1]) < 0.2 * s
                && wrap_quarter_turn(t[2] - h.pose[2]).abs() < 0.1
        });
        if dup {
            continue;
        }
        tried.push(h.pose);
        if let Some(r) = fit.run([h.pose[0], h.pose[1], h.pose[2], s], false, 30)
            && best.is_none_or(|b| r.cost < b.cost)
        {
            best = Some(r);
        }
        // An outline explained to a fraction of a pixel is the answer; other labellings could
        // only be worse local minima.
        if best.is_some_and(|b| b.rms_px < GOOD_FIT_PX) {
            break;
        }
    }
    let best = best.ok_or_else(|| {
        LocateError::DegenerateGeometry(
            "the silhouette fit found no cube pose in front of the camera".into(),
        )
    })?;
    let free = fit.run(best.params, true, 15);
    let edge_length_m = free.map_or(hyps[0].edge_length_m, |f| f.params[3]);
    let [x, y, yaw, _] = best.params;
    let yaw = wrap_quarter_turn(yaw);
    let corners = cube_corners_W(x, y, yaw, s, config.table_z);
    let top_corners_W = [corners[0], corners[1], corners[2], corners[3]];
    let corners_px = top_corners_W
        .iter()
        .map(|c| camera.project(c))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(CubeEstimate {
        p_WCube: Point3::new(x, y, config.table_z + 0.5 * s),
        yaw,
        top_corners_W,
        corners_px,
        residual_px: best.rms_px,
        edge_length_m,
        method: Method::Contour,
        blob_area_px: blob.area_px,
    })
}
