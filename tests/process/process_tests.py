#!/usr/bin/env python3
"""Process tests: real swarm_world and swarm_agent processes started by swarm_launch.

Each test is bounded in time, uses its own DDS domain, and checks that no process of it
and no shared-memory file is left behind.  Usage: process_tests.py NAME --bin-dir DIR
--scenarios DIR
"""
import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

IGNORED_KEYS = {"wall_s", "steps_per_s", "driver", "discovery", "liveliness_lost_at_s", "detection_latency_s"}


def fail(msg):
    print("FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def shm_files():
    try:
        return {f for f in os.listdir("/dev/shm") if "fastrtps" in f}
    except FileNotFoundError:
        return set()


def processes_on_domain(domain):
    """PIDs of swarm_* processes whose command line names --domain DOMAIN."""
    out = {}
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                argv = f.read().split(b"\0")
        except OSError:
            continue
        if not argv or not argv[0]:
            continue
        exe = os.path.basename(argv[0].decode())
        if exe not in ("swarm_agent", "swarm_world", "swarm_bridge_sim", "swarm_observe", "swarm_estop"):
            continue
        args = [a.decode() for a in argv]
        if "--domain" in args and args[args.index("--domain") + 1] == str(domain):
            out[int(pid)] = exe
    return out


class Runner:
    def __init__(self, bin_dir, scenarios):
        self.launch = os.path.join(bin_dir, "swarm_launch")
        self.scenarios = scenarios
        self.tmp = tempfile.mkdtemp(prefix="swarm_test_")
        self.json_out = None
        # Options every launch of the runner gets (run_with_options).
        self.extra = []

    def scenario(self, name):
        return os.path.join(self.scenarios, name)

    def log_path(self, name):
        """A new file's path in this runner's directory, for a process's log."""
        return os.path.join(self.tmp, f"{name}_{time.monotonic_ns()}.log")

    def run(self, args, timeout=90, watch_domain=None, prefix=()):
        """Runs swarm_launch (through `prefix`, such as "ip netns exec NS"); returns (rc,
        stderr, summary or None, PIDs seen on the domain)."""
        stamp = time.monotonic_ns()
        summary_path = os.path.join(self.tmp, f"summary_{stamp}.json")
        self.processes_path = os.path.join(self.tmp, f"processes_{stamp}.json")
        cmd = list(prefix) + [self.launch, "-q", "--summary-json", summary_path, "--processes-json",
                              self.processes_path, "--timeout", str(timeout)] + args + self.extra
        # The logs go to files, not pipes: a pipe that nobody reads while the run goes on
        # would block the launcher (and through it every process) once 64 KiB were logged.
        log_path = os.path.join(self.tmp, f"launch_{stamp}.log")
        with open(log_path, "w+") as log:
            proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, text=True)
            seen = {}
            deadline = time.monotonic() + timeout + 15
            while proc.poll() is None:
                if watch_domain is not None:
                    seen.update(processes_on_domain(watch_domain))
                if time.monotonic() > deadline:
                    proc.kill()
                    proc.wait()
                    log.seek(0)
                    fail(f"swarm_launch did not end within {timeout + 15} s: {' '.join(cmd)}\n{log.read()[-3000:]}")
                time.sleep(0.02)
            log.seek(0)
            out, err = log.read(), ""
        os.unlink(log_path)
        summary = None
        if os.path.exists(summary_path):
            with open(summary_path) as f:
                summary = json.load(f)
        return proc.returncode, out + err, summary, seen


# Steps of at least this many ms in the tests that act on a run while it goes on: its
# length in seconds is then bounded from below on any machine (a fast one ran E1 with 3
# robots in 1.2 s, before the test's action), and the summary does not change.
PACED = ["--step-period-ms", "2"]


def mission_log(proc):
    """What a mission of start_mission logged so far."""
    with open(proc.log_path) as f:
        return f.read()


def start_mission(r, domain, robots, extra=()):
    """Starts a long paper_e1 mission in the background (paced: PACED); returns (process,
    agent PIDs) once the world and every agent run."""
    cmd = [r.launch, "-q", "--scenario", r.scenario("paper_e1.pbtxt"), "--robots", str(robots),
           "--domain", str(domain)] + PACED + list(extra)
    # Its log goes to a file: a pipe nobody reads would block the run once full.
    log_path = r.log_path(f"mission_{domain}")
    with open(log_path, "w") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, text=True)
    proc.log_path = log_path  # read it with mission_log(proc)
    deadline = time.monotonic() + 30
    while True:
        seen = processes_on_domain(domain)
        agents = sorted(pid for pid, exe in seen.items() if exe == "swarm_agent")
        if len(agents) == robots and len(seen) == robots + 1:
            return proc, agents
        if time.monotonic() > deadline or proc.poll() is not None:
            proc.kill()
            proc.wait()
            fail("the mission did not start:\n" + mission_log(proc)[-3000:])
        time.sleep(0.05)


def comparable(summary):
    return {k: v for k, v in summary.items() if k not in IGNORED_KEYS}


def check_same_summary(s, reference, what):
    """Fails, naming `what` and each key that differs, unless the comparable parts of
    summary `s` and of `reference` are equal."""
    a, b = comparable(s), comparable(reference)
    if a != b:
        fail(f"{what}: " + str({k: (a.get(k), b.get(k)) for k in a.keys() | b.keys() if a.get(k) != b.get(k)}))


def run_multi_and_inproc(r, args, watch_domain=None, agents=None):
    """Runs `args` as processes and --inproc; fails unless both succeed with equal
    summaries (and, with `agents`, unless that many swarm_agent processes were seen).
    Returns (log of the multi-process run, its summary, PIDs seen)."""
    rc1, log1, multi, seen = r.run(args, watch_domain=watch_domain)
    rc2, log2, inproc, _ = r.run(args + ["--inproc"])
    if rc1 != 0 or rc2 != 0 or multi is None or inproc is None:
        fail(f"exit codes {rc1} / {rc2}\n{log1}\n{log2}")
    check_same_summary(multi, inproc, "multi-process and in-process differ")
    if multi["driver"] != "lockstep-dds" or inproc["driver"] != "inproc":
        fail("drivers not as expected")
    if agents is not None and len([p for p, exe in seen.items() if exe == "swarm_agent"]) != agents:
        fail(f"expected {agents} swarm_agent processes, saw {seen}")
    return log1, multi, seen


def run_in_background(r, args, domain, processes, start_s=30, **run_options):
    """Starts r.run(args) on a thread, watching `domain`; returns (thread, result) once
    `processes` processes run on the domain. result["run"] holds what r.run returned
    after the thread is joined."""
    result = {}
    worker = threading.Thread(target=lambda: result.update(run=r.run(args, watch_domain=domain, **run_options)))
    worker.start()
    deadline = time.monotonic() + start_s
    while len(processes_on_domain(domain)) < processes:
        if time.monotonic() > deadline or not worker.is_alive():
            worker.join()
            fail(f"the mission did not start: {result}")
        time.sleep(0.05)
    return worker, result


def require_in_log(log, *phrases):
    """Fails unless every phrase appears in `log`."""
    for phrase in phrases:
        if phrase not in log:
            fail(f"'{phrase}' not in the log:\n{log[-3000:]}")


def check_clean(domain, shm_before):
    left = processes_on_domain(domain)
    if left:
        fail(f"processes left on domain {domain}: {left}")
    extra = shm_files() - shm_before
    if extra:
        fail(f"shared-memory files left behind: {sorted(extra)}")


