//! Time parametrisation of joint paths: velocity- and acceleration-limited, sampled at a
//! fixed rate (100 Hz by default, the rate Baxter expects joint commands at).
//!
//! The path is the polyline through the given joint configurations. Along each segment
//! the path speed follows a trapezoid (accelerate, cruise, decelerate) bounded by every
//! joint's velocity limit and by the acceleration limit. At a waypoint, where the direction
//! turns, every joint velocity jumps; the speed there starts capped so that the jump is half
//! the acceleration limit times one sample period, forward and backward passes make the
//! speeds consistent (starting and ending at rest), and then the sampled trajectory itself
//! is checked: the corners inside any window of three samples whose finite-difference
//! acceleration exceeds the limit are slowed (in the end to rest) until none does.
//!
//! Guarantees, on the samples the robot is sent: finite-difference joint velocities never
//! exceed the (scaled) velocity limits, and the finite-difference joint accelerations
//! (second divided differences of consecutive samples) never exceed the acceleration limit.

use nalgebra::DVector;
use thiserror::Error;

use crate::chain::Chain;
use crate::error::KinematicsError;

/// One sample of a joint trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryPoint {
    /// Time from the trajectory's start (s).
    pub time_s: f64,
    /// Joint positions (rad or m).
    pub positions: DVector<f64>,
    /// Joint velocities (rad/s or m/s).
    pub velocities: DVector<f64>,
}

/// A time-parametrised joint trajectory for one chain.
#[derive(Debug, Clone, PartialEq)]
pub struct JointTrajectory {
    /// Joint names, in the order of every position vector.
    pub joint_names: Vec<String>,
    /// Samples in increasing time, the first at 0 s.
    pub points: Vec<TrajectoryPoint>,
}

impl JointTrajectory {
    /// Duration (s): the time of the last sample.
    pub fn duration_s(&self) -> f64 {
        self.points.last().map_or(0.0, |p| p.time_s)
    }

    /// The positions at time `t_s`, linearly interpolated between samples and held
    /// at the ends. `None` for an empty trajectory.
    pub fn positions_at(&self, t_s: f64) -> Option<DVector<f64>> {
        let first = self.points.first()?;
        if t_s <= first.time_s {
            return Some(first.positions.clone());
        }
        let i = self.points.partition_point(|p| p.time_s <= t_s);
        if i >= self.points.len() {
            return self.points.last().map(|p| p.positions.clone());
        }
        let (a, b) = (&self.points[i - 1], &self.points[i]);
        let s = (t_s - a.time_s) / (b.time_s - a.time_s);
        Some(a.positions.lerp(&b.positions, s))
    }
}

/// Parameters of [`time_parametrize`].
#[derive(Debug, Clone, PartialEq)]
pub struct TimingOptions {
    /// Fraction of each joint's velocity limit to use, in (0, 1] (default 1).
    pub velocity_scale: f64,
    /// Acceleration limit of every joint (rad/s² or m/s², default 2).
    pub acceleration_limit: f64,
    /// Sample period (s, default 0.01 = 100 Hz).
    pub sample_period_s: f64,
}

impl Default for TimingOptions {
    fn default() -> Self {
        Self {
            velocity_scale: 1.0,
            acceleration_limit: 2.0,
            sample_period_s: 0.01,
        }
    }
}

/// Bad input to [`time_parametrize`].
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TimingError {
    /// No configurations.
    #[error("empty joint path; expected at least one configuration")]
    EmptyPath,
    /// A configuration is malformed or outside the joint limits.
    #[error("configuration {index} rejected: {source}")]
    BadConfiguration {
        /// Index in the path.
        index: usize,
        /// What is wrong with it.
        source: KinematicsError,
    },
    /// Options out of range.
    #[error("invalid timing options: {0}")]
    BadOptions(String),
}

/// Path-speed trapezoid over one segment of unit length in the path parameter.
#[derive(Debug, Clone, Copy)]
struct Segment {
    v_start: f64,
    v_peak: f64,
    accel: f64,
    t_acc: f64,
    t_cruise: f64,
    t_dec: f64,
}

impl Segment {
    fn new(v_start: f64, v_end: f64, v_max: f64, accel: f64) -> Self {
        let v_peak = v_max
            .min(((2.0 * accel + v_start * v_start + v_end * v_end) / 2.0).sqrt())
            .max(v_start.max(v_end));
        let s_acc = (v_peak * v_peak - v_start * v_start) / (2.0 * accel);
        let s_dec = (v_peak * v_peak - v_end * v_end) / (2.0 * accel);
        let s_cruise = (1.0 - s_acc - s_dec).max(0.0);
        Self {
            v_start,
            v_peak,
            accel,
            t_acc: (v_peak - v_start) / accel,
            t_cruise: if v_peak > 0.0 { s_cruise / v_peak } else { 0.0 },
            t_dec: (v_peak - v_end) / accel,
        }
    }

