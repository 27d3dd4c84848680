//! Reactive end-effector line waypoints (§3.2).
//!
//! The path is `EE = EE⁻ ∪ EE⁺`: EE⁻ the waypoints already executed, EE⁺ the straight
//! line of waypoints spaced δ from the current waypoint `w_i` to the goal. At each
//! target update EE⁺ is regenerated from `w_i`, so the path bends as the target moves
//! (Fig. 1). EE⁺ is kept as its generator (origin, direction, spacing, count): a cycle
//! reads only its first few waypoints, and each is computed when read, with the same
//! arithmetic as a stored line. Storage is allocated once, at construction.

use nalgebra::Vector3;

use crate::trace::MAX_WINDOW;

/// EE⁻ and EE⁺ with fixed capacities.
#[derive(Debug, Clone)]
pub struct LinePath {
    spacing_m: f64,
    capacity_plus: usize,
    /// EE⁺ holds `plus_len` waypoints: the last is `goal`, waypoint `i` before it is
    /// `origin + direction · (step_m · (plus_first + i))` (the line as generated, less the
    /// `plus_first` waypoints passed since).
    origin: Vector3<f64>,
    step_m: f64,
    plus_first: usize,
    plus_len: usize,
    goal: Vector3<f64>,
    /// Ring buffer of executed waypoints, newest at `minus_head − 1`.
    minus: Vec<Vector3<f64>>,
    minus_head: usize,
    minus_len: usize,
    /// Waypoints of EE⁻ since the last restart: only these may enter the local fit, so
    /// that a corner (a target that jumped behind the tool) is never fitted.
    minus_since_restart: usize,
    /// Unit direction of the last non-degenerate EE⁺.
    direction: Vector3<f64>,
}

impl LinePath {
    /// `max_waypoints` bounds EE⁺ (longer lines get a proportionally larger spacing);
    /// `history` bounds EE⁻.
    pub fn new(spacing_m: f64, max_waypoints: usize, history: usize) -> Self {
        let capacity_plus = max_waypoints.max(2);
        Self {
            spacing_m,
            capacity_plus,
            origin: Vector3::zeros(),
            step_m: spacing_m,
            plus_first: 0,
            plus_len: 0,
            goal: Vector3::zeros(),
            minus: vec![Vector3::zeros(); history.max(MAX_WINDOW)],
            minus_head: 0,
            minus_len: 0,
            minus_since_restart: 0,
            direction: Vector3::x(),
        }
    }

    /// δ, the spacing of the waypoints.
    pub fn spacing_m(&self) -> f64 {
        self.spacing_m
    }

    /// True before the first waypoint.
    pub fn is_empty(&self) -> bool {
        self.plus_len == 0
    }

    /// Starts a new line from `start` (the previous path, if any, stays in EE⁻).
    pub fn restart(&mut self, start: &Vector3<f64>, goal: &Vector3<f64>) {
        if !self.is_empty() {
            self.push_minus(self.plus_point(0));
        }
        self.minus_since_restart = 0;
        self.generate(start, goal);
    }

    /// Forgets EE⁻ and EE⁺.
    pub fn clear(&mut self) {
        self.plus_len = 0;
        self.minus_len = 0;
        self.minus_head = 0;
        self.minus_since_restart = 0;
    }

    /// Moves the waypoints the tool has passed into EE⁻: `w_i` becomes the waypoint of
    /// EE⁺ closest to `p_ee`. Distance to the points of a straight line is convex in the
    /// index, so walking forward while it decreases finds the minimum.
    pub fn advance(&mut self, p_ee: &Vector3<f64>) -> usize {
        if self.is_empty() {
            return 0;
        }
        let mut k = 0;
        let mut best = (self.plus_point(0) - p_ee).norm_squared();
        while k + 1 < self.plus_len {
            let d = (self.plus_point(k + 1) - p_ee).norm_squared();
            if d > best {
                break;
            }
            best = d;
            k += 1;
        }
        for j in 0..k {
            self.push_minus(self.plus_point(j));
        }
        self.plus_first += k;
        self.plus_len -= k;
        k
    }

    /// Regenerates EE⁺ as the straight line from `w_i` to `goal` (§3.2).
    pub fn regenerate(&mut self, goal: &Vector3<f64>) {
        let start = if self.is_empty() { *goal } else { self.plus_point(0) };
        self.generate(&start, goal);
    }

