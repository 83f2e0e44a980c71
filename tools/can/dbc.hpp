// A reader for the subset of the Vector DBC format the Parallax bus uses: BU_, BO_, SG_
// (both byte orders, signed/unsigned, factor/offset, limits, unit, receivers), CM_,
// BA_DEF_/BA_ integer message attributes and VAL_ tables. Host-only (tests, tools); the
// firmware uses the constexpr tables in firmware/can/protocol.hpp, and a test proves the
// two agree.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace parallax::tools {

struct DbcSignal {
  std::string name;
  unsigned start_bit = 0;
  unsigned length = 0;
  bool little_endian = true;  // @1
  bool is_signed = false;     // '-'
  double factor = 1.0;
  double offset = 0.0;
  double min = 0.0;
  double max = 0.0;
  std::string unit;
  std::vector<std::string> receivers;
  std::map<std::int64_t, std::string> value_names;  // VAL_
};

struct DbcMessage {
  std::uint32_t id = 0;
  std::string name;
  unsigned dlc = 0;
  std::string sender;
  std::vector<DbcSignal> signals;
  std::map<std::string, std::int64_t> attributes;  // BA_ "Name" BO_ id value;
  std::string comment;

  [[nodiscard]] const DbcSignal* signal(const std::string& n) const;
  // Attribute value, falling back to the BA_DEF_DEF_ default.
  [[nodiscard]] std::optional<std::int64_t> attribute(const std::string& n) const;
};

struct Dbc {
  std::string version;
  std::vector<std::string> nodes;
  std::vector<DbcMessage> messages;
  std::map<std::string, std::int64_t> attribute_defaults;

  [[nodiscard]] const DbcMessage* message(std::uint32_t id) const;
};

struct DbcParseResult {
  std::optional<Dbc> dbc;
  std::string error;  // "line 12: ..." on failure
};

DbcParseResult parse_dbc(const std::string& text);
DbcParseResult load_dbc(const std::string& path);

// Reference decoder, bit by bit from the DBC definition (independent of the firmware's
// kernel): raw → physical.
double dbc_decode(const DbcSignal& s, const std::uint8_t data[8]);

}  // namespace parallax::tools
