//! A small ray-casting renderer that draws shaded boxes on a textured table as a given camera
//! sees them (with its lens distortion), then blurs and adds noise, so that tests, benchmarks
//! and examples know the ground truth of every image they feed to [`crate::locate`].
//!
//! Silhouette pixels are supersampled (`supersample`^2 stratified rays), so edges carry the
//! area-weighted colour a real sensor would integrate; everything else takes one ray per pixel.
//!
//! ```
//! use cube_vision::render::{self, ViewSpec};
//! let scene = render::random_scene(&ViewSpec { tilt_deg: 20.0, ..ViewSpec::default() }, 7);
//! let img = render::render(&scene);
//! assert_eq!((img.width(), img.height()), (1280, 800));
//! ```

#![allow(non_snake_case)]

use crate::camera::{Camera, Distortion, Intrinsics, look_at};
use image::RgbImage;
use nalgebra::{Isometry3, Point3, Vector2, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A box with vertical sides: yaw about the world z axis, centre and half extents in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solid {
    /// Centre of the box in W, metres.
    pub p_WCentre: Point3<f64>,
    /// Rotation about the world z axis, radians.
    pub yaw: f64,
    /// Half extents along the box's own x, y, z axes, metres.
    pub half_extents: Vector3<f64>,
    /// Albedo (the colour under full, perpendicular light).
    pub rgb: [u8; 3],
}

impl Solid {
    /// A cube of edge `size` (m) resting on the table plane `z_W = table_z`, centred at `(x, y)`.
    pub fn cube_on_table(x: f64, y: f64, yaw: f64, size: f64, table_z: f64, rgb: [u8; 3]) -> Self {
        Self {
            p_WCentre: Point3::new(x, y, table_z + 0.5 * size),
            yaw,
            half_extents: Vector3::repeat(0.5 * size),
            rgb,
        }
    }

    /// Nearest hit of the ray `o + t d` (t > 1e-9) with this box: `(t, face index 0..6, n_W)`.
    fn hit(&self, o: &Point3<f64>, d: &Vector3<f64>) -> Option<(f64, u8, Vector3<f64>)> {
        let (s, c) = self.yaw.sin_cos();
        // Into the box frame (rotation by -yaw about z).
        let q = o - self.p_WCentre;
        let ob = [c * q.x + s * q.y, -s * q.x + c * q.y, q.z];
        let db = [c * d.x + s * d.y, -s * d.x + c * d.y, d.z];
        let h = [
            self.half_extents.x,
            self.half_extents.y,
            self.half_extents.z,
        ];
        let (mut tmin, mut tmax) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut axis = 0usize;
        let mut sign = 1.0;
        for k in 0..3 {
            if db[k].abs() < 1e-15 {
                if ob[k].abs() > h[k] {
                    return None;
                }
                continue;
            }
            let t1 = (-h[k] - ob[k]) / db[k];
            let t2 = (h[k] - ob[k]) / db[k];
            let (tn, tf, sg) = if t1 < t2 {
                (t1, t2, -1.0)
            } else {
                (t2, t1, 1.0)
            };
            if tn > tmin {
                tmin = tn;
                axis = k;
                sign = sg;
            }
            tmax = tmax.min(tf);
        }
        if tmin > tmax || tmin <= 1e-9 {
            return None;
        }
        let nb = match axis {
            0 => Vector3::new(sign, 0.0, 0.0),
            1 => Vector3::new(0.0, sign, 0.0),
            _ => Vector3::new(0.0, 0.0, sign),
        };
        let n_W = Vector3::new(c * nb.x - s * nb.y, s * nb.x + c * nb.y, nb.z);
        let face = (axis as u8) * 2 + u8::from(sign > 0.0);
        Some((tmin, face, n_W))
    }
}

/// The table: the plane `z_W = z` with a procedural wood-like texture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table {
    /// Height of the table plane in W, metres.
    pub z: f64,
    /// Mean albedo. Grey (`r = g = b`) gives a background with exactly zero saturation.
    pub rgb: [f64; 3],
    /// Relative amplitude of the texture, 0 (flat) to 1.
    pub contrast: f64,
}

