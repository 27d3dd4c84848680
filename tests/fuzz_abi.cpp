// The project's fuzz harness of the C ABI: every function of reactive_grasp.h called
// with hostile arguments drawn by a deterministic PRNG (splitmix64, fixed seed): NULL for each
// pointer in turn, wrong lengths (0, off by one, SIZE_MAX, sizes whose byte count wraps), NaN,
// ±Inf, denormals, ±1e300, ±1e308, DBL_MAX, out-of-range enums and parameters, several threads
// each on its own handles. After every call it checks the header's contract:
//   - the status is a declared rg_status, never RG_ERR_PANIC / RG_ERR_POISONED (no panic);
//   - a NULL required pointer gives RG_ERR_NULL_POINTER;
//   - RG_OK: every output is finite (the planner output's documented +inf "none" aside);
//   - a failure writes nothing: outputs are canary-filled before and compared byte for byte
//     after (RG_ERR_BUFFER_TOO_SMALL writes only the size needed), and a message is set;
//   - restarts at 0.5-1 x every joint's velocity limit stay inside the model's full velocity,
//     acceleration and jerk limits; a model built from hostile joint descriptions, if accepted,
//     gives a finite restarted stream and finite planner cycles; a preview is finite, within its
//     capacity, and leaves the stream as it was;
//   - recovery: after every call a normal cycle on the same handles (controller update,
//     interpolator setpoint + sample, forward kinematics) gives RG_OK and finite outputs;
//   - nothing on stdout / stderr from the library.
// Built and run by ctest in build/ and under ASan + UBSan in build-sanitize/ (scripts/test.sh).
//
//   rg_fuzz_abi [--seed N] [--iterations N per thread] [--threads N]
#include <algorithm>
#include <atomic>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "reactive_grasp.h"

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kMaxSize = std::numeric_limits<std::size_t>::max();
constexpr unsigned char kCanary = 0xA5;

std::atomic<unsigned long long> g_failures{0};
std::atomic<unsigned long long> g_calls{0};

/// splitmix64: deterministic, seedable, independent per thread.
struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53; }
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
};

/// A plausible value in [lo, hi] most of the time, else one of the hostile ones.
double hostile(Rng& r, double lo, double hi) {
  static const double special[] = {std::nan(""), kInf,    -kInf,    4.9e-324, -1e-310, 1e300, -1e300, 1e308,
                                   -1e308,       DBL_MAX, -DBL_MAX, 0.0,      -0.0,    1e20,  -1e20};
  if (r.chance(0.7)) return r.uniform(lo, hi);
  return special[r.below(sizeof special / sizeof special[0])];
}

/// The right length most of the time, else a wrong one (incl. sizes whose byte count wraps).
std::size_t hostile_len(Rng& r, std::size_t right) {
  const std::size_t wrong[] = {0,
                               right - 1,
                               right + 1,
                               kMaxSize,
                               kMaxSize / 3 + 1,
                               kMaxSize / 8 + 1,
                               kMaxSize / 24 + 1,
                               kMaxSize / 48 + 1,
                               r.below(64)};
  if (r.chance(0.7)) return right;
  return wrong[r.below(sizeof wrong / sizeof wrong[0])];
}

void fail(const char* fn, const std::string& what) {
  if (g_failures.fetch_add(1) < 20) std::fprintf(stdout, "FAIL %s: %s\n", fn, what.c_str());
}

bool known_status(rg_status s) { return s >= RG_OK && s <= RG_ERR_UNKNOWN_PARAMETER; }

/// An output buffer filled with a canary; `untouched()` says whether a failed call left it so.
struct Out {
  std::vector<double> v;
  // An empty buffer's data() may be NULL, which memset must not get even for 0 bytes.
  explicit Out(std::size_t n) : v(n) {
    if (n > 0) std::memset(v.data(), kCanary, n * sizeof(double));
  }
  bool untouched() const {
    for (double d : v) {
      unsigned char b[sizeof d];
      std::memcpy(b, &d, sizeof d);
      for (unsigned char c : b)
        if (c != kCanary) return false;
    }
    return true;
  }
  bool finite(std::size_t n) const {
    for (std::size_t i = 0; i < n && i < v.size(); ++i)
      if (!std::isfinite(v[i])) return false;
    return true;
  }
  double* ptr(Rng& r) { return r.chance(0.1) ? nullptr : v.data(); }
};

template <class T>
void fill_canary(T& t) {
  std::memset(static_cast<void*>(&t), kCanary, sizeof t);
}
template <class T>
bool is_canary(const T& t) {
  T c;
  fill_canary(c);
  return std::memcmp(static_cast<const void*>(&t), static_cast<const void*>(&c), sizeof t) == 0;
}

/// The common checks of one call: a declared status, no panic, a NULL required pointer ->
/// RG_ERR_NULL_POINTER (or, when another argument is bad too, `other_bad`, any failure: the
/// header orders no checks), a message on failure. Returns whether the call succeeded.
bool check(const char* fn, rg_status s, bool any_required_null, const char* message, bool other_bad = false) {
  g_calls.fetch_add(1, std::memory_order_relaxed);
  if (!known_status(s)) fail(fn, "undeclared status " + std::to_string(s));
  if (s == RG_ERR_PANIC || s == RG_ERR_POISONED) fail(fn, std::string("panicked: ") + (message ? message : ""));
  if (any_required_null && !other_bad && s != RG_ERR_NULL_POINTER)
    fail(fn, "a NULL required pointer gave " + std::string(rg_status_str(s)));
  if (any_required_null && other_bad && s == RG_OK) fail(fn, "a NULL required pointer gave RG_OK");
  if (s != RG_OK && message == nullptr) fail(fn, "failed without a message");
  return s == RG_OK;
}

bool planner_output_finite(const rg_planner_output& o) {
  const auto fin = [](const double* p, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(p[i])) return false;
    return true;
  };
  const auto fin_or_inf = [](double v) { return std::isfinite(v) || v == kInf; };
  return fin(o.qd_setpoint_rad_s, o.dof) && fin(o.base_T_tool_position_m, 3) && fin(o.base_T_tool_quat_xyzw, 4) &&
         std::isfinite(o.alpha_m_s) && std::isfinite(o.velocity_scale) && fin_or_inf(o.distance_to_target_m) &&
         fin_or_inf(o.distance_to_blocked_m) && fin_or_inf(o.min_clearance_m) && std::isfinite(o.manipulability) &&
         std::isfinite(o.damping);
}

