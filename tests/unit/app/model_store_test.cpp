// The firmware's start-up model check (firmware/app/model_store): every bad model file is
// refused with a message that names the file and the problem, and nothing is half-loaded.
// The good baseline is the shipped set in models/.
#include "firmware/app/model_store.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

namespace parallax::app {
namespace {

namespace fs = std::filesystem;

const std::string kModels = PARALLAX_MODELS_DIR;

std::vector<char> read_all(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

class ModelStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("parallax-model-store-" + std::to_string(static_cast<long>(::getpid())));
    fs::create_directories(dir_);
    store_ = std::make_unique<ModelStore>();  // 4 MiB of file storage: not on the stack
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::vector<char>& bytes) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<long>(bytes.size()));
    return path;
  }
  // Loads with one file replaced; expects a refusal naming `path` and containing `why`.
  void expect_refused(ModelPaths paths, const std::string& path, const std::string& why) {
    EXPECT_FALSE(store_->load(paths)) << path;
    const std::string error = store_->error();
    EXPECT_NE(error.find(path), std::string::npos) << error;
    EXPECT_NE(error.find(why), std::string::npos) << error;
  }

  const std::string detector_ = kModels + "/detector_int8.pxq8";
  const std::string policy_ = kModels + "/policy_dqn.pxpl";
  const std::string calibration_ = kModels + "/camera_sim.yaml";
  fs::path dir_;
  std::unique_ptr<ModelStore> store_;
};

TEST_F(ModelStoreTest, LoadsTheShippedModels) {
  ASSERT_TRUE(store_->load({detector_.c_str(), policy_.c_str(), calibration_.c_str()}))
      << store_->error();
  EXPECT_TRUE(store_->detector().loaded());
  EXPECT_TRUE(store_->policy().loaded());
  EXPECT_STREQ(store_->error(), "");
}

TEST_F(ModelStoreTest, RefusesBadDetectorFiles) {
  const std::vector<char> good = read_all(detector_);
  ASSERT_GT(good.size(), 1000U);
  const auto with = [&](const std::string& p) {
    return ModelPaths{p.c_str(), policy_.c_str(), calibration_.c_str()};
  };
  const std::string missing = (dir_ / "missing.pxq8").string();
  expect_refused(with(missing), missing, "cannot open");

  const std::string truncated = write("truncated.pxq8", {good.begin(), good.begin() + 999});
  expect_refused(with(truncated), truncated, "truncated");
  EXPECT_FALSE(store_->detector().loaded());

  std::vector<char> bad = good;
  bad[0] = 'X';
  const std::string magic = write("magic.pxq8", bad);
  expect_refused(with(magic), magic, "magic");

  bad = good;
  bad[bad.size() / 2] = static_cast<char>(bad[bad.size() / 2] ^ 0x10);
  const std::string crc = write("crc.pxq8", bad);
  expect_refused(with(crc), crc, "CRC");

  const std::string big = write("big.pxq8", std::vector<char>(kMaxDetectorFileBytes + 1, 'P'));
  expect_refused(with(big), big, "larger than");
}

TEST_F(ModelStoreTest, RefusesBadPolicyFiles) {
  const std::vector<char> good = read_all(policy_);
  const auto with = [&](const std::string& p) {
    return ModelPaths{detector_.c_str(), p.c_str(), calibration_.c_str()};
  };
  const std::string missing = (dir_ / "missing.pxpl").string();
  expect_refused(with(missing), missing, "cannot open");
  const std::string truncated = write("truncated.pxpl", {good.begin(), good.begin() + 100});
  expect_refused(with(truncated), truncated, "shorter than its header");
  std::vector<char> bad = good;
  bad[1] = 'Q';
  const std::string magic = write("magic.pxpl", bad);
  expect_refused(with(magic), magic, "magic");
  bad = good;
  bad[200] = static_cast<char>(bad[200] ^ 1);
  const std::string crc = write("crc.pxpl", bad);
  expect_refused(with(crc), crc, "CRC");
  EXPECT_FALSE(store_->policy().loaded());
}

TEST_F(ModelStoreTest, RefusesAMissingOrBrokenCalibration) {
  const auto with = [&](const std::string& p) {
    return ModelPaths{detector_.c_str(), policy_.c_str(), p.c_str()};
  };
  const std::string missing = (dir_ / "missing.yaml").string();
  expect_refused(with(missing), missing, "calibration");
  const std::string garbage = write("garbage.yaml", {'%', 'Y', 'A', 'M', 'L', '\n', '[', '\n'});
  expect_refused(with(garbage), garbage, "calibration");
  EXPECT_FALSE(store_->load({detector_.c_str(), policy_.c_str(), nullptr}));
}

}  // namespace
}  // namespace parallax::app
