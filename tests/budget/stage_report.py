#!/usr/bin/env python3
"""Per-stage timing against the budget table, and the Liu-Layland check of the two tasks.

  stage_report.py BENCH.json [--fw-report FW.json]

BENCH.json is parallax_bench_stages' Google Benchmark output (tools/parallax bench writes
out/bench/parallax_bench_stages.json). Each stage's benchmark carries its wall-time and
thread-CPU-time p50/p99/max and its budgets from firmware/exec/timing_budget.hpp as
counters, so this script needs no copy of the table.

--fw-report FW.json adds the same comparison from a parallax-fw run (--report): its
perception.stages_real.<stage>.{p50_us,p99_us,max_us} (the same stage names) and, as the
control task's C, control.exec_real (the whole control job, HAL I/O included).

Utilisation U = sum of C/T over the two tasks, with C = the measured worst case of the
task's stages added up (max, wall and thread CPU time separately), compared with the
rate-monotonic Liu-Layland bound n(2^(1/n) - 1) = 0.828 for n = 2. Exit status 0 always:
this is a report (wall time on a shared machine is not a pass/fail criterion); the
deterministic check is the instruction-count test (check_stage_budgets.sh).
"""
import argparse
import json
import sys

TASKS = {0: "control", 1: "perception"}


def liu_layland(n):
    return n * (2.0 ** (1.0 / n) - 1.0)


def load_bench(path):
    with open(path) as f:
        data = json.load(f)
    stages = []
    for b in data.get("benchmarks", []):
        if not b["name"].startswith("BM_Stage/"):
            continue
        name = b["name"].split("/")[1]
        stages.append({"name": name, **{k: v for k, v in b.items() if isinstance(v, (int, float))}})
    if not stages:
        sys.exit(f"{path}: no BM_Stage benchmarks (is it parallax_bench_stages' JSON?)")
    return data.get("context", {}), stages


def print_table(title, rows, budgets):
    print(title)
    print(f"  {'stage':<14} {'p50 us':>10} {'p99 us':>10} {'max us':>10}   {'budget us':>10} "
          f"{'A72 est us':>10}  p99 vs host budget")
    for r in rows:
        b = budgets.get(r["name"], {})
        host = b.get("budget_host_us")
        verdict = ""
        if host:
            verdict = f"{100.0 * r['p99'] / host:6.1f} %  " + ("ok" if r["p99"] <= host else "OVER")
        print(f"  {r['name']:<14} {r['p50']:>10.1f} {r['p99']:>10.1f} {r['max']:>10.1f}   "
              f"{host if host else '-':>10} {b.get('budget_a72_us', '-'):>10}  {verdict}")


def utilisation(title, c_us, periods_us, budget_c_us):
    print(title)
    u = 0.0
    for t in sorted(periods_us):
        share = c_us.get(t, 0.0) / periods_us[t]
        u += share
        print(f"  {TASKS[t]:<11} T = {periods_us[t]:>8.0f} us  C = {c_us.get(t, 0.0):>9.1f} us "
              f"(budget {budget_c_us.get(t, 0):>7.0f})  C/T = {share:.4f}")
    bound = liu_layland(len(periods_us))
    verdict = "schedulable by the bound" if u <= bound else (
        "above the bound (exact response-time analysis needed)" if u <= 1.0 else "OVERLOADED (U > 1)")
    print(f"  U = {u:.4f}   Liu-Layland bound (n = {len(periods_us)}) = {bound:.4f}   {verdict}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bench_json")
    ap.add_argument("--fw-report", help="parallax-fw --report JSON")
    a = ap.parse_args()
    context, stages = load_bench(a.bench_json)
    budgets = {s["name"]: s for s in stages}
    periods = {int(s["task"]): s["period_us"] for s in stages}
    task_budget = {int(s["task"]): s["task_budget_host_us"] for s in stages}
    print(f"host: {context.get('host_name', '?')}, {context.get('num_cpus', '?')} CPUs, "
          f"load average {context.get('load_avg', '?')}, date {context.get('date', '?')}")

    for kind, prefix in (("wall time", ""), ("thread CPU time", "cpu_")):
        rows = [{"name": s["name"], "p50": s[prefix + "p50_us"], "p99": s[prefix + "p99_us"],
                 "max": s[prefix + "max_us"]} for s in stages]
        print_table(f"\nparallax_bench_stages, {kind} per stage:", rows, budgets)
        c = {}
        for s in stages:
            c[int(s["task"])] = c.get(int(s["task"]), 0.0) + s[prefix + "max_us"]
        utilisation(f"Tasks, C = sum of the stages' max {kind} (control: stage only, no HAL I/O):",
                    c, periods, task_budget)

    if a.fw_report:
        with open(a.fw_report) as f:
            fw = json.load(f)
        real = fw.get("perception", {}).get("stages_real", {})
        rows = [{"name": n, "p50": v["p50_us"], "p99": v["p99_us"], "max": v["max_us"]}
                for n, v in real.items() if n in budgets]
        print_table(f"\nparallax-fw {a.fw_report}, perception stages (real clock):", rows, budgets)
        c = {1: sum(r["max"] for r in rows)}
        exec_real = fw.get("control", {}).get("exec_real")
        if exec_real:
            c[0] = exec_real["max_us"]
            print(f"  control job (exec_real): p50 {exec_real['p50_us']:.1f}  p99 "
                  f"{exec_real['p99_us']:.1f}  max {exec_real['max_us']:.1f} us")
        utilisation("Tasks from the parallax-fw run (C = max):", c, periods, task_budget)
    return 0


if __name__ == "__main__":
    sys.exit(main())
