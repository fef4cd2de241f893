//! Weighted local search for unicost set cover (after the row-weighting
//! local search of Gao et al., 2015), the combinatorial core of the lattice
//! step: choose `m` sets of orientations whose points cover a point sample.
//!
//! The scores are kept incrementally, so a swap costs what changes, not a
//! recount of every set it looks at: for each set the weight of its
//! uncovered points (what adding it would gain), and for each chosen set the
//! weight of the points only it covers (what removing it would lose). A
//! point's sole coverer is found from the sum of its covering sets' ids,
//! which is that id when one set covers it (duplicates in the start are
//! allowed).

use super::reduce::Lists;
use crate::budget::Budget;
use crate::coverage::PlanError;

/// The state of the search over `sets` (each set's points) and `of_point`
/// (each point's sets).
pub(super) struct SetCover<'a> {
    sets: &'a Lists,
    of_point: &'a Lists,
    /// Chosen sets covering each point.
    count: Vec<u32>,
    /// Sum of the ids of the chosen sets covering each point (wrapping).
    id_sum: Vec<u32>,
    weight: Vec<u32>,
    /// Weight of each set's uncovered points.
    gain: Vec<u32>,
    /// Weight of each chosen set's points no other chosen set covers.
    loss: Vec<u32>,
    /// The uncovered points, and where each sits in that list.
    uncovered: Vec<u32>,
    at: Vec<u32>,
    chosen: Vec<usize>,
    /// The fewest rows left uncovered by `m` sets during the last search,
    /// and those sets.
    closest: Option<(usize, Vec<usize>)>,
}

const NOWHERE: u32 = u32::MAX;

impl<'a> SetCover<'a> {
    /// Nothing chosen, every weight 1.
    pub(super) fn new(sets: &'a Lists, of_point: &'a Lists) -> Self {
        let n = of_point.len();
        SetCover {
            sets,
            of_point,
            count: vec![0; n],
            id_sum: vec![0; n],
            weight: vec![1; n],
            gain: sets.iter().map(|s| s.len() as u32).collect(),
            loss: vec![0; sets.len()],
            uncovered: (0..n as u32).collect(),
            at: (0..n as u32).collect(),
            chosen: Vec::new(),
            closest: None,
        }
    }

    /// The chosen sets.
    pub(super) fn chosen(&self) -> &[usize] {
        &self.chosen
    }

    fn cover_point(&mut self, i: usize) {
        let last = *self.uncovered.last().expect("an uncovered point is listed");
        let k = self.at[i] as usize;
        self.uncovered.swap_remove(k);
        if last as usize != i {
            self.at[last as usize] = k as u32;
        }
        self.at[i] = NOWHERE;
    }

    fn uncover_point(&mut self, i: usize) {
        self.at[i] = self.uncovered.len() as u32;
        self.uncovered.push(i as u32);
    }

    /// Choose set `s`.
    pub(super) fn add(&mut self, s: usize) {
        for &i in self.sets.get(s) {
            let i = i as usize;
            let w = self.weight[i];
            match self.count[i] {
                0 => {
                    for &t in self.of_point.get(i) {
                        self.gain[t as usize] -= w;
                    }
                    self.loss[s] += w;
                    self.cover_point(i);
                }
                1 => self.loss[self.id_sum[i] as usize] -= w,
                _ => {}
            }
            self.count[i] += 1;
            self.id_sum[i] = self.id_sum[i].wrapping_add(s as u32);
        }
        self.chosen.push(s);
    }

    /// Unchoose the `j`-th chosen set (the last one takes its place).
    pub(super) fn remove(&mut self, j: usize) -> usize {
        let s = self.chosen.swap_remove(j);
        for &i in self.sets.get(s) {
            let i = i as usize;
            let w = self.weight[i];
            self.count[i] -= 1;
            self.id_sum[i] = self.id_sum[i].wrapping_sub(s as u32);
            match self.count[i] {
                0 => {
                    for &t in self.of_point.get(i) {
                        self.gain[t as usize] += w;
                    }
                    self.loss[s] -= w;
                    self.uncover_point(i);
                }
                1 => self.loss[self.id_sum[i] as usize] += w,
                _ => {}
            }
        }
        s
    }

    /// Of the choices of `m` sets the last search made, the one that left
    /// the fewest rows uncovered, and how many.
    pub(super) fn closest(&self) -> Option<(&[usize], usize)> {
        self.closest.as_ref().map(|(open, c)| (c.as_slice(), *open))
    }

    /// Position in [`chosen`](Self::chosen) of the first chosen set that
    /// loses the least weight when removed.
    fn cheapest(&self) -> usize {
        let (j, _) = self.chosen.iter().enumerate().min_by_key(|&(_, &s)| self.loss[s]).expect("a set is chosen");
        j
    }

