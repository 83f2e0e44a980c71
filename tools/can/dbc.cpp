#include "tools/can/dbc.hpp"

#include <fstream>
#include <regex>
#include <sstream>

namespace parallax::tools {

const DbcSignal* DbcMessage::signal(const std::string& n) const {
  for (const auto& s : signals) {
    if (s.name == n) return &s;
  }
  return nullptr;
}

std::optional<std::int64_t> DbcMessage::attribute(const std::string& n) const {
  const auto it = attributes.find(n);
  if (it != attributes.end()) return it->second;
  return std::nullopt;
}

const DbcMessage* Dbc::message(std::uint32_t id) const {
  for (const auto& m : messages) {
    if (m.id == id) return &m;
  }
  return nullptr;
}

namespace {

std::vector<std::string> split_list(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream is(s);
  while (std::getline(is, cur, sep)) {
    const auto b = cur.find_first_not_of(" \t");
    const auto e = cur.find_last_not_of(" \t");
    if (b != std::string::npos) out.push_back(cur.substr(b, e - b + 1));
  }
  return out;
}

}  // namespace

DbcParseResult parse_dbc(const std::string& text) {
  static const std::regex kVersion(R"re(^VERSION\s+"([^"]*)")re");
  static const std::regex kNodes(R"(^BU_\s*:(.*)$)");
  static const std::regex kMessage(R"(^BO_\s+(\d+)\s+(\w+)\s*:\s*(\d+)\s+(\w+)\s*$)");
  static const std::regex kSignal(
      R"re(^SG_\s+(\w+)\s*:\s*(\d+)\|(\d+)@([01])([+-])\s*\(([^,]+),([^)]+)\)\s*\[([^|]+)\|([^\]]+)\]\s*"([^"]*)"\s*(.*)$)re");
  static const std::regex kAttrDef(R"re(^BA_DEF_\s+BO_\s+"(\w+)"\s+INT\s+(-?\d+)\s+(-?\d+)\s*;)re");
  static const std::regex kAttrDefault(R"re(^BA_DEF_DEF_\s+"(\w+)"\s+(-?\d+)\s*;)re");
  static const std::regex kAttr(R"re(^BA_\s+"(\w+)"\s+BO_\s+(\d+)\s+(-?\d+)\s*;)re");
  static const std::regex kMsgComment(R"re(^CM_\s+BO_\s+(\d+)\s+"([^"]*)"\s*;)re");
  static const std::regex kValTable(R"re(^VAL_\s+(\d+)\s+(\w+)\s+(.*);\s*$)re");
  static const std::regex kValPair(R"re((-?\d+)\s+"([^"]*)")re");

  Dbc dbc;
  DbcParseResult result;
  std::istringstream in(text);
  std::string raw;
  int lineno = 0;
  DbcMessage* current = nullptr;
  auto fail = [&](const std::string& why) {
    result.error = "line " + std::to_string(lineno) + ": " + why;
    return result;
  };
  while (std::getline(in, raw)) {
    ++lineno;
    const auto b = raw.find_first_not_of(" \t\r");
    if (b == std::string::npos) {
      current = nullptr;
      continue;
    }
    std::string line = raw.substr(b);
    while (!line.empty() && (line.back() == '\r' || line.back() == ' '))
      line.pop_back();
    std::smatch m;
    try {
      if (std::regex_search(line, m, kVersion)) {
        dbc.version = m[1];
      } else if (line.rfind("BU_", 0) == 0 && std::regex_match(line, m, kNodes)) {
        dbc.nodes = split_list(m[1], ' ');
      } else if (line.rfind("BO_ ", 0) == 0) {
        if (!std::regex_match(line, m, kMessage)) return fail("malformed BO_ line");
        DbcMessage msg;
        msg.id = static_cast<std::uint32_t>(std::stoul(m[1]));
        msg.name = m[2];
        msg.dlc = static_cast<unsigned>(std::stoul(m[3]));
        msg.sender = m[4];
        if (msg.dlc > 8) return fail("DLC " + std::to_string(msg.dlc) + " > 8");
        dbc.messages.push_back(msg);
        current = &dbc.messages.back();
      } else if (line.rfind("SG_ ", 0) == 0) {
        if (current == nullptr) return fail("SG_ outside a BO_ block");
        if (!std::regex_match(line, m, kSignal)) return fail("malformed SG_ line");
        DbcSignal s;
        s.name = m[1];
        s.start_bit = static_cast<unsigned>(std::stoul(m[2]));
        s.length = static_cast<unsigned>(std::stoul(m[3]));
        s.little_endian = m[4] == "1";
        s.is_signed = m[5] == "-";
        s.factor = std::stod(m[6]);
        s.offset = std::stod(m[7]);
        s.min = std::stod(m[8]);
        s.max = std::stod(m[9]);
        s.unit = m[10];
        s.receivers = split_list(m[11], ',');
        if (s.length == 0 || s.length > 64) return fail("signal length out of 1..64");
        current->signals.push_back(s);
      } else if (std::regex_search(line, m, kAttrDef)) {
        // definitions carry ranges we do not need beyond the default
      } else if (std::regex_search(line, m, kAttrDefault)) {
        dbc.attribute_defaults[m[1]] = std::stoll(m[2]);
      } else if (std::regex_search(line, m, kAttr)) {
        auto* msg =
            const_cast<DbcMessage*>(dbc.message(static_cast<std::uint32_t>(std::stoul(m[2]))));
        if (msg == nullptr) return fail("BA_ for unknown message " + std::string(m[2]));
        msg->attributes[m[1]] = std::stoll(m[3]);
      } else if (std::regex_search(line, m, kMsgComment)) {
        auto* msg =
            const_cast<DbcMessage*>(dbc.message(static_cast<std::uint32_t>(std::stoul(m[1]))));
        if (msg != nullptr) msg->comment = m[2];
      } else if (std::regex_match(line, m, kValTable)) {
        auto* msg =
            const_cast<DbcMessage*>(dbc.message(static_cast<std::uint32_t>(std::stoul(m[1]))));
        if (msg == nullptr) return fail("VAL_ for unknown message");
        auto* sig = const_cast<DbcSignal*>(msg->signal(m[2]));
        if (sig == nullptr) return fail("VAL_ for unknown signal " + std::string(m[2]));
        const std::string pairs = m[3];
        for (std::sregex_iterator it(pairs.begin(), pairs.end(), kValPair), end; it != end; ++it) {
          sig->value_names[std::stoll((*it)[1])] = (*it)[2];
        }
      }
      // Other sections (NS_, BS_, CM_ "", CM_ SG_) carry nothing the codec depends on.
    } catch (const std::exception& e) {
      return fail(std::string("bad number: ") + e.what());
    }
  }
  for (auto& msg : dbc.messages) {
    for (const auto& [name, value] : dbc.attribute_defaults)
      msg.attributes.try_emplace(name, value);
  }
  result.dbc = std::move(dbc);
  return result;
}

DbcParseResult load_dbc(const std::string& path) {
  std::ifstream f(path);
  if (!f) {
    DbcParseResult r;
    r.error = "cannot open DBC file '" + path + "'";
    return r;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  DbcParseResult r = parse_dbc(ss.str());
  if (!r.dbc) r.error = path + ": " + r.error;
  return r;
}

double dbc_decode(const DbcSignal& s, const std::uint8_t data[8]) {
  // Bit-by-bit walk over the 64-bit frame as the DBC defines it.
  std::uint64_t raw = 0;
  if (s.little_endian) {
    for (unsigned i = 0; i < s.length; ++i) {
      const unsigned p = s.start_bit + i;
      raw |= static_cast<std::uint64_t>((data[p / 8] >> (p % 8)) & 1U) << i;
    }
  } else {
    // Motorola: start bit is the MSB; the frame is read as a big-endian bit stream.
    const unsigned msb_stream = (s.start_bit / 8) * 8 + (7 - s.start_bit % 8);
    for (unsigned i = 0; i < s.length; ++i) {
      const unsigned q = msb_stream + i;  // position in big-endian stream order
      const unsigned byte = q / 8;
      const unsigned bit = 7 - q % 8;
      raw = (raw << 1) | ((data[byte] >> bit) & 1U);
    }
  }
  std::int64_t v = static_cast<std::int64_t>(raw);
  if (s.is_signed && s.length > 0 && s.length < 64 && ((raw >> (s.length - 1)) & 1U) != 0) {
    v = static_cast<std::int64_t>(raw | (~std::uint64_t{0} << s.length));
  }
  return static_cast<double>(v) * s.factor + s.offset;
}

}  // namespace parallax::tools
