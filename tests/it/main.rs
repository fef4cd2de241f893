//! The integration tests, one binary: each module drives the library, the
//! binary or the server from outside, with the fixtures of [`common`].
//! Tests that need what a machine may lack (PostgreSQL, a browser, MAVSDK,
//! podman, root) are `#[ignore = "needs …"]`; `.ci/run` installs those and
//! runs them with `--include-ignored`.

mod common;

mod baselines;
mod browser;
mod cancel;
mod cli;
mod compose;
mod container;
mod coverage_props;
mod coverage_rate;
mod fewest;
mod fuzz;
mod geodetic;
mod ground_control;
mod hardening;
mod http;
mod kinds;
mod kubernetes;
mod mission;
mod motion;
mod ops;
mod paths;
mod postgres;
mod quick;
mod regions;
mod schedule;
mod stream;
mod terrain;
mod terrain_answers;
mod terrain_dem;
mod terrain_flat;
mod terrain_hostile;
mod terrain_moving;
mod terrain_plan;
mod terrain_props;
mod validation;
mod wire;
