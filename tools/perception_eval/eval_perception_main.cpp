// parallax-eval-perception: the perception stack end to end on rendered test frames.
//
//   parallax-eval-perception --seed S --count N --report FILE.json (the options: --help)
//
// Frames are the test split of parallax-gen-dataset for the same seed and scene mix (random
// worlds and poses, tools/dataset/scene_sampler.hpp; --scenes tracking: walkers, clutter
// courses and crowds). Per class also precision and recall at the firmware's score
// threshold (DecodeOptions) and a class confusion of those detections. Reports mAP@0.5 of the int8
// engine (firmware decode + NMS) and of the fp32 libtorch model (--run DIR, default the shipped
// models/detector_fp32/; --run none: no libtorch); latencies (one thread,
// median); box distance errors of the stereo stage on detector boxes and on ground-truth
// boxes; the Middlebury Cones scores. A strip of frames with boxes goes to FILE.png.
//
// Box distances are measured as the firmware does (BoxDepthEstimator::measure_frame, the
// call inside StereoDepth::process): all boxes of a frame together, nearest first, each
// without the pixels of the nearer boxes; a box left with too little is kOccluded and
// counted (depth_occluded*), not scored. The detector path uses all deployment-threshold
// detections of the frame, the ground-truth path all labelled boxes of the frame.
// `--occlusion off` measures every box alone (measure(), the behaviour before masking).
// `--objects FILE.csv` writes one line per scored object (for looking at the tail).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "firmware/perception/detection_decoder.hpp"
#include "firmware/perception/engine.hpp"
#include "firmware/perception/model.hpp"
#include "firmware/perception/stereo/stereo_depth.hpp"
#include "sim_hal/render/stereo_renderer.hpp"
#include "tools/cli/cli.hpp"
#include "tools/dataset/dataset_writer.hpp"
#include "tools/dataset/scene_sampler.hpp"
#include "tools/detector/detector_eval.hpp"
#include "tools/perception_eval/cones_eval.hpp"
#include "tools/perception_eval/layer_profile.hpp"
#ifdef PARALLAX_EVAL_TORCH
#include <nlohmann/json.hpp>

#include "tools/detector/detector_tools.hpp"
#endif

namespace {

namespace fs = std::filesystem;
namespace pp = parallax::perception;
namespace pd = parallax::detector;
using Clock = std::chrono::steady_clock;

constexpr int kInputW = 320;
constexpr int kInputH = 256;

struct Options {
  std::uint64_t seed = 777;
  int count = 300;
  std::string report;
  std::string run;
  std::string model;
  std::string cones;
  std::string objects;
  bool occlusion = true;
  std::string occlusion_text = "on";
  std::string scenes_text = "random";
  parallax::tools::SceneMix scenes = parallax::tools::SceneMix::kRandom;
  pp::BoxDepthConfig box{};  // --box KEY=VALUE overrides (for sweeps; defaults = firmware's)
};

// --box KEY=VALUE: one BoxDepthConfig field. Returns false for an unknown key.
bool set_box_option(pp::BoxDepthConfig& c, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos) return false;
  const std::string k = kv.substr(0, eq);
  const float v = std::strtof(kv.c_str() + eq + 1, nullptr);
  if (k == "min_valid_fraction") {
    c.min_valid_fraction = v;
  } else if (k == "min_visible_fraction") {
    c.min_visible_fraction = v;
  } else if (k == "occluder_margin_px") {
    c.occluder_margin_px = static_cast<int>(v);
  } else if (k == "occluder_band_fraction") {
    c.occluder_band_fraction = v;
  } else if (k == "cluster_keep_fraction") {
    c.cluster_keep_fraction = v;
  } else if (k == "search_left_border") {
    c.matcher.search_left_border = v != 0.0F;
  } else if (k == "min_texture_fraction") {
    c.min_texture_fraction = v;
  } else {
    return false;
  }
  return true;
}

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::min<double>(
      static_cast<double>(v.size() - 1), std::floor(p * static_cast<double>(v.size()))));
  return v[i];
}

float iou(const pp::Detection& a, const pd::GtBox& b) {
  const float ix = std::max(0.0F, std::min(a.x1, b.x1) - std::max(a.x0, b.x0));
  const float iy = std::max(0.0F, std::min(a.y1, b.y1) - std::max(a.y0, b.y0));
  const float inter = ix * iy;
  const float u = (a.x1 - a.x0) * (a.y1 - a.y0) + (b.x1 - b.x0) * (b.y1 - b.y0) - inter;
  return u > 0.0F ? inter / u : 0.0F;
}

