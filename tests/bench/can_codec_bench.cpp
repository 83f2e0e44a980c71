// Cost of the CAN path per frame: encode + E2E protect on the sender, inbox accept (E2E
// check) + decode on the receiver. The control task does this ~5 times per 10 ms cycle.
#include <benchmark/benchmark.h>

#include "firmware/can/can_inbox.hpp"
#include "firmware/can/messages.hpp"
#include "firmware/can/secoc.hpp"

namespace parallax::can {
namespace {

// WHEEL_CMD: encode + authenticate (AES-128-CMAC, firmware/can/SECOC.md).
void BM_EncodeAuthenticateWheelCommand(benchmark::State& state) {
  SecOcSender tx;
  tx.set_key(SecOcKey{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16});
  double w = 0.0;
  for (auto _ : state) {
    hal::CanFrame f = encode(WheelCommand{w, -w, true});
    tx.protect(f);
    benchmark::DoNotOptimize(f);
    w += 1e-3;
    if (w > 20.0) w = 0.0;
  }
}
BENCHMARK(BM_EncodeAuthenticateWheelCommand);

void BM_VerifyWheelCommand(benchmark::State& state) {
  const SecOcKey key{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
  SecOcSender tx;
  SecOcReceiver rx(ids::kWheelCmd);
  tx.set_key(key);
  rx.set_key(key);
  for (auto _ : state) {
    hal::CanFrame f = encode(WheelCommand{1.0, -1.0, true});
    tx.protect(f);
    benchmark::DoNotOptimize(rx.verify(f));
  }
}
BENCHMARK(BM_VerifyWheelCommand);

void BM_AcceptDecodeWheelFeedback(benchmark::State& state) {
  E2eSender tx(e2e_data_id(ids::kWheelFbLeft));
  std::array<hal::CanFrame, 16> frames{};
  for (std::size_t i = 0; i < frames.size(); ++i) {
    frames[i] = encode(WheelFeedback{static_cast<std::int32_t>(i * 37), 1.0, {}}, Wheel::kLeft);
    tx.protect(frames[i]);
  }
  CanInbox<1> inbox({ids::kWheelFbLeft});
  std::size_t i = 0;
  for (auto _ : state) {
    const RxResult r = inbox.accept(frames[i], static_cast<hal::TimeNs>(i));
    WheelFeedback fb;
    benchmark::DoNotOptimize(decode(frames[i], Wheel::kLeft, fb));
    benchmark::DoNotOptimize(r);
    i = (i + 1) % frames.size();
  }
}
BENCHMARK(BM_AcceptDecodeWheelFeedback);

}  // namespace
}  // namespace parallax::can

BENCHMARK_MAIN();
