#!/usr/bin/env python3
"""Reference data for cube-vision's golden tests, produced with OpenCV (opencv-python-headless).

Dev script only (never a build, test or runtime dependency). Run from the repository root:

    pip install opencv-python-headless numpy
    python3 scripts/cube_vision_golden.py

Writes into cube-vision/tests/data/:
  hsv_checksum.txt      OpenCV COLOR_BGR2HSV over all 2^24 colours, folded into one checksum:
                        sum_i packed_i * (2 i + 1) mod 2^64, packed = h + 256 s + 65536 v,
                        i = (r << 16) | (g << 8) | b. Odd weights make any single difference show.
  hsv_samples.txt       "r g b h s v" for 4000 colours (edge cases + seeded random ones).
  colour_N.png / colour_N_hsv.png   a small colour image and OpenCV's HSV of it (h, s, v in the
                        PNG's three channels).
  gray_N.png, gray_N_canny_LO_HI.png   grey images and cv2.Canny(img, LO, HI) (L1, aperture 3).
  gray_N_corners.txt    cv2.goodFeaturesToTrack(img, 25, 0.01, 5, blockSize=3): "x y" per line,
                        strongest first; then "subpix x y" from cv2.cornerSubPix(win 5, 30 it, 0.01).
"""
import os
import cv2
import numpy as np

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "cube-vision", "tests", "data")
os.makedirs(OUT, exist_ok=True)


def hsv_reference():
    i = np.arange(1 << 24, dtype=np.uint64)
    r = (i >> 16) & 255
    g = (i >> 8) & 255
    b = i & 255
    bgr = np.stack([b, g, r], -1).astype(np.uint8).reshape(4096, 4096, 3)
    hsv = cv2.cvtColor(bgr, cv2.COLOR_BGR2HSV).reshape(-1, 3).astype(np.uint64)
    packed = hsv[:, 0] + 256 * hsv[:, 1] + 65536 * hsv[:, 2]
    with np.errstate(over="ignore"):
        checksum = int(np.sum(packed * (2 * i + 1), dtype=np.uint64))
    with open(os.path.join(OUT, "hsv_checksum.txt"), "w") as f:
        f.write(f"{checksum}\n")
    rng = np.random.default_rng(7)
    picks = set()
    for v in (0, 1, 2, 127, 128, 254, 255):
        for a in (0, 1, v // 2, max(v - 1, 0), v):
            for c in (0, 1, v // 2, max(v - 1, 0), v):
                for perm in ((v, a, c), (a, v, c), (a, c, v)):
                    picks.add((perm[0] << 16) | (perm[1] << 8) | perm[2])
    while len(picks) < 4000:
        picks.add(int(rng.integers(0, 1 << 24)))
    with open(os.path.join(OUT, "hsv_samples.txt"), "w") as f:
        for k in sorted(picks):
            h, s, v = hsv[k]
            f.write(f"{k >> 16} {(k >> 8) & 255} {k & 255} {h} {s} {v}\n")


def colour_images():
    rng = np.random.default_rng(11)
    for n in range(2):
        h, w = 48, 64
        yy, xx = np.mgrid[0:h, 0:w]
        img = np.zeros((h, w, 3), np.float64)
        img[..., 0] = 128 + 100 * np.sin(xx / 7.0 + n)
        img[..., 1] = 128 + 100 * np.cos(yy / 5.0 - n)
        img[..., 2] = 255 * (xx + yy) / (w + h)
        cv2.rectangle(img, (10 + 5 * n, 8), (30, 30), (30, 40, 210), -1)
        img += rng.normal(0, 6, img.shape)
        bgr = np.clip(np.round(img), 0, 255).astype(np.uint8)
        cv2.imwrite(os.path.join(OUT, f"colour_{n}.png"), bgr)
        # Stored so that reading the PNG as RGB gives (h, s, v): imwrite takes BGR order.
        hsv = cv2.cvtColor(bgr, cv2.COLOR_BGR2HSV)
        cv2.imwrite(os.path.join(OUT, f"colour_{n}_hsv.png"), hsv[..., ::-1].copy())


def gray_images():
    rng = np.random.default_rng(5)
    for n in range(3):
        h, w = 72, 96
        img = np.full((h, w), 90.0)
        yy, xx = np.mgrid[0:h, 0:w]
        img += 20 * np.sin(xx / 9.0) * np.cos(yy / 13.0)
        centre = (48 + 3 * n, 36 - 2 * n)
        box = cv2.boxPoints((centre, (34 - 4 * n, 26 + 3 * n), 17.0 + 23 * n))
        cv2.fillConvexPoly(img, np.round(box).astype(np.int32), 200.0 - 30 * n)
        cv2.circle(img, (15, 15 + 10 * n), 6, 30.0, -1)
        img = cv2.GaussianBlur(img, (0, 0), 0.8 + 0.3 * n)
        img += rng.normal(0, 2.0, img.shape)
        g = np.clip(np.round(img), 0, 255).astype(np.uint8)
        cv2.imwrite(os.path.join(OUT, f"gray_{n}.png"), g)
        for lo, hi in ((50, 150), (100, 200)):
            cv2.imwrite(os.path.join(OUT, f"gray_{n}_canny_{lo}_{hi}.png"), cv2.Canny(g, lo, hi))
        pts = cv2.goodFeaturesToTrack(g, 25, 0.01, 5, blockSize=3, useHarrisDetector=False)
        pts = pts.reshape(-1, 2)
        refined = cv2.cornerSubPix(g, pts.copy().reshape(-1, 1, 2), (5, 5), (-1, -1),
                                   (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 0.01)).reshape(-1, 2)
        with open(os.path.join(OUT, f"gray_{n}_corners.txt"), "w") as f:
            for x, y in pts:
                f.write(f"{x:.1f} {y:.1f}\n")
            for x, y in refined:
                f.write(f"subpix {x:.4f} {y:.4f}\n")


if __name__ == "__main__":
    hsv_reference()
    colour_images()
    gray_images()
    print("wrote", sorted(os.listdir(OUT)))
