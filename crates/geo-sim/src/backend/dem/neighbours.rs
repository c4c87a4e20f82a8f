//! Neighbour search: a cell grid builds a Verlet list of the pairs closer than
//! r_i + r_j + skin; the list is rebuilt before any disk has moved more than skin / 2 since
//! the last build when forces are evaluated (`super::BUILD_AT`), so no contact can be
//! missed in between.

/// A candidate pair, i < j, with its tangential spring (the only state a contact carries
/// from step to step: its forces are recomputed, see `super::PairForce`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pair {
    pub i: u32,
    pub j: u32,
    /// Tangential spring displacement, m.
    pub us: f64,
}

/// All pairs within `r_i + r_j + skin`, sorted by i, carrying over the springs of the pairs
/// of `old`, whose disks sat in slots `was[s]` for the present slot s (`None`: the same
/// slots). Within each disk's run the pairs touching at the build come first, each group
/// by j: the sweep's test of whether a pair touches then takes the same branch for a run
/// of pairs, not a random one for each (in a pile at rest most contacts last from one
/// build to the next; `docs/benchmarks/dem.md`, "Touching pairs first").
pub fn build_pairs(
    x: &[[f64; 2]],
    r: &[f64],
    skin: f64,
    old: &[Pair],
    was: Option<&[u32]>,
) -> Vec<Pair> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    let r_max = r.iter().cloned().fold(0.0, f64::max);
    let h = 2.0 * r_max + skin;
    let (mut x0, mut z0, mut x1, mut z1) = (f64::INFINITY, f64::INFINITY, f64::MIN, f64::MIN);
    for p in x {
        x0 = x0.min(p[0]);
        z0 = z0.min(p[1]);
        x1 = x1.max(p[0]);
        z1 = z1.max(p[1]);
    }
    let nx = ((x1 - x0) / h).floor() as usize + 1;
    let nz = ((z1 - z0) / h).floor() as usize + 1;
    let cell = |p: [f64; 2]| {
        (
            (((p[0] - x0) / h).floor() as usize).min(nx - 1),
            (((p[1] - z0) / h).floor() as usize).min(nz - 1),
        )
    };
    // Counting sort of the disks into cells (CSR).
    let mut start = vec![0usize; nx * nz + 1];
    let cells: Vec<(usize, usize)> = x.iter().map(|p| cell(*p)).collect();
    for &(i, j) in &cells {
        start[j * nx + i + 1] += 1;
    }
    for k in 0..nx * nz {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut items = vec![0u32; n];
    for (k, &(i, j)) in cells.iter().enumerate() {
        let c = j * nx + i;
        items[fill[c]] = k as u32;
        fill[c] += 1;
    }
    // Slots in the grid's cell order (as the DEM sorts them at each build): a disk's
    // partners j > i lie in its own cell (after it) and the four cells after it, which
    // give them in ascending order; otherwise all nine cells, sorted.
    let ordered = cells
        .windows(2)
        .all(|w| (w[0].1, w[0].0) <= (w[1].1, w[1].0));
    const AFTER: [(isize, isize); 4] = [(1, 0), (-1, 1), (0, 1), (1, 1)];
    const ALL: [(isize, isize); 9] = [
        (-1, -1),
        (0, -1),
        (1, -1),
        (-1, 0),
        (0, 0),
        (1, 0),
        (-1, 1),
        (0, 1),
        (1, 1),
    ];
    let stencil: &[(isize, isize)] = if ordered { &AFTER } else { &ALL };
    // About as many pairs as the last list had.
    let mut pairs = Vec::with_capacity(old.len() + old.len() / 8);
    let (mut row, mut apart) = (Vec::new(), Vec::new());
    for a in 0..n {
        let (ci, cj) = cells[a];
        row.clear();
        let own = cj * nx + ci;
        // Each listed partner with whether it touches now (`row` then sorts by partner).
        let scan = |c: usize, row: &mut Vec<(u32, bool)>| {
            for &b in &items[start[c]..start[c + 1]] {
                let b = b as usize;
                if b <= a {
                    continue;
                }
                let (dx, dz) = (x[b][0] - x[a][0], x[b][1] - x[a][1]);
                let d2 = dx * dx + dz * dz;
                let touch = r[a] + r[b];
                let reach = touch + skin;
                if d2 < reach * reach {
                    row.push((b as u32, d2 < touch * touch));
                }
            }
        };
        if ordered {
            scan(own, &mut row);
        }
        for &(di, dj) in stencil {
            let (i, j) = (ci as isize + di, cj as isize + dj);
            if i < 0 || j < 0 || i >= nx as isize || j >= nz as isize {
                continue;
            }
            scan(j as usize * nx + i as usize, &mut row);
        }
        if !ordered {
            row.sort_unstable();
        }
        let pair = |b: u32| Pair {
            i: a as u32,
            j: b,
            ..Pair::default()
        };
        apart.clear();
        for &(b, touches) in &row {
            if touches {
                pairs.push(pair(b));
            } else {
                apart.push(b);
            }
        }
        pairs.extend(apart.iter().map(|&b| pair(b)));
    }
    carry_springs(&mut pairs, old, was, n);
    pairs
}

