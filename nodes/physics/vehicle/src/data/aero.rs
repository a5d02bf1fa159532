//! `aero.toml`: per-axle downforce from a Cz*A ride-height map, and drag.
//!
//! Map shapes: `kind = "grid"`, a grid over front x rear ride height (m), bilinear inside, held at
//! the edge value outside (no extrapolation); `kind = "linear"`, a reference point with
//! first-order sensitivities to each ride height, held at the edges of a working range (the F312:
//! the thesis's one point and assumed sensitivities, `vehicles/f312/aero.toml`).

use super::q;
use crate::units::{Dim, RawQuantity, SourceFile};
use crate::LoadError;
use serde::Deserialize;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMap {
    /// "grid" (default: the table below) or "linear" (reference point and sensitivities).
    kind: Option<String>,
    source: String,
    // grid
    ride_height_front_mm: Option<Spanned<Vec<f64>>>,
    ride_height_rear_mm: Option<Spanned<Vec<f64>>>,
    cz_area_front_m2: Option<Spanned<Vec<Vec<f64>>>>,
    cz_area_rear_m2: Option<Spanned<Vec<Vec<f64>>>>,
    // linear
    reference_ride_height_front: Option<RawQuantity>,
    reference_ride_height_rear: Option<RawQuantity>,
    cz_area_front: Option<RawQuantity>,
    cz_area_rear: Option<RawQuantity>,
    front_per_front_height: Option<RawQuantity>,
    front_per_rear_height: Option<RawQuantity>,
    rear_per_front_height: Option<RawQuantity>,
    rear_per_rear_height: Option<RawQuantity>,
    ride_height_front_min: Option<RawQuantity>,
    ride_height_front_max: Option<RawQuantity>,
    ride_height_rear_min: Option<RawQuantity>,
    ride_height_rear_max: Option<RawQuantity>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    air_density: RawQuantity,
    drag_area: RawQuantity,
    map: RawMap,
}

/// Aerodynamic data in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Aero {
    /// Air density, kg/m^3.
    pub air_density_kg_per_m3: f64,
    /// Drag coefficient times reference area, m^2.
    pub drag_area_m2: f64,
    /// Cz*A per axle over front and rear ride height.
    pub map: AeroMap,
}

/// Cz*A (m^2, downforce positive) per axle as a function of front and rear ride height (m).
#[derive(Debug, Clone, PartialEq)]
pub enum AeroMap {
    /// A grid over front x rear ride height, bilinear inside, held at the edge value outside.
    Grid(GridMap),
    /// A reference point and first-order sensitivities, held at the working range's edges.
    Linear(LinearMap),
}

/// Grid map (`kind = "grid"`).
#[derive(Debug, Clone, PartialEq)]
pub struct GridMap {
    /// Front ride heights, m, strictly increasing.
    pub ride_height_front_m: Vec<f64>,
    /// Rear ride heights, m, strictly increasing.
    pub ride_height_rear_m: Vec<f64>,
    /// Front-axle Cz*A, m^2, `[i][j]` at front height i, rear height j.
    pub cz_area_front_m2: Vec<Vec<f64>>,
    /// Rear-axle Cz*A, m^2, same layout.
    pub cz_area_rear_m2: Vec<Vec<f64>>,
}

/// Linear map (`kind = "linear"`): per axle `CzA = CzA0 · (1 + s_f·(h_f − h_f0) + s_r·(h_r − h_r0))`
/// with the ride heights held inside their working range. Smooth (linear) inside the range, so a
/// fit or a pitch change sees a well-behaved slope; positive over the whole range (checked when
/// loaded).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearMap {
    /// Reference ride heights (front, rear), m.
    pub reference_m: [f64; 2],
    /// Cz*A at the reference point (front axle, rear axle), m^2.
    pub cz_area_m2: [f64; 2],
    /// Relative sensitivities, 1/m: `[axle][height]` = d ln(CzA of axle) / d(ride height), at
    /// the reference (axle 0 front, 1 rear; height 0 front, 1 rear).
    pub per_height: [[f64; 2]; 2],
    /// Working range of the front and rear ride height, m (min, max).
    pub range_m: [(f64, f64); 2],
}

