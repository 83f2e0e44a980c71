// parallax-latency's evaluation against the budget table: how runs are combined, which
// figure is held to which budget, what is refused, and that the picture is written.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "firmware/exec/timing_budget.hpp"
#include "tools/latency/latency_plot.hpp"
#include "tools/latency/latency_report.hpp"

namespace parallax::latency {
namespace {

using nlohmann::json;

json stat(double p50, double p99, double max) {
  return {{"count", 100}, {"p50_us", p50}, {"p99_us", p99}, {"max_us", max}};
}

// A realtime run whose every figure is `scale` × half its budget.
json run(double scale, double e2e_p99_us) {
  json r;
  r["outcome"] = "goal_reached";
  r["config"] = {{"executive", "threaded"}, {"realtime", "granted"}};
  for (const auto& s : exec::kTimingBudget.stages) {
    const double b = s.host_us * 0.5 * scale;
    if (s.task == exec::BudgetTask::kPerception)
      r["perception"]["stages_real"][s.name] = stat(b * 0.5, b, b * 1.2);
  }
  r["control"]["exec_real"] = stat(50, 100 * scale, 150);
  r["control"]["task"]["exec_firmware_clock"] = stat(50, 100 * scale, 150);
  r["control"]["task"]["response_firmware_clock"] = stat(60, 120, 160);
  r["control"]["task"]["deadline_misses"] = 0;
  r["perception"]["task"]["exec_firmware_clock"] = stat(8000, 12000 * scale, 14000);
  r["perception"]["task"]["response_firmware_clock"] = stat(8000, 12500, 14500);
  r["perception"]["task"]["deadline_misses"] = 1;
  r["end_to_end_latency"] = stat(e2e_p99_us * 0.7, e2e_p99_us, e2e_p99_us * 1.1);
  return r;
}

const nlohmann::ordered_json* stage(const nlohmann::ordered_json& rep, const std::string& name) {
  for (const auto& s : rep["stages"])
    if (s["stage"] == name) return &s;
  return nullptr;
}

TEST(LatencyReport, RunsWithinBudgetPassAndAreCombinedConservatively) {
  const Evaluation ev =
      evaluate({run(1.0, 12000), run(1.5, 14000), run(0.5, 9000)}, {"a", "b", "c"});
  ASSERT_TRUE(ev.error.empty()) << ev.error;
  EXPECT_TRUE(ev.within_budget) << ev.report.dump(2);
  const auto* detect = stage(ev.report, "detect");
  ASSERT_NE(detect, nullptr);
  const double b = 13'100 * 0.5;
  EXPECT_DOUBLE_EQ((*detect)["p99_us"].get<double>(), b * 1.5);        // the largest p99
  EXPECT_DOUBLE_EQ((*detect)["p50_us"].get<double>(), b * 0.5 * 1.0);  // the median p50
  EXPECT_DOUBLE_EQ((*detect)["max_us"].get<double>(), b * 1.5 * 1.2);
  EXPECT_EQ((*detect)["runs"], 3);
  // Beside the host times: the table's x86 and aarch64 counts and the modelled A72 time.
  const exec::StageBudget& table = exec::kTimingBudget.stages[2];
  ASSERT_STREQ(table.name, "detect");
  EXPECT_EQ((*detect)["x86_instructions"], table.measured_ir);
  EXPECT_EQ((*detect)["aarch64_instructions"], table.a72_measured);
  EXPECT_EQ((*detect)["a72_modelled_us"], table.a72_us);
  EXPECT_GT(table.a72_measured, 0U);
  EXPECT_DOUBLE_EQ(ev.report["end_to_end"]["p99_us"].get<double>(), 14000);
  EXPECT_EQ(ev.report["tasks"][1]["deadline_misses"], 3);  // summed over runs
  const double u = ev.report["utilisation_p99_sum"].get<double>();
  EXPECT_NEAR(u, 150.0 / 10'000 + 18'000.0 / 100'000, 1e-9);
  EXPECT_TRUE(ev.report["schedulable"].get<bool>());
}

TEST(LatencyReport, OneStageOverItsBudgetFailsTheCheck) {
  json r = run(1.0, 12000);
  double depth_budget_us = 0.0;
  for (const auto& s : exec::kTimingBudget.stages) {
    if (std::string(s.name) == "depth") depth_budget_us = static_cast<double>(s.host_us);
  }
  ASSERT_GT(depth_budget_us, 0.0);
  r["perception"]["stages_real"]["depth"]["p99_us"] = depth_budget_us + 1.0;
  const Evaluation ev = evaluate({r}, {"a"});
  ASSERT_TRUE(ev.error.empty()) << ev.error;
  EXPECT_FALSE(ev.within_budget);
  EXPECT_FALSE((*stage(ev.report, "depth"))["within_budget"].get<bool>());
  EXPECT_TRUE((*stage(ev.report, "detect"))["within_budget"].get<bool>());
}

TEST(LatencyReport, EndToEndOverFifteenMillisecondsFailsTheCheck) {
  const Evaluation ev = evaluate({run(1.0, 15'001)}, {"a"});
  ASSERT_TRUE(ev.error.empty());
  EXPECT_FALSE(ev.within_budget);
  EXPECT_FALSE(ev.report["end_to_end"]["within_limit"].get<bool>());
  EXPECT_TRUE(evaluate({run(1.0, 15'000)}, {"a"}).within_budget);
}

TEST(LatencyReport, TheControlJobIsHeldToTheTaskBudgetNotTheStage) {
  // The job measured includes the CAN I/O, so 150 µs is over control_cycle's 30 µs but
  // within the control task's budget: reported, not failed.
  const auto task_budget_us = static_cast<double>(exec::kTimingBudget.tasks[0].host_us);
  json r = run(1.0, 12000);
  r["control"]["exec_real"] = stat(100, 150, 190);
  const Evaluation ev = evaluate({r}, {"a"});
  EXPECT_TRUE(ev.within_budget);
  EXPECT_FALSE((*stage(ev.report, "control_cycle"))["checked"].get<bool>());
  r["control"]["task"]["exec_firmware_clock"] = stat(100, task_budget_us + 1, task_budget_us + 50);
  EXPECT_FALSE(evaluate({r}, {"a"}).within_budget);
}

TEST(LatencyReport, LockstepRunsAndForeignFilesAreRefusedByName) {
  json lock = run(1.0, 12000);
  lock["config"]["executive"] = "cyclic";
  Evaluation ev = evaluate({run(1.0, 12000), lock}, {"good.json", "lock.json"});
  EXPECT_NE(ev.error.find("lock.json"), std::string::npos) << ev.error;
  EXPECT_NE(ev.error.find("realtime"), std::string::npos) << ev.error;
  ev = evaluate({json{{"outcome", "x"}}}, {"other.json"});
  EXPECT_NE(ev.error.find("other.json"), std::string::npos) << ev.error;
  EXPECT_FALSE(evaluate({}, {}).error.empty());
}

TEST(LatencyReport, AConditionalStageMayBeAbsentButIsCheckedWhenReported) {
  const exec::StageBudget* cond = nullptr;
  for (const auto& s : exec::kTimingBudget.stages) {
    if (s.conditional) cond = &s;
  }
  ASSERT_NE(cond, nullptr);
  EXPECT_STREQ(cond->name, "local_map");
  json r = run(1.0, 12000);
  r["perception"]["stages_real"].erase(cond->name);  // a policy without the grid
  Evaluation ev = evaluate({r}, {"a"});
  ASSERT_TRUE(ev.error.empty()) << ev.error;
  EXPECT_TRUE(ev.within_budget) << ev.report.dump(2);
  EXPECT_FALSE((*stage(ev.report, cond->name))["checked"].get<bool>());
  r["perception"]["stages_real"][cond->name] = stat(10, cond->host_us + 1.0, cond->host_us + 5.0);
  ev = evaluate({r}, {"a"});
  EXPECT_FALSE(ev.within_budget);
  EXPECT_TRUE((*stage(ev.report, cond->name))["checked"].get<bool>());
  EXPECT_FALSE((*stage(ev.report, cond->name))["within_budget"].get<bool>());
}

TEST(LatencyReport, MissingStagesAreNotWithinBudget) {
  json r = run(1.0, 12000);
  r["perception"]["stages_real"].erase("rectify");
  const Evaluation ev = evaluate({r}, {"a"});
  ASSERT_TRUE(ev.error.empty());
  EXPECT_FALSE(ev.within_budget);
  EXPECT_TRUE((*stage(ev.report, "rectify"))["p99_us"].is_null());
}

TEST(LatencyReport, WritesThePicture) {
  const Evaluation ev = evaluate({run(1.0, 12000)}, {"a"});
  std::filesystem::create_directories(PARALLAX_LATENCY_OUT);
  const std::string png = std::string(PARALLAX_LATENCY_OUT) + "/latency.png";
  std::filesystem::remove(png);
  EXPECT_EQ(write_latency_plot(ev.report, png), "");
  EXPECT_GT(std::filesystem::file_size(png), 1000U);
}

// The budget docs' one table: a row per stage with the host's p50/p99 from the runs, both
// instruction counts and the modelled A72 time from the budget table, the budget and the
// verdict; an over-budget stage says so; the load average when the run recorded it.
TEST(LatencyReport, MarkdownTableHasOneRowPerStageWithEveryColumn) {
  json r = run(1.0, 12000);
  r["perception"]["stages_real"]["state"] = stat(10, 2 * exec::kTimingBudget.stages[5].host_us, 99);
  Evaluation ev = evaluate({r}, {"a"});
  ev.report["machine"] = {{"loadavg_1min_start", 7.5}, {"loadavg_1min_end", 8.25}, {"cpus", 2}};
  const std::string md = markdown_table(ev.report);
  for (const auto& s : exec::kTimingBudget.stages) {
    const std::string row = std::string("| ") + s.name + " | ";
    EXPECT_NE(md.find(row), std::string::npos) << s.name;
  }
  // detect: its x86-64 and aarch64 counts, digits grouped, and the modelled A72 time.
  const exec::StageBudget& detect = exec::kTimingBudget.stages[2];
  ASSERT_STREQ(detect.name, "detect");
  std::string ir = std::to_string(detect.measured_ir);
  for (int i = static_cast<int>(ir.size()) - 3; i > 0; i -= 3)
    ir.insert(static_cast<std::size_t>(i), " ");
  EXPECT_NE(md.find(ir), std::string::npos) << md;
  char a72[32];
  std::snprintf(a72, sizeof a72, "%.2f ms", detect.a72_us / 1000.0);
  EXPECT_NE(md.find(a72), std::string::npos) << md;
  ASSERT_STREQ(exec::kTimingBudget.stages[5].name, "state");
  const std::size_t state_row = md.find("| state | ");
  EXPECT_NE(md.find("**OVER**", state_row), std::string::npos);
  EXPECT_LT(md.find("**OVER**", state_row), md.find("| policy | "));
  EXPECT_NE(md.find("| end to end (frame → WHEEL_CMD) | "), std::string::npos);
  EXPECT_NE(md.find("load average 7.50 (start) to 8.25 (end) on 2 CPUs"), std::string::npos);
}

}  // namespace
}  // namespace parallax::latency
