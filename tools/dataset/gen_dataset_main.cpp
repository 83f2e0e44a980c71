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
#include <cstdio>
#include <cstdlib>
#include <string>

#include "sim_hal/render/stereo_renderer.hpp"
#include "tools/dataset/dataset_writer.hpp"
#include "tools/dataset/scene_sampler.hpp"

namespace {

using parallax::sim::Pose2d;
using parallax::sim::World;

struct Options {
  std::string out;
  int counts[3] = {2000, 300, 300};
  std::uint64_t seed = 1;
  int views_per_world = 8;
};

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
    parallax::tools::SceneSampler sampler(o.seed, s, o.views_per_world);
    World world;
    for (int k = 0; k < o.counts[s]; ++k) {
      Pose2d pose;
      double t_s = 0.0;
      if (!sampler.next(k, world, pose, t_s, err)) {
        std::fprintf(stderr, "parallax-gen-dataset: %s\n", err.c_str());
        return 1;
      }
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
