//! Golden tests against OpenCV reference data produced by `scripts/cube_vision_golden.py`.

use cube_vision::canny::canny;
use cube_vision::corners::{corner_sub_pix, good_features_to_track};
use cube_vision::hsv::{convert_image, rgb_to_hsv};

fn data(name: &str) -> String {
    format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// OpenCV's documented 8-bit BGR2HSV formula, written independently of the crate (float tables
/// with round-half-even, the sector chosen by comparisons) to check all 2^24 colours.
fn opencv_formula(r: u8, g: u8, b: u8) -> [u8; 3] {
    let (r, g, b) = (i64::from(r), i64::from(g), i64::from(b));
    let v = r.max(g).max(b);
    let diff = v - r.min(g).min(b);
    let sdiv = if v == 0 {
        0
    } else {
        (f64::from(255 << 12) / v as f64).round_ties_even() as i64
    };
    let hdiv = if diff == 0 {
        0
    } else {
        (f64::from(180 << 12) / (6.0 * diff as f64)).round_ties_even() as i64
    };
    let s = (diff * sdiv + 2048) >> 12;
    let num = if v == r {
        g - b
    } else if v == g {
        b - r + 2 * diff
    } else {
        r - g + 4 * diff
    };
    let mut h = (num * hdiv + 2048) >> 12;
    if h < 0 {
        h += 180;
    }
    [h as u8, s as u8, v as u8]
}

#[test]
fn hsv_all_2_pow_24_colours_match_the_formula_and_opencv_checksum() {
    let expected: u64 = std::fs::read_to_string(data("hsv_checksum.txt"))
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    let mut checksum = 0u64;
    let mut mismatches = 0u32;
    for i in 0u32..1 << 24 {
        let (r, g, b) = ((i >> 16) as u8, (i >> 8) as u8, i as u8);
        let got = rgb_to_hsv([r, g, b]);
        if got != opencv_formula(r, g, b) {
            mismatches += 1;
        }
        let packed = u64::from(got[0]) + 256 * u64::from(got[1]) + 65536 * u64::from(got[2]);
        checksum = checksum.wrapping_add(packed.wrapping_mul(2 * u64::from(i) + 1));
    }
    assert_eq!(mismatches, 0);
    assert_eq!(
        checksum, expected,
        "HSV of some colour differs from OpenCV's"
    );
}

#[test]
fn hsv_matches_opencv_on_sampled_colours() {
    let text = std::fs::read_to_string(data("hsv_samples.txt")).unwrap();
    let mut n = 0;
    for line in text.lines() {
        let v: Vec<u8> = line
            .split_whitespace()
            .map(|t| t.parse().unwrap())
            .collect();
        assert_eq!(
            rgb_to_hsv([v[0], v[1], v[2]]),
            [v[3], v[4], v[5]],
            "rgb {:?}",
            &v[..3]
        );
        n += 1;
    }
    assert_eq!(n, 4000);
}

#[test]
fn hsv_matches_opencv_on_images() {
    for k in 0..2 {
        let img = image::open(data(&format!("colour_{k}.png")))
            .unwrap()
            .to_rgb8();
        let want = image::open(data(&format!("colour_{k}_hsv.png")))
            .unwrap()
            .to_rgb8();
        let got = convert_image(&img);
        assert_eq!((got.width, got.height), (64, 48));
        for (g, w) in got.data.iter().zip(want.pixels()) {
            assert_eq!(*g, w.0);
        }
        // The red rectangle is in the image and is red.
        let h = got.get(20, 20);
        assert!(h[0] >= 170 || h[0] <= 10, "{h:?}");
    }
}

#[test]
fn canny_matches_opencv_pixel_for_pixel() {
    for k in 0..3 {
        let img = image::open(data(&format!("gray_{k}.png")))
            .unwrap()
            .to_luma8();
        for (lo, hi) in [(50.0, 150.0), (100.0, 200.0)] {
            let want = image::open(data(&format!("gray_{k}_canny_{lo}_{hi}.png")))
                .unwrap()
                .to_luma8();
            let got = canny(&img, lo, hi);
            let edges = want.pixels().filter(|p| p.0[0] == 255).count();
            assert!(edges > 50, "reference has edges");
            let diff = got
                .pixels()
                .zip(want.pixels())
                .filter(|(a, b)| a.0 != b.0)
                .count();
            assert_eq!(
                diff, 0,
                "image {k} thresholds {lo}/{hi}: {diff} of {edges} edge pixels differ"
            );
        }
    }
}

#[test]
fn shi_tomasi_and_subpix_match_opencv() {
    for k in 0..3 {
        let img = image::open(data(&format!("gray_{k}.png")))
            .unwrap()
            .to_luma8();
        let text = std::fs::read_to_string(data(&format!("gray_{k}_corners.txt"))).unwrap();
        let mut want = Vec::new();
        let mut want_sub = Vec::new();
        for line in text.lines() {
            let t: Vec<&str> = line.split_whitespace().collect();
            if t[0] == "subpix" {
                want_sub.push((t[1].parse::<f64>().unwrap(), t[2].parse::<f64>().unwrap()));
            } else {
                want.push((t[0].parse::<f32>().unwrap(), t[1].parse::<f32>().unwrap()));
            }
        }
        let got = good_features_to_track(&img, 25, 0.01, 5.0, 3);
        assert_eq!(got.len(), want.len(), "image {k}");
        let got_xy: Vec<(f32, f32)> = got.iter().map(|c| (c.x, c.y)).collect();
        // The strongest corners agree in order; weaker near-ties may swap places.
        assert_eq!(&got_xy[..8], &want[..8], "image {k}");
        for w in &want {
            assert!(
                got_xy.contains(w),
                "image {k}: OpenCV corner {w:?} missing from {got_xy:?}"
            );
        }
        let mut pts: Vec<(f64, f64)> = want
            .iter()
            .map(|&(x, y)| (f64::from(x), f64::from(y)))
            .collect();
        corner_sub_pix(&img, &mut pts, 5, 30, 0.01);
        for (p, w) in pts.iter().zip(&want_sub) {
            assert!(
                (p.0 - w.0).abs() < 0.02 && (p.1 - w.1).abs() < 0.02,
                "image {k}: subpix {p:?} vs OpenCV {w:?}"
            );
        }
    }
}
