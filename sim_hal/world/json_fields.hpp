// Reading one JSON object field by field with errors that name the field's path
// ("obstacles[3].parts[1].radius_m: expected a number, got string"). Internal to the
// world loader; it never throws.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>

namespace parallax::sim::json_fields {

using nlohmann::json;

enum class Need : std::uint8_t { kRequired, kOptional };

// All readers share one error string; after the first error every call is a no-op, so
// the first problem is the one reported.
class ObjectReader {
 public:
  // Fails unless `j` is an object whose keys are all in `allowed` (typos are errors).
  // `what` ("a box part") is added to the unknown-field message when given.
  ObjectReader(const json& j, std::string path, std::initializer_list<const char*> allowed,
               std::string& error, const char* what = nullptr);

  [[nodiscard]] bool ok() const { return error_.empty(); }
  [[nodiscard]] bool has(const char* key) const;
  [[nodiscard]] std::string field(const char* key) const;
  void fail(const std::string& field_path, const std::string& what);

  void number(const char* key, double& out, Need need);
  void integer(const char* key, int& out, Need need);
  void uint64(const char* key, std::uint64_t& out, Need need);
  void text(const char* key, std::string& out, Need need);
  void vec2(const char* key, Eigen::Vector2d& out, Need need);
  // The member if present with the given type; nullptr if absent (error if required) or
  // of another type (error).
  const json* member(const char* key, json::value_t type, Need need);

 private:
  const json* find(const char* key, Need need);

  const json& j_;
  std::string path_;
  std::string& error_;
};

// "[x, y]" as two numbers.
bool read_vec2(const json& j, const std::string& path, Eigen::Vector2d& out, std::string& error);

// Describes a JSON value's type for messages: "string", "array", "number 3.5", ...
std::string describe(const json& j);

}  // namespace parallax::sim::json_fields
