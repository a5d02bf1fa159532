//! K&C lookup tables: each corner's `KcSample` on a regular grid over wheel travel x rack travel,
//! interpolated bilinearly. A lookup is a few hundred flops and allocates nothing, for the real-time
//! vehicle model. Outside the grid the inputs are clamped to its edge (no extrapolation).

use super::geometry::CornerGeometry;
use super::sample::{KcSample, PACKED_LEN};
use super::solver::{CornerPose, SolveError};
use crate::frames::Corner;

/// Grid spacing in wheel travel, m. Chosen so that bilinear interpolation of camber and toe stays
/// within 0.01 deg of the solver (tested at cell centres, the worst place for bilinear error).
pub const TRAVEL_STEP_M: f64 = 0.002;
/// Grid spacing in rack travel, m (same criterion).
pub const RACK_STEP_M: f64 = 0.0025;

#[derive(Debug, Clone, Copy, PartialEq)]
struct Axis {
    min: f64,
    step: f64,
    n: usize,
}

impl Axis {
    fn new(min: f64, max: f64, step: f64) -> Self {
        if max <= min {
            return Self {
                min,
                step: 1.0,
                n: 1,
            };
        }
        let n = ((max - min) / step).ceil() as usize + 1;
        Self {
            min,
            step: (max - min) / (n - 1) as f64,
            n,
        }
    }

    fn value(&self, i: usize) -> f64 {
        self.min + self.step * i as f64
    }

    /// Cell index and fraction for `x`, clamped to the grid.
    fn locate(&self, x: f64) -> (usize, f64) {
        if self.n == 1 {
            return (0, 0.0);
        }
        let u = ((x - self.min) / self.step).clamp(0.0, (self.n - 1) as f64);
        let i = (u.floor() as usize).min(self.n - 2);
        (i, u - i as f64)
    }

    fn nearest(&self, x: f64) -> usize {
        self.locate(x).0 + usize::from(self.locate(x).1 > 0.5)
    }
}

/// One corner's table.
#[derive(Debug, Clone, PartialEq)]
pub struct KcTable {
    pub corner: Corner,
    travel: Axis,
    rack: Axis,
    /// Row-major: index = i_travel * n_rack + j_rack.
    data: Vec<[f64; PACKED_LEN]>,
}

impl KcTable {
    /// Solves the corner on the grid `wheel_travel_range_m` x [-rack_max, rack_max] (rack ignored on a
    /// non-steering corner). Each node starts Newton from its solved neighbour, walking outward from
    /// static, so the build is deterministic.
    pub fn build(
        geom: &CornerGeometry,
        wheel_travel_range_m: (f64, f64),
        rack_travel_max_m: f64,
    ) -> Result<Self, SolveError> {
        let travel = Axis::new(
            wheel_travel_range_m.0,
            wheel_travel_range_m.1,
            TRAVEL_STEP_M,
        );
        let rack = if geom.steerable {
            Axis::new(-rack_travel_max_m, rack_travel_max_m, RACK_STEP_M)
        } else {
            Axis::new(0.0, 0.0, 1.0)
        };
        let (i0, j0) = (travel.nearest(0.0), rack.nearest(0.0));
        let idx = |i: usize, j: usize| i * rack.n + j;
        let mut data = vec![[0.0; PACKED_LEN]; travel.n * rack.n];
        let mut poses = vec![CornerPose::design(); travel.n * rack.n];
        let solve = |i: usize,
                     j: usize,
                     guess: CornerPose,
                     data: &mut Vec<[f64; PACKED_LEN]>,
                     poses: &mut Vec<CornerPose>|
         -> Result<(), SolveError> {
            let (s, p) = geom.sample(travel.value(i), rack.value(j), &guess)?;
            data[idx(i, j)] = s.pack();
            poses[idx(i, j)] = p;
            Ok(())
        };
        // Centre column (rack nearest 0), outward in travel from static.
        solve(i0, j0, CornerPose::design(), &mut data, &mut poses)?;
        for i in i0 + 1..travel.n {
            let g = poses[idx(i - 1, j0)];
            solve(i, j0, g, &mut data, &mut poses)?;
        }
        for i in (0..i0).rev() {
            let g = poses[idx(i + 1, j0)];
            solve(i, j0, g, &mut data, &mut poses)?;
        }
        // Then outward in rack from the centre column.
        for i in 0..travel.n {
            for j in j0 + 1..rack.n {
                let g = poses[idx(i, j - 1)];
                solve(i, j, g, &mut data, &mut poses)?;
            }
            for j in (0..j0).rev() {
                let g = poses[idx(i, j + 1)];
                solve(i, j, g, &mut data, &mut poses)?;
            }
        }
        Ok(Self {
            corner: geom.corner,
            travel,
            rack,
            data,
        })
    }

    /// Interpolated sample at (wheel travel m, rack travel m), inputs clamped to the grid.
    pub fn lookup(&self, wheel_travel_m: f64, rack_travel_m: f64) -> KcSample {
        let (i, u) = self.travel.locate(wheel_travel_m);
        let (j, v) = self.rack.locate(rack_travel_m);
        let i1 = if self.travel.n > 1 { i + 1 } else { i };
        let j1 = if self.rack.n > 1 { j + 1 } else { j };
        let n = self.rack.n;
        let (a, b, c, d) = (
            &self.data[i * n + j],
            &self.data[i * n + j1],
            &self.data[i1 * n + j],
            &self.data[i1 * n + j1],
        );
        let (wa, wb, wc, wd) = ((1.0 - u) * (1.0 - v), (1.0 - u) * v, u * (1.0 - v), u * v);
        let mut out = [0.0; PACKED_LEN];
        for k in 0..PACKED_LEN {
            out[k] = wa * a[k] + wb * b[k] + wc * c[k] + wd * d[k];
        }
        KcSample::unpack(&out)
    }

    /// Wheel-travel grid: (min m, step m, count).
    pub fn travel_grid(&self) -> (f64, f64, usize) {
        (self.travel.min, self.travel.step, self.travel.n)
    }

    /// Rack-travel grid: (min m, step m, count); count 1 on a non-steering corner.
    pub fn rack_grid(&self) -> (f64, f64, usize) {
        (self.rack.min, self.rack.step, self.rack.n)
    }

    /// Number of grid nodes (each one solved linkage plus its gradient solves).
    pub fn nodes(&self) -> usize {
        self.data.len()
    }
}

/// The four corners' tables, indexed by `Corner::index()`.
#[derive(Debug, Clone, PartialEq)]
pub struct KcTables {
    pub corners: [KcTable; 4],
}

impl KcTables {
    /// Interpolated K&C sample of `corner` at (wheel travel m, rack travel m); no allocation.
    pub fn corner_kc(&self, corner: Corner, wheel_travel_m: f64, rack_travel_m: f64) -> KcSample {
        self.corners[corner.index()].lookup(wheel_travel_m, rack_travel_m)
    }
}
