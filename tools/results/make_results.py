#!/usr/bin/env python3
"""Writes docs/results.md from the reports in docs/reports/ (python3's standard library only).

docs/reports/manifest.json names every report the page cites, with the command that
reproduces it, the commit it was measured at and the machine. The page is never edited by
hand: change a report or the manifest, then run `tools/parallax results`.

  make_results.py [--root DIR] [--out FILE]   write the page (default docs/results.md)
  make_results.py [--root DIR] --check        exit 1 (with a diff) when the committed page
                                              differs from what the reports give
  make_results.py [--root DIR] --take NAME...  first copy fresh reports into docs/reports/:
                                              NAME is a manifest entry's file (or files
                                              pattern) or a section; the entry's `output`
                                              (relative to ROOT) is copied and its commit
                                              set to HEAD; then the page is written
"""

import argparse
import difflib
import glob
import json
import os
import re
import statistics
import subprocess
import sys
import textwrap

MAX_LINE = 100  # the repository's markdown line limit
GENERATOR = "tools/results/make_results.py"
COMMAND = "tools/parallax results"


class Report:
    """One manifest entry and the file it names."""

    def __init__(self, root, entry, ref, path):
        self.entry = entry
        self.ref = ref
        self.path = path  # relative to docs/reports
        self.abs = os.path.join(root, "docs", "reports", path)

    def __getitem__(self, key):
        return self.entry[key]

    def get(self, key, default=None):
        return self.entry.get(key, default)

    def json(self):
        with open(self.abs, encoding="utf-8") as f:
            return json.load(f)

    def text(self):
        with open(self.abs, encoding="utf-8") as f:
            return f.read()

    def commit(self):
        mark = {"run": "", "record": "", "added": "*"}[self["commit_from"]]
        return self["commit"] + mark


def load_reports(root):
    """Manifest entries in order, each with its reference (D1, H1, ...), globs expanded."""
    with open(os.path.join(root, "docs", "reports", "manifest.json"), encoding="utf-8") as f:
        manifest = json.load(f)
    prefix = {"demo": "D", "hil": "H", "policy": "P", "policy_rendered": "R", "policy_train": "N",
              "perception": "E", "latency": "L", "dds": "T", "faults": "F", "localmap": "M",
              "people": "W", "a72": "A"}
    count = {}
    by_section = {}
    for entry in manifest["reports"]:
        section = entry["section"]
        if section not in prefix:
            sys.exit(f"make_results: unknown section '{section}' in the manifest")
        if "files" in entry:  # one entry for a family of reports (one command)
            pattern = os.path.join(root, "docs", "reports", entry["files"])
            paths = sorted(os.path.relpath(p, os.path.join(root, "docs", "reports"))
                           for p in glob.glob(pattern))
            if not paths:
                sys.exit(f"make_results: no report matches {entry['files']}")
        else:
            paths = [entry["file"]]
        count[section] = count.get(section, 0) + 1
        ref = f"{prefix[section]}{count[section]}"
        for p in paths:
            r = Report(root, entry, ref, p)
            if not os.path.isfile(r.abs):
                sys.exit(f"make_results: the manifest names docs/reports/{p}, which is missing")
            by_section.setdefault(section, []).append(r)
            REFS[p] = ref
    return manifest, by_section


def pct(rate):
    return f"{100.0 * rate:.1f} %"


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return out


def para(text, indent=""):
    """A paragraph (or a list item, with indent) wrapped to the line limit."""
    return textwrap.wrap(text, MAX_LINE, subsequent_indent=indent, break_long_words=False,
                         break_on_hyphens=False)


def wrap_command(cmd, width=MAX_LINE):
    """A shell command split before its options (an option stays with its value) with ` \\`
    continuations, so that no line exceeds width."""
    groups = re.split(r" (?=--)", cmd)
    lines, cur = [], ""
    for g in groups:
        cand = g if not cur else cur + " " + g
        if len(cand) + 2 > width and cur:
            lines.append(cur + " \\")
            cur = "    " + g
        else:
            cur = cand
    lines.append(cur)
    return lines


def reproduce(reports):
    """The commands block under a table: one comment line and the command per reference."""
    out = ["```"]
    seen = set()
    for r in reports:
        if r.ref in seen:
            continue
        seen.add(r.ref)
        where = r.get("files", r.path)
        out.append(f"# {r.ref}: docs/reports/{where}, measured at {r.commit()}")
        out += wrap_command(r["command"])
    out.append("```")
    return out


REFS = {}  # report path → its reference, for notes that say "as <another report>"


def notes(reports):
    out = []
    seen = set()
    for r in reports:
        if r.ref in seen:
            continue
        seen.add(r.ref)
        text = [f"as {REFS[r['note_as']]}"] if r.get("note_as") else []
        text += [r["note"]] if r.get("note") else []
        if text:
            out += para(f"- {r.ref}: {'; '.join(text)}.", "  ")
    return out


def section_demo(reports):
    r = reports[0]
    d = r.json()
    alloc = d["heap_allocs_after_init"]
    rows = [
        ("outcome", d["outcome"]),
        ("world", d["world"]),
        ("time to goal (simulated)", f"{d['time_s']:.2f} s"),
        ("path driven / shortest", f"{d['path_length_m']:.2f} m / {d['shortest_path_m']:.2f} m"),
        ("path ratio", f"{d['path_ratio']:.3f}"),
        ("minimum clearance", f"{d['min_clearance_m']:.3f} m"),
        ("deadline misses", d["deadline_misses"]),
        ("dropped camera frames", d["dropped_frames"]),
        ("heap allocations after init", alloc),
        ("CAN frames (rejected)", f"{d['can_frames']} ({d['can_errors']})"),
        ("wall time", f"{d['wall_s']:.1f} s"),
    ]
    out = ["## Demo", ""]
    out += para("`tools/parallax demo`: the controller against the simulated robot on the "
                "paper's 6 m × 6 m arena, lockstep, the shipped models.") + [""]
    out += table(["figure", "value", "ref", "commit"],
                 [(k, v, r.ref, r.commit()) for k, v in rows])
    return out + [""] + reproduce(reports)