    /// EE⁺ as the straight line from `start` to `goal`.
    fn generate(&mut self, start: &Vector3<f64>, goal: &Vector3<f64>) {
        self.goal = *goal;
        self.origin = *start;
        self.plus_first = 0;
        let delta = goal - start;
        let length = delta.norm();
        if length < 1e-9 {
            self.plus_len = 1;
            return;
        }
        self.direction = delta / length;
        // Spacing δ, or larger when the line would exceed the capacity; the last
        // segment (≤ spacing) lands on the goal.
        let nominal_segments = (length / self.spacing_m).ceil() as usize;
        let spacing = if nominal_segments < self.capacity_plus {
            self.spacing_m
        } else {
            length / (self.capacity_plus - 1) as f64
        };
        self.step_m = spacing;
        // The waypoints before the goal are those k < capacity − 1 with k·spacing short of
        // the goal: from the quotient, corrected to the exact comparison.
        let end = length - 1e-9;
        let limit = self.capacity_plus - 1;
        let mut k = nominal_segments.min(limit);
        while k > 0 && spacing * index_f64(k - 1) >= end {
            k -= 1;
        }
        while k < limit && spacing * index_f64(k) < end {
            k += 1;
        }
        self.plus_len = k + 1;
    }

    /// Number of waypoints of EE⁺.
    pub fn plus_len(&self) -> usize {
        self.plus_len
    }

    /// Waypoint `i` of EE⁺ (`w_i` is 0, the goal `plus_len() − 1`); the goal when out of range.
    #[inline]
    pub fn plus_point(&self, i: usize) -> Vector3<f64> {
        if i + 1 >= self.plus_len {
            return self.goal;
        }
        self.origin + self.direction * (self.step_m * index_f64(self.plus_first + i))
    }

    /// EE⁺, `w_i` first and the goal last.
    pub fn plus(&self) -> impl ExactSizeIterator<Item = Vector3<f64>> + Clone + '_ {
        (0..self.plus_len).map(move |i| self.plus_point(i))
    }

    /// EE⁻ from oldest to newest (bounded history).
    pub fn minus(&self) -> impl Iterator<Item = &Vector3<f64>> + '_ {
        let cap = self.minus.len();
        (0..self.minus_len).map(move |k| &self.minus[wrap(self.minus_head + cap - self.minus_len + k, cap)])
    }

    /// Number of points of EE⁻ held.
    pub fn minus_len(&self) -> usize {
        self.minus_len
    }

    /// Unit direction of EE⁺ (kept from the last non-degenerate line).
    pub fn direction(&self) -> &Vector3<f64> {
        &self.direction
    }

    /// The local waypoints `{w_{ee±l}}, l ≤ L` around `w_i` (§3.3), ordered along the path.
    pub fn window(&self, half: usize, out: &mut [Vector3<f64>; MAX_WINDOW]) -> usize {
        let half = half.min((MAX_WINDOW - 1) / 2);
        let behind = half.min(self.minus_len).min(self.minus_since_restart);
        let cap = self.minus.len();
        let mut n = 0;
        for k in 0..behind {
            out[n] = self.minus[wrap(self.minus_head + cap - behind + k, cap)];
            n += 1;
        }
        for i in 0..self.plus_len.min(half + 1) {
            out[n] = self.plus_point(i);
            n += 1;
        }
        n
    }

    fn push_minus(&mut self, w: Vector3<f64>) {
        let cap = self.minus.len();
        // Skip duplicates (a restart at the current waypoint).
        if self.minus_len > 0 && (self.minus[wrap(self.minus_head + cap - 1, cap)] - w).norm() < 1e-12 {
            return;
        }
        self.minus[self.minus_head] = w;
        self.minus_head = wrap(self.minus_head + 1, cap);
        self.minus_len = (self.minus_len + 1).min(cap);
        self.minus_since_restart += 1;
    }
}

/// `i % cap` for `i < 2 cap` (every index into the EE⁻ ring is the head plus less than one
/// turn): a comparison instead of an integer division.
#[inline(always)]
fn wrap(i: usize, cap: usize) -> usize {
    debug_assert!(i < 2 * cap);
    if i >= cap { i - cap } else { i }
}

