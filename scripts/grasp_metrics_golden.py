#!/usr/bin/env python3
"""Golden data for grasp-metrics' exact Ferrari-Canny epsilon: qhull (scipy.spatial.ConvexHull).

Dev script only (never a build or test dependency). It draws random grasps on procedural shapes
(sphere, box, cylinder, ellipsoid), builds the soft-finger wrench generators with the same
conventions as friction-cone (inward normals, Frisvad tangent rule, inscribed k-edge pyramid,
w = [f; ((p - c) x f + s gamma n) / rho], s = +-1), computes their hull with qhull, and writes
grasp-metrics/tests/data/epsilon_golden.txt with the inputs and qhull's answers.

    pip install scipy numpy
    python3 scripts/grasp_metrics_golden.py
"""

import math
import os
import time

import numpy as np
from scipy.spatial import ConvexHull

OUT = os.path.join(os.path.dirname(__file__), "..", "grasp-metrics", "tests", "data", "epsilon_golden.txt")


def frisvad_t1(n):
    if 1.0 + n[2] < 1e-12:
        t1 = np.array([0.0, -1.0, 0.0])
    else:
        a = 1.0 / (1.0 + n[2])
        t1 = np.array([1.0 - n[0] * n[0] * a, -n[0] * n[1] * a, -n[0]])
    t1 = t1 - n * np.dot(n, t1)
    return t1 / np.linalg.norm(t1)


def generators(contacts, mu, k, gamma, c, rho):
    out = []
    for p, n in contacts:
        t1 = frisvad_t1(n)
        t2 = np.cross(n, t1)
        for j in range(k):
            th = 2.0 * math.pi * j / k
            f = mu * math.cos(th) * t1 + mu * math.sin(th) * t2 + n
            tau = np.cross(p - c, f) / rho
            signs = (1.0, -1.0) if gamma > 0 else (0.0,)
            for s in signs:
                out.append(np.concatenate([f, tau + n * (s * gamma / rho)]))
    return np.array(out)


# Procedural shapes: (name, params, surface point and outward normal for a direction).
def sphere_point(r, d):
    d = d / np.linalg.norm(d)
    return r * d, d


def ellipsoid_point(axes, d):
    # Ray from the centre along d hits x^2/a^2 + ... = 1; the outward normal is the gradient.
    d = d / np.linalg.norm(d)
    t = 1.0 / math.sqrt(sum((d[i] / axes[i]) ** 2 for i in range(3)))
    p = t * d
    g = np.array([p[i] / axes[i] ** 2 for i in range(3)])
    return p, g / np.linalg.norm(g)


def box_point(h, d):
    d = d / np.linalg.norm(d)
    t = min(h[i] / abs(d[i]) for i in range(3) if abs(d[i]) > 1e-12)
    p = t * d
    i = int(np.argmax(np.abs(p) / h))
    n = np.zeros(3)
    n[i] = math.copysign(1.0, p[i])
    return p, n


def cylinder_point(r, hh, d):
    d = d / np.linalg.norm(d)
    radial = math.hypot(d[0], d[1])
    t_side = r / radial if radial > 1e-12 else math.inf
    t_cap = hh / abs(d[2]) if abs(d[2]) > 1e-12 else math.inf
    if t_side <= t_cap:
        p = t_side * d
        n = np.array([p[0], p[1], 0.0]) / r
    else:
        p = t_cap * d
        n = np.array([0.0, 0.0, math.copysign(1.0, p[2])])
    return p, n


def random_shape(rng):
    kind = rng.integers(4)
    if kind == 0:
        r = rng.uniform(0.02, 0.06)
        return "sphere", (lambda d: sphere_point(r, d)), r
    if kind == 1:
        h = rng.uniform(0.015, 0.06, size=3)
        return "box", (lambda d: box_point(h, d)), float(np.linalg.norm(h))
    if kind == 2:
        r, hh = rng.uniform(0.015, 0.04), rng.uniform(0.02, 0.07)
        return "cylinder", (lambda d: cylinder_point(r, hh, d)), math.hypot(r, hh)
    axes = rng.uniform(0.015, 0.06, size=3)
    return "ellipsoid", (lambda d: ellipsoid_point(axes, d)), float(max(axes))