// Clearance callbacks, hostile and not.
int32_t clear_all(void*, const double*, std::size_t n, double* c) {
  for (std::size_t i = 0; i < n; ++i) c[i] = 1.0;
  return 0;
}
int32_t clear_fails(void*, const double*, std::size_t, double*) { return -1; }
int32_t clear_nan(void*, const double*, std::size_t n, double* c) {
  for (std::size_t i = 0; i < n; ++i) c[i] = std::nan("");
  return 0;
}
int32_t clear_blocked(void* user, const double*, std::size_t n, double* c) {
  const double v = *static_cast<const double*>(user);
  for (std::size_t i = 0; i < n; ++i) c[i] = v;
  return 0;
}

/// A stream restarted at `qd` (a robot moving steadily at it), sampled `n` times: every sample
/// finite, and inside the model's full velocity, acceleration and jerk limits (finite differences
/// over the sample period, as the robot checks them) from the restart's velocity on.
void restart_stays_inside(rg_interpolator* itp, const rg_joint_limits& l, const double* qd, int n) {
  const double dt = 1e-3;  // the default rg_config's sample_period_s
  double y[3][7];
  for (int k = 0; k < 7; ++k) y[0][k] = y[1][k] = qd[k];
  for (int s = 0; s < n; ++s) {
    if (rg_interpolator_sample(itp, y[2], 7, nullptr) != RG_OK) {
      fail("rg_interpolator_restart", std::string("sample: ") + rg_interpolator_last_error(itp));
      return;
    }
    for (std::size_t k = 0; k < l.dof; ++k) {
      const double v = y[2][k], a = (y[2][k] - y[1][k]) / dt, j = (y[2][k] - 2 * y[1][k] + y[0][k]) / (dt * dt);
      const double slack = 1.0 + 1e-9;
      if (!std::isfinite(v) || std::fabs(v) > l.qd_max_rad_s[k] * slack || std::fabs(a) > l.qdd_max_rad_s2[k] * slack ||
          std::fabs(j) > l.qddd_max_rad_s3[k] * slack) {
        fail("rg_interpolator_restart", "sample " + std::to_string(s) + " joint " + std::to_string(k) + ": v " +
                                            std::to_string(v) + " a " + std::to_string(a) + " j " + std::to_string(j) +
                                            " beyond the limits");
        return;
      }
    }
    std::memcpy(y[0], y[1], sizeof y[0]);
    std::memcpy(y[1], y[2], sizeof y[1]);
  }
}

/// A model that rg_model_new_from_joints accepted: a stream restarted at up to its velocity limits
/// and a few planner cycles give finite outputs (a limit near DBL_MAX once gave NaN with RG_OK).
void accepted_model_is_finite(rg_model* m) {
  rg_joint_limits l;
  std::size_t dof = 0;
  if (rg_model_limits(m, &l) != RG_OK || rg_model_dof(m, &dof) != RG_OK) {
    fail("rg_model_new_from_joints", "an accepted model has no limits");
    return;
  }
  double q[7] = {0}, qd[7] = {0};
  for (std::size_t k = 0; k < dof; ++k) {
    const bool bounded = std::isfinite(l.q_min_rad[k]) && std::isfinite(l.q_max_rad[k]);
    q[k] = bounded ? 0.5 * l.q_min_rad[k] + 0.5 * l.q_max_rad[k] : 0.0;
    qd[k] = (k % 2 == 0 ? 0.5 : -1.0) * l.qd_max_rad_s[k];
  }
  rg_interpolator* i = nullptr;
  if (rg_interpolator_new(m, nullptr, q, dof, &i) == RG_OK) {
    if (rg_interpolator_restart(i, q, dof, qd, dof) != RG_OK) fail("rg_model_new_from_joints", "restart refused");
    double y[7];
    for (int s = 0; s < 50; ++s) {
      if (rg_interpolator_sample(i, y, dof, nullptr) != RG_OK) break;
      for (std::size_t k = 0; k < dof; ++k)
        if (!std::isfinite(y[k])) {
          fail("rg_model_new_from_joints", "an accepted model's restarted stream is not finite");
          s = 50;
          break;
        }
    }
    rg_interpolator_free(i);
  }
  rg_controller* c = nullptr;
  if (rg_controller_new(m, nullptr, &c) == RG_OK) {
    const double down[4] = {1.0, 0.0, 0.0, 0.0}, goal[3] = {0.5, 0.1, 0.3};
    rg_controller_set_target(c, 0.0, 0, goal, down);
    for (int k = 1; k <= 3; ++k) {
      rg_planner_output o;
      if (rg_controller_update(c, k / 60.0, q, dof, qd, dof, &o) == RG_OK && !planner_output_finite(o))
        fail("rg_model_new_from_joints", "an accepted model's planner output is not finite");
    }
    rg_controller_free(c);
  }
}

