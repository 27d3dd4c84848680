//! Collision-aware velocity regulation (§3.7, Eq. 25) and the external speed scale of
//! the handover task (§4.3).
//!
//! The caller answers clearance queries (distance from a point to the nearest
//! obstacle) for a batch of points of EE⁺; the ROS node answers them from an OctoMap.
//! A waypoint is blocked when its clearance is below `d_min`. The advancing speed falls
//! linearly from 1 at `d_max` to 0 at `d_min` from the first blocked waypoint (Eq. 25),
//! and the motion resumes by itself as soon as the path clears. A query that fails
//! counts as blocked where the tool is: the robot stops.
//!
//! Which distance `d` Eq. (25) takes is the parameter `obstacle_distance`
//! ([`ObstacleDistance`]): the paper's, the arc from the end-effector to the first blocked
//! waypoint `w_o` (default), or the free arc up to the obstacle's `d_min` surface. With an
//! obstacle across the path the paper's reading stops the tool about `d_min` earlier (at `d_min`
//! from `w_o`, which is itself within `d_min` of the obstacle).

use nalgebra::Vector3;

pub use crate::config::ObstacleDistance;

/// Why a clearance query could not be answered.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct QueryFailed {
    /// Caller-defined code (the C callback's non-zero return value).
    pub code: i32,
}

/// Distance to the nearest obstacle, asked for a batch of points.
pub trait ClearanceQuery {
    /// Writes the clearance of `points_m[k]` to `clearance_m[k]` (same length). A point
    /// inside an obstacle has clearance 0; free space far away may be reported as any
    /// value above the largest distance of interest (e.g. `f64::INFINITY`).
    fn clearance(&mut self, points_m: &[[f64; 3]], clearance_m: &mut [f64]) -> Result<(), QueryFailed>;
}

/// A workspace without obstacles.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObstacles;

impl ClearanceQuery for NoObstacles {
    fn clearance(&mut self, _points_m: &[[f64; 3]], clearance_m: &mut [f64]) -> Result<(), QueryFailed> {
        clearance_m.fill(f64::INFINITY);
        Ok(())
    }
}

impl<F> ClearanceQuery for F
where
    F: FnMut(&[[f64; 3]], &mut [f64]) -> Result<(), QueryFailed>,
{
    fn clearance(&mut self, points_m: &[[f64; 3]], clearance_m: &mut [f64]) -> Result<(), QueryFailed> {
        self(points_m, clearance_m)
    }
}

/// Eq. (25): `α = 1 − (d_max − d)/(d_max − d_min)`, clamped to [0, 1].
pub fn eq25_scale(distance_to_blocked_m: f64, d_min_m: f64, d_max_m: f64) -> f64 {
    (1.0 - (d_max_m - distance_to_blocked_m) / (d_max_m - d_min_m)).clamp(0.0, 1.0)
}

/// Result of regulating along one path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Regulation {
    /// Velocity scale in [0, 1].
    pub scale: f64,
    /// Index into the queried points of the first blocked one.
    pub blocked_index: Option<usize>,
    /// Arc length from the tool to the first blocked point.
    pub distance_to_blocked_m: f64,
    /// Smallest clearance among the queried points.
    pub min_clearance_m: f64,
    /// The clearance query failed (the path counts as blocked at the tool).
    pub query_failed: bool,
}

/// Regulates from the clearances of `points` (point 0 is the tool, then the waypoints
/// of EE⁺ in order); `o` is the first blocked waypoint.
///
/// - [`ObstacleDistance::Waypoint`] (the paper's): Eq. (25) in the arc `s_o` from the tool
///   to `w_o`.
/// - [`ObstacleDistance::FreeArc`]: with clearance being 1-Lipschitz, the path is free up
///   to `s_{o−1} + (c_{o−1} − d_min)`; the scale is that free arc over `d_max − d_min`, i.e.
///   Eq. (25) in the distance to where the path meets the `d_min` surface.
pub fn regulate(
    points: &[[f64; 3]],
    clearance_m: &[f64],
    d_min_m: f64,
    d_max_m: f64,
    distance: ObstacleDistance,
) -> Regulation {
    let segment = |k: usize| (Vector3::from(points[k]) - Vector3::from(points[k - 1])).norm();
    regulate_segments(points.len().min(clearance_m.len()), segment, clearance_m, d_min_m, d_max_m, distance)
}

/// [`regulate`] over the first `n` points given the length `segment_m(k)` of the step from
/// point `k − 1` to point `k` (a caller that measured them already need not again).
pub fn regulate_segments(
    n: usize,
    segment_m: impl Fn(usize) -> f64,
    clearance_m: &[f64],
    d_min_m: f64,
    d_max_m: f64,
    distance: ObstacleDistance,
) -> Regulation {
    let mut arc = 0.0;
    let mut min_clearance = f64::INFINITY;
    for k in 0..n.min(clearance_m.len()) {
        let c = clearance_m[k];
        if k > 0 {
            arc += segment_m(k);
        }
        min_clearance = min_clearance.min(c);
        if c.is_nan() || c < d_min_m {
            // NaN counts as blocked too.
            let scale = match distance {
                _ if k == 0 => 0.0,
                ObstacleDistance::Waypoint => eq25_scale(arc, d_min_m, d_max_m),
                ObstacleDistance::FreeArc => {
                    let prev_arc = arc - segment_m(k);
                    let free_arc = prev_arc + (clearance_m[k - 1] - d_min_m).max(0.0);
                    (free_arc / (d_max_m - d_min_m)).clamp(0.0, 1.0)
                }
            };
            return Regulation {
                scale,
                blocked_index: Some(k),
                distance_to_blocked_m: arc,
                min_clearance_m: min_clearance,
                query_failed: false,
            };
        }
    }
    Regulation {
        scale: 1.0,
        blocked_index: None,
        distance_to_blocked_m: f64::INFINITY,
        min_clearance_m: min_clearance,
        query_failed: false,
    }
}

