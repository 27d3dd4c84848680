// The 1 kHz side of the controller, independent of ROS: it owns the core's interpolator and
// receives the planner's setpoints (and stop requests) through a lock-free triple buffer.
//
// Used by the node's 1 kHz thread and by the ros_control plugin's update(); tested on its own.
//
//   RealtimeStream stream(model, config, q0);         // non-real-time: allocates
//   // planner thread, every planner cycle:
//   stream.send_setpoint(out.qd_setpoint_rad_s, q_measured);   or   stream.send_stop();
//   // real-time thread, every 1 ms:
//   RealtimeStream::Sample s = stream.tick(qd_cmd);   // noexcept, no lock, no allocation
//
// The planner's last command is applied once, at the next tick: a setpoint through
// rg_interpolator_set_setpoint (with the measured q, so position braking stays in sync), a stop
// through rg_interpolator_request_stop (a smooth ramp to zero inside the limits until the next
// setpoint). If setpoints stop coming, the interpolator ramps down by itself after
// rg_config.stale_after_s.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "reactive_grasp.hpp"
#include "reactive_grasp_ros/triple_buffer.h"

namespace reactive_grasp_ros {

class RealtimeStream {
 public:
  struct Command {
    enum Kind : std::uint8_t { kNone, kSetpoint, kStop };
    Kind kind = kNone;
    bool has_q = false;
    std::uint64_t seq = 0;
    std::array<double, RG_MAX_DOF> qd_rad_s{};
    std::array<double, RG_MAX_DOF> q_rad{};
  };

  struct Sample {
    bool ok = false;          ///< false: the interpolator refused (output set to 0)
    std::uint64_t index = 0;  ///< this sample's number (0 for the first)
    rg_stream_state state = RG_STREAM_STOPPED;
    bool applied_command = false;  ///< a planner command took effect before this sample
  };

  /// A stream at rest at `q0_rad` (dof entries). Throws reactive_grasp::Error.
  RealtimeStream(const reactive_grasp::Model& model, const rg_config& config,
                 reactive_grasp::Span<const double> q0_rad);

  std::size_t dof() const noexcept { return dof_; }

  // Planner side (one thread). Never blocks.
  void send_setpoint(const double* qd_rad_s, const double* q_measured_rad) noexcept;
  void send_stop() noexcept;

  // Real-time side (one thread). noexcept, allocation- and lock-free.
  /// Applies the newest planner command (if any; with `apply_command` false it waits for the
  /// next tick) and writes the next sample into `qd_rad_s[0..dof())`. On an interpolator error
  /// the output is zero and `ok` is false.
  Sample tick(double* qd_rad_s, bool apply_command = true) noexcept;

  /// The stream's future if no command comes, without changing it (rg_interpolator_preview):
  /// up to `capacity` samples of dof() values into `qd_rad_s`, until stopped (the last, all zeros,
  /// included); returns how many (0 on an error). Allocation-free.
  std::size_t preview(double* qd_rad_s, std::size_t capacity, rg_stream_state* state) noexcept;

  /// false: setpoints no longer resynchronise the interpolator's position estimate with the
  /// measured positions (for a consumer that executes the stream later than it is computed, whose
  /// measured positions lag the stream). Call before the first tick.
  void set_position_resync(bool resync) noexcept { resync_positions_ = resync; }

  /// Restarts the stream at the measured `q_rad` and `qd_rad_s` (dof entries): it continues from
  /// that velocity and ramps down until the next planner command; commands sent before are
  /// dropped. For a controller taking over a moving joint (ros_control's starting()). False (and
  /// nothing changed) for a non-finite state or a velocity beyond a joint's limit.
  bool restart(const double* q_rad, const double* qd_rad_s) noexcept;

  /// Samples emitted so far (readable from any thread).
  std::uint64_t samples() const noexcept { return samples_.load(std::memory_order_relaxed); }
  /// The state after the last sample (readable from any thread).
  rg_stream_state state() const noexcept {
    return static_cast<rg_stream_state>(state_.load(std::memory_order_relaxed));
  }
  /// Interpolator errors so far (a setpoint it refused, ...).
  std::uint64_t errors() const noexcept { return errors_.load(std::memory_order_relaxed); }

 private:
  reactive_grasp::Interpolator interpolator_;
  std::size_t dof_;
  TripleBuffer<Command> commands_;
  std::uint64_t next_seq_ = 1;     // planner-owned
  std::uint64_t applied_seq_ = 0;  // real-time-owned
  std::uint64_t index_ = 0;        // real-time-owned
  bool resync_positions_ = true;
  std::atomic<std::uint64_t> samples_{0};
  std::atomic<std::int32_t> state_{RG_STREAM_STOPPED};
  std::atomic<std::uint64_t> errors_{0};
};

}  // namespace reactive_grasp_ros
