#!/usr/bin/env python3
"""Process tests of robot bridges (docs/robot-bridge.md): no swarm_world anywhere, one
swarm_bridge_sim per robot beside its swarm_agent, swarm_observe computing the ground
truth from the true poses the bridges report. Bounded in time, one DDS domain each,
nothing left behind. Usage: bridge_tests.py NAME --bin-dir DIR --scenarios DIR
"""
import os
import signal
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from process_tests import (agent_pid, check_clean, fail, log_time, require_in_log,  # noqa: E402
                           run_named, shm_files)


def bridge_run(r, domain, extra=(), watch=True):
    args = ["--scenario", r.scenario("wall_8.pbtxt"), "--bridges", "--domain", str(domain),
            "--log-level", "info"] + list(extra)
    return r.run(args, timeout=90, watch_domain=domain if watch else None)


def check_run(rc, log, s):
    if rc != 0 or s is None:
        fail(f"exit code {rc}\n{log[-3000:]}")
    if s["driver"] != "bridges":
        fail(f"driver {s['driver']}, expected bridges")
    if not s["full_coverage"] or s["coverage_pct"] != 100.0:
        fail(f"coverage {s['coverage_pct']} % (the observer's truth)")
    if s["collisions"] != 0:
        contacts = [line for line in log.splitlines() if "touch" in line or "closest approach" in line]
        fail(f"{s['collisions']} collisions:\n" + "\n".join(contacts))
    if s["rejected_samples"] != 0:
        fail(f"{s['rejected_samples']} rejected samples")


def bridges_8_agents_full_coverage(r):
    """8 agents and 8 swarm_bridge_sim processes, no swarm_world, wall clock at 20 Hz:
    they cover a 20 x 20 field to 100 % by the observer's truth, with no collision."""
    domain = 91
    shm = shm_files()
    rc, log, s, seen = bridge_run(r, domain)
    check_run(rc, log, s)
    kinds = sorted(seen.values())
    if kinds.count("swarm_agent") != 8 or kinds.count("swarm_bridge_sim") != 8 or "swarm_world" in kinds or \
            kinds.count("swarm_observe") != 1:
        fail(f"expected 8 agents, 8 bridges, 1 observer and no world, saw {kinds}")
    check_clean(domain, shm)
    print(f"ok: 8 bridges, no world: full coverage in {s['steps_to_full_coverage']} periods ({s['wall_s']:.1f} s), "
          f"re-covered {s['recovered_rate_pct']:.1f} %, 0 collisions")


def bridges_10_percent_loss(r):
    """The same with a radio that loses 10 % of the samples at their receivers."""
    domain = 92
    shm = shm_files()
    rc, log, s, _ = bridge_run(r, domain, ["--set", "link { loss_pct: 10 }"])
    check_run(rc, log, s)
    check_clean(domain, shm)
    print(f"ok: 8 bridges with 10 % loss: full coverage in {s['steps_to_full_coverage']} periods, "
          f"re-covered {s['recovered_rate_pct']:.1f} %, 0 collisions")


def bridge_watchdog_and_estop(r):
    """SIGKILL of agent 3 in a run on a 40 x 40 field: its bridge's watchdog stops the
    robot within 0.5 s. Then swarm_estop on: every bridge holds its robot still (the
    observer sees no robot move two periods after the e-stop came, and none for as long
    as it holds); swarm_estop off: they go on, and the others cover the field."""
    domain = 93
    shm = shm_files()
    result = {}
    extra = ["--set", "field { width: 40 height: 40 }"]
    worker = threading.Thread(target=lambda: result.update(run=bridge_run(r, domain, extra, watch=False)))
    worker.start()
    victim = agent_pid(domain, 3, worker, result)
    time.sleep(4.0)  # discovery and start-up are over: the robots search
    killed_at = time.time()
    os.kill(victim, signal.SIGKILL)
    time.sleep(1.5)
    estop = os.path.join(os.path.dirname(r.launch), "swarm_estop")
    for state, hold in (("on", 2.0), ("off", 0.5)):
        # 8 bridges, 7 live agents and the observer read it.
        p = subprocess.run([estop, state, "--domain", str(domain), "--reason", "test", "--hold", str(hold),
                            "--expect-readers", "16"],
                           capture_output=True, text=True, timeout=30)
        if p.returncode != 0:
            fail(f"swarm_estop {state}: exit {p.returncode}\n{p.stderr}")
    worker.join()
    rc, log, s, _ = result["run"]
    if rc != 0 or s is None or not s["full_coverage"] or s["collisions"] != 0:
        fail(f"exit code {rc}, summary {s}\n{log[-3000:]}")
    watchdog = [line for line in log.splitlines() if "bridge 3: watchdog: no command" in line]
    if not watchdog:
        fail("bridge 3's watchdog never held its robot:\n" + log[-3000:])
    delay = log_time(watchdog[0]) - killed_at
    if delay > 0.5:
        fail(f"bridge 3 held its robot {delay:.3f} s after its agent was killed (limit 0.5 s)")
    for i in range(8):
        require_in_log(log, f"bridge {i}: e-stop on: test", f"bridge {i}: e-stop off")
    require_in_log(log, "observe: e-stop on at step", "observe: robot moves during an e-stop: 0")
    check_clean(domain, shm)
    print(f"ok: bridge 3 held its robot {delay:.3f} s after its agent's SIGKILL; the e-stop held every robot; "
          f"full coverage in {s['steps_to_full_coverage']} periods")


def bridge_kill_takeover(r):
    """SIGKILL of robot 2's swarm_bridge_sim at period 30 (the robot dies where it is): its
    agent finds the robot lost once its sensing has been silent for clock.robot_lost_after_s
    (2 s) and leaves the swarm, the others see it leave and take over its cells, and the
    field is covered with no collision (the dead robot stands where it stopped, and the
    other bridges go on seeing it there)."""
    domain = 94
    shm = shm_files()
    rc, log, s, _ = bridge_run(r, domain, ["--kill-bridge", "2@30"])
    check_run(rc, log, s)
    require_in_log(log, "killed swarm_bridge_sim 2", "agent 2: no sensing for",
                   "found its robot lost and left the swarm")
    detection = (s.get("detection_latency_s") or {}).get("2")
    if detection is None:
        fail(f"no detection latency for robot 2 in the summary: {s.get('detection_latency_s')}")
    # Lost after 2 s of silence, then seen leaving at once (the agent deletes its entities).
    if not 2.0 <= detection <= 3.0:
        fail(f"robot 2 found gone {detection:.2f} s after its bridge's SIGKILL (expected 2 .. 3 s)")
    check_clean(domain, shm)
    print(f"ok: robot 2's bridge killed: found gone after {detection:.2f} s, the others covered the field in "
          f"{s['steps_to_full_coverage']} periods, 0 collisions")


def main():
    run_named((bridges_8_agents_full_coverage, bridges_10_percent_loss, bridge_watchdog_and_estop,
               bridge_kill_takeover))


if __name__ == "__main__":
    main()
