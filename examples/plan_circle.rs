//! The README's plan from Rust: the paper's Table 1 camera at 5000 m, a
//! circle of 900 m, AHG and the optimal closed tour.
//!
//! `cargo run --release --example plan_circle`

use stepstare::budget::Budget;
use stepstare::geometry::{Platform, RoiShape};
use stepstare::path::PathKind;
use stepstare::planner::{Equipment, Limits, Request, plan};

fn main() {
    let roi = RoiShape::Circle { center: [1200.0, -300.0], radius: 900.0 };
    let request = Request { path: PathKind::Tour, ..Request::new(Equipment::table1(), Platform::table1(), roi) };
    let planned = match plan(&request, &Limits::default(), &Budget::unlimited()) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("no plan: {e}");
            std::process::exit(1);
        }
    };
    for (i, c) in planned.coverage.cells.iter().enumerate() {
        println!(
            "cell {i:2}: zone {}, pitch {:8.3}°, roll {:8.3}°",
            c.zone,
            c.orientation.pitch.to_degrees(),
            c.orientation.roll.to_degrees()
        );
    }
    if let (Some(path), Some(length)) = (&planned.path, &planned.path_length) {
        println!("tour {:?}: {:.2}° (optimal: {})", path.order, length.angle.to_degrees(), path.optimal);
    }
    println!("coverage rate {} (exact clipping)", planned.coverage_rate);
}
