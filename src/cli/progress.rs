//! Progress on standard error: a bar when stderr is a terminal and
//! `--quiet` was not given, nothing otherwise (a log or a pipe gets no
//! control sequences).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

/// A bar over `total` items of `unit` (a counter with its rate when the
/// total is unknown), hidden when `quiet` or when stderr is no terminal.
pub fn bar(total: Option<u64>, unit: &str, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let template = match total {
        Some(_) => format!("{{bar:40}} {{pos}}/{{len}} {unit}  {{per_sec}}  {{elapsed_precise}} (eta {{eta}})  {{msg}}"),
        None => format!("{{spinner}} {{pos}} {unit}  {{per_sec}}  {{elapsed_precise}}  {{msg}}"),
    };
    let bar = ProgressBar::with_draw_target(total, ProgressDrawTarget::stderr());
    bar.set_style(ProgressStyle::with_template(&template).unwrap_or_else(|_| ProgressStyle::default_bar()));
    bar
}

/// `eprintln!` that does not tear the bar.
pub fn note(bar: &ProgressBar, text: &str) {
    if bar.is_hidden() {
        eprintln!("{text}");
    } else {
        bar.suspend(|| eprintln!("{text}"));
    }
}
