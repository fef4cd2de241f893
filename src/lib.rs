//! # stepstare
//!
//! Coverage path planning for step-stare imaging systems, after Zhao,
//! "Coverage Path Planning with Adaptive Hyperbolic Grid for Step-Stare
//! Imaging System" (Drones 2024, 8(6), 242).
//!
//! The library is pure computation: [`geometry`] (frames, camera, footprints,
//! ROI validation), [`coverage`] (the planners), [`metrics`] (coverage rate by
//! exact clipping), [`dataset`] (the paper's random ROIs). [`api`] holds the
//! JSON shapes shared by the CLI and the HTTP service.
//!
//! ```
//! use stepstare::coverage::{plan, Method, PlanOptions, Scene};
//! use stepstare::geometry::{Camera, GimbalLimits, Platform, RoiShape};
//!
//! let roi = RoiShape::Circle { center: [1200.0, -300.0], radius: 900.0 };
//! let scene = Scene::new(Camera::table1(), Platform::table1(), GimbalLimits::default(), Some(2.0), &roi).unwrap();
//! let cov = plan(Method::Ahg, &scene, &PlanOptions::default()).unwrap();
//! let cr = stepstare::metrics::coverage_rate(&scene, &cov);
//! assert!(cr >= 1.0 - 1e-9);
//! ```

pub mod api;
pub mod budget;
pub mod coverage;
pub mod dataset;
pub mod experiment;
pub mod geometry;
pub mod metrics;
pub mod motion;
pub mod numerics;
pub mod path;
pub mod store;
