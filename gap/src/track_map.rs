//! The track map reconstructed from speed and yaw rate (or ay / V where the yaw rate is missing),
//! as data-analysis tools and the thesis (§3.2, figure 3.5) do: heading ψ = ∫ r dt, position
//! = ∫ V (cos ψ, sin ψ) dt, both by the trapezoidal rule on the session's grid. Start at the
//! origin heading along +x; ISO axes (y left), so a left turn bends towards +y.

use crate::segment::{lateral_g, Segment};
use crate::units::G0;
use rigsim_physics::channels::Channels;

/// Below this speed ay / V is not used for the heading (it is 0/0 at standstill) [m/s].
const MIN_SPEED_FOR_AY: f64 = 1.0;

/// The map: one point per sample [m].
#[derive(Debug, Clone, PartialEq)]
pub struct TrackMap {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Heading [rad], unwrapped.
    pub heading: Vec<f64>,
    /// Which channel turned the heading: `yaw_rate` or `ay/V`.
    pub from: &'static str,
}

impl TrackMap {
    /// Distance from the last point to the first [m]: how well a lap closes.
    pub fn closure_m(&self) -> f64 {
        let n = self.x.len();
        if n == 0 {
            return 0.0;
        }
        (self.x[n - 1] - self.x[0]).hypot(self.y[n - 1] - self.y[0])
    }
    /// Path length [m].
    pub fn length_m(&self) -> f64 {
        self.x
            .windows(2)
            .zip(self.y.windows(2))
            .map(|(x, y)| (x[1] - x[0]).hypot(y[1] - y[0]))
            .sum()
    }
    /// Where each segment's number goes on the map: the point at its middle sample.
    pub fn labels(&self, segments: &[Segment]) -> Vec<(usize, f64, f64)> {
        segments
            .iter()
            .map(|s| {
                let i = (s.first + s.last) / 2;
                (s.number, self.x[i], self.y[i])
            })
            .collect()
    }
}

/// Reconstruct the map; `None` without `t`, `speed` and one of `yaw_rate`, `ay`.
pub fn reconstruct(ch: &Channels) -> Option<TrackMap> {
    let t = ch.column("t")?;
    let v: Vec<f64> = ch.column("speed")?.iter().map(|v| v / 3.6).collect();
    let (r, from): (Vec<f64>, _) = match ch.column("yaw_rate") {
        Some(r) => (r.iter().map(|r| r.to_radians()).collect(), "yaw_rate"),
        None => {
            let ay = lateral_g(ch)?;
            (
                ay.iter()
                    .zip(&v)
                    .map(|(a, v)| {
                        if *v > MIN_SPEED_FOR_AY {
                            a * G0 / v
                        } else {
                            0.0
                        }
                    })
                    .collect(),
                "ay/V",
            )
        }
    };
    let n = t.len();
    let mut psi = vec![0.0; n];
    let mut x = vec![0.0; n];
    let mut y = vec![0.0; n];
    for i in 1..n {
        let dt = t[i] - t[i - 1];
        psi[i] = psi[i - 1] + 0.5 * (r[i] + r[i - 1]) * dt;
        x[i] = x[i - 1] + 0.5 * (v[i] * psi[i].cos() + v[i - 1] * psi[i - 1].cos()) * dt;
        y[i] = y[i - 1] + 0.5 * (v[i] * psi[i].sin() + v[i - 1] * psi[i - 1].sin()) * dt;
    }
    Some(TrackMap {
        x,
        y,
        heading: psi,
        from,
    })
}