// Ground-truth distance "at the object": median depth (Z along the optical axis, the
// quantity f·T/d measures) of the object's own visible pixels inside the interior the
// estimator matched (as tests/sim/stereo/rendered_depth_test.cpp). That is what the
// estimator aims at: the median disparity of the object's pixels in that interior; pixels
// of an occluder there have another instance id and are not part of the truth.
double truth_at_object(const parallax::sim::RenderTarget& t, int id, const pp::PixelRect& roi) {
  std::vector<float> z;
  for (int y = std::max(0, roi.y0); y <= std::min(t.height_px - 1, roi.y1); ++y) {
    for (int x = std::max(0, roi.x0); x <= std::min(t.width_px - 1, roi.x1); ++x) {
      if (t.instance[t.index(x, y)] == id) z.push_back(t.depth_m[t.index(x, y)]);
    }
  }
  if (z.empty()) return std::nan("");
  std::nth_element(z.begin(), z.begin() + static_cast<long>(z.size() / 2), z.end());
  return z[z.size() / 2];
}

// Labelled objects (the dataset's label policy), in input pixels, with their instance id.
struct Truth {
  pd::GtBox box;
  int id = 0;
  float nearest_m = 0.0F;
  bool clear = false;  // nothing in front of it and not cut by the image border
};
std::vector<Truth> truths(const parallax::sim::RenderTarget& f) {
  const parallax::tools::LabelPolicy policy;
  std::vector<Truth> out;
  for (const auto& o : f.obstacles) {
    if (o.visible_fraction < policy.min_visible_fraction) continue;
    if (o.box.width_px() < policy.min_box_px || o.box.height_px() < policy.min_box_px) continue;
    Truth t;
    t.box = {static_cast<int>(o.kind), static_cast<float>(o.box.x_min),
             static_cast<float>(o.box.y_min), static_cast<float>(o.box.x_max + 1),
             static_cast<float>(o.box.y_max + 1)};
    t.id = o.id;
    t.nearest_m = o.nearest_depth_m;
    t.clear = o.visible_fraction >= 0.95 && !o.touches_border;
    out.push_back(t);
  }
  return out;
}

void put_json(std::FILE* f, const char* key, double v, bool last = false) {
  if (std::isfinite(v)) {
    std::fprintf(f, "  \"%s\": %.6g%s\n", key, v, last ? "" : ",");
  } else {
    std::fprintf(f, "  \"%s\": null%s\n", key, last ? "" : ",");
  }
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o;
}

const char* kClassNames[3] = {"person", "box", "pillar"};

void declare_options(CLI::App& app, Options& o, std::vector<std::string>& box) {
  namespace cli = parallax::cli;
  cli::value(app, "--seed", o.seed, "seed of the frames (parallax-gen-dataset's test split)");
  cli::value(app, "--count", o.count, "frames", {.min = 1});
  cli::value(app, "--report", o.report, "report; the strip of frames goes beside it as .png",
             {.metavar = "FILE.json"})
      ->required();
  cli::value(app, "--run", o.run, "fp32 training run for map50_fp32 (none: no libtorch)",
             {.metavar = "DIR", .default_text = "the shipped models/detector_fp32"});
  cli::value(app, "--model", o.model, "int8 model", {.metavar = "FILE.pxq8"});
  cli::value(app, "--cones", o.cones, "Middlebury Cones data", {.metavar = "DIR"});
  cli::value(app, "--objects", o.objects, "one CSV line per scored object",
             {.metavar = "FILE.csv"});
  cli::choice(app, "--scenes", o.scenes_text, {"random", "tracking", "mixed"},
              "scene mix of the frames (tools/dataset/scene_sampler.hpp); random: the test "
              "split parallax-gen-dataset --seed S writes");
  cli::choice(app, "--occlusion", o.occlusion_text, {"on", "off"},
              "off: measure every box alone (no masking of nearer boxes)");
  cli::list(app, "--box", box,
            "one BoxDepthConfig field (min_valid_fraction, min_visible_fraction, "
            "occluder_margin_px, occluder_band_fraction, cluster_keep_fraction, "
            "search_left_border, min_texture_fraction); default the firmware's",
            {.metavar = "KEY=VALUE"});
}

// The int8 engine as the firmware runs it, with its decoder.
struct Int8Stack {
  pp::Model model;
  std::vector<std::uint8_t> arena;
  pp::Engine engine;
  pp::DetectionDecoder decoder;
};

