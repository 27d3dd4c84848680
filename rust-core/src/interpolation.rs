//! Micro-interpolation (§3.6, Eqs. 23–24): planner setpoints (60 Hz by default) become
//! a 1 kHz joint-velocity stream.
//!
//! Between setpoints each joint follows the quintic sigmoid of Eq. (24),
//! `v(τ) = (1 − σ(τ)) v_prev + σ(τ) v_curr`, over the rise time `T_c`. A setpoint that
//! arrives mid-transition starts from the current output: the segment is then the
//! unique quintic matching the current velocity, acceleration and jerk at its start and
//! reaching the new value with zero acceleration and jerk; from rest it reduces exactly
//! to Eq. (23). Every segment is shaped against the exact finite differences the robot
//! computes (velocity, 1st and 2nd difference over the sample period), so the emitted
//! stream is inside the (margined) limits whatever the planner asks. If setpoints stop
//! for `stale_after_s`, the stream ramps down to zero by itself.
//!
//! [`Interpolator::sample`] allocates nothing, locks nothing, logs nothing and calls
//! nothing back: it is meant for a 1 kHz real-time loop.

use crate::error::{Error, check_finite};
use crate::limits::StepBudget;
use crate::model::JointLimits;

pub use crate::config::MAX_SAMPLES_PER_SETPOINT;

pub use crate::config::InterpolatorConfig;

impl InterpolatorConfig {
    /// The sigmoid's rise time `T_c = rise_fraction × T_p`, at least one sample.
    pub fn rise_time_s(&self) -> f64 {
        (self.rise_fraction * self.setpoint_period_s).max(self.sample_period_s)
    }

    /// The limits, margins and per-setpoint step these parameters imply.
    pub fn budget<const N: usize>(&self, limits: &JointLimits<N>) -> StepBudget<N> {
        StepBudget::new(
            limits,
            self.limit_margin,
            self.position_margin_rad,
            self.setpoint_period_s,
            self.rise_time_s(),
            self.stale_after_s,
        )
    }
}

/// Eq. (24): `σ(t_d) = t_d³ (6 t_d² − 15 t_d + 10)` clamped to [0, 1].
#[inline]
pub fn sigmoid(t_d: f64) -> f64 {
    if t_d <= 0.0 {
        0.0
    } else if t_d >= 1.0 {
        1.0
    } else {
        t_d * t_d * t_d * (t_d * (6.0 * t_d - 15.0) + 10.0)
    }
}

/// One joint's transition: a quintic in normalised time over `ticks` samples, then hold.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    /// Coefficients of `v(τ) = Σ c_k τ^k`.
    c: [f64; 6],
    ticks: u32,
    /// Samples emitted since the segment started.
    k: u32,
    v_end: f64,
}

impl Segment {
    fn hold(v: f64) -> Self {
        Segment { c: [v, 0.0, 0.0, 0.0, 0.0, 0.0], ticks: 1, k: 1, v_end: v }
    }

    fn done(&self) -> bool {
        self.k >= self.ticks
    }

    /// Advances to the next sample and returns its value ([`Self::value_at`]). A finished
    /// segment keeps `k` at `ticks` (it stays done and returns `v_end`).
    #[inline(always)]
    fn next_value(&mut self) -> f64 {
        if self.k >= self.ticks {
            return self.v_end;
        }
        self.k += 1;
        self.value_at(self.k)
    }

    #[inline]
    fn value_at(&self, k: u32) -> f64 {
        if k >= self.ticks {
            return self.v_end;
        }
        let t = k as f64 / self.ticks as f64;
        let c = &self.c;
        c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))))
    }

    /// (v, dv/dt, d²v/dt²) at the current sample, with `dt_seg` the segment duration.
    fn state(&self, dt_seg: f64) -> (f64, f64, f64) {
        if self.done() {
            return (self.v_end, 0.0, 0.0);
        }
        let t = self.k as f64 / self.ticks as f64;
        let c = &self.c;
        let v = self.value_at(self.k);
        let d1 = c[1] + t * (2.0 * c[2] + t * (3.0 * c[3] + t * (4.0 * c[4] + t * 5.0 * c[5])));
        let d2 = 2.0 * c[2] + t * (6.0 * c[3] + t * (12.0 * c[4] + t * 20.0 * c[5]));
        (v, d1 / dt_seg, d2 / (dt_seg * dt_seg))
    }

    /// Quintic from (v0, a0, j0) to v1 with zero end acceleration and jerk, over `ticks`
    /// samples of `dt` (time derivatives, converted to normalised time here).
    fn quintic(v0: f64, a0: f64, j0: f64, v1: f64, ticks: u32, dt: f64) -> Self {
        let t = ticks as f64 * dt;
        let (c0, c1, c2) = (v0, a0 * t, 0.5 * j0 * t * t);
        let d = v1 - c0 - c1 - c2;
        let e = -(c1 + 2.0 * c2);
        let f = -2.0 * c2;
        Segment {
            c: [c0, c1, c2, 10.0 * d - 4.0 * e + 0.5 * f, -15.0 * d + 7.0 * e - f, 6.0 * d - 3.0 * e + 0.5 * f],
            ticks,
            k: 0,
            v_end: v1,
        }
    }
}

