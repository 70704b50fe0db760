//! A convex hull's support function by hill climbing on its vertex graph.
//!
//! parry's `ConvexPolyhedron` answers a support query (the vertex farthest along a direction,
//! GJK's one question to a shape) by scanning every vertex: on the 100-150 vertex hulls of an
//! arm's collision meshes that scan was the largest cost of a collision-constrained solve.
//! On a convex polytope a vertex that no neighbour beats along `dir` is the farthest along
//! `dir` (a linear function has no local maximum on a convex surface that is not global), so
//! the search walks from a start vertex to a better neighbour until none is better. The start
//! is the best of the six vertices extreme along the axes, so a walk is a few steps; within
//! one distance query ([`Warm`]) it is the vertex the previous walk ended on.

use parry3d_f64::math::Vector;
use parry3d_f64::shape::{ConvexPolyhedron, SupportMap};

/// The vertices of a convex hull with their neighbours (compressed rows), for
/// [`SupportMap::local_support_point`] by hill climbing.
#[derive(Debug, Clone)]
pub(crate) struct Hull {
    points: Vec<Vector>,
    /// Vertex `i`'s neighbours are `neighbours[offsets[i]..offsets[i + 1]]`.
    offsets: Vec<u32>,
    neighbours: Vec<u32>,
    /// The vertices extreme along `+x, -x, +y, -y, +z, -z`: the walk's candidate starts.
    starts: [u32; 6],
}

impl Hull {
    /// The vertex graph of `polyhedron` (every edge of its triangulation).
    pub(crate) fn new(polyhedron: &ConvexPolyhedron) -> Self {
        let points = polyhedron.points().to_vec();
        let mut adjacency = vec![Vec::new(); points.len()];
        for e in polyhedron.edges() {
            let [a, b] = e.vertices;
            adjacency[a as usize].push(b);
            adjacency[b as usize].push(a);
        }
        let mut offsets = Vec::with_capacity(points.len() + 1);
        let mut neighbours = Vec::new();
        offsets.push(0);
        for mut list in adjacency {
            list.sort_unstable();
            list.dedup();
            neighbours.extend(list);
            offsets.push(neighbours.len() as u32);
        }
        let extreme = |dir: Vector| -> u32 {
            let mut best = 0;
            for (i, p) in points.iter().enumerate() {
                if p.dot(dir) > points[best].dot(dir) {
                    best = i;
                }
            }
            best as u32
        };
        let starts = [Vector::X, -Vector::X, Vector::Y, -Vector::Y, Vector::Z, -Vector::Z].map(extreme);
        Hull { points, offsets, neighbours, starts }
    }

    /// The index of a vertex farthest along `dir`.
    fn support_index(&self, dir: Vector) -> usize {
        let mut best = self.starts[0] as usize;
        let mut best_dot = self.points[best].dot(dir);
        for &s in &self.starts[1..] {
            let d = self.points[s as usize].dot(dir);
            if d > best_dot {
                (best, best_dot) = (s as usize, d);
            }
        }
        self.walk(best, dir)
    }

    /// The index of a vertex farthest along `dir`, walking uphill from vertex `best`.
    fn walk(&self, mut best: usize, dir: Vector) -> usize {
        let mut best_dot = self.points[best].dot(dir);
        // Strictly uphill, so the walk ends (a NaN direction stops at the start).
        loop {
            let mut moved = false;
            let (from, to) = (self.offsets[best] as usize, self.offsets[best + 1] as usize);
            for &n in &self.neighbours[from..to] {
                let d = self.points[n as usize].dot(dir);
                if d > best_dot {
                    (best, best_dot, moved) = (n as usize, d, true);
                }
            }
            if !moved {
                return best;
            }
        }
    }
}

impl SupportMap for Hull {
    fn local_support_point(&self, dir: Vector) -> Vector {
        self.points[self.support_index(dir)]
    }
}

/// A hull's support function for one distance query: each walk starts at the vertex the
/// previous one ended on (GJK's successive directions are close, so a walk is a step or two
/// instead of six axis extremes and a walk from the best of them). Exact from any start.
pub(crate) struct Warm<'h> {
    hull: &'h Hull,
    /// The last vertex found, `u32::MAX` before the first query.
    last: std::cell::Cell<u32>,
}

impl<'h> Warm<'h> {
    pub(crate) fn new(hull: &'h Hull) -> Self {
        Warm { hull, last: std::cell::Cell::new(u32::MAX) }
    }
}

impl SupportMap for Warm<'_> {
    fn local_support_point(&self, dir: Vector) -> Vector {
        let i = match self.last.get() {
            u32::MAX => self.hull.support_index(dir),
            last => self.hull.walk(last as usize, dir),
        };
        self.last.set(i as u32);
        self.hull.points[i]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::rng::Stream;

    #[test]
    fn hill_climbing_finds_the_farthest_vertex() {
        // Points on and inside a squashed sphere: a hull of many vertices, some faces nearly flat.
        let mut s = Stream::new(7, 0);
        let points: Vec<Vector> = (0..400)
            .map(|_| {
                let v = s.configuration(&[-1.0; 3], &[1.0; 3]);
                let p = Vector::new(v[0], v[1], 0.3 * v[2]);
                if p.length() > 1e-3 { p / p.length().max(0.8) } else { Vector::X }
            })
            .collect();
        let poly = ConvexPolyhedron::from_convex_hull(&points).unwrap();
        let hull = Hull::new(&poly);
        let warm = Warm::new(&hull);
        for k in 0..2000 {
            let d = s.configuration(&[-1.0; 3], &[1.0; 3]);
            let dir = Vector::new(d[0], d[1], d[2]);
            let scan = poly.local_support_point(dir);
            let walk = hull.local_support_point(dir);
            assert!(walk.dot(dir) >= scan.dot(dir) - 1e-12, "direction {k}: {walk:?} vs {scan:?}");
            // From wherever the previous direction ended (random directions: long walks).
            let from_last = warm.local_support_point(dir);
            assert!(from_last.dot(dir) >= scan.dot(dir) - 1e-12, "warm, direction {k}");
        }
    }
}