def soak_range(d):
    # "random:5000"…"5599", "clutter:9001"…"9100": the first world in full, the last seed.
    worlds = [m["world"] for m in d["per_mission"]]
    last = worlds[-1].split(":")[1].split(",")[0]
    return f"`{worlds[0]}`…`{last}`"


def section_hil(reports):
    rows = []
    tot = {"missions": 0, "goal": 0, "collision": 0, "timeout": 0, "misses": 0.0,
           "heap": 0.0, "can": 0.0}
    for r in reports:
        d = r.json()
        o = d["outcomes"]
        n = d["missions"]
        goal, coll, tout = o.get("goal", 0), o.get("collision", 0), o.get("timeout", 0)
        rows.append((r.ref, soak_range(d), n, f"{goal} ({pct(goal / n)})", coll, tout,
                     int(d["deadline_misses_total"]), int(d["heap_allocs_after_init_total"]),
                     int(d["can_errors_total"]), r.commit()))
        tot["missions"] += n
        tot["goal"] += goal
        tot["collision"] += coll
        tot["timeout"] += tout
        tot["misses"] += d["deadline_misses_total"]
        tot["heap"] += d["heap_allocs_after_init_total"]
        tot["can"] += d["can_errors_total"]
    n = tot["missions"]
    rows.append(("", "all", n, f"**{tot['goal']} ({pct(tot['goal'] / n)})**", tot["collision"],
                 tot["timeout"], int(tot["misses"]), int(tot["heap"]), int(tot["can"]), ""))
    out = ["## HIL on unseen worlds", ""]
    out += para("`parallax-soak`: parallax-sim and parallax-fw joined by CAN, the camera "
                "channel and lockstep time, one 60 s mission per random 6×6 world with 8 "
                "obstacles until the simulated hours are done. misses: deadline misses; heap: "
                "heap allocations after init; CAN: CAN errors (all summed over the missions).")
    out.append("")
    out += table(["ref", "worlds", "missions", "goal", "collision", "timeout", "misses",
                  "heap", "CAN", "commit"], rows)
    out += [""] + reproduce(reports)
    n = notes(reports)
    return out + ([""] + n if n else [])


def policy_row(r, d):
    ctrl = d["controller"].upper()
    worlds = f"`{d['worlds']}`"
    return (r.ref, worlds, ctrl, pct(d["success_rate"]), pct(d["collision_rate"]),
            pct(d["timeout_rate"]), f"{d['path_ratio_median']:.3f}",
            f"{d['min_clearance_m_median']:.3f} m", "yes" if r.get("held_out") else "no",
            r.commit())


def pooled(reports, controller):
    """Success / collision / timeout over every episode of the given controller's reports."""
    runs = []
    for r in reports:
        d = r.json()
        if d["controller"] == controller:
            runs += d["runs"]
    n = len(runs)
    if n == 0:
        return None
    rate = {k: sum(1 for x in runs if x["outcome"] == k) / n
            for k in ("goal", "collision", "timeout")}
    return n, rate


def policy_table(reports):
    rows = [policy_row(r, r.json()) for r in reports]
    header = ["ref", "worlds", "ctrl", "success", "collision", "timeout", "path", "clearance",
              "held out", "commit"]
    out = table(header, rows)
    dqn = [r for r in reports if r.json()["controller"] == "dqn"]
    if len(dqn) > 1:
        n, rate = pooled(dqn, "dqn")
        out.append("")
        out.append(f"DQN over the {n} episodes: **{pct(rate['goal'])} success**, "
                   f"{pct(rate['collision'])} collisions, {pct(rate['timeout'])} timeouts.")
    return out


def section_policy(analytic, rendered, training):
    out = ["## Policy", ""]
    out += para("`eval-policy`: the shipped `models/policy_dqn.pxpl` with the deployed "
                "shield (`control::deployed_shield_config()`, parallax-fw's defaults) in 60 s "
                "episodes on random 6×6 worlds with 8 obstacles. Success, collision and "
                "timeout rates of the episodes; path: median path ratio (driven ÷ shortest, "
                "successes); clearance: median minimum clearance; held out: the world set was "
                "first used for this measurement (nothing was chosen on it).") + [""]
    if analytic:
        out += para("Analytic observation (ground truth through the firmware's sector code, "
                    "stereo noise, 5 % detector dropout):") + [""]
        out += policy_table(analytic) + [""] + reproduce(analytic) + [""]
    if rendered:
        out += para("Rendered observation (the simulator's renderer, then the firmware's own "
                    "FramePipeline: int8 detector, stereo depth):") + [""]
        out += policy_table(rendered) + [""] + reproduce(rendered)
    if training:
        out += [""] + section_training(training)
    return out


def section_training(reports):
    rows = []
    for r in reports:
        d = r.json()
        to90 = d["episodes_to_90pct"]
        rows.append((r.ref, d["world"], d["seed"], d["episodes"], d["env"]["max_steps"],
                     d["first_success_episode"], to90 if to90 >= 0 else "never",
                     pct(d["overall_success_rate"]), f"{d['wall_s']:.0f} s", r.commit()))
    out = para("Training (`train-dqn`, its default recipe: Double DQN, Huber, n-step 3, the bare "
               "shield teaching with penalty 30; analytic observation): the first episode that "
               "reached the goal, the episode at which the success rate over the last "
               f"{reports[0].json()['success_window']} episodes first reached 90 %, the success "
               "rate over the whole run and its wall time. The paper reports its first success "
               "at episode 189 on paper6x6 and 382 on paper7x10.") + [""]
    out += table(["ref", "world", "seed", "episodes", "max steps", "first success", "90 % at",
                  "success", "wall", "commit"], rows)
    out += [""] + reproduce(reports)
    n = notes(reports)
    return out + ([""] + n if n else [])


LOCALMAP_SCENARIOS = (  # scenario, worlds prefix, what it is, targets of the grid DQN
    ("static", "random", "random 6×6 worlds with 8 obstacles, 60 s",
     {"success": 0.98, "collision": 0.01, "path_ratio": 1.15}),
    ("clutter", "clutter", "clutter courses (`clutter:SEED`, the generator's defaults), 100 s",
     {"success": 0.95, "collision": 0.02}),
)
HIL_POINTS = 0.03  # HIL lockstep within 3 points of the analytic rates