    /// Raise the weight of every uncovered point by one.
    fn raise_uncovered(&mut self) {
        for &i in &self.uncovered {
            self.weight[i as usize] += 1;
            for &t in self.of_point.get(i as usize) {
                self.gain[t as usize] += 1;
            }
        }
    }

    /// Search for a cover by `m` sets from the chosen ones, at most `steps`
    /// swaps: while more than `m` are chosen the cheapest goes; then each
    /// swap removes the cheapest and adds, among the sets covering an
    /// uncovered point picked by `next`, the one of most gain (not the set
    /// just removed), and raises the weights of what stays uncovered. True
    /// when the chosen sets cover every point.
    pub(super) fn search(&mut self, m: usize, steps: usize, mut next: impl FnMut() -> u64, budget: &Budget) -> Result<bool, PlanError> {
        self.closest = None;
        for round in 0..steps {
            if round % 100 == 99 {
                budget.check()?;
            }
            while self.chosen.len() > m {
                let j = self.cheapest();
                self.remove(j);
            }
            if self.uncovered.is_empty() {
                return Ok(true);
            }
            let j = self.cheapest();
            let removed = self.remove(j);
            let p = self.uncovered[(next() % self.uncovered.len() as u64) as usize] as usize;
            let add =
                self.of_point.get(p).iter().map(|&s| s as usize).filter(|&s| s != removed).max_by_key(|&s| self.gain[s]).unwrap_or(removed);
            self.add(add);
            if self.closest.as_ref().is_none_or(|(open, _)| self.uncovered.len() < *open) {
                self.closest = Some((self.uncovered.len(), self.chosen.clone()));
            }
            self.raise_uncovered();
        }
        Ok(false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::coverage::fewest::reduce::tests::{instance, lists};

    /// The scores recounted from scratch.
    fn recount(sc: &SetCover) -> (Vec<u32>, Vec<u32>, usize) {
        let covered = |i: usize| sc.chosen.iter().filter(|&&s| sc.sets.get(s).contains(&(i as u32))).count();
        let gain = sc.sets.iter().map(|s| s.iter().filter(|&&i| covered(i as usize) == 0).map(|&i| sc.weight[i as usize]).sum()).collect();
        let loss = (0..sc.sets.len())
            .map(|s| {
                if sc.chosen.contains(&s) {
                    sc.sets.get(s).iter().filter(|&&i| covered(i as usize) == 1).map(|&i| sc.weight[i as usize]).sum()
                } else {
                    0
                }
            })
            .collect();
        (gain, loss, (0..sc.count.len()).filter(|&i| covered(i) == 0).count())
    }

    #[test]
    fn incremental_scores_equal_a_recount() {
        for seed in 0..20 {
            let (sets, of_point) = instance(seed, 12, 40);
            let (sets, of_point) = (lists(&sets), lists(&of_point));
            let mut sc = SetCover::new(&sets, &of_point);
            // Duplicates in the start, as the lattice step may give.
            for s in [0, 3, 3, 7] {
                sc.add(s);
            }
            let mut z = seed;
            for _ in 0..50 {
                let _ = sc.search(
                    3,
                    1,
                    || {
                        z = super::super::mix(z, 3);
                        z
                    },
                    &Budget::unlimited(),
                );
                let (gain, loss, open) = recount(&sc);
                let gain_unchosen: Vec<u32> = (0..sets.len()).map(|s| if sc.chosen.contains(&s) { 0 } else { sc.gain[s] }).collect();
                let want_unchosen: Vec<u32> = (0..sets.len()).map(|s| if sc.chosen.contains(&s) { 0 } else { gain[s] }).collect();
                assert_eq!(gain_unchosen, want_unchosen, "seed {seed}");
                for &s in &sc.chosen {
                    assert_eq!(sc.loss[s], loss[s], "seed {seed}, set {s}");
                }
                assert_eq!(sc.uncovered.len(), open);
            }
        }
    }

    #[test]
    fn finds_a_cover_that_exists() {
        // Points 0..30 in a row; sets are windows of 10 at every offset:
        // three windows cover, two cannot.
        let sets: Vec<Vec<u32>> = (0..21).map(|a| (a..a + 10).collect()).collect();
        let mut of_point = vec![Vec::new(); 30];
        for (s, pts) in sets.iter().enumerate() {
            for &i in pts {
                of_point[i as usize].push(s as u32);
            }
        }
        let mut z = 1;
        let mut next = || {
            z = super::super::mix(z, 5);
            z
        };
        let (sets, of_point) = (lists(&sets), lists(&of_point));
        let mut sc = SetCover::new(&sets, &of_point);
        for s in [2, 5, 9, 14] {
            sc.add(s);
        }
        assert!(sc.search(3, 2000, &mut next, &Budget::unlimited()).unwrap());
        let mut chosen = sc.chosen().to_vec();
        chosen.sort();
        assert_eq!(chosen, vec![0, 10, 20]);
        assert!(!sc.search(2, 2000, &mut next, &Budget::unlimited()).unwrap());
    }
}
