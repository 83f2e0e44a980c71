// parallax-fw's DDS options: --dds turns it on, --dds-config names the file (default the
// shipped loopback configuration), --dds-domain an integer in [0, 232], --dds-arena a
// non-empty rectangle; anything else is refused with a message naming the option.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "firmware/main/fw_options.hpp"

namespace parallax::fw {
namespace {

ParseResult parse(std::vector<std::string> args, Options& o, std::string& err) {
  args.insert(args.begin(), {"parallax-fw", "--start", "0.5", "0.5", "0", "--goal", "5", "5"});
  std::vector<char*> argv;
  for (auto& a : args)
    argv.push_back(a.data());
  return parse_options(static_cast<int>(argv.size()), argv.data(), o, err);
}

TEST(FwDdsOptions, OffByDefault) {
  Options o;
  std::string err;
  ASSERT_EQ(parse({}, o, err), ParseResult::kOk) << err;
  EXPECT_FALSE(o.dds);
}

TEST(FwDdsOptions, DdsAloneUsesTheLoopbackConfiguration) {
  Options o;
  std::string err;
  ASSERT_EQ(parse({"--dds", "--quiet"}, o, err), ParseResult::kOk) << err;
  EXPECT_TRUE(o.dds);
  EXPECT_EQ(o.dds_config, PARALLAX_DDS_LOOPBACK_XML);
  EXPECT_TRUE(o.quiet);
}

TEST(FwDdsOptions, DdsTakesAFileDomainAndArena) {
  Options o;
  std::string err;
  ASSERT_EQ(parse({"--dds", "--dds-config", "net.xml", "--dds-domain", "42", "--dds-arena", "0",
                   "0", "7", "10"},
                  o, err),
            ParseResult::kOk)
      << err;
  EXPECT_EQ(o.dds_config, "net.xml");
  EXPECT_EQ(o.dds_domain, 42);
  EXPECT_EQ(o.dds_arena_m[2], 7.0);
  EXPECT_EQ(o.dds_arena_m[3], 10.0);
}

TEST(FwDdsOptions, BadValuesAreRefusedByName) {
  for (const std::vector<std::string>& bad : {std::vector<std::string>{"--dds-domain", "300"},
                                              {"--dds-domain", "1.5"},
                                              {"--dds-domain", "x"},
                                              {"--dds-arena", "0", "0", "0", "5"},
                                              {"--dds-arena", "0", "0", "nan", "5"},
                                              {"--dds-arena", "1", "2"}}) {
    Options o;
    std::string err;
    EXPECT_EQ(parse(bad, o, err), ParseResult::kError) << bad[0] << " " << bad[1];
    EXPECT_NE(err.find(bad[0]), std::string::npos) << err;
  }
}

}  // namespace
}  // namespace parallax::fw
