#!/usr/bin/env python3
"""Process tests of localization { mode: RELATIVE } (docs/localization.md): no agent
knows the mission frame; the swarm agrees on one from the start surveys it exchanges
over DDS. Bounded in time, one DDS domain each, nothing left behind.
Usage: localization_tests.py NAME --bin-dir DIR --scenarios DIR
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from process_tests import (check_clean, fail, processes_on_domain, require_in_log, run_multi_and_inproc,  # noqa: E402
                           run_named, shm_files)


def relative_mission_equals_inproc(r):
    """scenarios/relative_8.pbtxt (8 robots, ranging 10 m, markers, noise) as 8 agent
    processes and the world: full coverage by the world's truth, the agents' pose errors
    in the summary, and the summary equal to the in-process run's."""
    domain = 117
    shm = shm_files()
    args = ["--scenario", r.scenario("relative_8.pbtxt"), "--domain", str(domain)]
    _, multi, _ = run_multi_and_inproc(r, args, watch_domain=domain, agents=8)
    error = multi.get("pose_error")
    if error is None:
        fail(f"no pose_error in the summary: {multi}")
    if not multi["full_coverage"] or multi["rejected_samples"] != 0 or multi["collisions"] != 0:
        fail(f"coverage {multi['coverage_pct']} %, {multi['rejected_samples']} rejected, {multi['collisions']} collisions")
    if not 0.0 < error["start_max_m"] < 0.1 or not 0.0 < error["run_p95_m"] < 0.1:
        fail(f"pose errors out of (0, 0.1) m: {error}")
    check_clean(domain, shm)
    print(f"ok: RELATIVE over DDS equals the in-process run ({multi['steps_to_full_coverage']} steps); start frame "
          f"error max {error['start_max_m']:.3f} m, run p95 {error['run_p95_m']:.3f} m")


def unconnected_range_graph_fails_at_the_start(r):
    """Ranging within 2 m cannot join the swarm: every agent says which robots its frame
    cannot place and exits 2 (bad input) at the start, and the launcher fails the run."""
    domain = 118
    shm = shm_files()
    args = ["--scenario", r.scenario("relative_8.pbtxt"), "--domain", str(domain), "--set", "localization { range: 2 }",
            "--log-level", "info"]
    rc, log, _, _ = r.run(args, watch_domain=domain)
    if rc != 4:
        fail(f"exit code {rc}, expected 4 (a child failed)\n{log[-3000:]}")
    require_in_log(log, *[f"agent {i}: frame: the range graph is not connected: robots " for i in range(8)])
    if processes_on_domain(domain):
        fail("processes left on the domain")
    rc, log, _, _ = r.run(args + ["--inproc"])
    if rc != 2 or "frame: the range graph is not connected" not in log:
        fail(f"--inproc: exit code {rc}, expected 2 and the frame's error\n{log[-3000:]}")
    check_clean(domain, shm)
    print("ok: an unconnected range graph stops every agent at the start, naming the robots cut off")


def main():
    run_named((relative_mission_equals_inproc, unconnected_range_graph_fails_at_the_start))


if __name__ == "__main__":
    main()
