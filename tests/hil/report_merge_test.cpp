// The HIL report merger: fixed field names from the simulator's and the firmware's
// reports, nulls (never zeros) for what the firmware did not report, path ratio, and
// the SAFE_STOP delay after the simulator went away.
#include "tools/hil/report_merge.hpp"

#include <gtest/gtest.h>

#include <csignal>

namespace {

using nlohmann::json;
using parallax::hil::MissionInfo;

json sim_report() {
  return json::parse(R"({
    "world": "paper6x6", "outcome": "goal", "time_s": 21.5, "path_length_m": 7.7,
    "shortest_path_m": 7.0, "path_ratio": 1.1, "min_clearance_m": 0.31,
    "final_goal_distance_m": 0.2, "can_frames_logged": 12000,
    "motor_controllers": {"left": {"commands_rejected": 2}, "right": {"commands_rejected": 1}}
  })");
}

json firmware_report() {
  return json::parse(R"({
    "counters": {"deadline_misses": 0, "dropped_frames": 4, "heap_allocs_after_init": 0,
                 "e2e_errors": 3},
    "latency": {"detect": {"p50_ns": 8000000, "p99_ns": 9500000, "max_ns": 12000000},
                "policy": {"p50_us": 5, "p99_us": 9, "max_us": 20}},
    "e2e_latency": {"p50_ns": 15000000, "p99_ns": 21000000, "max_ns": 25000000, "count": 200},
    "supervisor": {"state": "SAFE_STOP",
                   "transitions": [{"t_ns": 0, "from": "BOOT", "to": "READY", "cause": "boot_ok"},
                                   {"t_ns": 10000000, "from": "READY", "to": "RUN", "cause": "start"},
                                   {"t_ns": 3020000000, "from": "RUN", "to": "SAFE_STOP",
                                    "cause": "clock_lost"}]},
    "last_time_ns": 3000000000
  })");
}

MissionInfo info() {
  MissionInfo i;
  i.world = "paper6x6";
  i.world_name = "paper6x6";
  i.clock = "lockstep";
  i.can = "udp:t";
  i.firmware_kind = "parallax-fw";
  i.shortest_path_m = 7.0;
  i.wall_s = 43.0;
  return i;
}

TEST(PathRatio, DrivenOverShortest) {
  EXPECT_DOUBLE_EQ(parallax::hil::path_ratio(7.7, 7.0), 1.1);
  EXPECT_DOUBLE_EQ(parallax::hil::path_ratio(7.0, 7.0), 1.0);
}

TEST(PathRatio, NoShortestPathGivesZeroNotInfinity) {
  EXPECT_EQ(parallax::hil::path_ratio(3.0, 0.0), 0.0);
  EXPECT_EQ(parallax::hil::path_ratio(3.0, -1.0), 0.0);
}

TEST(ReportMerge, TakesGroundTruthFromTheSimulator) {
  const auto r = parallax::hil::merge_reports(sim_report(), firmware_report(), info());
  EXPECT_EQ(r["outcome"], "goal");
  EXPECT_DOUBLE_EQ(r["time_s"].get<double>(), 21.5);
  EXPECT_DOUBLE_EQ(r["path_length_m"].get<double>(), 7.7);
  EXPECT_DOUBLE_EQ(r["path_ratio"].get<double>(), 1.1);
  EXPECT_DOUBLE_EQ(r["min_clearance_m"].get<double>(), 0.31);
  EXPECT_EQ(r["can_frames"], 12000);
  EXPECT_EQ(r["world"], "paper6x6");
  EXPECT_EQ(r["clock"], "lockstep");
  EXPECT_EQ(r["can"], "udp:t");
  EXPECT_DOUBLE_EQ(r["realtime_factor"].get<double>(), 21.5 / 43.0);
}

