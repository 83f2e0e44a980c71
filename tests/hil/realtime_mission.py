#!/usr/bin/env python3
"""A short realtime HIL mission, checked for deadline misses and end-to-end latency.

Lockstep cannot show either: the firmware's time does not advance while a job runs, so a
slow job costs no deadline and every frame -> wheel command latency is a multiple of the
control period. Here parallax-hil runs parallax-sim and parallax-fw on the POSIX clock
(--clock realtime, parallax-fw without --realtime: plain CFS scheduling, no SCHED_FIFO,
no pinning), so load on the host moves both figures and the check can fail.

Bounds (generous: a correct build on a loaded 2-core VM meets them; see docs/hil.md,
"The realtime mission test"):
  - every task: (deadline misses + skipped releases) < 5 % of its releases;
  - end-to-end latency (camera capture -> first wheel command on that decision) p99
    < 100 ms, over at least 20 decisions. 100 ms is one camera frame period: past it the
    pipeline has fallen a whole frame behind. Measured at load 4 on 2 cores: p99 ~22 ms.
The report must come from a realtime run of parallax-fw (config.clock "realtime").

--hold-firmware-ms N stops parallax-fw (SIGSTOP, then SIGCONT) for N ms from 3 s into the
mission: the load a check must see. With --expect-fail the test passes only when the
check fails (the check's own test).

Usage: realtime_mission.py HIL SIM FW MODELS OUT [--timeout-s S] [--hold-firmware-ms N]
                           [--expect-fail]
Exit 0: as expected; 1: not; 2: could not run.
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import time

MISS_FRACTION_LIMIT = 0.05
E2E_P99_LIMIT_US = 100_000.0
E2E_MIN_SAMPLES = 20


def children(pid):
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as f:
            return [int(p) for p in f.read().split()]
    except OSError:
        return []


def firmware_pid(hil_pid):
    for p in children(hil_pid):
        try:
            with open(f"/proc/{p}/comm") as f:
                if f.read().strip() == "parallax-fw":
                    return p
        except OSError:
            pass
    return None


def check(fw):
    """The problems with a firmware report (empty: within the bounds) and what was seen."""
    problems, seen = [], []
    clock = fw.get("config", {}).get("clock", "")
    if not clock.startswith("realtime"):
        problems.append(f"not a realtime run (clock {clock!r})")
    for name in ("control", "perception"):
        task = fw.get(name, {}).get("task", {})
        releases = task.get("releases", 0)
        missed = task.get("deadline_misses", 0) + task.get("skipped_releases", 0)
        if releases <= 0:
            problems.append(f"{name}: no releases")
            continue
        frac = missed / releases
        seen.append(f"{name} {missed}/{releases} missed ({100 * frac:.2f} %)")
        if frac >= MISS_FRACTION_LIMIT:
            problems.append(f"{name}: {100 * frac:.2f} % of jobs missed (limit "
                            f"{100 * MISS_FRACTION_LIMIT:.0f} %)")
    e2e = fw.get("end_to_end_latency", {})
    n, p99 = e2e.get("count", 0), e2e.get("p99_us")
    seen.append(f"end-to-end n {n} p50 {e2e.get('p50_us', float('nan')):.0f} us p99 "
                f"{(p99 if p99 is not None else float('nan')):.0f} us max "
                f"{e2e.get('max_us', float('nan')):.0f} us")
    if n < E2E_MIN_SAMPLES or p99 is None:
        problems.append(f"end-to-end: {n} samples (need {E2E_MIN_SAMPLES})")
    elif p99 >= E2E_P99_LIMIT_US:
        problems.append(f"end-to-end p99 {p99:.0f} us (limit {E2E_P99_LIMIT_US:.0f} us)")
    return problems, seen


def main():
    ap = argparse.ArgumentParser()
    for a in ("hil", "sim", "fw", "models", "out"):
        ap.add_argument(a)
    ap.add_argument("--timeout-s", type=float, default=8.0)
    ap.add_argument("--hold-firmware-ms", type=float, default=0.0)
    ap.add_argument("--expect-fail", action="store_true")
    o = ap.parse_args()
    for b in (o.hil, o.sim, o.fw):
        if not os.access(b, os.X_OK):
            print(f"realtime_mission: {b} is not built", file=sys.stderr)
            return 2
    os.makedirs(o.out, exist_ok=True)
    cmd = [o.hil, "--quiet", "--clock", "realtime", "--world", "paper6x6", "--timeout-s",
           str(o.timeout_s), "--save-every", "0", "--out", o.out, "--sim", o.sim,
           "--firmware", o.fw, "--models", o.models]
    t0 = time.monotonic()
    with open(os.path.join(o.out, "hil.txt"), "w") as log:
        hil = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
        held = False
        if o.hold_firmware_ms > 0:
            pid = None
            while pid is None and hil.poll() is None and time.monotonic() - t0 < 30:
                pid = firmware_pid(hil.pid)
                time.sleep(0.05)
            # 3 s of the mission (the firmware starts once the simulator is up).
            time.sleep(3.0)
            if pid is not None and hil.poll() is None:
                os.kill(pid, signal.SIGSTOP)
                time.sleep(o.hold_firmware_ms / 1000.0)
                os.kill(pid, signal.SIGCONT)
                held = True
        try:
            rc = hil.wait(timeout=o.timeout_s * 6 + 60)
        except subprocess.TimeoutExpired:
            hil.kill()
            hil.wait()
            print("realtime_mission: parallax-hil did not finish", file=sys.stderr)
            return 2
    wall = time.monotonic() - t0
    try:
        with open(os.path.join(o.out, "firmware.json")) as f:
            fw = json.load(f)
        with open(os.path.join(o.out, "report.json")) as f:
            rep = json.load(f)
    except (OSError, ValueError) as e:
        print(f"realtime_mission: no report ({e}); parallax-hil exit {rc}, see "
              f"{o.out}/hil.txt", file=sys.stderr)
        return 2
    if o.hold_firmware_ms > 0 and not held:
        print("realtime_mission: could not hold the firmware", file=sys.stderr)
        return 2
    problems, seen = check(fw)
    load = os.getloadavg()[0]
    print(f"realtime_mission: {o.timeout_s:.0f} s simulated in {wall:.1f} s wall (sim realtime "
          f"factor {rep.get('realtime_factor', float('nan')):.2f}), load {load:.1f}"
          f"{', firmware held %.0f ms' % o.hold_firmware_ms if held else ''}: "
          + "; ".join(seen))
    for p in problems:
        print(f"  over a bound: {p}")
    if o.expect_fail:
        if problems:
            print("realtime_mission: the check failed, as expected")
            return 0
        print("realtime_mission: the check passed but was expected to fail")
        return 1
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
