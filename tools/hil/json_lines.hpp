// Reading JSON-lines files that another process is still writing (the simulator's
// progress file, the firmware's telemetry): only complete lines are parsed, a partial
// last line waits for the next read. Lines that are not JSON are counted and skipped.
#pragma once

#include <cstdint>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace parallax::hil {

class JsonLinesTail {
 public:
  explicit JsonLinesTail(std::string path) : path_(std::move(path)) {}

  // The objects in the lines completed since the last call (the file may not exist yet).
  // finished: the writer is gone, so an unterminated last line counts too.
  std::vector<nlohmann::json> read_new(bool finished = false);
  [[nodiscard]] std::uint64_t bad_lines() const { return bad_lines_; }

 private:
  std::string path_;
  std::ifstream in_;
  std::string partial_;
  std::uint64_t bad_lines_ = 0;
};

// Every line of a finished file; *bad_lines (if given) counts the unparsable ones.
std::vector<nlohmann::json> read_json_lines(const std::string& path,
                                            std::uint64_t* bad_lines = nullptr);

}  // namespace parallax::hil