def localmap_kind(r, d):
    """(controller, state, run) of an eval-policy report or a parallax-soak summary."""
    if "per_mission" in d:  # the summary names no controller: the manifest entry does
        return r["controller"], r["state"], "HIL"
    state = "grid" if d.get("use_grid") else ("memory" if d.get("use_memory") else "camera")
    return d["controller"], state, "analytic"


def localmap_row(r, d):
    ctrl, state, run = localmap_kind(r, d)
    n = d["episodes"] if run == "analytic" else d["missions"]
    some = d["success_rate"] > 0  # medians are over the successes
    return (r.ref, f"{ctrl.upper()}, {state}", run, pct(d["success_rate"]),
            f"{pct(d['collision_rate'])} ({pct(d['at_fault_collision_rate'])})",
            pct(d["timeout_rate"]), f"{d['time_to_goal_s_median']:.1f} s" if some else "–",
            f"{d['path_ratio_median']:.3f}" if some else "–", n, r.commit())


def verdict(ok):
    return "met" if ok else "**not met**"


def localmap_targets(name, goals, ana, hil, who="DQN, grid"):
    """One line: the issue's targets for a scenario beside the measured values of `who` (the
    grid DQN's in Local map)."""
    r, d = ana
    parts = [f"success ≥ {100 * goals['success']:.0f} %: {pct(d['success_rate'])}, "
             f"{verdict(d['success_rate'] >= goals['success'])}",
             f"collisions ≤ {100 * goals['collision']:.0f} %: {pct(d['collision_rate'])}, "
             f"{verdict(d['collision_rate'] <= goals['collision'])}"]
    if "at_fault" in goals:
        parts.append(f"at-fault collisions ≤ {100 * goals['at_fault']:.0f} %: "
                     f"{pct(d['at_fault_collision_rate'])}, "
                     f"{verdict(d['at_fault_collision_rate'] <= goals['at_fault'])}")
    if "path_ratio" in goals:
        parts.append(f"path ratio ≤ {goals['path_ratio']:.2f}: {d['path_ratio_median']:.3f}, "
                     f"{verdict(d['path_ratio_median'] <= goals['path_ratio'])}")
    text = f"Targets, {name} ({who}, {r.ref}): " + "; ".join(parts)
    if hil:
        h, hd = hil
        gaps = {k: abs(hd[f"{k}_rate"] - d[f"{k}_rate"])
                for k in ("success", "collision", "timeout")}
        clean = hd["deadline_misses_total"] == 0 and hd["heap_allocs_after_init_total"] == 0
        text += (f"; HIL ({h.ref}) within {100 * HIL_POINTS:.0f} points of analytic: "
                 + ", ".join(f"{k} {100 * g:.1f}" for k, g in gaps.items())
                 + f" points, {verdict(all(g <= HIL_POINTS + 1e-9 for g in gaps.values()))}"
                 f"; HIL deadline misses {int(hd['deadline_misses_total'])}, allocations "
                 f"after init {int(hd['heap_allocs_after_init_total'])}, {verdict(clean)}")
        if not hd.get("complete", True):
            text += f" ({hd['missions']} of {hd['missions_requested']} missions: incomplete)"
    return para(text + ".")


def dropped_note(reports):
    """The sentence saying which per-episode arrays the section's reports were kept without."""
    dropped = sorted({f"`{k}`" for r in reports for k in r.get("drop", [])})
    if not dropped:
        return ""
    return (" Reports are kept without their per-episode arrays (the manifest's `drop`: "
            + ", ".join(dropped) + "; the page reads the rates and medians).")


def scenario_heading(title, what, mine, is_hil, hil_seeds):
    """A scenario's HIL reports and its heading paragraph: what it is, the analytic worlds
    and the HIL seeds."""
    worlds = sorted({d["worlds"] for r, d in mine if not is_hil(d)})
    hil = [(r, d) for r, d in mine if is_hil(d)]
    seeds = [f"`{w}`" for w in worlds] + [f"HIL {hil_seeds(d)}" for _, d in hil]
    return hil, para(f"{title}: {what} ({', '.join(seeds)}).") + [""]


def section_localmap(reports):
    out = ["## Local map (occupancy grid + subgoal)", ""]
    out += para("`eval-policy` (analytic observation, as in Policy) and `parallax-soak` "
                "(lockstep HIL, as in HIL on unseen worlds) per scenario. DQN, grid: "
                "`models/policy_dqn_grid.pxpl`, whose header selects the rolling occupancy "
                "grid's sectors, the subgoal and the grid shield; DQN, memory: "
                "`models/policy_dqn.pxpl` on the sector memory; APF and DWA: `--grid "
                "--subgoal --shield`, the same grid state, subgoal and shield. Collision: all "
                "collisions (at fault in brackets); to goal, path: the median time to goal and "
                "path ratio over the successes; n: episodes "
                "(analytic) or missions (HIL). The targets are the grid DQN's."
                + dropped_note(reports)) + [""]
    used = []
    for name, prefix, what, goals in LOCALMAP_SCENARIOS:
        mine = [(r, r.json()) for r in reports]
        mine = [(r, d) for r, d in mine if d["worlds"].split(":")[0] == prefix]
        if not mine:
            continue
        used += [r for r, _ in mine]
        hil, heading = scenario_heading(name.capitalize(), what, mine,
                                        lambda d: "per_mission" in d, soak_range)
        out += heading
        out += table(["ref", "controller", "run", "success", "collision (at fault)",
                      "timeout", "to goal", "path", "n", "commit"],
                     [localmap_row(r, d) for r, d in mine]) + [""]
        ana = [(r, d) for r, d in mine if localmap_kind(r, d) == ("dqn", "grid", "analytic")]
        hil = [(r, d) for r, d in hil if localmap_kind(r, d)[:2] == ("dqn", "grid")]
        if ana:
            out += localmap_targets(name, goals, ana[0], hil[0] if hil else None) + [""]
    out += reproduce(used)
    n = notes(used)
    return out + ([""] + n if n else [])