/// Copies each pair's spring from the same two disks' pair in `old` (sorted by i). A pair
/// whose ends swapped order keeps its spring: the sliding velocity is the same seen from
/// either end (`super::law`, tested).
fn carry_springs(pairs: &mut [Pair], old: &[Pair], was: Option<&[u32]>, n: usize) {
    // Each old slot's run of pairs, searched for the old j (a run holds a few pairs).
    let mut start = vec![0usize; n + 1];
    for q in old {
        start[q.i as usize + 1] += 1;
    }
    for k in 0..n {
        start[k + 1] += start[k];
    }
    let slot = |s: u32| was.map_or(s, |w| w[s as usize]);
    for p in pairs {
        let (a, b) = (slot(p.i), slot(p.j));
        let (i, j) = (a.min(b), a.max(b));
        let run = &old[start[i as usize]..start[i as usize + 1]];
        if let Some(q) = run.iter().find(|q| q.j == j) {
            p.us = q.us;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sorted by i; within a run, the pairs touching at `x` first, each group by j.
    fn in_build_order(pairs: &[Pair], x: &[[f64; 2]], r: &[f64]) -> bool {
        let key = |p: &Pair| {
            let (a, b) = (p.i as usize, p.j as usize);
            let d = (x[b][0] - x[a][0]).hypot(x[b][1] - x[a][1]);
            (p.i, d >= r[a] + r[b], p.j)
        };
        pairs.windows(2).all(|w| key(&w[0]) < key(&w[1]))
    }

    /// Disk 0 touches disk 2 and is within the skin of disk 1: pair (0, 2) comes first, and
    /// both springs are found again though the run is not in the order of j.
    #[test]
    fn touching_pairs_come_first_and_keep_their_springs() {
        let x = [[0.0, 0.0], [1.1, 0.0], [0.0, 0.99]];
        let r = [0.5; 3];
        let mut pairs = build_pairs(&x, &r, 0.2, &[], None);
        let ends: Vec<(u32, u32)> = pairs.iter().map(|p| (p.i, p.j)).collect();
        assert_eq!(ends, vec![(0, 2), (0, 1)]);
        (pairs[0].us, pairs[1].us) = (3.0, 2.0);
        let again = build_pairs(&x, &r, 0.2, &pairs, None);
        assert_eq!((again[0].us, again[1].us), (3.0, 2.0));
    }

    #[test]
    fn finds_exactly_the_close_pairs() {
        let mut x = Vec::new();
        let mut r = Vec::new();
        for k in 0..200 {
            let a = k as f64 * 0.618_033_988_7;
            x.push([(a.fract() - 0.5) * 0.3, ((a * 7.3).fract()) * 0.2]);
            r.push(0.005 + 0.0002 * ((k * 13) % 5) as f64);
        }
        let skin = 0.002;
        let pairs = build_pairs(&x, &r, skin, &[], None);
        let mut brute = Vec::new();
        for a in 0..x.len() {
            for b in a + 1..x.len() {
                let d = (x[b][0] - x[a][0]).hypot(x[b][1] - x[a][1]);
                if d < r[a] + r[b] + skin {
                    brute.push((a as u32, b as u32));
                }
            }
        }
        let mut got: Vec<(u32, u32)> = pairs.iter().map(|p| (p.i, p.j)).collect();
        assert!(
            in_build_order(&pairs, &x, &r),
            "not sorted by i, touching first"
        );
        got.sort_unstable();
        assert_eq!(got, brute);
        // The same disks in the grid's cell order take the four-cell stencil: the same
        // pairs, renumbered.
        let h = 2.0 * r.iter().cloned().fold(0.0, f64::max) + skin;
        let (x0, z0) = x.iter().fold((f64::INFINITY, f64::INFINITY), |m, p| {
            (m.0.min(p[0]), m.1.min(p[1]))
        });
        let key = |p: &[f64; 2]| {
            (
                ((p[1] - z0) / h).floor() as i64,
                ((p[0] - x0) / h).floor() as i64,
            )
        };
        let mut order: Vec<usize> = (0..x.len()).collect();
        order.sort_by_key(|&s| (key(&x[s]), s));
        let xs: Vec<[f64; 2]> = order.iter().map(|&s| x[s]).collect();
        let rs: Vec<f64> = order.iter().map(|&s| r[s]).collect();
        let sorted = build_pairs(&xs, &rs, skin, &[], None);
        let mut back: Vec<(u32, u32)> = sorted
            .iter()
            .map(|p| {
                let (a, b) = (order[p.i as usize] as u32, order[p.j as usize] as u32);
                (a.min(b), a.max(b))
            })
            .collect();
        back.sort_unstable();
        assert_eq!(back, brute);
        assert!(in_build_order(&sorted, &xs, &rs));
        // Springs are carried over.
        let mut old = pairs.clone();
        old[3].us = 1.5;
        let again = build_pairs(&x, &r, skin, &old, None);
        assert_eq!(again[3].us, 1.5);
        // The disks in reverse slots (slot s held disk n - 1 - s): every pair finds its
        // spring, though its ends swapped order.
        let n = x.len();
        let was: Vec<u32> = (0..n as u32).rev().collect();
        let xr: Vec<[f64; 2]> = was.iter().map(|&s| x[s as usize]).collect();
        let rr: Vec<f64> = was.iter().map(|&s| r[s as usize]).collect();
        let springs: Vec<Pair> = pairs
            .iter()
            .enumerate()
            .map(|(k, p)| Pair {
                us: 1.0 + k as f64,
                ..*p
            })
            .collect();
        let moved = build_pairs(&xr, &rr, skin, &springs, Some(&was));
        assert_eq!(moved.len(), springs.len());
        for p in &moved {
            let (a, b) = (was[p.i as usize], was[p.j as usize]);
            let q = springs.iter().find(|q| (q.i, q.j) == (a.min(b), a.max(b)));
            assert_eq!(Some(p.us), q.map(|q| q.us));
        }
    }
}
