// parallax-train-detector: trains the Parallax YOLOv8-family detector with libtorch on the
// CPU, and quantises / exports / evaluates / benchmarks it.
//
//   parallax-train-detector train  --data DIR --run RUN [...]
//   parallax-train-detector export --data DIR --run RUN --model OUT.pxq8 [...]
//   parallax-train-detector eval   --data DIR --model F.pxq8 [--run RUN] [--split test]
// (the options of each: parallax-train-detector MODE --help).
//
// train writes RUN/{config.json, ckpt_*.pt, state.json, best_ema.pt, report.json, loss.png,
// map.png} (checkpoint every epoch; --resume continues from state.json; --init starts a new
// run, i.e. a fine-tune with a fresh optimiser and schedule, from an earlier run's
// best_ema.pt, which must have the same architecture). export folds BN,
// calibrates on training images, writes the int8 file, checks the firmware engine against the
// integer torch reference (bit-exact, both kernel paths), measures fp32 / int8 mAP@0.5 on val
// and test and the one-thread latency, and writes RUN/export_report.json.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numeric>
#include <random>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "firmware/perception/detection_decoder.hpp"
#include "tools/cli/cli.hpp"
#include "tools/detector/detector_tools.hpp"

namespace {

namespace fs = std::filesystem;
namespace pd = parallax::detector;
namespace pp = parallax::perception;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

struct Args {
  std::string mode, data, run, model, golden, init;
  int epochs = 20, batch = 32, threads = 2, depth = 1, head = 32, limit = -1, calib = 256,
      bench = 30;
  double lr = 0.002;
  std::uint64_t seed = 1;
  std::array<int, 5> widths{16, 32, 48, 64, 96};
  bool resume = false;
};

// "a,b,c,d,e": up to five integers, each replacing one of `widths` in order.
std::string set_widths(const std::string& list, std::array<int, 5>& widths) {
  std::stringstream ss(list);
  std::string t;
  for (int j = 0; j < 5 && std::getline(ss, t, ','); ++j) {
    char* end = nullptr;
    const long v = std::strtol(t.c_str(), &end, 10);
    if (t.empty() || *end != '\0') return "'" + t + "' in '" + list + "' is not an integer";
    widths[static_cast<std::size_t>(j)] = static_cast<int>(v);
  }
  return {};
}

// The three modes' options; `widths` and `split` are read into `a` after parsing.
void declare_options(parallax::cli::Cli& cli, Args& a, std::string& widths, std::string& split) {
  namespace c = parallax::cli;
  CLI::App& train = cli.command(
      "train",
      "train into RUN/{config.json, ckpt_*.pt, state.json, best_ema.pt, report.json, loss.png, "
      "map.png}, a checkpoint every epoch");
  CLI::App& exp = cli.command(
      "export",
      "fold BN, calibrate on training images, write the int8 file, check the firmware engine "
      "against the integer torch reference (bit-exact, both kernel paths), measure fp32 / int8 "
      "mAP@0.5 on val and test and the one-thread latency: RUN/export_report.json");
  CLI::App& eval =
      cli.command("eval",
                  "evaluate a model file with the firmware engine + decoder (and the fp32 "
                  "checkpoint of --run) on one split");
  for (CLI::App* app : {&train, &exp, &eval}) {
    c::value(*app, "--data", a.data, "dataset (parallax-gen-dataset)", {.metavar = "DIR"})
        ->required();
    c::value(*app, "--threads", a.threads, "libtorch threads", {.min = 1});
  }
  c::value(train, "--run", a.run, "run directory", {.metavar = "RUN"})->required();
  c::value(train, "--epochs", a.epochs, "epochs", {.min = 1});
  c::value(train, "--batch", a.batch, "batch size", {.min = 1});
  c::value(train, "--lr", a.lr, "AdamW learning rate (warm-up, then cosine to 5 %)",
           {.above = 0.0});
  c::value(train, "--seed", a.seed, "seed");
  c::value(train, "--widths", widths, "stage widths",
           {.metavar = "a,b,c,d,e", .default_text = "16,32,48,64,96"})
      ->check(CLI::Validator(
          [](std::string& v) {
            std::array<int, 5> w{};
            return set_widths(v, w);
          },
          "", "widths"));
  c::value(train, "--depth", a.depth, "blocks per stage", {.min = 1});
  c::value(train, "--head", a.head, "head channels", {.min = 1});
  c::value(train, "--limit", a.limit, "images per split (-1: all)", {.min = -1});
  c::flag(train, "--resume", a.resume, "continue from RUN/state.json");
  c::value(train, "--init", a.init,
           "start a new run (a fine-tune: fresh optimiser and schedule) from these weights of "
           "the same architecture",
           {.metavar = "WEIGHTS.pt"});
  c::value(exp, "--run", a.run, "run directory", {.metavar = "RUN"})->required();
  c::value(exp, "--model", a.model, "int8 model written", {.metavar = "OUT.pxq8"})->required();
  c::value(exp, "--calib", a.calib, "calibration images", {.min = 1});
  c::value(exp, "--golden", a.golden, "write the firmware tests' golden input and head bytes",
           {.metavar = "DIR"});
  c::value(exp, "--bench", a.bench, "latency runs", {.min = 1});
  c::value(exp, "--seed", a.seed, "seed");
  c::value(eval, "--model", a.model, "int8 model", {.metavar = "F.pxq8"})->required();
  c::value(eval, "--run", a.run, "also the fp32 checkpoint of this run", {.metavar = "RUN"});
  c::value(eval, "--split", split, "split", {.metavar = "NAME"});
  cli.app().require_subcommand(1);
}

json config_json(const pd::DetectorConfig& c) {
  return {{"input_width", c.input_width}, {"input_height", c.input_height},
          {"widths", c.widths},           {"depth", c.depth},
          {"head_box", c.head_box},       {"head_cls", c.head_cls}};
}
pd::DetectorConfig config_from(const json& j) {
  pd::DetectorConfig c;
  c.input_width = j.at("input_width");
  c.input_height = j.at("input_height");
  c.widths = j.at("widths").get<std::array<int, 5>>();
  c.depth = j.at("depth");
  c.head_box = j.at("head_box");
  c.head_cls = j.at("head_cls");
  return c;
}

std::string hms(double s) {
  char b[32];
  const long t = static_cast<long>(s);
  std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return b;
}

torch::Tensor to_float(const torch::Tensor& px) {
  return px.to(torch::kFloat).div_(255.0);
}

struct EvalResult {
  double map = 0, loss = 0;
  std::vector<double> ap;
};

// fp32 evaluation of a module (eval mode) or of the folded graph.
EvalResult eval_fp32(pd::Detector* net, const pd::FoldedModel* folded,
                     const std::vector<pd::Sample>& s, const pd::DetectorConfig& cfg, int batch,
                     bool with_loss) {
  torch::NoGradGuard ng;
  if (net) (*net)->eval();
  pd::MapAccumulator acc(pd::kClasses);
  double loss = 0;
  int nb = 0;
  pp::Detections d;
  for (std::size_t b0 = 0; b0 < s.size(); b0 += static_cast<std::size_t>(batch)) {
    std::vector<std::size_t> idx;
    for (std::size_t i = b0; i < std::min(s.size(), b0 + static_cast<std::size_t>(batch)); ++i)
      idx.push_back(i);
    auto x = to_float(pd::pixels_batch(s, idx, cfg.input_width, cfg.input_height));
    std::vector<std::array<torch::Tensor, 2>> out;
    if (net) {
      out = (*net)->forward(x);
    } else {
      std::vector<torch::Tensor> v;
      pd::run_folded(*folded, x, v, nullptr);
      out = pd::folded_heads(*folded, v);
    }
    if (with_loss) {
      loss += pd::detection_loss(out, pd::targets_batch(s, idx), cfg, {}).total.item<double>();
      ++nb;
    }
    for (std::size_t i = 0; i < idx.size(); ++i) {
      pd::decode_float_heads(out, static_cast<int>(i), cfg, pd::map_decode_options(), d);
      acc.add_image(d, s[idx[i]].boxes);
    }
  }
  if (net) (*net)->train();
  return {acc.map(), nb ? loss / nb : 0.0, acc.per_class_ap()};
}

EvalResult eval_int8(pd::EngineRunner& e, const std::vector<pd::Sample>& s,
                     const pd::DetectorConfig& cfg) {
  pp::DetectionDecoder dec;
  (void)dec.configure(e.engine);
  pd::MapAccumulator acc(pd::kClasses);
  pp::Detections d;
  for (const pd::Sample& x : s) {
    e.run(x.pixels.data(), cfg.input_width, cfg.input_height, pp::KernelPath::kOptimised);
    dec.decode(e.engine, pd::map_decode_options(), d);
    acc.add_image(d, x.boxes);
  }
  return {acc.map(), 0.0, acc.per_class_ap()};
}

void write_json(const fs::path& p, const json& j) {
  std::ofstream f(p);
  f << j.dump(2) << "\n";
}

// Linear warm-up, then cosine to 5 % of the base rate.
struct Schedule {
  std::size_t steps_per_epoch = 0, total_steps = 0, warmup = 0;
  [[nodiscard]] double lr_at(double base, std::size_t step) const {
    double lr = base;
    if (step < warmup) {
      lr *= (static_cast<double>(step) + 1) / static_cast<double>(warmup);
    } else {
      const double p = static_cast<double>(step - warmup) /
                       static_cast<double>(std::max<std::size_t>(1, total_steps - warmup));
      lr *= 0.05 + 0.95 * 0.5 * (1 + std::cos(3.141592653589793 * p));
    }
    return lr;
  }
};

// What a training run's epochs share.
struct TrainRun {
  const Args& a;
  const pd::DetectorConfig& cfg;
  const fs::path& run;
  pd::Detector& net;
  pd::Detector& ema;
  torch::optim::AdamW& opt;
  const std::vector<pd::Sample>& train_set;
  const std::vector<pd::Sample>& val_set;
  Schedule sched{};
  std::size_t step = 0;
  std::size_t steps_this_run = 0;
  double prior_seconds = 0.0;
  Clock::time_point t0{};
};

// Sums of one epoch's losses.
struct EpochLosses {
  double box = 0, cls = 0, dfl = 0, total = 0;
  int count = 0;
};

// --resume: the run's state and checkpoints; --init: the weights of an earlier run (a
// fine-tune with a fresh optimiser and schedule). False (reported) when the weights do not
// fit the architecture.
bool restore_run(const Args& a, const fs::path& run, pd::Detector& net, pd::Detector& ema,
                 torch::optim::AdamW& opt, json& state) {
  if (a.resume && fs::exists(run / "state.json")) {
    std::ifstream f(run / "state.json");
    f >> state;
    torch::load(net, (run / "ckpt_model.pt").string());
    torch::load(ema, (run / "ckpt_ema.pt").string());
    torch::load(opt, (run / "ckpt_optim.pt").string());
    std::fprintf(stderr, "resumed after epoch %d\n", state["epoch"].get<int>());
  } else if (!a.init.empty()) {
    // A shape mismatch makes torch::load throw with the parameter's name: a clear refusal.
    try {
      torch::load(net, a.init);
    } catch (const c10::Error& e) {
      std::fprintf(stderr, "--init %s: not weights of this architecture: %s\n", a.init.c_str(),
                   e.what_without_backtrace());
      return false;
    }
    pd::copy_state(ema, net);
    std::fprintf(stderr, "initialised from %s\n", a.init.c_str());
  }
  return true;
}

// Minibatch k of the epoch (in `order`), each sample augmented with its own seed.
std::vector<pd::Sample> augmented_batch(const TrainRun& t, const std::vector<std::size_t>& order,
                                        int epoch, std::size_t k, std::vector<std::size_t>& idx) {
  const int camera_rows = 240;
  const std::size_t n = t.train_set.size();
  const auto batch_size = static_cast<std::size_t>(t.a.batch);
  std::vector<pd::Sample> batch;
  for (std::size_t i = k * batch_size; i < std::min(n, (k + 1) * batch_size); ++i) {
    pd::Sample s = t.train_set[order[i]];
    std::mt19937_64 r(t.a.seed ^ (static_cast<std::uint64_t>(epoch) << 32) ^
                      (order[i] * 0x9E3779B97F4A7C15ULL));
    pd::augment(s, t.cfg.input_width, camera_rows, r);
    idx.push_back(batch.size());
    batch.push_back(std::move(s));
  }
  return batch;
}

// One epoch over the shuffled training set: a step per minibatch, the EMA after each.
EpochLosses train_epoch(TrainRun& t, int epoch) {
  const Args& a = t.a;
  t.net->train();
  const std::size_t n = t.train_set.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 shuf(a.seed * 1000003ULL + static_cast<std::uint64_t>(epoch));
  std::shuffle(order.begin(), order.end(), shuf);
  EpochLosses l;
  for (std::size_t k = 0; k < t.sched.steps_per_epoch; ++k) {
    std::vector<std::size_t> idx;
    const std::vector<pd::Sample> batch = augmented_batch(t, order, epoch, k, idx);
    const double lr = t.sched.lr_at(a.lr, t.step);
    for (auto& g : t.opt.param_groups())
      static_cast<torch::optim::AdamWOptions&>(g.options()).lr(lr);
    auto x = to_float(pd::pixels_batch(batch, idx, t.cfg.input_width, t.cfg.input_height));
    auto out = t.net->forward(x);
    auto loss = pd::detection_loss(out, pd::targets_batch(batch, idx), t.cfg, {});
    t.opt.zero_grad();
    loss.total.backward();
    torch::nn::utils::clip_grad_norm_(t.net->parameters(), 10.0);
    t.opt.step();
    ++t.step;
    ++t.steps_this_run;
    const double decay = 0.999 * (1.0 - std::exp(-static_cast<double>(t.step) / 300.0));
    pd::ema_update(t.ema, t.net, decay);
    l.box += loss.box;
    l.cls += loss.cls;
    l.dfl += loss.dfl;
    l.total += loss.total.item<double>();
    ++l.count;
    if (k % 10 == 0 || k + 1 == t.sched.steps_per_epoch) {
      const double el = std::chrono::duration<double>(Clock::now() - t.t0).count();
      const double rate = static_cast<double>(t.steps_this_run) / el;
      const double eta = static_cast<double>(t.sched.total_steps - t.step) / rate;
      const int cnt = l.count;
      std::fprintf(stderr,
                   "epoch %d/%d step %zu/%zu loss %.4f (box %.4f cls %.4f dfl %.4f) lr %.5f  "
                   "%.2f it/s %.1f img/s  elapsed %s ETA %s\n",
                   epoch, a.epochs, k + 1, t.sched.steps_per_epoch, l.total / cnt, l.box / cnt,
                   l.cls / cnt, l.dfl / cnt, lr, rate, rate * a.batch,
                   hms(el + t.prior_seconds).c_str(), hms(eta).c_str());
    }
  }
  return l;
}

// The loss and mAP plots and report.json from the run's history.
void write_progress(const TrainRun& t, const json& state, double el) {
  std::vector<double> tl, vl, tb, tc, td, vm;
  for (const auto& e : state["history"]) {
    tl.push_back(e["train_loss"]);
    vl.push_back(e["val_loss"]);
    tb.push_back(e["train_box"]);
    tc.push_back(e["train_cls"]);
    td.push_back(e["train_dfl"]);
    vm.push_back(e["val_map50"]);
  }
  pd::plot_png((t.run / "loss.png").string(), "detector loss (total = 7.5 box + 0.5 cls + 1.5 dfl)",
               {{"train total", tl, {200, 0, 0}},
                {"val total", vl, {0, 0, 200}},
                {"train box (CIoU)", tb, {0, 150, 0}},
                {"train cls (BCE)", tc, {150, 0, 150}},
                {"train dfl", td, {0, 150, 200}}});
  pd::plot_png((t.run / "map.png").string(), "val mAP@0.5 (fp32, EMA weights)",
               {{"val mAP@0.5", vm, {200, 0, 0}}});
  write_json(t.run / "report.json", {{"config", config_json(t.cfg)},
                                     {"seed", t.a.seed},
                                     {"data", t.a.data},
                                     {"best_map50", state["best_map"]},
                                     {"best_epoch", state.value("best_epoch", 0)},
                                     {"train_seconds", el},
                                     {"history", state["history"]}});
}

// After an epoch: validation of the EMA weights, its history entry, the checkpoints (and
// the best weights), state.json, plots and report.
void end_epoch(TrainRun& t, int epoch, const EpochLosses& l, json& state) {
  const int cnt = l.count;
  const auto v = eval_fp32(&t.ema, nullptr, t.val_set, t.cfg, 32, true);
  const double el = std::chrono::duration<double>(Clock::now() - t.t0).count() + t.prior_seconds;
  json h = {{"epoch", epoch},
            {"train_loss", l.total / cnt},
            {"train_box", l.box / cnt},
            {"train_cls", l.cls / cnt},
            {"train_dfl", l.dfl / cnt},
            {"val_loss", v.loss},
            {"val_map50", v.map},
            {"val_ap50", v.ap},
            {"seconds", el}};
  state["history"].push_back(h);
  std::fprintf(
      stderr,
      "epoch %d done: train loss %.4f val loss %.4f val mAP@0.5 %.4f (AP %.3f %.3f %.3f) [%s]\n",
      epoch, l.total / cnt, v.loss, v.map, v.ap[0], v.ap[1], v.ap[2], hms(el).c_str());
  torch::save(t.net, (t.run / "ckpt_model.pt").string());
  torch::save(t.ema, (t.run / "ckpt_ema.pt").string());
  torch::save(t.opt, (t.run / "ckpt_optim.pt").string());
  if (v.map > state["best_map"].get<double>()) {
    state["best_map"] = v.map;
    state["best_epoch"] = epoch;
    torch::save(t.ema, (t.run / "best_ema.pt").string());
  }
  state["epoch"] = epoch;
  state["step"] = t.step;
  state["seconds"] = el;
  write_json(t.run / "state.json", state);
  write_progress(t, state, el);
}

int train(const Args& a) {
  torch::manual_seed(a.seed);
  at::set_num_threads(a.threads);
  fs::create_directories(a.run);
  pd::DetectorConfig cfg;
  cfg.widths = a.widths;
  cfg.depth = a.depth;
  cfg.head_box = cfg.head_cls = a.head;
  std::string err;
  auto train_set = pd::load_split(a.data, "train", cfg.input_width, cfg.input_height, err, a.limit);
  if (train_set.empty()) return std::fprintf(stderr, "%s\n", err.c_str()), 1;
  auto val_set = pd::load_split(a.data, "val", cfg.input_width, cfg.input_height, err, a.limit);
  if (val_set.empty()) return std::fprintf(stderr, "%s\n", err.c_str()), 1;
  pd::Detector net(cfg), ema(cfg);
  pd::copy_state(ema, net);
  std::int64_t params = 0;
  for (const auto& p : net->parameters())
    params += p.numel();
  std::fprintf(stderr,
               "detector: %zu nodes, %zu convs, %lld parameters; train %zu, val %zu images\n",
               net->nodes.size(), net->convs.size(), static_cast<long long>(params),
               train_set.size(), val_set.size());
  torch::optim::AdamW opt(net->parameters(),
                          torch::optim::AdamWOptions(a.lr).betas({0.9, 0.999}).weight_decay(5e-4));
  const fs::path run(a.run);
  json state = {
      {"epoch", 0}, {"step", 0}, {"history", json::array()}, {"best_map", -1.0}, {"seconds", 0.0}};
  if (!restore_run(a, run, net, ema, opt, state)) return 1;
  write_json(run / "config.json", {{"model", config_json(cfg)},
                                   {"args",
                                    {{"data", a.data},
                                     {"epochs", a.epochs},
                                     {"batch", a.batch},
                                     {"lr", a.lr},
                                     {"seed", a.seed},
                                     {"init", a.init},
                                     {"threads", a.threads},
                                     {"limit", a.limit}}}});
  TrainRun t{a, cfg, run, net, ema, opt, train_set, val_set};
  const std::size_t n = train_set.size();
  t.sched.steps_per_epoch =
      (n + static_cast<std::size_t>(a.batch) - 1) / static_cast<std::size_t>(a.batch);
  t.sched.total_steps = t.sched.steps_per_epoch * static_cast<std::size_t>(a.epochs);
  t.sched.warmup = std::min<std::size_t>(t.sched.steps_per_epoch, 300);
  t.step = state["step"];
  t.prior_seconds = state["seconds"];
  t.t0 = Clock::now();
  for (int epoch = state["epoch"].get<int>() + 1; epoch <= a.epochs; ++epoch) {
    const EpochLosses l = train_epoch(t, epoch);
    end_epoch(t, epoch, l, state);
  }
  return 0;
}

double median_ms(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// The folded model's activation ranges on the calibration images, in batches of 32.
pd::Calibration calibrate(const pd::FoldedModel& folded, const std::vector<pd::Sample>& calib,
                          const pd::DetectorConfig& cfg) {
  pd::Calibration cal;
  for (std::size_t b0 = 0; b0 < calib.size(); b0 += 32) {
    std::vector<std::size_t> idx;
    for (std::size_t i = b0; i < std::min(calib.size(), b0 + 32); ++i)
      idx.push_back(i);
    std::vector<torch::Tensor> v, pre;
    pd::run_folded(folded,
                   to_float(pd::pixels_batch(calib, idx, cfg.input_width, cfg.input_height)), v,
                   &pre, torch::kFloat64);
    cal.observe(v, pre);
  }
  return cal;
}

struct BitExact {
  std::size_t checked = 0, mismatches = 0;
};

// Bit-exactness: the engine (both kernel paths) against the integer torch reference on the
// first val images; with --golden, the first image and its head bytes for the firmware's
// tests.
BitExact check_bit_exact(const Args& a, pd::EngineRunner& eng, const pd::QuantModel& qm,
                         const std::vector<pd::Sample>& val, const pd::DetectorConfig& cfg) {
  BitExact r;
  const std::size_t nchk = std::min<std::size_t>(8, val.size());
  std::vector<std::size_t> idx(nchk);
  std::iota(idx.begin(), idx.end(), 0);
  const auto px = pd::pixels_batch(val, idx, cfg.input_width, cfg.input_height);
  const auto vals = pd::run_int(qm, px);
  for (std::size_t i = 0; i < nchk; ++i) {
    for (pp::KernelPath path : {pp::KernelPath::kReference, pp::KernelPath::kOptimised}) {
      eng.run(val[i].pixels.data(), cfg.input_width, cfg.input_height, path);
      r.mismatches += pd::head_mismatches(eng, qm, vals, static_cast<int>(i));
      ++r.checked;
    }
  }
  if (!a.golden.empty()) {  // golden pair for the firmware tests: input + head bytes
    fs::create_directories(a.golden);
    std::ofstream in(fs::path(a.golden) / "input_320x256.gray", std::ios::binary);
    in.write(reinterpret_cast<const char*>(val[0].pixels.data()),
             static_cast<std::streamsize>(val[0].pixels.size()));
    std::ofstream out(fs::path(a.golden) / "heads.i8", std::ios::binary);
    for (const auto& h : qm.f.head) {
      for (int node : {h.box_node, h.cls_node}) {
        auto t = vals[static_cast<std::size_t>(node)][0].permute({1, 2, 0}).contiguous().to(
            torch::kInt8);
        out.write(reinterpret_cast<const char*>(t.data_ptr<std::int8_t>()), t.numel());
      }
    }
  }
  return r;
}

struct Latency {
  double folded_ms = 0, module_ms = 0, int8_ms = 0;
};

// Latency, one thread each, same input: median of --bench runs after 3 warm-up runs.
Latency measure_latency(const Args& a, const pd::FoldedModel& folded, pd::Detector& net,
                        pd::EngineRunner& eng, const std::vector<pd::Sample>& val,
                        const pd::DetectorConfig& cfg) {
  at::set_num_threads(1);
  std::vector<double> t_fold, t_mod, t_int;
  const auto x = to_float(pd::pixels_batch(val, {0}, cfg.input_width, cfg.input_height));
  for (int i = 0; i < a.bench + 3; ++i) {
    auto s0 = Clock::now();
    std::vector<torch::Tensor> vv;
    pd::run_folded(folded, x, vv, nullptr);
    auto s1 = Clock::now();
    auto o = net->forward(x);
    auto s2 = Clock::now();
    eng.run(val[0].pixels.data(), cfg.input_width, cfg.input_height, pp::KernelPath::kOptimised);
    auto s3 = Clock::now();
    if (i < 3) continue;
    t_fold.push_back(std::chrono::duration<double, std::milli>(s1 - s0).count());
    t_mod.push_back(std::chrono::duration<double, std::milli>(s2 - s1).count());
    t_int.push_back(std::chrono::duration<double, std::milli>(s3 - s2).count());
  }
  return {median_ms(t_fold), median_ms(t_mod), median_ms(t_int)};
}

int export_mode(const Args& a) {
  torch::manual_seed(a.seed);
  at::set_num_threads(a.threads);
  const fs::path run(a.run);
  json cj;
  {
    std::ifstream f(run / "config.json");
    if (!f) return std::fprintf(stderr, "no %s\n", (run / "config.json").c_str()), 1;
    f >> cj;
  }
  const pd::DetectorConfig cfg = config_from(cj["model"]);
  pd::Detector net(cfg);
  const fs::path wpath =
      fs::exists(run / "best_ema.pt") ? run / "best_ema.pt" : run / "ckpt_ema.pt";
  torch::load(net, wpath.string());
  net->eval();
  std::string err;
  auto calib = pd::load_split(a.data, "train", cfg.input_width, cfg.input_height, err, a.calib);
  auto val = pd::load_split(a.data, "val", cfg.input_width, cfg.input_height, err);
  auto test = pd::load_split(a.data, "test", cfg.input_width, cfg.input_height, err);
  if (calib.empty() || val.empty()) return std::fprintf(stderr, "%s\n", err.c_str()), 1;
  torch::NoGradGuard ng;
  const pd::FoldedModel folded = pd::fold(net);
  const pd::QuantModel qm = pd::quantise(folded, calibrate(folded, calib, cfg));
  std::vector<std::uint8_t> bytes = pd::export_model(qm);
  {
    fs::create_directories(fs::path(a.model).parent_path());
    std::ofstream f(a.model, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  }
  pd::EngineRunner eng;
  if (!eng.init(bytes)) return std::fprintf(stderr, "%s\n", eng.error.c_str()), 1;
  std::fprintf(stderr, "wrote %s: %zu bytes, %zu layers, %zu tensors, arena %zu bytes\n",
               a.model.c_str(), bytes.size(), eng.model.layer_count(), eng.model.tensor_count(),
               eng.model.arena_bytes_required());
  const BitExact bx = check_bit_exact(a, eng, qm, val, cfg);
  std::fprintf(stderr, "bit-exact check: %zu runs, %zu mismatching head bytes\n", bx.checked,
               bx.mismatches);
  // accuracy
  const auto v32 = eval_fp32(&net, nullptr, val, cfg, 32, false);
  const auto v32f = eval_fp32(nullptr, &folded, val, cfg, 32, false);
  const auto v8 = eval_int8(eng, val, cfg);
  EvalResult t32, t8;
  if (!test.empty()) {
    t32 = eval_fp32(&net, nullptr, test, cfg, 32, false);
    t8 = eval_int8(eng, test, cfg);
  }
  std::fprintf(stderr, "val  mAP@0.5 fp32 %.4f (folded %.4f) int8 %.4f\n", v32.map, v32f.map,
               v8.map);
  std::fprintf(stderr, "test mAP@0.5 fp32 %.4f int8 %.4f\n", t32.map, t8.map);
  const Latency lat = measure_latency(a, folded, net, eng, val, cfg);
  const double mf = lat.folded_ms, mm = lat.module_ms, mi = lat.int8_ms;
  std::fprintf(stderr,
               "latency (1 thread, median of %d): libtorch fp32 folded %.2f ms, fp32 module (BN) "
               "%.2f ms, int8 engine (%s) %.2f ms -> %.2fx\n",
               a.bench, mf, mm, pp::optimised_isa(), mi, mf / mi);
  json rep = {{"model_file", a.model},
              {"bytes", bytes.size()},
              {"weights", wpath.string()},
              {"layers", eng.model.layer_count()},
              {"tensors", eng.model.tensor_count()},
              {"arena_bytes", eng.model.arena_bytes_required()},
              {"calibration_images", calib.size()},
              {"bitexact_runs", bx.checked},
              {"bitexact_mismatching_bytes", bx.mismatches},
              {"val",
               {{"fp32_map50", v32.map},
                {"fp32_folded_map50", v32f.map},
                {"int8_map50", v8.map},
                {"fp32_ap50", v32.ap},
                {"int8_ap50", v8.ap},
                {"images", val.size()}}},
              {"test",
               {{"fp32_map50", t32.map},
                {"int8_map50", t8.map},
                {"fp32_ap50", t32.ap},
                {"int8_ap50", t8.ap},
                {"images", test.size()}}},
              {"latency_ms",
               {{"threads", 1},
                {"runs", a.bench},
                {"libtorch_fp32_folded", mf},
                {"libtorch_fp32_module", mm},
                {"int8_engine_optimised", mi},
                {"isa", pp::optimised_isa()},
                {"speedup_vs_folded", mf / mi}}}};
  write_json(run / "export_report.json", rep);
  return bx.mismatches == 0 ? 0 : 3;
}

// Evaluates a model file with the firmware engine + decoder (and, with --run, the fp32
// checkpoint) on one split: parallax-train-detector eval --data DIR --model F [--run RUN]
// [--split test].
int eval_mode(const Args& a, const std::string& split) {
  at::set_num_threads(a.threads);
  std::ifstream f(a.model, std::ios::binary);
  std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(f),
                                  std::istreambuf_iterator<char>()};
  pd::EngineRunner eng;
  if (!eng.init(bytes)) return std::fprintf(stderr, "%s\n", eng.error.c_str()), 1;
  const auto& in = eng.model.tensor(eng.model.input_tensor()).shape;
  pd::DetectorConfig cfg;
  cfg.input_width = in.width;
  cfg.input_height = in.height;
  std::string err;
  auto s = pd::load_split(a.data, split, cfg.input_width, cfg.input_height, err);
  if (s.empty()) return std::fprintf(stderr, "%s\n", err.c_str()), 1;
  const auto r8 = eval_int8(eng, s, cfg);
  json rep = {{"model", a.model},   {"data", a.data},       {"split", split},
              {"images", s.size()}, {"int8_map50", r8.map}, {"int8_ap50", r8.ap}};
  std::fprintf(stderr, "%s (%zu images): int8 mAP@0.5 %.4f (AP person %.4f box %.4f pillar %.4f)\n",
               split.c_str(), s.size(), r8.map, r8.ap[0], r8.ap[1], r8.ap[2]);
  if (!a.run.empty() && a.run != "-") {
    json cj;
    std::ifstream cf(fs::path(a.run) / "config.json");
    cf >> cj;
    const pd::DetectorConfig c2 = config_from(cj["model"]);
    pd::Detector net(c2);
    const fs::path run(a.run);
    torch::load(
        net,
        (fs::exists(run / "best_ema.pt") ? run / "best_ema.pt" : run / "ckpt_ema.pt").string());
    const auto r32 = eval_fp32(&net, nullptr, s, c2, 32, false);
    rep["fp32_map50"] = r32.map;
    rep["fp32_ap50"] = r32.ap;
    std::fprintf(stderr, "%s: fp32 mAP@0.5 %.4f (AP %.4f %.4f %.4f)\n", split.c_str(), r32.map,
                 r32.ap[0], r32.ap[1], r32.ap[2]);
  }
  std::printf("%s\n", rep.dump().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  std::string widths, split = "test";
  parallax::cli::Cli cli("parallax-train-detector",
                         "Trains the Parallax YOLOv8-family detector with libtorch on the CPU, "
                         "and quantises / exports / evaluates it.");
  declare_options(cli, a, widths, split);
  if (argc < 2) {
    std::fputs(cli.app().help().c_str(), stderr);
    return 2;
  }
  if (const auto exit = cli.parse(argc, argv)) return *exit;
  if (!widths.empty()) (void)set_widths(widths, a.widths);
  a.mode = cli.app().get_subcommands().front()->get_name();
  if (a.mode == "train") return train(a);
  if (a.mode == "export") return export_mode(a);
  if (a.run.empty()) a.run = "-";
  return eval_mode(a, split);
}