PEOPLE_SCENARIOS = (  # scenario, worlds without their seeds, what it is, the targets
    ("blind2", "random,moving=2", "two blind walkers in random 6×6 worlds with 8 obstacles",
     {"success": 0.85, "collision": 0.05, "at_fault": 0.01}),
    ("blind4", "random,moving=4,walks=cross", "four blind walkers, walks that may cross", None),
    ("blind6", "random,moving=6,walks=cross", "six blind walkers, walks that may cross", None),
    ("reactive2", "random,moving=2,walkers=reactive", "two reactive walkers", None),
    ("reactive4", "random,moving=4,walks=cross,walkers=reactive",
     "four reactive walkers, walks that may cross", {"success": 0.95, "collision": 0.02}),
    ("reactive6", "random,moving=6,walks=cross,walkers=reactive",
     "six reactive walkers, walks that may cross", None),
    ("crowd", "crowd", "CrowdNav's circle crossing, five blind walkers in a 9 m room", None),
    ("crowdreactive", "crowd,walkers=reactive", "the crowd with reactive walkers", None),
    ("static", "random", "random 6×6 worlds with 8 obstacles, no walkers", None),
    ("clutter", "clutter", "clutter courses (the generator's defaults), 100 s episodes", None),
)
PEOPLE_TARGETS = ("dqn", "motion")  # whose values the targets are measured against


def worlds_kind(w):
    """A worlds spec without its seeds: `random:5001-5500,moving=2` and `random:{seed},moving=2`
    are both `random,moving=2`; `random` (a soak's kind alone) stays `random`."""
    kind, _, rest = w.partition(":")
    return ",".join([kind] + rest.split(",")[1:])


def soak_seeds(d):
    """A soak summary's worlds, also when its `per_mission` array was dropped (the missions'
    seeds are first_seed, first_seed + 1, ...)."""
    if "per_mission" in d:
        return soak_range(d)
    first = d["first_seed"]
    spec = d["worlds"]
    world = spec.replace("{seed}", str(first)) if "{seed}" in spec else f"{spec}:{first}"
    return f"`{world}`…`{first + d['missions'] - 1}`"


def people_kind(r, d):
    """(controller, state, run) of an eval-policy report or a parallax-soak summary."""
    if "missions" in d:  # the summary names no controller: the manifest entry does
        return r["controller"], r["state"], "HIL"
    state = ("motion" if d.get("motion_state") else "grid" if d.get("use_grid") else
             "memory" if d.get("use_memory") else "camera")
    if not d.get("use_shield", True):
        state += ", no shield"
    return d["controller"], state, "analytic"


def people_row(r, d):
    ctrl, state, run = people_kind(r, d)
    n = d["episodes"] if run == "analytic" else d["missions"]
    some = d["success_rate"] > 0  # the median is over the successes
    return (f"{ctrl.upper()}, {state}", run, pct(d["success_rate"]),
            f"{pct(d['collision_rate'])} ({pct(d['at_fault_collision_rate'])})",
            pct(d["timeout_rate"]), f"{d['time_to_goal_s_median']:.1f} s" if some else "–",
            n, r.commit(), r.ref)


def people_mine(reports, kind):
    mine = [(r, r.json()) for r in reports]
    return [(r, d) for r, d in mine if worlds_kind(d["worlds"]) == kind]


def section_people(reports):
    out = ["## People who walk", ""]
    out += para("`eval-policy --dynamic` (analytic observation, as in Policy; the walkers walk) "
                "and `parallax-soak` (lockstep HIL, as in HIL on unseen worlds) per scenario, "
                "500 worlds each (seeds 5001–5500). Blind walkers keep to their paths whatever "
                "happens; reactive ones see the robot and avoid it (sim_hal/world/"
                "WORLD_FORMAT.md, Walkers). DQN, motion: `models/policy_dqn_motion.pxpl`, whose "
                "header selects the rolling occupancy grid, the subgoal, the tracked people and "
                "the motion state (per sector, the tracked people's closing speed); DQN, grid: "
                "`models/policy_dqn_grid.pxpl` with `--people`; APF and DWA: `--grid --subgoal "
                "--people --shield`; VO: `--grid --subgoal --people`, no shield. Collision: all "
                "collisions (at fault in brackets); to goal: the median time to goal over the "
                "successes; n: episodes (analytic, 60 s; clutter 100 s) or missions (HIL). The "
                "targets are the motion policy's."
                + dropped_note(reports)) + [""]
    used = []
    for name, kind, what, goals in PEOPLE_SCENARIOS:
        mine = people_mine(reports, kind)
        if not mine:
            continue
        used += [r for r, _ in mine]
        hil, heading = scenario_heading(name, what, mine, lambda d: "missions" in d, soak_seeds)
        out += heading
        out += table(["controller", "run", "success", "collision (at fault)", "timeout",
                      "to goal", "n", "commit", "ref"],
                     [people_row(r, d) for r, d in mine]) + [""]
        if goals:
            ana = [(r, d) for r, d in mine
                   if people_kind(r, d) == PEOPLE_TARGETS + ("analytic",)]
            hil = [(r, d) for r, d in hil if people_kind(r, d)[:2] == PEOPLE_TARGETS]
            if ana:
                out += localmap_targets(name, goals, ana[0], hil[0] if hil else None,
                                        "DQN, motion") + [""]
    out += reproduce(used)
    n = notes(used)
    return out + ([""] + n if n else [])


