#include "sim_hal/faults/can_fault_bus.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/can/e2e.hpp"
#include "firmware/can/messages.hpp"

namespace parallax::sim {

namespace {

hal::TimeNs to_ns(double s) {
  return static_cast<hal::TimeNs>(std::llround(s * 1e9));
}

// Frames the firmware sends to the motor controllers (what "from_firmware" faults hit).
bool from_firmware(const hal::CanFrame& f) {
  return f.id() == can::ids::kWheelCmd || f.id() == can::ids::kEStop;
}

}  // namespace

CanFaultBus::CanFaultBus(hal::CanBus& inner, const FaultScenario& scenario, FaultTally& tally,
                         int node)
    : inner_(inner), scenario_(scenario), tally_(tally), node_(node) {
  state_.resize(scenario.faults.size());
  for (std::size_t i = 0; i < state_.size(); ++i) {
    state_[i].rng = SeededNormal(fault_stream_seed(scenario, i, node));
    state_[i].next_burst_ns = to_ns(scenario.faults[i].start_s);
    state_[i].next_glitch_ns = to_ns(scenario.faults[i].start_s);
  }
}

bool CanFaultBus::applies(const Fault& f, Dir d) const {
  return f.target == FaultTarget::kBoth || (d == Dir::kTx ? f.target == FaultTarget::kToFirmware
                                                          : f.target == FaultTarget::kFromFirmware);
}

bool CanFaultBus::bus_off_now(std::size_t* which) const {
  const double t_s = static_cast<double>(now_ns_) * 1e-9;
  for (std::size_t i = 0; i < scenario_.faults.size(); ++i) {
    const Fault& f = scenario_.faults[i];
    if (f.kind == FaultKind::kCanBusOff && f.active(t_s)) {
      if (which != nullptr) *which = i;
      return true;
    }
  }
  return false;
}

void CanFaultBus::advance(hal::TimeNs now_ns) {
  const double dt_s =
      prev_advance_ns_ < 0 ? 0.0 : static_cast<double>(now_ns - prev_advance_ns_) * 1e-9;
  prev_advance_ns_ = now_ns;
  now_ns_ = now_ns;
  const double t_s = static_cast<double>(now_ns) * 1e-9;
  for (std::size_t i = 0; i < scenario_.faults.size(); ++i) {
    const Fault& f = scenario_.faults[i];
    PerFault& st = state_[i];
    if (f.kind == FaultKind::kCanForge && f.active(t_s)) st.forged_owed += f.strength * dt_s;
    if (f.kind == FaultKind::kCanBurst && f.active(t_s) && now_ns >= st.next_burst_ns) {
      st.burst_left_tx = st.burst_left_rx = static_cast<int>(f.strength);
      while (st.next_burst_ns <= now_ns)
        st.next_burst_ns += std::max<hal::TimeNs>(1, to_ns(f.period_s));
    }
    if (f.kind == FaultKind::kEncoderGlitch && f.hits_wheel(node_) && f.active(t_s) &&
        now_ns >= st.next_glitch_ns) {
      glitch_ticks_ += static_cast<std::int32_t>(std::lround(f.strength));
      tally_.add(i);
      while (st.next_glitch_ns <= now_ns)
        st.next_glitch_ns += std::max<hal::TimeNs>(1, to_ns(f.period_s));
    }
  }
  while (!tx_held_.empty() && tx_held_.front().due_ns <= now_ns) {
    (void)inner_.send(tx_held_.front().frame);
    tx_held_.pop_front();
  }
}

bool CanFaultBus::impair(hal::CanFrame& fr, Dir d, hal::TimeNs* delay_ns) {
  const double t_s = static_cast<double>(now_ns_) * 1e-9;
  *delay_ns = 0;
  for (std::size_t i = 0; i < scenario_.faults.size(); ++i) {
    const Fault& f = scenario_.faults[i];
    PerFault& st = state_[i];
    if (!f.active(t_s) || !applies(f, d)) continue;
    switch (f.kind) {
      case FaultKind::kCanLoss:
        if (st.rng.uniform() < f.strength) {
          tally_.add(i);
          return false;
        }
        break;
      case FaultKind::kCanBurst: {
        int& left = d == Dir::kTx ? st.burst_left_tx : st.burst_left_rx;
        if (left > 0) {
          --left;
          tally_.add(i);
          return false;
        }
        break;
      }
      case FaultKind::kCanCorrupt:
        if (fr.len > 0 && st.rng.uniform() < f.strength) {
          const auto bit = static_cast<unsigned>(st.rng.uniform() * fr.len * 8);
          fr.data[bit / 8] = static_cast<std::uint8_t>(fr.data[bit / 8] ^ (1U << (bit % 8)));
          tally_.add(i);
        }
        break;
      case FaultKind::kCanDelay: {
        const double jitter_ms = f.jitter_ms * (2.0 * st.rng.uniform() - 1.0);
        *delay_ns += to_ns((f.strength + jitter_ms) * 1e-3);
        tally_.add(i);
        break;
      }
      default:
        break;
    }
  }
  return true;
}

void CanFaultBus::glitch_encoder(hal::CanFrame& f) {
  const auto wheel = node_ == 0 ? can::Wheel::kLeft : can::Wheel::kRight;
  if (glitch_ticks_ == 0 || f.id() != can::feedback_id(wheel)) return;
  can::WheelFeedback fb;
  // The node sent a valid frame; decode ignores E2E (the inbox checks it), so this only
  // fails for a frame that is not WHEEL_FB, which the id test excludes.
  if (can::decode(f, wheel, fb) != can::DecodeStatus::kOk) return;
  const std::uint8_t counter = f.data[1] & 0x0FU;
  fb.encoder_ticks = static_cast<std::int32_t>(static_cast<std::uint32_t>(fb.encoder_ticks) +
                                               static_cast<std::uint32_t>(glitch_ticks_));
  hal::CanFrame g = can::encode(fb, wheel);
  can::e2e_protect(g, can::e2e_data_id(g.id()), counter);
  f = g;
}

hal::CanStatus CanFaultBus::send(const hal::CanFrame& frame) {
  std::size_t off = 0;
  if (bus_off_now(&off)) {
    tally_.add(off);
    return hal::CanStatus::kBusOff;
  }
  hal::CanFrame f = frame;
  glitch_encoder(f);
  hal::TimeNs delay = 0;
  if (!impair(f, Dir::kTx, &delay)) return hal::CanStatus::kOk;  // lost on the wire
  if (delay > 0 || !tx_held_.empty()) {
    // FIFO: a frame never overtakes one queued before it.
    const hal::TimeNs due =
        std::max(now_ns_ + delay, tx_held_.empty() ? 0 : tx_held_.back().due_ns);
    tx_held_.push_back({due, f});
    return hal::CanStatus::kOk;
  }
  return inner_.send(f);
}

bool CanFaultBus::forged_frame(hal::CanFrame& out) {
  for (std::size_t i = 0; i < state_.size(); ++i) {
    PerFault& st = state_[i];
    if (st.forged_owed < 1.0) continue;
    st.forged_owed -= 1.0;
    // What a node without the key can send: any speeds, enable set, freshness bits and MAC
    // guessed.
    const double left = 60.0 * st.rng.uniform() - 30.0;
    const double right = 60.0 * st.rng.uniform() - 30.0;
    out = can::encode(can::WheelCommand{left, right, true});
    for (std::size_t b = 4; b < hal::kCanMaxDlen; ++b) {
      const auto r = static_cast<std::uint8_t>(st.rng.uniform() * 256.0);
      out.data[b] = b == 4 ? static_cast<std::uint8_t>((out.data[b] & 0x01U) | (r & 0xFEU)) : r;
    }
    tally_.add(i);
    return true;
  }
  return false;
}

hal::CanStatus CanFaultBus::receive(hal::CanFrame& out, hal::TimeNs timeout_ns) {
  if (!bus_off_now(nullptr) && forged_frame(out)) return hal::CanStatus::kOk;
  for (int i = 0; i < 256; ++i) {
    if (!rx_held_.empty() && rx_held_.front().due_ns <= now_ns_) {
      out = rx_held_.front().frame;
      rx_held_.pop_front();
      return hal::CanStatus::kOk;
    }
    hal::CanFrame f;
    const hal::CanStatus st = inner_.receive(f, timeout_ns);
    if (st != hal::CanStatus::kOk) return st;
    std::size_t off = 0;
    if (bus_off_now(&off)) {  // a bus-off node hears nothing
      if (from_firmware(f)) tally_.add(off);
      continue;
    }
    if (!from_firmware(f)) {  // the other node's traffic: not this fault's business
      out = f;
      return st;
    }
    hal::TimeNs delay = 0;
    if (!impair(f, Dir::kRx, &delay)) continue;
    if (delay > 0 || !rx_held_.empty()) {
      const hal::TimeNs due =
          std::max(now_ns_ + delay, rx_held_.empty() ? 0 : rx_held_.back().due_ns);
      rx_held_.push_back({due, f});
      continue;
    }
    out = f;
    return st;
  }
  return hal::CanStatus::kTimeout;
}

hal::CanBusState CanFaultBus::state() const {
  return bus_off_now(nullptr) ? hal::CanBusState::kBusOff : inner_.state();
}

}  // namespace parallax::sim
