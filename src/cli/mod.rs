//! The commands of the `stepstare` binary, one per file.

pub mod healthcheck;
pub mod plan;
pub mod progress;
pub mod reproduce;
pub mod serve;
