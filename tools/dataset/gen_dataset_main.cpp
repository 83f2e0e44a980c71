// parallax-gen-dataset: renders labelled detector frames from random worlds.
//
//   parallax-gen-dataset --out DIR [--train N] [--val N] [--test N] [--seed S] (see --help)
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
#include "tools/cli/cli.hpp"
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
  std::string scenes = "random";
};

void declare_options(CLI::App& app, Options& o) {
  namespace cli = parallax::cli;
  cli::value(app, "--out", o.out, "dataset (Ultralytics YOLO layout)", {.metavar = "DIR"})
      ->required();
  cli::value(app, "--train", o.counts[0], "training frames", {.min = 0});
  cli::value(app, "--val", o.counts[1], "validation frames", {.min = 0});
  cli::value(app, "--test", o.counts[2], "test frames", {.min = 0});
  cli::value(app, "--seed", o.seed, "seed S: world seeds S*1e6 + split*1e5 + k");
  cli::value(app, "--views-per-world", o.views_per_world, "frames per world", {.min = 1});
  cli::choice(app, "--scenes", o.scenes, {"random", "tracking", "mixed"},
              "scene mix (tools/dataset/scene_sampler.hpp): random worlds; tracking: walkers, "
              "clutter courses with walkers, crowds; mixed: the two world by world");
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  parallax::cli::Cli cli("parallax-gen-dataset",
                         "Renders labelled detector frames from random worlds; splits never "
                         "share a world. The same arguments give the same files.");
  declare_options(cli.app(), o);
  if (const auto exit = cli.parse(argc, argv)) return *exit;
  std::string err = parallax::tools::write_data_yaml(o.out);
  if (!err.empty()) {
    std::fprintf(stderr, "parallax-gen-dataset: %s\n", err.c_str());
    return 1;
  }
  const char* splits[3] = {"train", "val", "test"};
  parallax::tools::SceneMix mix = parallax::tools::SceneMix::kRandom;
  (void)parallax::tools::parse_scene_mix(o.scenes, mix);
  parallax::sim::StereoRenderer renderer;
  parallax::sim::RenderTarget frame;
  const parallax::tools::LabelPolicy policy;
  const int total = o.counts[0] + o.counts[1] + o.counts[2];
  int done = 0;
  long labels = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int s = 0; s < 3; ++s) {
    parallax::tools::SceneSampler sampler(o.seed, s, o.views_per_world, mix);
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