/// What the last shaping did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct InterpolatorReport {
    /// Joints whose setpoint was changed to stay inside the limits.
    pub clamped_joints: u32,
    /// Joints whose transition had to be stretched beyond `T_c` to be feasible.
    pub stretched_joints: u32,
}

crate::value_enum::value_enum! {
    /// State of the 1 kHz output stream. Values are stable (the ABI carries them): never renumber.
    pub enum StreamState {
        /// Following the planner's setpoints.
        Tracking = 0,
        /// No fresh setpoint (or a stop request): ramping down to zero.
        RampingDown = 1,
        /// Ramped down: the output is zero.
        Stopped = 2,
    }
}

/// The 1 kHz micro-interpolator for `N` joints.
#[derive(Debug, Clone)]
pub struct Interpolator<const N: usize> {
    config: InterpolatorConfig,
    limits: JointLimits<N>,
    budget: StepBudget<N>,
    rise_ticks: u32,
    stale_ticks: u32,
    segments: [Segment; N],
    /// Last two emitted samples, `y[n−1]` and `y[n]`.
    y_prev: [f64; N],
    y_curr: [f64; N],
    /// Joint position the stream has driven to (integrated output), resynchronised with
    /// the measured position at each setpoint.
    q_est_rad: [f64; N],
    ticks_since_setpoint: u32,
    stop_requested: bool,
    report: InterpolatorReport,
    /// Joints under the position guard's full-limit brake (see [`Interpolator::sample`]).
    braking: [bool; N],
    /// Farther than this from both limits, a joint cannot need the guard's brake (the
    /// stopping distance at the velocity and acceleration limits, plus the slack).
    guard_band_rad: [f64; N],
}

const STRETCH_FACTORS: [u32; 5] = [1, 2, 3, 5, 8];

impl<const N: usize> Interpolator<N> {
    /// A stream at rest at `q_rad`.
    pub fn new(config: InterpolatorConfig, limits: &JointLimits<N>, q_rad: &[f64; N]) -> Result<Self, Error> {
        config.validate()?;
        limits.check_positions("q_rad", q_rad)?;
        let rise_ticks = (config.rise_time_s() / config.sample_period_s).round().max(1.0) as u32;
        let stale_ticks = (config.stale_after_s / config.sample_period_s).round() as u32;
        let budget = config.budget(limits);
        let guard_band_rad = core::array::from_fn(|i| {
            let (v, a) = (budget.qd_max_rad_s[i], budget.qdd_max_rad_s2[i]);
            stopping_distance(v, a, a, budget.qddd_max_rad_s3[i]) + 3.0 * config.sample_period_s * v
        });
        Ok(Self {
            config,
            limits: *limits,
            budget,
            rise_ticks,
            stale_ticks,
            segments: [Segment::hold(0.0); N],
            y_prev: [0.0; N],
            y_curr: [0.0; N],
            q_est_rad: *q_rad,
            ticks_since_setpoint: 0,
            stop_requested: true,
            report: InterpolatorReport::default(),
            braking: [false; N],
            guard_band_rad,
        })
    }

    /// The configuration the stream runs with.
    pub fn config(&self) -> &InterpolatorConfig {
        &self.config
    }

    /// The margined limits and per-setpoint step the stream shapes against.
    pub fn budget(&self) -> &StepBudget<N> {
        &self.budget
    }

    /// The last emitted velocity command.
    pub fn output(&self) -> &[f64; N] {
        &self.y_curr
    }

    /// Joint position implied by the emitted stream.
    pub fn position_estimate(&self) -> &[f64; N] {
        &self.q_est_rad
    }

    /// What the last [`Self::set_setpoint`] (or stop) changed to stay inside the limits.
    pub fn last_report(&self) -> InterpolatorReport {
        self.report
    }

    /// Tracking, ramping down (stale setpoints or a stop request) or stopped.
    pub fn state(&self) -> StreamState {
        if !self.stop_requested && self.ticks_since_setpoint <= self.stale_ticks {
            StreamState::Tracking
        } else if self.y_curr.iter().all(|v| *v == 0.0) && self.segments.iter().all(|s| s.done()) {
            StreamState::Stopped
        } else {
            StreamState::RampingDown
        }
    }

    /// A new setpoint from the planner, taking effect from the next sample.
    /// `q_measured_rad`, when given, resynchronises the position estimate used to brake
    /// before position limits. On error nothing changes.
    pub fn set_setpoint(
        &mut self,
        qd_rad_s: &[f64; N],
        q_measured_rad: Option<&[f64; N]>,
    ) -> Result<InterpolatorReport, Error> {
        check_finite("qd_rad_s", qd_rad_s)?;
        if let Some(q) = q_measured_rad {
            self.limits.check_positions("q_measured_rad", q)?;
            self.q_est_rad = *q;
        }
        self.stop_requested = false;
        self.ticks_since_setpoint = 0;
        self.report = InterpolatorReport::default();
        for i in 0..N {
            self.start_segment(i, qd_rad_s[i]);
        }
        Ok(self.report)
    }

    /// Ramp down to zero now (smoothly, inside the limits), until the next setpoint.
    pub fn request_stop(&mut self) {
        if !self.stop_requested {
            self.stop_requested = true;
            for i in 0..N {
                self.start_segment(i, 0.0);
            }
        }
    }

