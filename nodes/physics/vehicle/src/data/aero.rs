//! `aero.toml`: per-axle downforce from a Cz*A ride-height map, and drag.
//!
//! Map shape: a grid over front x rear ride height (m), bilinear inside, held at the edge value outside
//! (no extrapolation). With one point, as for the F312, the map is flat.

use super::q;
use crate::units::{Dim, RawQuantity, SourceFile};
use crate::LoadError;
use serde::Deserialize;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMap {
    ride_height_front_mm: Spanned<Vec<f64>>,
    ride_height_rear_mm: Spanned<Vec<f64>>,
    cz_area_front_m2: Spanned<Vec<Vec<f64>>>,
    cz_area_rear_m2: Spanned<Vec<Vec<f64>>>,
    source: String,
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
    /// Map axis: front ride heights, m, strictly increasing.
    pub ride_height_front_m: Vec<f64>,
    /// Map axis: rear ride heights, m, strictly increasing.
    pub ride_height_rear_m: Vec<f64>,
    /// Front-axle Cz*A, m^2, `[i][j]` at front height i, rear height j. Downforce positive.
    pub cz_area_front_m2: Vec<Vec<f64>>,
    /// Rear-axle Cz*A, m^2, same layout.
    pub cz_area_rear_m2: Vec<Vec<f64>>,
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

impl Aero {
    /// (front, rear) Cz*A in m^2 at the given ride heights (m).
    pub fn cz_area_m2(&self, ride_height_front_m: f64, ride_height_rear_m: f64) -> (f64, f64) {
        let i = interp_axis(&self.ride_height_front_m, ride_height_front_m);
        let j = interp_axis(&self.ride_height_rear_m, ride_height_rear_m);
        (
            bilinear(&self.cz_area_front_m2, i, j),
            bilinear(&self.cz_area_rear_m2, i, j),
        )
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
        let axis = |name: &str, a: &Spanned<Vec<f64>>| -> Result<Vec<f64>, LoadError> {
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
        let grid = |name: &str, g: &Spanned<Vec<Vec<f64>>>| -> Result<Vec<Vec<f64>>, LoadError> {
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
            cz_area_front_m2: grid("cz_area_front_m2", &m.cz_area_front_m2)?,
            cz_area_rear_m2: grid("cz_area_rear_m2", &m.cz_area_rear_m2)?,
            ride_height_front_m: rf,
            ride_height_rear_m: rr,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map() -> Aero {
        // A 2 x 3 map with values chosen so bilinear results are easy to compute by hand.
        Aero {
            air_density_kg_per_m3: 1.2,
            drag_area_m2: 0.5,
            ride_height_front_m: vec![0.010, 0.030],
            ride_height_rear_m: vec![0.010, 0.020, 0.040],
            cz_area_front_m2: vec![vec![1.0, 2.0, 4.0], vec![3.0, 4.0, 6.0]],
            cz_area_rear_m2: vec![vec![0.0; 3], vec![1.0; 3]],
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
