//! Plane helpers the ROI checks and the planners share: the coordinate
//! bound, the relative tolerance, the ring area and bounding boxes.

/// Largest magnitude of any coordinate, radius or altitude, metres (a
/// million kilometres). Far beyond any camera's reach, and small enough
/// that squares and sums of coordinates stay finite: beyond it the
/// planners' arithmetic would overflow rather than refuse.
pub const MAX_COORDINATE_M: f64 = 1e9;

/// Relative tolerance for "the same point" and "zero area", scaled by the
/// polygon's own size so that a 1 cm triangle is as valid as a 10 km one.
pub(crate) const REL_TOL: f64 = 1e-10;

/// Signed area of a ring (counter-clockwise positive), relative to its first
/// vertex; 0 for an empty ring.
pub(crate) fn signed_area(v: &[[f64; 2]]) -> f64 {
    let n = v.len();
    if n == 0 {
        return 0.0;
    }
    // Relative to the first vertex so that far-from-origin polygons keep precision.
    let o = v[0];
    (1..n.saturating_sub(1))
        .map(|i| {
            let (a, b) = (v[i], v[i + 1]);
            (a[0] - o[0]) * (b[1] - o[1]) - (b[0] - o[0]) * (a[1] - o[1])
        })
        .sum::<f64>()
        / 2.0
}

/// Whether the boxes `a` and `b` (each lower and upper corner) meet,
/// touching included.
pub(crate) fn boxes_meet(a: ([f64; 2], [f64; 2]), b: ([f64; 2], [f64; 2])) -> bool {
    a.1[0] >= b.0[0] && a.0[0] <= b.1[0] && a.1[1] >= b.0[1] && a.0[1] <= b.1[1]
}

/// The bounding box of `pts`: lower and upper corners (infinite and
/// inverted for no points).
pub(crate) fn bbox<'a>(pts: impl IntoIterator<Item = &'a [f64; 2]>) -> ([f64; 2], [f64; 2]) {
    pts.into_iter().fold(([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]), |(lo, hi), p| {
        ([lo[0].min(p[0]), lo[1].min(p[1])], [hi[0].max(p[0]), hi[1].max(p[1])])
    })
}