impl LinearMap {
    fn cz_area_m2(&self, h: [f64; 2]) -> (f64, f64) {
        let dh = [
            h[0].clamp(self.range_m[0].0, self.range_m[0].1) - self.reference_m[0],
            h[1].clamp(self.range_m[1].0, self.range_m[1].1) - self.reference_m[1],
        ];
        let axle = |a: usize| {
            self.cz_area_m2[a]
                * (1.0 + self.per_height[a][0] * dh[0] + self.per_height[a][1] * dh[1])
        };
        (axle(0), axle(1))
    }
}

/// Aero loads at one operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AeroLoads {
    /// Downforce on the front axle, N (positive down on the car).
    pub front_downforce_n: f64,
    /// Downforce on the rear axle, N.
    pub rear_downforce_n: f64,
    /// Drag, N.
    pub drag_n: f64,
}

fn interp_axis(axis: &[f64], x: f64) -> (usize, usize, f64) {
    if axis.len() == 1 || x <= axis[0] {
        return (0, 0, 0.0);
    }
    let last = axis.len() - 1;
    if x >= axis[last] {
        return (last, last, 0.0);
    }
    let i = axis.partition_point(|&a| a <= x) - 1;
    (i, i + 1, (x - axis[i]) / (axis[i + 1] - axis[i]))
}

fn bilinear(
    grid: &[Vec<f64>],
    (i0, i1, u): (usize, usize, f64),
    (j0, j1, v): (usize, usize, f64),
) -> f64 {
    let a = grid[i0][j0] * (1.0 - v) + grid[i0][j1] * v;
    let b = grid[i1][j0] * (1.0 - v) + grid[i1][j1] * v;
    a * (1.0 - u) + b * u
}

impl GridMap {
    fn cz_area_m2(&self, ride_height_front_m: f64, ride_height_rear_m: f64) -> (f64, f64) {
        let i = interp_axis(&self.ride_height_front_m, ride_height_front_m);
        let j = interp_axis(&self.ride_height_rear_m, ride_height_rear_m);
        (
            bilinear(&self.cz_area_front_m2, i, j),
            bilinear(&self.cz_area_rear_m2, i, j),
        )
    }
}

impl Aero {
    /// (front, rear) Cz*A in m^2 at the given ride heights (m).
    pub fn cz_area_m2(&self, ride_height_front_m: f64, ride_height_rear_m: f64) -> (f64, f64) {
        match &self.map {
            AeroMap::Grid(g) => g.cz_area_m2(ride_height_front_m, ride_height_rear_m),
            AeroMap::Linear(l) => l.cz_area_m2([ride_height_front_m, ride_height_rear_m]),
        }
    }

    /// Loads at airspeed `speed_m_per_s` and ride heights in m.
    pub fn loads(
        &self,
        speed_m_per_s: f64,
        ride_height_front_m: f64,
        ride_height_rear_m: f64,
    ) -> AeroLoads {
        let q = 0.5 * self.air_density_kg_per_m3 * speed_m_per_s * speed_m_per_s;
        let (f, r) = self.cz_area_m2(ride_height_front_m, ride_height_rear_m);
        AeroLoads {
            front_downforce_n: q * f,
            rear_downforce_n: q * r,
            drag_n: q * self.drag_area_m2,
        }
    }

