//! Set cover instances cut down before the search: the sample points
//! worth covering (essential rows) and the orientations worth choosing
//! (dominant sets), in compressed lists.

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

/// The rows worth covering, for sets numbered below `sets`: one of each
/// distinct list of sets (ascending), and none that holds all the sets of
/// another (covering that one covers it), in ascending order. Each row is
/// a point's sets.
pub(super) fn essential_rows<'r>(rows: impl Iterator<Item = &'r [u32]>, sets: usize) -> Lists {
    // Neighbouring points often share their sets: dropping repeats in a
    // run first leaves the sort less to do.
    let mut rows: Vec<&[u32]> = rows.collect();
    rows.dedup();
    rows.sort_unstable_by(|a, b| a.len().cmp(&b.len()).then_with(|| a.cmp(b)));
    rows.dedup();
    // A strict subset dominates, so the minimal rows are kept. Shorter
    // rows go first: by a row's turn its strict subsets have had theirs,
    // so a row already dropped is passed over — whatever holds it holds
    // the minimal row below it, which drops that too. Only the minimal
    // rows then walk their rarest set's rows, and only the longer ones:
    // numbered by length, each set's rows come shortest first, so a walk
    // starts past those no longer than the row, and the rows it finds
    // dropped are taken out of the list for the walks after it.
    let Lists { start, items: mut of_set } = members_of(rows.iter().copied(), sets);
    let (mut from, mut end) = (start[..sets].to_vec(), start[1..].to_vec());
    let sig: Vec<u64> = rows.iter().map(|r| signature(r)).collect();
    let mut kept = vec![true; rows.len()];
    for (a, &row) in rows.iter().enumerate() {
        if !kept[a] {
            continue;
        }
        let Some(&rarest) = row.iter().min_by_key(|&&s| end[s as usize] - from[s as usize]) else { continue };
        let s = rarest as usize;
        let mut first = from[s] as usize;
        while first < end[s] as usize && rows[of_set[first] as usize].len() <= row.len() {
            first += 1;
        }
        from[s] = first as u32;
        let mut live = first;
        for k in first..end[s] as usize {
            let b = of_set[k] as usize;
            if !kept[b] {
                continue;
            }
            if sig[a] & !sig[b] == 0 && is_subset(row, rows[b]) {
                kept[b] = false;
                continue;
            }
            of_set[live] = b as u32;
            live += 1;
        }
        end[s] = live as u32;
    }
    let mut minimal: Vec<&[u32]> = rows.into_iter().zip(kept).filter(|&(_, k)| k).map(|(r, _)| r).collect();
    minimal.sort_unstable();
    Lists::from_lists(minimal)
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
        let mut checked = vec![u32::MAX; sets];
        let members = loop {
            let members = members_of(rows.iter(), sets);
            let sig: Vec<u64> = members.iter().map(signature).collect();
            let mut dropped = false;
            for s in 0..sets {
                let own = members.get(s);
                // A set that lost no row since its last check, when nothing
                // dominated it, is still not dominated: every set kept then
                // either missed one of its rows, which it still misses (rows
                // only go), or had exactly its rows and comes later.
                if own.len() as u32 == checked[s] {
                    continue;
                }
                checked[s] = own.len() as u32;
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
                break members;
            }
            // Built in place with the old rows' size reserved: through a
            // from_lists generic over iterators the planner was slower in
            // a side-by-side probe (medians 100–128 against 88–96 ms).
            let mut kept_rows = Lists { start: vec![0], items: Vec::with_capacity(rows.items.len()) };
            for row in rows.iter() {
                kept_rows.items.extend(row.iter().copied().filter(|&t| kept[t as usize]));
                kept_rows.start.push(kept_rows.items.len() as u32);
            }
            rows = essential_rows(kept_rows.iter(), sets);
        };
        // A replacement may itself have been replaced since; dominance is
        // a strict order, so every chain ends at a kept set.
        for s in 0..sets {
            let mut t = replaced_by[s] as usize;
            while !kept[t] {
                t = replaced_by[t] as usize;
            }
            replaced_by[s] = t as u32;
        }
        Reduced { rows, sets: members, replaced_by }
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

/// Each set's rows (ascending), from each row's sets: the counting sort of
/// [`Lists::from_pairs`] written over the rows directly (fed through a
/// flattened iterator of pairs, the fewest_cells planner measured 12–15 %
/// slower).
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
pub(super) mod tests {
    use super::*;

    pub(in crate::coverage::fewest) fn lists(v: &[Vec<u32>]) -> Lists {
        Lists::from_lists(v.iter().map(Vec::as_slice))
    }

    pub(in crate::coverage::fewest) fn instance(seed: u64, sets: usize, points: usize) -> (Vec<Vec<u32>>, Vec<Vec<u32>>) {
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
                // Replacements are kept sets (chains of replacements
                // followed to their end).
                assert!((0..n).all(|s| replaced & (1 << s) == 0 || kept(s)), "seed {seed}, choice {mask:b}");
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