/// A waypoint index as a float (exact: indices are far below 2⁵³; the signed conversion is
/// one instruction on x86-64, the unsigned one a branch).
#[inline(always)]
fn index_f64(k: usize) -> f64 {
    k as i64 as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn waypoints_are_spaced_delta_and_end_on_the_goal() {
        let mut l = LinePath::new(0.01, 512, 64);
        let start = Vector3::new(0.3, 0.0, 0.5);
        let goal = Vector3::new(0.5, -0.2, 0.1);
        l.restart(&start, &goal);
        let p: Vec<_> = l.plus().collect();
        assert_eq!(p[0], start);
        assert!((p[p.len() - 1] - goal).norm() < 1e-12);
        for w in p.windows(2).take(p.len() - 2) {
            assert!(((w[1] - w[0]).norm() - 0.01).abs() < 1e-12);
        }
        let last = (p[p.len() - 1] - p[p.len() - 2]).norm();
        assert!(last > 0.0 && last <= 0.01 + 1e-12);
        // Every waypoint is on the segment.
        let u = (goal - start).normalize();
        for w in &p {
            assert!(((w - start) - u * u.dot(&(w - start))).norm() < 1e-12);
        }
    }

    #[test]
    fn advancing_moves_passed_waypoints_to_ee_minus_and_the_line_bends_at_w_i() {
        let mut l = LinePath::new(0.01, 512, 64);
        l.restart(&Vector3::zeros(), &Vector3::new(0.2, 0.0, 0.0));
        let moved = l.advance(&Vector3::new(0.052, 0.003, 0.0));
        assert_eq!(moved, 5);
        assert!((l.plus_point(0) - Vector3::new(0.05, 0.0, 0.0)).norm() < 1e-12);
        assert_eq!(l.minus_len(), 5);
        let new_goal = Vector3::new(0.2, 0.1, 0.0);
        l.regenerate(&new_goal);
        assert!((l.plus_point(0) - Vector3::new(0.05, 0.0, 0.0)).norm() < 1e-12);
        assert!((l.direction() - (new_goal - l.plus_point(0)).normalize()).norm() < 1e-12);
        let mut buf = [Vector3::zeros(); MAX_WINDOW];
        let n = l.window(3, &mut buf);
        assert_eq!(n, 7);
        assert!((buf[0] - Vector3::new(0.02, 0.0, 0.0)).norm() < 1e-12);
        assert!((buf[3] - Vector3::new(0.05, 0.0, 0.0)).norm() < 1e-12);
        // After a restart the window holds no point from before the corner.
        l.restart(&Vector3::new(0.06, 0.0, 0.0), &Vector3::new(0.0, 0.0, 0.0));
        assert_eq!(l.window(3, &mut buf), 4);
        assert!((buf[0] - Vector3::new(0.06, 0.0, 0.0)).norm() < 1e-12);
        assert!(l.minus_len() > 5);
    }

    #[test]
    fn advancing_keeps_the_remaining_waypoints_and_regenerating_bends_only_from_w_i() {
        let mut l = LinePath::new(0.01, 512, 64);
        let goal = Vector3::new(0.4, -0.1, 0.2);
        l.restart(&Vector3::new(0.1, 0.2, 0.3), &goal);
        let before: Vec<_> = l.plus().collect();
        let moved = l.advance(&(before[7] + Vector3::new(0.0, 0.001, 0.0)));
        assert_eq!(moved, 7);
        let after: Vec<_> = l.plus().collect();
        assert_eq!(after[..], before[7..]);
        let minus: Vec<_> = l.minus().copied().collect();
        assert_eq!(minus[..], before[..7]);
        // The same goal regenerates the same line from w_i (up to rounding).
        l.regenerate(&goal);
        let again: Vec<_> = l.plus().collect();
        assert_eq!(again.len(), after.len());
        for (a, b) in again.iter().zip(&after) {
            assert!((a - b).norm() < 1e-15);
        }
        // Passing the last waypoint leaves the goal alone.
        l.advance(&(goal + Vector3::new(0.0, 0.0, 0.001)));
        assert_eq!(l.plus().collect::<Vec<_>>(), vec![goal]);
    }

    #[test]
    fn long_lines_respect_the_capacity() {
        let mut l = LinePath::new(0.001, 100, 64);
        l.restart(&Vector3::zeros(), &Vector3::new(1.0, 0.0, 0.0));
        assert!(l.plus().len() <= 100);
        assert!((l.plus().last().unwrap() - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-12);
        for k in 0..50 {
            let goal = Vector3::new(1.0, 0.01 * k as f64, 0.0);
            l.regenerate(&goal);
            let p: Vec<_> = l.plus().collect();
            assert!(p.len() <= 100 && p[p.len() - 1] == goal);
            // Equal spacing up to the last segment, which lands on the goal.
            let first = (p[1] - p[0]).norm();
            for w in p.windows(2).take(p.len() - 2) {
                assert!(((w[1] - w[0]).norm() - first).abs() < 1e-9);
            }
            assert!((p[p.len() - 1] - p[p.len() - 2]).norm() <= first + 1e-9);
        }
    }
}
