// The timing budgets of the firmware: one constexpr table, per stage and per task, used by
// the deterministic CI check (tests/budget: instruction counts under callgrind), the
// wall-time benchmark (parallax_bench_stages) and its report (tests/budget/stage_report.py).
//
// Per stage, four figures:
//   measured_ir   instructions (callgrind Ir) of one run of the stage on the probe's fixed
//                 input (tests/budget/stage_pipeline.hpp: the demo room, 5 detections; for
//                 local_map that frame's readings into a map already holding 10 of them),
//                 x86-64 release build, GCC 12, AVX2 kernels, on the tree they were last
//                 measured at (control_cycle with the safety supervisor). Repeated runs give
//                 identical counts (callgrind is deterministic); a change of the code or the
//                 compiler moves them, so re-measure (check_stage_budgets.sh prints them)
//                 when a budget is deliberately changed.
//   instructions  the CI budget: measured_ir + 15 % (kIrMarginPercent), rounded up. It is
//                 a regression fence for this input, not a worst case: depth grows with the
//                 number and size of the boxes (at most kMaxDetections boxes of at most
//                 kMaxBoxRoiPx pixels), the detector does not (fixed graph).
//   host_us       wall-time budget on this host class (2-core x86-64 VM, AMD EPYC), checked
//                 against the firmware's own stage times in realtime missions (tools/parallax
//                 latency). The long stages (rectify, detect, depth): 1.5× the larger
//                 thread-CPU-time p99 of two parallax_bench_stages runs on the loaded shared
//                 VM (load average ~10 on 2 cores; local_map: see its row), rounded up. The
//                 short stages (capture, state, policy, control_cycle) run once a frame or
//                 cycle after stages that stream megabytes, so in the firmware their code and
//                 data come from memory, not from the caches a benchmark loop keeps warm:
//                 1.5× the larger of the wall-time p99 of parallax_bench_stages'
//                 BM_StageCold (64 MiB written between iterations: L1, L2 and the 32 MiB L3
//                 evicted) and the realtime missions' p99, rounded up to 10 µs. (Their
//                 earlier budgets, 1.5× a warm loop's thread-CPU p99, were 4-10× below what
//                 the firmware measures: state 2 µs warm, 21 µs cold.)
//   a72_measured  aarch64 instructions of the same run: the cross build (GCC 12
//                 aarch64-linux-gnu, Release -O3, the NEON kernels) under Debian's qemu-aarch64
//                 -cpu cortex-a72 with the TCG plugin tools/a72/insn_classes.c, counted
//                 between the probe's stage markers (deterministic for the same binary,
//                 input and invocation; `tools/parallax a72` prints them).
//   a72_instructions  the aarch64 CI budget: a72_measured + 15 %, rounded up (the aarch64
//                 lane's stage_instruction_budgets_aarch64).
//   a72_us        MODELLED need on a Cortex-A72 at 1.5 GHz (Raspberry Pi 4 class), one
//                 core, from the measured class mix, not measured on an A72 (none here):
//                 cycles = max(pipe bounds from the Software Optimization Guide's issue
//                 rates, instructions / 3) × 1.5 + load micro-ops × a stall per load for
//                 the stage's working set (0 in L1, 0.3 in L2, 1.0 beyond 1 MB), rounded
//                 up to whole µs. The model and its assumptions: tools/a72/README.md and
//                 every report's "model" (out/a72/a72.json); docs/timing.md.
//
// Per task: period, and the execution-time budget C (the sum of its stages plus an
// allowance for what the probe does not run: HAL I/O, hand-over, telemetry).
//
// The perception stages: capture, rectify, detect, depth, local_map (the occupancy-grid
// policy's map frame; in the perception job the map update runs as part of the state and
// the grid shield after the policy's Q values, the probe runs them as one stage), state,
// policy. The control stage: control_cycle.
//
// Result, stated plainly: on the host the two tasks use U = Σ C/T = 0.31, far below the
// Liu–Layland bound for two tasks (0.828). On the A72 model the perception stages need
// ~47 ms per frame on one core (detector 29.8 ms with the int8 SMULL/SADALP kernels, depth
// 13.5 ms with the NEON census, rectify 2.6 ms, local map 0.7 ms): within the 100 ms period
// with half of it spare; U = 0.54 is below the Liu–Layland bound. The targets for the
// detector (35 ms on one core) and for rectify + depth + bands (20 ms) are met. The dense
// bands run on a second core beside the detector in the firmware (exec::HelperThread), and
// with --detect-workers the detector's large convolutions split across more cores
// (exec::WorkerPool): with one worker the job's modelled critical path is ~36 ms (target
// 50 ms; the helper cores' checks at the end of this file). The probe runs every stage on
// one thread (and the split detector's parts one after another, each counted on its own).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "hal/clock.hpp"

