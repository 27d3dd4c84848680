//! The 1 kHz stream handle (`rg_interpolator`), owned by the real-time loop: setpoints in,
//! samples out, allocation-free.

use core::ffi::c_char;

use super::{
    ByDof, Fail, LastError, ModelAny, by_dof, config_or_default, dof_out, expect_len, fixed, fixed_opt, free_handle,
    guarded, impl_handle, last_error_of, model_for_new, on_handle, put_handle, rg_config, rg_model, rg_status,
    rg_stream_state, with_handle,
};
use reactive_grasp::error::Error;
use reactive_grasp::interpolation::Interpolator;

/// The 1 kHz micro-interpolator; owned by the real-time loop.
pub struct rg_interpolator {
    inner: ByDof<Interpolator<6>, Interpolator<7>>,
    error: LastError,
    poisoned: bool,
}

impl rg_interpolator {
    fn dof(&self) -> usize {
        self.inner.dof()
    }
}

impl_handle!(rg_interpolator);

/// A stream at rest at `q_rad[0..n]` (each within its joint's range ± 0.1 rad) for `model`'s
/// limits, with the stream parameters of `config` (NULL: defaults; validated as
/// `rg_config_validate` does, so at most 200 samples per setpoint).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_interpolator_new(
    model: *const rg_model,
    config: *const rg_config,
    q_rad: *const f64,
    n: usize,
    out: *mut *mut rg_interpolator,
) -> rg_status {
    guarded(|| {
        let m = model_for_new(model, out)?;
        expect_len(n, m.dof(), "q_rad")?;
        let q = slice_in!(q_rad, n, "q_rad");
        let cfg = config_or_default(config)?;
        let inner = match &m.inner {
            ModelAny::D6(r, _) => ByDof::D6(Interpolator::new(cfg.stream, &r.limits, &fixed::<6>(q, "q_rad")?)?),
            ModelAny::D7(r, _) => ByDof::D7(Interpolator::new(cfg.stream, &r.limits, &fixed::<7>(q, "q_rad")?)?),
        };
        put_handle(rg_interpolator { inner, error: LastError::new(), poisoned: false }, out);
        Ok(())
    })
}

/// Frees an interpolator (NULL: nothing).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_interpolator_free(interpolator: *mut rg_interpolator) {
    free_handle(interpolator)
}

/// The message of the last failed call on this interpolator.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_interpolator_last_error(interpolator: *const rg_interpolator) -> *const c_char {
    last_error_of(interpolator, c"interpolator is NULL")
}

/// A new setpoint `qd_rad_s[0..n]` from the planner, taking effect from the next sample (any
/// finite value: the stream clamps it to what the limits allow); `q_measured_rad` (NULL allowed,
/// else `n_q` = DoF, each within its joint's range ± 0.1 rad) resynchronises the position estimate
/// used to brake before position limits. Allocation-free.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_interpolator_set_setpoint(
    interpolator: *mut rg_interpolator,
    qd_rad_s: *const f64,
    n: usize,
    q_measured_rad: *const f64,
    n_q: usize,
) -> rg_status {
    fn run<const N: usize>(it: &mut Interpolator<N>, qd: &[f64], q: Option<&[f64]>) -> Result<(), Fail> {
        let qd: [f64; N] = fixed(qd, "qd_rad_s")?;
        it.set_setpoint(&qd, fixed_opt::<N>(q, "q_measured_rad")?.as_ref())?;
        Ok(())
    }
    with_handle(interpolator, |i| {
        let (qd, q) = joints_in!(i.dof(), (qd_rad_s, n, "qd_rad_s"), optional(q_measured_rad, n_q, "q_measured_rad"));
        by_dof!(i.inner, it => run(it, qd, q))
    })
}

/// Emits the next 1 kHz sample into `qd_rad_s[0..n]` and, if non-NULL, the stream state.
/// Real-time safe: no allocation, lock, log or callback.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_interpolator_sample(
    interpolator: *mut rg_interpolator,
    qd_rad_s: *mut f64,
    n: usize,
    state: *mut rg_stream_state,
) -> rg_status {
    fn run<const N: usize>(it: &mut Interpolator<N>, out: &mut [f64]) -> Result<rg_stream_state, Fail> {
        if out.len() != N {
            return Err(Error::WrongLength { what: "qd_rad_s", expected: N, got: out.len() }.into());
        }
        let mut y = [0.0; N];
        let s = it.sample(&mut y);
        out.copy_from_slice(&y);
        Ok(s.into())
    }
    with_handle(interpolator, |i| {
        expect_len(n, i.dof(), "qd_rad_s")?;
        let out = slice_out!(qd_rad_s, n, "qd_rad_s");
        let s = by_dof!(i.inner, it => run(it, out)?);
        if let Some(st) = unsafe { state.as_mut() } {
            *st = s;
        }
        Ok(())
    })
}

