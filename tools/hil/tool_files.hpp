// Small file helpers the host tools (parallax-hil, -faults, -soak, -latency) share: where
// their build tree is, and reading another program's JSON output leniently.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

namespace parallax::hil {

// The build tree the running program lives in: …/build/X/tools/<dir>/<program> → …/build/X
// ("." when /proc/self/exe cannot be read).
std::filesystem::path build_root();

// The file parsed as JSON; null when it is missing or not JSON (a program that died wrote
// none, or half of one).
nlohmann::json read_json_file(const std::filesystem::path& path);

}  // namespace parallax::hil