namespace parallax::exec {

enum class BudgetTask : std::uint8_t { kControl = 0, kPerception = 1 };

inline constexpr std::uint64_t kIrMarginPercent = 15;

// measured + 15 %, rounded up to a multiple of 100 instructions.
constexpr std::uint64_t ir_budget(std::uint64_t measured_ir) {
  const std::uint64_t with_margin = (measured_ir * (100 + kIrMarginPercent) + 99) / 100;
  return (with_margin + 99) / 100 * 100;
}

struct StageBudget {
  const char* name = "";
  BudgetTask task = BudgetTask::kPerception;
  std::uint64_t measured_ir = 0;
  std::uint64_t instructions = 0;  // CI budget (callgrind Ir)
  std::uint32_t host_us = 0;
  std::uint32_t a72_us = 0;            // modelled A72 time (tools/a72), µs
  std::uint64_t a72_measured = 0;      // aarch64 instructions (tools/a72/insn_classes.c)
  std::uint64_t a72_instructions = 0;  // CI budget on aarch64: a72_measured + 15 %
  // The stage runs only with some policies (local_map: the occupancy-grid flag), so a
  // firmware run without it is not over budget (tools/latency); the probe always runs it.
  bool conditional = false;
};

struct TaskBudget {
  const char* name;
  hal::TimeNs period_ns;
  std::uint32_t host_us;  // execution-time budget C on the host
  std::uint32_t a72_us;   // modelled C on the A72 (one core)
};

struct TimingBudget {
  std::array<StageBudget, 8> stages{};
  std::array<TaskBudget, 2> tasks{};  // indexed by BudgetTask
};

namespace budget_detail {
constexpr StageBudget stage(const char* name, BudgetTask task, std::uint64_t measured_ir,
                            std::uint32_t host_us, std::uint64_t a72_measured,
                            std::uint32_t a72_modelled_us, bool conditional = false) {
  return {name,         task,
          measured_ir,  ir_budget(measured_ir),
          host_us,      a72_modelled_us,
          a72_measured, ir_budget(a72_measured),
          conditional};
}
}  // namespace budget_detail

// Stage order = execution order of one perception job; control_cycle is the control job.
inline constexpr TimingBudget kTimingBudget{
    {{
        // capture: side-by-side YUYV 640×240 → two grey 320×240 images (V4L2 backend)
        // (host: BM_StageCold wall p99 56 µs; realtime missions p99 126 µs, the largest of six
        // quiet-machine paper6x6 missions, docs/experiments/host-latency-2026-12-24.md)
        budget_detail::stage("capture", BudgetTask::kPerception, 105'476, 190, 66'574, 29),
        // rectify: fixed-point remap of both eyes (Rectifier, camera_sim.yaml); on x86-64 the
        // AVX2 rows (remap_avx2.cpp: 9.09 M Ir before them, the portable loop)
        budget_detail::stage("rectify", BudgetTask::kPerception, 1'377'437, 1'400, 6'784'035,
                             2'570),
        // detect: int8 detector 320×256 (optimised kernels) + decode + NMS
        budget_detail::stage("detect", BudgetTask::kPerception, 96'122'477, 13'100, 77'199'729,
                             29'758),
        // depth: census box depth of every detection + the dense lower band + the
        // quarter-resolution near band, with the matcher's AVX2 census, costs, window sums
        // and select (census_x86_avx2.cpp; the scalar matcher counted 92.3 M Ir; callgrind
        // has no AVX-512, so it counts the AVX2 costs, not the AVX-512 ones the host runs).
        // host_us is still the scalar matcher's (parallax_bench_stages then: p99 5.8 ms; now
        // thread-CPU p50 1.4-1.8 ms on the VM, docs/experiments/census-avx2-2026-12-24.md)
        budget_detail::stage("depth", BudgetTask::kPerception, 24'453'084, 8'600, 35'756'638,
                             13'519),
        // local_map: with an occupancy-grid policy only (conditional): the frame's readings,
        // mapping::LocalMap::update (grid update, sectors, subgoal planner) and the grid
        // shield's rollout. Probe: the demo room's readings into a map holding 1 s of them,
        // the goal behind the crate (plan kReached, 177 expansions). Host: 1.5× the largest
        // thread-CPU p99 of five runs (125-365 µs at load 4-7: the ~2 MB of grid and planner
        // state is evicted by the other processes; the median is 106-112 µs). The planner's
        // worst case, its whole budget of 6000 expansions spent, is about that budget
        // (parallax_bench_local_map BM_LocalMapWorst: median 410-440 µs, p99 440-560 µs).
        // Budget 1 ms, the local map's own target per frame: in ten realtime paper6x6
        // missions (tools/parallax latency --runs 10, the grid policy) the stage's p99 was
        // 606 µs and its max 638 µs, over the 550 µs the benchmark rule gave; the planner's
        // replan on the footprint alone (an enclosed robot) doubles its worst case.
        budget_detail::stage("local_map", BudgetTask::kPerception, 1'975'563, 1'000, 1'724'406, 722,
                             true),
        // state: what the perception task does with the deployed policy: the frame's
        // sectors through the sector memory, the shield's memory and its views (each
        // holding 6 s of frames), the frame's person boxes into the shield's person
        // sightings, goal relative to the pose, 7-value state. (host:
        // BM_StageCold wall p99 21 µs; realtime missions p99 83 µs, the largest of six
        // quiet-machine missions; 38 µs in missions on a machine at load 7, whose caches
        // other jobs kept warm)
        budget_detail::stage("state", BudgetTask::kPerception, 31'401, 130, 27'781, 10),
        // policy: 7→32→32→5 MLP, the sector-memory shield with its views (the deployed
        // profile's rollouts), the shielded choice. (host: BM_StageCold wall p99 32 µs;
        // realtime missions p99 82 µs, the largest of six quiet-machine missions)
        budget_detail::stage("policy", BudgetTask::kPerception, 66'512, 130, 59'487, 23),
        // control_cycle: decode + E2E-check 2 feedback frames, odometry, safety supervisor
        // step, limits + ramp, wheel speeds, encode + authenticate WHEEL_CMD (AES-128-CMAC,
        // ~1'600 Ir of it; can/SECOC.md) (no HAL I/O)
        // (host: BM_StageCold wall p99 19 µs)
        budget_detail::stage("control_cycle", BudgetTask::kControl, 6'888, 30, 8'668, 3),
    }},
    {{
        // host: 1.5 × the job's realtime p99, 324 µs, the largest of six quiet-machine
        // paper6x6 missions (p50 118-178 µs): the stage is ~10 µs of it, the rest the CAN
        // I/O. The host's user-space bus sends every frame as 15 datagrams, one per node slot
        // (one sendmmsg; the kernel's work per datagram, the ICMP for each empty slot, is
        // most of the job). The A72 allowance (SocketCAN: one write per frame): 500 µs.
        {"control", 10 * hal::kNsPerMs, 490, 500},
        // the perception stages' sum (+6 %) for I/O, hand-over, telemetry; local_map
        // included (+1'200 µs host, +722 µs A72 model), as if every policy ran it
        {"perception", 100 * hal::kNsPerMs, 26'100, 49'400},
    }},
};

// Σ C/T of the two tasks, and the Liu–Layland bound n(2^(1/n) − 1) for n = 2.
constexpr double utilisation_host() {
  double u = 0.0;
  for (const TaskBudget& t : kTimingBudget.tasks)
    u += static_cast<double>(t.host_us) * 1000.0 / static_cast<double>(t.period_ns);
  return u;
}
constexpr double utilisation_a72() {
  double u = 0.0;
  for (const TaskBudget& t : kTimingBudget.tasks)
    u += static_cast<double>(t.a72_us) * 1000.0 / static_cast<double>(t.period_ns);
  return u;
}
inline constexpr double kLiuLaylandBound2 = 0.8284271247461903;  // 2 (√2 − 1)

// Each task's budget covers its stages.
constexpr bool tasks_cover_stages() {
  for (std::size_t t = 0; t < kTimingBudget.tasks.size(); ++t) {
    std::uint64_t host = 0;
    std::uint64_t a72 = 0;
    for (const StageBudget& s : kTimingBudget.stages) {
      if (static_cast<std::size_t>(s.task) != t) continue;
      host += s.host_us;
      a72 += s.a72_us;
    }
    if (host > kTimingBudget.tasks[t].host_us || a72 > kTimingBudget.tasks[t].a72_us) return false;
  }
  return true;
}
static_assert(tasks_cover_stages(), "a task's budget must cover the sum of its stages");
static_assert(utilisation_host() <= kLiuLaylandBound2,
              "host budgets must be rate-monotonic schedulable (Liu-Layland, 2 tasks)");
// On the A72 model the tasks fit the Liu–Layland bound too (see the top comment): recorded
// here so a change that breaks it is visible in review.
static_assert(utilisation_a72() <= kLiuLaylandBound2,
              "A72 model changed: update the header comment");

// ---- The helper cores (EXECUTIVE.md, "Helper cores") --------------------------------------
// Helper threads run only inside a perception job (fork-join: the job waits for them before
// it ends), so they are not tasks: their work lengthens or shortens the job's response
// time, and each loads the core it is pinned to. With --realtime (fw_mission.cpp), from the
// last CPU down: perception, the detector's workers (--detect-workers), the band helper,
// then control on a CPU of its own when one is left, else with the band helper.
//
// A72, four cores, --detect-workers 1: CPU 3 perception, CPU 2 the detector's worker, CPU 1
// the band helper, CPU 0 control. MODELLED (tools/parallax a72, the report's detect_split:
// the probe's detector split in two, each part counted on its own): the detector's
// critical path is its serial layers + the slower part of each of its 50 split layers + a
// fork-join allowance of 30 µs per split layer (assumed, not measured).
inline constexpr std::uint32_t kA72DetectParts = 2;
inline constexpr std::uint32_t kA72DetectCriticalPathUs = 19'400;  // 2.35 + 15.53 + 1.5 ms
inline constexpr std::uint32_t kA72DetectWorkerUs = 15'600;        // the slower parts' sum
constexpr bool same_name(const char* a, const char* b) {
  while (*a != '\0' && *a == *b)
    ++a, ++b;
  return *a == *b;
}
constexpr const StageBudget& stage_budget(const char* name) {
  for (const StageBudget& s : kTimingBudget.stages) {
    if (same_name(s.name, name)) return s;
  }
  return kTimingBudget.stages[0];  // not reached for the names below (the asserts would fail)
}
// The perception job's response time with the helpers: capture, rectify, the split
// detector, then the rest in sequence (depth whole: an upper bound, as the dense bands,
// part of depth, overlap the detector on their own core).
constexpr std::uint32_t a72_perception_critical_path_us() {
  std::uint32_t us = 0;
  for (const StageBudget& s : kTimingBudget.stages) {
    if (s.task != BudgetTask::kPerception) continue;
    us += same_name(s.name, "detect") ? kA72DetectCriticalPathUs : s.a72_us;
  }
  return us;
}
inline constexpr std::uint32_t kA72CriticalPathTargetUs = 50'000;
static_assert(a72_perception_critical_path_us() <= kA72CriticalPathTargetUs,
              "the perception job's modelled critical path with the helper cores exceeds 50 ms");
// Each helper's work per job fits inside the job (it starts after rectify and ends before
// the job does), so a helper core carries at most that much per camera period: one thread
// on the core, nothing to preempt it but interrupts.
static_assert(kA72DetectWorkerUs <= kA72DetectCriticalPathUs,
              "the detector's worker must finish within the detector's critical path");
static_assert(stage_budget("capture").a72_us + stage_budget("rectify").a72_us +
                      stage_budget("depth").a72_us <=
                  a72_perception_critical_path_us(),
              "the band helper (the dense bands, at most the depth stage) must end in the job");
// Control alone on its core: its own utilisation (500 µs / 10 ms) is the core's load.
static_assert(kTimingBudget.tasks[0].a72_us * 1000LL < kTimingBudget.tasks[0].period_ns,
              "control must fit its period on its own core");

// Host, two CPUs, no detector workers: perception on CPU 1; control (SCHED_FIFO 80) and the
// band helper (60) on CPU 0, where control preempts the bands. Their response time
// R = C + ceil(R / T_control) * C_control (rate-monotonic response-time analysis; C the
// depth stage's budget, an upper bound for the bands) must end before the detector's
// budget does, or the job would wait for them.
constexpr std::uint64_t host_band_helper_response_us() {
  const std::uint64_t bands = stage_budget("depth").host_us;
  const std::uint64_t control = kTimingBudget.tasks[0].host_us;
  const auto period = static_cast<std::uint64_t>(kTimingBudget.tasks[0].period_ns / 1000);
  std::uint64_t r = bands;
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t next = bands + (r + period - 1) / period * control;
    if (next == r) break;
    r = next;
  }
  return r;
}
static_assert(host_band_helper_response_us() <= stage_budget("detect").host_us,
              "on the host the bands, preempted by control, must end before the detector");

}  // namespace parallax::exec