/// Number of joints of the stream.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_interpolator_dof(interpolator: *mut rg_interpolator, dof: *mut usize) -> rg_status {
    dof_out(interpolator, dof, rg_interpolator::dof)
}

/// Ramp down to zero now (smoothly, inside the limits), until the next setpoint.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_interpolator_request_stop(interpolator: *mut rg_interpolator) -> rg_status {
    on_handle!(interpolator, it => it.request_stop())
}

/// Restarts the stream at `q_rad[0..n_q]` (each within its joint's range ± 0.1 rad) with the
/// joints moving at `qd_rad_s[0..n_qd]` (a controller taking over a moving robot): it continues
/// from that velocity and ramps down inside the limits until the next setpoint. Any velocity up
/// to the joint's full limit is accepted and braked inside the full limits: above `limit_margin`
/// × the limit the joint brakes to rest at the margined acceleration and jerk first, and takes
/// setpoints again once at rest. A velocity beyond a joint's limit is `RG_ERR_OUT_OF_RANGE`; on
/// error nothing changes. Allocation-free.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_interpolator_restart(
    interpolator: *mut rg_interpolator,
    q_rad: *const f64,
    n_q: usize,
    qd_rad_s: *const f64,
    n_qd: usize,
) -> rg_status {
    fn run<const N: usize>(it: &mut Interpolator<N>, q: &[f64], qd: &[f64]) -> Result<(), Fail> {
        it.restart(&fixed::<N>(q, "q_rad")?, &fixed::<N>(qd, "qd_rad_s")?)?;
        Ok(())
    }
    with_handle(interpolator, |i| {
        expect_len(n_q, i.dof(), "q_rad")?;
        expect_len(n_qd, i.dof(), "qd_rad_s")?;
        let q = slice_in!(q_rad, n_q, "q_rad");
        let qd = slice_in!(qd_rad_s, n_qd, "qd_rad_s");
        by_dof!(i.inner, it => run(it, q, qd))
    })
}

/// The stream's future if no setpoint, stop or restart comes, without changing the stream: the
/// samples `rg_interpolator_sample` would emit, sample k in `qd_rad_s[k·dof .. (k+1)·dof]`, until
/// the stream is stopped (its last sample, all zeros, included) or `capacity` samples are
/// written. Writes the count to `*n_samples` and, if `state` is non-NULL, the stream state after
/// the last one (`RG_STREAM_STOPPED` unless `capacity` was too small). For a consumer that
/// executes timestamped samples ahead of time: what it holds always ends at rest inside the
/// limits. `capacity · dof` doubles beyond the address space is `RG_ERR_OUT_OF_RANGE`.
/// Allocation-free, O(capacity); no lock, log or callback.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_interpolator_preview(
    interpolator: *mut rg_interpolator,
    qd_rad_s: *mut f64,
    capacity: usize,
    n_samples: *mut usize,
    state: *mut rg_stream_state,
) -> rg_status {
    fn run<const N: usize>(it: &Interpolator<N>, buf: &mut [f64]) -> (usize, rg_stream_state) {
        // `buf` holds whole samples (its length is capacity · N): every chunk converts.
        let (n, s) = it.preview(buf.chunks_exact_mut(N).filter_map(|c| <&mut [f64; N]>::try_from(c).ok()));
        (n, s.into())
    }
    with_handle(interpolator, |i| {
        let count = ref_out!(n_samples, "n_samples");
        let len = capacity.checked_mul(i.dof()).ok_or(Error::OutOfRange {
            what: "capacity (samples of dof doubles: capacity × dof overflows size_t)",
            value: capacity as f64,
        })?;
        let buf = slice_out!(qd_rad_s, len, "qd_rad_s");
        let (n, s) = by_dof!(i.inner, it => run(it, buf));
        *count = n;
        if let Some(st) = unsafe { state.as_mut() } {
            *st = s;
        }
        Ok(())
    })
}

/// The joint position implied by the emitted stream (`q_rad[0..n]`).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rg_interpolator_position_estimate(
    interpolator: *mut rg_interpolator,
    q_rad: *mut f64,
    n: usize,
) -> rg_status {
    with_handle(interpolator, |i| {
        expect_len(n, i.dof(), "q_rad")?;
        let out = slice_out!(q_rad, n, "q_rad");
        let est: &[f64] = by_dof!(i.inner, it => it.position_estimate().as_slice());
        if est.len() != n {
            return Err(Error::WrongLength { what: "q_rad", expected: est.len(), got: n }.into());
        }
        out.copy_from_slice(est);
        Ok(())
    })
}
