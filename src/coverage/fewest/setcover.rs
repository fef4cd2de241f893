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

use crate::budget::Budget;
use crate::coverage::PlanError;

/// Lists of ids in one buffer, list `i` being `items[start[i]..start[i + 1]]`:
/// the search walks these lists on every swap, and one buffer keeps them
/// together in the cache.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct Lists {
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Lists {
    /// The lists in order.
    pub(super) fn from_lists<'l>(lists: impl IntoIterator<Item = &'l [u32]>) -> Self {
        let mut start = vec![0];
        let mut items = Vec::new();
        for list in lists {
            items.extend_from_slice(list);
            start.push(items.len() as u32);
        }
        Lists { start, items }
    }

    /// Lists `0..n` from `(list, item)` pairs, each list's items in the
    /// pairs' order.
    pub(super) fn from_pairs(n: usize, pairs: &[(u32, u32)]) -> Self {
        let mut start = vec![0u32; n + 1];
        for &(l, _) in pairs {
            start[l as usize + 1] += 1;
        }
        for l in 0..n {
            start[l + 1] += start[l];
        }
        let mut next = start.clone();
        let mut items = vec![0; pairs.len()];
        for &(l, x) in pairs {
            items[next[l as usize] as usize] = x;
            next[l as usize] += 1;
        }
        Lists { start, items }
    }

    /// How many lists.
    pub(super) fn len(&self) -> usize {
        self.start.len() - 1
    }

    /// List `i`.
    pub(super) fn get(&self, i: usize) -> &[u32] {
        &self.items[self.start[i] as usize..self.start[i + 1] as usize]
    }

    /// Every list in order.
    pub(super) fn iter(&self) -> impl Iterator<Item = &[u32]> + Clone {
        (0..self.len()).map(|i| self.get(i))
    }
}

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

/// The rows worth covering, for sets numbered below `sets`: one of each
/// distinct list of sets (ascending), and none that holds all the sets of
/// another (covering that one covers it). Each row is a point's sets.
pub(super) fn essential_rows<'r>(rows: impl Iterator<Item = &'r [u32]>, sets: usize) -> Lists {
    // Neighbouring points often share their sets: dropping repeats in a
    // run first leaves the sort less to do.
    let mut rows: Vec<&[u32]> = rows.collect();
    rows.dedup();
    rows.sort_unstable();
    rows.dedup();
    let rows_of_set = members_of(rows.iter().copied(), sets);
    let sig: Vec<u64> = rows.iter().map(|r| signature(r)).collect();
    // A strict subset dominates; the relation is a partial order, so every
    // dropped row keeps a minimal one below it whatever the order.
    let mut kept = vec![true; rows.len()];
    for (a, row) in rows.iter().enumerate() {
        let Some(&rarest) = row.iter().min_by_key(|&&s| rows_of_set.get(s as usize).len()) else { continue };
        for &b in rows_of_set.get(rarest as usize) {
            let b = b as usize;
            if kept[b] && rows[b].len() > row.len() && sig[a] & !sig[b] == 0 && is_subset(row, rows[b]) {
                kept[b] = false;
            }
        }
    }
    Lists::from_lists(rows.into_iter().zip(kept).filter(|&(_, k)| k).map(|(r, _)| r))
}

/// A set cover instance cut down to what matters: the sets worth choosing
/// (none whose rows are all another's: the other serves at least as well),
/// the essential rows over them, and for every set the kept one that
/// replaces it.
pub(super) struct Reduced {
    /// Each essential row's kept sets.
    pub(super) rows: Lists,
    /// Each set's essential rows (empty for a set not kept).
    pub(super) sets: Lists,
    replaced_by: Vec<u32>,
}

impl Reduced {
    /// The instance of `sets` sets whose rows are `of_point`. Dropping
    /// sets can make more rows inessential and dropping rows more sets
    /// dominated, so both are repeated until neither changes.
    pub(super) fn new(of_point: &Lists, sets: usize) -> Self {
        let mut rows = essential_rows(of_point.iter(), sets);
        let mut replaced_by: Vec<u32> = (0..sets as u32).collect();
        let mut kept = vec![true; sets];
        loop {
            let members = members_of(rows.iter(), sets);
            let sig: Vec<u64> = members.iter().map(signature).collect();
            let mut dropped = false;
            for s in 0..sets {
                let own = members.get(s);
                let Some(&rarest) = own.iter().min_by_key(|&&r| rows.get(r as usize).len()) else { continue };
                // Of equal sets the first is kept.
                let by = rows.get(rarest as usize).iter().map(|&t| t as usize).find(|&t| {
                    let other = members.get(t);
                    t != s
                        && kept[t]
                        && (other.len() > own.len() || (other.len() == own.len() && t < s))
                        && sig[s] & !sig[t] == 0
                        && is_subset(own, other)
                });
                if let Some(t) = by {
                    kept[s] = false;
                    replaced_by[s] = t as u32;
                    dropped = true;
                }
            }
            if !dropped {
                break;
            }
            let kept_rows: Vec<Vec<u32>> = rows.iter().map(|r| r.iter().copied().filter(|&t| kept[t as usize]).collect()).collect();
            rows = essential_rows(kept_rows.iter().map(Vec::as_slice), sets);
        }
        // A replacement may itself have been replaced since; dominance is
        // a strict order, so every chain ends at a kept set.
        for s in 0..sets {
            let mut t = replaced_by[s] as usize;
            while !kept[t] {
                t = replaced_by[t] as usize;
            }
            replaced_by[s] = t as u32;
        }
        let sets = members_of(rows.iter(), sets);
        Reduced { rows, sets, replaced_by }
    }

