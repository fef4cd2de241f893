//! Gimbal kinematics: how a kind's two angles turn the camera
//! (docs/geometry.md, "Gimbal kinematics"), and the one change of frame
//! that lets the paper's roll–pitch planners plan for a pitch–roll gimbal.
//!
//! An [`Orientation`] holds the kind's two angles: `pitch` and `roll` for
//! the two roll/pitch kinds, and for [`GimbalKind::YawPitch`] MAVLink's
//! pitch (0 at the horizon, −π/2 at nadir) in `pitch` and the yaw in
//! `roll`, the outer angle's place. The kind alone says which.
//!
//! A pitch–roll gimbal is a roll–pitch gimbal turned a quarter turn about
//! the body's down axis: with `Q = R_z(π/2)` (forward to right),
//! `Q R_x(φ) R_y(θ) Qᵀ = R_y(−φ) R_x(θ)`, and the camera's width axis
//! becomes `Q` of the roll–pitch camera's height axis. So a pitch–roll
//! plan is a roll–pitch plan with the heading a quarter turn to the right,
//! the sensor transposed and the axes' limits and rates exchanged
//! ([`PitchRollFrame`]); footprints, paths and times are those of that
//! plan, only the angles are named again.

use super::{Camera, GimbalLimits, Orientation};
use nalgebra::{Matrix3, Vector3};

/// Which axis carries which: the gimbal's kinematics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GimbalKind {
    /// Outer roll about `X_b`, inner pitch: the paper's (assumption b).
    #[default]
    RollPitch,
    /// Outer pitch about `Y_b`, inner roll about the pitched forward axis.
    PitchRoll,
    /// Outer yaw about `Z_b` (pan), inner pitch (tilt) in MAVLink's
    /// convention: the common pan–tilt gimbal of MAVLink's Gimbal v2.
    YawPitch,
}

impl GimbalKind {
    /// The name requests use.
    pub fn name(self) -> &'static str {
        match self {
            GimbalKind::RollPitch => "roll_pitch",
            GimbalKind::PitchRoll => "pitch_roll",
            GimbalKind::YawPitch => "yaw_pitch",
        }
    }

    /// The camera's rotation into the body frame for the angles `o`: its
    /// columns are the image height axis `c_y`, the width axis `c_x` and
    /// the boresight `c_z`, so that a sensor corner of
    /// [`Camera::sensor_corners`] maps to its ray in `B`.
    pub fn rotation(self, o: Orientation) -> Matrix3<f64> {
        match self {
            GimbalKind::RollPitch => o.rotation(),
            GimbalKind::PitchRoll => ry(o.pitch) * rx(o.roll),
            GimbalKind::YawPitch => {
                let (st, ct) = o.pitch.sin_cos();
                let (sy, cy) = o.roll.sin_cos();
                let c_z = Vector3::new(ct * cy, ct * sy, -st);
                let c_x = Vector3::new(-sy, cy, 0.0);
                Matrix3::from_columns(&[c_x.cross(&c_z), c_x, c_z])
            }
        }
    }

    /// The angles that point the boresight along `d` (body frame, any
    /// length), the outer angle in `(−π, π]`: the inverse of the boresight
    /// column of [`GimbalKind::rotation`] (`roll_pitch`: `(sin θ, cos θ
    /// sin φ, cos θ cos φ)`; `pitch_roll`: `(sin θ cos φ, sin φ, cos θ
    /// cos φ)`; `yaw_pitch`: `(cos θ cos ψ, cos θ sin ψ, −sin θ)`).
    pub fn pointing_along(self, d: &Vector3<f64>) -> Orientation {
        match self {
            GimbalKind::RollPitch => Orientation { pitch: d.x.atan2(d.y.hypot(d.z)), roll: d.y.atan2(d.z) },
            GimbalKind::PitchRoll => Orientation { pitch: d.x.atan2(d.z), roll: d.y.atan2(d.x.hypot(d.z)) },
            GimbalKind::YawPitch => Orientation { pitch: -d.z.atan2(d.x.hypot(d.y)), roll: d.y.atan2(d.x) },
        }
    }

    /// The kind's camera pointing straight down with its zero yaw.
    pub fn nadir(self) -> Orientation {
        match self {
            GimbalKind::YawPitch => Orientation { pitch: -std::f64::consts::FRAC_PI_2, roll: 0.0 },
            _ => Orientation { pitch: 0.0, roll: 0.0 },
        }
    }
}