/// Directional light plus ambient; colours scale with `ambient + diffuse * max(0, n . l)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    /// Unit direction towards the light, in W.
    pub towards_light_W: Vector3<f64>,
    /// Diffuse gain.
    pub diffuse: f64,
    /// Ambient gain.
    pub ambient: f64,
}

/// Sensor noise: zero-mean Gaussian with standard deviation `sigma` (8-bit levels).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    /// Standard deviation in 8-bit levels.
    pub sigma: f64,
    /// Independent noise per channel (adds colour noise, hence saturation, to a grey table) when
    /// true; the same value on all three channels (luminance noise only) when false.
    pub per_channel: bool,
}

/// Everything [`render`] needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The camera, including its pose and distortion.
    pub camera: Camera,
    /// The table.
    pub table: Table,
    /// The boxes on the table; by convention the first is the cube to locate.
    pub solids: Vec<Solid>,
    /// The light.
    pub light: Light,
    /// Standard deviation of the Gaussian blur applied after rendering, pixels (0 = none).
    pub blur_sigma_px: f64,
    /// Sensor noise added after the blur.
    pub noise: Noise,
    /// Rays per axis on silhouette and face-edge pixels (1 = no anti-aliasing).
    pub supersample: u32,
    /// Seed of the noise.
    pub seed: u64,
}

/// A 1280x800 camera resembling Baxter's hand camera (fx = fy = 406 px, mild barrel
/// distortion) at pose `X_WC`.
pub fn hand_camera(X_WC: Isometry3<f64>) -> Camera {
    Camera::new(
        1280,
        800,
        Intrinsics {
            fx: 406.0,
            fy: 406.0,
            cx: 641.3,
            cy: 398.2,
            skew: 0.0,
        },
        Distortion {
            k1: -0.045,
            k2: 0.012,
            p1: 0.0006,
            p2: -0.0004,
            k3: -0.002,
        },
        X_WC,
    )
    .expect("constant camera parameters are valid")
}

#[derive(Clone, Copy)]
struct Hit {
    id: u16,
    rgb: [f64; 3],
}

fn table_texture(x: f64, y: f64) -> f64 {
    use std::f64::consts::TAU;
    // Wood-like grain: stretched sinusoid warped by a slow wave, plus a finer cross pattern.
    let grain =
        (TAU * (x / 0.021 + 0.9 * (TAU * y / 0.17).sin() + 0.3 * (TAU * y / 0.043).sin())).sin();
    let fine =
        (TAU * (0.7 * x + 0.3 * y) / 0.0073).sin() * (TAU * (0.2 * x - 0.8 * y) / 0.0111).sin();
    (0.65 * grain + 0.35 * fine).clamp(-1.0, 1.0)
}

fn trace(scene: &Scene, o: &Point3<f64>, d: &Vector3<f64>) -> Hit {
    let l = &scene.light;
    let mut best: Option<(f64, usize, u8, Vector3<f64>)> = None;
    for (i, s) in scene.solids.iter().enumerate() {
        if let Some((t, f, n)) = s.hit(o, d)
            && best.is_none_or(|b| t < b.0)
        {
            best = Some((t, i, f, n));
        }
    }
    if let Some((_, i, f, n)) = best {
        let g = l.ambient + l.diffuse * n.dot(&l.towards_light_W).max(0.0);
        let a = scene.solids[i].rgb;
        return Hit {
            id: 1 + (i as u16) * 8 + u16::from(f),
            rgb: a.map(|c| f64::from(c) * g),
        };
    }
    if d.z.abs() > 1e-12 {
        let t = (scene.table.z - o.z) / d.z;
        if t > 0.0 {
            let p = o + d * t;
            let shadowed = scene
                .solids
                .iter()
                .any(|s| s.hit(&p, &l.towards_light_W).is_some());
            let lit = if shadowed {
                0.0
            } else {
                l.diffuse * l.towards_light_W.z.max(0.0)
            };
            let g = (l.ambient + lit) * (1.0 + scene.table.contrast * table_texture(p.x, p.y));
            return Hit {
                id: 0,
                rgb: scene.table.rgb.map(|c| c * g),
            };
        }
    }
    // Beyond the table's horizon: a dark, neutral (zero-saturation) background.
    Hit {
        id: u16::MAX,
        rgb: [20.0, 20.0, 20.0],
    }
}

