//! Exact 2-D geometry on convex polygons: validation, ray clipping and closest points.
//!
//! Obstacles are stored as parry2d [`ConvexPolygon`]s (counter-clockwise vertices with outward
//! edge normals). parry casts rays on general convex shapes by GJK, an iterative method with a
//! tolerance; a convex polygon admits an exact closed form, so the kernels here clip the ray
//! against each edge's half-plane (Cyrus–Beck) and project points onto each edge segment. The
//! results are exact up to one floating-point rounding per operation.

use crate::error::{show, Error, Result};
use parry2d_f64::math::Point;
use parry2d_f64::shape::ConvexPolygon;

/// A 2-D point or vector in metres.
pub type Vec2 = [f64; 2];

/// `max` for values known not to be NaN (a single `maxsd`, unlike `f64::max`).
#[inline(always)]
pub(crate) fn fmax(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// `min` for values known not to be NaN.
#[inline(always)]
pub(crate) fn fmin(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// Builds a convex polygon from vertices in either orientation.
///
/// Refused (as [`Error::Config`] naming `field`): fewer than 3 vertices, a non-finite
/// coordinate, repeated or collinear consecutive vertices, zero area, or a non-convex outline.
///
/// # Examples
/// ```
/// use fuzzynav_core::geometry::convex_polygon;
/// let square = convex_polygon("vertices", &[[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]]);
/// assert!(square.is_ok());
/// let bow_tie = convex_polygon("vertices", &[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]);
/// assert!(bow_tie.is_err());
/// ```
pub fn convex_polygon(field: &str, vertices: &[Vec2]) -> Result<ConvexPolygon> {
    let n = vertices.len();
    if n < 3 {
        return Err(Error::config(field, format!("{n} vertices"), "a polygon needs at least 3 vertices"));
    }
    if let Some(v) = vertices.iter().find(|v| !(v[0].is_finite() && v[1].is_finite())) {
        return Err(Error::config(
            field,
            format!("[{}, {}]", show(v[0]), show(v[1])),
            "vertex coordinates must be finite",
        ));
    }
    let area2: f64 = (0..n)
        .map(|i| {
            let (a, b) = (vertices[i], vertices[(i + 1) % n]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum();
    if area2 == 0.0 || !area2.is_finite() {
        return Err(Error::config(field, format!("{n} vertices"), "the polygon has zero area"));
    }
    let sign = area2.signum();
    for i in 0..n {
        let (a, b, c) = (vertices[i], vertices[(i + 1) % n], vertices[(i + 2) % n]);
        let turn = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
        if turn * sign <= 0.0 {
            return Err(Error::config(
                field,
                format!("vertex {} = [{}, {}]", (i + 1) % n, show(b[0]), show(b[1])),
                "the polygon must be strictly convex (no reflex, collinear or repeated vertices)",
            ));
        }
    }
    // Strictly convex turns at every vertex can still wind around twice (a pentagram).
    let winding: f64 = (0..n)
        .map(|i| {
            let (a, b, c) = (vertices[i], vertices[(i + 1) % n], vertices[(i + 2) % n]);
            let (u, v) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
            (u[0] * v[1] - u[1] * v[0]).atan2(u[0] * v[0] + u[1] * v[1])
        })
        .sum();
    if (winding.abs() - std::f64::consts::TAU).abs() > 1e-6 {
        return Err(Error::config(
            field,
            format!("{n} vertices"),
            "the polygon winds more than once (self-intersecting)",
        ));
    }
    let mut points: Vec<Point<f64>> = vertices.iter().map(|v| Point::new(v[0], v[1])).collect();
    if sign < 0.0 {
        points.reverse();
    }
    ConvexPolygon::from_convex_polyline_unmodified(points)
        .ok_or_else(|| Error::config(field, format!("{n} vertices"), "parry2d refused the polygon as degenerate"))
}

/// The axis-aligned box `[x0, x1] × [y0, y1]` as a polygon; corners in either order.
pub fn box_polygon(x0: f64, y0: f64, x1: f64, y1: f64) -> Result<ConvexPolygon> {
    for (field, v) in [("x0", x0), ("y0", y0), ("x1", x1), ("y1", y1)] {
        crate::error::finite(field, v)?;
    }
    if x0 == x1 {
        return Err(Error::config("x1", show(x1), format!("the box has zero width (x0 = {})", show(x0))));
    }
    if y0 == y1 {
        return Err(Error::config("y1", show(y1), format!("the box has zero height (y0 = {})", show(y0))));
    }
    let (xa, xb) = (x0.min(x1), x0.max(x1));
    let (ya, yb) = (y0.min(y1), y0.max(y1));
    convex_polygon("box", &[[xa, ya], [xb, ya], [xb, yb], [xa, yb]])
}

/// Distance along the unit ray `origin + t·dir` to the first point of the closed polygon, if
/// it is at most `max_t`. An origin inside (or on) the polygon gives `Some(0.0)`.
///
/// A ray that only touches a corner or runs along an edge counts as a hit: obstacles are
/// closed sets.
#[inline]
pub fn ray_polygon(poly: &ConvexPolygon, origin: Vec2, dir: Vec2, max_t: f64) -> Option<f64> {
    ray_half_planes(poly.points().iter().zip(poly.normals()).map(|(p, n)| ([p.x, p.y], [n.x, n.y])), origin, dir, max_t)
}

/// [`ray_polygon`] on a convex polygon given as the half-planes `n·(x − p) ≤ 0` of its edges,
/// `(p, n)` pairs (Cyrus–Beck clipping): the largest entry and smallest exit distance over the
/// edges bound the part of the ray inside.
#[inline(always)]
pub fn ray_half_planes(
    half_planes: impl IntoIterator<Item = (Vec2, Vec2)>,
    origin: Vec2,
    dir: Vec2,
    max_t: f64,
) -> Option<f64> {
    let mut t_enter = 0.0_f64;
    let mut t_exit = max_t;
    for (p, n) in half_planes {
        // `num` >= 0 when the origin lies inside the half-plane.
        let num = n[0] * (p[0] - origin[0]) + n[1] * (p[1] - origin[1]);
        let den = n[0] * dir[0] + n[1] * dir[1];
        if den == 0.0 {
            if num < 0.0 {
                return None;
            }
            continue;
        }
        // Finite: den != 0 and num is finite, so no NaN reaches the comparisons.
        let t = num / den;
        if den < 0.0 {
            t_enter = fmax(t_enter, t);
        } else {
            t_exit = fmin(t_exit, t);
        }
    }
    (t_enter <= t_exit).then_some(t_enter)
}

/// The point of the polygon's boundary nearest to `q`, the outward unit normal there, and the
/// signed distance from the boundary to `q` (negative when `q` is inside).
///
/// At a vertex the normal is the direction from the vertex to `q`; inside, the normal of the
/// nearest edge.
pub fn closest_boundary_point(poly: &ConvexPolygon, q: Vec2) -> (Vec2, Vec2, f64) {
    let pts = poly.points();
    let normals = poly.normals();
    let n = pts.len();
    let mut inside = true;
    // (edge, projection lies strictly inside the edge, point, distance)
    let mut best = (0, false, [0.0, 0.0], f64::INFINITY);
    for i in 0..n {
        let (a, b, nrm) = (pts[i], pts[(i + 1) % n], normals[i]);
        let (qx, qy) = (q[0] - a.x, q[1] - a.y);
        let side = nrm.x * qx + nrm.y * qy;
        if side > 0.0 {
            inside = false;
        }
        let (ex, ey) = (b.x - a.x, b.y - a.y);
        let (dot, len2) = (qx * ex + qy * ey, ex * ex + ey * ey);
        // Classify by the dot product's sign, not by a quotient that can underflow to 0.
        let (c, interior, d) = if dot <= 0.0 {
            ([a.x, a.y], false, qx.hypot(qy))
        } else if dot >= len2 {
            ([b.x, b.y], false, (q[0] - b.x).hypot(q[1] - b.y))
        } else {
            let s = dot / len2;
            ([a.x + s * ex, a.y + s * ey], true, side.abs())
        };
        // On a tie (a vertex and the edge beside it, equal after rounding) the edge wins.
        if d < best.3 || (d == best.3 && interior && !best.1) {
            best = (i, interior, c, d);
        }
    }
    let (edge, interior, c, d) = best;
    let edge_normal = [normals[edge].x, normals[edge].y];
    if inside {
        (c, edge_normal, -d)
    } else if interior || d == 0.0 {
        (c, edge_normal, d)
    } else {
        // Scale first: a subnormal offset's hypot rounds too coarsely to normalise by.
        let (dx, dy) = (q[0] - c[0], q[1] - c[1]);
        let m = dx.abs().max(dy.abs());
        let (sx, sy) = (dx / m, dy / m);
        let len = sx.hypot(sy);
        (c, [sx / len, sy / len], d)
    }
}

/// Whether the polygon and the open axis-aligned box `(x0, x1) × (y0, y1)` share interior
/// area larger than `eps` in separation (separating-axis test over the box axes and the
/// polygon's edge normals).
pub fn polygon_overlaps_box(poly: &ConvexPolygon, x0: f64, y0: f64, x1: f64, y1: f64, eps: f64) -> bool {
    let pts = poly.points();
    let (mut px0, mut py0, mut px1, mut py1) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for p in pts {
        px0 = px0.min(p.x);
        py0 = py0.min(p.y);
        px1 = px1.max(p.x);
        py1 = py1.max(p.y);
    }
    if px1 <= x0 + eps || px0 >= x1 - eps || py1 <= y0 + eps || py0 >= y1 - eps {
        return false;
    }
    let corners = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
    for (p, n) in pts.iter().zip(poly.normals()) {
        let limit = n.x * p.x + n.y * p.y;
        let box_min = corners.iter().map(|c| n.x * c[0] + n.y * c[1]).fold(f64::INFINITY, f64::min);
        if box_min >= limit - eps {
            return false;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box() -> ConvexPolygon {
        box_polygon(1.0, -1.0, 3.0, 1.0).unwrap()
    }

    #[test]
    fn ray_hits_box_face_at_known_distance() {
        assert_eq!(ray_polygon(&unit_box(), [0.0, 0.0], [1.0, 0.0], 10.0), Some(1.0));
        assert_eq!(ray_polygon(&unit_box(), [0.0, 0.0], [-1.0, 0.0], 10.0), None);
        assert_eq!(ray_polygon(&unit_box(), [0.0, 0.0], [1.0, 0.0], 0.5), None);
    }

    #[test]
    fn ray_from_inside_is_zero() {
        assert_eq!(ray_polygon(&unit_box(), [2.0, 0.0], [0.0, 1.0], 10.0), Some(0.0));
    }

    #[test]
    fn grazing_rays_touch_closed_obstacles() {
        // Along the bottom edge y = -1.
        assert_eq!(ray_polygon(&unit_box(), [0.0, -1.0], [1.0, 0.0], 10.0), Some(1.0));
        // Just below it: a miss.
        assert_eq!(ray_polygon(&unit_box(), [0.0, -1.0 - 1e-12], [1.0, 0.0], 10.0), None);
        // Through the corner (1, 1) at 45 degrees.
        let d = std::f64::consts::FRAC_1_SQRT_2;
        let t = ray_polygon(&unit_box(), [0.0, 2.0], [d, -d], 10.0).unwrap();
        assert!((t - std::f64::consts::SQRT_2).abs() < 1e-12);
    }

    #[test]
    fn polygon_validation() {
        assert!(convex_polygon("v", &[[0.0, 0.0], [1.0, 0.0]]).is_err());
        assert!(convex_polygon("v", &[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]).is_err());
        assert!(convex_polygon("v", &[[0.0, 0.0], [2.0, 0.0], [1.0, 0.5], [2.0, 2.0], [0.0, 2.0]]).is_err());
        assert!(convex_polygon("v", &[[0.0, 0.0], [f64::NAN, 0.0], [1.0, 1.0]]).is_err());
        // Clockwise input is reoriented.
        let p = convex_polygon("v", &[[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]]).unwrap();
        let pts = p.points();
        let turn = (pts[1].x - pts[0].x) * (pts[2].y - pts[1].y) - (pts[1].y - pts[0].y) * (pts[2].x - pts[1].x);
        assert!(turn > 0.0);
        // A pentagram turns the same way at each vertex but is not convex.
        let star: Vec<Vec2> = (0..5)
            .map(|i| {
                let a = (i as f64) * 4.0 * std::f64::consts::PI / 5.0;
                [a.cos(), a.sin()]
            })
            .collect();
        assert!(convex_polygon("v", &star).is_err());
    }

    #[test]
    fn closest_point_outside_edge_vertex_and_inside() {
        let b = unit_box();
        let (c, n, d) = closest_boundary_point(&b, [0.0, 0.0]);
        assert_eq!((c, n, d), ([1.0, 0.0], [-1.0, 0.0], 1.0));
        let (c, n, d) = closest_boundary_point(&b, [4.0, 2.0]);
        assert_eq!(c, [3.0, 1.0]);
        assert!((n[0] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12);
        assert!((d - std::f64::consts::SQRT_2).abs() < 1e-12);
        let (c, n, d) = closest_boundary_point(&b, [2.8, 0.0]);
        assert!((c[0] - 3.0).abs() < 1e-12 && c[1] == 0.0);
        assert_eq!(n, [1.0, 0.0]);
        assert!((d + 0.2).abs() < 1e-12);
    }

    #[test]
    fn box_overlap_excludes_touching() {
        let b = unit_box();
        assert!(polygon_overlaps_box(&b, 0.0, 0.0, 1.5, 0.5, 1e-9));
        assert!(!polygon_overlaps_box(&b, 0.0, 0.0, 1.0, 0.5, 1e-9));
        let tri = convex_polygon("v", &[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).unwrap();
        assert!(!polygon_overlaps_box(&tri, 0.6, 0.6, 1.0, 1.0, 1e-9));
        assert!(polygon_overlaps_box(&tri, 0.4, 0.4, 1.0, 1.0, 1e-9));
    }
}
