//! Neighbour search: a cell grid builds a Verlet list of the pairs closer than
//! r_i + r_j + skin; the list is rebuilt only when some disk has moved more than skin / 2
//! since the last build, so no contact can be missed in between.

/// A candidate pair, i < j, with its tangential spring (the only state a contact carries
/// from step to step: its forces are recomputed, see `super::PairForce`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pair {
    pub i: u32,
    pub j: u32,
    /// Tangential spring displacement, m.
    pub us: f64,
}

/// All pairs within `r_i + r_j + skin`, sorted by (i, j), carrying over the springs of the
/// pairs of `old` (also sorted).
pub fn build_pairs(x: &[[f64; 2]], r: &[f64], skin: f64, old: &[Pair]) -> Vec<Pair> {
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
    let mut pairs = Vec::new();
    let mut row = Vec::new();
    for a in 0..n {
        let (ci, cj) = cells[a];
        row.clear();
        for dj in -1isize..=1 {
            for di in -1isize..=1 {
                let (i, j) = (ci as isize + di, cj as isize + dj);
                if i < 0 || j < 0 || i >= nx as isize || j >= nz as isize {
                    continue;
                }
                let c = j as usize * nx + i as usize;
                for &b in &items[start[c]..start[c + 1]] {
                    let b = b as usize;
                    if b <= a {
                        continue;
                    }
                    let (dx, dz) = (x[b][0] - x[a][0], x[b][1] - x[a][1]);
                    let reach = r[a] + r[b] + skin;
                    if dx * dx + dz * dz < reach * reach {
                        row.push(b as u32);
                    }
                }
            }
        }
        row.sort_unstable();
        pairs.extend(row.iter().map(|&b| Pair {
            i: a as u32,
            j: b,
            ..Pair::default()
        }));
    }
    // Carry the springs over (both lists sorted by (i, j)).
    let mut k = 0;
    for p in &mut pairs {
        while k < old.len() && (old[k].i, old[k].j) < (p.i, p.j) {
            k += 1;
        }
        if k < old.len() && (old[k].i, old[k].j) == (p.i, p.j) {
            p.us = old[k].us;
        }
    }
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let pairs = build_pairs(&x, &r, skin, &[]);
        let mut brute = Vec::new();
        for a in 0..x.len() {
            for b in a + 1..x.len() {
                let d = (x[b][0] - x[a][0]).hypot(x[b][1] - x[a][1]);
                if d < r[a] + r[b] + skin {
                    brute.push((a as u32, b as u32));
                }
            }
        }
        let got: Vec<(u32, u32)> = pairs.iter().map(|p| (p.i, p.j)).collect();
        assert_eq!(got, brute);
        // Springs are carried over.
        let mut old = pairs.clone();
        old[3].us = 1.5;
        let again = build_pairs(&x, &r, skin, &old);
        assert_eq!(again[3].us, 1.5);
    }
}