fn cast(scene: &Scene, u: f64, v: f64) -> Hit {
    let cam = &scene.camera;
    match cam.ray_W(nalgebra::Point2::new(u, v)) {
        Ok((o, d)) => trace(scene, &o, &d),
        Err(_) => Hit {
            id: u16::MAX,
            rgb: [0.0; 3],
        },
    }
}

/// Renders the scene: an RGB image of the camera's size.
pub fn render(scene: &Scene) -> RgbImage {
    let (w, h) = (
        scene.camera.width() as usize,
        scene.camera.height() as usize,
    );
    let mut ids = vec![0u16; w * h];
    let mut buf = vec![[0.0f64; 3]; w * h];
    for y in 0..h {
        for x in 0..w {
            let hit = cast(scene, x as f64, y as f64);
            ids[y * w + x] = hit.id;
            buf[y * w + x] = hit.rgb;
        }
    }
    let n = scene.supersample.max(1) as usize;
    if n > 1 {
        for y in 0..h {
            for x in 0..w {
                let id = ids[y * w + x];
                let mut edge = false;
                for (dx, dy) in [
                    (-1i64, 0i64),
                    (1, 0),
                    (0, -1),
                    (0, 1),
                    (-1, -1),
                    (1, 1),
                    (-1, 1),
                    (1, -1),
                ] {
                    let (xx, yy) = (x as i64 + dx, y as i64 + dy);
                    if xx >= 0
                        && yy >= 0
                        && (xx as usize) < w
                        && (yy as usize) < h
                        && ids[yy as usize * w + xx as usize] != id
                    {
                        edge = true;
                        break;
                    }
                }
                if !edge {
                    continue;
                }
                let mut acc = [0.0; 3];
                for j in 0..n {
                    for i in 0..n {
                        let u = x as f64 - 0.5 + (i as f64 + 0.5) / n as f64;
                        let v = y as f64 - 0.5 + (j as f64 + 0.5) / n as f64;
                        let c = cast(scene, u, v).rgb;
                        for k in 0..3 {
                            acc[k] += c[k];
                        }
                    }
                }
                buf[y * w + x] = acc.map(|a| a / (n * n) as f64);
            }
        }
    }
    if scene.blur_sigma_px > 0.0 {
        gaussian_blur(&mut buf, w, h, scene.blur_sigma_px);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(scene.seed);
    let mut img = RgbImage::new(w as u32, h as u32);
    for (p, c) in img.pixels_mut().zip(buf.iter()) {
        let mut c = *c;
        if scene.noise.sigma > 0.0 {
            if scene.noise.per_channel {
                for ch in &mut c {
                    *ch += scene.noise.sigma * gauss(&mut rng);
                }
            } else {
                let e = scene.noise.sigma * gauss(&mut rng);
                for ch in &mut c {
                    *ch += e;
                }
            }
        }
        p.0 = c.map(|v| v.round().clamp(0.0, 255.0) as u8);
    }
    img
}

fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    // Box-Muller; u1 in (0, 1] keeps the log finite.
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn gaussian_blur(buf: &mut [[f64; 3]], w: usize, h: usize, sigma: f64) {
    let r = (3.0 * sigma).ceil() as i64;
    let mut k: Vec<f64> = (-r..=r)
        .map(|i| (-(i * i) as f64 / (2.0 * sigma * sigma)).exp())
        .collect();
    let s: f64 = k.iter().sum();
    k.iter_mut().for_each(|v| *v /= s);
    let mut tmp = vec![[0.0; 3]; w * h];
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0.0; 3];
            for (i, kv) in k.iter().enumerate() {
                let xx = (x as i64 + i as i64 - r).clamp(0, w as i64 - 1) as usize;
                let c = buf[y * w + xx];
                for ch in 0..3 {
                    acc[ch] += kv * c[ch];
                }
            }
            tmp[y * w + x] = acc;
        }
    }
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0.0; 3];
            for (i, kv) in k.iter().enumerate() {
                let yy = (y as i64 + i as i64 - r).clamp(0, h as i64 - 1) as usize;
                let c = tmp[yy * w + x];
                for ch in 0..3 {
                    acc[ch] += kv * c[ch];
                }
            }
            buf[y * w + x] = acc;
        }
    }
}

