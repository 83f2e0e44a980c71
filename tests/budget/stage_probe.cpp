// parallax_stage_probe: runs every firmware stage once on fixed inputs (stage_pipeline.hpp)
// so that callgrind counts each stage's instructions (Ir) deterministically. The budgets
// it is checked against come from firmware/exec/timing_budget.hpp, printed by
// --print-budgets, so the check (check_stage_budgets.sh) and the table cannot disagree.
//
// Under callgrind (--collect-atstart=no) each stage is bracketed by
// CALLGRIND_TOGGLE_COLLECT and followed by CALLGRIND_DUMP_STATS_AT("stage:<name>"), so
// every stage ends up in its own dump with its own totals. All stages run once unmeasured
// first (warm-up: lazy binding, first-touch paths), then once measured. A stage's prepare()
// (the local map's starting state) runs before each run, outside the bracket.
//
//   parallax_stage_probe --print-budgets       "budget <stage> <instructions>" per stage
//   parallax_stage_probe [--models DIR]        run the stages (under callgrind: measured)
#include <valgrind/callgrind.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "firmware/exec/timing_budget.hpp"
#include "tests/budget/stage_pipeline.hpp"

namespace {

using parallax::budget::kStages;

// The probe's stages and the budget table must name the same stages in the same order.
constexpr bool same_stages() {
  if (kStages.size() != parallax::exec::kTimingBudget.stages.size()) return false;
  for (std::size_t i = 0; i < kStages.size(); ++i) {
    const char* a = kStages[i].name;
    const char* b = parallax::exec::kTimingBudget.stages[i].name;
    while (*a != '\0' && *a == *b)
      ++a, ++b;
    if (*a != *b) return false;
  }
  return true;
}
static_assert(same_stages(), "stage_pipeline's stages must match kTimingBudget.stages");

}  // namespace

int main(int argc, char** argv) {
  namespace pb = parallax::budget;
  if (argc > 1 && std::strcmp(argv[1], "--print-budgets") == 0) {
    for (const auto& s : parallax::exec::kTimingBudget.stages)
      std::printf("budget %s %llu\n", s.name, static_cast<unsigned long long>(s.instructions));
    return 0;
  }
  std::string models_dir = PARALLAX_MODELS_DIR;
  if (argc > 2 && std::strcmp(argv[1], "--models") == 0) models_dir = argv[2];
  static pb::Pipeline p;  // large (engine tables, frames): not on the stack
  if (!pb::setup(p, models_dir)) return 2;
  if (RUNNING_ON_VALGRIND == 0)
    std::printf("probe: not under callgrind, no instruction counts (run check_stage_budgets.sh)\n");
  for (const pb::StageFn& s : kStages) {
    if (s.prepare != nullptr) s.prepare(p);
    if (!s.fn(p)) {  // warm-up
      std::fprintf(stderr, "probe: stage %s failed\n", s.name);
      return 3;
    }
  }
  pb::reset_control(p);  // the measured pass starts from the same control state
  bool ok = true;
  for (const pb::StageFn& s : kStages) {
    if (s.prepare != nullptr) s.prepare(p);
    CALLGRIND_TOGGLE_COLLECT;
    ok = s.fn(p) && ok;
    CALLGRIND_TOGGLE_COLLECT;
    const std::string tag = std::string("stage:") + s.name;
    CALLGRIND_DUMP_STATS_AT(tag.c_str());
  }
  int depth_ok = 0;
  for (std::size_t i = 0; i < p.depth.box_count; ++i)
    depth_ok += p.depth.boxes[i].ok() ? 1 : 0;
  std::printf("probe: %zu detections, %d with a distance, band %s, state [", p.detections.count,
              depth_ok, pb::pp::to_string(p.depth.band.status));
  for (const float v : p.state)
    std::printf(" %.3f", static_cast<double>(v));
  std::printf(" ], action %zu, command id 0x%03x\n", p.action, p.command.id());
  const pb::pmap::LocalMapView& map = p.map->view();
  std::printf("probe: local map: %d occupied cells, plan %s (%d expansions), shield %s\n",
              p.map->grid().occupied_cells(), pb::pmap::to_string(map.plan.status),
              map.plan.expansions, parallax::control::to_string(p.shield_result.reason));
  // The measured work must be real work: the scene has obstacles the detector finds.
  // The local map's frame must make the planner search (the straight way is blocked).
  if (!ok || p.detections.count == 0 || depth_ok == 0 || map.plan.expansions == 0) {
    std::fprintf(stderr, "probe: the stages did not produce the expected results\n");
    return 4;
  }
  return 0;
}