def fmt(x):
    return repr(float(x))


def main():
    rng = np.random.default_rng(20261213)
    rows = []
    times = []

    def add(shape, contacts, mu, k, gamma, rho):
        c = np.zeros(3)
        gens = generators(contacts, mu, k, gamma, c, rho)
        t0 = time.perf_counter()
        hull = ConvexHull(gens)
        times.append(time.perf_counter() - t0)
        offsets = -hull.equations[:, -1]
        i = int(np.argmin(offsets))
        eps = offsets[i]
        unique = int(np.sum(np.abs(offsets - eps) <= 1e-9 * max(1.0, abs(eps))) == 1 or np.allclose(
            hull.equations[np.abs(offsets - eps) <= 1e-9, :6], hull.equations[i, :6], atol=1e-9))
        fields = [shape, fmt(mu), str(k), fmt(gamma), fmt(rho), "0.0", "0.0", "0.0", str(len(contacts))]
        for p, n in contacts:
            fields += [fmt(v) for v in p] + [fmt(v) for v in n]
        fields += [fmt(eps), str(len(hull.vertices)), str(len(hull.simplices))]
        fields += [fmt(v) for v in hull.equations[i, :6]] + [str(unique)]
        rows.append(" ".join(fields))

    # 200 random two-finger grasps near antipodal, on random shapes.
    while len(rows) < 200:
        shape, point, rho = random_shape(rng)
        d = rng.normal(size=3)
        p1, n1 = point(d)
        p2, n2 = point(-d + rng.normal(scale=0.25, size=3))
        if np.linalg.norm(p1 - p2) < 1e-6:
            continue
        mu = rng.uniform(0.2, 1.0)
        k = int(rng.choice([4, 6, 8, 8, 8]))
        gamma = rng.uniform(0.02, 0.2) * rho
        add(shape, [(p1, -n1), (p2, -n2)], mu, k, gamma, rho)
    # 20 three-contact grasps without torsion.
    while len(rows) < 220:
        shape, point, rho = random_shape(rng)
        contacts = []
        base = rng.uniform(0, 2 * math.pi)
        for a in range(3):
            th = base + 2 * math.pi * a / 3 + rng.normal(scale=0.2)
            p, n = point(np.array([math.cos(th), math.sin(th), rng.normal(scale=0.3)]))
            contacts.append((p, -n))
        add(shape, contacts, rng.uniform(0.3, 1.0), 8, 0.0, rho)
    # 12 exactly symmetric grasps (many coplanar generators).
    for r in (0.02, 0.035, 0.05):
        for mu, gamma in ((0.5, 0.1), (0.3, 0.05)):
            p1, n1 = sphere_point(r, np.array([1.0, 0.0, 0.0]))
            add("sphere", [(p1, -n1), (-p1, n1)], mu, 8, gamma * r, r)
    for h in ((0.02, 0.03, 0.04), (0.05, 0.02, 0.02)):
        for mu, gamma in ((0.5, 0.1), (0.8, 0.02)):
            hv = np.array(h)
            rho = float(np.linalg.norm(hv))
            p1, n1 = box_point(hv, np.array([1.0, 0.0, 0.0]))
            add("box", [(p1, -n1), (-p1, n1)], mu, 8, gamma * rho, rho)
            p1, n1 = box_point(hv, np.array([0.0, 1.0, 0.0]))
            if len(rows) < 232:
                add("box", [(p1, -n1), (-p1, n1)], mu, 4, gamma * rho, rho)

    with open(OUT, "w") as f:
        f.write("# grasp-metrics golden data: scipy.spatial.ConvexHull (qhull, options Qbb Qc Qz Qx Qt)\n")
        f.write("# written by scripts/grasp_metrics_golden.py; centre of mass at the origin of O\n")
        f.write("# shape mu k gamma rho cx cy cz n [px py pz nx ny nz (inward)]*n eps nverts nsimplices normal[6] unique\n")
        f.write("# eps = min over facets of -offset (negative: origin outside)\n")
        for r in rows:
            f.write(r + "\n")
    t = np.array(times) * 1e6
    print(f"{len(rows)} grasps; qhull median {np.median(t):.0f} us, range {t.min():.0f}-{t.max():.0f} us")


if __name__ == "__main__":
    main()
