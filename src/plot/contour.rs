//! Level sets of a function sampled on a rectangular grid (marching
//! squares), joined into polylines.
//!
//! A grid node counts as above the level when z > level strictly; an edge
//! between an above and a not-above node is crossed at the linearly
//! interpolated point. A cell with four crossings (a saddle cell) is split by
//! the value at its centre (the mean of its corners). Cells with a
//! non-finite corner are skipped. Crossing points on shared edges are shared
//! by the two cells, so the segments chain into polylines, closed when the
//! level set is a loop inside the grid.

use std::collections::HashMap;

/// A function sampled on the grid `xs × ys`: `z[j * xs.len() + i]` is the
/// value at `(xs[i], ys[j])`.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// The abscissae, increasing.
    pub xs: Vec<f64>,
    /// The ordinates, increasing.
    pub ys: Vec<f64>,
    /// The values, row by row (one row per ordinate).
    pub z: Vec<f64>,
}

impl Grid {
    /// Samples `f` on an `nx × ny` grid over `[x0, x1] × [y0, y1]`.
    pub fn sample(
        (x0, x1): (f64, f64),
        (y0, y1): (f64, f64),
        (nx, ny): (usize, usize),
        f: &mut dyn FnMut(f64, f64) -> f64,
    ) -> Grid {
        let nx = nx.max(2);
        let ny = ny.max(2);
        let xs: Vec<f64> = (0..nx).map(|i| x0 + (x1 - x0) * i as f64 / (nx - 1) as f64).collect();
        let ys: Vec<f64> = (0..ny).map(|j| y0 + (y1 - y0) * j as f64 / (ny - 1) as f64).collect();
        let mut z = Vec::with_capacity(nx * ny);
        for &y in &ys {
            for &x in &xs {
                z.push(f(x, y));
            }
        }
        Grid { xs, ys, z }
    }

    fn at(&self, i: usize, j: usize) -> f64 {
        self.z[j * self.xs.len() + i]
    }
}

/// The polylines along which the sampled function equals `level`.
pub fn level_sets(grid: &Grid, level: f64) -> Vec<Vec<(f64, f64)>> {
    let nx = grid.xs.len();
    let ny = grid.ys.len();
    if nx < 2 || ny < 2 || grid.z.len() != nx * ny || !level.is_finite() {
        return Vec::new();
    }
    // Edge keys: 2·node for the edge to the right of a node, 2·node + 1 for the edge above it.
    let horizontal = |i: usize, j: usize| 2 * (j * nx + i);
    let vertical = |i: usize, j: usize| 2 * (j * nx + i) + 1;
    let crossing = |key: usize| -> (f64, f64) {
        let node = key / 2;
        let (i, j) = (node % nx, node / nx);
        let (i2, j2) = if key % 2 == 0 { (i + 1, j) } else { (i, j + 1) };
        let (za, zb) = (grid.at(i, j), grid.at(i2, j2));
        let s = if za == zb { 0.5 } else { ((level - za) / (zb - za)).clamp(0.0, 1.0) };
        let (xa, ya) = (grid.xs[i], grid.ys[j]);
        let (xb, yb) = (grid.xs[i2], grid.ys[j2]);
        (xa + s * (xb - xa), ya + s * (yb - ya))
    };
    let mut segments: Vec<(usize, usize)> = Vec::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let corners = [grid.at(i, j), grid.at(i + 1, j), grid.at(i + 1, j + 1), grid.at(i, j + 1)];
            if corners.iter().any(|z| !z.is_finite()) {
                continue;
            }
            let above = corners.map(|z| z > level);
            // Edges in order bottom (a-b), right (b-c), top (d-c), left (a-d).
            let edges = [horizontal(i, j), vertical(i + 1, j), horizontal(i, j + 1), vertical(i, j)];
            let crossed: Vec<usize> = (0..4).filter(|&e| above[e] != above[(e + 1) % 4]).collect();
            match crossed.len() {
                2 => segments.push((edges[crossed[0]], edges[crossed[1]])),
                4 => {
                    let centre = corners.iter().sum::<f64>() / 4.0 > level;
                    if centre == above[0] {
                        // The centre joins corners a and c: the lines cut off b and d.
                        segments.push((edges[0], edges[1]));
                        segments.push((edges[2], edges[3]));
                    } else {
                        segments.push((edges[3], edges[0]));
                        segments.push((edges[1], edges[2]));
                    }
                }
                _ => {}
            }
        }
    }
    join(&segments).into_iter().map(|chain| chain.into_iter().map(crossing).collect()).collect()
}

/// Chains segments (pairs of edge keys) into sequences of edge keys: open
/// chains first from their ends, then closed loops (first key repeated last).
fn join(segments: &[(usize, usize)]) -> Vec<Vec<usize>> {
    let mut at: HashMap<usize, Vec<usize>> = HashMap::new();
    for (k, &(a, b)) in segments.iter().enumerate() {
        at.entry(a).or_default().push(k);
        at.entry(b).or_default().push(k);
    }
    let mut used = vec![false; segments.len()];
    let mut chains = Vec::new();
    let walk = |start_key: usize, first: usize, used: &mut Vec<bool>| -> Vec<usize> {
        let mut chain = vec![start_key];
        let mut key = start_key;
        let mut seg = Some(first);
        while let Some(s) = seg {
            used[s] = true;
            let (a, b) = segments[s];
            key = if a == key { b } else { a };
            chain.push(key);
            seg = at.get(&key).and_then(|list| list.iter().copied().find(|&t| !used[t]));
        }
        chain
    };
    let mut ends: Vec<usize> = at.iter().filter(|(_, list)| list.len() == 1).map(|(&key, _)| key).collect();
    ends.sort_unstable();
    for key in ends {
        let Some(&first) = at.get(&key).and_then(|list| list.first()) else { continue };
        if !used[first] {
            chains.push(walk(key, first, &mut used));
        }
    }
    for s in 0..segments.len() {
        if !used[s] {
            chains.push(walk(segments[s].0, s, &mut used));
        }
    }
    chains
}