    pub(crate) fn load(file: &SourceFile) -> Result<Self, LoadError> {
        let raw: Raw = file.parse()?;
        let m = &raw.map;
        if m.source.trim().is_empty() {
            return Err(file.error("map.source", None, "empty source"));
        }
        let map = match m.kind.as_deref().unwrap_or("grid") {
            "grid" => AeroMap::Grid(load_grid(file, m)?),
            "linear" => AeroMap::Linear(load_linear(file, m)?),
            other => {
                return Err(file.error(
                    "map.kind",
                    None,
                    format!("'{other}': expected \"grid\" or \"linear\""),
                ))
            }
        };
        Ok(Self {
            air_density_kg_per_m3: q(
                file,
                "",
                "air_density",
                &raw.air_density,
                Dim::Density,
                (0.5, 1.5),
            )?,
            drag_area_m2: q(file, "", "drag_area", &raw.drag_area, Dim::Area, (0.0, 5.0))?,
            map,
        })
    }
}

/// The field `name` of a map kind that needs it.
fn required<'a, T>(
    file: &SourceFile,
    kind: &str,
    name: &str,
    v: &'a Option<T>,
) -> Result<&'a T, LoadError> {
    v.as_ref().ok_or_else(|| {
        file.error(
            &format!("map.{name}"),
            None,
            format!("missing (required by kind = \"{kind}\")"),
        )
    })
}

fn load_grid(file: &SourceFile, m: &RawMap) -> Result<GridMap, LoadError> {
    let axis = |name: &str, a: &Option<Spanned<Vec<f64>>>| -> Result<Vec<f64>, LoadError> {
        let a = required(file, "grid", name, a)?;
        let v = a.get_ref();
        let ok = !v.is_empty()
            && v.iter()
                .all(|x| x.is_finite() && (-20.0..=150.0).contains(x))
            && v.windows(2).all(|w| w[1] > w[0]);
        if !ok {
            return Err(file.error(&format!("map.{name}"), Some(a.span()), "expected a non-empty, strictly increasing list of ride heights in mm within [-20, 150]"));
        }
        Ok(v.iter().map(|x| x * 1e-3).collect())
    };
    let rf = axis("ride_height_front_mm", &m.ride_height_front_mm)?;
    let rr = axis("ride_height_rear_mm", &m.ride_height_rear_mm)?;
    let grid = |name: &str,
                g: &Option<Spanned<Vec<Vec<f64>>>>|
     -> Result<Vec<Vec<f64>>, LoadError> {
        let g = required(file, "grid", name, g)?;
        let v = g.get_ref();
        let ok = v.len() == rf.len()
            && v.iter().all(|row| {
                row.len() == rr.len()
                    && row
                        .iter()
                        .all(|x| x.is_finite() && (-1.0..=10.0).contains(x))
            });
        if !ok {
            return Err(file.error(
                &format!("map.{name}"),
                Some(g.span()),
                format!("expected {} rows (front heights) of {} values (rear heights), Cz*A in m^2 within [-1, 10]", rf.len(), rr.len()),
            ));
        }
        Ok(v.clone())
    };
    Ok(GridMap {
        cz_area_front_m2: grid("cz_area_front_m2", &m.cz_area_front_m2)?,
        cz_area_rear_m2: grid("cz_area_rear_m2", &m.cz_area_rear_m2)?,
        ride_height_front_m: rf,
        ride_height_rear_m: rr,
    })
}