    /// Restarts at rest at `q_rad` (only when the robot is known to be at rest).
    pub fn reset(&mut self, q_rad: &[f64; N]) -> Result<(), Error> {
        *self = Self::new(self.config, &self.limits, q_rad)?;
        Ok(())
    }

    /// Restarts at `q_rad` with the joints moving at `qd_rad_s`: a controller taking over a
    /// robot that still moves (ros_control's `starting()` after another controller, or after a
    /// hardware that kept the last command). The stream continues from that velocity at zero
    /// acceleration, so its first sample differs from `qd_rad_s` by at most one step of the
    /// acceleration budget, and ramps down inside the limits until the next setpoint. A joint
    /// faster than its margined velocity limit (`limit_margin` × the limit: the segments cannot
    /// start there) brakes to rest at the margined acceleration and jerk limits first, as the
    /// position guard does, and takes setpoints again once at rest: from any accepted velocity
    /// the stream stays inside the full limits. A velocity beyond the joint's limit is refused
    /// (`OutsideRange`, naming the joint and its limit). Allocation-free. On error nothing changes.
    pub fn restart(&mut self, q_rad: &[f64; N], qd_rad_s: &[f64; N]) -> Result<(), Error> {
        check_finite("q_rad", q_rad)?;
        check_finite("qd_rad_s", qd_rad_s)?;
        self.limits.check_positions("q_rad", q_rad)?;
        for (i, (v, lim)) in qd_rad_s.iter().zip(self.limits.qd_max_rad_s.iter()).enumerate() {
            if v.abs() > *lim {
                return Err(Error::OutsideRange {
                    what: "qd_rad_s",
                    index: Some(i),
                    value: *v,
                    min: -*lim,
                    max: *lim,
                    note: "rad/s (the joint's velocity limit)",
                });
            }
        }
        *self = Self {
            segments: qd_rad_s.map(Segment::hold),
            y_prev: *qd_rad_s,
            y_curr: *qd_rad_s,
            q_est_rad: *q_rad,
            ticks_since_setpoint: 0,
            stop_requested: true,
            report: InterpolatorReport::default(),
            // Above the margined velocity no segment is feasible: brake; the position guard
            // decides afresh for the others at the next sample.
            braking: core::array::from_fn(|i| qd_rad_s[i].abs() > self.budget.qd_max_rad_s[i]),
            ..*self
        };
        Ok(())
    }