def five_agents_full_coverage(r):
    domain = 51
    shm = shm_files()
    rc, log, s, seen = r.run(["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain),
                              "--log-level", "info"], watch_domain=domain)
    if rc != 0 or s is None:
        fail(f"exit code {rc}\n{log}")
    if not s["full_coverage"] or s["coverage_pct"] != 100.0:
        fail(f"coverage incomplete: {s['coverage_pct']}")
    agents = {pid for pid, exe in seen.items() if exe == "swarm_agent"}
    worlds = {pid for pid, exe in seen.items() if exe == "swarm_world"}
    if len(agents) != 5 or len(worlds) != 1:
        fail(f"expected 5 swarm_agent and 1 swarm_world processes, saw {seen}")
    with open(r.processes_path) as f:
        reported = json.load(f)
    if set(reported["agent_pids"]) != agents or len(reported["agent_pids"]) != 5:
        fail(f"launcher reports agent PIDs {reported['agent_pids']}, seen {sorted(agents)}")
    if "7" not in s["targets_detected"]:
        fail(f"target 7 of small_5.pbtxt not detected: {s['targets_detected']}")
    if "target 7 seen" not in log:
        fail("no agent reported target 7")
    if s["driver"] != "lockstep-dds" or s["silent_robot_steps"] != 0:
        fail(f"unexpected summary: {s}")
    check_clean(domain, shm)
    print(f"ok: full coverage in {s['steps_to_full_coverage']} steps by agent PIDs {sorted(agents)}")