def section_perception(reports):
    rows = []
    for r in reports:
        d = r.json()
        rows.append((r.ref, d["seed"], d["count"], f"{d['map50_int8']:.3f}",
                     f"{d['map50_fp32']:.3f}", f"{100 * d['depth_rel_err_median']:.2f} %",
                     f"{100 * d['depth_rel_err_p95']:.1f} %", f"{d['latency_ms_int8']:.1f} ms",
                     f"{d['latency_ms_torch_fp32']:.0f} ms", r.commit()))
    lo = min(reports, key=lambda r: r.json()["map50_int8"])
    out = ["## Perception", ""]
    out += para("`eval-perception`: rendered test frames of another dataset seed each; "
                "mAP@0.5 of the int8 engine and of the fp32 checkpoint "
                "(`models/detector_fp32/`); relative distance error of the stereo stage with "
                "the detector's boxes (objects 0.5–5 m); whole-frame latency of int8 and "
                "fp32, one thread each.") + [""]
    out += table(["ref", "eval seed", "frames", "mAP int8", "mAP fp32", "depth err. median",
                  "p95", "int8", "fp32", "commit"], rows)
    out += ["", f"Lowest int8 mAP@0.5: **{lo.json()['map50_int8']:.3f}** "
            f"(seed {lo.json()['seed']}).", ""]
    # Middlebury Cones: the same pair in every run; shown once when every report agrees.
    keys = ("cones_bad2", "cones_density", "cones_bad2_sgbm", "cones_density_sgbm")
    cones = {tuple(r.json().get(k) for k in keys) for r in reports}
    if len(cones) == 1 and None not in next(iter(cones)):
        bad2, dens, bad2_sgbm, dens_sgbm = next(iter(cones))
        out += ["Middlebury Cones (identical in every run above):", ""]
        out += table(["matcher", "bad-2.0", "density"],
                     [("Parallax census matcher", pct(bad2), pct(dens)),
                      ("OpenCV StereoSGBM, same run", pct(bad2_sgbm), pct(dens_sgbm))])
        out.append("")
    return out + reproduce(reports)


def us_ms(v):
    if v is None:  # a stage the runs did not report (local_map without a grid policy)
        return "–"
    return f"{v / 1000.0:.2f} ms" if v >= 1000 else f"{v:.0f} µs"


def section_latency(reports, dds):
    out = ["## Latency", ""]
    for r in reports:
        d = r.json()
        runs = len(d["runs"])
        out += para(f"`parallax-latency`: realtime HIL missions (`parallax-fw --realtime`, "
                    f"{runs} runs of paper6x6; p50: median of the runs', p99 and max: the "
                    "largest of any run), against the budget table "
                    "(firmware/exec/timing_budget.hpp); end to end: camera frame → wheel "
                    "command on the bus.") + [""]
        rows = []
        for s in d["stages"]:
            ok = "yes" if s["within_budget"] else ("no" if s["checked"] else "not checked")
            rows.append((r.ref, s["stage"], s["task"], us_ms(s["p50_us"]), us_ms(s["p99_us"]),
                         us_ms(s["max_us"]), us_ms(s["budget_us"]), ok, r.commit()))
        e = d["end_to_end"]
        rows.append((r.ref, "**end to end**", "", us_ms(e["p50_us"]),
                     f"**{us_ms(e['p99_us'])}**", us_ms(e["max_us"]),
                     us_ms(e["limit_p99_us"]), "yes" if e["within_limit"] else "no",
                     r.commit()))
        out += table(["ref", "stage", "task", "p50", "p99", "max", "budget", "within",
                      "commit"], rows)
        out.append("")
        rows = []
        for t in d["tasks"]:
            rows.append((r.ref, t["task"], us_ms(t["period_us"]), us_ms(t["response"]["p99_us"]),
                         f"{t['utilisation_p99']:.3f}", int(t["deadline_misses"]), r.commit()))
        out += table(["ref", "task", "period", "response p99", "utilisation (p99)",
                      "deadline misses", "commit"], rows)
        out += [""] + para(f"Utilisation sum {d['utilisation_p99_sum']:.3f} against the "
                           f"Liu–Layland bound {d['liu_layland_bound']:.3f}: "
                           f"{'schedulable' if d['schedulable'] else 'not schedulable'}.")
        if "machine" in d:
            mc = d["machine"]
            quiet = max(mc["loadavg_1min_start"], mc["loadavg_1min_end"]) < 1.5
            where = (f" The simulator ran on CPU {mc['simulator_cpus']}."
                     if mc.get("simulator_cpus", "all") != "all" else "")
            out += [""] + para(f"Load average {mc['loadavg_1min_start']:.2f} at the start and "
                               f"{mc['loadavg_1min_end']:.2f} at the end on {mc['cpus']} CPUs: "
                               + ("nothing else running (the end-to-end p99 target is 5 ms)."
                                  if quiet else
                                  "not a quiet machine (the end-to-end p99 target of 5 ms is "
                                  "for one).") + where)
        out.append("")
    if dds:
        out += para("`tests/dds/realtime_flood.sh`: realtime paper6x6 with `--dds`, alone "
                    "and flooded by another participant sending invalid goals; medians over "
                    "the runs of the end-to-end p99 and of the control task's response p99; "
                    "deadline misses summed.") + [""]
        rows = []
        for r in dds:
            per_mode = {}
            for line in r.text().splitlines():
                if line.startswith("#") or "e2e_p99_us=" not in line:
                    continue
                fields = line.split()
                kv = dict(f.split("=", 1) for f in fields[2:])
                per_mode.setdefault(fields[0], []).append(kv)
            for mode, runs in per_mode.items():
                e2e = statistics.median(float(k["e2e_p99_us"]) for k in runs)
                resp = statistics.median(float(k["response_p99_us"]) for k in runs)
                misses = sum(int(float(k["deadline_misses"])) for k in runs)
                rej = [k["dds_rejected"] for k in runs]
                rejected = "–" if all(x in ("0", "-") for x in rej) else \
                    f"{min(int(x) for x in rej)}–{max(int(x) for x in rej)}"
                rows.append((r.ref, mode, len(runs), us_ms(e2e), us_ms(resp), misses, rejected,
                             r.commit()))
        out += table(["ref", "mode", "runs", "e2e p99", "control p99", "misses",
                      "goals rejected per run", "commit"], rows)
        out.append("")
    out += reproduce(reports + dds)
    n = notes(reports + dds)
    return out + ([""] + n if n else [])


def mi(n):
    if n is None:
        return "–"
    return f"{n / 1e6:.2f} M" if n >= 1e6 else f"{n / 1e3:.1f} k"