    /// The stream's future if no setpoint, stop or restart comes: the samples [`Self::sample`]
    /// would emit, written into `qd_rad_s` until the stream is stopped (its last sample, all
    /// zeros, included) or `qd_rad_s` is full; returns how many and the state after the last.
    /// The stream itself is unchanged. For a consumer that executes timestamped samples ahead of
    /// time (a trajectory controller): what it holds always ends at rest, inside the limits.
    /// Allocation-free (a copy of the state on the stack); O(samples).
    pub fn preview<'a>(&self, qd_rad_s: impl IntoIterator<Item = &'a mut [f64; N]>) -> (usize, StreamState) {
        let mut it = self.clone();
        let (mut n, mut state) = (0, it.state());
        for y in qd_rad_s {
            state = it.sample(y);
            n += 1;
            if state == StreamState::Stopped {
                break;
            }
        }
        (n, state)
    }

    /// Emits the next 1 kHz sample into `qd_rad_s`. Real-time safe, O(1) per joint.
    ///
    /// Position guard: the segments brake before a position limit at the planner's step
    /// budget, which a measured position that jumps closer to a limit can outrun. Each
    /// sample therefore checks that a full-limit, jerk-limited brake could still stop the
    /// joint inside its range after this sample ([`stopping_distance`]); if not, the joint
    /// brakes at its (margined) acceleration and jerk limits from its current state to
    /// rest ([`brake_step`]) and holds zero until the next setpoint.
    pub fn sample(&mut self, qd_rad_s: &mut [f64; N]) -> StreamState {
        self.ticks_since_setpoint = self.ticks_since_setpoint.saturating_add(1);
        // Fresh setpoints: no ramp-down to start and the state is known without a pass over
        // the joints; stale: the joints' pass also tells whether the stream has stopped.
        if !self.stop_requested && self.ticks_since_setpoint <= self.stale_ticks {
            self.sample_joints::<false>(qd_rad_s);
            StreamState::Tracking
        } else if self.sample_joints::<true>(qd_rad_s) {
            StreamState::Stopped
        } else {
            StreamState::RampingDown
        }
    }

    /// One sample of every joint ([`Self::sample`]); with `STALE`, ramp-down transitions
    /// start where a segment ended, and the result is whether every output is zero with its
    /// segment done (the stream stopped; `false` without `STALE`).
    #[inline(always)]
    fn sample_joints<const STALE: bool>(&mut self, qd_rad_s: &mut [f64; N]) -> bool {
        let dt = self.config.sample_period_s;
        let mut stopped = STALE;
        for i in 0..N {
            let mut braking = self.braking[i];
            if STALE && !braking && self.segments[i].done() && self.y_curr[i] != 0.0 {
                // Chain ramp-down transitions back to back until the output is zero (or brake,
                // when no transition stays inside the limits).
                self.start_segment(i, 0.0);
                braking = self.braking[i];
            }
            // The sample and the position it drives to (the guard's and the estimate's).
            let (y, q) = if braking {
                let y = self.brake(i);
                (y, self.q_est_rad[i] + y * dt)
            } else {
                let y = self.segments[i].next_value();
                let q = self.q_est_rad[i] + y * dt;
                if self.can_stop_in_range(i, y, q) {
                    (y, q)
                } else {
                    braking = true;
                    self.braking[i] = true;
                    let y = self.brake(i);
                    (y, self.q_est_rad[i] + y * dt)
                }
            };
            if braking && y == 0.0 {
                self.braking[i] = false;
                self.segments[i] = Segment::hold(0.0);
            }
            self.y_prev[i] = self.y_curr[i];
            self.y_curr[i] = y;
            self.q_est_rad[i] = q;
            qd_rad_s[i] = y;
            if STALE {
                stopped &= y == 0.0 && self.segments[i].done();
            }
        }
        stopped
    }

    /// Whether joint `i`, emitting `y` next (at position `q` after it), could still stop
    /// inside its (margined) position range braking at the full margined limits.
    #[inline(always)]
    fn can_stop_in_range(&self, i: usize, y: f64, q: f64) -> bool {
        let b = &self.budget;
        // Far from both limits (the usual case): the band alone decides, inline.
        q - b.q_min_rad[i] > self.guard_band_rad[i] && b.q_max_rad[i] - q > self.guard_band_rad[i]
            || self.can_stop_near_limit(i, y, q)
    }

    /// [`Self::can_stop_in_range`] inside the guard band, at position `q` after the sample.
    #[inline(never)]
    fn can_stop_near_limit(&self, i: usize, y: f64, q: f64) -> bool {
        let dt = self.config.sample_period_s;
        let b = &self.budget;
        let a = (y - self.y_curr[i]) / dt;
        let s = if y != 0.0 { y.signum() } else { a.signum() };
        // Two samples of travel cover the discrete brake's lag behind the continuous one.
        let reach = stopping_distance(s * y, s * a, b.qdd_max_rad_s2[i], b.qddd_max_rad_s3[i]) + 2.0 * dt * y.abs();
        if s > 0.0 {
            q + reach <= b.q_max_rad[i]
        } else if s < 0.0 {
            q - reach >= b.q_min_rad[i]
        } else {
            true
        }
    }

    /// The next sample of joint `i`'s full-limit brake.
    fn brake(&self, i: usize) -> f64 {
        let b = &self.budget;
        let dt = self.config.sample_period_s;
        let y = self.y_curr[i];
        brake_step(y, (y - self.y_prev[i]) / dt, b.qdd_max_rad_s2[i], b.qddd_max_rad_s3[i], dt)
    }

    /// Starts joint `i`'s transition toward `target` from the current output, with the
    /// target clamped to the interval that keeps every emitted difference inside the
    /// limits. Allocation-free; O(stretch × ticks). A joint under the position guard's
    /// brake finishes braking first (its new setpoint is taken at the next one).
    fn start_segment(&mut self, i: usize, target: f64) {
        if self.braking[i] {
            self.report.clamped_joints += 1;
            return;
        }
        let dt = self.config.sample_period_s;
        let seg_now = self.segments[i];
        let (v0, a0, j0) = seg_now.state(seg_now.ticks as f64 * dt);
        let (v0, a0, j0) = if seg_now.done() { (self.y_curr[i], 0.0, 0.0) } else { (v0, a0, j0) };
        for (n, factor) in STRETCH_FACTORS.iter().enumerate() {
            let ticks = self.rise_ticks * factor;
            let (lo, hi) = self.feasible_interval(i, v0, a0, j0, ticks);
            if lo <= hi {
                let v1 = target.clamp(lo, hi);
                if v1 != target {
                    self.report.clamped_joints += 1;
                }
                if n > 0 {
                    self.report.stretched_joints += 1;
                }
                self.segments[i] = Segment::quintic(v0, a0, j0, v1, ticks, dt);
                return;
            }
        }
        // No segment stays inside the limits from this state (a restart above the margined
        // velocity is braked before it gets here): brake to rest at the limits, which always can.
        self.braking[i] = true;
        self.report.stretched_joints += 1;
    }

    /// Interval of end velocities `v1` for which every sample of the new segment (and two
    /// samples of hold after it) satisfies the velocity, first-difference and
    /// second-difference limits, and the joint can still brake before its position limit.
    fn feasible_interval(&self, i: usize, v0: f64, a0: f64, j0: f64, ticks: u32) -> (f64, f64) {
        let dt = self.config.sample_period_s;
        let b = &self.budget;
        let (vmax, amax, jmax) = (b.qd_max_rad_s[i], b.qdd_max_rad_s2[i] * dt, b.qddd_max_rad_s3[i] * dt * dt);
        // y_k = base_k + v1·s_k.
        let base = Segment::quintic(v0, a0, j0, 0.0, ticks, dt);
        let sig_at = |k: u32| if k >= ticks { 1.0 } else { sigmoid(k as f64 / ticks as f64) };
        let base_at = |k: u32| if k >= ticks { 0.0 } else { base.value_at(k) };
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut feasible = true;
        let mut clip = |beta: f64, gamma: f64, limit: f64| {
            // |beta + v1·gamma| <= limit
            if gamma.abs() < 1e-12 {
                if beta.abs() > limit * (1.0 + 1e-9) + 1e-15 {
                    feasible = false;
                }
            } else {
                let (a, c) = ((-limit - beta) / gamma, (limit - beta) / gamma);
                let (a, c) = if gamma > 0.0 { (a, c) } else { (c, a) };
                lo = lo.max(a);
                hi = hi.min(c);
            }
        };
        let (mut bm2, mut sm2) = (self.y_prev[i], 0.0);
        let (mut bm1, mut sm1) = (self.y_curr[i], 0.0);
        let mut sum_b = 0.0;
        let mut sum_s = 0.0;
        for k in 1..=ticks + 2 {
            let (bk, sk) = (base_at(k), sig_at(k));
            if k <= ticks {
                sum_b += bk;
                sum_s += sk;
            }
            clip(bk, sk, vmax);
            clip(bk - bm1, sk - sm1, amax);
            clip(bk - 2.0 * bm1 + bm2, sk - 2.0 * sm1 + sm2, jmax);
            (bm2, sm2, bm1, sm1) = (bm1, sm1, bk, sk);
        }
        if !feasible {
            return (1.0, -1.0);
        }
        // Brake before position limits: judge the position at the segment's end with the
        // hold and braking distance of the end velocity (affine in v1: q_end = qb + v1·g).
        let q_base_end = self.q_est_rad[i] + dt * sum_b;
        let g = dt * sum_s;
        let (blo, bhi) = b.braking_interval(i, q_base_end + g * v0, 0.0);
        // Keep v0 reachable: never demand more braking than the dynamic limits allow.
        let (lo2, hi2) = (lo.max(blo.min(hi)), hi.min(bhi.max(lo)));
        (lo2, hi2)
    }
}