    /// The kept set that serves for set `s`.
    pub(super) fn replacement(&self, s: usize) -> usize {
        self.replaced_by[s] as usize
    }
}

/// A 64-bit summary of a list: a list's summary has every bit of its
/// subsets' summaries, so most lists that are not subsets are told apart
/// without a walk.
fn signature(list: &[u32]) -> u64 {
    list.iter().fold(0, |m, &x| m | 1 << (x.wrapping_mul(0x9E37_79B9) >> 26))
}

/// Whether ascending `a` is a subset of ascending `b`.
fn is_subset(a: &[u32], b: &[u32]) -> bool {
    let mut rest = b.iter();
    a.iter().all(|x| rest.by_ref().find(|&y| y >= x) == Some(x))
}

/// Each set's rows (ascending), from each row's sets.
pub(super) fn members_of<'r>(rows: impl Iterator<Item = &'r [u32]> + Clone, sets: usize) -> Lists {
    let mut start = vec![0u32; sets + 1];
    for row in rows.clone() {
        for &s in row {
            start[s as usize + 1] += 1;
        }
    }
    for s in 0..sets {
        start[s + 1] += start[s];
    }
    let mut next = start.clone();
    let mut items = vec![0; start[sets] as usize];
    for (r, row) in rows.enumerate() {
        for &s in row {
            items[next[s as usize] as usize] = r as u32;
            next[s as usize] += 1;
        }
    }
    Lists { start, items }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    fn lists(v: &[Vec<u32>]) -> Lists {
        Lists::from_lists(v.iter().map(Vec::as_slice))
    }

    fn instance(seed: u64, sets: usize, points: usize) -> (Vec<Vec<u32>>, Vec<Vec<u32>>) {
        let mut z = seed;
        let mut rand = move || {
            z = super::super::mix(z, 7);
            z
        };
        let mut of_set: Vec<Vec<u32>> = (0..sets)
            .map(|_| {
                let mut s: Vec<u32> = (0..points as u32).filter(|_| rand() % 4 == 0).collect();
                s.dedup();
                s
            })
            .collect();
        // Every point in some set.
        for i in 0..points {
            if !of_set.iter().any(|s| s.contains(&(i as u32))) {
                of_set[i % sets].push(i as u32);
            }
        }
        let mut of_point = vec![Vec::new(); points];
        for (s, pts) in of_set.iter().enumerate() {
            for &i in pts {
                of_point[i as usize].push(s as u32);
            }
        }
        (of_set, of_point)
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

    #[test]
    fn essential_rows_keep_what_a_cover_must_cover() {
        for seed in 0..20 {
            let (sets, of_point) = instance(seed, 10, 30);
            let rows = essential_rows(of_point.iter().map(Vec::as_slice), sets.len());
            // Every point's row holds a kept row, and no kept row holds another.
            for row in &of_point {
                assert!(rows.iter().any(|r| is_subset(r, row)), "seed {seed}");
            }
            for (a, ra) in rows.iter().enumerate() {
                for (b, rb) in rows.iter().enumerate() {
                    assert!(a == b || !is_subset(ra, rb), "seed {seed}: {ra:?} in {rb:?}");
                }
            }
            // So a choice covers the kept rows exactly when it covers every point.
            for mask in 0u32..(1 << sets.len()) {
                let covers = |r: &[u32]| r.iter().any(|&s| mask & (1 << s) != 0);
                assert_eq!(rows.iter().all(covers), of_point.iter().all(|r| covers(r)), "seed {seed}, choice {mask:b}");
            }
        }
    }

    #[test]
    fn reduced_instance_keeps_every_cover_and_its_size() {
        for seed in 0..20 {
            let (sets, of_point) = instance(seed + 100, 10, 30);
            // Repeats and subsets, as neighbouring lattice orientations give.
            let mut of_point = of_point;
            for row in &mut of_point {
                if row.contains(&2) {
                    row.push(10);
                }
                if row.contains(&3) && row.contains(&4) {
                    row.push(11);
                }
            }
            let n = sets.len() + 2;
            let red = Reduced::new(&lists(&of_point), n);
            let covers_points = |mask: u32| of_point.iter().all(|r| r.iter().any(|&s| mask & (1 << s) != 0));
            let covers_rows = |mask: u32| red.rows.iter().all(|r| r.iter().any(|&s| mask & (1 << s) != 0));
            let kept = |s: usize| red.replacement(s) == s;
            // No kept set that covers a row has its rows all in another's.
            for a in (0..n).filter(|&a| kept(a) && !red.sets.get(a).is_empty()) {
                for b in (0..n).filter(|&b| b != a && kept(b)) {
                    assert!(!is_subset(red.sets.get(a), red.sets.get(b)), "seed {seed}: set {a} within {b}");
                }
            }
            for mask in 0u32..(1 << n) {
                let replaced = (0..n).filter(|&s| mask & (1 << s) != 0).fold(0u32, |m, s| m | 1 << red.replacement(s));
                // Replacing each set by its replacement keeps a cover a
                // cover, with no more sets.
                if covers_points(mask) {
                    assert!(covers_points(replaced), "seed {seed}, choice {mask:b}");
                }
                assert!(replaced.count_ones() <= mask.count_ones());
                // Over kept sets, the reduced rows say exactly what covers.
                if (0..n).all(|s| mask & (1 << s) == 0 || kept(s)) {
                    assert_eq!(covers_rows(mask), covers_points(mask), "seed {seed}, choice {mask:b}");
                }
            }
            // Only kept sets appear in the rows, and each set's rows are listed.
            for (r, row) in red.rows.iter().enumerate() {
                for &s in row {
                    assert!(kept(s as usize) && red.sets.get(s as usize).contains(&(r as u32)));
                }
            }
        }
    }
}