def section_a72(reports):
    out = ["## Cortex-A72 model", ""]
    for r in reports:
        d = r.json()
        m = d["model"]
        out += para("`tools/parallax a72`: the budget probe's stages on the aarch64 build under "
                    "qemu-aarch64 with the TCG plugin tools/a72/insn_classes.c (instructions "
                    "by class, deterministic), through the cost model of tools/a72/README.md: "
                    "pipe bounds from the Cortex-A72 Software Optimization Guide's issue rates "
                    f"and {m['dispatch_width']}-wide dispatch, × {m['inefficiency_factor']}, "
                    "plus a stall per load for the stage's working set, at "
                    f"{m['clock_hz'] / 1e9:.1f} GHz on one core. A model, not a measurement "
                    "on an A72.") + [""]
        rows = []
        for st in d["stages"]:
            rows.append((r.ref, st["stage"], mi(st["x86_ir"]), mi(st["instructions"]),
                         st["bound"], st["memory_tier"], f"{st['ipc']:.2f}",
                         us_ms(st["a72_ms"] * 1000.0), r.commit()))
        t = d["totals"]
        rows.append((r.ref, "**perception, one core**", "", "", "", "", "",
                     f"**{us_ms(t['perception_ms'] * 1000.0)}**", r.commit()))
        split = d.get("detect_split")
        if split is not None and "perception_critical_path_ms" in t:
            rows.append((r.ref, f"detect on {split['parts']} cores", "",
                         mi(split["instructions_total"]), "", "", "",
                         us_ms(split["critical_path_ms"] * 1000.0), r.commit()))
            rows.append((r.ref, "**perception, critical path**", "", "",
                         "", "", "", f"**{us_ms(t['perception_critical_path_ms'] * 1000.0)}**",
                         r.commit()))
        out += table(["ref", "stage", "x86-64 Ir", "aarch64 insns", "bound", "memory", "IPC",
                      "modelled A72", "commit"], rows)
        out.append("")
        if split is not None:
            out += para(f"The detector on {split['parts']} cores (`--detect-split "
                        f"{split['parts']}`): its serial layers "
                        f"{us_ms(split['serial_ms'] * 1000.0)}, the slower part of each split "
                        f"layer {us_ms(split['slowest_parts_ms'] * 1000.0)}, "
                        f"{split['sync_us_per_split_layer']:.0f} µs of fork-join per split layer "
                        f"(assumed) {us_ms(split['sync_ms'] * 1000.0)}; the perception critical "
                        "path adds the other stages in sequence (depth whole: an upper bound, "
                        "the bands run on their own core).") + [""]
        rows = [(r.ref, g["target"], us_ms(g["modelled_ms"] * 1000.0),
                 "yes" if g["met"] else "**no**",
                 us_ms(g["floor_ms"] * 1000.0) if "floor_ms" in g else "–", r.commit())
                for g in d["targets"]]
        out += table(["ref", "target", "modelled", "met", "issue-rate floor", "commit"], rows)
        out.append("")
    out += reproduce(reports)
    n = notes(reports)
    return out + ([""] + n if n else [])


def section_faults(reports, root):
    # The matrix's own order (tests/faults/fault_matrix.json), not the files'.
    with open(os.path.join(root, "tests", "faults", "fault_matrix.json"), encoding="utf-8") as f:
        order = {row["name"]: i for i, row in enumerate(json.load(f)["rows"])}
    verdicts = sorted(((r, r.json()) for r in reports),
                      key=lambda rv: order.get(rv[1]["name"], len(order)))
    rows = []
    for r, v in verdicts:
        expect = v["expect"].replace("_", " ")
        if v.get("within_s"):
            expect += f" ≤ {v['within_s']:.2f} s"
        observed = v["observed"].split(";")[0]  # the rest: below (checks, restart)
        if expect == "checks":
            observed = "below"
        holds = "yes" if v["holds"] else "**no**"
        if v.get("open"):  # known not to hold (FAULT_MATRIX.md, "Open rows")
            holds += ", open"
        rows.append([f"`{v['name']}`", expect, observed, holds, r.commit()])
    held = sum(1 for _, v in verdicts if v["holds"])
    missing = sorted(set(order) - {v["name"] for _, v in verdicts})
    out = ["## Faults", ""]
    out += para("`parallax-faults`: the fault matrix (sim_hal/faults/FAULT_MATRIX.md says what "
                "each row injects and why; rows in tests/faults/fault_matrix.json). Each row is "
                "a lockstep HIL mission with a fault injected on the simulator's side or into the "
                "firmware (killed, stopped, its perception job stalled), checked against the "
                "firmware's expected behaviour; times from the fault's start. "
                f"{held} of {len(verdicts)} rows hold ({reports[0].ref})"
                + (f"; not measured: {', '.join(missing)}" if missing else "") +
                ". ctest `fault_matrix.*` checks the same rows on every test run.") + [""]
    commits = list(dict.fromkeys(row[-1] for row in rows))  # in the rows' order
    marks = {}
    if len(commits) == 1:  # one run of the matrix: its commit in the header keeps rows short
        header = ["row", "expected", "observed", f"holds at {commits[0]}"]
        rows = [row[:-1] for row in rows]
    else:  # a letter per commit, named below the table (a column would not fit the width)
        marks = {c: chr(ord("a") + i) for i, c in enumerate(commits)}
        header = ["row", "expected", "observed", "holds"]
        rows = [row[:-2] + [f"{row[-2]} ({marks[row[-1]]})"] for row in rows]
    out += table(header, rows)
    if marks:
        out += [""] + para("Measured at " + ", ".join(f"({m}) {c}" for c, m in marks.items()) +
                           ".")
    # A row's checks: each bound (the verdict's "expected") and what was measured.
    for _, v in verdicts:
        if "expected" not in v or ";" not in v["observed"] + v["expected"] and \
                v["expect"] != "checks":
            continue
        measured = [p for p in v["observed"].split("; ") if not p.startswith(("SAFE_STOP",
                                                                              "FAULT"))]
        bounds = [p for p in v["expected"].split("; ") if not p.startswith(v["expect"])]
        out += [""] + para(f"`{v['name']}`: {', '.join(bounds)}; measured: "
                           f"{', '.join(measured)}.")
    for _, v in verdicts:
        if v.get("open"):
            out += [""] + para(f"`{v['name']}` is open: {v['open']}.")
    # A restart row's point is what the restarted simulator's controllers did afterwards.
    for _, v in verdicts:
        for part in v["observed"].split("; ")[1:]:
            if part.startswith("restarted: "):
                out += [""] + para(f"`{v['name']}`, after the restart: "
                                   f"{part[len('restarted: '):]}.")
    return out + [""] + reproduce(reports)


