// hal/linux/key_file.cpp: the CAN key loader refuses every unsafe or malformed key file
// with a message naming it (firmware/can/SECOC.md); keys are written with mode 0600.
#include "hal/key_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;
using hal::KeyFileStatus;
using Key = std::array<std::uint8_t, 16>;

class KeyFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("parallax-key-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string make(const std::string& name, const std::string& bytes, mode_t mode) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary) << bytes;
    ::chmod(p.c_str(), mode);
    return p;
  }
  KeyFileStatus load(const std::string& path) {
    key_.fill(0xEE);
    return hal::load_key_file(path, key_, error_);
  }
  fs::path dir_;
  Key key_{};
  std::string error_;
};

TEST_F(KeyFile, LoadsSixteenBytesFromAnOwnerOnlyFile) {
  const std::string p = make("k", "0123456789abcdef", 0600);
  ASSERT_EQ(load(p), KeyFileStatus::kOk) << error_;
  EXPECT_EQ(key_[0], '0');
  EXPECT_EQ(key_[15], 'f');
  EXPECT_EQ(load(make("r", "0123456789abcdef", 0400)), KeyFileStatus::kOk) << error_;
}

TEST_F(KeyFile, RefusesGroupOrWorldAccessWithTheModeInTheMessage) {
  for (const mode_t m : {0640, 0604, 0620, 0602, 0644, 0666}) {
    SCOPED_TRACE(m);
    EXPECT_EQ(load(make("k" + std::to_string(m), "0123456789abcdef", m)), KeyFileStatus::kTooOpen);
    EXPECT_NE(error_.find("chmod 600"), std::string::npos) << error_;
    EXPECT_EQ(key_, Key{});  // nothing of a refused key is kept
  }
}

TEST_F(KeyFile, RefusesWrongSizeMissingSymlinkAndDirectory) {
  EXPECT_EQ(load(make("short", "0123456789abcde", 0600)), KeyFileStatus::kWrongSize);
  EXPECT_NE(error_.find("15 bytes"), std::string::npos) << error_;
  EXPECT_EQ(load(make("long", "0123456789abcdef\n", 0600)), KeyFileStatus::kWrongSize);
  EXPECT_EQ(load((dir_ / "none").string()), KeyFileStatus::kMissing);
  EXPECT_NE(error_.find("does not exist"), std::string::npos) << error_;
  EXPECT_EQ(load(""), KeyFileStatus::kMissing);
  const std::string target = make("target", "0123456789abcdef", 0600);
  fs::create_symlink(target, dir_ / "link");
  EXPECT_EQ(load((dir_ / "link").string()), KeyFileStatus::kNotRegular);
  fs::create_directory(dir_ / "d");
  ::chmod((dir_ / "d").c_str(), 0700);
  EXPECT_EQ(load((dir_ / "d").string()), KeyFileStatus::kNotRegular);
  EXPECT_EQ(key_, Key{});
}

TEST_F(KeyFile, WrittenKeysAreOwnerOnlyEvenOverAnOpenFileAndLoadBack) {
  Key k{};
  ASSERT_TRUE(hal::random_key(k));
  Key k2{};
  ASSERT_TRUE(hal::random_key(k2));
  EXPECT_NE(k, k2);
  const std::string p = make("w", "old", 0644);
  ASSERT_EQ(hal::write_key_file(p, k, error_), KeyFileStatus::kOk) << error_;
  struct stat st {};
  ASSERT_EQ(::stat(p.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600U);
  ASSERT_EQ(load(p), KeyFileStatus::kOk) << error_;
  EXPECT_EQ(key_, k);
}

}  // namespace
