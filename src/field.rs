//! What validation refuses, as data: the input a refusal is about
//! ([`Field`], a typed path such as "ROI part 2, hole 0, vertex 3" or "the
//! camera's focal length") and why ([`Reason`], quantities in SI units).
//!
//! The library never spells a wire name or a wire unit: the API turns a
//! [`Field`] into its JSON path and a [`Reason`] into a sentence in one
//! table (`api::fields`), so a rename of a request field is one line there.

use crate::geometry::Orientation;

/// An input a refusal is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Field {
    /// A profile's name.
    ProfileName,
    /// The seed of the searching methods.
    Seed,
    /// What the path minimises.
    PathCost,
    /// The kind of path.
    Path,
    /// The coverage method.
    Method,
    /// The camera as a whole, or one of its values.
    Camera(Option<CameraField>),
    /// One of the gimbal's values.
    Gimbal(GimbalField),
    /// The largest acceptable ground sample distance.
    ResolutionThreshold,
    /// One of the platform's values.
    Platform(PlatformField),
    /// The region of interest or a part of it.
    Roi(RoiField),
    /// The ground the ROI lies on (a plane or a terrain).
    Terrain,
}

/// A camera value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CameraField {
    /// Focal length (metres).
    FocalLength,
    /// Pixel pitch (metres).
    PixelSize,
    /// Pixels along the sensor's width.
    PixelsX,
    /// Pixels along the sensor's height.
    PixelsY,
    /// Duration of one stare (seconds).
    Exposure,
}

/// A gimbal value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GimbalField {
    /// The kinematics.
    Kind,
    /// `[min, max]` yaw (radians).
    YawLimits,
    /// `[min, max]` pitch (radians).
    PitchLimits,
    /// `[min, max]` roll (radians).
    RollLimits,
    /// Rates `[pitch, roll]` (radians per second).
    MaxRate,
    /// Accelerations `[pitch, roll]` (radians per second squared).
    MaxAccel,
    /// Settling time after a step (seconds).
    Settle,
}

/// A platform value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlatformField {
    /// Height above the ground (metres).
    Altitude,
    /// Heading (radians).
    Heading,
    /// Nadir point (world metres).
    Position,
    /// Ground velocity (metres per second).
    Velocity,
    /// Height on the terrain's datum (metres), instead of above the ground.
    AltitudeAmsl,
}

/// A ring of a polygon ROI: the outer ring or a hole of one part.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Ring {
    /// The part of a multipolygon; `None` for a single polygon.
    pub part: Option<usize>,
    /// The hole, counted from 0; `None` for the outer ring.
    pub hole: Option<usize>,
}

/// The ROI or a piece of it. Ring and vertex indices are those of the
/// input, before repeated vertices are dropped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RoiField {
    /// The ROI as a whole.
    Whole,
    /// A circle's centre.
    Center,
    /// A circle's radius.
    Radius,
    /// The list of a multipolygon's parts.
    Parts,
    /// A ring.
    Ring(Ring),
    /// One vertex of a ring.
    Vertex(Ring, usize),
}

impl Field {
    /// The ROI as a whole.
    pub const ROI: Field = Field::Roi(RoiField::Whole);
}

/// A gimbal axis, as refusals name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// The inner axis.
    Pitch,
    /// The outer axis of the roll/pitch kinds.
    Roll,
    /// The outer axis of `yaw_pitch`.
    Yaw,
}

impl Axis {
    /// `pitch` or `roll`.
    pub fn name(self) -> &'static str {
        match self {
            Axis::Pitch => "pitch",
            Axis::Roll => "roll",
            Axis::Yaw => "yaw",
        }
    }
}

/// Why an input is refused. Quantities are SI (metres, radians, seconds);
/// the API writes them in the unit of the field's wire name.
#[derive(Debug, Clone, PartialEq)]
pub enum Reason {
    /// A sentence that names no field and no unit but SI ones.
    Says(String),
    /// Not a finite number.
    NotFinite,
    /// Not above zero.
    NotPositive(f64),
    /// Above `limit`, in the field's own quantity.
    AtMost(f64),
    /// Above `limit`, which the value `got` exceeds.
    AtMostGot {
        /// The largest value accepted.
        limit: f64,
        /// The value given.
        got: f64,
    },
    /// Limits outside `[lo, hi]` (angles).
    LimitsWithin([f64; 2]),
    /// A sentence that names another input (boxed: refusals travel by
    /// value on the error path, and this is their largest kind).
    Mentions(Box<Mention>),
    /// Seeing the ROI needs the axis beyond the gimbal's limits.
    BeyondReach {
        /// The axis.
        axis: Axis,
        /// The range seeing the ROI needs.
        need: [f64; 2],
        /// The gimbal's range.
        limits: [f64; 2],
    },
    /// A cell the plan needs cannot be a cell.
    BadCell {
        /// The cell's orientation.
        orientation: Orientation,
        /// Why not, for a person ("beyond the gimbal limits").
        why: &'static str,
    },
    /// During a moving scan a stare leaves the gimbal's reach.
    LeavesReach(Orientation),
    /// No shrink factor gave a complete moving plan.
    NoMovingPlan {
        /// The smallest shrink factor tried.
        shrink: f64,
        /// Why the last one failed.
        last: Box<Reason>,
    },
}

/// A sentence that names another input: `before`, its name, `after`.
#[derive(Debug, Clone, PartialEq)]
pub struct Mention {
    /// The words before the name.
    pub before: String,
    /// The input named.
    pub other: Field,
    /// The words after it.
    pub after: String,
}

impl Reason {
    /// The sentence `before`, the name of `other`, `after`.
    pub fn mentions(before: impl Into<String>, other: Field, after: impl Into<String>) -> Reason {
        Reason::Mentions(Box::new(Mention { before: before.into(), other, after: after.into() }))
    }
}

/// One refusal: the input and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Invalid {
    /// The input at fault.
    pub field: Field,
    /// Why.
    pub reason: Reason,
}

impl Invalid {
    /// A refusal of `field` for `reason`.
    pub fn new(field: Field, reason: Reason) -> Self {
        Invalid { field, reason }
    }

    /// A refusal of `field` with a sentence.
    pub fn says(field: Field, text: impl Into<String>) -> Self {
        Invalid { field, reason: Reason::Says(text.into()) }
    }
}
