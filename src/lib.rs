//! # stepstare
//!
//! Coverage path planning for step-stare imaging systems, after Zhao,
//! "Coverage Path Planning with Adaptive Hyperbolic Grid for Step-Stare
//! Imaging System" (Drones 2024, 8(6), 242).
//!
//! The library is pure computation, in layers that only look down:
//! [`geometry`] (frames, camera, footprints, ROI validation) under
//! [`coverage`] (the planners) and [`path`] (rotation paths and the
//! schedule), [`metrics`] (coverage rate by exact clipping), then
//! [`planner`], the one pipeline from a request in SI units to a plan's
//! facts. [`field`] names what validation refuses, as data. [`api`] holds
//! the JSON shapes, their conversion to the planner's request, the
//! renderers and the HTTP service; [`store`] keeps profiles; [`dataset`]
//! and [`experiment`] reproduce the paper's evaluation.
//!
//! ```
//! use stepstare::budget::Budget;
//! use stepstare::geometry::{Platform, RoiShape};
//! use stepstare::path::PathKind;
//! use stepstare::planner::{Equipment, Limits, Request, plan};
//!
//! let roi = RoiShape::Circle { center: [1200.0, -300.0], radius: 900.0 };
//! let req = Request { path: PathKind::Tour, ..Request::new(Equipment::table1(), Platform::table1(), roi) };
//! let planned = plan(&req, &Limits::default(), &Budget::unlimited()).unwrap();
//! assert_eq!(planned.coverage.cells.len(), 12);
//! assert!(planned.coverage_rate >= 1.0 - 1e-9);
//! ```

pub mod api;
pub mod budget;
pub mod coverage;
pub mod dataset;
pub mod experiment;
pub mod field;
pub mod geometry;
pub mod metrics;
pub mod numerics;
pub mod path;
pub mod planner;
pub mod store;
pub mod terrain;