/// One thread: its own model, controller and interpolator, `iterations` hostile calls.
void run(std::uint64_t seed, long iterations) {
  Rng r{seed};
  rg_model* model = nullptr;
  rg_model_new_panda(&model);
  rg_controller* ctl = nullptr;
  rg_controller_new(model, nullptr, &ctl);
  double q_ready[7];
  rg_panda_q_ready(q_ready, 7);
  rg_interpolator* itp = nullptr;
  rg_interpolator_new(model, nullptr, q_ready, 7, &itp);
  if (!model || !ctl || !itp) {
    fail("setup", "cannot create the handles");
    return;
  }
  const std::size_t n_params = rg_config_param_count();
  double t_clock = 0.0;      // the normal cycles' clock: after every accepted time
  std::size_t n_frames = 1;  // the frames registered on `ctl` (ids below it), the base frame first
  double blocked_clearance = 0.01;
  const double down[4] = {1.0, 0.0, 0.0, 0.0};
  const double goal[3] = {0.5, 0.1, 0.3};
  rg_controller_set_target(ctl, 0.0, 0, goal, down);

  const auto hostile_config = [&](rg_config& cfg) {
    rg_config_init(&cfg);
    for (int k = 0; k < 3; ++k) {
      if (!r.chance(0.4)) continue;
      rg_param_info info;
      rg_config_param_info(r.below(n_params), &info);
      rg_config_set_param(&cfg, info.name, hostile(r, info.min_value, std::fmin(info.max_value, 1e3)));
    }
    if (r.chance(0.05)) cfg.struct_size = r.below(2000);
    // A boolean field's byte as C may leave it (memset, uninitialised, another language's true):
    // the library must refuse anything but 0 and 1 (checked by case 12's expectation below).
    if (r.chance(0.1)) {
      rg_param_info info;
      rg_config_param_info(r.below(n_params), &info);
      if (info.kind == RG_PARAM_BOOL)
        reinterpret_cast<uint8_t*>(&cfg)[info.offset] = static_cast<uint8_t>(r.below(256));
    }
  };
  // Whether every boolean byte of `cfg` is 0 or 1 (the only ones the library may accept).
  const auto booleans_valid = [&](const rg_config& cfg) {
    for (std::size_t k = 0; k < n_params; ++k) {
      rg_param_info info;
      rg_config_param_info(k, &info);
      if (info.kind == RG_PARAM_BOOL && reinterpret_cast<const uint8_t*>(&cfg)[info.offset] > 1) return false;
    }
    return true;
  };
  const auto hostile_vec = [&](double* v, std::size_t n, double lo, double hi) {
    for (std::size_t i = 0; i < n; ++i) v[i] = hostile(r, lo, hi);
  };
  const auto hostile_quat = [&](double* q) {
    if (r.chance(0.5)) {
      std::memcpy(q, down, sizeof down);
      if (r.chance(0.3)) q[r.below(4)] = hostile(r, -1.0, 1.0);
    } else {
      hostile_vec(q, 4, -1.0, 1.0);
    }
  };

  for (long it = 0; it < iterations; ++it) {
    const int fn = static_cast<int>(r.below(38));
    switch (fn) {
      case 0: {  // rg_controller_update
        double q[7], qd[7];
        std::memcpy(q, q_ready, sizeof q);
        for (int i = 0; i < 7; ++i) {
          if (r.chance(0.15)) q[i] = hostile(r, -3.0, 3.0);
          qd[i] = r.chance(0.2) ? hostile(r, -3.0, 3.0) : 0.0;
        }
        const double t = r.chance(0.8) ? t_clock + 1.0 / 60.0 : hostile(r, -10.0, 1e4);
        const bool null_c = r.chance(0.05), null_q = r.chance(0.05), null_out = r.chance(0.05);
        rg_planner_output o;
        fill_canary(o);
        const std::size_t nq = hostile_len(r, 7), nqd = hostile_len(r, 7);
        const bool with_qd = r.chance(0.5);
        const rg_status s = rg_controller_update(null_c ? nullptr : ctl, t, null_q ? nullptr : q, nq,
                                                 with_qd ? qd : nullptr, nqd, null_out ? nullptr : &o);
        if (check("rg_controller_update", s, null_c || null_q || null_out, rg_controller_last_error(ctl),
                  nq != 7 || (with_qd && nqd != 7))) {
          if (!planner_output_finite(o)) fail("rg_controller_update", "RG_OK with a non-finite output");
          t_clock = std::fmax(t_clock, t);
        } else if (!is_canary(o)) {
          fail("rg_controller_update", "a failed call wrote its output");
        }
        break;
      }
      case 1: {  // rg_controller_set_target
        double p[3], quat[4];
        std::memcpy(p, goal, sizeof p);
        if (r.chance(0.3)) hostile_vec(p, 3, -1.0, 1.0);
        hostile_quat(quat);
        const bool null_c = r.chance(0.05), null_p = r.chance(0.05), null_q = r.chance(0.05);
        const double stamp = r.chance(0.7) ? t_clock : hostile(r, -10.0, 1e4);
        const std::size_t frame = r.chance(0.8) ? 0 : hostile_len(r, 1);
        const rg_status s = rg_controller_set_target(null_c ? nullptr : ctl, stamp, frame, null_p ? nullptr : p,
                                                     null_q ? nullptr : quat);
        check("rg_controller_set_target", s, null_c || null_p || null_q, rg_controller_last_error(ctl));
        break;
      }
      case 2: {  // rg_controller_add_frame (bounded: a few frames per thread)
        if (it % 500 != 0) break;
        double p[3], quat[4];
        hostile_vec(p, 3, -2.0, 2.0);
        hostile_quat(quat);
        std::size_t id;
        fill_canary(id);
        const bool null_n = r.chance(0.1), null_p = r.chance(0.1), null_id = r.chance(0.1);
        const std::string name = "f" + std::to_string(it);
        const rg_status s = rg_controller_add_frame(ctl, null_n ? nullptr : name.c_str(), null_p ? nullptr : p, quat,
                                                    null_id ? nullptr : &id);
        if (check("rg_controller_add_frame", s, null_n || null_p || null_id, rg_controller_last_error(ctl)))
          n_frames = std::max(n_frames, id + 1);
        else if (!is_canary(id))
          fail("rg_controller_add_frame", "a failed call wrote the id");
        break;
      }
      case 3: {  // rg_controller_frame_id
        std::size_t id;
        fill_canary(id);
        const bool null_id = r.chance(0.1);
        const char* name = r.chance(0.5) ? "base" : (r.chance(0.5) ? "nope" : "\xff\xfe");
        const bool null_n = r.chance(0.1);
        const rg_status s = rg_controller_frame_id(ctl, null_n ? nullptr : name, null_id ? nullptr : &id);
        if (!check("rg_controller_frame_id", s, null_id || null_n, rg_controller_last_error(ctl), name[0] == '\xff') &&
            !is_canary(id))
          fail("rg_controller_frame_id", "a failed call wrote the id");
        break;
      }
      case 4: {  // rg_controller_set_base_frame_name
        const bool null_n = r.chance(0.2);
        const rg_status s =
            rg_controller_set_base_frame_name(ctl, null_n ? nullptr : (r.chance(0.8) ? "panda_link0" : "\xc3\x28"));
        check("rg_controller_set_base_frame_name", s, null_n, rg_controller_last_error(ctl));
        break;
      }
      case 5: {
        const bool null_c = r.chance(0.1);
        check("rg_controller_clear_target", rg_controller_clear_target(null_c ? nullptr : ctl), null_c,
              rg_controller_last_error(ctl));
        rg_controller_set_target(ctl, t_clock, 0, goal, down);
        break;
      }
      case 6: {
        const rg_status s = rg_controller_set_speed_scale(ctl, hostile(r, 0.0, 1.0));
        check("rg_controller_set_speed_scale", s, false, rg_controller_last_error(ctl));
        break;
      }
      case 7:
        check("rg_controller_request_stop", rg_controller_request_stop(ctl), false, rg_controller_last_error(ctl));
        break;
      case 8: check("rg_controller_resume", rg_controller_resume(ctl), false, rg_controller_last_error(ctl)); break;
      case 9: {
        rg_clearance_fn fns[] = {nullptr, clear_all, clear_fails, clear_nan, clear_blocked};
        blocked_clearance = hostile(r, 0.0, 0.3);
        const rg_status s = rg_controller_set_clearance_callback(ctl, fns[r.below(5)], &blocked_clearance);
        check("rg_controller_set_clearance_callback", s, false, rg_controller_last_error(ctl));
        break;
      }
      case 10:
      case 11: {  // rg_controller_path_plus / _minus
        const std::size_t cap = r.chance(0.5) ? r.below(300) : hostile_len(r, 100);
        Out buf(3 * 300);
        std::size_t n;
        fill_canary(n);
        const bool null_b = r.chance(0.1), null_n = r.chance(0.1);
        // A buffer shorter than `cap` claims is the caller's bug, not the library's: only pass
        // the lying capacities that no buffer can have (they must be refused before any write).
        const std::size_t claimed = cap <= 300 ? cap : (cap > kMaxSize / 3 ? cap : 300);
        const rg_status s =
            fn == 10 ? rg_controller_path_plus(ctl, null_b ? nullptr : buf.v.data(), claimed, null_n ? nullptr : &n)
                     : rg_controller_path_minus(ctl, null_b ? nullptr : buf.v.data(), claimed, null_n ? nullptr : &n);
        const char* name = fn == 10 ? "rg_controller_path_plus" : "rg_controller_path_minus";
        // (NULL, capacity) is a size query when the path is empty: RG_OK with 0 points.
        const bool ok = check(name, s, null_n, rg_controller_last_error(ctl), null_b);
        if (ok && null_b && n != 0) fail(name, "RG_OK with points copied to NULL");
        if (ok && !null_b && !buf.finite(3 * n)) fail(name, "RG_OK with non-finite points");
        if (!ok && s != RG_ERR_BUFFER_TOO_SMALL && (!buf.untouched() || !is_canary(n)))
          fail(name, "a failed call wrote its output");
        if (s == RG_ERR_BUFFER_TOO_SMALL && !buf.untouched()) fail(name, "BUFFER_TOO_SMALL wrote points");
        break;
      }
      case 12: {  // rg_controller_set_config / get_config / rg_config_validate
        rg_config cfg;
        hostile_config(cfg);
        const bool null_v = r.chance(0.05);
        const rg_status v = rg_config_validate(null_v ? nullptr : &cfg);
        check("rg_config_validate", v, false, rg_last_error());
        if (!null_v && v == RG_OK && cfg.struct_size == sizeof cfg && !booleans_valid(cfg))
          fail("rg_config_validate", "a boolean byte other than 0 or 1 gave RG_OK");
        const bool null_cfg = r.chance(0.05);
        check("rg_controller_set_config", rg_controller_set_config(ctl, null_cfg ? nullptr : &cfg), null_cfg,
              rg_controller_last_error(ctl));
        rg_config got;
        fill_canary(got);
        if (!check("rg_controller_get_config", rg_controller_get_config(ctl, &got), false,
                   rg_controller_last_error(ctl)))
          fail("rg_controller_get_config", "failed on a good handle");
        break;
      }
      case 13: {  // rg_controller_new / free with a hostile model or config
        rg_config cfg;
        hostile_config(cfg);
        rg_controller* c2;
        fill_canary(c2);
        const bool null_m = r.chance(0.1), null_out = r.chance(0.1);
        const bool with_cfg = !r.chance(0.2);
        const rg_status s =
            rg_controller_new(null_m ? nullptr : model, with_cfg ? &cfg : nullptr, null_out ? nullptr : &c2);
        if (check("rg_controller_new", s, null_m || null_out, rg_last_error(),
                  !with_cfg ? false : rg_config_validate(&cfg) != RG_OK))
          rg_controller_free(c2);
        else if (!is_canary(c2))
          fail("rg_controller_new", "a failed call wrote the handle");
        break;
      }
      case 14: {  // rg_controller_dof / rg_interpolator_dof / rg_model_dof
        std::size_t d;
        fill_canary(d);
        const int which = static_cast<int>(r.below(3));
        const bool null_h = r.chance(0.2), null_d = r.chance(0.2);
        const rg_status s = which == 0   ? rg_controller_dof(null_h ? nullptr : ctl, null_d ? nullptr : &d)
                            : which == 1 ? rg_interpolator_dof(null_h ? nullptr : itp, null_d ? nullptr : &d)
                                         : rg_model_dof(null_h ? nullptr : model, null_d ? nullptr : &d);
        if (check("rg_*_dof", s, null_h || null_d, "") && d != 7) fail("rg_*_dof", "not 7");
        break;
      }
      case 15: {  // rg_interpolator_set_setpoint
        double qd[7], qm[7];
        hostile_vec(qd, 7, -2.0, 2.0);
        std::memcpy(qm, q_ready, sizeof qm);
        if (r.chance(0.2)) qm[r.below(7)] = hostile(r, -3.0, 3.0);
        const bool null_i = r.chance(0.05), null_qd = r.chance(0.05);
        const std::size_t n = hostile_len(r, 7), nm = hostile_len(r, 7);
        const bool with_qm = r.chance(0.5);
        const rg_status s =
            rg_interpolator_set_setpoint(null_i ? nullptr : itp, null_qd ? nullptr : qd, n, with_qm ? qm : nullptr, nm);
        check("rg_interpolator_set_setpoint", s, null_i || null_qd, rg_interpolator_last_error(itp),
              n != 7 || (with_qm && nm != 7));
        break;
      }
      case 16: {  // rg_interpolator_sample
        Out qd(7);
        rg_stream_state st;
        fill_canary(st);
        const bool null_i = r.chance(0.05), null_qd = r.chance(0.05);
        const std::size_t n = hostile_len(r, 7);
        const rg_status s = rg_interpolator_sample(null_i ? nullptr : itp, null_qd ? nullptr : qd.v.data(), n,
                                                   r.chance(0.5) ? &st : nullptr);
        if (check("rg_interpolator_sample", s, null_i || null_qd, rg_interpolator_last_error(itp), n != 7)) {
          if (!qd.finite(7)) fail("rg_interpolator_sample", "RG_OK with a non-finite sample");
        } else if (!qd.untouched() || !is_canary(st)) {
          fail("rg_interpolator_sample", "a failed call wrote its output");
        }
        break;
      }
      case 17: {
        const bool null_i = r.chance(0.1);
        check("rg_interpolator_request_stop", rg_interpolator_request_stop(null_i ? nullptr : itp), null_i,
              rg_interpolator_last_error(itp));
        break;
      }
      case 18: {  // rg_interpolator_restart
        double q[7], qd[7];
        std::memcpy(q, q_ready, sizeof q);
        if (r.chance(0.3)) q[r.below(7)] = hostile(r, -3.0, 3.0);
        hostile_vec(qd, 7, -1.0, 1.0);
        const bool null_q = r.chance(0.05);
        const std::size_t n = hostile_len(r, 7), nd = hostile_len(r, 7);
        const bool with_qd = r.chance(0.5);
        const rg_status s = rg_interpolator_restart(itp, null_q ? nullptr : q, n, with_qd ? qd : nullptr, nd);
        check("rg_interpolator_restart", s, null_q || !with_qd, rg_interpolator_last_error(itp), n != 7 || nd != 7);
        break;
      }
      case 19: {  // rg_interpolator_position_estimate
        Out q(7);
        const bool null_q = r.chance(0.1);
        const std::size_t n = hostile_len(r, 7);
        const rg_status s = rg_interpolator_position_estimate(itp, null_q ? nullptr : q.v.data(), n);
        if (check("rg_interpolator_position_estimate", s, null_q, rg_interpolator_last_error(itp), n != 7)) {
          if (!q.finite(7)) fail("rg_interpolator_position_estimate", "RG_OK, not finite");
        } else if (!q.untouched()) {
          fail("rg_interpolator_position_estimate", "a failed call wrote its output");
        }
        break;
      }
      case 20: {  // rg_interpolator_new / free
        rg_config cfg;
        hostile_config(cfg);
        double q[7];
        std::memcpy(q, q_ready, sizeof q);
        if (r.chance(0.3)) q[r.below(7)] = hostile(r, -3.0, 3.0);
        rg_interpolator* i2;
        fill_canary(i2);
        const bool null_m = r.chance(0.1), null_q = r.chance(0.1), null_out = r.chance(0.1);
        const std::size_t n = hostile_len(r, 7);
        const bool with_cfg = !r.chance(0.2);
        const rg_status s = rg_interpolator_new(null_m ? nullptr : model, with_cfg ? &cfg : nullptr,
                                                null_q ? nullptr : q, n, null_out ? nullptr : &i2);
        if (check("rg_interpolator_new", s, null_m || null_q || null_out, rg_last_error(),
                  n != 7 || (with_cfg && rg_config_validate(&cfg) != RG_OK)))
          rg_interpolator_free(i2);
        else if (!is_canary(i2))
          fail("rg_interpolator_new", "a failed call wrote the handle");
        break;
      }
      case 21: {  // rg_model_forward_kinematics
        double q[7];
        std::memcpy(q, q_ready, sizeof q);
        if (r.chance(0.3)) q[r.below(7)] = hostile(r, -3.0, 3.0);
        Out pos(3), quat(4), rot(9), jac(42);
        const bool null_q = r.chance(0.05), null_p = r.chance(0.05), null_quat = r.chance(0.05);
        const bool want_rot = r.chance(0.5), want_jac = r.chance(0.5);
        const std::size_t n = hostile_len(r, 7), nj = want_jac ? hostile_len(r, 42) : 0;
        const rg_status s = rg_model_forward_kinematics(
            model, null_q ? nullptr : q, n, null_p ? nullptr : pos.v.data(), null_quat ? nullptr : quat.v.data(),
            want_rot ? rot.v.data() : nullptr, want_jac ? jac.v.data() : nullptr, nj);
        if (check("rg_model_forward_kinematics", s, null_q || null_p || null_quat, rg_model_last_error(model),
                  n != 7 || (want_jac && nj != 42))) {
          if (!pos.finite(3) || !quat.finite(4) || (want_rot && !rot.finite(9)) || (want_jac && !jac.finite(42)))
            fail("rg_model_forward_kinematics", "RG_OK, not finite");
        } else if (!pos.untouched() || !quat.untouched() || !rot.untouched() || !jac.untouched()) {
          fail("rg_model_forward_kinematics", "a failed call wrote its output");
        }
        break;
      }
      case 22: {  // rg_model_set_tool (then back to the default, for the normal cycle's model)
        double p[3], quat[4];
        hostile_vec(p, 3, -0.2, 0.2);
        hostile_quat(quat);
        const bool null_p = r.chance(0.1);
        const rg_status s = rg_model_set_tool(model, null_p ? nullptr : p, quat);
        check("rg_model_set_tool", s, null_p, rg_model_last_error(model));
        break;
      }
      case 23: {  // rg_model_limits
        rg_joint_limits l;
        fill_canary(l);
        const bool null_l = r.chance(0.2);
        if (check("rg_model_limits", rg_model_limits(model, null_l ? nullptr : &l), null_l,
                  rg_model_last_error(model))) {
          for (std::size_t i = 0; i < 7; ++i)
            if (!std::isfinite(l.qd_max_rad_s[i])) fail("rg_model_limits", "not finite");
        }
        break;
      }
      case 24: {  // rg_model_new_from_joints with hostile joint descriptions
        rg_joint_desc j[8];
        for (int k = 0; k < 8; ++k) {
          j[k].kind = r.chance(0.9) ? RG_JOINT_REVOLUTE : static_cast<int32_t>(r.next() % 7) - 2;
          hostile_vec(j[k].origin_xyz_m, 3, -0.3, 0.3);
          hostile_vec(j[k].origin_rpy_rad, 3, -3.0, 3.0);
          hostile_vec(j[k].axis, 3, -1.0, 1.0);
          j[k].q_min = hostile(r, -3.0, -0.1);
          j[k].q_max = hostile(r, 0.1, 3.0);
          j[k].qd_max = hostile(r, 0.1, 3.0);
          j[k].qdd_max = hostile(r, 1.0, 20.0);
          j[k].qddd_max = hostile(r, 100.0, 10000.0);
        }
        rg_model* m2;
        fill_canary(m2);
        const bool null_j = r.chance(0.1), null_out = r.chance(0.1);
        const std::size_t n = r.chance(0.7) ? 6 + r.below(3) : hostile_len(r, 7);
        const rg_status s =
            rg_model_new_from_joints(null_j ? nullptr : j, n <= 8 ? n : (n > 1000 ? n : 8), null_out ? nullptr : &m2);
        if (check("rg_model_new_from_joints", s, null_j || null_out, rg_last_error(), n < 6 || n > 7)) {
          accepted_model_is_finite(m2);
          rg_model_free(m2);
        } else if (!is_canary(m2))
          fail("rg_model_new_from_joints", "a failed call wrote the handle");
        break;
      }
      case 25: {  // rg_config_get_param / set_param / param_index / param_info
        rg_config cfg;
        rg_config_init(&cfg);
        rg_param_info info;
        fill_canary(info);
        const std::size_t idx = r.chance(0.8) ? r.below(n_params) : hostile_len(r, n_params);
        const bool ok = check("rg_config_param_info", rg_config_param_info(idx, &info), false, rg_last_error());
        if (!ok && !is_canary(info)) fail("rg_config_param_info", "a failed call wrote its output");
        const char* name = ok && r.chance(0.8) ? info.name : "no_such_parameter";
        double v;
        fill_canary(v);
        if (check("rg_config_get_param", rg_config_get_param(&cfg, name, &v), false, rg_last_error()) &&
            !std::isfinite(v) && v != kInf)
          fail("rg_config_get_param", "not a number");
        check("rg_config_set_param", rg_config_set_param(&cfg, name, hostile(r, -10.0, 10.0)), false, rg_last_error());
        std::size_t index;
        fill_canary(index);
        if (!check("rg_config_param_index", rg_config_param_index(name, &index), false, rg_last_error()) &&
            !is_canary(index))
          fail("rg_config_param_index", "a failed call wrote its output");
        check("rg_config_get_param", rg_config_get_param(nullptr, name, &v), true, rg_last_error());
        check("rg_config_set_param", rg_config_set_param(&cfg, nullptr, 1.0), true, rg_last_error());
        check("rg_config_param_index", rg_config_param_index(name, nullptr), true, rg_last_error());
        check("rg_config_param_info", rg_config_param_info(0, nullptr), true, rg_last_error());
        check("rg_config_init", rg_config_init(nullptr), true, rg_last_error());
        break;
      }
      case 26: {  // rg_rotation_to_quaternion
        double rot[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        if (r.chance(0.5)) rot[r.below(9)] = hostile(r, -1.0, 1.0);
        Out quat(4);
        const bool null_r = r.chance(0.1), null_q = r.chance(0.1);
        const rg_status s = rg_rotation_to_quaternion(null_r ? nullptr : rot, null_q ? nullptr : quat.v.data());
        if (check("rg_rotation_to_quaternion", s, null_r || null_q, rg_last_error())) {
          if (!quat.finite(4)) fail("rg_rotation_to_quaternion", "RG_OK, not finite");
        } else if (!quat.untouched()) {
          fail("rg_rotation_to_quaternion", "a failed call wrote its output");
        }
        break;
      }
      case 27: {  // rg_interaction_cylinder_speed_scale
        rg_interaction_cylinder cyl;
        hostile_vec(cyl.base_center_m, 3, -1.0, 1.0);
        cyl.radius_m = hostile(r, 0.0, 0.5);
        cyl.height_m = hostile(r, 0.0, 2.0);
        double p[3];
        hostile_vec(p, 3, -1.0, 1.0);
        double scale;
        fill_canary(scale);
        const bool null_c = r.chance(0.1), null_p = r.chance(0.1), null_s = r.chance(0.1);
        const rg_status s =
            rg_interaction_cylinder_speed_scale(null_c ? nullptr : &cyl, null_p ? nullptr : p, hostile(r, 0.01, 1.0),
                                                hostile(r, 0.0, 1.0), null_s ? nullptr : &scale);
        if (check("rg_interaction_cylinder_speed_scale", s, null_c || null_p || null_s, rg_last_error())) {
          if (!(scale >= 0.0 && scale <= 1.0))
            fail("rg_interaction_cylinder_speed_scale", "RG_OK, scale not in [0, 1]");
        } else if (!is_canary(scale)) {
          fail("rg_interaction_cylinder_speed_scale", "a failed call wrote its output");
        }
        break;
      }
      case 28: {  // rg_panda_q_ready
        Out q(7);
        const bool null_q = r.chance(0.2);
        const std::size_t n = hostile_len(r, 7);
        const rg_status s = rg_panda_q_ready(null_q ? nullptr : q.v.data(), n);
        if (check("rg_panda_q_ready", s, null_q, rg_last_error(), n != 7)) {
          if (!q.finite(7)) fail("rg_panda_q_ready", "not finite");
        } else if (!q.untouched()) {
          fail("rg_panda_q_ready", "a failed call wrote its output");
        }
        break;
      }
      case 29: {  // rg_status_str / rg_abi_version: any int32
        const int32_t v = r.chance(0.5) ? static_cast<int32_t>(r.below(20)) : static_cast<int32_t>(r.next());
        const char* s = rg_status_str(v);
        if (s == nullptr || s[0] == '\0') fail("rg_status_str", "NULL or empty");
        if (rg_abi_version() != RG_ABI_VERSION) fail("rg_abi_version", "not the header's");
        break;
      }
      case 30: {  // the _last_error and _free functions with NULL
        if (rg_controller_last_error(nullptr) == nullptr || rg_interpolator_last_error(nullptr) == nullptr ||
            rg_model_last_error(nullptr) == nullptr || rg_last_error() == nullptr)
          fail("rg_*_last_error", "NULL");
        rg_controller_free(nullptr);
        rg_interpolator_free(nullptr);
        rg_model_free(nullptr);
        break;
      }
      case 31: {  // rg_model_new_panda
        rg_model* m2 = nullptr;
        const bool null_out = r.chance(0.3);
        if (check("rg_model_new_panda", rg_model_new_panda(null_out ? nullptr : &m2), null_out, rg_last_error()))
          rg_model_free(m2);
        break;
      }
      case 32: {  // rg_controller_set_gripper_state
        rg_gripper_state g;
        g.stamp_s = r.chance(0.7) ? t_clock : hostile(r, -10.0, 1e4);
        g.width_m = hostile(r, 0.0, 0.08);
        // A C-safe boolean is 0 or 1; any other byte must be refused (not read as false).
        g.moving = static_cast<uint8_t>(r.chance(0.1) ? r.below(256) : r.chance(0.5));
        g.holding = static_cast<uint8_t>(r.chance(0.1) ? r.below(256) : r.chance(0.5));
        // The header's range: a stamp within ±1e10 s, a width in [0, 10] m, booleans 0 or 1.
        const bool bad = !(std::isfinite(g.stamp_s) && std::fabs(g.stamp_s) <= 1e10 && std::isfinite(g.width_m) &&
                           g.width_m >= 0.0 && g.width_m <= 10.0 && g.moving <= 1 && g.holding <= 1);
        const bool null_c = r.chance(0.1), null_g = r.chance(0.1);
        const rg_status s = rg_controller_set_gripper_state(null_c ? nullptr : ctl, null_g ? nullptr : &g);
        if (check("rg_controller_set_gripper_state", s, null_c || null_g, rg_controller_last_error(ctl), bad) && bad)
          fail("rg_controller_set_gripper_state", "a state outside the header's range gave RG_OK");
        break;
      }
      case 33: {  // rg_controller_set_external_force
        rg_external_force f;
        f.stamp_s = r.chance(0.7) ? t_clock : hostile(r, -10.0, 1e4);
        hostile_vec(f.base_force_n, 3, -30.0, 30.0);
        // The header's range: a stamp within ±1e10 s, each component finite within ±1e4 N.
        bool bad = !(std::isfinite(f.stamp_s) && std::fabs(f.stamp_s) <= 1e10);
        for (double v : f.base_force_n) bad = bad || !(std::isfinite(v) && std::fabs(v) <= 1e4);
        const bool null_c = r.chance(0.1), null_f = r.chance(0.1);
        const rg_status s = rg_controller_set_external_force(null_c ? nullptr : ctl, null_f ? nullptr : &f);
        if (check("rg_controller_set_external_force", s, null_c || null_f, rg_controller_last_error(ctl), bad) && bad)
          fail("rg_controller_set_external_force", "a force outside the header's range gave RG_OK");
        break;
      }
      case 34: {  // rg_interpolator_restart at 0.5-1 x every joint's velocity limit: inside the limits
        rg_joint_limits l;
        rg_model_limits(model, &l);
        double qd[7];
        for (int k = 0; k < 7; ++k) qd[k] = (r.chance(0.5) ? -1.0 : 1.0) * r.uniform(0.5, 1.0) * l.qd_max_rad_s[k];
        if (r.chance(0.2)) qd[r.below(7)] = l.qd_max_rad_s[0] * (r.chance(0.5) ? 1.0 : -1.0);
        if (!check("rg_interpolator_restart", rg_interpolator_restart(itp, q_ready, 7, qd, 7), false,
                   rg_interpolator_last_error(itp)))
          break;
        restart_stays_inside(itp, l, qd, 300);
        break;
      }
      case 35: {  // rg_interpolator_preview
        std::size_t capacity = r.chance(0.6) ? r.below(3000) : hostile_len(r, 7);
        const bool fits = capacity <= 4096;
        Out buf(fits ? 7 * capacity : 7);
        std::size_t count;
        fill_canary(count);
        rg_stream_state state;
        const bool null_b = r.chance(0.05) && capacity > 0, null_n = r.chance(0.05);
        const rg_status s = rg_interpolator_preview(itp, null_b ? nullptr : buf.v.data(), capacity,
                                                    null_n ? nullptr : &count, r.chance(0.3) ? nullptr : &state);
        if (check("rg_interpolator_preview", s, null_b || null_n, rg_interpolator_last_error(itp), !fits)) {
          if (!fits) {
            fail("rg_interpolator_preview", "RG_OK for a capacity no buffer has");
          } else if (count > capacity || (capacity > 0 && count == 0)) {
            fail("rg_interpolator_preview", "a count outside [1, capacity]");
          } else if (!buf.finite(7 * count)) {
            fail("rg_interpolator_preview", "RG_OK, not finite");
          } else if (count > 0) {
            double next[7];  // the stream is unchanged: its next sample is the preview's first
            rg_interpolator_sample(itp, next, 7, nullptr);
            if (std::memcmp(next, buf.v.data(), sizeof next) != 0)
              fail("rg_interpolator_preview", "the stream changed, or its future differs");
          }
        } else if (!buf.untouched() || !is_canary(count)) {
          fail("rg_interpolator_preview", "a failed call wrote its output");
        }
        break;
      }
      case 36: {  // rg_controller_step with a hostile rg_cycle_input
        double q[7], qd[7], p[3], quat[4];
        std::memcpy(q, q_ready, sizeof q);
        for (int i = 0; i < 7; ++i) {
          if (r.chance(0.1)) q[i] = hostile(r, -3.0, 3.0);
          qd[i] = r.chance(0.2) ? hostile(r, -3.0, 3.0) : 0.0;
        }
        std::memcpy(p, goal, sizeof p);
        if (r.chance(0.3)) hostile_vec(p, 3, -1.0, 1.0);
        hostile_quat(quat);
        rg_cycle_input in;
        fill_canary(in);
        rg_cycle_input_init(&in);
        // A presence byte as C may leave it: only 0 and 1 may be accepted.
        const auto flag = [&]() { return static_cast<uint8_t>(r.chance(0.1) ? r.below(256) : r.chance(0.5)); };
        bool bad = false;
        if (r.chance(0.05)) {
          in.struct_size = r.chance(0.5) ? r.below(2000) : (r.chance(0.5) ? sizeof in + 8 : std::size_t{1} << 40);
          bad = in.struct_size != sizeof in;
        }
        in.t_s = r.chance(0.8) ? t_clock + 1.0 / 60.0 : hostile(r, -10.0, 1e4);
        const bool null_q = r.chance(0.05), with_qd = r.chance(0.5);
        in.q_rad = null_q ? nullptr : q;
        in.n_q = hostile_len(r, 7);
        in.qd_rad_s = with_qd ? qd : nullptr;
        in.n_qd = hostile_len(r, 7);
        bad = bad || in.n_q != 7 || (with_qd && in.n_qd != 7);
        in.has_target = flag();
        in.target_stamp_s = r.chance(0.7) ? in.t_s : hostile(r, -10.0, 1e4);
        in.target_frame_id = r.chance(0.8) ? 0 : hostile_len(r, 1);
        std::memcpy(in.target_frame_T_goal_position_m, p, sizeof p);
        std::memcpy(in.target_frame_T_goal_quat_xyzw, quat, sizeof quat);
        in.has_gripper_state = flag();
        in.gripper_state.stamp_s = r.chance(0.7) ? in.t_s : hostile(r, -10.0, 1e4);
        in.gripper_state.width_m = hostile(r, 0.0, 0.08);
        in.gripper_state.moving = flag();
        in.gripper_state.holding = flag();
        in.has_external_force = flag();
        in.external_force.stamp_s = r.chance(0.7) ? in.t_s : hostile(r, -10.0, 1e4);
        hostile_vec(in.external_force.base_force_n, 3, -30.0, 30.0);
        in.has_speed_scale = flag();
        in.speed_scale = hostile(r, 0.0, 1.0);
        bad =
            bad || in.has_target > 1 || in.has_gripper_state > 1 || in.has_external_force > 1 || in.has_speed_scale > 1;
        // A present part outside the header's range (the same ranges as the setters).
        const auto stamp_bad = [](double t) { return !(std::isfinite(t) && std::fabs(t) <= 1e10); };
        const rg_gripper_state& g = in.gripper_state;
        if (in.has_gripper_state == 1)
          bad = bad || stamp_bad(g.stamp_s) || !(std::isfinite(g.width_m) && g.width_m >= 0.0 && g.width_m <= 10.0) ||
                g.moving > 1 || g.holding > 1;
        if (in.has_external_force == 1) {
          bad = bad || stamp_bad(in.external_force.stamp_s);
          for (double v : in.external_force.base_force_n) bad = bad || !(std::isfinite(v) && std::fabs(v) <= 1e4);
        }
        if (in.has_speed_scale == 1) bad = bad || !(in.speed_scale >= 0.0 && in.speed_scale <= 1.0);
        if (in.has_target == 1) bad = bad || stamp_bad(in.target_stamp_s) || in.target_frame_id >= n_frames;
        const bool null_c = r.chance(0.05), null_in = r.chance(0.05), null_out = r.chance(0.05);
        rg_planner_output o;
        fill_canary(o);
        const rg_status s =
            rg_controller_step(null_c ? nullptr : ctl, null_in ? nullptr : &in, null_out ? nullptr : &o);
        const bool required_null = null_c || null_in || null_out || (null_q && !bad);
        if (check("rg_controller_step", s, required_null, rg_controller_last_error(ctl), bad)) {
          if (bad) fail("rg_controller_step", "an input outside the header's range gave RG_OK");
          if (!planner_output_finite(o)) fail("rg_controller_step", "RG_OK with a non-finite output");
          t_clock = std::fmax(t_clock, in.t_s);
        } else if (!is_canary(o)) {
          fail("rg_controller_step", "a failed call wrote its output");
        }
        break;
      }
      default: {  // a few more normal cycles: long streams between the hostile calls
        double qd[7] = {0};
        for (int k = 0; k < 7; ++k) qd[k] = r.uniform(-0.3, 0.3);
        rg_interpolator_set_setpoint(itp, qd, 7, nullptr, 0);
        break;
      }
    }

    // Recovery: a normal cycle on every handle succeeds with finite outputs.
    if (fn == 22) {  // back to the model's own tool for the normal cycle
      const double zero[3] = {0.0, 0.0, 0.0}, identity[4] = {0.0, 0.0, 0.0, 1.0};
      rg_model_set_tool(model, zero, identity);
    }
    t_clock += 1.0 / 60.0;
    rg_planner_output o;
    const rg_status s = rg_controller_update(ctl, t_clock, q_ready, 7, nullptr, 0, &o);
    if (s != RG_OK) {
      std::string changed;  // the parameters that differ from the defaults, for the report
      rg_config now, defaults;
      rg_config_init(&defaults);
      if (rg_controller_get_config(ctl, &now) == RG_OK) {
        for (std::size_t i = 0; i < n_params; ++i) {
          rg_param_info info;
          rg_config_param_info(i, &info);
          double a = 0.0, b = 0.0;
          rg_config_get_param(&now, info.name, &a);
          rg_config_get_param(&defaults, info.name, &b);
          if (a != b) changed += " " + std::string(info.name) + "=" + std::to_string(a);
        }
      }
      fail("recovery", "after call " + std::to_string(fn) + ", controller: " + rg_status_str(s) + ": " +
                           rg_controller_last_error(ctl) + "; config:" + changed);
      rg_controller_resume(ctl);
    } else if (!planner_output_finite(o)) {
      fail("recovery", "controller output not finite");
    }
    double qd[7];
    rg_stream_state st;
    if (rg_interpolator_sample(itp, qd, 7, &st) != RG_OK) {
      fail("recovery", std::string("interpolator: ") + rg_interpolator_last_error(itp));
    } else {
      for (double v : qd)
        if (!std::isfinite(v)) fail("recovery", "interpolator sample not finite");
    }
    double pos[3], quat[4];
    if (rg_model_forward_kinematics(model, q_ready, 7, pos, quat, nullptr, nullptr, 0) != RG_OK)
      fail("recovery", std::string("model: ") + rg_model_last_error(model));
  }
  rg_interpolator_free(itp);
  rg_controller_free(ctl);
  rg_model_free(model);
}

}  // namespace

