// The Parallax CAN protocol as constexpr tables, transcribed from parallax.dbc (the single
// source of truth; a test parses the DBC and compares every field of every signal).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "firmware/can/signal.hpp"

namespace parallax::can {

struct MessageSpec {
  std::string_view name;    // DBC message name
  std::string_view prefix;  // DBC signal-name prefix ("WheelCmd" for WheelCmd_Counter)
  std::uint32_t id;
  std::uint8_t dlc;
  std::string_view sender;    // DBC node
  std::uint16_t e2e_data_id;  // 0: no E2E (WHEEL_CMD is authenticated instead, SECOC.md)
  std::uint16_t cycle_ms;     // 0 = event-driven
  std::span<const SignalSpec> signals;
};

namespace ids {
inline constexpr std::uint32_t kEStop = 0x080;
inline constexpr std::uint32_t kOperatorReset = 0x090;
inline constexpr std::uint32_t kSecOcSync = 0x0A0;
inline constexpr std::uint32_t kWheelCmd = 0x100;
inline constexpr std::uint32_t kWheelFbLeft = 0x181;
inline constexpr std::uint32_t kWheelFbRight = 0x182;
inline constexpr std::uint32_t kHeartbeatLeft = 0x701;
inline constexpr std::uint32_t kHeartbeatRight = 0x702;
}  // namespace ids

namespace sig {
using BO = ByteOrder;
inline constexpr SignalSpec kCrc{"CRC", 0, 8, BO::kLittleEndian, false, 1, 0, 0, 255, ""};
inline constexpr SignalSpec kCounter{"Counter", 8, 4, BO::kLittleEndian, false, 1, 0, 0, 15, ""};

inline constexpr std::array kEStop{
    kCrc,
    kCounter,
    SignalSpec{"Latch", 12, 1, BO::kLittleEndian, false, 1, 0, 0, 1, ""},
    SignalSpec{"Reason", 16, 8, BO::kLittleEndian, false, 1, 0, 0, 255, ""},
    SignalSpec{"Source", 24, 8, BO::kLittleEndian, false, 1, 0, 0, 255, ""},
};
// Secured (SECOC.md): no E2E CRC or counter; the freshness value and the MAC take their
// place. secoc.cpp static_asserts its layout constants against the last two signals.
inline constexpr std::array kWheelCmd{
    SignalSpec{"LeftOmega", 0, 16, BO::kLittleEndian, true, 0.001, 0, -30, 30, "rad/s"},
    SignalSpec{"RightOmega", 16, 16, BO::kLittleEndian, true, 0.001, 0, -30, 30, "rad/s"},
    SignalSpec{"Enable", 32, 1, BO::kLittleEndian, false, 1, 0, 0, 1, ""},
    SignalSpec{"Freshness", 33, 7, BO::kLittleEndian, false, 1, 0, 0, 127, ""},
    SignalSpec{"MAC", 40, 24, BO::kLittleEndian, false, 1, 0, 0, 16777215, ""},
};
// The operator's reset out of SAFE_STOP (firmware/exec/SAFETY.md), secured like WHEEL_CMD:
// the same SecOC layout from bit 32 on (the request bit where WHEEL_CMD has Enable).
inline constexpr std::array kOperatorReset{
    SignalSpec{"Source", 0, 8, BO::kLittleEndian, false, 1, 0, 0, 255, ""},
    SignalSpec{"Request", 32, 1, BO::kLittleEndian, false, 1, 0, 0, 1, ""},
    SignalSpec{"Freshness", 33, 7, BO::kLittleEndian, false, 1, 0, 0, 127, ""},
    SignalSpec{"MAC", 40, 24, BO::kLittleEndian, false, 1, 0, 0, 16777215, ""},
};
// WHEEL_CMD's freshness synchronisation (SECOC.md, "Trips and synchronisation"): the
// sender's freshness value >> 7 (its low 7 bits are 0) and the MAC over the full value.
inline constexpr std::array kSecOcSync{
    SignalSpec{"Freshness", 0, 40, BO::kLittleEndian, false, 1, 0, 0, 1099511627775.0, ""},
    SignalSpec{"MAC", 40, 24, BO::kLittleEndian, false, 1, 0, 0, 16777215, ""},
};
inline constexpr std::array kWheelFb{
    kCrc,
    kCounter,
    SignalSpec{"FaultCmdTimeout", 12, 1, BO::kLittleEndian, false, 1, 0, 0, 1, ""},
    SignalSpec{"FaultE2E", 13, 1, BO::kLittleEndian, false, 1, 0, 0, 1, ""},
    SignalSpec{"FaultStall", 14, 1, BO::kLittleEndian, false, 1, 0, 0, 1, ""},
    SignalSpec{"FaultEncoder", 15, 1, BO::kLittleEndian, false, 1, 0, 0, 1, ""},
    SignalSpec{"Ticks", 16, 32, BO::kLittleEndian, true, 1, 0, -2147483648.0, 2147483647.0,
               "ticks"},
    SignalSpec{"Omega", 48, 16, BO::kLittleEndian, true, 0.001, 0, -32.768, 32.767, "rad/s"},
};
inline constexpr std::array kHeartbeat{
    kCrc,
    kCounter,
    SignalSpec{"State", 12, 4, BO::kLittleEndian, false, 1, 0, 0, 15, ""},
    SignalSpec{"E2EErrors", 16, 16, BO::kLittleEndian, false, 1, 0, 0, 65535, ""},
    SignalSpec{"CmdTimeouts", 32, 16, BO::kLittleEndian, false, 1, 0, 0, 65535, ""},
    SignalSpec{"Uptime", 48, 16, BO::kLittleEndian, false, 1, 0, 0, 65535, "s"},
};
}  // namespace sig

inline constexpr std::array<MessageSpec, 8> kMessages{{
    {"ESTOP", "EStop", ids::kEStop, 4, "FW", 0x0A80, 0, sig::kEStop},
    {"OP_RESET", "OpReset", ids::kOperatorReset, 8, "OP", 0, 0, sig::kOperatorReset},  // SecOC
    {"SECOC_SYNC", "SecOcSync", ids::kSecOcSync, 8, "FW", 0, 1270, sig::kSecOcSync},   // SecOC
    {"WHEEL_CMD", "WheelCmd", ids::kWheelCmd, 8, "FW", 0, 10, sig::kWheelCmd},         // SecOC
    {"WHEEL_FB_L", "WheelFbL", ids::kWheelFbLeft, 8, "MCL", 0x0B81, 10, sig::kWheelFb},
    {"WHEEL_FB_R", "WheelFbR", ids::kWheelFbRight, 8, "MCR", 0x0B82, 10, sig::kWheelFb},
    {"MC_HEARTBEAT_L", "HbL", ids::kHeartbeatLeft, 8, "MCL", 0x0F01, 100, sig::kHeartbeat},
    {"MC_HEARTBEAT_R", "HbR", ids::kHeartbeatRight, 8, "MCR", 0x0F02, 100, sig::kHeartbeat},
}};

// The spec of a CAN id, or nullptr for an id that is not part of the protocol.
constexpr const MessageSpec* find_message(std::uint32_t id) {
  for (const auto& m : kMessages) {
    if (m.id == id) return &m;
  }
  return nullptr;
}

constexpr const SignalSpec* find_signal(const MessageSpec& m, std::string_view name) {
  for (const auto& s : m.signals) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

}  // namespace parallax::can
