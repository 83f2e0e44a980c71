// Lenient lookups in JSON written by other programs: the first of several keys (each may
// be a dotted path "a.b.c"), numbers with a default, and times in any unit.
#pragma once

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace parallax::hil {

// The value at the first key (or dotted path) present in j, or null.
const nlohmann::json* find_any(const nlohmann::json& j, std::initializer_list<const char*> keys);
// The first numeric value among keys (booleans count as 0/1), else fallback.
double number_or(const nlohmann::json& j, std::initializer_list<const char*> keys, double fallback);
// A time named base in seconds: base_s, base, base_ms, base_us or base_ns.
std::optional<double> seconds_of(const nlohmann::json& j, const std::string& base);
// A duration named base in microseconds: base_us, base, base_ns or base_ms.
std::optional<double> micros_of(const nlohmann::json& j, const std::string& base);
// "SAFE_STOP", "kSafeStop", "safe-stop" → "safestop": state names compared loosely.
std::string loose_name(const std::string& s);

}  // namespace parallax::hil