/// Distance a joint moving at `v_rad_s >= 0` with acceleration `a_rad_s2` (positive:
/// speeding up) travels before it stops, braking at acceleration `amax` and jerk `jmax`
/// (continuous time): the acceleration is first brought to zero (if positive), then the
/// velocity to zero with a jerk-limited profile, symmetric in time, whose mean velocity
/// is half its initial one. A negative `a_rad_s2` only shortens the distance: it is
/// counted as zero (an upper bound).
pub fn stopping_distance(v_rad_s: f64, a_rad_s2: f64, amax: f64, jmax: f64) -> f64 {
    let (mut d, mut v0) = (0.0, v_rad_s.max(0.0));
    if a_rad_s2 > 0.0 {
        let t0 = a_rad_s2 / jmax;
        d += v0 * t0 + 0.5 * a_rad_s2 * t0 * t0 - jmax * t0 * t0 * t0 / 6.0;
        v0 += 0.5 * a_rad_s2 * a_rad_s2 / jmax;
    }
    let t_stop = if v0 >= amax * amax / jmax { amax / jmax + v0 / amax } else { 2.0 * (v0 / jmax).sqrt() };
    d + 0.5 * v0 * t_stop
}

/// One sample of a time-optimal discrete brake to rest: from output `y` with acceleration
/// `a` (first difference / dt), the next output, with every first and second difference
/// inside `amax`, `jmax`. The acceleration falls as fast as the jerk allows, to at most
/// `amax`, and rises again just in time for the velocity to reach zero with it (it may not
/// cross zero); exactly zero is emitted as soon as that step is itself inside the limits.
pub fn brake_step(y: f64, a: f64, amax: f64, jmax: f64, dt: f64) -> f64 {
    let s = if y != 0.0 { y.signum() } else { a.signum() };
    if s == 0.0 {
        return 0.0;
    }
    // Mirrored so that the motion is positive: u > 0 (or u = 0 with b > 0).
    let (u, b) = (s * y, s * a);
    let jd = jmax * dt;
    let (lo, hi) = ((b - jd).max(-amax), (b + jd).min(amax));
    let b_stop = -u / dt;
    if b_stop >= lo && b_stop <= hi && b_stop.abs() <= jd {
        return 0.0;
    }
    // Velocity still lost after an acceleration `c < 0` while it rises back to zero one jerk
    // step per sample.
    let ramp = |c: f64| {
        if c >= 0.0 {
            return 0.0;
        }
        let m = (-c / jd).ceil() - 1.0;
        dt * (m * -c - jd * m * (m + 1.0) / 2.0)
    };
    let slack = |c: f64| u + c * dt - ramp(c);
    let c = if slack(lo) >= 0.0 {
        lo
    } else if slack(hi) < 0.0 {
        hi
    } else {
        // `slack` increases with c below zero: bisect for the smallest admissible c.
        let (mut l, mut h) = (lo, hi);
        for _ in 0..60 {
            let mid = 0.5 * (l + h);
            if slack(mid) >= 0.0 { h = mid } else { l = mid }
        }
        h
    };
    s * (u + c * dt)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{PANDA_Q_READY_RAD, panda};

    /// Checks a stream with the robot's own rule: finite differences over 1 ms.
    pub(crate) fn check_stream(stream: &[[f64; 7]], limits: &JointLimits<7>, dt: f64) -> Result<(), String> {
        for (k, w) in stream.windows(3).enumerate() {
            for i in 0..7 {
                let v = w[2][i];
                let a = (w[2][i] - w[1][i]) / dt;
                let j = (w[2][i] - 2.0 * w[1][i] + w[0][i]) / (dt * dt);
                if v.abs() > limits.qd_max_rad_s[i]
                    || a.abs() > limits.qdd_max_rad_s2[i]
                    || j.abs() > limits.qddd_max_rad_s3[i]
                {
                    return Err(format!("sample {k} joint {i}: v={v} a={a} j={j}"));
                }
            }
        }
        Ok(())
    }

    #[test]
    fn from_rest_reproduces_eq23_exactly() {
        let limits = panda().limits;
        let mut it = Interpolator::new(InterpolatorConfig::default(), &limits, &PANDA_Q_READY_RAD).unwrap();
        let target = [0.01, -0.02, 0.015, 0.0, 0.02, -0.01, 0.03];
        it.set_setpoint(&target, None).unwrap();
        let ticks = 13; // round(0.8 · 16.67 ms / 1 ms)
        let mut out = [0.0; 7];
        for k in 1..=20 {
            it.sample(&mut out);
            let s = sigmoid(k as f64 / ticks as f64);
            for i in 0..7 {
                assert!((out[i] - s * target[i]).abs() < 1e-15, "tick {k} joint {i}");
            }
        }
    }

    #[test]
    fn mid_transition_setpoint_is_continuous_in_velocity_acceleration_and_jerk() {
        let limits = panda().limits;
        let mut it = Interpolator::new(InterpolatorConfig::default(), &limits, &PANDA_Q_READY_RAD).unwrap();
        let mut stream = vec![[0.0; 7]; 2];
        let mut out = [0.0; 7];
        it.set_setpoint(&[0.04; 7], None).unwrap();
        for _ in 0..6 {
            it.sample(&mut out);
            stream.push(out);
        }
        it.set_setpoint(&[-0.04; 7], None).unwrap();
        for _ in 0..40 {
            it.sample(&mut out);
            stream.push(out);
        }
        check_stream(&stream, &limits, 1e-3).unwrap();
        // The output at the switch continues from where it was (no jump).
        let d = (stream[9][0] - stream[8][0]).abs();
        assert!(d < 0.01, "jump {d}");
        assert!((stream.last().unwrap()[0] + 0.04).abs() < 1e-12);
    }

    #[test]
    fn ramps_down_to_zero_when_setpoints_stop() {
        let limits = panda().limits;
        let mut it = Interpolator::new(InterpolatorConfig::default(), &limits, &PANDA_Q_READY_RAD).unwrap();
        let mut out = [0.0; 7];
        let mut stream = vec![[0.0; 7]; 2];
        let mut target = [0.0; 7];
        for _ in 0..30 {
            for (i, t) in target.iter_mut().enumerate() {
                *t += 0.04 * if i % 2 == 0 { 1.0 } else { -1.0 };
            }
            it.set_setpoint(&target, None).unwrap();
            for _ in 0..17 {
                it.sample(&mut out);
                stream.push(out);
            }
        }
        assert!(out[0] > 0.5);
        let mut state = StreamState::Tracking;
        for _ in 0..3000 {
            state = it.sample(&mut out);
            stream.push(out);
        }
        assert_eq!(state, StreamState::Stopped);
        assert!(out.iter().all(|v| *v == 0.0));
        check_stream(&stream, &limits, 1e-3).unwrap();
    }

    #[test]
    fn huge_setpoints_are_shaped_inside_limits() {
        let limits = panda().limits;
        let mut it =
            Interpolator::new(InterpolatorConfig::default(), &limits, &[0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0]).unwrap();
        let mut out = [0.0; 7];
        let mut stream = vec![[0.0; 7]; 2];
        for n in 0..600 {
            let sign = if (n / 40) % 2 == 0 { 1.0 } else { -1.0 };
            let r = it.set_setpoint(&[sign * 100.0; 7], None).unwrap();
            assert!(r.clamped_joints > 0);
            for _ in 0..(1 + n % 23) {
                it.sample(&mut out);
                stream.push(out);
            }
        }
        check_stream(&stream, &limits, 1e-3).unwrap();
        // Position stays inside the limits (the stream brakes before them).
        let q = it.position_estimate();
        for i in 0..7 {
            assert!(q[i] >= limits.q_min_rad[i] && q[i] <= limits.q_max_rad[i], "joint {i} at {}", q[i]);
        }
    }

    /// The discrete brake from any state inside the limits: every difference inside the
    /// limits, exactly zero at the end, and no farther than the continuous stopping
    /// distance plus the guard's two samples of travel.
    #[test]
    fn brake_step_stops_inside_the_limits_within_the_stopping_distance() {
        let (amax, jmax, dt) = (18.0, 9000.0, 1e-3);
        for vi in -26..=26 {
            for ai in -10..=10 {
                let v = vi as f64 * 0.1;
                let a = ai as f64 * 0.1 * amax;
                let (mut y_prev, mut y) = (v - a * dt, v);
                let mut stream = vec![[y_prev; 7], [y; 7]];
                let (mut travel, mut n) = (0.0, 0);
                while y != 0.0 {
                    let next = brake_step(y, (y - y_prev) / dt, amax, jmax, dt);
                    (y_prev, y) = (y, next);
                    travel += y * dt;
                    stream.push([y; 7]);
                    n += 1;
                    assert!(n < 1000, "v={v} a={a}: no stop");
                }
                let mut limits = panda().limits;
                limits.qd_max_rad_s = [3.0; 7];
                limits.qdd_max_rad_s2 = [amax * (1.0 + 1e-9); 7];
                limits.qddd_max_rad_s3 = [jmax * (1.0 + 1e-9); 7];
                // The first difference comes from the test's own history: skip it.
                check_stream(&stream[1..], &limits, dt).unwrap_or_else(|e| panic!("v={v} a={a}: {e}"));
                let s = if v != 0.0 { v.signum() } else { a.signum() };
                let bound = stopping_distance(s * v, s * a, amax, jmax) + 2.0 * dt * v.abs();
                assert!(s * travel <= bound + 1e-12, "v={v} a={a}: {travel} > {bound}");
            }
        }
    }

    /// A case found under fault injection: joint 6 at −2.0 rad/s, then one setpoint whose measured position
    /// is 0.15 rad above the lower limit. A full brake needs about 0.11 rad: the stream's
    /// position stays inside the (margined) range.
    #[test]
    fn a_measured_position_near_a_limit_is_braked_at_the_full_limits() {
        let limits = panda().limits;
        let cfg = InterpolatorConfig::default();
        let mut q = PANDA_Q_READY_RAD;
        q[5] = 3.0;
        let mut it = Interpolator::new(cfg, &limits, &q).unwrap();
        let mut target = [0.0; 7];
        target[5] = -2.0;
        let mut out = [0.0; 7];
        let mut stream = vec![[0.0; 7]; 2];
        for _ in 0..40 {
            it.set_setpoint(&target, None).unwrap();
            for _ in 0..17 {
                it.sample(&mut out);
                stream.push(out);
            }
        }
        assert!((out[5] + 2.0).abs() < 1e-9, "joint 6 at {}", out[5]);
        let mut measured = *it.position_estimate();
        measured[5] = limits.q_min_rad[5] + 0.15;
        let mut lowest = f64::INFINITY;
        for n in 0..60 {
            it.set_setpoint(&target, if n == 0 { Some(&measured) } else { None }).unwrap();
            for _ in 0..17 {
                it.sample(&mut out);
                stream.push(out);
                lowest = lowest.min(it.position_estimate()[5]);
            }
        }
        check_stream(&stream, &limits, 1e-3).unwrap();
        assert!(lowest >= it.budget().q_min_rad[5] - 1e-12, "{lowest} below {}", it.budget().q_min_rad[5]);
        // At rest (up to what the braking interval at the margined limit still allows).
        assert!(out[5].abs() < 1e-6, "joint 6 still at {}", out[5]);
    }

    /// With no position margin, a stream at rest exactly at a limit, asked to go further,
    /// stays at the limit.
    #[test]
    fn a_stream_at_a_limit_without_margin_stays_inside() {
        let limits = panda().limits;
        let cfg = InterpolatorConfig { position_margin_rad: 0.0, ..Default::default() };
        for upper in [false, true] {
            let mut q = PANDA_Q_READY_RAD;
            q[0] = if upper { limits.q_max_rad[0] } else { limits.q_min_rad[0] };
            let mut it = Interpolator::new(cfg, &limits, &q).unwrap();
            let mut target = [0.0; 7];
            target[0] = if upper { 2.0 } else { -2.0 };
            let mut out = [0.0; 7];
            for n in 0..120 {
                it.set_setpoint(&target, if n % 7 == 0 { Some(&q) } else { None }).unwrap();
                for _ in 0..17 {
                    it.sample(&mut out);
                    let p = it.position_estimate()[0];
                    assert!(p >= limits.q_min_rad[0] && p <= limits.q_max_rad[0], "upper={upper}: {p}");
                }
            }
        }
    }

    #[test]
    fn rejects_non_finite_setpoints_and_keeps_state() {
        let limits = panda().limits;
        let mut it = Interpolator::new(InterpolatorConfig::default(), &limits, &PANDA_Q_READY_RAD).unwrap();
        let mut bad = [0.1; 7];
        bad[3] = f64::NAN;
        assert!(matches!(it.set_setpoint(&bad, None), Err(Error::NonFinite { index: 3, .. })));
        let mut out = [1.0; 7];
        it.sample(&mut out);
        assert!(out.iter().all(|v| *v == 0.0));
        assert!(InterpolatorConfig { rise_fraction: 1.5, ..Default::default() }.validate().is_err());
    }

    /// Periods whose shaping would take time proportional to a huge ratio are refused (1e4 s
    /// at 1 ms and at 1 ns samples); the bound itself is accepted.
    #[test]
    fn setpoint_period_is_at_most_max_samples_per_setpoint() {
        let cfg = |setpoint_period_s: f64, sample_period_s: f64| InterpolatorConfig {
            setpoint_period_s,
            sample_period_s,
            stale_after_s: 3.0 * setpoint_period_s,
            ..Default::default()
        };
        assert!(cfg(1e4, 1e-3).validate().is_err());
        assert!(cfg(1.0 / 60.0, 1e-9).validate().is_err());
        assert!(cfg(0.2, 1e-3).validate().is_ok());
        assert!(cfg(0.2 * (1.0 + 1e-12), 1e-3).validate().is_err());
    }

    /// A restart at any accepted velocity, up to each joint's full limit (above the margined one
    /// the segments cannot start): the stream brakes inside the full limits, takes setpoints
    /// again once at rest, and is still inside them through the setpoints that follow.
    #[test]
    fn restart_above_the_margined_velocity_brakes_inside_the_full_limits() {
        let limits = panda().limits;
        let q = [0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0];
        for fraction in [0.91, 0.95, 0.99, 1.0] {
            let mut it = Interpolator::new(InterpolatorConfig::default(), &limits, &q).unwrap();
            let held: [f64; 7] =
                core::array::from_fn(|i| if i % 2 == 0 { fraction } else { -fraction } * limits.qd_max_rad_s[i]);
            it.restart(&q, &held).unwrap();
            let mut stream = vec![held; 3];
            let mut out = [0.0; 7];
            for n in 0..60 {
                // The planner asks for a slow way back while the joints still brake.
                if n >= 10 {
                    it.set_setpoint(&held.map(|v| -0.2 * v), None).unwrap();
                }
                for _ in 0..17 {
                    it.sample(&mut out);
                    stream.push(out);
                }
            }
            check_stream(&stream, &limits, 1e-3).unwrap_or_else(|e| panic!("{fraction} x qd_max: {e}"));
            // Tracking again afterwards: the last setpoint reached.
            for i in 0..7 {
                assert!((out[i] + 0.2 * held[i]).abs() < 1e-9, "{fraction}: joint {i} at {}", out[i]);
            }
        }
    }

    /// The preview is what the stream then emits, to the last bit, ends at rest and changes nothing.
    #[test]
    fn preview_is_the_silent_future_and_changes_nothing() {
        let limits = panda().limits;
        let mut it = Interpolator::new(InterpolatorConfig::default(), &limits, &PANDA_Q_READY_RAD).unwrap();
        let mut out = [0.0; 7];
        it.set_setpoint(&[0.5, -0.4, 0.3, -0.2, 0.6, -0.5, 0.7], None).unwrap();
        for _ in 0..5 {
            it.sample(&mut out);
        }
        let before = it.clone();
        let mut future = vec![[0.0; 7]; 3000];
        let (n, state) = it.preview(future.iter_mut());
        assert_eq!(state, StreamState::Stopped);
        assert!(n > 60 && n < 3000, "{n} samples");
        assert_eq!(future[n - 1], [0.0; 7]);
        assert!(future[n - 2].iter().any(|v| *v != 0.0));
        assert_eq!(it.output(), before.output());
        for (k, expected) in future[..n].iter().enumerate() {
            let state = it.sample(&mut out);
            assert_eq!(state == StreamState::Stopped, k + 1 == n, "sample {k}: {state:?}");
            assert_eq!(&out, expected, "sample {k}");
        }
        // A buffer too short: filled, still ramping down.
        it.set_setpoint(&[0.5; 7], None).unwrap();
        let (n, state) = it.preview(future[..10].iter_mut());
        assert_eq!((n, state), (10, StreamState::Tracking));
    }

    #[test]
    fn restart_continues_from_a_moving_robot_inside_the_limits() {
        // A robot still moving at 90 % of each joint's velocity limit (a held command): the
        // stream restarted there, ramping down, then a setpoint of the opposite sign, then a
        // stop. The finite differences from the held velocity on are inside the limits.
        let limits = panda().limits;
        let mut it =
            Interpolator::new(InterpolatorConfig::default(), &limits, &[0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0]).unwrap();
        let held: [f64; 7] = core::array::from_fn(|i| if i % 2 == 0 { 0.9 } else { -0.9 } * limits.qd_max_rad_s[i]);
        let q = [0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0];
        it.restart(&q, &held).unwrap();
        assert_eq!(it.output(), &held);
        let mut stream = vec![held; 3];
        let mut out = [0.0; 7];
        for _ in 0..40 {
            it.sample(&mut out);
            stream.push(out);
        }
        // Still moving: it ramps, it does not jump to zero.
        assert!(out[0] > 0.5 * held[0], "joint 0 at {} after 40 ms", out[0]);
        it.set_setpoint(&held.map(|v| -0.5 * v), None).unwrap();
        for _ in 0..200 {
            it.sample(&mut out);
            stream.push(out);
        }
        it.request_stop();
        let mut state = StreamState::Tracking;
        for _ in 0..3000 {
            state = it.sample(&mut out);
            stream.push(out);
        }
        assert_eq!(state, StreamState::Stopped);
        check_stream(&stream, &limits, 1e-3).unwrap();
        // Refusals change nothing.
        let before = *it.output();
        assert!(matches!(
            it.restart(&q, &[10.0; 7]),
            Err(Error::OutsideRange { what: "qd_rad_s", index: Some(0), .. })
        ));
        let mut nan = q;
        nan[2] = f64::NAN;
        assert!(matches!(it.restart(&nan, &[0.0; 7]), Err(Error::NonFinite { what: "q_rad", index: 2 })));
        assert_eq!(it.output(), &before);
    }
}
