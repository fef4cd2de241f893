//! The service's and the CLI's side of planning: JSON bodies ([`dto`]) and
//! their parsing ([`parse`]), their conversion to the planner's request
//! ([`mod@convert`]), the one table of wire names ([`fields`]), the renderers
//! of the planner's result ([`mod@render`]), the error type ([`error`]) and
//! the HTTP service ([`http`]). Degrees and millimetres live here only:
//! everything is converted to radians and metres before the library sees
//! it, and the library's typed refusals are named here.

// An `ApiError` travels only on the error path, once per request: boxing it
// would buy nothing measurable.
#![allow(clippy::result_large_err)]

pub mod convert;
pub mod dto;
pub mod error;
pub mod fields;
pub mod http;
pub mod parse;
pub mod render;

pub use convert::{Converted, Output, ProfileSource, convert, plan, profile_source};
pub use dto::{PlanRequest, PlanResponse, Profile};
pub use error::{ApiError, FieldError, Problem};
pub use fields::Names;
pub use parse::{Shape, parse_json, parse_plan_request, parse_value};
pub use render::{Rendered, render};