fn load_linear(file: &SourceFile, m: &RawMap) -> Result<LinearMap, LoadError> {
    let val = |name: &str, v: &Option<RawQuantity>, dim: Dim, range: (f64, f64)| {
        q(
            file,
            "map",
            name,
            required(file, "linear", name, v)?,
            dim,
            range,
        )
    };
    let h = |name: &str, v: &Option<RawQuantity>| val(name, v, Dim::Length, (-0.02, 0.15));
    let s = |name: &str, v: &Option<RawQuantity>| val(name, v, Dim::PerLength, (-100.0, 100.0));
    let cz = |name: &str, v: &Option<RawQuantity>| val(name, v, Dim::Area, (0.0, 10.0));
    let map = LinearMap {
        reference_m: [
            h(
                "reference_ride_height_front",
                &m.reference_ride_height_front,
            )?,
            h("reference_ride_height_rear", &m.reference_ride_height_rear)?,
        ],
        cz_area_m2: [
            cz("cz_area_front", &m.cz_area_front)?,
            cz("cz_area_rear", &m.cz_area_rear)?,
        ],
        per_height: [
            [
                s("front_per_front_height", &m.front_per_front_height)?,
                s("front_per_rear_height", &m.front_per_rear_height)?,
            ],
            [
                s("rear_per_front_height", &m.rear_per_front_height)?,
                s("rear_per_rear_height", &m.rear_per_rear_height)?,
            ],
        ],
        range_m: [
            (
                h("ride_height_front_min", &m.ride_height_front_min)?,
                h("ride_height_front_max", &m.ride_height_front_max)?,
            ),
            (
                h("ride_height_rear_min", &m.ride_height_rear_min)?,
                h("ride_height_rear_max", &m.ride_height_rear_max)?,
            ),
        ],
    };
    for (k, (lo, hi)) in map.range_m.iter().enumerate() {
        let r = map.reference_m[k];
        if !(lo < hi && (*lo..=*hi).contains(&r)) {
            return Err(file.error(
                "map",
                None,
                format!("{} ride-height range {lo}..{hi} m must be increasing and hold the reference {r} m",
                    ["front", "rear"][k]),
            ));
        }
    }
    // Positive downforce at every corner of the working range (the map is linear in between).
    for hf in [map.range_m[0].0, map.range_m[0].1] {
        for hr in [map.range_m[1].0, map.range_m[1].1] {
            let (f, r) = map.cz_area_m2([hf, hr]);
            if !(f > 0.0 && r > 0.0) {
                return Err(file.error(
                    "map",
                    None,
                    format!("the sensitivities give Cz*A front {f:.3} / rear {r:.3} m^2 at ride heights {:.0} / {:.0} mm: must stay positive over the working range", hf * 1e3, hr * 1e3),
                ));
            }
        }
    }
    Ok(map)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map() -> Aero {
        // A 2 x 3 map with values chosen so bilinear results are easy to compute by hand.
        Aero {
            air_density_kg_per_m3: 1.2,
            drag_area_m2: 0.5,
            map: AeroMap::Grid(GridMap {
                ride_height_front_m: vec![0.010, 0.030],
                ride_height_rear_m: vec![0.010, 0.020, 0.040],
                cz_area_front_m2: vec![vec![1.0, 2.0, 4.0], vec![3.0, 4.0, 6.0]],
                cz_area_rear_m2: vec![vec![0.0; 3], vec![1.0; 3]],
            }),
        }
    }

    #[test]
    fn bilinear_inside_and_held_outside() {
        let a = map();
        // Nodes exactly.
        assert_eq!(a.cz_area_m2(0.010, 0.020).0, 2.0);
        // Midway in front (0.020) and between rear 0.020 and 0.040 (0.030): mean of 2, 4, 4, 6 = 4.
        assert!((a.cz_area_m2(0.020, 0.030).0 - 4.0).abs() < 1e-12);
        assert!((a.cz_area_m2(0.020, 0.030).1 - 0.5).abs() < 1e-12);
        // Outside: held at the edge.
        assert_eq!(a.cz_area_m2(-1.0, -1.0).0, 1.0);
        assert_eq!(a.cz_area_m2(1.0, 1.0).0, 6.0);
    }

    #[test]
    fn loads_scale_with_dynamic_pressure() {
        // q = rho v^2 / 2 = 0.6 x 400 = 240 Pa at 20 m/s.
        let l = map().loads(20.0, 0.010, 0.010);
        assert!((l.front_downforce_n - 240.0).abs() < 1e-9);
        assert!((l.drag_n - 120.0).abs() < 1e-9);
        assert_eq!(l.rear_downforce_n, 0.0);
    }
}