/// `R_y(a)` of docs/geometry.md: positive turns `Z_b` towards `X_b`.
fn ry(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// `R_x(a)` of docs/geometry.md: positive turns `Z_b` towards `Y_b`.
fn rx(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c)
}

/// The roll–pitch problem a pitch–roll gimbal's plan is made in (see the
/// module's text): maps the equipment in and the planned angles out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PitchRollFrame;

impl PitchRollFrame {
    /// The heading of the roll–pitch problem: a quarter turn to the right.
    pub fn heading(heading: f64) -> f64 {
        heading + std::f64::consts::FRAC_PI_2
    }

    /// The heading of the true platform from the problem's.
    pub fn true_heading(heading: f64) -> f64 {
        heading - std::f64::consts::FRAC_PI_2
    }

    /// The roll–pitch problem's camera: the sensor transposed.
    pub fn camera(c: Camera) -> Camera {
        Camera { pixels_x: c.pixels_y, pixels_y: c.pixels_x, ..c }
    }

    /// The roll–pitch problem's limits: its pitch is the gimbal's roll and
    /// its roll the gimbal's pitch negated.
    pub fn limits(l: GimbalLimits) -> GimbalLimits {
        GimbalLimits { pitch: l.roll, roll: [-l.pitch[1], -l.pitch[0]], yaw: l.yaw }
    }

    /// The roll–pitch problem's `[pitch, roll]` rates or accelerations
    /// from the gimbal's `[pitch, roll]`: exchanged (a sign does not
    /// change a limit).
    pub fn pair(v: [f64; 2]) -> [f64; 2] {
        [v[1], v[0]]
    }

    /// The gimbal's angles for a cell planned in the roll–pitch problem.
    pub fn angles(o: Orientation) -> Orientation {
        Orientation { pitch: -o.roll, roll: o.pitch }
    }

    /// The roll–pitch problem's angles of the gimbal's `o`.
    pub fn planning(o: Orientation) -> Orientation {
        Orientation { pitch: o.roll, roll: -o.pitch }
    }

