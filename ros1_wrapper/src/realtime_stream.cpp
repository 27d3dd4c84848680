#include "reactive_grasp_ros/realtime_stream.h"

namespace reactive_grasp_ros {

RealtimeStream::RealtimeStream(const reactive_grasp::Model& model, const rg_config& config,
                               reactive_grasp::Span<const double> q0_rad)
    : interpolator_(model, q0_rad, config), dof_(model.dof()) {}

void RealtimeStream::send_setpoint(const double* qd_rad_s, const double* q_measured_rad) noexcept {
  Command& c = commands_.write_buffer();
  c.kind = Command::kSetpoint;
  c.seq = next_seq_++;
  c.has_q = q_measured_rad != nullptr;
  for (std::size_t i = 0; i < dof_; ++i) {
    c.qd_rad_s[i] = qd_rad_s[i];
    c.q_rad[i] = q_measured_rad != nullptr ? q_measured_rad[i] : 0.0;
  }
  commands_.publish();
}

void RealtimeStream::send_stop() noexcept {
  Command& c = commands_.write_buffer();
  c.kind = Command::kStop;
  c.seq = next_seq_++;
  c.has_q = false;
  commands_.publish();
}

bool RealtimeStream::restart(const double* q_rad, const double* qd_rad_s) noexcept {
  if (!interpolator_.restart({q_rad, dof_}, {qd_rad_s, dof_}).ok()) return false;
  if (commands_.update()) applied_seq_ = commands_.read_buffer().seq;  // a command from before: stale
  state_.store(RG_STREAM_RAMPING_DOWN, std::memory_order_relaxed);
  return true;
}

std::size_t RealtimeStream::preview(double* qd_rad_s, std::size_t capacity, rg_stream_state* state) noexcept {
  std::size_t n = 0;
  if (!interpolator_.preview({qd_rad_s, capacity * dof_}, &n, state).ok()) {
    errors_.fetch_add(1, std::memory_order_relaxed);
    return 0;
  }
  return n;
}

RealtimeStream::Sample RealtimeStream::tick(double* qd_rad_s, bool apply_command) noexcept {
  Sample s;
  s.ok = true;
  if (apply_command && commands_.update()) {
    const Command& c = commands_.read_buffer();
    if (c.seq != applied_seq_) {
      applied_seq_ = c.seq;
      s.applied_command = true;
      reactive_grasp::Status st;
      if (c.kind == Command::kSetpoint) {
        st = c.has_q && resync_positions_
                 ? interpolator_.set_setpoint({c.qd_rad_s.data(), dof_}, {c.q_rad.data(), dof_})
                 : interpolator_.set_setpoint({c.qd_rad_s.data(), dof_});
      } else if (c.kind == Command::kStop) {
        st = interpolator_.request_stop();
      }
      if (!st.ok()) {
        // A refused setpoint (NaN from a broken planner, ...): stop rather than keep the old one.
        errors_.fetch_add(1, std::memory_order_relaxed);
        (void)interpolator_.request_stop();
      }
    }
  }
  rg_stream_state state = RG_STREAM_STOPPED;
  const reactive_grasp::Status st = interpolator_.sample({qd_rad_s, dof_}, &state);
  if (!st.ok()) {
    errors_.fetch_add(1, std::memory_order_relaxed);
    for (std::size_t i = 0; i < dof_; ++i) qd_rad_s[i] = 0.0;
    s.ok = false;
  }
  s.index = index_++;
  s.state = state;
  samples_.store(index_, std::memory_order_relaxed);
  state_.store(state, std::memory_order_relaxed);
  return s;
}

}  // namespace reactive_grasp_ros
