//! The polar raster of the ROI that steers the ring widths: along each
//! ray from the nadir point, the nearest and farthest ROI point, and the
//! stares a ring would need by it.

use super::polar::wrap;
use super::stares_for;
use smallvec::SmallVec;
use std::f64::consts::{PI, TAU};
use std::sync::OnceLock;

/// Rays of the polar raster that steers the ring widths.
const RAYS: usize = 360;
/// Words of the raster's bit set.
const WORDS: usize = RAYS.div_ceil(64);

/// The polar raster: along each ray the nearest and farthest point inside
/// the ROI, and the words of its bit set that hold a ray meeting it.
pub(super) struct Raster {
    /// Per ray, the nearest and the farthest ROI point (`∞` and `−∞` on
    /// rays that miss it): what lies between, holes too, counts as
    /// inside, since the count only steers.
    near: Vec<f64>,
    far: Vec<f64>,
    words: Vec<Word>,
}

/// A word of the raster's bit set that holds a ray meeting the ROI: its
/// index, those rays, and over them the nearest farthest point and the
/// farthest nearest one (a ring from within the first takes every ray,
/// one out to beyond the second takes all it takes).
struct Word {
    index: usize,
    hit: u64,
    far_min: f64,
    near_max: f64,
}

impl Raster {
    /// The polar raster of the ROI's `edges` whose ends have the `angles`
    /// about the nadir point (even–odd: an odd count of crossings puts the
    /// nadir point inside, nearest at 0; `∞` and `−∞` on rays that miss it):
    /// every edge meets only the rays in its own sweep.
    pub(super) fn new(edges: &[([f64; 2], [f64; 2])], angles: &[[f64; 2]]) -> Raster {
        static RAY_DIRECTIONS: OnceLock<Vec<[f64; 2]>> = OnceLock::new();
        let step = TAU / RAYS as f64;
        let rays = RAY_DIRECTIONS.get_or_init(|| {
            (0..RAYS)
                .map(|k| {
                    let (s, c) = ((k as f64 + 0.5) * step - PI).sin_cos();
                    [s, c]
                })
                .collect()
        });
        let (mut near, mut far) = (vec![f64::INFINITY; RAYS], vec![f64::NEG_INFINITY; RAYS]);
        // Per ray: whether any edge crosses it, and the count's parity.
        let (mut hit, mut odd) = ([0u64; WORDS], [0u64; WORDS]);
        for (&(a, b), &[a0, b0]) in edges.iter().zip(angles) {
            let d = wrap(b0 - a0);
            let (from, len) = if d >= 0.0 { (a0, d) } else { (a0 + d, -d) };
            // The rays whose angle lies in the sweep (ray k points at
            // (k + ½) step − π), one more either way against rounding: a
            // ray through a vertex must meet the edge starting there.
            let x = (from + PI) / step - 0.5;
            let first = x.ceil() as i64 - 1;
            let count = (x + len / step).floor() as i64 + 2 - first;
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            let ae = a[0] * ey - a[1] * ex;
            for k in first..first + count {
                // Within a turn either way of the raster's range.
                let k = if k < 0 {
                    k + RAYS as i64
                } else if k >= RAYS as i64 {
                    k - RAYS as i64
                } else {
                    k
                } as usize;
                let [s, c] = rays[k];
                // Solve t u = a + j (b − a), t ≥ 0, 0 ≤ j < 1, with t = ae / den
                // and j = jn / den: their signs and bounds need no division.
                let den = c * ey - s * ex;
                let jn = a[0] * s - a[1] * c;
                let within = if den > 1e-300 {
                    ae >= 0.0 && jn >= 0.0 && jn < den
                } else if den < -1e-300 {
                    ae <= 0.0 && jn <= 0.0 && jn > den
                } else {
                    false
                };
                if within {
                    let t = ae / den;
                    near[k] = near[k].min(t);
                    far[k] = far[k].max(t);
                    hit[k / 64] |= 1 << (k % 64);
                    odd[k / 64] ^= 1 << (k % 64);
                }
            }
        }
        for (i, &word) in odd.iter().enumerate() {
            let mut w = word;
            while w != 0 {
                near[i * 64 + w.trailing_zeros() as usize] = 0.0;
                w &= w - 1;
            }
        }
        let words = (0..WORDS)
            .filter(|&i| hit[i] != 0)
            .map(|i| {
                let rays = i * 64..RAYS.min(i * 64 + 64);
                let (mut far_min, mut near_max) = (f64::INFINITY, f64::NEG_INFINITY);
                for (k, (&a, &b)) in near[rays.clone()].iter().zip(&far[rays]).enumerate() {
                    if hit[i] & (1 << k) != 0 {
                        far_min = far_min.min(b);
                        near_max = near_max.max(a);
                    }
                }
                Word { index: i, hit: hit[i], far_min, near_max }
            })
            .collect();
        Raster { near, far, words }
    }

