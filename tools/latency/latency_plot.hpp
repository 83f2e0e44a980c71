// latency.png: one row per stage, task and the end-to-end latency; p50, p99 and max as
// marks on a log time axis, the budget as a bar behind them (green within, red over).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace parallax::latency {

// report: Evaluation::report. Returns "" or why the PNG could not be written.
std::string write_latency_plot(const nlohmann::ordered_json& report, const std::string& path);

}  // namespace parallax::latency
