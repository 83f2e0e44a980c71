// parallax-gen-dataset: renders labelled detector frames from random worlds.
//
//   parallax-gen-dataset --out DIR [--train N] [--val N] [--test N] [--seed S]
//                        [--views-per-world K]
//
// Splits never share a world: train, val and test draw their world seeds from disjoint
// ranges derived from S (S·1e6 + split·1e5 + k), so validation measures generalisation to
// unseen rooms. Each world gives K frames from random collision-free poses, most of them
// facing an obstacle. The same arguments give the same files.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>
#include <string>

#include "sim_hal/render/stereo_renderer.hpp"
#include "sim_hal/world/clearance.hpp"
#include "sim_hal/world/random_world.hpp"
#include "tools/dataset/dataset_writer.hpp"

namespace {

using parallax::sim::Pose2d;
using parallax::sim::World;

struct Options {
  std::string out;
  int counts[3] = {2000, 300, 300};
  std::uint64_t seed = 1;
  int views_per_world = 8;
};

Pose2d random_pose(const World& w, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> ux(0.3, w.size_x_m - 0.3);
  std::uniform_real_distribution<double> uy(0.3, w.size_y_m - 0.3);
  std::uniform_real_distribution<double> uyaw(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> jitter(-0.6, 0.6);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int attempt = 0; attempt < 200; ++attempt) {
    const Eigen::Vector2d p(ux(rng), uy(rng));
    if (parallax::sim::clearance_at(w, p, 0.0).distance_m < 0.05) continue;
    double yaw = uyaw(rng);
    if (!w.obstacles.empty() && u01(rng) < 0.8) {  // mostly look at something
      const auto& o = w.obstacles[rng() % w.obstacles.size()];
      yaw = std::atan2(o.position_m.y() - p.y(), o.position_m.x() - p.x()) + jitter(rng);
    }
    return {p.x(), p.y(), yaw};
  }
  return w.start;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    const char* v = argv[i + 1];
    if (a == "--out") {
      o.out = v;
    } else if (a == "--train") {
      o.counts[0] = std::atoi(v);
    } else if (a == "--val") {
      o.counts[1] = std::atoi(v);
    } else if (a == "--test") {
      o.counts[2] = std::atoi(v);
    } else if (a == "--seed") {
      o.seed = std::strtoull(v, nullptr, 10);
    } else if (a == "--views-per-world") {
      o.views_per_world = std::max(1, std::atoi(v));
    } else {
      std::fprintf(stderr, "parallax-gen-dataset: unknown option '%s'\n", a.c_str());
      return 2;
    }
  }
  if (o.out.empty()) {
    std::fprintf(stderr,
                 "usage: parallax-gen-dataset --out DIR [--train N] [--val N] [--test N] "
                 "[--seed S] [--views-per-world K]\n");
    return 2;
  }
  std::string err = parallax::tools::write_data_yaml(o.out);
  if (!err.empty()) {
    std::fprintf(stderr, "parallax-gen-dataset: %s\n", err.c_str());
    return 1;
  }
  const char* splits[3] = {"train", "val", "test"};
  parallax::sim::StereoRenderer renderer;
  parallax::sim::RenderTarget frame;
  const parallax::tools::LabelPolicy policy;
  const int total = o.counts[0] + o.counts[1] + o.counts[2];
  int done = 0;
  long labels = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int s = 0; s < 3; ++s) {
    std::mt19937_64 rng(o.seed * 7919 + static_cast<std::uint64_t>(s));
    std::uniform_int_distribution<int> obstacles(3, 14);
    std::uniform_real_distribution<double> size(4.0, 9.0);
    World world;
    for (int k = 0; k < o.counts[s]; ++k) {
      if (k % o.views_per_world == 0) {
        parallax::sim::RandomWorldOptions wo;
        wo.seed = o.seed * 1000000 + static_cast<std::uint64_t>(s) * 100000 +
                  static_cast<std::uint64_t>(k / o.views_per_world);
        wo.size_x_m = std::round(size(rng) * 2) / 2;
        wo.size_y_m = std::round(size(rng) * 2) / 2;
        wo.obstacles = obstacles(rng);
        wo.moving = static_cast<int>(rng() % 3);
        auto made = parallax::sim::make_random_world(wo);
        if (!made.ok()) {
          wo.size_x_m = wo.size_y_m = 8.0;
          made = parallax::sim::make_random_world(wo);
        }
        if (!made.ok()) {
          std::fprintf(stderr, "parallax-gen-dataset: %s\n", made.error.c_str());
          return 1;
        }
        world = std::move(*made.world);
        world.light_level = std::uniform_real_distribution<double>(0.6, 1.4)(rng);
      }
      const Pose2d pose = random_pose(world, rng);
      const double t_s = std::uniform_real_distribution<double>(0.0, 20.0)(rng);
      renderer.render(world, pose, t_s, static_cast<std::uint64_t>(k), frame);
      char stem[16];
      std::snprintf(stem, sizeof(stem), "%06d", k);
      err = parallax::tools::write_sample(o.out, splits[s], stem, frame, policy);
      if (!err.empty()) {
        std::fprintf(stderr, "\nparallax-gen-dataset: %s\n", err.c_str());
        return 1;
      }
      const std::string lines = parallax::tools::yolo_labels(frame, policy);
      labels += static_cast<long>(std::count(lines.begin(), lines.end(), '\n'));
      ++done;
      if (done % 100 == 0 || done == total) {
        const double el =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double rate = done / std::max(el, 1e-9);
        std::printf("\r  %s %6d/%d frames  %6.0f frames/s  ETA %5.1f s  %ld objects  ", splits[s],
                    done, total, rate, (total - done) / rate, labels);
        std::fflush(stdout);
      }
    }
  }
  std::printf(
      "\nparallax-gen-dataset: wrote %d frames (%d train, %d val, %d test) with %ld "
      "labelled objects to %s\n",
      total, o.counts[0], o.counts[1], o.counts[2], labels, o.out.c_str());
  return 0;
}
