//! `yaw_pitch` against `roll_pitch` planning time, the two kinds in turn
//! within one process, so that a burst of load on a shared host lands on
//! both (the kinds bench times each kind in a block of its own).
//!
//! Each round plans the kinds bench's 80 ROIs (seed 5, 4 per group, AHG,
//! the whole plan without a path) `ITERS` times per kind; printed are
//! each kind's cells, its fastest and median round, and the median of the
//! rounds' ratios.
//!
//! ```text
//! cargo run --release --example kinds_interleaved [ROUNDS] [ITERS]
//! ```

use std::hint::black_box;
use std::time::Instant;
use stepstare::budget::Budget;
use stepstare::dataset::generate;
use stepstare::geometry::{GimbalKind, Platform};
use stepstare::planner::{Equipment, Limits, Request, plan};

fn main() {
    let arg = |k: usize, default: usize| std::env::args().nth(k).and_then(|s| s.parse().ok()).unwrap_or(default);
    let (rounds, iters) = (arg(1, 9).max(1), arg(2, 20).max(1));
    let data = generate(5, 4).expect("the dataset fills");
    let (limits, budget) = (Limits::default(), Budget::unlimited());
    let requests = |kind| -> Vec<Request> {
        data.iter().map(|s| Request::new(Equipment { kind, ..Equipment::table1() }, Platform::table1(), s.roi.clone())).collect()
    };
    let kinds = [requests(GimbalKind::RollPitch), requests(GimbalKind::YawPitch)];
    for (name, reqs) in ["roll_pitch", "yaw_pitch"].iter().zip(&kinds) {
        let cells: usize = reqs.iter().map(|r| plan(r, &limits, &budget).expect("plannable").coverage.cells.len()).sum();
        println!("{name}: {cells} cells over {} ROIs", reqs.len());
    }
    // Microseconds per ROI of one round.
    let round = |reqs: &[Request]| {
        let t = Instant::now();
        for _ in 0..iters {
            for r in reqs {
                black_box(plan(r, &limits, &budget).expect("plannable"));
            }
        }
        t.elapsed().as_secs_f64() * 1e6 / (iters * reqs.len()) as f64
    };
    let (mut roll, mut yaw, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..rounds {
        let (r, y) = (round(&kinds[0]), round(&kinds[1]));
        roll.push(r);
        yaw.push(y);
        ratio.push(y / r);
    }
    let sorted = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v
    };
    let (roll, yaw, ratio) = (sorted(roll), sorted(yaw), sorted(ratio));
    let m = rounds / 2;
    println!("roll_pitch: fastest {:.1} µs, median {:.1} µs per ROI", roll[0], roll[m]);
    println!("yaw_pitch: fastest {:.1} µs, median {:.1} µs per ROI", yaw[0], yaw[m]);
    println!("yaw_pitch / roll_pitch: median of the rounds' ratios {:.2}", ratio[m]);
}