TEST(ReportMerge, CollisionsAreCountedWithTheirFault) {
  const auto goal = parallax::hil::merge_reports(sim_report(), firmware_report(), info());
  EXPECT_EQ(goal["collisions"], 0);
  EXPECT_EQ(goal["collisions_at_fault"], 0);
  EXPECT_TRUE(goal["collision_at_fault"].is_null());
  json hit = sim_report();
  hit["outcome"] = "collision";
  hit["collision_at_fault"] = false;
  const auto walked_into = parallax::hil::merge_reports(hit, firmware_report(), info());
  EXPECT_EQ(walked_into["collisions"], 1);
  EXPECT_EQ(walked_into["collisions_at_fault"], 0);
  EXPECT_EQ(walked_into["collision_at_fault"], false);
  hit["collision_at_fault"] = true;
  const auto drove_into = parallax::hil::merge_reports(hit, firmware_report(), info());
  EXPECT_EQ(drove_into["collisions_at_fault"], 1);
  EXPECT_EQ(drove_into["collision_at_fault"], true);
  hit.erase("collision_at_fault");  // a simulator that does not classify: unknown, not 0
  const auto unknown = parallax::hil::merge_reports(hit, firmware_report(), info());
  EXPECT_EQ(unknown["collisions"], 1);
  EXPECT_TRUE(unknown["collisions_at_fault"].is_null());
}

TEST(ReportMerge, ThePlannersShortestPathWinsOverTheSimulatorsCopy) {
  auto i = info();
  i.shortest_path_m = 5.5;
  const auto r = parallax::hil::merge_reports(sim_report(), firmware_report(), i);
  EXPECT_DOUBLE_EQ(r["path_ratio"].get<double>(), 7.7 / 5.5);
  i.shortest_path_m = -1.0;  // unknown: the simulator's value
  EXPECT_DOUBLE_EQ(
      parallax::hil::merge_reports(sim_report(), firmware_report(), i)["path_ratio"].get<double>(),
      1.1);
}

TEST(ReportMerge, FirmwareCountersAndCanErrorsFromBothEnds) {
  const auto r = parallax::hil::merge_reports(sim_report(), firmware_report(), info());
  EXPECT_EQ(r["deadline_misses"], 0);
  EXPECT_EQ(r["dropped_frames"], 4);
  EXPECT_EQ(r["heap_allocs_after_init"], 0);
  EXPECT_EQ(r["can_errors"], 3 + 3);  // firmware E2E errors + motor controllers' rejections
  EXPECT_TRUE(r["missing_from_firmware"].empty()) << r["missing_from_firmware"].dump();
}

TEST(ReportMerge, LatenciesInMicrosecondsWhateverTheFirmwaresUnit) {
  const auto r = parallax::hil::merge_reports(sim_report(), firmware_report(), info());
  EXPECT_EQ(r["latency_us"]["detect"]["p50"], 8000);
  EXPECT_EQ(r["latency_us"]["detect"]["max"], 12000);
  EXPECT_EQ(r["latency_us"]["policy"]["p99"], 9);
  EXPECT_EQ(r["e2e_latency_us"]["p50"], 15000);
  EXPECT_EQ(r["e2e_latency_us"]["p99"], 21000);
  EXPECT_EQ(r["e2e_latency_us"]["max"], 25000);
}

TEST(ReportMerge, WithoutAFirmwareReportTheFirmwareFieldsAreNullNotZero) {
  const auto r = parallax::hil::merge_reports(sim_report(), nullptr, info());
  for (const char* k :
       {"deadline_misses", "dropped_frames", "heap_allocs_after_init", "e2e_latency_us"}) {
    ASSERT_TRUE(r.contains(k)) << k;
    EXPECT_TRUE(r[k].is_null()) << k;
  }
  EXPECT_EQ(r["can_errors"], 3);  // what the motor controllers saw is still known
  EXPECT_EQ(r["missing_from_firmware"], "no report");
}