    fn duration(&self) -> f64 {
        self.t_acc + self.t_cruise + self.t_dec
    }

    /// (s, ṡ) at time `t` within the segment; s is clamped to [0, 1] against rounding.
    fn at(&self, t: f64) -> (f64, f64) {
        let a = self.accel;
        let (s, v) = if t < self.t_acc {
            (self.v_start * t + 0.5 * a * t * t, self.v_start + a * t)
        } else if t < self.t_acc + self.t_cruise {
            let s_acc = self.v_start * self.t_acc + 0.5 * a * self.t_acc * self.t_acc;
            (s_acc + self.v_peak * (t - self.t_acc), self.v_peak)
        } else {
            let td = (t - self.t_acc - self.t_cruise).min(self.t_dec);
            let s0 = self.v_start * self.t_acc
                + 0.5 * a * self.t_acc * self.t_acc
                + self.v_peak * self.t_cruise;
            (
                s0 + self.v_peak * td - 0.5 * a * td * td,
                self.v_peak - a * td,
            )
        };
        (s.clamp(0.0, 1.0), v.clamp(0.0, self.v_peak))
    }
}

/// Times a joint path for `chain` within its velocity limits (scaled) and the acceleration
/// limit, sampled every `sample_period_s`, starting and ending at rest.
///
/// Consecutive duplicate configurations are dropped. The trajectory passes through every
/// configuration of the path; the last sample is the last configuration.
pub fn time_parametrize(
    chain: &Chain,
    path: &[DVector<f64>],
    opts: &TimingOptions,
) -> Result<JointTrajectory, TimingError> {
    if path.is_empty() {
        return Err(TimingError::EmptyPath);
    }
    if !(opts.velocity_scale.is_finite() && opts.velocity_scale > 0.0 && opts.velocity_scale <= 1.0)
    {
        return Err(TimingError::BadOptions(format!(
            "velocity_scale must be in (0, 1], got {}",
            opts.velocity_scale
        )));
    }
    for (name, v) in [
        ("acceleration_limit", opts.acceleration_limit),
        ("sample_period_s", opts.sample_period_s),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(TimingError::BadOptions(format!(
                "{name} must be finite and > 0, got {v}"
            )));
        }
    }
    for (index, q) in path.iter().enumerate() {
        chain
            .check_limits(q.as_slice())
            .map_err(|source| TimingError::BadConfiguration { index, source })?;
    }
    let vlim: Vec<f64> = chain
        .velocity_limits()
        .iter()
        .map(|v| v * opts.velocity_scale)
        .collect();
    let alim = opts.acceleration_limit;
    let dt = opts.sample_period_s;

    let mut pts: Vec<&DVector<f64>> = vec![&path[0]];
    for q in &path[1..] {
        if let Some(last) = pts.last()
            && (q - *last).amax() > 1e-12
        {
            pts.push(q);
        }
    }
    let names = chain.joint_names();
    let rest = |q: &DVector<f64>, t: f64| TrajectoryPoint {
        time_s: t,
        positions: q.clone(),
        velocities: DVector::zeros(q.len()),
    };
    if pts.len() == 1 {
        return Ok(JointTrajectory {
            joint_names: names,
            points: vec![rest(pts[0], 0.0)],
        });
    }
    let dirs: Vec<DVector<f64>> = pts.windows(2).map(|w| w[1] - w[0]).collect();
    // Path-speed limits per segment (path parameter: 1 per segment).
    let seg_vmax: Vec<f64> = dirs
        .iter()
        .map(|d| {
            d.iter()
                .zip(&vlim)
                .filter(|(x, _)| x.abs() > 0.0)
                .map(|(x, v)| v / x.abs())
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let seg_amax: Vec<f64> = dirs.iter().map(|d| alim / d.amax()).collect();
    let n = dirs.len();
    // Speed caps at the waypoints: a turn makes every joint velocity jump, so the first guess
    // keeps the jump at half the acceleration limit times one sample period.
    let mut cap = vec![0.0; n + 1];
    for k in 1..n {
        let turn = (&dirs[k] - &dirs[k - 1]).amax();
        let corner = if turn > 0.0 {
            0.5 * alim * dt / turn
        } else {
            f64::INFINITY
        };
        cap[k] = seg_vmax[k - 1].min(seg_vmax[k]).min(corner);
    }
    // The guess can still overshoot where a jump meets in-segment acceleration (or several
    // short segments share one sample window), so the sampled trajectory is checked and the
    // corners inside an offending window are slowed until it passes. Corners that keep
    // offending are brought to rest, where no jump exists and the bound holds exactly: the
    // loop ends after at most MAX_CUTS + 1 rounds per corner.
    const MAX_CUTS: u32 = 6;
    let mut cuts = vec![0u32; n + 1];
    loop {
        let profile = Profile::new(&cap, &seg_vmax, &seg_amax);
        let points = profile.sample(&pts, &dirs, dt);
        let offending = corners_over_limit(&points, &profile, alim, dt);
        if offending.is_empty() {
            return Ok(JointTrajectory {
                joint_names: names,
                points,
            });
        }
        for k in offending {
            cuts[k] += 1;
            cap[k] = if cuts[k] > MAX_CUTS {
                0.0
            } else {
                0.5 * profile.v[k]
            };
        }
    }
}

/// The speed profile along the path for given waypoint speed caps.
struct Profile {
    /// Path speed at each waypoint (1/s in the path parameter).
    v: Vec<f64>,
    segs: Vec<Segment>,
    /// Start time of each segment, then the total duration (s).
    starts: Vec<f64>,
}

impl Profile {
    fn new(cap: &[f64], seg_vmax: &[f64], seg_amax: &[f64]) -> Self {
        let n = seg_vmax.len();
        let mut v = cap.to_vec();
        v[0] = 0.0;
        v[n] = 0.0;
        for k in 0..n {
            v[k + 1] = v[k + 1].min((v[k] * v[k] + 2.0 * seg_amax[k]).sqrt());
        }
        for k in (0..n).rev() {
            v[k] = v[k].min((v[k + 1] * v[k + 1] + 2.0 * seg_amax[k]).sqrt());
        }
        let segs: Vec<Segment> = (0..n)
            .map(|k| Segment::new(v[k], v[k + 1], seg_vmax[k], seg_amax[k]))
            .collect();
        let mut starts = Vec::with_capacity(n + 1);
        let mut t = 0.0;
        for s in &segs {
            starts.push(t);
            t += s.duration();
        }
        starts.push(t);
        Self { v, segs, starts }
    }

    fn sample(
        &self,
        pts: &[&DVector<f64>],
        dirs: &[DVector<f64>],
        dt: f64,
    ) -> Vec<TrajectoryPoint> {
        let n = self.segs.len();
        let total = self.starts[n];
        let samples = (total / dt - 1e-9).ceil().max(1.0) as usize;
        let mut points = Vec::with_capacity(samples + 1);
        let mut k = 0;
        for i in 0..samples {
            let ti = i as f64 * dt;
            while k + 1 < n && ti >= self.starts[k + 1] {
                k += 1;
            }
            let (s, sd) = self.segs[k].at(ti - self.starts[k]);
            points.push(TrajectoryPoint {
                time_s: ti,
                positions: pts[k] + &dirs[k] * s,
                velocities: &dirs[k] * sd,
            });
        }
        points.push(TrajectoryPoint {
            time_s: total,
            positions: pts[n].clone(),
            velocities: DVector::zeros(pts[n].len()),
        });
        points
    }
}

/// Interior waypoints still moving (indices into `profile.starts`) that lie in a window of
/// three consecutive samples whose finite-difference acceleration exceeds `alim` in some
/// joint. Windows with a sliver interval (the final sample can follow the last full period
/// by a rounding-sized step) are skipped: there the divided difference measures rounding.
fn corners_over_limit(
    points: &[TrajectoryPoint],
    profile: &Profile,
    alim: f64,
    dt: f64,
) -> Vec<usize> {
    let starts = &profile.starts;
    let n = starts.len() - 1;
    let mut out: Vec<usize> = Vec::new();
    for w in points.windows(3) {
        let (h1, h2) = (w[1].time_s - w[0].time_s, w[2].time_s - w[1].time_s);
        if h1.min(h2) < 1e-3 * dt {
            continue;
        }
        let over = (0..w[0].positions.len()).any(|j| {
            let d1 = (w[1].positions[j] - w[0].positions[j]) / h1;
            let d2 = (w[2].positions[j] - w[1].positions[j]) / h2;
            (2.0 * (d2 - d1) / (h1 + h2)).abs() > alim * (1.0 + 1e-9)
        });
        if !over {
            continue;
        }
        let lo = starts.partition_point(|&t| t < w[0].time_s).max(1);
        let hi = starts.partition_point(|&t| t <= w[2].time_s).min(n);
        for k in lo..hi {
            if profile.v[k] > 0.0 && out.last() != Some(&k) {
                out.push(k);
            }
        }
    }
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::Segment;

    #[test]
    fn triangular_and_trapezoidal_profiles() {
        // From rest to rest over unit length at unit acceleration, no speed cap: triangle.
        let s = Segment::new(0.0, 0.0, 10.0, 1.0);
        assert!((s.duration() - 2.0).abs() < 1e-12);
        assert!((s.at(1.0).0 - 0.5).abs() < 1e-12 && (s.at(1.0).1 - 1.0).abs() < 1e-12);
        // Capped at 0.5: accelerate 0.5 s (0.125), cruise 1.5 s (0.75), decelerate 0.5 s.
        let s = Segment::new(0.0, 0.0, 0.5, 1.0);
        assert!((s.duration() - 2.5).abs() < 1e-12);
        assert_eq!(s.at(2.5), (1.0, 0.0));
    }
}
