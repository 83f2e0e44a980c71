#include "sim_hal/world/json_fields.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

namespace parallax::sim::json_fields {

std::string describe(const json& j) {
  if (j.is_number() || j.is_boolean()) return std::string(j.type_name()) + " " + j.dump();
  return j.type_name();
}

ObjectReader::ObjectReader(const json& j, std::string path,
                           std::initializer_list<const char*> allowed, std::string& error,
                           const char* what)
    : j_(j), path_(std::move(path)), error_(error) {
  if (!ok()) return;
  if (!j_.is_object()) {
    fail(path_.empty() ? "(top level)" : path_, "expected an object, got " + describe(j_));
    return;
  }
  for (const auto& item : j_.items()) {
    const bool known =
        std::any_of(allowed.begin(), allowed.end(), [&](const char* k) { return item.key() == k; });
    if (!known) {
      fail(field(item.key().c_str()),
           what == nullptr ? "unknown field" : std::string("not a field of ") + what);
      return;
    }
  }
}

bool ObjectReader::has(const char* key) const {
  return j_.is_object() && j_.contains(key);
}

std::string ObjectReader::field(const char* key) const {
  return path_.empty() ? std::string(key) : path_ + "." + key;
}

void ObjectReader::fail(const std::string& field_path, const std::string& what) {
  if (error_.empty()) error_ = field_path + ": " + what;
}

const json* ObjectReader::find(const char* key, Need need) {
  if (!ok()) return nullptr;
  const auto it = j_.find(key);
  if (it == j_.end()) {
    if (need == Need::kRequired) fail(field(key), "missing");
    return nullptr;
  }
  return &*it;
}

void ObjectReader::number(const char* key, double& out, Need need) {
  const json* v = find(key, need);
  if (v == nullptr) return;
  if (!v->is_number()) return fail(field(key), "expected a number, got " + describe(*v));
  out = v->get<double>();
}

void ObjectReader::integer(const char* key, int& out, Need need) {
  const json* v = find(key, need);
  if (v == nullptr) return;
  if (v->is_number_unsigned()) {
    const auto u = v->get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
      return fail(field(key), "integer out of range, got " + v->dump());
    }
    out = static_cast<int>(u);
    return;
  }
  if (v->is_number_integer()) {
    const auto s = v->get<std::int64_t>();
    if (s < std::numeric_limits<int>::min() || s > std::numeric_limits<int>::max()) {
      return fail(field(key), "integer out of range, got " + v->dump());
    }
    out = static_cast<int>(s);
    return;
  }
  fail(field(key), "expected an integer, got " + describe(*v));
}

void ObjectReader::uint64(const char* key, std::uint64_t& out, Need need) {
  const json* v = find(key, need);
  if (v == nullptr) return;
  if (v->is_number_unsigned()) {
    out = v->get<std::uint64_t>();
    return;
  }
  fail(field(key), "expected a non-negative integer, got " + describe(*v));
}

void ObjectReader::text(const char* key, std::string& out, Need need) {
  const json* v = find(key, need);
  if (v == nullptr) return;
  if (!v->is_string()) return fail(field(key), "expected a string, got " + describe(*v));
  out = v->get<std::string>();
}

void ObjectReader::vec2(const char* key, Eigen::Vector2d& out, Need need) {
  const json* v = find(key, need);
  if (v == nullptr) return;
  read_vec2(*v, field(key), out, error_);
}

const json* ObjectReader::member(const char* key, json::value_t type, Need need) {
  const json* v = find(key, need);
  if (v == nullptr) return nullptr;
  if (v->type() != type) {
    const char* want = type == json::value_t::array ? "an array" : "an object";
    fail(field(key), std::string("expected ") + want + ", got " + describe(*v));
    return nullptr;
  }
  return v;
}

bool read_vec2(const json& j, const std::string& path, Eigen::Vector2d& out, std::string& error) {
  if (!error.empty()) return false;
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number()) {
    std::string got = describe(j);
    if (j.is_array()) got = "an array of " + std::to_string(j.size()) + " values";
    if (j.is_array() && j.size() == 2) got = "[" + describe(j[0]) + ", " + describe(j[1]) + "]";
    error = path + ": expected [x, y] (two numbers), got " + got;
    return false;
  }
  out = {j[0].get<double>(), j[1].get<double>()};
  return true;
}

}  // namespace parallax::sim::json_fields