int main(int argc, char** argv) {
  std::uint64_t seed = 1;
  long iterations = 20000;
  int threads = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--seed") seed = std::strtoull(argv[i + 1], nullptr, 10);
    if (a == "--iterations") iterations = std::strtol(argv[i + 1], nullptr, 10);
    if (a == "--threads") threads = std::atoi(argv[i + 1]);
  }
  // The library must never write to stdout / stderr: capture both (this harness reports on
  // stdout after restoring it).
  std::fflush(stdout);
  std::fflush(stderr);
  const int saved_out = dup(1), saved_err = dup(2);
  char path[] = "/tmp/rg_fuzz_abi_XXXXXX";
  const int capture = mkstemp(path);
  if (capture < 0 || saved_out < 0 || saved_err < 0) return 2;
  // Where a sanitizer's report goes if it aborts the run (kept then; removed after a full run).
  std::printf("rg_fuzz_abi: stdout and stderr captured in %s during the run\n", path);
  std::fflush(stdout);
  dup2(capture, 1);
  dup2(capture, 2);
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(run, seed * 1000003 + static_cast<std::uint64_t>(t), iterations);
  for (auto& t : pool) t.join();
  std::fflush(stdout);
  std::fflush(stderr);
  dup2(saved_out, 1);
  dup2(saved_err, 2);
  std::FILE* f = std::fopen(path, "r");
  std::string captured;
  for (int c; f && (c = std::fgetc(f)) != EOF;) captured += static_cast<char>(c);
  if (f) std::fclose(f);
  std::remove(path);
  // The harness's own FAIL lines went to the capture too: separate them from the library's.
  std::string library_output;
  std::size_t pos = 0;
  while (pos < captured.size()) {
    const std::size_t end = captured.find('\n', pos);
    const std::string line = captured.substr(pos, end == std::string::npos ? std::string::npos : end - pos + 1);
    if (line.rfind("FAIL ", 0) == 0)
      std::fputs(line.c_str(), stdout);
    else
      library_output += line;
    pos = end == std::string::npos ? captured.size() : end + 1;
  }
  if (!library_output.empty()) {
    std::printf("FAIL the library wrote %zu bytes to stdout/stderr:\n%s\n", library_output.size(),
                library_output.substr(0, 2000).c_str());
    g_failures.fetch_add(1);
  }
  std::printf("rg_fuzz_abi: seed %llu, %d threads x %ld iterations, %llu checked calls, %llu failures\n",
              static_cast<unsigned long long>(seed), threads, iterations, g_calls.load(), g_failures.load());
  return g_failures.load() == 0 ? 0 : 1;
}
