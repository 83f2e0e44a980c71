// Following a JSON-lines file while its writer appends to it.
#include "tools/hil/json_lines.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace {

TEST(JsonLinesTail, OnlyCompleteLinesAndNothingTwice) {
  const auto path =
      (std::filesystem::temp_directory_path() / "parallax_hil_tail_test.jsonl").string();
  std::filesystem::remove(path);
  parallax::hil::JsonLinesTail tail(path);
  EXPECT_TRUE(tail.read_new().empty());  // not there yet
  std::ofstream out(path);
  out << "{\"a\": 1}\n{\"a\": 2}\n{\"a\"" << std::flush;
  auto first = tail.read_new();
  ASSERT_EQ(first.size(), 2U);
  EXPECT_EQ(first[1]["a"], 2);
  out << ": 3}\nnot json\n{\"a\": 4}" << std::flush;
  auto second = tail.read_new();
  ASSERT_EQ(second.size(), 1U);
  EXPECT_EQ(second[0]["a"], 3);
  EXPECT_EQ(tail.bad_lines(), 1U);
  auto last = tail.read_new(/*finished=*/true);  // the writer is gone: the tail line counts
  ASSERT_EQ(last.size(), 1U);
  EXPECT_EQ(last[0]["a"], 4);
}

}  // namespace
