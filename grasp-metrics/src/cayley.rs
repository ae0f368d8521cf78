//! The hull of a two-set Minkowski sum through its Cayley embedding.
//!
//! The facets of `conv(A + B)` in R^6 are the mid-slices of the facets of the Cayley polytope
//! `C = conv(A x {0} u B x {1})` in R^7 that meet both ends: a facet of `C` with normal
//! `(u, tau)` and offset `c` supports `A` at `h_A(u) = c` and `B` at `h_B(u) = c - tau`, so
//! `u . w <= 2c - tau` supports the sum, and the faces it touches, `F_A(u) + F_B(u)`, span a
//! hyperplane exactly when the face of `C` is a facet. `C` has `|A| + |B|` points where the sum
//! has `|A| |B|`, and a facet `F + G` of the sum, with up to `|F| |G|` vertices to triangulate,
//! is a facet of `C` with `|F| + |G|`: for two soft contacts (17 points each with the origin)
//! about 2,000 simplices instead of 18,000.

use nalgebra::Vector6;

use crate::error::MetricError;
use crate::hull::{Construction, HullSummary, check_finite, construct};

/// The facet of `conv(A + B)` nearest the origin, from the Cayley polytope of `A` and `B`:
/// its offset and normal (`-inf` and none when the sum is not 6-dimensional), with the Cayley
/// polytope's simplicial facets that are slices of the sum's facets and the points of `A` and
/// `B` that are their vertices.
///
/// # Errors
/// [`MetricError::NonFinitePoint`] (indexed in `A` then `B`) for a NaN or infinite coordinate;
/// [`MetricError::Numerical`] as [`crate::ConvexHull6::new`].
pub(crate) fn pair_hull(
    a: &[Vector6<f64>],
    b: &[Vector6<f64>],
) -> Result<HullSummary, MetricError> {
    check_finite(a.iter().chain(b))?;
    // The lift puts B at height `s`, the largest point norm, so both parts of a lifted point
    // weigh alike in the hull's relative tolerances; then everything is scaled to unit norm.
    let s = a.iter().chain(b).fold(0.0f64, |m, p| m.max(p.norm()));
    if a.is_empty() || b.is_empty() || s == 0.0 {
        return Ok(HullSummary::flat());
    }
    let scale = std::f64::consts::SQRT_2 * s;
    let lift = |p: &Vector6<f64>, t: f64| -> [f64; 7] {
        std::array::from_fn(|i| if i < 6 { p[i] / scale } else { t / scale })
    };
    let pts: Vec<[f64; 7]> = a
        .iter()
        .map(|p| lift(p, 0.0))
        .chain(b.iter().map(|p| lift(p, s)))
        .collect();
    let (builder, joggled) = match construct(&pts)? {
        Construction::Flat(_) => return Ok(HullSummary::flat()),
        Construction::Built(builder, joggled) => (builder, joggled),
    };
    let na = a.len();
    let mut best: Option<(f64, Vector6<f64>)> = None;
    let mut facets = 0;
    let mut is_vertex = vec![false; pts.len()];
    for f in builder.facets.iter().filter(|f| f.alive) {
        // A facet of C touching one end only is an end cap, not a slice of the sum (possible
        // only when that set alone is 6-dimensional).
        let in_a = f.v.iter().filter(|&&i| i < na).count();
        if in_a == 0 || in_a == 7 {
            continue;
        }
        let u = Vector6::from_fn(|i, _| f.n[i]);
        let norm = u.norm();
        // Facets meeting both ends are never parallel to the lift (their vertices at both
        // heights span it); a vanishing `u` would be a broken facet.
        if norm.is_nan() || norm == 0.0 {
            return Err(MetricError::Numerical {
                reason: "a facet of the Cayley hull has no wrench-space normal".into(),
            });
        }
        let offset = (2.0 * f.b * scale - f.n[6] * s) / norm;
        facets += 1;
        for &v in &f.v {
            is_vertex[v] = true;
        }
        match best {
            Some((o, _)) if o <= offset => {}
            _ => best = Some((offset, u / norm)),
        }
    }
    Ok(HullSummary {
        signed_distance: best.map_or(f64::NEG_INFINITY, |(o, _)| o),
        worst_direction: best.map(|(_, u)| u),
        facets,
        vertices: is_vertex.iter().filter(|&&v| v).count(),
        joggled,
    })
}
