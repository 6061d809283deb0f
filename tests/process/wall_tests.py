#!/usr/bin/env python3
"""Process tests of the wall-clock mode (clock { mode: WALL }): swarm_world and the
agents each on their own clock, nobody waiting for anyone. Bounded in time, one DDS
domain each, nothing left behind. Usage: wall_tests.py NAME --bin-dir DIR --scenarios DIR
"""
import os
import signal
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from process_tests import agent_pid, check_clean, fail, require_in_log, run_named, shm_files  # noqa: E402


def wall_run(r, domain, extra=(), watch=True):
    args = ["--scenario", r.scenario("wall_8.pbtxt"), "--domain", str(domain), "--log-level", "info"] + list(extra)
    return r.run(args, timeout=90, watch_domain=domain if watch else None)


def check_covered_without_collisions(rc, log, s):
    if rc != 0 or s is None:
        fail(f"exit code {rc}\n{log[-3000:]}")
    if s["driver"] != "wall-dds":
        fail(f"driver {s['driver']}, expected wall-dds")
    if not s["full_coverage"] or s["coverage_pct"] != 100.0:
        fail(f"coverage {s['coverage_pct']} %")
    if s["collisions"] != 0:
        fail(f"{s['collisions']} collisions: {s['collisions_by_kind']}")
    if s["rejected_samples"] != 0:
        fail(f"{s['rejected_samples']} rejected samples")


def wall_8_agents_full_coverage(r):
    """8 agent processes and the world on the wall clock at 20 Hz cover a 20 x 20 field
    (the world's ground truth) with no collision."""
    domain = 81
    shm = shm_files()
    rc, log, s, seen = wall_run(r, domain)
    check_covered_without_collisions(rc, log, s)
    agents = [p for p, exe in seen.items() if exe == "swarm_agent"]
    if len(agents) != 8:
        fail(f"expected 8 swarm_agent processes, saw {seen}")
    require_in_log(log, "partitioned with the starts of 8 robots")
    check_clean(domain, shm)
    print(f"ok: full coverage in {s['steps_to_full_coverage']} steps ({s['wall_s']:.1f} s), "
          f"re-covered {s['recovered_rate_pct']:.1f} %, 0 collisions")


def wall_10_percent_loss(r):
    """The same with a radio that loses 10 % of the sensing, command and coverage samples
    at their receivers: still full coverage, no collision."""
    domain = 82
    shm = shm_files()
    rc, log, s, _ = wall_run(r, domain, ["--set", "link { loss_pct: 10 }"])
    check_covered_without_collisions(rc, log, s)
    check_clean(domain, shm)
    print(f"ok: with 10 % loss, full coverage in {s['steps_to_full_coverage']} steps, "
          f"re-covered {s['recovered_rate_pct']:.1f} %, 0 collisions")


def wall_slow_agent_stalls_nobody(r):
    """SIGSTOP of agent 2 for 2 s during the search: the world goes on ticking (robot 2
    holds still, counted in silent_robot_steps), its peers take its cells over when its
    lease expires and give them back when it goes on, and the run ends with full
    coverage, no collision."""
    domain = 83
    shm = shm_files()
    result = {}
    # A 40 x 40 field: the search lasts well past the stop.
    extra = ["--set", "field { width: 40 height: 40 }"]
    worker = threading.Thread(target=lambda: result.update(run=wall_run(r, domain, extra, watch=False)))
    worker.start()
    victim = agent_pid(domain, 2, worker, result)
    time.sleep(3.0)  # past discovery and the start-up: the robots search
    os.kill(victim, signal.SIGSTOP)
    time.sleep(2.0)
    os.kill(victim, signal.SIGCONT)
    worker.join()
    rc, log, s, _ = result["run"]
    check_covered_without_collisions(rc, log, s)
    # 2 s at 20 Hz, less the periods a command holds: the world did not wait for it.
    if s["silent_robot_steps"] < 20:
        fail(f"robot 2 held still for {s['silent_robot_steps']} steps only: did the world wait for it?")
    require_in_log(log, "7 robots alive by their leases", "8 robots alive by their leases")
    if s["failures"]:
        fail(f"failures recorded: {s['failures']} (a slow agent is no failure)")
    check_clean(domain, shm)
    print(f"ok: agent 2 stopped for 2 s: its robot held still {s['silent_robot_steps']} steps, the others went "
          f"on, full coverage in {s['steps_to_full_coverage']} steps, 0 collisions")


def wall_balanced_partition(r):
    """partition: BALANCED on the wall clock (#23): each agent balances the starts it has
    heard of, again whenever that set changes, and sweeps its region lane after lane; 8
    agents cover a 40 x 40 field with no collision."""
    domain = 85
    shm = shm_files()
    rc, log, s, _ = wall_run(r, domain, ["--set", "field { width: 40 height: 40 } controller { partition: BALANCED }"])
    check_covered_without_collisions(rc, log, s)
    require_in_log(log, "partitioned with the starts of 8 robots")
    check_clean(domain, shm)
    print(f"ok: balanced on the wall clock, full coverage in {s['steps_to_full_coverage']} steps "
          f"({s['wall_s']:.1f} s), re-covered {s['recovered_rate_pct']:.1f} %, 0 collisions")


def main():
    run_named((wall_8_agents_full_coverage, wall_10_percent_loss, wall_slow_agent_stalls_nobody,
               wall_balanced_partition))


if __name__ == "__main__":
    main()
