#!/usr/bin/env python3
"""Process tests of what a robot computer runs: agents started before any mission
exists (swarm_agent --id I --await-mission, as deploy/systemd's unit starts them at
boot) take the mission the world publishes by DDS, and refuse one of another build.
Usage: robot_computer_tests.py NAME --bin-dir DIR --scenarios DIR
"""
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from process_tests import check_clean, check_same_summary, fail, run_named, shm_files, skip  # noqa: E402

EXIT_MISSION_REFUSED = 77  # common/exit_codes.hpp


def start_awaiting(bin_dir, domain, ids, log_dir):
    """Starts swarm_agent --await-mission for each id, without a scenario; returns (id, process, log path)."""
    procs = []
    for i in ids:
        log = os.path.join(log_dir, f"awaiting_{domain}_{i}.log")
        p = subprocess.Popen([os.path.join(bin_dir, "swarm_agent"), "--id", str(i), "--await-mission", "--await-timeout",
                              "60", "--log-level", "info"], env=dict(os.environ, SWARM_DOMAIN=str(domain)),
                             stdout=subprocess.DEVNULL, stderr=open(log, "w"))
        procs.append((i, p, log))
    return procs


def reap(procs, timeout=30):
    codes = {}
    for i, p, _ in procs:
        try:
            codes[i] = p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            p.kill()
            codes[i] = p.wait()
    return codes