    /// The raster's rays reaching out to the inner radius `r1`, for the
    /// estimates of every ring from it.
    pub(super) fn reaching(&self, r1: f64) -> Reaching {
        let mut words = SmallVec::new();
        for w in &self.words {
            let i = w.index;
            let (mask, near_max) = if w.far_min >= r1 {
                // Every ray of the word that meets the ROI reaches r1.
                (w.hit, w.near_max)
            } else {
                let rays = i * 64..RAYS.min(i * 64 + 64);
                let (mut mask, mut near_max) = (0, f64::NEG_INFINITY);
                // Branch-free: whether a ray reaches r1 is as good as random.
                for (k, (&a, &b)) in self.near[rays.clone()].iter().zip(&self.far[rays]).enumerate() {
                    let reaches = b >= r1;
                    mask |= u64::from(reaches) << k;
                    near_max = near_max.max(if reaches { a } else { f64::NEG_INFINITY });
                }
                (mask, near_max)
            };
            if mask != 0 {
                words.push((i, mask, near_max));
            }
        }
        Reaching { words }
    }

    /// Stares a ring from `from`'s radius to `r2` of half-width `w` would
    /// need, by the raster.
    pub(super) fn estimate(&self, from: &Reaching, r2: f64, w: f64) -> usize {
        // Runs for every radius candidate of a ring: rays as bits, a word
        // whose every ray starts within r2 taken whole.
        let mut bits = [0u64; WORDS];
        for &(i, mask, near_max) in &from.words {
            bits[i] = if near_max <= r2 {
                mask
            } else {
                let mut word = 0;
                for (k, &a) in self.near[i * 64..RAYS.min(i * 64 + 64)].iter().enumerate() {
                    word |= u64::from(a <= r2) << k;
                }
                word & mask
            };
        }
        let step = TAU / RAYS as f64;
        runs(&bits).map_or(0, |rs| rs.iter().map(|&(_, len)| stares_for(len as f64 * step, w)).sum())
    }
}

/// The raster's words holding rays that reach out to a ring's inner
/// radius: `(word, those rays, their nearest points' largest distance)`.
pub(super) struct Reaching {
    words: SmallVec<[(usize, u64, f64); WORDS]>,
}

/// The first ray from `from` whose bit is `set`, or [`RAYS`].
fn next_ray(bits: &[u64; WORDS], from: usize, set: bool) -> usize {
    let mut i = from / 64;
    let mut mask = !0u64 << (from % 64);
    while i < WORDS {
        let word = if set { bits[i] } else { !bits[i] } & mask;
        if word != 0 {
            return (i * 64 + word.trailing_zeros() as usize).min(RAYS);
        }
        i += 1;
        mask = !0;
    }
    RAYS
}

/// Runs of occupied raster rays as `(first ray, rays)`, joined across
/// the turn; one run of [`RAYS`] for a full turn; `None` for none.
fn runs(bits: &[u64; WORDS]) -> Option<Vec<(usize, usize)>> {
    let mut out: Vec<(usize, usize)> = Vec::new();
    let mut k = 0;
    loop {
        let s = next_ray(bits, k, true);
        if s >= RAYS {
            break;
        }
        let e = next_ray(bits, s, false);
        out.push((s, e - s));
        k = e;
    }
    if out.len() > 1 && out[0].0 == 0 {
        let last = out[out.len() - 1];
        if last.0 + last.1 == RAYS {
            out.pop();
            out[0] = (last.0, last.1 + out[0].1);
        }
    }
    (!out.is_empty()).then_some(out)
}
