//! Plans for every gimbal kind: the request a kind is planned as, and its
//! refusals named again in the kind's own axes.
//!
//! A `pitch_roll` gimbal is planned as the roll–pitch problem of
//! [`PitchRollFrame`] (exact: the same footprints, paths and times), so
//! every method, a moving platform and a terrain plan for it as they do
//! for the paper's gimbal. The [`Planned`](super::Planned) keeps that
//! problem's scene and cells; [`Planned::angles`](super::Planned::angles)
//! and [`Planned::heading`](super::Planned::heading) give them back in
//! the gimbal's terms.

use super::Request;
use crate::coverage::PlanError;
use crate::field::{Axis, Invalid, Reason};
use crate::geometry::{GimbalKind, PitchRollFrame};
use std::borrow::Cow;

/// The request planned for `req`'s gimbal: `req` itself for the paper's
/// kind, the roll–pitch problem of [`PitchRollFrame`] for `pitch_roll`.
pub(super) fn planning_request(req: &Request) -> Cow<'_, Request> {
    match req.equipment.kind {
        GimbalKind::RollPitch | GimbalKind::YawPitch => Cow::Borrowed(req),
        GimbalKind::PitchRoll => {
            let mut r = req.clone();
            let e = &mut r.equipment;
            e.kind = GimbalKind::RollPitch;
            e.camera = PitchRollFrame::camera(e.camera);
            e.gimbal = PitchRollFrame::limits(e.gimbal);
            e.max_rate = e.max_rate.map(PitchRollFrame::pair);
            e.max_accel = e.max_accel.map(PitchRollFrame::pair);
            r.platform.heading = PitchRollFrame::heading(r.platform.heading);
            Cow::Owned(r)
        }
    }
}

/// `e`, a refusal of the planning request, in the terms of `kind`'s
/// gimbal: the axes and angles a person set.
pub(super) fn true_error(kind: GimbalKind, e: PlanError) -> PlanError {
    match (kind, e) {
        (GimbalKind::PitchRoll, PlanError::Invalid(v)) => {
            PlanError::Invalid(v.into_iter().map(|i| Invalid { reason: true_reason(i.reason), ..i }).collect())
        }
        (_, e) => e,
    }
}

/// A planning problem's reason with its axes and angles of the pitch–roll
/// gimbal.
fn true_reason(r: Reason) -> Reason {
    match r {
        Reason::BeyondReach { axis: Axis::Pitch, need, limits } => Reason::BeyondReach { axis: Axis::Roll, need, limits },
        Reason::BeyondReach { axis: Axis::Roll, need, limits } => {
            Reason::BeyondReach { axis: Axis::Pitch, need: [-need[1], -need[0]], limits: [-limits[1], -limits[0]] }
        }
        Reason::BadCell { orientation, why } => Reason::BadCell { orientation: PitchRollFrame::angles(orientation), why },
        Reason::LeavesReach(o) => Reason::LeavesReach(PitchRollFrame::angles(o)),
        Reason::NoMovingPlan { shrink, last } => Reason::NoMovingPlan { shrink, last: Box::new(true_reason(*last)) },
        other => other,
    }
}
