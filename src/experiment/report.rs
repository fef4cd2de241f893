//! The markdown report of the paper's experiments: Tables 2–7, Fig. 13's
//! data and the headline claims, from every method's outcome on every
//! sample.

use super::{ABLATIONS, COMPARED, COMPLETE, Outcome, REPEATS, SampleResult, fewest};
use crate::coverage::Method;
use crate::dataset::{GROUPS, RoiKind};
use std::fmt::Write as _;

/// Mean and sample standard deviation.
fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / n;
    let var = if v.len() > 1 { v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0) } else { 0.0 };
    (m, var.sqrt())
}

fn short(m: Method) -> &'static str {
    match m {
        Method::Ahg => "AHG",
        Method::FloodFill => "FF",
        Method::Pso => "PSO",
        Method::Sidewinder => "RS",
        Method::GridFill => "grid_fill",
        Method::ShgFill => "shg_fill",
        Method::GridDco => "grid_dco",
        Method::FewestCells => "fewest",
    }
}

/// What the report says about how it was made.
#[derive(Debug, Clone)]
pub struct RunInfo {
    /// The command line that produced the report.
    pub command: String,
    /// Dataset seed.
    pub seed: u64,
    /// Samples per group and type.
    pub per_group: usize,
    /// Logical CPUs of the machine.
    pub cpus: usize,
    /// Wall time of the whole run, seconds.
    pub seconds: f64,
}

struct Report<'a> {
    results: &'a [SampleResult],
    out: String,
}

impl Report<'_> {
    fn rows(&self, kind: RoiKind, group: usize) -> impl Iterator<Item = &SampleResult> {
        self.results.iter().filter(move |r| r.kind == kind && r.group == group)
    }

    fn values(&self, kind: RoiKind, group: Option<usize>, m: Method, f: &dyn Fn(&Outcome) -> Option<f64>) -> Vec<f64> {
        values(self.results, kind, group, m, f)
    }

    /// One table: a row per group, `cols` methods for circles then polygons.
    fn group_table(
        &mut self,
        title: &str,
        note: &str,
        cols: &[Method],
        unit: &str,
        f: &dyn Fn(&Outcome) -> Option<f64>,
        fmt: &dyn Fn(f64, f64) -> String,
    ) {
        let _ = writeln!(self.out, "## {title}\n\n{note}\n");
        let mut head = String::from("| Group |");
        let mut rule = String::from("| --- |");
        for kind in RoiKind::ALL {
            for m in cols {
                let _ = write!(head, " {} {}{} |", kind.name(), short(*m), unit);
                rule.push_str(" ---: |");
            }
        }
        let _ = writeln!(self.out, "{head}\n{rule}");
        for g in 1..=GROUPS {
            if self.rows(RoiKind::Circle, g).next().is_none() && self.rows(RoiKind::Polygon, g).next().is_none() {
                continue;
            }
            let mut line = format!("| {g} |");
            for kind in RoiKind::ALL {
                for m in cols {
                    let (mean, sd) = mean_sd(&self.values(kind, Some(g), *m, f));
                    let _ = write!(line, " {} |", if mean.is_nan() { "–".to_string() } else { fmt(mean, sd) });
                }
            }
            let _ = writeln!(self.out, "{line}");
        }
        let mut line = String::from("| all |");
        for kind in RoiKind::ALL {
            for m in cols {
                let (mean, sd) = mean_sd(&self.values(kind, None, *m, f));
                let _ = write!(line, " {} |", if mean.is_nan() { "–".to_string() } else { fmt(mean, sd) });
            }
        }
        let _ = writeln!(self.out, "{line}\n");
    }
}

/// `f` of method `m`'s outcomes on the samples of `kind` (one group or all).
fn values(results: &[SampleResult], kind: RoiKind, group: Option<usize>, m: Method, f: &dyn Fn(&Outcome) -> Option<f64>) -> Vec<f64> {
    results.iter().filter(|r| r.kind == kind && group.is_none_or(|g| r.group == g)).filter_map(|r| f(r.of(m))).collect()
}

/// Round up to `d` decimals (the paper's rule for standard deviations).
fn up(x: f64, d: i32) -> f64 {
    let k = 10f64.powi(d);
    ((x * k - 1e-9).ceil() / k).max(0.0) + 0.0
}

/// Truncate to `d` decimals (the paper's rule for means, so 99.99996 % never
/// shows as 100 %).
fn trunc(x: f64, d: i32) -> f64 {
    let k = 10f64.powi(d);
    (x * k + 1e-9).floor() / k
}