/// Parameters of [`random_scene`]: the protocol of the accuracy sweeps.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewSpec {
    /// Angle between the optical axis and straight down, degrees.
    pub tilt_deg: f64,
    /// Range of camera-to-cube distances, metres.
    pub distance_m: (f64, f64),
    /// Cube edge length, metres.
    pub cube_size: f64,
    /// Cube albedo.
    pub cube_rgb: [u8; 3],
    /// Table height in W, metres.
    pub table_z: f64,
    /// Table albedo (grey keeps the background at zero saturation, which the course's threshold
    /// loop needs).
    pub table_rgb: [f64; 3],
    /// Add a differently coloured box near the cube.
    pub distractor: bool,
    /// Blur sigma, pixels.
    pub blur_sigma_px: f64,
    /// Sensor noise.
    pub noise: Noise,
}

impl Default for ViewSpec {
    fn default() -> Self {
        Self {
            tilt_deg: 20.0,
            distance_m: (0.4, 0.8),
            cube_size: 0.05,
            cube_rgb: [200, 30, 35],
            table_z: 0.0,
            table_rgb: [150.0, 150.0, 150.0],
            distractor: false,
            blur_sigma_px: 0.7,
            noise: Noise {
                sigma: 2.0,
                per_channel: false,
            },
        }
    }
}

/// A random view of a cube (uniform yaw, position near the origin) from a hand camera at the
/// given tilt, distance drawn uniformly from `spec.distance_m`, the cube placed anywhere within
/// the central 60% of the image, random light. The cube is `solids[0]`. Same seed, same scene.
pub fn random_scene(spec: &ViewSpec, seed: u64) -> Scene {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let s = spec.cube_size;
    let (x, y) = (rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1));
    let yaw: f64 = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    let cube = Solid::cube_on_table(x, y, yaw, s, spec.table_z, spec.cube_rgb);
    let dist = rng.random_range(spec.distance_m.0..=spec.distance_m.1);
    let az: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    let tilt = spec.tilt_deg.to_radians();
    let p_WCubeTop = Point3::new(x, y, spec.table_z + s);
    // Optical axis exactly `tilt` from straight down; the cube lands anywhere in the central 60%
    // of the image (normalised coordinates below), `dist` away along its own ray.
    let z_C_W = -Vector3::new(tilt.sin() * az.cos(), tilt.sin() * az.sin(), tilt.cos());
    let roll: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    let hint = Vector3::new(roll.cos(), roll.sin(), 0.3);
    let X_0 = look_at(&Point3::origin(), &Point3::from(z_C_W), &hint)
        .expect("hint is never parallel to the axis");
    let n = Vector2::new(
        rng.random_range(-0.3..0.3) * 640.0 / 406.0,
        rng.random_range(-0.3..0.3) * 400.0 / 406.0,
    );
    let ray_W = X_0.rotation * Vector3::new(n.x, n.y, 1.0).normalize();
    let p_WCam = p_WCubeTop - ray_W * dist;
    let X_WC = Isometry3::from_parts(nalgebra::Translation3::from(p_WCam.coords), X_0.rotation);
    let mut solids = vec![cube];
    if spec.distractor {
        let a: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let r = rng.random_range(2.0 * s..3.5 * s);
        solids.push(Solid {
            p_WCentre: Point3::new(x + r * a.cos(), y + r * a.sin(), spec.table_z + 0.4 * s),
            yaw: rng.random_range(0.0..1.5),
            half_extents: Vector3::new(0.6 * s, 0.35 * s, 0.4 * s),
            rgb: [40, 70, 190],
        });
    }
    let la: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    let le: f64 = rng.random_range(0.6..1.3);
    Scene {
        camera: hand_camera(X_WC),
        table: Table {
            z: spec.table_z,
            rgb: spec.table_rgb,
            contrast: 0.25,
        },
        solids,
        light: Light {
            towards_light_W: Vector3::new(le.cos() * la.cos(), le.cos() * la.sin(), le.sin()),
            diffuse: rng.random_range(0.5..0.8),
            ambient: rng.random_range(0.3..0.5),
        },
        blur_sigma_px: spec.blur_sigma_px,
        noise: spec.noise,
        supersample: 4,
        seed: seed ^ 0x9E37_79B9_7F4A_7C15,
    }
}