def same_seed_same_summary(r):
    domain = 52
    shm = shm_files()
    args = ["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain), "--seed", "11"]
    runs = [r.run(args) for _ in range(2)]
    for rc, log, s, _ in runs:
        if rc != 0 or s is None:
            fail(f"exit code {rc}\n{log}")
    a, b = comparable(runs[0][2]), comparable(runs[1][2])
    if a != b:
        fail("summaries differ: " + str({k: (a[k], b[k]) for k in a if a[k] != b.get(k)}))
    check_clean(domain, shm)
    print(f"ok: two runs, identical summaries ({a['steps']} steps)")


def multiprocess_equals_inproc(r):
    domain = 53
    shm = shm_files()
    # The last case sweeps lanes (sweep_lanes), whose counting runs on the agents' own
    # samples of the path.
    for robots, seed, extra in ((5, 2, []), (7, 5, []), (5, 3, ["--set", "controller { bc { sweep_lanes: true } }"])):
        args = ["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain), "--robots", str(robots),
                "--seed", str(seed)] + extra
        _, multi, _ = run_multi_and_inproc(r, args)
        a = comparable(multi)
        print(f"ok: {robots} robots seed {seed} {' '.join(extra)}: identical summaries ({a['steps']} steps)")
    check_clean(domain, shm)


def malformed_scenario(r):
    bad = os.path.join(r.tmp, "bad.pbtxt")
    with open(bad, "w") as f:
        f.write('name: "bad"\nrobots {\n  count: -3\n}\n')
    for binary in ("swarm_launch", "swarm_world"):
        exe = os.path.join(os.path.dirname(r.launch), binary)
        p = subprocess.run([exe, "--scenario", bad], capture_output=True, text=True, timeout=30)
        msg = p.stdout + p.stderr
        if p.returncode == 0 or "bad.pbtxt:3" not in msg or "robots.count" not in msg:
            fail(f"{binary}: exit {p.returncode}, message: {msg!r}")
    with open(bad, "w") as f:
        f.write('name: "bad"\nfield { widht: 3 }\n')
    p = subprocess.run([os.path.join(os.path.dirname(r.launch), "swarm_agent"), "--id", "0", "--scenario", bad],
                       capture_output=True, text=True, timeout=30)
    if p.returncode == 0 or "bad.pbtxt:2" not in p.stderr or "widht" not in p.stderr:
        fail(f"swarm_agent: exit {p.returncode}, message: {p.stderr!r}")
    p = subprocess.run([r.launch, "--robots", "0"], capture_output=True, text=True, timeout=30)
    if p.returncode == 0 or "--robots" not in p.stdout + p.stderr:
        fail(f"--robots 0 accepted: {p.returncode} {p.stderr!r}")
    # Options are checked once all of them are applied: robot 11 exists with --robots 12
    # (paper_e1 lists 10), and robot 12 does not, which the error says naming the option.
    e1 = r.scenario("paper_e1.pbtxt")
    p = subprocess.run([r.launch, "-q", "--inproc", "--scenario", e1, "--robots", "12", "--kill", "11@5",
                        "--max-steps", "20"], capture_output=True, text=True, timeout=60)
    if p.returncode not in (0, 3):
        fail(f"--robots 12 --kill 11@5 refused: exit {p.returncode}, {p.stderr!r}")
    p = subprocess.run([r.launch, "-q", "--inproc", "--scenario", e1, "--robots", "12", "--kill", "12@5"],
                       capture_output=True, text=True, timeout=60)
    want = "--kill 12@5: field 'failure[0].robot': must be in [0, 11]"
    if p.returncode != 2 or want not in p.stderr or ":?:" in p.stderr:
        fail(f"--robots 12 --kill 12@5: exit {p.returncode} (2 expected), message {p.stderr!r} (wanted {want!r})")
    print("ok: malformed scenarios and options rejected with file, line and field, or the option")


def ctrl_c_cleans_up(r):
    domain = 54
    shm = shm_files()
    proc, _ = start_mission(r, domain, 6)
    time.sleep(3.0)  # running by now
    proc.send_signal(signal.SIGINT)
    try:
        rc = proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        fail("swarm_launch did not stop within 20 s of SIGINT")
    if rc != 130:
        fail(f"exit code {rc} after SIGINT, expected 130")
    check_clean(domain, shm)
    print("ok: SIGINT stopped every child and left no shared-memory file")


def crashed_agent_fails_the_run(r):
    """An agent that crashes (SIGSEGV) fails the run: every child is stopped, exit code 4.
    (A SIGKILL from outside is a robot failure instead: unscheduled_kill_is_taken_over.)"""
    domain = 55
    shm = shm_files()
    proc, agents = start_mission(r, domain, 4)
    time.sleep(2.0)
    os.kill(agents[1], signal.SIGSEGV)
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        fail("swarm_launch did not end within 30 s of an agent crash")
    err = mission_log(proc)
    if proc.returncode != 4 or "ended before the world" not in err:
        fail(f"exit code {proc.returncode} after an agent crash, expected 4 with the reason: {err[-500:]}")
    check_clean(domain, shm)
    print(f"ok: agent crash detected ({err.strip().splitlines()[-1]}), every child stopped, no file left")


def timeout_fails_the_run(r):
    domain = 56
    shm = shm_files()
    rc, log, s, _ = r.run(["--scenario", r.scenario("paper_e1.pbtxt"), "--robots", "3", "--domain", str(domain)]
                          + PACED, timeout=4)
    if rc != 4 or "timed out" not in log:
        fail(f"exit code {rc} for a run past --timeout, expected 4: {log[-500:]}")
    check_clean(domain, shm)
    print("ok: a run past --timeout fails with exit code 4 and leaves nothing behind")


def busy_domain_is_refused(r):
    domain = 57
    shm = shm_files()
    first, _ = start_mission(r, domain, 3, ["--max-steps", "100000"])
    rc, log, _, _ = r.run(["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain)], timeout=20)
    first.send_signal(signal.SIGINT)
    first.communicate(timeout=20)
    if rc == 0 or "in use by another swarm_launch" not in log:
        fail(f"a second run on a busy domain was not refused: exit {rc}: {log[-300:]}")
    check_clean(domain, shm)
    print("ok: a second launch on a busy domain is refused")


def trapping_8_agents(r):
    """8 agent processes cover a small field, then trap two targets with 4 robots each;
    the multi-process run equals the in-process one."""
    domain = 58
    shm = shm_files()
    args = ["--scenario", r.scenario("trap_8.pbtxt"), "--domain", str(domain)]
    _, multi, _ = run_multi_and_inproc(r, args, watch_domain=domain, agents=8)
    if multi["time_to_trap"] is None:
        fail(f"not trapped: {multi}")
    for target, counts in multi["robots_per_target"].items():
        if counts != {"robots": 4, "on_ring": 4}:
            fail(f"target {target}: {counts}")
        if multi["angular_uniformity"][target] < 0.9:
            fail(f"target {target}: angular uniformity {multi['angular_uniformity'][target]}")
    check_clean(domain, shm)
    print(f"ok: trapped at step {multi['time_to_trap']}, 4 robots on each ring, uniformity "
          f"{multi['angular_uniformity']}")


def obstacles_6_agents(r):
    """6 agent processes cover a field with two static obstacles and a moving one: every
    free cell covered, no collision, and the readings that cross DDS give the in-process
    summary exactly."""
    domain = 60
    shm = shm_files()
    args = ["--scenario", r.scenario("obstacles_6.pbtxt"), "--domain", str(domain)]
    _, multi, _ = run_multi_and_inproc(r, args, watch_domain=domain, agents=6)
    if not multi["full_coverage"] or multi["collisions"] != 0:
        fail(f"full coverage {multi['full_coverage']}, collisions {multi['collisions']}")
    if multi["free_cells"] >= 18 * 18:
        fail(f"the static obstacles block no cell: free_cells {multi['free_cells']}")
    check_clean(domain, shm)
    print(f"ok: {multi['free_cells']} free cells covered in {multi['steps_to_full_coverage']} steps, no collision")


def kill_during_trapping(r):
    """16 agent processes trap a target; agent 5 gets SIGKILL at step 400 (--kill as in
    the scenario); the 15 others re-space, and the run equals the in-process one."""
    domain = 59
    shm = shm_files()
    args = ["--scenario", r.scenario("paper_e7.pbtxt"), "--domain", str(domain)]
    log1, multi, _ = run_multi_and_inproc(r, args, watch_domain=domain, agents=16)
    if "killed swarm_agent 5" not in log1:
        fail("the launcher did not kill agent 5")
    f = multi["failures"]
    if len(f) != 1 or f[0]["robot"] != 5 or f[0]["step"] != 400 or f[0]["respace_steps"] is None:
        fail(f"failure not recorded or never re-spaced: {f}")
    if multi["live_robots"] != 15 or multi["robots_per_target"]["1"] != {"robots": 15, "on_ring": 15}:
        fail(f"ring after the failure: {multi['robots_per_target']}")
    if multi["angular_uniformity"]["1"] < 0.9:
        fail(f"uniformity after re-spacing {multi['angular_uniformity']}")
    check_clean(domain, shm)
    print(f"ok: agent 5 killed at step 400, 15 robots re-spaced after {f[0]['respace_steps']} steps, "
          f"uniformity {multi['angular_uniformity']['1']:.3f}")


def kill_during_search(r):
    """5 agent processes search; agent 2 gets SIGKILL at step 10 (--kill 2@10): the 4
    others take over its cells (handed over), coverage completes, and the run equals the
    in-process one."""
    domain = 61
    shm = shm_files()
    args = ["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain), "--kill", "2@10"]
    log1, multi, _ = run_multi_and_inproc(r, args, watch_domain=domain, agents=5)
    if "killed swarm_agent 2" not in log1:
        fail("the launcher did not kill agent 2")
    f = multi["failures"]
    if len(f) != 1 or f[0]["robot"] != 2 or f[0]["step"] != 10:
        fail(f"failure not recorded: {f}")
    if f[0]["cells_left"] <= 0 or f[0]["takeover_steps"] is None:
        fail(f"nothing to take over, or never taken over: {f}")
    if not multi["full_coverage"] or multi["live_robots"] != 4:
        fail(f"coverage {multi['coverage_pct']} %, live robots {multi['live_robots']}")
    # The world saw agent 2's liveliness lease expire after the SIGKILL (how soon is a
    # measurement: scripts/bench reliability).
    latency = multi["detection_latency_s"].get("2")
    if latency is None or latency <= 0.0:
        fail(f"the lease expiry of agent 2 was not seen after its SIGKILL: {multi['detection_latency_s']}")
    check_clean(domain, shm)
    print(f"ok: agent 2 killed at step 10 with {f[0]['cells_left']} cells of its own left, taken over after "
          f"{f[0]['takeover_steps']} steps; full coverage in {multi['steps_to_full_coverage']} steps; lease expiry seen "
          f"{latency:.3f} s after the SIGKILL")


def stop_during_search(r):
    """Agent 2 is stopped (SIGSTOP) at step 10 and goes on (SIGCONT) at step 50
    (--stop 2@10:40): the world declared it dead at step 10, so it reads that and ends
    without sending anything of its old incarnation (exit 75), and the launcher starts a
    new process that rejoins with agent 0's snapshot of step 50, back at step 51; the run equals the in-process one (where
    the stop and the return are the same)."""
    domain = 63
    shm = shm_files()
    args = ["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain), "--stop", "2@10:40",
            "--log-level", "info"]
    log1, multi, _ = run_multi_and_inproc(r, args, watch_domain=domain, agents=6)
    require_in_log(log1, "stopped swarm_agent 2", "let swarm_agent 2",
                   "agent 2: the world declared robot 2 dead; this process ends for a new one to rejoin",
                   "to rejoin at step", "agent 2: rejoins at step 51",
                   "agent 2: restored the replica of robot 0 after step 50")
    f = multi["failures"]
    if len(f) != 1 or f[0]["robot"] != 2 or f[0]["step"] != 10 or not multi["full_coverage"]:
        fail(f"failure not recorded or coverage incomplete: {f}, {multi['coverage_pct']} %")
    if multi["rejoins"] != {"2": 51} or multi["live_robots"] != 5:
        fail(f"rejoins {multi['rejoins']}, live robots {multi['live_robots']}")
    if multi["rejected_samples"] != 0:
        fail(f"samples rejected: {multi['rejected_samples']} (the stopped agent sent something stale)")
    check_clean(domain, shm)
    print(f"ok: agent 2 stopped at step 10, declared dead, went on at step 50 and rejoined at 51; full coverage in "
          f"{multi['steps_to_full_coverage']} steps, no stale sample")


def hostile_samples_are_rejected(r):
    """While 5 agent processes search, swarm_hostile publishes broken and forged samples
    on every topic: each is rejected and counted (the summary's rejected_samples equals
    what the tool expects), nothing crashes, and the run equals the in-process one."""
    domain = 62
    shm = shm_files()
    args = ["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain), "--set",
            "termination { stop_on_full_coverage: false require_full_coverage: false max_steps: 20000 }",
            "--step-period-ms", "1"]  # at least 20 s on any machine: longer than swarm_hostile
    worker, result = run_in_background(r, args, domain, processes=6)
    hostile = subprocess.run([os.path.join(os.path.dirname(r.launch), "swarm_hostile"), "--scenario",
                              r.scenario("small_5.pbtxt"), "--domain", str(domain), "--wait", "20"] + r.extra,
                             capture_output=True, text=True, timeout=60)
    # The tool must be gone before the mission ends: the launcher's clean-up then removes
    # the shared-memory files it left.
    still_running = worker.is_alive()
    worker.join()
    if not still_running:
        fail("the mission ended before swarm_hostile did: make it longer")
    rc, log, multi, _ = result["run"]
    if hostile.returncode != 0:
        fail(f"swarm_hostile failed: {hostile.stderr}")
    if rc != 0 or multi is None:
        fail(f"the mission failed under hostile samples: exit code {rc}\n{log}")
    sent = json.loads(hostile.stdout)
    if multi["rejected_samples"] != sent["expected_rejections"]:
        fail(f"rejected {multi['rejected_samples']} samples, expected {sent['expected_rejections']} ({sent['sent']})")
    rc2, log2, inproc, _ = r.run(args + ["--inproc"])
    a = {k: v for k, v in comparable(multi).items() if k != "rejected_samples"}
    b = {k: v for k, v in comparable(inproc).items() if k != "rejected_samples"}
    if rc2 != 0 or a != b:
        fail("the run under hostile samples differs from the in-process one: "
             + str({k: (a[k], b.get(k)) for k in a if a[k] != b.get(k)}))
    check_clean(domain, shm)
    print(f"ok: {sum(sent['sent'].values())} hostile samples sent ({sent['sent']}), all "
          f"{multi['rejected_samples']} deliveries rejected, the run equals the in-process one")


def world_kill_and_resume(r):
    """The world gets SIGKILL at step 40 (--kill-world 40) while 5 agent processes search;
    the launcher restarts it from its checkpoint (swarm_world --resume), which replays
    the journal and takes the steps it had not written yet from the agents' command
    history: the run ends exactly as the in-process one, so no covered cell is lost."""
    domain = 64
    shm = shm_files()
    args = ["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain), "--kill-world", "40",
            "--log-level", "info"]
    log1, multi, _ = run_multi_and_inproc(r, args, watch_domain=domain, agents=5)
    require_in_log(log1, "killed swarm_world at step", "restarted it from its checkpoint", "world: resumed from")
    if not multi["full_coverage"] or multi["covered_cells"] != multi["free_cells"]:
        fail(f"cells lost: {multi['covered_cells']} of {multi['free_cells']} covered")
    if multi["rejected_samples"] != 0:
        fail(f"samples rejected: {multi['rejected_samples']}")
    check_clean(domain, shm)
    print(f"ok: world killed at step 40 and resumed; the run equals the in-process one "
          f"({multi['steps_to_full_coverage']} steps, {multi['covered_cells']} cells)")


def resume_refuses_bad_checkpoints(r):
    """swarm_world --resume refuses a file that is no checkpoint, and a checkpoint of
    another mission, with exit code 2 and the file named."""
    world = os.path.join(os.path.dirname(r.launch), "swarm_world")
    garbage = os.path.join(r.tmp, "garbage.ckpt")
    with open(garbage, "w") as f:
        f.write("progress 10 5.0 26\n")
    p = subprocess.run([world, "--scenario", r.scenario("small_5.pbtxt"), "--domain", "65", "--resume", garbage],
                       capture_output=True, text=True, timeout=30)
    if p.returncode != 2 or garbage not in p.stderr or "not a swarm_world checkpoint" not in p.stderr:
        fail(f"garbage checkpoint: exit {p.returncode}, {p.stderr!r}")
    # A real checkpoint (its header is written at the start) of the mission with seed 3 ...
    ckpt = os.path.join(r.tmp, "seed3.ckpt")
    p = subprocess.run([world, "--scenario", r.scenario("small_5.pbtxt"), "--domain", "65", "--seed", "3",
                        "--checkpoint", ckpt, "--discovery-timeout", "0.5"], capture_output=True, text=True, timeout=30)
    if p.returncode == 0 or not os.path.exists(ckpt):
        fail(f"no checkpoint written: exit {p.returncode}, {p.stderr!r}")
    # ... is not resumed by a world of seed 4.
    p = subprocess.run([world, "--scenario", r.scenario("small_5.pbtxt"), "--domain", "65", "--seed", "4",
                        "--resume", ckpt], capture_output=True, text=True, timeout=30)
    if p.returncode != 2 or "is of another mission" not in p.stderr or "--seed 3" not in p.stderr:
        fail(f"checkpoint of another mission: exit {p.returncode}, {p.stderr!r}")
    subprocess.run(["fastdds", "shm", "clean"], capture_output=True, timeout=30)
    print("ok: a file that is no checkpoint and a checkpoint of another mission are refused")


def agent_pid(domain, robot, worker, result):
    """The PID of robot `robot`'s swarm_agent on `domain`, once it runs (fails if the
    mission run by `worker` ends first or does not start within 30 s)."""
    deadline = time.monotonic() + 30
    while True:
        for pid, exe in processes_on_domain(domain).items():
            if exe != "swarm_agent":
                continue
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                argv = f.read().split(b"\0")
            if b"--id" in argv and argv[argv.index(b"--id") + 1] == str(robot).encode():
                return pid
        if time.monotonic() > deadline or not worker.is_alive():
            worker.join()
            fail(f"the mission did not start: {result}")
        time.sleep(0.05)


def robot_2_lost_by_hand(r, domain, act, steps, live_at_end=4):
    """Runs small_5 on `domain` for `steps` steps (past full coverage; the run must
    outlast `act`), calls act(PID) on agent 2 1.5 s in (discovery is over by then), and checks that the world recorded robot 2 as lost and the others covered
    the field. Returns (log, summary)."""
    args = ["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain), "--log-level", "info", "--set",
            "termination { stop_on_full_coverage: false require_full_coverage: false max_steps: %d }" % steps,
            "--step-period-ms", "1"]  # at least `steps` ms on any machine
    result = {}
    worker = threading.Thread(target=lambda: result.update(run=r.run(args, timeout=60, watch_domain=domain)))
    worker.start()
    victim = agent_pid(domain, 2, worker, result)
    time.sleep(1.5)
    act(victim)
    worker.join()
    rc, log, s, _ = result["run"]
    if rc != 0 or s is None:
        fail(f"exit code {rc}:\n{log[-3000:]}")
    f = s["failures"]
    if len(f) != 1 or f[0]["robot"] != 2 or f[0]["kind"] != "lost":
        fail(f"robot 2 was not recorded as lost: {f}")
    if s["coverage_pct"] != 100.0 or s["live_robots"] != live_at_end:
        robot_2 = "\n".join(line for line in log.splitlines() if "robot 2" in line or "agent 2" in line or
                            "swarm_agent 2" in line)
        fail(f"coverage {s['coverage_pct']} %, live robots {s['live_robots']} ({live_at_end} expected); what the "
             f"log says of robot 2:\n{robot_2[-4000:]}")
    return log, s


def unscheduled_kill_is_taken_over(r):
    """kill -9 of an agent by hand, not on any schedule, while 5 agent processes search:
    its lease expires, the world declares it lost at the step it missed (kind "lost")
    and the others cover the field."""
    shm = shm_files()
    log, s = robot_2_lost_by_hand(r, 66, lambda pid: os.kill(pid, signal.SIGKILL), 8000)
    require_in_log(log, "was killed (SIGKILL)", "is gone (its lease expired")
    check_clean(66, shm)
    print(f"ok: agent 2 killed by hand, declared lost at step {s['failures'][0]['step']}, the 4 others covered the field")


def unscheduled_stop_is_declared_lost(r):
    """SIGSTOP of an agent by hand for 7 s, no schedule: its lease expires, the world
    declares it lost, the others cover the field; once it goes on (SIGCONT) it reads
    that it was declared dead, asks to come back, and the world takes it back after the
    next exchange, with a peer's snapshot, as a new incarnation. (7 s: past the world's
    command deadline of 5 s, so the world has decided before the agent is back; back
    sooner, it would still be alive.)"""
    def stop_for_7_s(pid):
        os.kill(pid, signal.SIGSTOP)
        time.sleep(7.0)
        os.kill(pid, signal.SIGCONT)
    shm = shm_files()
    log, s = robot_2_lost_by_hand(r, 67, stop_for_7_s, 25000, live_at_end=5)
    require_in_log(log, "agent 2: the world declared robot 2 dead; this process ends", "agent 2: rejoins at step",
                   "asked to come back: back from step", "agent 2: restored the replica of robot 0")
    if "2" not in s["rejoins"] or s["rejected_samples"] != 0:
        fail(f"rejoins {s['rejoins']}, rejected samples {s['rejected_samples']}")
    check_clean(67, shm)
    print(f"ok: agent 2 stopped by hand, declared lost at step {s['failures'][0]['step']}, back at step "
          f"{s['rejoins']['2']} once it went on")

def rejoin_by_hand(r):
    """kill -9 of agent 2 by hand, then `swarm_agent --id 2 --rejoin` started by hand 4 s
    later (after the killed participant's lease): the world declared robot 2 lost, the
    new process finds that notice among the world's last frames, asks to come back, and
    rejoins with a peer's snapshot; the run ends with 5 live robots, nothing rejected."""
    shm = shm_files()
    started = {}
    steps = 25000
    mission = ["--scenario", r.scenario("small_5.pbtxt"), "--domain", "72", "--set",
               "termination { stop_on_full_coverage: false require_full_coverage: false max_steps: %d }" % steps]

    def kill_and_start_again(pid):
        os.kill(pid, signal.SIGKILL)
        time.sleep(4.0)
        agent = os.path.join(os.path.dirname(r.launch), "swarm_agent")
        started["proc"] = subprocess.Popen([agent] + mission + r.extra + ["--id", "2", "--rejoin", "--log-level", "info"],
                                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    log, s = robot_2_lost_by_hand(r, 72, kill_and_start_again, steps, live_at_end=5)
    proc = started["proc"]
    try:
        _, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        fail("the agent started by hand did not end")
    if proc.returncode != 0 or "restored the replica of robot" not in err or "2" not in s["rejoins"]:
        fail(f"exit {proc.returncode}, rejoins {s['rejoins']}:\n{err[-2000:]}")
    if s["rejected_samples"] != 0:
        fail(f"samples rejected: {s['rejected_samples']}")
    check_clean(72, shm)
    print(f"ok: agent 2 killed by hand, declared lost at step {s['failures'][0]['step']}, started again by hand and "
          f"back at step {s['rejoins']['2']}")


def stopped_until_the_end_is_no_failure(r):
    """An agent stopped by hand (SIGSTOP) and never let go on: declared lost, and its
    end at the launcher's clean-up (SIGTERM, SIGCONT) does not fail the run."""
    shm = shm_files()
    _, s = robot_2_lost_by_hand(r, 68, lambda pid: os.kill(pid, signal.SIGSTOP), 8000)
    check_clean(68, shm)
    print(f"ok: agent 2 stopped for good, declared lost at step {s['failures'][0]['step']}, the run succeeded")


def agent_restart_rejoins(r):
    """Agent 2 gets SIGKILL at step 20 and is started again (--restart 2@60): the new
    process takes the shared replica from agent 0's snapshot of step 60, the world takes
    robot 2 back at step 61, and the run equals the in-process one (which restores from
    the same snapshot): 6 agent processes, none of their samples rejected."""
    domain = 69
    shm = shm_files()
    args = ["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain), "--kill", "2@20", "--restart", "2@60",
            "--log-level", "info"]
    log, multi, _ = run_multi_and_inproc(r, args, watch_domain=domain, agents=6)
    require_in_log(log, "killed swarm_agent 2", "restarted swarm_agent 2", "agent 0: wrote robot 2 its snapshot of step 60",
                   "agent 2: restored the replica of robot 0 after step 60", "robot 2's restarted agent is ready")
    if multi["rejoins"] != {"2": 61}:
        fail(f"rejoins: {multi['rejoins']}")
    f = multi["failures"]
    if len(f) != 1 or f[0]["kind"] != "kill" or not multi["full_coverage"] or multi["live_robots"] != 5:
        fail(f"failures {f}, coverage {multi['coverage_pct']} %, live robots {multi['live_robots']}")
    if multi["rejected_samples"] != 0:
        fail(f"samples rejected: {multi['rejected_samples']}")
    check_clean(domain, shm)
    print(f"ok: agent 2 killed at step 20, restarted, back at step 61 from a peer's snapshot; the run equals the "
          f"in-process one ({multi['steps_to_full_coverage']} steps)")


def static_discovery_equals_inproc(r):
    """--static-discovery on (the world and agents take each other's endpoints from the
    mission's plan, idl/dds/static_discovery.hpp): with agent 2 killed at step 20 and
    restarted, so that a new participant joins and the snapshot endpoints are made on the
    way, the run equals the in-process one and says which discovery it used. A wall-clock
    mission, whose bridges the plan does not hold, is refused by name before anything starts."""
    domain = 66
    shm = shm_files()
    args = ["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain), "--kill", "2@20", "--restart", "2@60",
            "--static-discovery", "on", "--log-level", "info"]
    log, multi, _ = run_multi_and_inproc(r, args, watch_domain=domain, agents=6)
    require_in_log(log, "DDS: static endpoint discovery", "DDS discovery: loopback, static endpoint discovery",
                   "agent 2: restored the replica of robot 0 after step 60")
    if multi.get("discovery") != "loopback, static endpoint discovery":
        fail(f"the summary's discovery: {multi.get('discovery')!r}")
    if multi["rejoins"] != {"2": 61} or multi["rejected_samples"] != 0 or not multi["full_coverage"]:
        fail(f"rejoins {multi['rejoins']}, rejected {multi['rejected_samples']}, coverage {multi['coverage_pct']} %")
    check_clean(domain, shm)
    rc, wall_log, _, _ = r.run(["--scenario", r.scenario("wall_8.pbtxt"), "--domain", str(domain), "--static-discovery",
                                "on"], timeout=30)
    if rc != 2 or "--static-discovery on: the plan holds a lockstep mission" not in wall_log:
        fail(f"a wall-clock mission with --static-discovery on: exit {rc} (2 expected)\n{wall_log[-1500:]}")
    check_clean(domain, shm)
    print(f"ok: static endpoint discovery with a kill and a restart equals the in-process run "
          f"({multi['steps_to_full_coverage']} steps); a wall-clock mission is refused with it")


def process_stats_of_a_failed_run(r):
    """--process-stats gathers every process's counts: from a run that went well, one
    entry per process (the world and 5 agents); from a run that failed (the world cannot
    write its recording), what could be read, without hiding the failure behind the
    statistics' own exit code. (A discovery timeout of 50 ms no longer fails for sure:
    agents that are ready before the world waits for them pass it at once.)"""
    domain = 67
    shm = shm_files()
    with tempfile.TemporaryDirectory() as tmp:
        stats = os.path.join(tmp, "stats.json")
        base = ["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain), "--process-stats", stats]
        rc, log, summary, _ = r.run(base, timeout=120, watch_domain=domain)
        if rc != 0 or summary is None:
            fail(f"the run with --process-stats failed: exit {rc}\n{log[-1500:]}")
        with open(stats) as f:
            gathered = json.load(f)
        names = sorted(p["process"] for p in gathered["processes"])
        if names != ["agent 0", "agent 1", "agent 2", "agent 3", "agent 4", "world"] or gathered["unreadable"]:
            fail(f"statistics of {names}, unreadable {gathered['unreadable']}")
        check_clean(domain, shm)
        os.remove(stats)
        unwritable = os.path.join(tmp, "no_such_directory", "run.rec")
        rc, log, _, _ = r.run(base + ["--record", unwritable], timeout=120, watch_domain=domain)
        if rc != 4 or "run failed" not in log:
            fail(f"a run whose world could not write its recording: exit {rc} (4 expected)\n{log[-1500:]}")
        with open(stats) as f:
            gathered = json.load(f)
        if "processes" not in gathered or "unreadable" not in gathered:
            fail(f"the statistics of the failed run: {gathered}")
    check_clean(domain, shm)
    print(f"ok: statistics of 6 processes; a failed run ends with exit 4 and its statistics "
          f"({len(gathered['processes'])} processes readable)")


SKIPPED = 77  # ctest SKIP_RETURN_CODE


def record_and_render(r):
    """5 agent processes record their run (--record): the recording replays to the
    summary the launcher printed, swarm_render draws it (pictures, sheet, plots; the video is
    render_video's); a cut copy is drawn up to its last frame with a warning, and a file
    that is no recording is refused by name."""
    domain = 74
    shm_before = shm_files()
    record = os.path.join(r.tmp, "run.pb")
    rc, log, summary, _ = r.run(["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain), "--record", record])
    if rc != 0 or summary is None:
        fail(f"exit code {rc}\n{log}")
    check_clean(domain, shm_before)
    render = os.path.join(os.path.dirname(r.launch), "swarm_render")
    out = os.path.join(r.tmp, "pictures")
    p = subprocess.run([render, record, "--out", out, "--steps", "0,40,end", "--video", "none"],
                       capture_output=True, text=True, timeout=120)
    if p.returncode != 0:
        fail(f"swarm_render exit code {p.returncode}\n{p.stdout}\n{p.stderr}")
    require_in_log(p.stdout, "recorded summary", ": the same")
    last = summary["steps"]
    wanted = ["step_000000.png", "step_000040.svg", f"step_{last:06d}.png", "sheet.png", "sheet.svg", "coverage.png",
              "visits.png"]
    for name in wanted:
        path = os.path.join(out, name)
        if not os.path.exists(path) or os.path.getsize(path) < 1000:
            fail(f"swarm_render did not write {name} (files: {sorted(os.listdir(out))})")
    with open(os.path.join(out, "sheet.png"), "rb") as f:
        if f.read(8) != b"\x89PNG\r\n\x1a\n":
            fail("sheet.png is not a PNG")
    # A recording cut in the middle (a crashed run): drawn up to its last frame.
    with open(record, "rb") as f:
        data = f.read()
    cut = os.path.join(r.tmp, "cut.pb")
    with open(cut, "wb") as f:
        f.write(data[: len(data) // 2])
    p = subprocess.run([render, cut, "--out", os.path.join(r.tmp, "cut"), "--video", "none", "--format", "png"],
                       capture_output=True, text=True, timeout=60)
    if p.returncode != 0:
        fail(f"swarm_render of a cut recording: exit code {p.returncode}\n{p.stderr}")
    require_in_log(p.stderr, "without a summary")
    require_in_log(p.stdout, "no summary recorded")
    # Every 7th step of a run that goes on past full coverage (trapping): full coverage
    # falls between two frames, and the metrics still agree.
    sparse = os.path.join(r.tmp, "sparse.pb")
    rc, log, _, _ = r.run(["--scenario", r.scenario("trap_8.pbtxt"), "--inproc", "--record", sparse,
                           "--record-every", "7"])
    if rc != 0:
        fail(f"trap_8 --record-every 7: exit code {rc}\n{log}")
    p = subprocess.run([render, sparse, "--out", os.path.join(r.tmp, "sparse"), "--video", "none",
                        "--format", "png", "--every", "50", "--no-sheet"], capture_output=True, text=True, timeout=60)
    if p.returncode != 0:
        fail(f"swarm_render of a sparse recording: exit code {p.returncode}\n{p.stdout}\n{p.stderr}")
    require_in_log(p.stdout, ": the same")
    # Steps 50 and 100 are not recorded: the last recorded before them are 49 and 98.
    for name in ("step_000000.png", "step_000049.png", "step_000098.png"):
        if not os.path.exists(os.path.join(r.tmp, "sparse", name)):
            fail(f"--every 50 did not draw {name} (files: {sorted(os.listdir(os.path.join(r.tmp, 'sparse')))})")
    bad = os.path.join(r.tmp, "bad.pb")
    with open(bad, "w") as f:
        f.write("this is not a recording\n" * 20)
    p = subprocess.run([render, bad, "--out", os.path.join(r.tmp, "bad")], capture_output=True, text=True, timeout=30)
    if p.returncode != 2 or bad not in p.stderr:
        fail(f"a file that is no recording: exit code {p.returncode} (2 expected), stderr {p.stderr!r}")
    print(f"recorded {os.path.getsize(record)} bytes for {last} steps; rendered {len(wanted)} files")


def render_video(r):
    """swarm_render's videos through ffmpeg: an MP4 of a recorded small_5 run and a GIF of
    a trap_8 run recorded every 7th step. Skipped (exit 77) where ffmpeg is not installed
    (scripts/setup --test installs it; in CI a skip fails the run)."""
    if shutil.which("ffmpeg") is None:
        skip("ffmpeg is not installed (Debian package ffmpeg; scripts/setup --test installs it)")
    render = os.path.join(os.path.dirname(r.launch), "swarm_render")
    for scenario, every, video, magic in (("small_5.pbtxt", "1", "mp4", (b"ftyp",)),
                                          ("trap_8.pbtxt", "7", "gif", (b"GIF87a", b"GIF89a"))):
        record = os.path.join(r.tmp, f"{video}.pb")
        rc, log, _, _ = r.run(["--scenario", r.scenario(scenario), "--inproc", "--record", record,
                               "--record-every", every])
        if rc != 0:
            fail(f"{scenario} --record: exit code {rc}\n{log}")
        out = os.path.join(r.tmp, video)
        p = subprocess.run([render, record, "--out", out, "--video", video, "--format", "png", "--steps", "end",
                            "--no-sheet"], capture_output=True, text=True, timeout=120)
        if p.returncode != 0:
            fail(f"swarm_render --video {video}: exit code {p.returncode}\n{p.stdout}\n{p.stderr}")
        path = os.path.join(out, f"run.{video}")
        if not os.path.exists(path) or os.path.getsize(path) < 1000:
            fail(f"swarm_render --video {video} wrote no run.{video} (files: {sorted(os.listdir(out))})")
        with open(path, "rb") as f:
            head = f.read(12)
        if not any(m in head for m in magic):
            fail(f"run.{video} does not start like a {video} file: {head!r}")
        print(f"{scenario}: run.{video}, {os.path.getsize(path)} bytes")


def skip(why):
    print("skipped: " + why)
    sys.exit(SKIPPED)


class Partition:
    """Three network namespaces this test creates and removes: W (the world) routes
    between A and B (the agents), 10.77.1.0/24 to A and 10.77.2.0/24 to B. Turning
    forwarding off in W cuts A from B while both still reach the world (whose link stands
    for physics, not radio). UDP only: shared memory ignores a namespace partition."""

    def __init__(self):
        tag = str(os.getpid() % 100000)
        self.ns = {side: f"sbc{tag}{side}" for side in "wab"}
        self.created = []

    def ip(self, *args):
        subprocess.run(["ip"] + list(args), check=True, capture_output=True, text=True)

    def up(self):
        w, a, b = self.ns["w"], self.ns["a"], self.ns["b"]
        for ns in (w, a, b):
            self.ip("netns", "add", ns)
            self.created.append(ns)
            self.ip("-n", ns, "link", "set", "lo", "up")
        for side, net in (("a", 1), ("b", 2)):
            inside, outside = f"sbc{side}0", f"sbcw{side}"
            ns = self.ns[side]
            self.ip("-n", w, "link", "add", outside, "type", "veth", "peer", "name", inside, "netns", ns)
            self.ip("-n", w, "addr", "add", f"10.77.{net}.1/24", "dev", outside)
            self.ip("-n", ns, "addr", "add", f"10.77.{net}.2/24", "dev", inside)
            self.ip("-n", w, "link", "set", outside, "up")
            self.ip("-n", ns, "link", "set", inside, "up")
            self.ip("-n", ns, "route", "add", "default", "via", f"10.77.{net}.1")
        self.forward(True)
        # A veth's carrier comes up about 1 s later; a participant started before that
        # never reaches the other side (seen here), so wait for it.
        links = [(w, "sbcwa"), (w, "sbcwb"), (a, "sbca0"), (b, "sbcb0")]
        deadline = time.monotonic() + 10
        while not all(self.operstate(ns, dev) == "up" for ns, dev in links):
            if time.monotonic() > deadline:
                raise RuntimeError("the namespaces' links did not come up in 10 s")
            time.sleep(0.05)

    def operstate(self, ns, dev):
        return subprocess.run(["ip", "netns", "exec", ns, "cat", f"/sys/class/net/{dev}/operstate"],
                              capture_output=True, text=True).stdout.strip()

    def forward(self, on):
        subprocess.run(["ip", "netns", "exec", self.ns["w"], "sysctl", "-qw", f"net.ipv4.ip_forward={1 if on else 0}"],
                       check=True)

    def down(self):
        for ns in self.created:
            subprocess.run(["ip", "netns", "del", ns], capture_output=True)


def partition_qos(path):
    """The shipped profiles with UDP on the namespaces' addresses instead of loopback."""
    with open(os.path.join(os.path.dirname(__file__), "..", "..", "deploy", "qos", "swarm_profiles.xml")) as f:
        xml = f.read()
    start, end = xml.index("<interfaceWhiteList>"), xml.index("</interfaceWhiteList>") + len("</interfaceWhiteList>")
    xml = xml[:start] + xml[end:]
    xml = xml.replace("<maxInitialPeersRange>120</maxInitialPeersRange>", "<maxInitialPeersRange>8</maxInitialPeersRange>")
    start, end = xml.index("<initialPeersList>"), xml.index("</initialPeersList>") + len("</initialPeersList>")
    peers = "".join(f"<locator><udpv4><address>10.77.{n}.{h}</address></udpv4></locator>" for n in (1, 2) for h in (1, 2))
    xml = xml[:start] + "<initialPeersList>" + peers + "</initialPeersList>" + xml[end:]
    with open(path, "w") as f:
        f.write(xml)


def log_time(line):
    """The local wall time of a spdlog line ("[2026-12-16 14:31:31.422] ...") as epoch seconds."""
    import datetime
    stamp = line[1:line.index("]")]
    return datetime.datetime.strptime(stamp, "%Y-%m-%d %H:%M:%S.%f").timestamp()


def partition_heals(r):
    """6 agents, 3 in namespace A and 3 in B, the world in W routing between them. The
    A-B link is cut for 10 s, restored, then cut for 60 s and restored. Each side keeps
    working (lockstep peer_timeout_ms 1500: an agent goes on without the deltas it does
    not get; the deltas go agent to agent, coverage_relay false, since the world's relay
    reaches both sides and would keep them in step); the world compares the agents' replica digests at every exchange. They must
    differ during each cut and agree again after each heal (lost deltas come from the
    writers' history, and every agent that missed a peer sends its full counters); the
    time from heal to agreement is printed. The world paces the run at 50 steps/s, so the
    200 m x 200 m field is far from covered (the replicas still change) during the cuts.
    Needs root and ip netns; skipped otherwise."""
    if os.geteuid() != 0:
        skip("the partition test needs root (it creates network namespaces)")
    for tool, package in (("ip", "iproute2"), ("sysctl", "procps")):
        if shutil.which(tool) is None:
            skip(f"{tool} is not installed (Debian package {package}; scripts/setup --test installs it)")
    if subprocess.run(["ip", "netns", "list"], capture_output=True).returncode != 0:
        skip("ip netns is not available")
    net = Partition()
    try:
        net.up()
    except subprocess.CalledProcessError as e:
        net.down()
        skip(f"cannot create network namespaces: {e.stderr}")
    except RuntimeError as e:
        # The namespaces exist but their links never came up: that is a failure.
        net.down()
        fail(str(e))
    domain = 70
    qos = os.path.join(r.tmp, "partition_qos.xml")
    partition_qos(qos)
    bin_dir = os.path.dirname(r.launch)
    mission = ["--scenario", r.scenario("small_5.pbtxt"), "--robots", "6", "--domain", str(domain), "--qos", qos,
               "--log-level", "info", "--set", "field { width: 200 height: 200 }",
               "--set", "termination { stop_on_full_coverage: false require_full_coverage: false max_steps: 10000000 }",
               "--set", "lockstep { peer_timeout_ms: 1500 coverage_relay: false }"]
    summary_path = os.path.join(r.tmp, "partition_summary.json")
    logs = {name: open(os.path.join(r.tmp, f"{name}.log"), "w+") for name in ["world"] + [f"agent{i}" for i in range(6)]}
    procs = []
    try:
        procs.append(subprocess.Popen(["ip", "netns", "exec", net.ns["w"], os.path.join(bin_dir, "swarm_world")] + mission +
                                      ["--summary-json", summary_path, "--step-period-ms", "20"],
                                      stdout=subprocess.DEVNULL, stderr=logs["world"]))
        for i in range(6):
            side = "a" if i < 3 else "b"
            procs.append(subprocess.Popen(["ip", "netns", "exec", net.ns[side], os.path.join(bin_dir, "swarm_agent"),
                                           "--id", str(i)] + mission, stdout=subprocess.DEVNULL, stderr=logs[f"agent{i}"]))
        time.sleep(5.0)  # discovery, and the swarm at work
        heals = []
        for cut_s in (10.0, 60.0):
            net.forward(False)
            cut_at = time.time()
            time.sleep(cut_s)
            net.forward(True)
            heals.append((cut_at, time.time()))
            time.sleep(8.0)
        procs[0].send_signal(signal.SIGINT)
        for p in procs:
            p.wait(timeout=30)
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait()
        net.down()
        subprocess.run(["fastdds", "shm", "clean"], capture_output=True)
    text = {}
    for name, f in logs.items():
        f.seek(0)
        text[name] = f.read()
        f.close()
    codes = [p.returncode for p in procs]
    if codes[0] != 130 or any(c != 0 for c in codes[1:]):
        fail(f"exit codes world {codes[0]} (130 expected: stopped), agents {codes[1:]}:\n{text['world'][-3000:]}")
    events = [(log_time(l), "differ" if "replicas differ" in l else "agree") for l in text["world"].splitlines()
              if "replicas differ" in l or "replicas agree again" in l]
    delays = []
    for cut_at, healed_at in heals:
        if not any(cut_at <= t <= healed_at and e == "differ" for t, e in events):
            fail(f"the replicas never differed during the cut at {cut_at:.1f}: {events}")
        agreed = [t for t, e in events if e == "agree" and t > healed_at]
        if not agreed:
            fail(f"the replicas did not agree again after the heal at {healed_at:.1f}:\n{text['world'][-3000:]}")
        delays.append(agreed[0] - healed_at)
    if events[-1][1] != "agree":
        fail(f"the replicas differ at the end: {events[-3:]}")
    resynced = sum(1 for i in range(6) if "is heard from again" in text[f"agent{i}"])
    with open(summary_path) as f:
        s = json.load(f)
    if s["replica_splits"] <= 0 or s["replica_checks"] <= s["replica_splits"]:
        fail(f"replica checks {s['replica_checks']}, splits {s['replica_splits']}")
    if r.json_out:
        with open(r.json_out, "w") as f:
            json.dump({"cuts_s": [10, 60], "converged_after_heal_s": delays, "replica_checks": s["replica_checks"],
                       "replica_splits": s["replica_splits"], "agents_resynced": resynced, "steps": s["steps"]}, f)
    print(f"ok: cut 10 s and 60 s; the replicas differed during each cut and agreed again "
          f"{delays[0]:.2f} s and {delays[1]:.2f} s after the heal; {s['replica_splits']} of {s['replica_checks']} "
          f"exchanges split; {resynced} agents sent their full counters; {s['steps']} steps, "
          f"{s['coverage_pct']:.1f} % covered")


def run_named(tests):
    """Runs the test named on the command line (NAME --bin-dir DIR --scenarios DIR
    [--json FILE]) among `tests` (functions taking a Runner)."""
    ap = argparse.ArgumentParser()
    ap.add_argument("test")
    ap.add_argument("--bin-dir", required=True)
    ap.add_argument("--scenarios", required=True)
    ap.add_argument("--json", help="write the test's numbers here (partition_heals)")
    ap.add_argument("--launch-set", action="append", default=[],
                    help="a --set every swarm_launch of the test gets, and swarm_hostile (the process.direct.* "
                         "variants in tests/CMakeLists.txt)")
    a = ap.parse_args()
    by_name = {f.__name__: f for f in tests}
    if a.test not in by_name:
        fail(f"unknown test {a.test}; known: {', '.join(by_name)}")
    runner = Runner(a.bin_dir, a.scenarios)
    runner.json_out = a.json
    for value in a.launch_set:
        runner.extra += ["--set", value]
    try:
        by_name[a.test](runner)
    finally:
        shutil.rmtree(runner.tmp, ignore_errors=True)


def dds_floor_counts_deliveries(r):
    """swarm_dds_floor (the bare DDS floor of scripts/bench speed) runs the lockstep's
    pattern and counts what its readers took: with 4 agents, 100 steps and an exchange
    every 5 steps, the world takes 4 x 100 commands, the 4 last ones, the agents' ready
    announcements and the 4 states of step 0; each agent
    its 101 frames (the last one ends the run) and 4 deltas (its own too) at each of the 20
    exchanges. With --relay each agent takes one bundle per exchange instead, and the world
    the 4 deltas. The counts are exact: every sample is reliable and none is written
    before the readers are matched."""
    domain = 176
    floor = os.path.join(os.path.dirname(r.launch), "swarm_dds_floor")
    n, steps, period = 4, 100, 5
    exchanges = steps // period
    for relay in (False, True):
        with tempfile.TemporaryDirectory() as tmp:
            common = ["--robots", str(n), "--steps", str(steps), "--exchange-period", str(period), "--domain",
                      str(domain), "--sensing-bytes", "100", "--coverage-bytes", "150", "--sample-timeout", "20",
                      "--discovery-timeout", "60"] + (["--relay"] if relay else [])
            agents = [subprocess.Popen([floor, "--role", "agent", "--id", str(i), "--stats-json",
                                        f"{tmp}/agent_{i}.json"] + common, stdout=subprocess.DEVNULL,
                                       stderr=subprocess.PIPE, text=True) for i in range(n)]
            try:
                world = subprocess.run([floor, "--role", "world", "--stats-json", f"{tmp}/world.json"] + common,
                                       capture_output=True, text=True, timeout=90)
                codes = [a.wait(timeout=30) for a in agents]
            finally:
                for a in agents:
                    if a.poll() is None:
                        a.kill()
                        a.wait()
            if world.returncode != 0 or any(codes):
                fail(f"swarm_dds_floor (relay {relay}): world exit {world.returncode}, agents {codes}\n"
                     f"{world.stderr[-1500:]}")
            out = json.loads(world.stdout.strip().splitlines()[-1])
            if out["steps"] != steps or not out["steps_per_s"] > 0:
                fail(f"swarm_dds_floor's world said {out}")
            with open(f"{tmp}/world.json") as f:
                stats = json.load(f)
            w = stats["samples_taken"]
            # The last commands answer the end frame; an agent repeats its ready word until
            # the first frame comes (every 500 ms), so the world counts how many it took.
            want = {"swarm/command": n * steps + n + int(stats["ready_announcements"]), "swarm/robot_state": n,
                    "swarm/coverage": n * exchanges if relay else 0}
            if not n <= stats["ready_announcements"]:
                fail(f"relay {relay}: {stats['ready_announcements']} ready announcements, at least {n} expected")
            if w != want:
                fail(f"relay {relay}: the world took {w}, {want} expected")
            for i in range(n):
                with open(f"{tmp}/agent_{i}.json") as f:
                    a = json.load(f)["samples_taken"]
                want = {f"swarm/sensing/{i}": steps + 1, "swarm/robot_state": n, "swarm/targets": 0,
                        "swarm/coverage": 0 if relay else n * exchanges,
                        "swarm/coverage_relay": exchanges if relay else 0}
                if a != want:
                    fail(f"relay {relay}: agent {i} took {a}, {want} expected")
    print(f"ok: swarm_dds_floor with {n} agents took the counts of the pattern, directly and through the relay")


def main():
    run_named((five_agents_full_coverage, same_seed_same_summary, multiprocess_equals_inproc,
               malformed_scenario, ctrl_c_cleans_up, crashed_agent_fails_the_run,
               timeout_fails_the_run, busy_domain_is_refused, trapping_8_agents,
               kill_during_trapping, obstacles_6_agents, kill_during_search,
               hostile_samples_are_rejected, stop_during_search,
               world_kill_and_resume, resume_refuses_bad_checkpoints,
               unscheduled_kill_is_taken_over, unscheduled_stop_is_declared_lost,
               stopped_until_the_end_is_no_failure, agent_restart_rejoins, static_discovery_equals_inproc,
               process_stats_of_a_failed_run,
               partition_heals, rejoin_by_hand, record_and_render, render_video, dds_floor_counts_deliveries))


if __name__ == "__main__":
    main()
