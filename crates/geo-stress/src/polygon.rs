//! Convex polygons and their clipping by half-planes (Sutherland-Hodgman, one plane at a
//! time), the only geometry the cells need.

/// A convex polygon, vertices counter-clockwise, coordinates in m.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Polygon {
    pub vertices: Vec<[f64; 2]>,
}

impl Polygon {
    /// The axis-aligned rectangle [x0, x1] x [z0, z1].
    pub fn rect(x0: f64, z0: f64, x1: f64, z1: f64) -> Self {
        Self {
            vertices: vec![[x0, z0], [x1, z0], [x1, z1], [x0, z1]],
        }
    }

    pub fn is_empty(&self) -> bool {
        self.vertices.len() < 3
    }

    /// Area by the shoelace formula, m^2.
    pub fn area(&self) -> f64 {
        let v = &self.vertices;
        if v.len() < 3 {
            return 0.0;
        }
        let mut a = 0.0;
        for k in 0..v.len() {
            let (p, q) = (v[k], v[(k + 1) % v.len()]);
            a += p[0] * q[1] - q[0] * p[1];
        }
        0.5 * a
    }

    /// Keeps the part where `a . p <= c`.
    pub fn clip(&self, a: [f64; 2], c: f64) -> Polygon {
        let v = &self.vertices;
        let mut out = Vec::with_capacity(v.len() + 1);
        for k in 0..v.len() {
            let (p, q) = (v[k], v[(k + 1) % v.len()]);
            let fp = a[0] * p[0] + a[1] * p[1] - c;
            let fq = a[0] * q[0] + a[1] * q[1] - c;
            if fp <= 0.0 {
                out.push(p);
            }
            if (fp < 0.0 && fq > 0.0) || (fp > 0.0 && fq < 0.0) {
                let t = fp / (fp - fq);
                out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
            }
        }
        Polygon { vertices: out }
    }

    /// The part inside the rectangle [x0, x1] x [z0, z1].
    pub fn clip_rect(&self, x0: f64, z0: f64, x1: f64, z1: f64) -> Polygon {
        self.clip([-1.0, 0.0], -x0)
            .clip([1.0, 0.0], x1)
            .clip([0.0, -1.0], -z0)
            .clip([0.0, 1.0], z1)
    }

    /// Whether `p` is inside or on the boundary (within `tol` m).
    pub fn contains(&self, p: [f64; 2], tol: f64) -> bool {
        let v = &self.vertices;
        if v.len() < 3 {
            return false;
        }
        (0..v.len()).all(|k| {
            let (a, b) = (v[k], v[(k + 1) % v.len()]);
            let (ex, ez) = (b[0] - a[0], b[1] - a[1]);
            let len = ex.hypot(ez);
            if len == 0.0 {
                return true;
            }
            // Signed distance to the left of edge a -> b (inside for a CCW polygon).
            (ex * (p[1] - a[1]) - ez * (p[0] - a[0])) / len >= -tol
        })
    }

    /// Largest distance from `o` to a vertex, m.
    pub fn radius_from(&self, o: [f64; 2]) -> f64 {
        self.vertices
            .iter()
            .map(|v| (v[0] - o[0]).hypot(v[1] - o[1]))
            .fold(0.0, f64::max)
    }

    pub fn x_range(&self) -> (f64, f64) {
        self.vertices
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v[0]), hi.max(v[0]))
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_a_square_by_its_diagonal_halves_it() {
        let sq = Polygon::rect(0.0, 0.0, 1.0, 1.0);
        assert!((sq.area() - 1.0).abs() < 1e-15);
        let half = sq.clip([1.0, 1.0], 1.0);
        assert!((half.area() - 0.5).abs() < 1e-15);
        assert!(half.contains([0.2, 0.2], 0.0) && !half.contains([0.8, 0.8], 0.0));
        assert!(sq.clip([1.0, 0.0], -1.0).is_empty());
        let q = sq.clip_rect(0.5, 0.25, 2.0, 0.75);
        assert!((q.area() - 0.25).abs() < 1e-15);
    }
}
