#include "tools/hil/json_lookup.hpp"

#include <cctype>

namespace parallax::hil {

namespace {

const nlohmann::json* at_path(const nlohmann::json& j, const std::string& path) {
  const nlohmann::json* cur = &j;
  std::size_t begin = 0;
  while (true) {
    if (!cur->is_object()) return nullptr;
    const std::size_t dot = path.find('.', begin);
    const std::string key = path.substr(begin, dot == std::string::npos ? dot : dot - begin);
    const auto it = cur->find(key);
    if (it == cur->end()) return nullptr;
    cur = &*it;
    if (dot == std::string::npos) return cur;
    begin = dot + 1;
  }
}

std::optional<double> number_at(const nlohmann::json& j, const std::string& key) {
  const nlohmann::json* v = at_path(j, key);
  if (v == nullptr) return std::nullopt;
  if (v->is_number()) return v->get<double>();
  if (v->is_boolean()) return v->get<bool>() ? 1.0 : 0.0;
  return std::nullopt;
}

}  // namespace

const nlohmann::json* find_any(const nlohmann::json& j, std::initializer_list<const char*> keys) {
  for (const char* k : keys) {
    if (const nlohmann::json* v = at_path(j, k); v != nullptr && !v->is_null()) return v;
  }
  return nullptr;
}

double number_or(const nlohmann::json& j, std::initializer_list<const char*> keys,
                 double fallback) {
  for (const char* k : keys) {
    if (auto v = number_at(j, k)) return *v;
  }
  return fallback;
}

std::optional<double> seconds_of(const nlohmann::json& j, const std::string& base) {
  if (auto v = number_at(j, base + "_s")) return *v;
  if (auto v = number_at(j, base)) return *v;
  if (auto v = number_at(j, base + "_ms")) return *v * 1e-3;
  if (auto v = number_at(j, base + "_us")) return *v * 1e-6;
  if (auto v = number_at(j, base + "_ns")) return *v * 1e-9;
  return std::nullopt;
}

std::optional<double> micros_of(const nlohmann::json& j, const std::string& base) {
  if (auto v = number_at(j, base + "_us")) return *v;
  if (auto v = number_at(j, base)) return *v;
  if (auto v = number_at(j, base + "_ns")) return *v * 1e-3;
  if (auto v = number_at(j, base + "_ms")) return *v * 1e3;
  return std::nullopt;
}

std::string loose_name(const std::string& s) {
  std::string out;
  std::size_t i = 0;
  // An enumerator spelled kSafeStop: drop the k.
  if (s.size() > 1 && s[0] == 'k' && std::isupper(static_cast<unsigned char>(s[1])) != 0) i = 1;
  for (; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (std::isalnum(c) != 0) out.push_back(static_cast<char>(std::tolower(c)));
  }
  return out;
}

}  // namespace parallax::hil
