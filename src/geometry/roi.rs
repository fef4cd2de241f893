//! Regions of interest and their validation.

use super::planar::{MAX_COORDINATE_M, REL_TOL, signed_area};
use super::region::{PolygonShape, Region, validate_region};
use crate::field::{Field, Invalid, Reason, RoiField};

/// An ROI as given, in world metres, before validation.
#[derive(Debug, Clone, PartialEq)]
pub enum RoiShape {
    /// A disk.
    Circle {
        /// Centre `(x, y)`.
        center: [f64; 2],
        /// Radius, > 0.
        radius: f64,
    },
    /// A simple polygon, either winding, optionally closed (last = first),
    /// with optional holes.
    Polygon {
        /// Vertices `(x, y)` of the outer ring.
        vertices: Vec<[f64; 2]>,
        /// Holes, each a ring `(x, y)`; empty for none.
        holes: Vec<Vec<[f64; 2]>>,
    },
    /// Several disjoint polygons covered in one scan.
    MultiPolygon {
        /// The parts.
        polygons: Vec<PolygonShape>,
    },
}

/// A validated ROI: finite numbers, positive radius, or a convex simple
/// polygon of positive area stored counter-clockwise without repeated vertices.
#[derive(Debug, Clone, PartialEq)]
pub enum Roi {
    /// A disk of positive radius.
    Circle {
        /// Centre `(x, y)`.
        center: [f64; 2],
        /// Radius, > 0.
        radius: f64,
    },
    /// A convex polygon, counter-clockwise.
    Polygon {
        /// Vertices `(x, y)`, counter-clockwise, no repeats.
        vertices: Vec<[f64; 2]>,
    },
    /// Anything else: a concave polygon, holes, several parts.
    Region(Region),
}

impl Roi {
    /// Area in square metres.
    pub fn area(&self) -> f64 {
        match self {
            Roi::Circle { radius, .. } => std::f64::consts::PI * radius * radius,
            Roi::Polygon { vertices } => signed_area(vertices),
            Roi::Region(r) => r.area(),
        }
    }

    /// Largest distance of the ROI from `p`.
    pub fn max_distance_from(&self, p: [f64; 2]) -> f64 {
        match self {
            Roi::Circle { center, radius } => (center[0] - p[0]).hypot(center[1] - p[1]) + radius,
            Roi::Polygon { vertices } => vertices.iter().map(|v| (v[0] - p[0]).hypot(v[1] - p[1])).fold(0.0, f64::max),
            Roi::Region(r) => r.parts().iter().flat_map(|part| &part.outer).map(|v| (v[0] - p[0]).hypot(v[1] - p[1])).fold(0.0, f64::max),
        }
    }
}

fn bounded(v: f64) -> bool {
    v.is_finite() && v.abs() <= MAX_COORDINATE_M
}

/// Validate an ROI. Refusals name the centre, the radius, or the part,
/// ring and vertex ([`RoiField`], indices into the input lists).
///
/// A polygon that is convex and has no holes (or a multipolygon of one such
/// part) is a [`Roi::Polygon`], planned exactly as the paper plans it;
/// every other valid polygon or multipolygon is a [`Roi::Region`].
///
/// # Examples
///
/// ```
/// use stepstare::field::{Field, RoiField};
/// use stepstare::geometry::{Roi, RoiShape, validate_roi};
///
/// // Clockwise and closed in, counter-clockwise without the repeat out.
/// let square = RoiShape::Polygon { vertices: vec![[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]], holes: vec![] };
/// let Roi::Polygon { vertices } = validate_roi(&square).unwrap() else { unreachable!() };
/// assert_eq!(vertices.len(), 4);
/// // An L is concave: a region.
/// let ell = RoiShape::Polygon { vertices: vec![[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]], holes: vec![] };
/// assert!(matches!(validate_roi(&ell), Ok(Roi::Region(r)) if (r.area() - 3.0).abs() < 1e-12));
/// let bad = RoiShape::Circle { center: [0.0, 0.0], radius: -5.0 };
/// assert_eq!(validate_roi(&bad).unwrap_err()[0].field, Field::Roi(RoiField::Radius));
/// ```
pub fn validate_roi(shape: &RoiShape) -> Result<Roi, Vec<Invalid>> {
    match shape {
        RoiShape::Circle { center, radius } => {
            let mut errs = Vec::new();
            let (center_field, radius_field) = (Field::Roi(RoiField::Center), Field::Roi(RoiField::Radius));
            if !(center[0].is_finite() && center[1].is_finite()) {
                errs.push(Invalid::says(center_field, "coordinates must be finite numbers"));
            } else if !(bounded(center[0]) && bounded(center[1])) {
                errs.push(Invalid::says(center_field, format!("coordinates must lie within ±{MAX_COORDINATE_M:e} m")));
            }
            if !radius.is_finite() {
                errs.push(Invalid::new(radius_field, Reason::NotFinite));
            } else if *radius <= 0.0 {
                errs.push(Invalid::new(radius_field, Reason::NotPositive(*radius)));
            } else if *radius > MAX_COORDINATE_M {
                errs.push(Invalid::new(radius_field, Reason::AtMostGot { limit: MAX_COORDINATE_M, got: *radius }));
            }
            if errs.is_empty() { Ok(Roi::Circle { center: *center, radius: *radius }) } else { Err(errs) }
        }
        RoiShape::Polygon { vertices, holes } => {
            let shape = PolygonShape { vertices: vertices.clone(), holes: holes.clone() };
            validate_region(std::slice::from_ref(&shape), false).map(classify)
        }
        RoiShape::MultiPolygon { polygons } => {
            if polygons.is_empty() {
                return Err(vec![Invalid::says(Field::Roi(RoiField::Parts), "a multipolygon needs at least one polygon")]);
            }
            validate_region(polygons, true).map(classify)
        }
    }
}