// Loads `path` into `s`; "" or the error.
std::string load_int8(const std::string& path, std::vector<std::uint8_t>& file, Int8Stack& s) {
  {
    std::ifstream f(path, std::ios::binary);
    if (!f) return "cannot read " + path;
    file.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  if (const pp::Status st = s.model.load(file); !st.ok())
    return std::string("model load: ") + st.what();
  s.arena.assign(s.model.arena_bytes_required(), 0);
  if (const pp::Status st = s.engine.init(s.model, s.arena); !st.ok())
    return std::string("engine init: ") + st.what();
  if (const pp::Status st = s.decoder.configure(s.engine); !st.ok())
    return std::string("decoder: ") + st.what();
  return {};
}

// What the frames add up to.
struct Tally {
  pd::MapAccumulator map8 = pd::MapAccumulator(3);
  std::vector<pd::Sample> samples;  // for the fp32 model
  std::vector<double> lat_opt, lat_ref, err_det, err_gt, err_gt_clear;
  int depth_objects = 0, depth_missed_det = 0, depth_no_measure = 0;
  int depth_occluded = 0, depth_occluded_gt = 0, depth_partly_gt = 0;
  std::vector<parallax::perception_eval::OpTime> op_times;
  std::vector<cv::Mat> tiles;
  // Operating-point confusion: rows the labelled class (person, box, pillar, none = a
  // detection on no labelled object), columns the detected class (person, box, pillar,
  // none = a labelled object no detection covers with IoU >= 0.5, whatever the class).
  std::array<std::array<int, 4>, 4> confusion{};
};

// The deployment detections of a frame against its labelled boxes, class-agnostic: each
// detection (by decreasing score) takes the unused labelled box it overlaps most (IoU >=
// 0.5) and counts in that box's row, else in the "none" row; labelled boxes left unused
// count in the "none" column.
void add_confusion(const pp::Detections& dets_run, const std::vector<pd::GtBox>& gt,
                   std::array<std::array<int, 4>, 4>& m) {
  std::vector<bool> used(gt.size(), false);
  for (std::size_t i = 0; i < dets_run.count; ++i) {
    const pp::Detection& d = dets_run.items[i];
    const int dc = std::min<int>(d.class_id, 3);
    float best = 0.5F;
    int bi = -1;
    for (std::size_t g = 0; g < gt.size(); ++g) {
      if (used[g]) continue;
      const float v = iou(d, gt[g]);
      if (v >= best) best = v, bi = static_cast<int>(g);
    }
    if (bi < 0) {
      ++m[3][static_cast<std::size_t>(dc)];
      continue;
    }
    used[static_cast<std::size_t>(bi)] = true;
    ++m[static_cast<std::size_t>(std::clamp(gt[static_cast<std::size_t>(bi)].cls, 0, 2))]
       [static_cast<std::size_t>(dc)];
  }
  for (std::size_t g = 0; g < gt.size(); ++g)
    if (!used[g]) ++m[static_cast<std::size_t>(std::clamp(gt[g].cls, 0, 2))][3];
}

// One frame's detector pass: the optimised path timed every frame, the reference path on
// the first 30, mAP detections (low threshold) and deployment detections (`dets_run`).
void run_detector(const Options& o, Int8Stack& s, const std::vector<std::uint8_t>& input, int k,
                  const std::vector<pd::GtBox>& gt_boxes, Tally& t, pp::Detections& dets,
                  pp::Detections& dets_run) {
  pp::DecodeOptions map_opt;  // mAP: low threshold, firmware NMS otherwise
  map_opt.score_threshold = 0.001F;
  const pp::DecodeOptions run_opt;  // deployment threshold (depth, picture)
  auto s0 = Clock::now();
  (void)s.engine.set_input(input, kInputW, kInputH, kInputW);
  s.engine.invoke(pp::KernelPath::kOptimised);
  t.lat_opt.push_back(ms_since(s0));
  s.decoder.decode(s.engine, map_opt, dets);
  s.decoder.decode(s.engine, run_opt, dets_run);
  t.map8.add_image(dets, gt_boxes);
  add_confusion(dets_run, gt_boxes, t.confusion);
  if (k < 30) {
    s0 = Clock::now();
    (void)s.engine.set_input(input, kInputW, kInputH, kInputW);
    s.engine.invoke(pp::KernelPath::kReference);
    t.lat_ref.push_back(ms_since(s0));
  }
  if (!o.run.empty()) t.samples.push_back({input, gt_boxes});
  if (k == 0) {
    // The per-operation split of the first frame (best of 5 passes per layer).
    t.op_times =
        parallax::perception_eval::time_by_op(s.engine, s.model, input, kInputW, kInputH, 5);
  }
}

// Box distances of a frame, measured as the firmware does (see the top of this file).
void measure_boxes(pp::BoxDepthEstimator& est, bool occlusion, const pp::GreyView& l,
                   const pp::GreyView& r, const pp::Detections& ds,
                   std::array<pp::BoxDepth, pp::kMaxDetections>& out) {
  if (occlusion) {
    est.measure_frame(l, r, ds, out);
  } else {
    for (std::size_t i = 0; i < std::min(ds.count, pp::kMaxDetections); ++i)
      out[i] = est.measure(l, r, ds.items[i]);
  }
}

// The labelled boxes of a frame as detections (the occluders included).
pp::Detections truth_detections(const std::vector<Truth>& gt) {
  pp::Detections gt_dets;
  for (std::size_t g = 0; g < gt.size() && g < pp::kMaxDetections; ++g) {
    pp::Detection& gd = gt_dets.items[g];
    gd.x0 = gt[g].box.x0;
    gd.y0 = gt[g].box.y0;
    gd.x1 = gt[g].box.x1 - 1.0F;  // inclusive pixel bounds, as the renderer's boxes
    gd.y1 = gt[g].box.y1 - 1.0F;
    gd.score = 1.0F;
    gd.class_id = static_cast<std::uint8_t>(gt[g].box.cls);
    gt_dets.count = g + 1;
  }
  return gt_dets;
}

// One line of --objects: an object, its ground-truth-box measurement and its detection's.
void write_object_line(std::FILE* csv, int k, const Truth& t,
                       const parallax::sim::RenderTarget& frame, const pp::BoxDepth& rg,
                       double truth_g, float best, const pp::BoxDepth* rd, double truth_d) {
  if (csv == nullptr) return;
  std::fprintf(csv, "%d,%d,%d,%.3f,%d,%.3f,%s,%.4f,%.4f,%.3f,%.3f,%s,%.4f,%.4f,%.3f\n", k, t.id,
               t.box.cls, frame.find(t.id)->visible_fraction, t.clear ? 1 : 0,
               static_cast<double>(t.nearest_m), pp::to_string(rg.status), truth_g,
               rg.ok() ? static_cast<double>(rg.distance_m) : std::nan(""),
               static_cast<double>(rg.visible_fraction), static_cast<double>(best),
               rd != nullptr ? pp::to_string(rd->status) : "no detection", truth_d,
               rd != nullptr && rd->ok() ? static_cast<double>(rd->distance_m) : std::nan(""),
               rd != nullptr ? static_cast<double>(rd->visible_fraction) : std::nan(""));
}

// The stereo distances of obstacles whose nearest true depth is 0.5-5 m, on ground-truth
// boxes and on the detections that match them; `drawn_dist` gets the detections' distances.
void score_depths(int k, const parallax::sim::RenderTarget& frame, const std::vector<Truth>& gt,
                  const pp::Detections& gt_dets, const pp::Detections& dets_run,
                  const std::array<pp::BoxDepth, pp::kMaxDetections>& gt_depth,
                  const std::array<pp::BoxDepth, pp::kMaxDetections>& det_depth,
                  std::vector<float>& drawn_dist, std::FILE* objects_csv, Tally& tl) {
  for (std::size_t g = 0; g < gt_dets.count; ++g) {
    const Truth& t = gt[g];
    if (!(t.nearest_m >= 0.5F && t.nearest_m <= 5.0F)) continue;
    ++tl.depth_objects;
    const pp::BoxDepth& rg = gt_depth[g];
    double truth_g = std::nan("");
    if (rg.ok()) {
      truth_g = truth_at_object(frame, t.id, rg.roi);
      if (std::isfinite(truth_g) && truth_g > 0.0) {
        tl.err_gt.push_back(std::fabs(rg.distance_m - truth_g) / truth_g);
        if (t.clear) tl.err_gt_clear.push_back(tl.err_gt.back());
        if (rg.partly_occluded()) ++tl.depth_partly_gt;
      }
    } else if (rg.occluded()) {
      ++tl.depth_occluded_gt;
    }
    float best = 0.0F;
    std::size_t bi = dets_run.count;
    for (std::size_t d = 0; d < dets_run.count; ++d) {
      const float v = iou(dets_run.items[d], t.box);
      if (v > best) best = v, bi = d;
    }
    if (best < 0.5F) {
      ++tl.depth_missed_det;
      write_object_line(objects_csv, k, t, frame, rg, truth_g, best, nullptr, std::nan(""));
      continue;
    }
    const pp::BoxDepth& rd = det_depth[bi];
    if (!rd.ok()) {
      if (rd.occluded()) {
        ++tl.depth_occluded;
      } else {
        ++tl.depth_no_measure;
      }
      write_object_line(objects_csv, k, t, frame, rg, truth_g, best, &rd, std::nan(""));
      continue;
    }
    drawn_dist[bi] = rd.distance_m;
    const double truth = truth_at_object(frame, t.id, rd.roi);
    if (std::isfinite(truth) && truth > 0.0)
      tl.err_det.push_back(std::fabs(rd.distance_m - truth) / truth);
    write_object_line(objects_csv, k, t, frame, rg, truth_g, best, &rd, truth);
  }
}

// A picture of the frame with its deployment detections and their distances.
cv::Mat frame_tile(parallax::sim::RenderTarget& frame, const pp::Detections& dets_run,
                   const std::array<pp::BoxDepth, pp::kMaxDetections>& det_depth,
                   std::vector<float>& drawn_dist) {
  cv::Mat grey(frame.height_px, frame.width_px, CV_8UC1, frame.left.data());
  cv::Mat tile;
  cv::cvtColor(grey, tile, cv::COLOR_GRAY2BGR);
  const cv::Scalar colours[3] = {{60, 60, 255}, {40, 200, 40}, {255, 160, 40}};
  for (std::size_t d = 0; d < dets_run.count; ++d) {
    const pp::Detection& b = dets_run.items[d];
    if (drawn_dist[d] < 0.0F && det_depth[d].ok()) drawn_dist[d] = det_depth[d].distance_m;
    const int c = std::min<int>(b.class_id, 2);
    cv::rectangle(tile, cv::Point(static_cast<int>(b.x0), static_cast<int>(b.y0)),
                  cv::Point(static_cast<int>(b.x1), static_cast<int>(b.y1)), colours[c], 1);
    char text[48];
    if (drawn_dist[d] > 0.0F) {
      std::snprintf(text, sizeof text, "%s %.2fm", kClassNames[c],
                    static_cast<double>(drawn_dist[d]));
    } else {
      std::snprintf(text, sizeof text, "%s ?", kClassNames[c]);
    }
    cv::putText(tile, text,
                cv::Point(static_cast<int>(b.x0), std::max(9, static_cast<int>(b.y0) - 2)),
                cv::FONT_HERSHEY_PLAIN, 0.8, colours[c], 1);
  }
  return tile;
}

// Renders and evaluates the frames; "" or the error.
std::string eval_frames(const Options& o, Int8Stack& s, pp::BoxDepthEstimator& est,
                        std::FILE* objects_csv, Tally& tl) {
  parallax::sim::StereoRenderer renderer;
  parallax::sim::RenderTarget frame;
  parallax::tools::SceneSampler sampler(o.seed, 2, 8, o.scenes);  // gen-dataset's test split
  parallax::sim::World world;
  std::array<pp::BoxDepth, pp::kMaxDetections> gt_depth{}, det_depth{};
  const int tile_every = std::max(1, o.count / 6);
  std::vector<std::uint8_t> input(static_cast<std::size_t>(kInputW) * kInputH, 0);
  pp::Detections dets, dets_run;
  const auto t0 = Clock::now();
  for (int k = 0; k < o.count; ++k) {
    parallax::sim::Pose2d pose;
    double t_s = 0.0;
    std::string err;
    if (!sampler.next(k, world, pose, t_s, err)) return err;
    renderer.render(world, pose, t_s, static_cast<std::uint64_t>(k), frame);
    const int cam_h = std::min(frame.height_px, kInputH);
    std::fill(input.begin(), input.end(), std::uint8_t{0});
    for (int y = 0; y < cam_h; ++y) {
      std::copy_n(frame.left.data() + frame.index(0, y), std::min(frame.width_px, kInputW),
                  input.data() + static_cast<std::size_t>(y) * kInputW);
    }
    const std::vector<Truth> gt = truths(frame);
    std::vector<pd::GtBox> gt_boxes;
    for (const auto& t : gt)
      gt_boxes.push_back(t.box);
    run_detector(o, s, input, k, gt_boxes, tl, dets, dets_run);

    const pp::GreyView left{frame.left.data(), frame.width_px, frame.height_px,
                            static_cast<std::size_t>(frame.width_px)};
    const pp::GreyView right{frame.right.data(), frame.width_px, frame.height_px,
                             static_cast<std::size_t>(frame.width_px)};
    std::vector<float> drawn_dist(dets_run.count, -1.0F);
    const pp::Detections gt_dets = truth_detections(gt);
    measure_boxes(est, o.occlusion, left, right, gt_dets, gt_depth);
    measure_boxes(est, o.occlusion, left, right, dets_run, det_depth);
    score_depths(k, frame, gt, gt_dets, dets_run, gt_depth, det_depth, drawn_dist, objects_csv, tl);
    if (k % tile_every == 0 && tl.tiles.size() < 6)
      tl.tiles.push_back(frame_tile(frame, dets_run, det_depth, drawn_dist));
    if ((k + 1) % 20 == 0 || k + 1 == o.count) {
      const double el = ms_since(t0) / 1000.0;
      const double rate = (k + 1) / std::max(el, 1e-9);
      std::printf("\r  eval-perception %5d/%d frames  %5.1f frames/s  ETA %5.1f s  ", k + 1,
                  o.count, rate, (o.count - k - 1) / rate);
      std::fflush(stdout);
    }
  }
  std::printf("\n");
  return {};
}

// mAP@0.5 and latency of the fp32 libtorch model of --run on the same frames (NaN when
// there is none; `notes` says why).
void eval_fp32(const Options& o, const std::vector<pd::Sample>& samples, double& map32,
               double& lat32, std::optional<pd::MapAccumulator>& acc32,
               std::vector<std::string>& notes) {
  if (o.run.empty()) {
    notes.push_back("map50_fp32 and latency_ms_torch_fp32 are null: no --run DIR given");
    return;
  }
#ifdef PARALLAX_EVAL_TORCH
  const fs::path run(o.run);
  std::ifstream cf(run / "config.json");
  const fs::path wpath =
      fs::exists(run / "best_ema.pt") ? run / "best_ema.pt" : run / "ckpt_ema.pt";
  if (!cf || !fs::exists(wpath)) {
    notes.push_back("map50_fp32 is null: no config.json / best_ema.pt in " + o.run);
    return;
  }
  nlohmann::json cj;
  cf >> cj;
  const auto& m = cj.at("model");
  pd::DetectorConfig cfg;
  cfg.input_width = m.at("input_width");
  cfg.input_height = m.at("input_height");
  cfg.widths = m.at("widths").get<std::array<int, 5>>();
  cfg.depth = m.at("depth");
  cfg.head_box = m.at("head_box");
  cfg.head_cls = m.at("head_cls");
  at::set_num_threads(1);
  pd::Detector net(cfg);
  torch::load(net, wpath.string());
  net->eval();
  torch::NoGradGuard ng;
  pd::MapAccumulator map_f(3);
  pp::Detections d32;
  for (std::size_t b0 = 0; b0 < samples.size(); b0 += 16) {
    std::vector<std::size_t> idx;
    for (std::size_t i = b0; i < std::min(samples.size(), b0 + 16); ++i)
      idx.push_back(i);
    const auto x = pd::pixels_batch(samples, idx, cfg.input_width, cfg.input_height)
                       .to(torch::kFloat)
                       .div_(255.0);
    const auto heads = net->forward(x);
    for (std::size_t j = 0; j < idx.size(); ++j) {
      pd::decode_float_heads(heads, static_cast<int>(j), cfg, pd::map_decode_options(), d32);
      map_f.add_image(d32, samples[idx[j]].boxes);
    }
  }
  map32 = map_f.map();
  acc32 = map_f;
  std::vector<double> t32;
  const auto x1 = pd::pixels_batch(samples, {0}, cfg.input_width, cfg.input_height)
                      .to(torch::kFloat)
                      .div_(255.0);
  for (int i = 0; i < 33; ++i) {
    const auto s0 = Clock::now();
    const auto out = net->forward(x1);
    if (i >= 3) t32.push_back(ms_since(s0));
  }
  lat32 = percentile(t32, 0.5);
#else
  (void)samples;
  (void)map32;
  (void)lat32;
  (void)acc32;
  notes.push_back("map50_fp32 is null: built without libtorch");
#endif
}

// The tiles, three per row, as one picture at `png`.
void write_strip(const std::vector<cv::Mat>& tiles, const fs::path& png,
                 std::vector<std::string>& notes) {
  if (tiles.empty()) return;
  std::vector<cv::Mat> rows;
  for (std::size_t i = 0; i < tiles.size(); i += 3) {
    std::vector<cv::Mat> row(tiles.begin() + static_cast<long>(i),
                             tiles.begin() + static_cast<long>(std::min(tiles.size(), i + 3)));
    while (row.size() < 3)
      row.push_back(cv::Mat::zeros(tiles[0].size(), tiles[0].type()));
    cv::Mat r;
    cv::hconcat(row, r);
    rows.push_back(r);
  }
  cv::Mat strip;
  cv::vconcat(rows, strip);
  if (!cv::imwrite(png.string(), strip)) notes.push_back("cannot write " + png.string());
}

// The JSON report (hand-written: the key order and number format are what the results
// table reads). False when it cannot be written.
// Per-class precision and recall at the firmware's score threshold, as a JSON object.
void put_pr(std::FILE* f, const char* key, const pd::MapAccumulator* acc, float threshold) {
  if (acc == nullptr) {
    std::fprintf(f, "  \"%s\": null,\n", key);
    return;
  }
  std::fprintf(f, "  \"%s\": {", key);
  for (int c = 0; c < 3; ++c) {
    const auto pr = acc->at_threshold(c, threshold);
    std::fprintf(f,
                 "%s\n    \"%s\": {\"precision\": %.6g, \"recall\": %.6g, \"tp\": %d, "
                 "\"fp\": %d, \"gt\": %d}",
                 c ? "," : "", kClassNames[c], pr.precision(), pr.recall(), pr.tp, pr.fp, pr.gt);
  }
  std::fprintf(f, "\n  },\n");
}

bool write_report(const Options& o, const Tally& tl, double map32, double lat32,
                  const pd::MapAccumulator* acc32, const parallax::eval::ConesResult& cones,
                  const fs::path& png, const std::vector<std::string>& notes) {
  std::FILE* f = std::fopen(o.report.c_str(), "w");
  if (f == nullptr) return false;
  const double nan = std::nan("");
  std::fprintf(f, "{\n  \"seed\": %llu,\n  \"count\": %d,\n",
               static_cast<unsigned long long>(o.seed), o.count);
  std::fprintf(f, "  \"model\": \"%s\",\n  \"run\": %s%s%s,\n", json_escape(o.model).c_str(),
               o.run.empty() ? "" : "\"", o.run.empty() ? "null" : json_escape(o.run).c_str(),
               o.run.empty() ? "" : "\"");
  std::fprintf(f, "  \"kernel_path_optimised\": \"%s\",\n", pp::optimised_isa());
  put_json(f, "map50_int8", tl.map8.map());
  const auto ap = tl.map8.per_class_ap();
  std::fprintf(f, "  \"ap50_int8_per_class\": [%.6g, %.6g, %.6g],\n", ap[0], ap[1], ap[2]);
  put_json(f, "map50_fp32", map32);
  put_json(f, "latency_ms_int8", percentile(tl.lat_opt, 0.5));
  put_json(f, "latency_ms_int8_reference", percentile(tl.lat_ref, 0.5));
  put_json(f, "latency_ms_torch_fp32", lat32);
  std::fprintf(f, "  \"latency_split_int8\": [");
  for (std::size_t i = 0; i < tl.op_times.size(); ++i)
    std::fprintf(f, "%s\n    {\"op\": \"%s\", \"layers\": %d, \"ref_ms\": %.4f, \"opt_ms\": %.4f}",
                 i == 0 ? "" : ",", tl.op_times[i].op.c_str(), tl.op_times[i].layers,
                 tl.op_times[i].ref_ms, tl.op_times[i].opt_ms);
  std::fprintf(f, "\n  ],\n");
  put_json(f, "depth_rel_err_median", percentile(tl.err_det, 0.5));
  put_json(f, "depth_rel_err_p95", percentile(tl.err_det, 0.95));
  put_json(f, "depth_rel_err_median_gt_boxes", percentile(tl.err_gt, 0.5));
  put_json(f, "depth_rel_err_p95_gt_boxes", percentile(tl.err_gt, 0.95));
  put_json(f, "depth_rel_err_median_gt_boxes_unoccluded", percentile(tl.err_gt_clear, 0.5));
  put_json(f, "depth_rel_err_p95_gt_boxes_unoccluded", percentile(tl.err_gt_clear, 0.95));
  std::fprintf(f, "  \"depth_measured_gt_boxes_unoccluded\": %zu,\n", tl.err_gt_clear.size());
  std::fprintf(f, "  \"depth_objects\": %d,\n  \"depth_measured\": %zu,\n", tl.depth_objects,
               tl.err_det.size());
  std::fprintf(f, "  \"depth_measured_gt_boxes\": %zu,\n", tl.err_gt.size());
  std::fprintf(f, "  \"depth_no_matching_detection\": %d,\n  \"depth_no_measurement\": %d,\n",
               tl.depth_missed_det, tl.depth_no_measure);
  std::fprintf(f, "  \"depth_occlusion_masking\": %s,\n", o.occlusion ? "true" : "false");
  std::fprintf(f, "  \"depth_occluded\": %d,\n  \"depth_occluded_gt_boxes\": %d,\n",
               tl.depth_occluded, tl.depth_occluded_gt);
  std::fprintf(f, "  \"depth_partly_occluded_measured_gt_boxes\": %d,\n", tl.depth_partly_gt);
  put_json(f, "cones_bad2", cones.ok ? cones.ours.bad2 : nan);
  put_json(f, "cones_density", cones.ok ? cones.ours.density : nan);
  put_json(f, "cones_ms", cones.ok ? cones.ours.ms : nan);
  put_json(f, "cones_bad2_strip", cones.ok ? cones.ours_strip.bad2 : nan);
  put_json(f, "cones_density_strip", cones.ok ? cones.ours_strip.density : nan);
  put_json(f, "cones_bad2_sgbm", cones.ok ? cones.sgbm.bad2 : nan);
  put_json(f, "cones_density_sgbm", cones.ok ? cones.sgbm.density : nan);
  put_json(f, "cones_ms_sgbm", cones.ok ? cones.sgbm.ms : nan);
  put_json(f, "cones_bad2_bm", cones.ok ? cones.bm.bad2 : nan);
  put_json(f, "cones_density_bm", cones.ok ? cones.bm.density : nan);
  put_json(f, "cones_ms_bm", cones.ok ? cones.bm.ms : nan);
  std::fprintf(f, "  \"scenes\": \"%s\",\n", parallax::tools::to_string(o.scenes));
  const float thr = pp::DecodeOptions{}.score_threshold;
  std::fprintf(f, "  \"operating_score_threshold\": %.6g,\n", static_cast<double>(thr));
  put_pr(f, "pr_int8_per_class", &tl.map8, thr);
  put_pr(f, "pr_fp32_per_class", acc32, thr);
  std::fprintf(f,
               "  \"confusion_int8\": {\"rows\": \"labelled person, box, pillar, none\", "
               "\"columns\": \"detected person, box, pillar, none\", \"counts\": [");
  for (std::size_t r = 0; r < 4; ++r)
    std::fprintf(f, "%s[%d, %d, %d, %d]", r ? ", " : "", tl.confusion[r][0], tl.confusion[r][1],
                 tl.confusion[r][2], tl.confusion[r][3]);
  std::fprintf(f, "]},\n");
  std::fprintf(f, "  \"picture\": \"%s\",\n  \"notes\": [", json_escape(png.string()).c_str());
  for (std::size_t i = 0; i < notes.size(); ++i)
    std::fprintf(f, "%s\"%s\"", i ? ", " : "", json_escape(notes[i]).c_str());
  std::fprintf(f, "]\n}\n");
  std::fclose(f);
  return true;
}

int fail(const std::string& message) {
  std::fprintf(stderr, "parallax-eval-perception: %s\n", message.c_str());
  return 1;
}

// Options from the command line; nothing to go on, or the exit status.
std::optional<int> parse_options(int argc, char** argv, Options& o) {
  const fs::path exe_root = fs::path(PARALLAX_SOURCE_DIR);
  o.model = (exe_root / "models/detector_int8.pxq8").string();
  o.cones = (exe_root / "../shared/data/middlebury-cones").lexically_normal().string();
  // The shipped fp32 checkpoint of the shipped int8 model (models/README.md), so that
  // map50_fp32 is measured from a clean checkout; `--run none` skips libtorch.
  if (const fs::path fp32 = exe_root / "models/detector_fp32";
      fs::exists(fp32 / "config.json") && fs::exists(fp32 / "best_ema.pt"))
    o.run = fp32.string();
  parallax::cli::Cli cli("parallax-eval-perception",
                         "The perception stack end to end on rendered test frames: mAP@0.5 of the "
                         "int8 engine and the fp32 model, latencies, stereo box distance errors, "
                         "the Middlebury Cones scores.");
  std::vector<std::string> box;
  declare_options(cli.app(), o, box);
  if (const auto exit = cli.parse(argc, argv)) return exit;
  if (o.run == "none") o.run.clear();
  o.occlusion = o.occlusion_text != "off";
  (void)parallax::tools::parse_scene_mix(o.scenes_text, o.scenes);
  for (const std::string& kv : box) {
    if (!set_box_option(o.box, kv)) {
      std::fprintf(stderr, "parallax-eval-perception: unknown --box option '%s'\n", kv.c_str());
      return 2;
    }
  }
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const auto exit = parse_options(argc, argv, o)) return *exit;
  std::vector<std::string> notes;
  std::vector<std::uint8_t> file;
  Int8Stack int8;
  if (const std::string e = load_int8(o.model, file, int8); !e.empty()) return fail(e);
  const pp::StereoCalibration cal =
      pp::StereoCalibration::identity(parallax::config::StereoCamera{});
  pp::BoxDepthEstimator est;
  if (est.init(cal, o.box) != pp::StereoStatus::kOk) return fail("stereo init failed");
  std::FILE* objects_csv = nullptr;
  if (!o.objects.empty()) {
    objects_csv = std::fopen(o.objects.c_str(), "w");
    if (objects_csv == nullptr) return fail("cannot write " + o.objects);
    std::fprintf(objects_csv,
                 "frame,id,class,visible_fraction,clear,nearest_m,gt_status,gt_truth_m,gt_est_m,"
                 "gt_kept,det_iou,det_status,det_truth_m,det_est_m,det_kept\n");
  }
  Tally tl;
  if (const std::string e = eval_frames(o, int8, est, objects_csv, tl); !e.empty())
    return fail("\n" + e);
  if (objects_csv != nullptr) std::fclose(objects_csv);
  double map32 = std::nan(""), lat32 = std::nan("");
  std::optional<pd::MapAccumulator> acc32;
  eval_fp32(o, tl.samples, map32, lat32, acc32, notes);
  const parallax::eval::ConesResult cones = parallax::eval::evaluate_cones(o.cones);
  if (!cones.ok) notes.push_back("cones_* are null: " + cones.error);
  const fs::path report(o.report);
  if (report.has_parent_path()) fs::create_directories(report.parent_path());
  fs::path png = report;
  png.replace_extension(".png");
  write_strip(tl.tiles, png, notes);
  if (!write_report(o, tl, map32, lat32, acc32 ? &*acc32 : nullptr, cones, png, notes))
    return fail("cannot write " + o.report);
  const auto person = tl.map8.at_threshold(0, pp::DecodeOptions{}.score_threshold);
  std::printf(
      "parallax-eval-perception: mAP@0.5 int8 %.4f (fp32 %.4f), person P %.4f R %.4f at score > "
      "%.2f, %.2f ms/frame, depth error median %.2f %% (gt boxes %.2f %%); wrote %s and %s\n",
      tl.map8.map(), map32, person.precision(), person.recall(),
      static_cast<double>(pp::DecodeOptions{}.score_threshold), percentile(tl.lat_opt, 0.5),
      100 * percentile(tl.err_det, 0.5), 100 * percentile(tl.err_gt, 0.5), o.report.c_str(),
      png.string().c_str());
  return 0;
}