crate::declare::declared_struct! {
    $ for_each_interaction_cylinder_field;
    /// The operator's interaction area of §4.3: an upright cylinder.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct InteractionCylinder {
        /// Centre of the bottom disc (base frame).
        pub base_center_m: [f64; 3],
        /// Radius of the cylinder.
        pub radius_m: f64,
        /// Height of the cylinder.
        pub height_m: f64,
    }
}

impl InteractionCylinder {
    /// Euclidean distance from `p` to the cylinder (0 inside).
    pub fn distance_m(&self, p: &[f64; 3]) -> f64 {
        let dx = p[0] - self.base_center_m[0];
        let dy = p[1] - self.base_center_m[1];
        let radial = ((dx * dx + dy * dy).sqrt() - self.radius_m).max(0.0);
        let dz = p[2] - self.base_center_m[2];
        let axial = if dz < 0.0 { -dz } else { (dz - self.height_m).max(0.0) };
        (radial * radial + axial * axial).sqrt()
    }

    /// Speed scale in [`min_scale`, 1]: 1 beyond `slow_distance_m` from the area,
    /// falling linearly to `min_scale` at its boundary (and inside it, where the
    /// handover happens, so the robot never freezes in front of the hand).
    pub fn speed_scale(&self, p: &[f64; 3], slow_distance_m: f64, min_scale: f64) -> f64 {
        let d = self.distance_m(p);
        let w = if slow_distance_m > 0.0 { (d / slow_distance_m).clamp(0.0, 1.0) } else { 1.0 };
        (min_scale + (1.0 - min_scale) * w).clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(n: usize, step: f64) -> Vec<[f64; 3]> {
        (0..n).map(|k| [k as f64 * step, 0.0, 0.0]).collect()
    }

    #[test]
    fn obstacle_on_the_path_gives_eq25() {
        let pts = line(60, 0.01);
        // Obstacle surface at x = 0.405 on the path: clearance |x − 0.405|.
        let clear: Vec<f64> = pts.iter().map(|p| (p[0] - 0.405).abs()).collect();
        let (d_min, d_max) = (0.05, 0.25);
        for distance in [ObstacleDistance::Waypoint, ObstacleDistance::FreeArc] {
            let r = regulate(&pts, &clear, d_min, d_max, distance);
            // First blocked waypoint: x = 0.36 (clearance 0.045 < 0.05), beyond d_max either way.
            assert_eq!(r.blocked_index, Some(36));
            assert!((r.distance_to_blocked_m - 0.36).abs() < 1e-12);
            assert_eq!(r.scale, 1.0);
        }
        let shifted: Vec<[f64; 3]> = pts.iter().map(|p| [p[0] + 0.25, 0.0, 0.0]).collect();
        let clear2: Vec<f64> = shifted.iter().map(|p| (p[0] - 0.405).abs()).collect();
        // Tool at 0.25, w_o at 0.36: the paper's d = 0.11 → Eq. (25) = 0.3.
        let r2 = regulate(&shifted, &clear2, d_min, d_max, ObstacleDistance::Waypoint);
        assert!((r2.scale - eq25_scale(0.11, d_min, d_max)).abs() < 1e-12, "{}", r2.scale);
        assert!((r2.scale - 0.3).abs() < 1e-12);
        // The free arc: the path meets the d_min surface at 0.355, d(p_ee, obstacle) = 0.155 → 0.525.
        let r2 = regulate(&shifted, &clear2, d_min, d_max, ObstacleDistance::FreeArc);
        assert!((r2.scale - eq25_scale(0.155, d_min, d_max)).abs() < 1e-12, "{}", r2.scale);
        assert!((r2.scale - 0.525).abs() < 1e-12);
    }

    #[test]
    fn nan_or_blocked_tool_stops_and_clear_path_is_full_speed() {
        let pts = line(10, 0.01);
        for d in [ObstacleDistance::Waypoint, ObstacleDistance::FreeArc] {
            let mut clear = vec![1.0; 10];
            assert_eq!(regulate(&pts, &clear, 0.05, 0.25, d).scale, 1.0);
            clear[0] = 0.01;
            assert_eq!(regulate(&pts, &clear, 0.05, 0.25, d).scale, 0.0);
            clear[0] = 1.0;
            clear[1] = f64::NAN;
            assert_eq!(regulate(&pts, &clear, 0.05, 0.25, d).blocked_index, Some(1));
        }
    }

    #[test]
    fn eq25_endpoints() {
        assert_eq!(eq25_scale(0.25, 0.05, 0.25), 1.0);
        assert_eq!(eq25_scale(0.05, 0.05, 0.25), 0.0);
        assert!((eq25_scale(0.15, 0.05, 0.25) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn cylinder_distance_and_scale() {
        let c = InteractionCylinder { base_center_m: [0.6, 0.0, 0.0], radius_m: 0.2, height_m: 1.0 };
        assert_eq!(c.distance_m(&[0.6, 0.1, 0.5]), 0.0);
        assert!((c.distance_m(&[0.6, 0.5, 0.5]) - 0.3).abs() < 1e-12);
        assert!((c.distance_m(&[0.6, 0.5, 1.4]) - 0.5).abs() < 1e-12);
        assert!((c.speed_scale(&[0.6, 0.5, 0.5], 0.6, 0.2) - 0.6).abs() < 1e-12);
        assert_eq!(c.speed_scale(&[0.6, 0.0, 0.5], 0.6, 0.2), 0.2);
        assert_eq!(c.speed_scale(&[3.0, 0.0, 0.5], 0.6, 0.2), 1.0);
    }
}