TEST(ReportMerge, AnIncompleteFirmwareReportNamesWhatIsMissing) {
  const auto r = parallax::hil::merge_reports(
      sim_report(), json::parse(R"({"deadline_misses": 2, "tasks": []})"), info());
  EXPECT_EQ(r["deadline_misses"], 2);
  EXPECT_TRUE(r["dropped_frames"].is_null());
  const auto missing = r["missing_from_firmware"].dump();
  EXPECT_NE(missing.find("dropped_frames"), std::string::npos);
  EXPECT_NE(missing.find("e2e_latency_us"), std::string::npos);
  EXPECT_EQ(missing.find("deadline_misses"), std::string::npos);
}

TEST(ReportMerge, PerTaskDeadlineMissesAreSummed) {
  const auto fw = json::parse(
      R"({"tasks": [{"name": "control", "deadline_misses": 1}, {"name": "perception", "deadline_misses": 2}]})");
  EXPECT_EQ(parallax::hil::merge_reports(sim_report(), fw, info())["deadline_misses"], 3);
}

TEST(ReportMerge, StoppingTheRunOverridesTheSimulatorsOutcome) {
  auto i = info();
  i.stopped_by = "wall_timeout";
  EXPECT_EQ(parallax::hil::merge_reports(sim_report(), firmware_report(), i)["outcome"],
            "wall_timeout");
  EXPECT_EQ(parallax::hil::merge_reports(nullptr, nullptr, info())["outcome"], "sim_failed");
}

// A firmware that reached the goal and then died of a segmentation fault (in its teardown, as
// parallax-fw once did after DDS missions) has crashed; one that a stop killed has not.
TEST(ReportMerge, AFaultSignalIsACrashEvenAfterTheGoal) {
  auto i = info();
  i.sim_exit = 0;
  i.firmware_exit = 128 + SIGSEGV;
  EXPECT_EQ(parallax::hil::merge_reports(sim_report(), firmware_report(), i)["outcome"],
            "firmware_crashed");
  i.firmware_exit = 128 + SIGABRT;
  EXPECT_EQ(parallax::hil::merge_reports(sim_report(), firmware_report(), i)["outcome"],
            "firmware_crashed");
  i.firmware_exit = 128 + SIGKILL;
  EXPECT_EQ(parallax::hil::merge_reports(sim_report(), firmware_report(), i)["outcome"], "goal");
  i.firmware_exit = 0;
  i.sim_exit = 128 + SIGBUS;
  EXPECT_EQ(parallax::hil::merge_reports(sim_report(), firmware_report(), i)["outcome"],
            "sim_crashed");
}

TEST(ReportMerge, SupervisorTransitionsInSecondsAndTheFinalState) {
  const auto r = parallax::hil::merge_reports(sim_report(), firmware_report(), info());
  const auto& t = r["supervisor"]["transitions"];
  ASSERT_EQ(t.size(), 3U);
  EXPECT_DOUBLE_EQ(t[2]["t_s"].get<double>(), 3.02);
  EXPECT_EQ(t[2]["to"], "SAFE_STOP");
  EXPECT_EQ(t[2]["cause"], "clock_lost");
  EXPECT_EQ(r["supervisor"]["final_state"], "SAFE_STOP");
}

TEST(ReportMerge, SafeStopDelayAfterTheSimulatorWasKilled) {
  auto i = info();
  i.stopped_by = "sim_killed";
  i.sim_killed_at_s = 3.005;
  const auto r = parallax::hil::merge_reports(nullptr, firmware_report(), i);
  EXPECT_EQ(r["outcome"], "sim_killed");
  EXPECT_DOUBLE_EQ(r["sim_killed"]["last_seen_s"].get<double>(), 3.0);  // the firmware's own
  EXPECT_NEAR(r["sim_killed"]["safe_stop_delay_s"].get<double>(), 0.02, 1e-9);
  EXPECT_EQ(r["sim_killed"]["safe_state"], "SAFE_STOP");
}