def refs(reports):
    """D1, or H1–H3 for a run of references."""
    names = []
    for r in reports:
        if r.ref not in names:
            names.append(r.ref)
    return names[0] if len(names) == 1 else f"{names[0]}–{names[-1]}"


def commits(reports):
    return ", ".join(sorted({r.commit() for r in reports}))


def section_summary(s):
    """One line per section: the headline figure, its references and commits."""
    rows = []
    if "demo" in s:
        d = s["demo"][0].json()
        rows.append(("demo, paper6x6, lockstep", f"{d['outcome']} in {d['time_s']:.2f} s, ratio "
                     f"{d['path_ratio']:.3f}, {d['deadline_misses']} misses, "
                     f"{d['heap_allocs_after_init']} allocations", s["demo"]))
    if "hil" in s:
        n = goal = coll = 0
        for r in s["hil"]:
            d = r.json()
            n += d["missions"]
            goal += d["outcomes"].get("goal", 0)
            coll += d["outcomes"].get("collision", 0)
        rows.append((f"HIL, {n} random worlds", f"goal {pct(goal / n)}, collision "
                     f"{pct(coll / n)}", s["hil"]))
    for key, what in (("policy", "analytic"), ("policy_rendered", "rendered")):
        dqn = [r for r in s.get(key, []) if r.json()["controller"] == "dqn"]
        if dqn:
            n, rate = pooled(dqn, "dqn")
            rows.append((f"policy, {what}, {n} episodes", f"success {pct(rate['goal'])}, "
                         f"collision {pct(rate['collision'])}", dqn))
    if "localmap" in s:
        for name, prefix, _, _ in LOCALMAP_SCENARIOS:
            rs = [r for r in s["localmap"] if r.json()["worlds"].split(":")[0] == prefix]
            for r in rs:
                d = r.json()
                kind = localmap_kind(r, d)
                if kind[:2] == ("dqn", "grid"):
                    n = d["episodes"] if kind[2] == "analytic" else d["missions"]
                    what = "episodes" if kind[2] == "analytic" else "HIL missions"
                    rows.append((f"local map, grid DQN, {name}, {n} {what}",
                                 f"success {pct(d['success_rate'])}, collision "
                                 f"{pct(d['collision_rate'])}", [r]))
    if "people" in s:
        for name, kind, _, goals in PEOPLE_SCENARIOS:
            if not goals:
                continue
            for r, d in people_mine(s["people"], kind):
                ctrl, state, run = people_kind(r, d)
                if (ctrl, state) == PEOPLE_TARGETS:
                    n = d["episodes"] if run == "analytic" else d["missions"]
                    what = "episodes" if run == "analytic" else "HIL missions"
                    rows.append((f"motion DQN, {name}, {n} {what}",
                                 f"success {pct(d['success_rate'])}, collision "
                                 f"{pct(d['collision_rate'])}", [r]))
    if "perception" in s:
        m = [r.json()["map50_int8"] for r in s["perception"]]
        rows.append((f"detector int8 mAP@0.5, {len(m)} seeds", f"{min(m):.3f}–{max(m):.3f}",
                     s["perception"]))
    if "latency" in s:
        e = s["latency"][0].json()["end_to_end"]
        rows.append(("frame → wheel command, realtime", f"p99 {us_ms(e['p99_us'])} (limit "
                     f"{us_ms(e['limit_p99_us'])})", s["latency"]))
    if "faults" in s:
        held = sum(1 for r in s["faults"] if r.json()["holds"])
        rows.append(("fault matrix", f"{held} of {len(s['faults'])} rows hold", s["faults"]))
    out = ["## Summary", ""]
    out += table(["what", "figure", "refs", "commits"],
                 [(w, f, refs(rs), commits(rs)) for w, f, rs in rows])
    return out


def generate(root):
    manifest, s = load_reports(root)
    machines = {r["machine"] for rs in s.values() for r in rs}
    where = "; ".join(manifest["machines"][m] for m in sorted(machines))
    out = ["# Results", "",
           f"<!-- Generated by `{COMMAND}` ({GENERATOR}) from docs/reports/.",
           "Do not edit: change a report or docs/reports/manifest.json and regenerate. -->", ""]
    out += para(f"This page is generated by `{COMMAND}` from the reports in `docs/reports/` "
                "(`manifest.json` there says where each came from); `tools/parallax results "
                "--check` (ctest `results_page_is_generated`) fails when it is out of date. "
                "Every row names its report (ref) and the commit it was measured at; the block "
                "under each table has the command that reproduces it; after running it, "
                "`tools/parallax results --take FILE|SECTION` copies the fresh report in, "
                "records the commit and rewrites the page. A commit marked * is the "
                "one that added the report (its record names none: the code measured is that "
                f"tree or its parent's). Machine: {where}. How these figures came about, and "
                "what was tried on the way, is in docs/experiments/.") + [""]
    parts = [section_summary(s)]
    if "demo" in s:
        parts.append(section_demo(s["demo"]))
    if "hil" in s:
        parts.append(section_hil(s["hil"]))
    if "policy" in s or "policy_rendered" in s or "policy_train" in s:
        parts.append(section_policy(s.get("policy", []), s.get("policy_rendered", []),
                                    s.get("policy_train", [])))
    if "localmap" in s:
        parts.append(section_localmap(s["localmap"]))
    if "people" in s:
        parts.append(section_people(s["people"]))
    if "perception" in s:
        parts.append(section_perception(s["perception"]))
    if "latency" in s or "dds" in s:
        parts.append(section_latency(s.get("latency", []), s.get("dds", [])))
    if "a72" in s:
        parts.append(section_a72(s["a72"]))
    if "faults" in s:
        parts.append(section_faults(s["faults"], root))
    for p in parts:
        out += p + [""]
    while out and out[-1] == "":
        out.pop()
    text = "\n".join(out) + "\n"
    long = [(i + 1, len(l)) for i, l in enumerate(text.splitlines()) if len(l) > MAX_LINE]
    if long:
        sys.exit("make_results: lines over %d characters: %s" %
                 (MAX_LINE, ", ".join(f"{i} ({n})" for i, n in long)))
    return text


