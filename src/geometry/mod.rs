//! Frames, camera model, footprints and the virtual scanning sphere (VSS).
//!
//! Everything here follows the frames of `docs/geometry.md`: world `W` is local ENU
//! (x east, y north, z up), the body frame `B` has `X_b` forward along the
//! heading, `Y_b` to the right and `Z_b` down. The roll gimbal (outer axis)
//! turns about `X_b`, the pitch gimbal (inner axis) about the rolled `Y` axis,
//! and `R = R_x(roll) * R_y(pitch)` maps camera-frame vectors to `B`.
//!
//! On the VSS a direction `q` in `B` has latitude `asin(q_x)` (= pitch) and
//! longitude `atan2(q_y, q_z)` (= roll), paper Eq. A4. All angles are radians
//! and all lengths metres inside the library; the API converts at its edge.

mod camera;
mod clip;
mod cover;
mod geodetic;
mod gimbal;
mod kinematics;
mod mount;
mod planar;
mod platform;
mod region;
mod roi;

pub use camera::{Camera, resolution_radius};
pub use clip::{CIRCLE_SEGMENTS, RATE_CHUNK, RING_CIRCLE_SEGMENTS, RoiClipper, circumscribed, ring, roi_polygon};
pub use cover::ConvexCover;
pub(crate) use cover::split as split_by_line;
pub use geodetic::{LocalPlane, check_lon_lat};
pub use gimbal::{GimbalLimits, HORIZON_TOLERANCE, Orientation, meets_ground};
pub use kinematics::{GimbalKind, PitchRollFrame};
pub use mount::{mount_angles, mount_angles_of, mount_rotation};
pub use planar::MAX_COORDINATE_M;
pub(crate) use planar::{bbox, boxes_meet, signed_area};
pub use platform::{Platform, footprint_centre};
pub use region::{MAX_REGION_VERTICES, Part, PolygonShape, Region};
pub use roi::{Roi, RoiShape, validate_roi};