TEST(ReportMerge, AFaultAfterTheKillIsASafeStateButNotASafeStop) {
  auto fw = firmware_report();
  fw["supervisor"]["transitions"][2]["to"] = "FAULT";
  auto i = info();
  i.sim_killed_at_s = 3.0;
  const auto r = parallax::hil::merge_reports(nullptr, fw, i);
  EXPECT_TRUE(r["sim_killed"]["safe_stop_delay_s"].is_null());
  EXPECT_EQ(r["sim_killed"]["safe_state"], "FAULT");
  EXPECT_NEAR(r["sim_killed"]["safe_state_delay_s"].get<double>(), 0.02, 1e-9);
}

TEST(ReportMerge, ParallaxFwLayout) {
  // The layout parallax-fw writes (firmware/main/fw_report.cpp), abridged.
  const auto fw = json::parse(R"({
    "outcome": "sim_ended", "heap": {"allocations_after_init": 0},
    "supervisor": {"final_state": "RUN", "transitions": 2,
                   "history": [{"t_s": 0.01, "from": "BOOT", "to": "READY", "cause": "boot_ok"},
                               {"t_s": 0.02, "from": "READY", "to": "RUN", "cause": "start"}]},
    "control": {"send_errors": 1, "task": {"deadline_misses": 2}},
    "can": {"bad_frame": 1, "e2e_rejected": 3, "bus_io_errors": 0},
    "e2e_errors": 3,
    "end_to_end_latency": {"count": 60, "p50_us": 10092.5, "p99_us": 20000, "max_us": 20000},
    "perception": {"dropped_late": 4, "skipped_by_camera": 1, "task": {"deadline_misses": 1},
                   "stages_real": {"detect": {"p50_us": 5308, "p99_us": 20544, "max_us": 20544}}}
  })");
  const auto r = parallax::hil::merge_reports(sim_report(), fw, info());
  EXPECT_EQ(r["deadline_misses"], 3);
  EXPECT_EQ(r["dropped_frames"], 5);
  EXPECT_EQ(r["heap_allocs_after_init"], 0);
  EXPECT_EQ(r["can_errors_detail"]["firmware"], 3 + 1 + 1);  // e2e + bad frame + send error
  EXPECT_EQ(r["latency_us"]["detect"]["p99"], 20544);
  EXPECT_DOUBLE_EQ(r["e2e_latency_us"]["p50"].get<double>(), 10092.5);
  ASSERT_EQ(r["supervisor"]["transitions"].size(), 2U);
  EXPECT_EQ(r["supervisor"]["transitions"][1]["to"], "RUN");
  EXPECT_EQ(r["supervisor"]["final_state"], "RUN");
  EXPECT_EQ(r["firmware_outcome"], "sim_ended");
  EXPECT_TRUE(r["missing_from_firmware"].empty()) << r["missing_from_firmware"].dump();
}

TEST(SafeStopDelay, NoneWhenTheFirmwareNeverStopped) {
  const json t = json::parse(R"([{"t_s": 1.0, "to": "RUN"}, {"t_s": 5.0, "to": "DEGRADED"}])");
  EXPECT_LT(parallax::hil::safe_stop_delay_s(t, 0.0, 4.9), 0.0);
}

TEST(SafeStopDelay, StateNamesAreComparedLoosely) {
  for (const char* name : {"SAFE_STOP", "kSafeStop", "safe-stop"}) {
    const json t = json::array({{{"t_s", 2.01}, {"to", name}}});
    EXPECT_NEAR(parallax::hil::safe_stop_delay_s(t, 1.5, 2.0), 0.01, 1e-12) << name;
  }
}

TEST(SafeStopDelay, AnEarlierSafeStopIsNotTheOneAfterTheKill) {
  const json t = json::parse(
      R"([{"t_s": 0.5, "to": "SAFE_STOP"}, {"t_s": 0.6, "to": "READY"}, {"t_s": 4.05, "to": "SAFE_STOP"}])");
  EXPECT_NEAR(parallax::hil::safe_stop_delay_s(t, 3.5, 4.0), 0.05, 1e-12);
}

}  // namespace
