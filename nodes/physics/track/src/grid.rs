//! Uniform grid over the track's bounding box for the nearest-interval query without a hint.
//!
//! Intervals are grouped in chunks with padded bounding boxes. For every cell the build keeps
//! only the chunks that can hold the nearest point for SOME point of the cell: a chunk is a
//! candidate when its box is no farther from the cell than an upper bound on the nearest
//! distance (the farthest cell corner from a chunk's sample). So a query is exact for points
//! inside the grid (the track box plus `MARGIN_M`); a point beyond is clamped to the border
//! cell, which is still exact for the border and approximate farther out.
//! Storage is compressed (cell start offsets + one candidate array), queries allocate nothing.

use crate::centreline::Centreline;

const CHUNK: usize = 16;
const MARGIN_M: f64 = 200.0;

#[derive(Debug, Clone)]
pub(crate) struct Grid {
    x0: f64,
    y0: f64,
    cell_m: f64,
    nx: usize,
    ny: usize,
    cell_start: Vec<u32>,
    candidates: Vec<u32>,
}

struct Chunk {
    first: usize,
    min: [f64; 2],
    max: [f64; 2],
    rep: [f64; 2],
}

fn rect_point_max_dist(lo: [f64; 2], hi: [f64; 2], p: [f64; 2]) -> f64 {
    let dx = (p[0] - lo[0]).abs().max((hi[0] - p[0]).abs());
    let dy = (p[1] - lo[1]).abs().max((hi[1] - p[1]).abs());
    (dx * dx + dy * dy).sqrt()
}

fn rect_rect_min_dist(a_lo: [f64; 2], a_hi: [f64; 2], b_lo: [f64; 2], b_hi: [f64; 2]) -> f64 {
    let dx = (a_lo[0] - b_hi[0]).max(0.0).max(b_lo[0] - a_hi[0]);
    let dy = (a_lo[1] - b_hi[1]).max(0.0).max(b_lo[1] - a_hi[1]);
    (dx * dx + dy * dy).sqrt()
}

impl Grid {
    pub(crate) fn build(c: &Centreline) -> Grid {
        let n = c.intervals();
        let mut chunks = Vec::new();
        let mut first = 0;
        while first < n {
            let last = (first + CHUNK).min(n) - 1;
            let mut min = [f64::INFINITY; 2];
            let mut max = [f64::NEG_INFINITY; 2];
            let mut pad: f64 = 0.01;
            for j in first..=last + 1 {
                min[0] = min[0].min(c.x[j]);
                min[1] = min[1].min(c.y[j]);
                max[0] = max[0].max(c.x[j]);
                max[1] = max[1].max(c.y[j]);
            }
            for j in first..=last {
                // Hermite bulge beyond the chord: bounded by the arc sagitta h²|κ|/8.
                let h = c.s[j + 1] - c.s[j];
                let k = c.k_a[j].abs().max(c.k_b[j].abs());
                pad = pad.max(h * h * k / 8.0 + 1e-3);
            }
            let mid = (first + last).div_ceil(2);
            chunks.push(Chunk {
                first,
                min: [min[0] - pad, min[1] - pad],
                max: [max[0] + pad, max[1] + pad],
                rep: [c.x[mid], c.y[mid]],
            });
            first = last + 1;
        }
        let lo = [
            chunks
                .iter()
                .map(|k| k.min[0])
                .fold(f64::INFINITY, f64::min)
                - MARGIN_M,
            chunks
                .iter()
                .map(|k| k.min[1])
                .fold(f64::INFINITY, f64::min)
                - MARGIN_M,
        ];
        let hi = [
            chunks
                .iter()
                .map(|k| k.max[0])
                .fold(f64::NEG_INFINITY, f64::max)
                + MARGIN_M,
            chunks
                .iter()
                .map(|k| k.max[1])
                .fold(f64::NEG_INFINITY, f64::max)
                + MARGIN_M,
        ];
        let area = (hi[0] - lo[0]) * (hi[1] - lo[1]);
        // About 40 000 cells, but never finer than 4 m.
        let cell_m = (area / 40_000.0).sqrt().max(4.0);
        let nx = (((hi[0] - lo[0]) / cell_m).ceil() as usize).max(1);
        let ny = (((hi[1] - lo[1]) / cell_m).ceil() as usize).max(1);
        let mut cell_start = Vec::with_capacity(nx * ny + 1);
        let mut candidates = Vec::new();
        cell_start.push(0u32);
        for iy in 0..ny {
            for ix in 0..nx {
                let clo = [lo[0] + ix as f64 * cell_m, lo[1] + iy as f64 * cell_m];
                let chi = [clo[0] + cell_m, clo[1] + cell_m];
                let bound = chunks
                    .iter()
                    .map(|k| rect_point_max_dist(clo, chi, k.rep))
                    .fold(f64::INFINITY, f64::min);
                for (ci, k) in chunks.iter().enumerate() {
                    if rect_rect_min_dist(clo, chi, k.min, k.max) <= bound {
                        candidates.push(ci as u32);
                    }
                }
                cell_start.push(candidates.len() as u32);
            }
        }
        // Store chunk ranges as interval ranges in the candidate array: replace chunk indices by
        // their first interval (chunks are CHUNK long except the last).
        for cand in candidates.iter_mut() {
            *cand = chunks[*cand as usize].first as u32;
        }
        Grid {
            x0: lo[0],
            y0: lo[1],
            cell_m,
            nx,
            ny,
            cell_start,
            candidates,
        }
    }

    /// Interval whose chord is nearest to (px, py).
    pub(crate) fn nearest_interval(&self, c: &Centreline, px: f64, py: f64) -> usize {
        let ix = (((px - self.x0) / self.cell_m).floor().max(0.0) as usize).min(self.nx - 1);
        let iy = (((py - self.y0) / self.cell_m).floor().max(0.0) as usize).min(self.ny - 1);
        let cell = iy * self.nx + ix;
        let (a, b) = (
            self.cell_start[cell] as usize,
            self.cell_start[cell + 1] as usize,
        );
        let n = c.intervals();
        let mut best = (f64::INFINITY, 0usize);
        for &first in &self.candidates[a..b] {
            let first = first as usize;
            for i in first..(first + CHUNK).min(n) {
                let d2 = c.chord_dist2(i, px, py).0;
                if d2 < best.0 {
                    best = (d2, i);
                }
            }
        }
        best.1
    }
}

#[cfg(test)]
mod tests {
    use crate::Track;

    #[test]
    fn default_circuit_cells_hold_few_candidates() {
        // Cost of a cold query is (candidate chunks) × 16 chord distances. Near the track a
        // cell holds a handful of chunks; deep in the infield, where many parts of the lap are
        // about equally far, up to ~75 (≈ 1 200 chord distances, a few µs): bounded, and cold
        // queries are rare (first tick, resets) — the per-tick path uses the hint.
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../tracks/default.toml");
        let t = Track::load(path).unwrap();
        let g = t.line.grid.as_ref().unwrap();
        let counts: Vec<usize> = g
            .cell_start
            .windows(2)
            .map(|w| (w[1] - w[0]) as usize)
            .collect();
        let max = *counts.iter().max().unwrap();
        let mean = counts.iter().sum::<usize>() as f64 / counts.len() as f64;
        println!(
            "grid {}x{} cells of {:.1} m: candidates per cell mean {mean:.1}, max {max}",
            g.nx, g.ny, g.cell_m
        );
        assert!(
            max <= 100 && mean < 20.0,
            "max {max}, mean {mean} candidate chunks per cell"
        );
    }
}
