//! The free surface of a packing: the envelope that closes the top cells.
//!
//! The box is cut into columns one mean diameter wide; in each column the disk with the
//! highest top (z + r) is a surface disk. The envelope is the polyline through the tops of
//! the surface disks, ordered by x, extended horizontally to the walls. It is the surface a
//! surveyor would draw on the grain tops. The packing height H is the mean height of the
//! envelope (its area over L), so the clipped cells tile exactly the area L H, and the depth
//! of a point is measured from the envelope above it ("depth below the local surface").

use geo_core::Snapshot;

/// A piecewise-linear surface z = s(x) spanning the box.
#[derive(Debug, Clone, PartialEq)]
pub struct Envelope {
    /// Vertices (x, z), strictly increasing in x, from the left wall to the right wall.
    pub points: Vec<[f64; 2]>,
}

impl Envelope {
    /// The envelope of the surface disks of `s`, columns `column_width` m wide.
    pub fn of(s: &Snapshot, column_width: f64) -> Self {
        let (left, right) = (s.domain.left(), s.domain.right());
        let width = s.domain.width;
        let cols = ((width / column_width).floor() as usize).max(1);
        let mut best: Vec<Option<[f64; 2]>> = vec![None; cols];
        for d in &s.disks {
            let k = (((d.x - left) / width * cols as f64).floor() as isize)
                .clamp(0, cols as isize - 1) as usize;
            let top = [d.x.clamp(left, right), d.z + d.radius];
            if best[k].is_none_or(|b| top[1] > b[1]) {
                best[k] = Some(top);
            }
        }
        let mut pts: Vec<[f64; 2]> = best.into_iter().flatten().collect();
        pts.sort_by(|a, b| a[0].total_cmp(&b[0]));
        pts.dedup_by(|a, b| a[0] == b[0]);
        if pts.is_empty() {
            return Self {
                points: vec![[left, 0.0], [right, 0.0]],
            };
        }
        let (first, last) = (pts[0], pts[pts.len() - 1]);
        if first[0] > left {
            pts.insert(0, [left, first[1]]);
        }
        if last[0] < right {
            pts.push([right, last[1]]);
        }
        Self { points: pts }
    }

    /// Surface height at `x`, m (clamped to the box).
    pub fn height_at(&self, x: f64) -> f64 {
        let p = &self.points;
        if x <= p[0][0] {
            return p[0][1];
        }
        let k = p.partition_point(|q| q[0] <= x);
        if k >= p.len() {
            return p[p.len() - 1][1];
        }
        let (a, b) = (p[k - 1], p[k]);
        a[1] + (b[1] - a[1]) * (x - a[0]) / (b[0] - a[0])
    }

    /// Area under the envelope, m^2.
    pub fn area(&self) -> f64 {
        self.points
            .windows(2)
            .map(|w| 0.5 * (w[0][1] + w[1][1]) * (w[1][0] - w[0][0]))
            .sum()
    }

    /// Mean height H = area / width, m.
    pub fn mean_height(&self) -> f64 {
        let w = self.points[self.points.len() - 1][0] - self.points[0][0];
        if w > 0.0 { self.area() / w } else { 0.0 }
    }

    /// Highest point of the envelope, m.
    pub fn max_height(&self) -> f64 {
        self.points.iter().map(|p| p[1]).fold(0.0, f64::max)
    }
}
