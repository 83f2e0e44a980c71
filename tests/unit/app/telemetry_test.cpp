// The telemetry path: the SPSC queue drops (and counts) instead of blocking, keeps order
// across threads, and the JSON-lines sink writes one parsable line per record without
// allocating.
#include <gtest/gtest.h>
#include <printf.h>

#include <unistd.h>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include "firmware/core/heap_monitor.hpp"
#include "firmware/exec/safety_supervisor.hpp"
#include "firmware/telemetry/jsonl_sink.hpp"
#include "firmware/telemetry/telemetry_drain.hpp"
#include "firmware/telemetry/telemetry_queue.hpp"
#include "firmware/telemetry/telemetry_sink.hpp"

namespace parallax::telemetry {
namespace {

TEST(SpscQueue, FullQueueDropsAndCountsInsteadOfBlocking) {
  SpscQueue<int, 4> q;
  for (int i = 0; i < 4; ++i)
    EXPECT_TRUE(q.try_push(i));
  EXPECT_FALSE(q.try_push(99));
  EXPECT_EQ(q.dropped(), 1U);
  int v = -1;
  ASSERT_TRUE(q.try_pop(v));
  EXPECT_EQ(v, 0);
  EXPECT_TRUE(q.try_push(4));
  for (int want = 1; want <= 4; ++want) {
    ASSERT_TRUE(q.try_pop(v));
    EXPECT_EQ(v, want);
  }
  EXPECT_FALSE(q.try_pop(v));
}

TEST(SpscQueue, KeepsOrderBetweenTwoThreads) {
  static SpscQueue<std::uint64_t, 64> q;
  constexpr std::uint64_t kN = 200000;
  std::thread producer([] {
    for (std::uint64_t i = 0; i < kN;) {
      if (q.try_push(i)) ++i;
    }
  });
  std::uint64_t next = 0;
  bool in_order = true;
  while (next < kN) {
    std::uint64_t v = 0;
    if (q.try_pop(v)) {
      in_order = in_order && v == next;
      ++next;
    }
  }
  producer.join();
  EXPECT_TRUE(in_order);
}

TEST(JsonlSink, WritesOneLinePerRecordThroughTheDrain) {
  const std::string path = "/tmp/parallax-telemetry-" + std::to_string(getpid()) + ".jsonl";
  auto queue = std::make_unique<TelemetryQueue>();
  JsonlSink sink;
  ASSERT_TRUE(sink.open(path.c_str()));
  TelemetryRecord r;
  r.kind = RecordKind::kDecision;
  r.decision.sequence = 3;
  r.decision.detections_kept = 1;
  r.decision.detections[0].class_id = 2;
  ASSERT_TRUE(queue->try_push(r));
  r.kind = RecordKind::kTransition;
  ASSERT_TRUE(queue->try_push(r));
  r.kind = RecordKind::kDiagnostics;
  ASSERT_TRUE(queue->try_push(r));
  TelemetryDrain drain(*queue, sink);
  drain.start();
  drain.stop();
  EXPECT_EQ(drain.written(), 3U);
  std::ifstream in(path);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) {
    ++lines;
    EXPECT_EQ(line.front(), '{');
    EXPECT_EQ(line.back(), '}');
  }
  EXPECT_EQ(lines, 3);
  std::remove(path.c_str());
}

// A sink that counts what reaches it.
struct CountingSink final : TelemetrySink {
  void write(const TelemetryRecord&) override { ++writes; }
  void flush() override { ++flushes; }
  void poll() override { ++polls; }
  int writes = 0, flushes = 0, polls = 0;
};

// The owner stops the drain, then the drain's destructor runs: only the first stop touches
// the sink (parallax-fw's DDS sink reads the board's clock in poll(), and the board may be
// gone by the time the destructor runs).
TEST(TelemetryDrain, OnlyTheFirstStopTouchesTheSink) {
  auto queue = std::make_unique<TelemetryQueue>();
  CountingSink sink;
  {
    TelemetryDrain drain(*queue, sink);
    drain.start();
    ASSERT_TRUE(queue->try_push(TelemetryRecord{}));
    drain.stop();
    EXPECT_EQ(sink.writes, 1);
    EXPECT_EQ(sink.flushes, 1);
    const int polls = sink.polls;
    EXPECT_GE(polls, 1);
    ASSERT_TRUE(queue->try_push(TelemetryRecord{}));  // too late: nobody drains it
    drain.stop();
    EXPECT_EQ(sink.polls, polls);
    EXPECT_EQ(sink.writes, 1);
    sink.polls = -100;  // the destructor must not poll either
  }
  EXPECT_EQ(sink.polls, -100);
  EXPECT_EQ(sink.flushes, 1);
}

// One decision line as the sink writes it.
std::string decision_line(const TelemetryRecord& r) {
  const std::string path = "/tmp/parallax-telemetry-line-" + std::to_string(getpid()) + ".jsonl";
  std::string line;
  {
    JsonlSink sink;
    EXPECT_TRUE(sink.open(path.c_str()));
    sink.write(r);
  }
  std::ifstream in(path);
  std::getline(in, line);
  std::remove(path.c_str());
  return line;
}

// Without the person tracker the line ends as it always did (the plan is the last field); with
// it, the live tracks follow as "people", odometry frame, and what the tracker refused so
// far, per reason, as "people_refused".
TEST(JsonlSink, DecisionCarriesTheTracksOnlyWhenTheTrackerRuns) {
  TelemetryRecord r;
  r.kind = RecordKind::kDecision;
  const std::string plain = decision_line(r);
  EXPECT_EQ(plain.find("people"), std::string::npos) << plain;
  const std::string tail = "\"subgoal\":false,\"plan\":\"no_map\"}";
  ASSERT_GE(plain.size(), tail.size());
  EXPECT_EQ(plain.substr(plain.size() - tail.size()), tail) << plain;

  r.decision.people_tracked = true;
  EXPECT_NE(decision_line(r).find(",\"people\":[],\"people_refused\":{\"nonfinite_depth\":0,"
                                  "\"out_of_range\":0,\"at_capacity\":0,\"jumps\":0}}"),
            std::string::npos)
      << decision_line(r);
  r.decision.people_refused = {3, 1, 2, 5};
  EXPECT_NE(decision_line(r).find("\"people_refused\":{\"nonfinite_depth\":3,"
                                  "\"out_of_range\":1,\"at_capacity\":2,\"jumps\":5}}"),
            std::string::npos)
      << decision_line(r);

  r.decision.people_kept = 2;
  r.decision.people[0] = {7, 1.25F, -0.5F, 0.8F, -0.1F, 0.12F, true};
  r.decision.people[1] = {9, 3.0F, 2.0F, 0.0F, 0.0F, 0.4F, false};
  r.decision.people[2] = {11, 9.0F, 9.0F, 0.0F, 0.0F, 0.4F, true};  // not kept: not written
  const std::string with = decision_line(r);
  EXPECT_EQ(with.substr(0, with.find(",\"people\"")), plain.substr(0, plain.size() - 1));
  EXPECT_NE(with.find("\"people\":[{\"id\":7,\"x\":1.250,\"y\":-0.500,\"vx\":0.800,"
                      "\"vy\":-0.100,\"sigma\":0.120,\"confirmed\":true},{\"id\":9,"
                      "\"x\":3.000,\"y\":2.000,\"vx\":0.000,\"vy\":0.000,\"sigma\":0.400,"
                      "\"confirmed\":false}],\"people_refused\":"),
            std::string::npos)
      << with;
  EXPECT_EQ(with.find("\"id\":11"), std::string::npos);
}

// A printf hook, as libquadmath registers one when it is loaded (parallax-fw loads it through
// OpenCV, LAPACK and libgfortran): from then on glibc formats every printf-family call on its
// positional slow path, which mallocs a 2 KB scratch buffer for a format of more than about
// 14 conversions. Registered here too so that the test does not depend on what this binary
// happens to link. The conversion ('Y') is one no code uses.
int unused_printf_hook(FILE* /*stream*/, const printf_info* /*info*/, const void* const* /*args*/) {
  return 0;
}
int unused_printf_arginfo(const printf_info* /*info*/, std::size_t n, int* argtypes,
                          int* /*size*/) {
  if (n > 0) argtypes[0] = PA_INT;
  return 1;
}

// Every kind of line, with the most a decision line carries (the motion state, all
// detections, all people), is written without a heap allocation once the sink is open: the
// drain thread writes a diagnostics line every second of the mission, and each one used to
// allocate (parallax-fw's "heap allocations after init" grew by one per second).
TEST(JsonlSink, WritingAnyLineAllocatesNothing) {
  ASSERT_TRUE(core::heap_monitor_active());
  ASSERT_EQ(register_printf_specifier('Y', unused_printf_hook, unused_printf_arginfo), 0);
  const std::string path = "/tmp/parallax-telemetry-heap-" + std::to_string(getpid()) + ".jsonl";
  auto sink = std::make_unique<JsonlSink>();
  ASSERT_TRUE(sink->open(path.c_str()));
  auto r = std::make_unique<TelemetryRecord>();
  r->t_ns = 123'456'789'000;
  r->pose = {1.5, -2.25, 0.75};
  r->diagnostics.control_cycles = 18'446'744'073'709'551'615ULL;
  r->diagnostics.can_errors = 33'000;
  r->diagnostics.e2e_errors = 31'999;
  channels::Decision& d = r->decision;
  d.state_size = static_cast<std::uint8_t>(d.state.size());
  d.detections_kept = static_cast<std::uint8_t>(d.detections.size());
  d.people_tracked = true;
  d.people_kept = static_cast<std::uint8_t>(d.people.size());
  for (auto& p : d.people)
    p = {4'000'000'000U, -1e30F, 1e30F, 0.1F, -0.1F, 0.3F, true};
  const core::HeapRegion region;
  for (int i = 0; i < 100; ++i) {
    for (const RecordKind k :
         {RecordKind::kDiagnostics, RecordKind::kTransition, RecordKind::kDecision}) {
      r->kind = k;
      sink->write(*r);
    }
  }
  EXPECT_EQ(region.allocations(), 0U);
  sink.reset();
  std::ifstream in(path);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) {
    ++lines;
    ASSERT_EQ(line.front(), '{');
    ASSERT_EQ(line.back(), '}');
  }
  EXPECT_EQ(lines, 300);
  std::remove(path.c_str());
}

// The diagnostics line, digit for digit (the text printf gave).
TEST(JsonlSink, DiagnosticsLineIsTheSameTextAsBefore) {
  TelemetryRecord r;
  r.kind = RecordKind::kDiagnostics;
  r.t_ns = 35'410'000'000;
  r.supervisor_state = static_cast<std::uint8_t>(exec::SafetyState::kSafeStop);
  r.pose = {5.49996, -0.00004, -3.14159};
  r.diagnostics = {};
  r.diagnostics.control_cycles = 3542;
  r.diagnostics.can_errors = 33'000;
  r.diagnostics.loop_gaps = 2;
  EXPECT_EQ(decision_line(r),
            "{\"kind\":\"diagnostics\",\"t\":35.4100,\"state\":\"SAFE_STOP\",\"pose\":[5.5000,"
            "-0.0000,-3.1416],\"control_cycles\":3542,\"can_rx\":0,\"can_tx\":0,\"can_errors\":"
            "33000,\"e2e_errors\":0,\"frames\":0,\"frames_dropped_late\":0,\"decisions\":0,"
            "\"telemetry_dropped\":0,\"loop_gaps\":2}");
}

}  // namespace
}  // namespace parallax::telemetry
