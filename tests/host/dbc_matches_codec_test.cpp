// The DBC is the single source of truth: every message and every signal of
// firmware/can/protocol.hpp must match parallax.dbc field by field, in both directions,
// and frames the firmware encodes must decode to the same values with an independent
// DBC-driven reference decoder.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "firmware/can/messages.hpp"
#include "firmware/can/protocol.hpp"
#include "firmware/can/secoc.hpp"
#include "tools/can/dbc.hpp"

namespace parallax {
namespace {

const tools::Dbc& dbc() {
  static const tools::DbcParseResult r = tools::load_dbc(PARALLAX_DBC_PATH);
  if (!r.dbc) {
    ADD_FAILURE() << r.error;
    std::abort();
  }
  return *r.dbc;
}

TEST(DbcMatchesCodec, EveryMessageAgrees) {
  ASSERT_EQ(dbc().messages.size(), can::kMessages.size());
  for (const auto& m : can::kMessages) {
    SCOPED_TRACE(std::string(m.name));
    const tools::DbcMessage* d = dbc().message(m.id);
    ASSERT_NE(d, nullptr);
    EXPECT_EQ(d->name, m.name);
    EXPECT_EQ(d->dlc, m.dlc);
    EXPECT_EQ(d->sender, m.sender);
    EXPECT_EQ(d->attribute("E2E_DataID").value_or(-1), m.e2e_data_id);
    EXPECT_EQ(d->attribute("GenMsgCycleTime").value_or(-1), m.cycle_ms);
    EXPECT_EQ(d->signals.size(), m.signals.size());
  }
}

TEST(DbcMatchesCodec, EverySignalAgreesFieldByField) {
  for (const auto& m : can::kMessages) {
    const tools::DbcMessage* d = dbc().message(m.id);
    ASSERT_NE(d, nullptr);
    for (const auto& s : m.signals) {
      const std::string full = std::string(m.prefix) + "_" + std::string(s.name);
      SCOPED_TRACE(full);
      const tools::DbcSignal* ds = d->signal(full);
      ASSERT_NE(ds, nullptr) << "missing in DBC";
      EXPECT_EQ(ds->start_bit, s.start_bit);
      EXPECT_EQ(ds->length, s.length);
      EXPECT_EQ(ds->little_endian, s.order == can::ByteOrder::kLittleEndian);
      EXPECT_EQ(ds->is_signed, s.is_signed);
      EXPECT_DOUBLE_EQ(ds->factor, s.factor);
      EXPECT_DOUBLE_EQ(ds->offset, s.offset);
      EXPECT_DOUBLE_EQ(ds->min, s.min);
      EXPECT_DOUBLE_EQ(ds->max, s.max);
      EXPECT_EQ(ds->unit, s.unit);
      EXPECT_LE(can::bytes_needed(s), m.dlc);
    }
  }
}

TEST(DbcMatchesCodec, E2eLayoutIsTheSameForEveryMessage) {
  for (const auto& m : dbc().messages) {
    SCOPED_TRACE(m.name);
    if (m.attribute("SecOC_MacBits").value_or(0) > 0) continue;  // authenticated instead
    ASSERT_GE(m.signals.size(), 2U);
    EXPECT_EQ(m.signals[0].start_bit, 0U);  // CRC in byte 0
    EXPECT_EQ(m.signals[0].length, 8U);
    EXPECT_EQ(m.signals[1].start_bit, 8U);  // counter in the low nibble of byte 1
    EXPECT_EQ(m.signals[1].length, 4U);
    EXPECT_GT(m.attribute("E2E_DataID").value_or(0), 0);
  }
}

TEST(DbcMatchesCodec, OnlyWheelCmdAndOpResetAreSecuredWithTheSecOcLayout) {
  for (const auto& m : dbc().messages) {
    SCOPED_TRACE(m.name);
    if (m.id == can::ids::kSecOcSync) continue;  // the sync layout, below
    const bool secured = m.id == can::ids::kWheelCmd || m.id == can::ids::kOperatorReset;
    EXPECT_EQ(m.attribute("SecOC_MacBits").value_or(0), secured ? 8 * can::kSecOcMacBytes : 0);
    EXPECT_EQ(m.attribute("SecOC_FreshnessTxBits").value_or(0),
              secured ? can::kSecOcFreshnessTxBits : 0);
    if (!secured) continue;
    EXPECT_EQ(m.attribute("E2E_DataID").value_or(0), 0);
    // The SecOC layout constants (secoc.hpp) hold for every secured message.
    const std::string prefix = m.id == can::ids::kWheelCmd ? "WheelCmd" : "OpReset";
    const tools::DbcSignal* fv = m.signal(prefix + "_Freshness");
    const tools::DbcSignal* mac = m.signal(prefix + "_MAC");
    ASSERT_NE(fv, nullptr);
    ASSERT_NE(mac, nullptr);
    EXPECT_EQ(fv->start_bit, 8 * (can::kSecOcAuthenticBytes - 1) + 1);
    EXPECT_EQ(fv->length, can::kSecOcFreshnessTxBits);
    EXPECT_EQ(mac->start_bit, 8 * can::kSecOcMacOffset);
    EXPECT_EQ(mac->length, 8 * can::kSecOcMacBytes);
    EXPECT_EQ(m.dlc, hal::kCanMaxDlen);
  }
}

double dbc_value(const tools::DbcMessage& m, const std::string& sig, const hal::CanFrame& f);

// SECOC_SYNC: the announced value whole in bits 0..39 (>> 7), the MAC where WHEEL_CMD has it.
TEST(DbcMatchesCodec, SecOcSyncCarriesTheFreshnessValueAndTheMac) {
  const tools::DbcMessage* m = dbc().message(can::ids::kSecOcSync);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->attribute("SecOC_MacBits").value_or(0), 8 * can::kSecOcMacBytes);
  EXPECT_EQ(m->attribute("E2E_DataID").value_or(0), 0);
  EXPECT_EQ(m->dlc, hal::kCanMaxDlen);
  const can::SecOcKey key{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
  can::SecOcSender tx;
  ASSERT_TRUE(tx.set_key(key));
  ASSERT_TRUE(tx.start_trip(can::kSecOcMaxTrip));  // the largest value a sync can carry
  can::Cmac cmac;
  ASSERT_TRUE(cmac.set_key(key));
  for (int i = 0; i < 3; ++i) {
    while (!tx.sync_due()) {
      hal::CanFrame c = can::encode(can::WheelCommand{});
      ASSERT_TRUE(tx.protect(c));
    }
    const std::uint64_t fv = tx.next_freshness();
    hal::CanFrame f;
    ASSERT_TRUE(tx.make_sync(f));
    EXPECT_EQ(f.id(), can::ids::kSecOcSync);
    EXPECT_EQ(dbc_value(*m, "SecOcSync_Freshness", f), static_cast<double>(fv >> 7));
    can::CmacTag tag;
    ASSERT_TRUE(cmac.compute(can::secoc_mac_input(f, fv), tag));
    EXPECT_EQ(dbc_value(*m, "SecOcSync_MAC", f), tag[0] | (tag[1] << 8) | (tag[2] << 16));
  }
}

double dbc_value(const tools::DbcMessage& m, const std::string& sig, const hal::CanFrame& f) {
  const tools::DbcSignal* s = m.signal(sig);
  EXPECT_NE(s, nullptr) << sig;
  return s != nullptr ? tools::dbc_decode(*s, f.data.data()) : NAN;
}

TEST(DbcMatchesCodec, EncodedFramesDecodeWithReferenceDecoder) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> omega(-29.9, 29.9);
  std::uniform_int_distribution<std::int32_t> ticks(INT32_MIN, INT32_MAX);
  const auto& cmd_m = *dbc().message(can::ids::kWheelCmd);
  const auto& fb_m = *dbc().message(can::ids::kWheelFbRight);
  const can::SecOcKey key{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
  can::SecOcSender tx(125);  // the low bits wrap during the loop
  ASSERT_TRUE(tx.set_key(key));
  can::Cmac cmac;
  ASSERT_TRUE(cmac.set_key(key));
  for (int i = 0; i < 500; ++i) {
    const can::WheelCommand c{omega(rng), omega(rng), (i % 2) == 0};
    hal::CanFrame f = can::encode(c);
    tx.protect(f);  // the secured fields must not disturb the speeds or the enable bit
    const can::SecOcMacInput in = can::secoc_mac_input(f, tx.next_freshness() - 1);
    can::CmacTag tag;
    ASSERT_TRUE(cmac.compute(in, tag));
    EXPECT_EQ(dbc_value(cmd_m, "WheelCmd_Freshness", f), (tx.next_freshness() - 1) % 128);
    EXPECT_EQ(dbc_value(cmd_m, "WheelCmd_MAC", f), tag[0] | (tag[1] << 8) | (tag[2] << 16));
    EXPECT_NEAR(dbc_value(cmd_m, "WheelCmd_LeftOmega", f), c.left_omega_rad_s, 0.0005);
    EXPECT_NEAR(dbc_value(cmd_m, "WheelCmd_RightOmega", f), c.right_omega_rad_s, 0.0005);
    EXPECT_EQ(dbc_value(cmd_m, "WheelCmd_Enable", f), c.enable ? 1.0 : 0.0);
    can::WheelFeedback fb;
    fb.encoder_ticks = ticks(rng);
    fb.omega_rad_s = omega(rng);
    fb.faults.stall = (i % 3) == 0;
    const hal::CanFrame g = can::encode(fb, can::Wheel::kRight);
    EXPECT_EQ(dbc_value(fb_m, "WheelFbR_Ticks", g), fb.encoder_ticks);
    EXPECT_NEAR(dbc_value(fb_m, "WheelFbR_Omega", g), fb.omega_rad_s, 0.0005);
    EXPECT_EQ(dbc_value(fb_m, "WheelFbR_FaultStall", g), fb.faults.stall ? 1.0 : 0.0);
  }
}

TEST(DbcParser, RefusesMalformedFilesWithTheLine) {
  auto r = tools::parse_dbc("VERSION \"x\"\n\nBO_ 256 BAD 8 FW\n");
  EXPECT_FALSE(r.dbc);
  EXPECT_NE(r.error.find("line 3"), std::string::npos) << r.error;
  r = tools::parse_dbc("BO_ 256 M: 8 FW\n SG_ S : 0|8@1+ (1,0 [0|1] \"\" FW\n");
  EXPECT_FALSE(r.dbc);
  EXPECT_NE(r.error.find("line 2"), std::string::npos) << r.error;
  r = tools::parse_dbc(" SG_ S : 0|8@1+ (1,0) [0|1] \"\" FW\n");
  EXPECT_FALSE(r.dbc);
  EXPECT_FALSE(tools::load_dbc("/nonexistent.dbc").dbc);
}

TEST(DbcParser, ReadsMotorolaSignals) {
  auto r = tools::parse_dbc("BO_ 16 M: 8 FW\n SG_ S : 7|16@0- (0.5,1) [-100|100] \"m\" FW\n");
  ASSERT_TRUE(r.dbc) << r.error;
  const auto& s = r.dbc->messages[0].signals[0];
  EXPECT_FALSE(s.little_endian);
  const std::uint8_t data[8] = {0xFF, 0xFE, 0, 0, 0, 0, 0, 0};  // raw -2
  EXPECT_DOUBLE_EQ(tools::dbc_decode(s, data), 0.0);            // -2*0.5+1
}

}  // namespace
}  // namespace parallax