def write_manifest(path, manifest):
    """The manifest in its committed layout: one line per report entry."""
    lines = ["{"]
    for key in manifest:
        if key == "reports":
            continue
        lines.append(f"  {json.dumps(key)}: {json.dumps(manifest[key], ensure_ascii=False)},")
    entries = [f"    {json.dumps(e, ensure_ascii=False)}" for e in manifest["reports"]]
    lines.append('  "reports": [')
    lines.append(",\n".join(entries))
    lines += ["  ]", "}"]
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")


def copy_report(src, dst, root, drop=()):
    """Copies a report, the checkout's absolute paths in it made relative to the repository
    (a report names the programs and models it ran; the machine's folders are no figure).
    drop: top-level keys of a JSON report left out (per-episode arrays the page does not
    read, which would not fit the folder's budget)."""
    with open(src, "rb") as f:
        data = f.read()
    prefix = (os.path.abspath(root).rstrip("/") + "/").encode()
    data = data.replace(prefix, b"")
    if drop:
        d = json.loads(data)
        for key in drop:
            d.pop(key, None)
        data = (json.dumps(d, indent=1, sort_keys=True, ensure_ascii=False) + "\n").encode()
    with open(dst, "wb") as f:
        f.write(data)


def take(root, names):
    """Copies each named entry's fresh output into docs/reports/ and records HEAD as its
    commit. The caller measured it with the tree at HEAD; a dirty tree is named as such."""
    reports = os.path.join(root, "docs", "reports")
    path = os.path.join(reports, "manifest.json")
    with open(path, encoding="utf-8") as f:
        manifest = json.load(f)
    git = ["git", "-C", root]
    head = subprocess.run(git + ["rev-parse", "--short=7", "HEAD"], check=True,
                          capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(git + ["status", "--porcelain", "--", ".", ":!docs"],
                           check=True, capture_output=True, text=True).stdout.strip()
    if dirty:
        print(f"make_results: the tree differs from {head} outside docs/; recording "
              f"{head}-dirty", file=sys.stderr)
        head += "-dirty"
    for name in names:
        hits = [e for e in manifest["reports"]
                if name in (e.get("file"), e.get("files"), e["section"])]
        if not hits:
            sys.exit(f"make_results: no manifest entry is '{name}'")
        for e in hits:
            if "output" not in e:  # else the command's own --report
                m = re.search(r"--report (\S+)", e["command"])
                if not m:
                    sys.exit(f"make_results: '{e.get('file') or e['files']}' names no output")
                e["output"] = m.group(1)
        outputs = [e["output"] for e in hits]
        if len(set(outputs)) < len(outputs):
            sys.exit(f"make_results: '{name}' names several reports made at one output "
                     f"({outputs[0]}): take them one by one, by file")
        for e in hits:
            if "files" in e:  # a family: replace every file of the pattern
                fresh = sorted(glob.glob(os.path.join(root, e["output"].replace("ROW", "*"))))
                if not fresh:
                    sys.exit(f"make_results: nothing matches {e['output']}")
                for old in glob.glob(os.path.join(reports, e["files"])):
                    os.remove(old)
                dest = os.path.dirname(os.path.join(reports, e["files"]))
                for src in fresh:
                    copy_report(src, os.path.join(dest, os.path.basename(src)), root,
                                e.get("drop", ()))
                print(f"took {len(fresh)} reports from {e['output']}")
            else:
                src = os.path.join(root, e["output"])
                if not os.path.isfile(src):
                    sys.exit(f"make_results: {e['output']} is missing: run `{e['command']}`")
                copy_report(src, os.path.join(reports, e["file"]), root, e.get("drop", ()))
                print(f"took {e['output']} → docs/reports/{e['file']}")
            e["commit"], e["commit_from"] = head, "run"
            if e["output"] in e["command"]:
                e.pop("output")  # the command's --report says it
            e.pop("note", None)  # a note said how the old report was measured
            e.pop("note_as", None)
    write_manifest(path, manifest)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", default=os.path.join(os.path.dirname(__file__), "..", ".."))
    ap.add_argument("--out", help="write here instead of ROOT/docs/results.md")
    ap.add_argument("--check", action="store_true",
                    help="compare with ROOT/docs/results.md instead of writing it")
    ap.add_argument("--take", nargs="+", metavar="NAME",
                    help="copy these entries' fresh outputs into docs/reports/ first")
    a = ap.parse_args()
    root = os.path.abspath(a.root)
    if a.take:
        if a.check:
            sys.exit("make_results: --take and --check exclude each other")
        take(root, a.take)
    text = generate(root)
    page = os.path.join(root, "docs", "results.md")
    if a.check:
        try:
            with open(page, encoding="utf-8") as f:
                old = f.read()
        except FileNotFoundError:
            old = ""
        if old != text:
            sys.stdout.writelines(difflib.unified_diff(
                old.splitlines(True), text.splitlines(True), "docs/results.md (committed)",
                "docs/results.md (from the reports)"))
            print(f"docs/results.md is not what the reports give: run `{COMMAND}`",
                  file=sys.stderr)
            return 1
        print("docs/results.md matches the reports")
        return 0
    out = a.out or page
    with open(out, "w", encoding="utf-8") as f:
        f.write(text)
    print(f"wrote {os.path.relpath(out, root) if not a.out else out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