/// Relative path-length gain of AHG over `other` (tour or boustrophedon),
/// averaged over groups as the paper does: mean over groups of
/// `1 − mean PL(AHG) / mean PL(other)`.
fn gain(results: &[SampleResult], kind: RoiKind, other: Method, tour: bool) -> f64 {
    let pick = |o: &Outcome| if tour { o.tour.map(|t| t.0) } else { o.boustrophedon.map(|b| b.0) };
    let mut gains = Vec::new();
    for g in 1..=GROUPS {
        let (a, _) = mean_sd(&values(results, kind, Some(g), Method::Ahg, &pick));
        let (b, _) = mean_sd(&values(results, kind, Some(g), other, &pick));
        if a.is_finite() && b.is_finite() && b > 0.0 {
            gains.push(1.0 - a / b);
        }
    }
    mean_sd(&gains).0
}

/// The markdown report of a run.
pub fn report(results: &[SampleResult], info: &RunInfo) -> String {
    let mut r = Report { results, out: String::new() };
    let count = |k: RoiKind| results.iter().filter(|x| x.kind == k).count();
    let _ = writeln!(
        r.out,
        "# Reproduction of the paper's experiments (Sec. 5)\n\n\
         Produced by `{}` in {:.1} s on a machine with {} logical CPUs, one sample at a time.\n\
         Dataset: seed {}, {} per group and type ({} circles, {} convex polygons; Table 1 camera,\n\
         platform at the origin, h = 5000 m, heading 20°, 2 m threshold). Times are wall-clock\n\
         medians of {REPEATS} runs per sample (PSO: one run), in milliseconds; the paper's are Matlab\n\
         (PSO in seconds). Path lengths are Chebyshev degrees (Eq. 38). Means ± sample standard\n\
         deviations; CR means are truncated and deviations rounded up, as in the paper.\n",
        info.command,
        info.seconds,
        info.cpus,
        info.seed,
        info.per_group,
        count(RoiKind::Circle),
        count(RoiKind::Polygon)
    );

    let _ = writeln!(
        r.out,
        "## Table 2\n\nP(CR = 1) for the four SHG/DCO combinations (CR ≥ 1 − 1e-9 by clipping). The paper's values in brackets.\n"
    );
    let _ = writeln!(r.out, "| SHG | DCO | method | circle | polygon |\n| --- | --- | --- | ---: | ---: |");
    let paper = [("69.5", "42.0"), ("100.0", "100.0"), ("98.0", "97.5"), ("100.0", "100.0")];
    for ((shg, dco, m), (pc, pp)) in ABLATIONS.iter().zip(paper) {
        let p = |k: RoiKind| {
            let v = r.values(k, None, *m, &|o| Some(f64::from(u8::from(o.coverage_rate >= COMPLETE))));
            100.0 * mean_sd(&v).0
        };
        let mark = |b: bool| if b { "✓" } else { "✗" };
        let _ = writeln!(
            r.out,
            "| {} | {} | `{}` | {:.1} % ({pc} %) | {:.1} % ({pp} %) |",
            mark(*shg),
            mark(*dco),
            m.name(),
            p(RoiKind::Circle),
            p(RoiKind::Polygon)
        );
    }
    let _ = writeln!(r.out);

    let pct = |m: f64, s: f64| format!("{:.3} ± {:.3}", trunc(100.0 * m, 3), up(100.0 * s, 3));
    let num = |m: f64, s: f64| format!("{m:.1} ± {s:.1}");
    let ms = |m: f64, s: f64| if m < 1.0 { format!("{m:.4} ± {s:.4}") } else { format!("{m:.1} ± {s:.1}") };
    r.group_table("Table 3", "Coverage rate CR (%).", &COMPARED, " CR", &|o| Some(o.coverage_rate), &pct);
    r.group_table("Table 4", "Number of cells NC.", &COMPARED, " NC", &|o| Some(o.cells as f64), &num);
    r.group_table("Table 5", "Coverage computation time CCT (ms).", &COMPARED, " ms", &|o| Some(o.coverage_ms), &ms);
    let no_pso = [Method::Ahg, Method::FloodFill, Method::Sidewinder];
    r.group_table(
        "Table 6",
        "Overall computation time with the boustrophedon path, OCTB (ms): coverage + path.",
        &no_pso,
        " ms",
        &|o| o.boustrophedon.map(|b| o.coverage_ms + b.1),
        &ms,
    );
    r.group_table(
        "Table 7",
        "Overall computation time with the branch-and-bound tour, OCTBB (ms): coverage + tour.",
        &COMPARED,
        " ms",
        &|o| o.tour.map(|t| o.coverage_ms + t.1),
        &ms,
    );
    r.group_table(
        "Figure 13 (a, b)",
        "Boustrophedon path length PL (degrees) per group.",
        &no_pso,
        " °",
        &|o| o.boustrophedon.map(|b| b.0),
        &num,
    );
    r.group_table(
        "Figure 13 (c, d)",
        "Branch-and-bound (closed tour) path length PL (degrees) per group.",
        &COMPARED,
        " °",
        &|o| o.tour.map(|t| t.0),
        &num,
    );

    let _ = writeln!(
        r.out,
        "## Headline claims\n\nThe paper's claims (docs/geometry.md, last paragraph), checked against the numbers above.\n"
    );
    let all = |m: Method, k: RoiKind| results.iter().filter(|x| x.kind == k).all(|x| x.of(m).coverage_rate >= COMPLETE);
    let complete = |m: Method, k: RoiKind| results.iter().filter(|x| x.kind == k && x.of(m).coverage_rate >= COMPLETE).count();
    let verdict = |b: bool| if b { "**holds**" } else { "**does not hold**" };
    let (nc, np) = (count(RoiKind::Circle), count(RoiKind::Polygon));
    for (m, claim_complete) in [(Method::Ahg, true), (Method::Sidewinder, true), (Method::FloodFill, false), (Method::Pso, false)] {
        let holds = if claim_complete {
            all(m, RoiKind::Circle) && all(m, RoiKind::Polygon)
        } else {
            !(all(m, RoiKind::Circle) && all(m, RoiKind::Polygon))
        };
        let _ = writeln!(
            r.out,
            "- {} {} CR = 100 % on every sample: {}. Complete on {}/{nc} circles and {}/{np} polygons.",
            short(m),
            if claim_complete { "reaches" } else { "does not reach" },
            verdict(holds),
            complete(m, RoiKind::Circle),
            complete(m, RoiKind::Polygon)
        );
    }
    let fewest = RoiKind::ALL.iter().all(|&k| {
        (1..=GROUPS).all(|g| {
            let p = mean_sd(&r.values(k, Some(g), Method::Pso, &|o| Some(o.cells as f64))).0;
            p.is_nan() || COMPARED.iter().all(|&m| p <= mean_sd(&r.values(k, Some(g), m, &|o| Some(o.cells as f64))).0 + 1e-12)
        })
    });
    let means = |k: RoiKind| {
        COMPARED
            .iter()
            .map(|&m| format!("{} {:.2}", short(m), mean_sd(&r.values(k, None, m, &|o| Some(o.cells as f64))).0))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = writeln!(
        r.out,
        "- PSO has the fewest cells (lowest mean NC in every group): {}. Mean NC circles: {}; polygons: {}.",
        verdict(fewest),
        means(RoiKind::Circle),
        means(RoiKind::Polygon)
    );
    for (other, paper_c, paper_p) in [(Method::Sidewinder, 27.29, 16.71), (Method::FloodFill, 42.62, 38.61)] {
        let (gc, gp) = (gain(results, RoiKind::Circle, other, true), gain(results, RoiKind::Polygon, other, true));
        let _ = writeln!(
            r.out,
            "- AHG's branch-and-bound path is {paper_c} % (circles) and {paper_p} % (polygons) shorter than {}'s: {} in direction; ours {:.2} % and {:.2} % (mean over groups of 1 − PL_AHG / PL_{}).",
            short(other),
            verdict(gc > 0.0 && gp > 0.0),
            100.0 * gc,
            100.0 * gp,
            short(other)
        );
    }
    let max_of = |m: Method| results.iter().map(|x| x.of(m).coverage_ms).fold(f64::NEG_INFINITY, f64::max);
    let min_of = |m: Method| results.iter().map(|x| x.of(m).coverage_ms).fold(f64::INFINITY, f64::min);
    let ahg_max = max_of(Method::Ahg);
    let pso_min = min_of(Method::Pso);
    let _ =
        writeln!(r.out, "- AHG's coverage planning took at most 12.7 ms: {}; ours at most {:.4} ms.", verdict(ahg_max <= 12.7), ahg_max);
    let _ = writeln!(
        r.out,
        "- PSO's coverage planning took at least 31.3 s: {}; ours at least {:.1} ms (same machine, same run).",
        verdict(pso_min >= 31_300.0),
        pso_min
    );
    let ratio = pso_min / ahg_max;
    let mean_of = |m: Method| mean_sd(&results.iter().map(|x| x.of(m).coverage_ms).collect::<Vec<_>>()).0;
    let _ = writeln!(
        r.out,
        "- AHG plans at least 2464× faster than PSO (the paper's fastest PSO over its slowest AHG, 31.3 s / 12.7 ms): {}; ours: fastest PSO / slowest AHG = {:.0}×, mean PSO / mean AHG = {:.0}×.",
        verdict(ratio >= 2464.0),
        ratio,
        mean_of(Method::Pso) / mean_of(Method::Ahg)
    );
    let _ = writeln!(r.out);
    r.out + &fewest::table(results)
}
