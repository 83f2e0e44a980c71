#include "tools/hil/json_lines.hpp"

namespace parallax::hil {

std::vector<nlohmann::json> JsonLinesTail::read_new(bool finished) {
  std::vector<nlohmann::json> out;
  if (!in_.is_open()) {
    in_.open(path_);
    if (!in_.is_open()) return out;
  }
  in_.clear();  // a previous read hit the end; the writer may have appended since
  char buf[8192];
  std::string chunk;
  while (in_.read(buf, sizeof(buf)) || in_.gcount() > 0) {
    chunk.append(buf, static_cast<std::size_t>(in_.gcount()));
    if (in_.eof()) break;
  }
  partial_ += chunk;
  if (finished && !partial_.empty() && partial_.back() != '\n') partial_ += '\n';
  std::size_t begin = 0;
  for (std::size_t nl = partial_.find('\n'); nl != std::string::npos;
       nl = partial_.find('\n', begin)) {
    const std::string line = partial_.substr(begin, nl - begin);
    begin = nl + 1;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded()) {
      ++bad_lines_;
    } else {
      out.push_back(std::move(j));
    }
  }
  partial_.erase(0, begin);
  return out;
}

std::vector<nlohmann::json> read_json_lines(const std::string& path, std::uint64_t* bad_lines) {
  JsonLinesTail tail(path);
  auto lines = tail.read_new(true);
  if (bad_lines != nullptr) *bad_lines = tail.bad_lines();
  return lines;
}

}  // namespace parallax::hil