def awaiting_agents_take_the_published_mission(r):
    """5 agents await (no scenario file, the domain from SWARM_DOMAIN); swarm_launch
    --await-agents starts only the world, which publishes the mission. Each agent takes
    it, answers with its version, and the run equals the in-process one."""
    domain = 106
    shm = shm_files()
    bin_dir = os.path.dirname(r.launch)
    args = ["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain), "--log-level", "info"]
    rc, log, inproc, _ = r.run(args + ["--inproc"])
    if rc != 0 or inproc is None:
        fail(f"in-process run: exit code {rc}\n{log}")
    procs = start_awaiting(bin_dir, domain, range(5), r.tmp)
    try:
        time.sleep(0.5)  # they await before the mission exists
        rc, log, s, _ = r.run(args + ["--await-agents"], watch_domain=domain)
    finally:
        codes = reap(procs)
    agent_logs = {i: open(path).read() for i, _, path in procs}
    if rc != 0 or s is None:
        fail(f"exit code {rc}\n{log[-3000:]}\n{agent_logs[0][-2000:]}")
    if any(c != 0 for c in codes.values()):
        fail(f"agents' exit codes {codes}\n{agent_logs}")
    check_same_summary(s, inproc, "the summary differs from the in-process run")
    for i in range(5):
        if f"robot {i} took the mission" not in log:
            fail(f"the world did not log robot {i}'s answer:\n{log[-3000:]}")
        if "awaits a mission on DDS domain 106" not in agent_logs[i] or "took mission" not in agent_logs[i]:
            fail(f"agent {i} did not say it awaited and took the mission:\n{agent_logs[i][-2000:]}")
    print(f"ok: 5 awaiting agents took the mission; {s['steps_to_full_coverage']} steps as in process")
    check_clean(domain, shm)


def awaiting_agent_refuses_another_build(r):
    """The world publishes a mission that says it is for another build: the agent
    refuses it (exit 77), and the launcher's log says which robot and why."""
    domain = 107
    shm = shm_files()
    bin_dir = os.path.dirname(r.launch)
    procs = start_awaiting(bin_dir, domain, [0], r.tmp)
    try:
        time.sleep(0.5)
        rc, log, s, _ = r.run(["--scenario", r.scenario("small_5.pbtxt"), "--robots", "1", "--domain", str(domain),
                               "--await-agents", "--mission-version", "swarm-bc 0.0.1 (wire 0)"], timeout=60)
    finally:
        codes = reap(procs)
    agent_log = open(procs[0][2]).read()
    if codes[0] != EXIT_MISSION_REFUSED:
        fail(f"the agent ended with {codes[0]}, {EXIT_MISSION_REFUSED} expected:\n{agent_log[-2000:]}")
    if rc == 0 or s is not None:
        fail(f"the launcher ended with {rc} and a summary: the refusal must fail the run\n{log[-2000:]}")
    want = "robot 0 (swarm-bc "
    line = next((l for l in log.splitlines() if want in l and "refused the mission: it is for swarm-bc 0.0.1 (wire 0)" in l),
                None)
    if line is None:
        fail(f"the launcher's log does not say robot 0 refused and why:\n{log[-3000:]}")
    print(f"ok: refused, exit {codes[0]}; the launcher's log says: {line.strip()}")
    check_clean(domain, shm)


def run_arm64_beside_x86(r, arm64_bin_dir, shim, domain):
    """small_5 with agents 2-4 from `arm64_bin_dir` under qemu-aarch64 (with the setsockopt
    `shim` preloaded) on host "pi", agents 0-1 and the world x86 on "x86", both this host.
    Fails unless the lockstep summary equals the in-process run's; returns (summary, log)."""
    manifest = os.path.join(r.tmp, f"arm64_{domain}.pbtxt")
    with open(manifest, "w") as f:
        f.write('host { name: "x86" local: true }\n'
                f'host {{ name: "pi" local: true run_with: "qemu-aarch64 -E LD_PRELOAD={shim}" '
                f'bin_dir: "{os.path.abspath(arm64_bin_dir)}" }}\n'
                'world: "x86"\nagents { host: "x86" robots: "0-1" }\nagents { host: "pi" robots: "2-4" }\n')
    args = ["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain), "--log-level", "info"]
    rc, log, inproc, _ = r.run(args + ["--inproc"])
    if rc != 0 or inproc is None:
        fail(f"in-process run: exit code {rc}\n{log}")
    rc, log, s, _ = r.run(args + ["--hosts", manifest], timeout=120)
    if rc != 0 or s is None:
        fail(f"exit code {rc}\n{log[-4000:]}")
    check_same_summary(s, inproc, "the arm64 agents' run differs from the in-process run")
    return s, log


def arm64_agents_under_qemu_equal_x86(r):
    """Agents 2-4 are the arm64 build (scripts/build --arch arm64), run under
    qemu-aarch64 on a host of the manifest; agents 0-1 and the world are x86. Lockstep:
    the summary equals the all-x86 in-process run. Prints the steps per second."""
    arm64_dir = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "build-arm64", "bin")
    arm64_agent = os.path.join(arm64_dir, "swarm_agent")
    if not os.path.exists(arm64_agent):
        skip("no arm64 build (scripts/build --arch arm64 makes build-arm64/bin/swarm_agent)")
    if shutil.which("qemu-aarch64") is None:
        skip("qemu-aarch64 is not installed (Debian package qemu-user; scripts/setup --test installs it)")
    # qemu-user 7.2 fails setsockopt(IP_MULTICAST_IF), which Fast DDS sets on every UDP
    # socket; the shim ignores that failure (tests/qemu/setsockopt_shim.cpp).
    shim = os.path.abspath(os.path.join(arm64_dir, "..", "libqemu_setsockopt_shim.so"))
    if not os.path.exists(shim):
        skip(f"no {shim} (scripts/build --arch arm64 makes it)")
    domain = 108
    shm = shm_files()
    s, log = run_arm64_beside_x86(r, arm64_dir, shim, domain)
    if "robots 2-4 on pi" not in log:
        fail(f"the launcher did not place robots 2-4 on pi:\n{log[-2000:]}")
    print(f"ok: arm64 agents 2-4 under qemu-aarch64 with x86 agents 0-1 and world: {s['steps_to_full_coverage']} "
          f"steps as in process, {s['steps_per_s']:.1f} steps/s")
    check_clean(domain, shm)


def main():
    run_named((awaiting_agents_take_the_published_mission, awaiting_agent_refuses_another_build,
               arm64_agents_under_qemu_equal_x86))


if __name__ == "__main__":
    main()