    /// `Q`: the problem's body frame into the true one (forward to right).
    pub fn q() -> Matrix3<f64> {
        Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pointing_along_inverts_the_boresight() {
        for kind in [GimbalKind::RollPitch, GimbalKind::PitchRoll, GimbalKind::YawPitch] {
            for o in angles() {
                // Within each kind's principal range (inner angle within a
                // quarter turn), the angles come back.
                if o.pitch.abs() >= 1.5 || (kind != GimbalKind::YawPitch && o.roll.abs() >= 1.5) {
                    continue;
                }
                let d: Vector3<f64> = kind.rotation(o).column(2) * 3.0;
                let back = kind.pointing_along(&d);
                let again = kind.rotation(back).column(2).into_owned();
                assert!((again - d / 3.0).norm() < 1e-12, "{kind:?} {o:?}: {back:?}");
            }
        }
    }

    fn angles() -> Vec<Orientation> {
        let mut out = Vec::new();
        for i in -6..=6 {
            for j in -6..=6 {
                out.push(Orientation { pitch: f64::from(i) * 0.23, roll: f64::from(j) * 0.41 });
            }
        }
        out
    }

    fn close(a: Vector3<f64>, b: Vector3<f64>) -> bool {
        (a - b).norm() < 1e-14
    }

    #[test]
    fn every_kind_matches_the_formulas_of_the_contract() {
        // docs/geometry.md, the table of "Gimbal kinematics", written out
        // again by hand for each kind: c_x = R e_y, c_y = R e_x, c_z = R e_z.
        for o in angles() {
            let (t, p) = (o.pitch, o.roll);
            // roll_pitch: R_x(phi) R_y(theta); line of sight (sin t, cos t sin p, cos t cos p).
            let r = GimbalKind::RollPitch.rotation(o);
            assert!(close(r.column(2).into(), Vector3::new(t.sin(), t.cos() * p.sin(), t.cos() * p.cos())));
            assert!(close(r.column(1).into(), Vector3::new(0.0, p.cos(), -p.sin())));
            // pitch_roll, o = (outer pitch t, inner roll p): R_y(t) R_x(p).
            let r = GimbalKind::PitchRoll.rotation(o);
            assert!(close(r.column(2).into(), Vector3::new(t.sin() * p.cos(), p.sin(), t.cos() * p.cos())));
            assert!(close(r.column(0).into(), Vector3::new(t.cos(), 0.0, -t.sin())));
            // yaw_pitch, o = (MAVLink pitch t, yaw p).
            let r = GimbalKind::YawPitch.rotation(o);
            let c_z = Vector3::new(t.cos() * p.cos(), t.cos() * p.sin(), -t.sin());
            let c_x = Vector3::new(-p.sin(), p.cos(), 0.0);
            assert!(close(r.column(2).into(), c_z) && close(r.column(1).into(), c_x));
            assert!(close(r.column(0).into(), c_x.cross(&c_z)));
            // Every rotation is proper.
            for kind in [GimbalKind::RollPitch, GimbalKind::PitchRoll, GimbalKind::YawPitch] {
                let r = kind.rotation(o);
                assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14 && (r.determinant() - 1.0).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn signs_turn_the_line_of_sight_where_the_contract_says() {
        let small = 0.2;
        let los = |k: GimbalKind, o| Vector3::from(k.rotation(o).column(2));
        // Positive roll looks right, positive pitch forward (roll/pitch kinds).
        for k in [GimbalKind::RollPitch, GimbalKind::PitchRoll] {
            assert!(los(k, Orientation { pitch: 0.0, roll: small }).y > 0.1);
            assert!(los(k, Orientation { pitch: small, roll: 0.0 }).x > 0.1);
        }
        // Yaw positive to the right of the heading; pitch up from -90.
        let yp = GimbalKind::YawPitch;
        let v = los(yp, Orientation { pitch: -1.0, roll: std::f64::consts::FRAC_PI_2 });
        assert!(v.y > 0.5 && v.x.abs() < 1e-15 && v.z > 0.5);
        assert!(los(yp, Orientation { pitch: 0.0, roll: 0.0 }).x > 1.0 - 1e-15);
    }

    #[test]
    fn all_kinds_agree_at_nadir() {
        let want = Matrix3::identity();
        for kind in [GimbalKind::RollPitch, GimbalKind::PitchRoll, GimbalKind::YawPitch] {
            assert!((kind.rotation(kind.nadir()) - want).norm() < 1e-15, "{kind:?}");
        }
    }

    #[test]
    fn pitch_roll_is_roll_pitch_a_quarter_turn_on_with_the_sensor_transposed() {
        let q = PitchRollFrame::q();
        for o in angles() {
            let rp = GimbalKind::RollPitch.rotation(o);
            let pr = GimbalKind::PitchRoll.rotation(PitchRollFrame::angles(o));
            // Same line of sight; the width axis is Q of the planned height axis.
            assert!(close(pr.column(2).into(), q * Vector3::from(rp.column(2))));
            assert!(close(pr.column(1).into(), q * Vector3::from(rp.column(0))));
            assert!(close(pr.column(0).into(), -(q * Vector3::from(rp.column(1)))));
            assert_eq!(PitchRollFrame::planning(PitchRollFrame::angles(o)), o);
        }
        // The limits map so that a cell within the problem's limits is within the gimbal's.
        let l = GimbalLimits { pitch: [-0.5, 1.0], roll: [-0.2, 0.7], ..GimbalLimits::default() };
        let p = PitchRollFrame::limits(l);
        for o in angles() {
            assert_eq!(p.contains(o), l.contains(PitchRollFrame::angles(o)), "{o:?}");
        }
    }
}