/// The paper's polygon when `region` is one convex part without holes
/// (turns all left, within the relative tolerance; collinear vertices
/// allowed), else the region.
fn classify(region: Region) -> Roi {
    if let [part] = region.parts()
        && part.holes.is_empty()
    {
        let pts = &part.outer;
        let n = pts.len();
        let convex = (0..n).all(|i| {
            let (a, b, c) = (pts[(i + n - 1) % n], pts[i], pts[(i + 1) % n]);
            let e1 = [b[0] - a[0], b[1] - a[1]];
            let e2 = [c[0] - b[0], c[1] - b[1]];
            e1[0] * e2[1] - e1[1] * e2[0] >= -REL_TOL * e1[0].hypot(e1[1]) * e2[0].hypot(e2[1])
        });
        if convex {
            return Roi::Polygon { vertices: pts.clone() };
        }
    }
    Roi::Region(region)
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::field::Ring;

    const OUTER: Ring = Ring { part: None, hole: None };

    fn poly(v: &[[f64; 2]]) -> Result<Roi, Vec<Invalid>> {
        validate_roi(&RoiShape::Polygon { vertices: v.to_vec(), holes: vec![] })
    }

    #[test]
    fn accepts_either_winding_and_tiny_polygons() {
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let mut rev = sq;
        rev.reverse();
        let a = poly(&sq).unwrap();
        let b = poly(&rev).unwrap();
        assert!(a.area() > 0.0 && (a.area() - b.area()).abs() < 1e-12);
        let tiny = poly(&[[0.0, 0.0], [0.01, 0.0], [0.0, 0.01]]).unwrap();
        assert!((tiny.area() - 5e-5).abs() < 1e-12);
        // A closed ring is the same polygon.
        let closed = poly(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 0.0]]).unwrap();
        assert!(matches!(closed, Roi::Polygon { ref vertices } if vertices.len() == 3));
        assert!(validate_roi(&RoiShape::Circle { center: [0.0, 0.0], radius: 1e-6 }).is_ok());
    }

    #[test]
    fn names_the_field_of_each_defect() {
        let f = |r: Result<Roi, Vec<Invalid>>| r.unwrap_err()[0].field;
        let (center, radius, outer) = (Field::Roi(RoiField::Center), Field::Roi(RoiField::Radius), Field::Roi(RoiField::Ring(OUTER)));
        assert_eq!(f(validate_roi(&RoiShape::Circle { center: [f64::NAN, 0.0], radius: 1.0 })), center);
        assert_eq!(f(validate_roi(&RoiShape::Circle { center: [0.0, 0.0], radius: 0.0 })), radius);
        assert_eq!(f(validate_roi(&RoiShape::Circle { center: [0.0, 0.0], radius: -2.0 })), radius);
        assert_eq!(f(validate_roi(&RoiShape::Circle { center: [0.0, 0.0], radius: f64::INFINITY })), radius);
        assert_eq!(f(poly(&[[0.0, 0.0], [1.0, f64::INFINITY], [1.0, 1.0]])), Field::Roi(RoiField::Vertex(OUTER, 1)));
        assert_eq!(f(poly(&[[0.0, 0.0], [1.0, 0.0]])), outer);
        assert_eq!(f(poly(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 0.0]])), outer);
        assert_eq!(f(poly(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])), outer);
        // A dart is concave, and valid: a region.
        assert!(matches!(poly(&[[0.0, 0.0], [2.0, 0.0], [1.0, 0.5], [1.0, 2.0]]), Ok(Roi::Region(_))));
        // Self-intersecting: a pentagram has all turns of one sign.
        let star: Vec<[f64; 2]> = (0..5)
            .map(|k| {
                let a = std::f64::consts::PI / 2.0 + f64::from(k) * 4.0 * std::f64::consts::PI / 5.0;
                [a.cos(), a.sin()]
            })
            .collect();
        let e = poly(&star).unwrap_err();
        assert!(matches!(e[0].field, Field::Roi(RoiField::Vertex(OUTER, _))), "{e:?}");
        assert!(matches!(&e[0].reason, Reason::Says(s) if s.contains("intersects itself")));
        // A bow tie is caught as non-convex.
        assert!(poly(&[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]).is_err());
    }
}
