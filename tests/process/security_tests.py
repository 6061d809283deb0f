#!/usr/bin/env python3
"""Process tests of DDS-Security (docs/security.md): a secure mission equals the
in-process run, the launcher makes and removes a keystore of its own, and refuses a bad
one before it starts anything. Bounded in time, one DDS domain each, nothing left behind.
Usage: security_tests.py NAME --bin-dir DIR --scenarios DIR
"""
import glob
import json
import os
import subprocess
import sys
import threading

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from process_tests import (check_clean, check_same_summary, comparable, fail, processes_on_domain,  # noqa: E402
                           require_in_log, run_in_background, run_named, shm_files)

KEYSTORE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "keystore")


def make_keystore(r, name, robots, domain, *extra):
    path = os.path.join(r.tmp, name)
    p = subprocess.run([KEYSTORE, "create", path, "--robots", str(robots), "--domains", str(domain), *extra],
                       capture_output=True, text=True, timeout=120)
    if p.returncode != 0:
        fail(f"scripts/keystore create failed: {p.stderr}")
    return path


def secure_mission_equals_inproc(r):
    """5 agents and the world, each with its own enclave (encrypted data): full
    coverage, the summary equal to the in-process run's, and every participant saying
    that it runs with its enclave."""
    domain = 112
    shm = shm_files()
    keystore = make_keystore(r, "keystore", 5, domain)
    args = ["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain), "--robots", "5", "--seed", "2"]
    rc, log, secure, seen = r.run(args + ["--security", keystore, "--log-level", "info"], watch_domain=domain)
    if rc != 0 or secure is None:
        fail(f"the secure mission failed: exit code {rc}\n{log[-3000:]}")
    rc2, log2, inproc, _ = r.run(args + ["--inproc"])
    if rc2 != 0 or inproc is None:
        fail(f"the in-process run failed: exit code {rc2}\n{log2[-3000:]}")
    check_same_summary(secure, inproc, "the secure mission and the in-process run differ")
    if not secure["full_coverage"] or secure["rejected_samples"] != 0:
        fail(f"coverage {secure['coverage_pct']} %, {secure['rejected_samples']} rejected samples")
    names = ["swarm_world"] + [f"swarm_agent_{i}" for i in range(5)]
    require_in_log(log, *[f"{n}: DDS-Security on, enclave {keystore}/enclaves/{n}" for n in names])
    if len([p for p, exe in seen.items() if exe == "swarm_agent"]) != 5:
        fail(f"expected 5 swarm_agent processes, saw {seen}")
    check_clean(domain, shm)
    print(f"ok: a secure mission of 5 agents equals the in-process run ({secure['steps']} steps)")


def auto_keystore_is_made_and_removed(r):
    """--security auto: the launcher makes a keystore for the mission's robots and
    domain, the run succeeds, and the keystore (its private keys with it) is gone after."""
    domain = 113
    shm = shm_files()
    before = set(glob.glob("/tmp/swarm_keystore_*"))
    rc, log, s, _ = r.run(["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain), "--robots", "3",
                           "--security", "auto"], watch_domain=domain)
    if rc != 0 or s is None or not s["full_coverage"]:
        fail(f"the mission with --security auto failed: exit code {rc}\n{log[-3000:]}")
    require_in_log(log, "(made for this mission)")
    left = set(glob.glob("/tmp/swarm_keystore_*")) - before
    if left:
        fail(f"the mission's keystore was left behind: {sorted(left)}")
    check_clean(domain, shm)
    print(f"ok: --security auto ran {s['steps']} steps and removed its keystore")


def bad_keystores_are_refused_before_the_start(r):
    """An expired certificate, a keystore of another domain, a missing enclave, a world
    whose grant lacks the relay topic, and --security with static endpoints or the discovery server: the launcher says what is
    wrong (naming the file) with exit code 2, and starts no process."""
    domain = 114
    keystore = make_keystore(r, "keystore", 3, domain)
    other_domain = make_keystore(r, "other_domain", 3, domain + 1)
    expired = make_keystore(r, "expired", 3, domain)
    p = subprocess.run([KEYSTORE, "enclave", expired, "swarm_agent_1", "--valid-from", "2020-01-01", "--days", "30"],
                       capture_output=True, text=True, timeout=60)
    if p.returncode != 0:
        fail(f"scripts/keystore enclave failed: {p.stderr}")
    # A world whose grant does not name the relay topic (an observer's: swarm/tick alone),
    # as in a keystore made before the world relayed the deltas.
    no_relay = make_keystore(r, "no_relay", 3, domain)
    p = subprocess.run([KEYSTORE, "enclave", no_relay, "swarm_world", "--permissions-of", "swarm_observe"],
                       capture_output=True, text=True, timeout=60)
    if p.returncode != 0:
        fail(f"scripts/keystore enclave failed: {p.stderr}")
    base = ["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain)]
    three = ["--robots", "3"]
    cases = [
        (three + ["--security", expired], f"{expired}/enclaves/swarm_agent_1/cert.pem: the certificate expired at 2020-01-31"),
        (three + ["--security", other_domain], f"{other_domain}/enclaves/swarm_world/governance.p7s: no domain rule covers "
                                       f"the mission's domain {domain}"),
        (["--robots", "4", "--security", keystore], "no enclave for participant 'swarm_agent_3'"),
        (three + ["--security", no_relay], f"{no_relay}/enclaves/swarm_world/permissions.p7s: the grant for "
                                           "'CN=swarm_world,O=swarm-bc' does not let it publish 'swarm/coverage_relay'"),
        (three + ["--security", keystore, "--static-discovery", "on"], "--security needs endpoint discovery"),
        (three + ["--security", keystore, "--discovery", "discovery-server"], "no secure discovery server"),
    ]
    for extra, message in cases:
        rc, log, s, seen = r.run(base + extra, watch_domain=domain)
        if rc != 2 or message not in log:
            fail(f"{' '.join(extra)}: exit code {rc}, expected 2 and '{message}' in:\n{log[-3000:]}")
        if seen or processes_on_domain(domain):
            fail(f"{' '.join(extra)}: processes were started: {seen}")
        print(f"ok: {' '.join(extra)}: refused, '{message}'")


def rogue(r, domain, *args):
    """Runs swarm_rogue against the mission on `domain`; returns what it printed."""
    cmd = [os.path.join(os.path.dirname(r.launch), "swarm_rogue"), "--scenario", r.scenario("small_5.pbtxt"),
           "--robots", "6", "--domain", str(domain), "--seconds", "6", *args]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    if p.returncode != 0:
        fail(f"swarm_rogue {' '.join(args)} failed: {p.stderr}")
    # Fast DDS writes its own errors to stdout too: the JSON is the last line.
    lines = [line for line in p.stdout.splitlines() if line.startswith("{")]
    if not lines:
        fail(f"swarm_rogue {' '.join(args)} printed no result: {p.stdout[-2000:]}")
    return json.loads(lines[-1])


def writers_matched(result):
    return sum(w.get("matched_readers", 0) for w in result.get("writers", {}).values())


def read_any(result):
    return sum(result.get("read", {}).values())


def rogues_are_refused(r):
    """While 6 agents search with their enclaves, five rogues try for 6 s each, all at
    once: without a certificate, with a foreign CA's, with an expired one (its own
    checks skipped, as an attacker would), with robot 3's valid one to write as robot 5,
    and as the valid observer writing robot 1's samples. None of their samples is
    accepted: the run equals the in-process one. Only robot 3's holder gets samples
    delivered at all, and each is refused and counted. The failed authentications are
    logged by the mission's participants."""
    domain = 115
    shm = shm_files()
    keystore = make_keystore(r, "keystore", 6, domain)
    foreign = make_keystore(r, "foreign", 6, domain)
    p = subprocess.run([KEYSTORE, "enclave", keystore, "expired_agent_3", "--valid-from", "2020-01-01", "--days", "30",
                        "--permissions-of", "swarm_agent_3"], capture_output=True, text=True, timeout=60)
    if p.returncode != 0:
        fail(f"scripts/keystore enclave failed: {p.stderr}")
    args = ["--scenario", r.scenario("small_5.pbtxt"), "--robots", "6", "--domain", str(domain), "--set",
            "termination { stop_on_full_coverage: false require_full_coverage: false max_steps: 20000 }",
            "--step-period-ms", "1"]  # at least 20 s on any machine: longer than the rogues
    worker, result = run_in_background(r, args + ["--security", keystore, "--log-level", "info"], domain, processes=7,
                                       start_s=60, timeout=150)
    tries = {
        "no certificate": [],
        "a foreign CA's certificate": ["--security", foreign, "--as", "swarm_agent_3"],
        "an expired certificate": ["--security", keystore, "--as", "expired_agent_3", "--unchecked"],
        "robot 3's certificate as robot 5": ["--security", keystore, "--as", "swarm_agent_3", "--speak-for", "5"],
        "the observer's certificate as robot 1": ["--security", keystore, "--as", "swarm_observe", "--speak-for", "1"],
    }
    outcomes = {}
    threads = [threading.Thread(target=lambda n=name, a=a: outcomes.update({n: rogue(r, domain, *a)}))
               for name, a in tries.items()]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    still_running = worker.is_alive()
    worker.join()
    if not still_running:
        fail("the mission ended before the rogues did: make it longer")
    rc, log, secure, _ = result["run"]
    if rc != 0 or secure is None:
        fail(f"the secure mission failed under the rogues: exit code {rc}\n{log[-3000:]}")
    for name in ("no certificate", "a foreign CA's certificate", "an expired certificate"):
        o = outcomes[name]
        if writers_matched(o) != 0 or read_any(o) != 0:
            fail(f"{name}: matched {writers_matched(o)} of the mission's readers and read {read_any(o)} samples: {o}")
    insider = outcomes["robot 3's certificate as robot 5"]
    if insider["participant"] != "created" or writers_matched(insider) == 0 or \
            sum(w.get("sent", 0) for w in insider["writers"].values()) == 0:
        fail(f"robot 3's holder did not get to write at all, so nothing was tried: {insider}")
    observer = outcomes["the observer's certificate as robot 1"]
    if any("refused" not in w for w in observer.get("writers", {}).values()):
        fail(f"the observer made a writer on an agent's topic: {observer}")
    if secure["rejected_samples"] == 0:
        fail("robot 3's samples as robot 5 were delivered but none was counted as rejected")
    require_in_log(log, "of partition 'swarm_agent_3' speaks for robot 5", "its authentication failed",
                   "refused participant 'swarm_rogue': it has no DDS-Security identity")
    rc2, log2, inproc, _ = r.run(args + ["--inproc"])
    if rc2 != 0 or inproc is None:
        fail(f"the in-process run failed: exit code {rc2}\n{log2[-3000:]}")
    a = {k: v for k, v in secure.items() if k not in ("rejected_samples",)}
    b = {k: v for k, v in inproc.items() if k != "rejected_samples"}
    equal = comparable(a) == comparable(b)
    if r.json_out:
        with open(r.json_out, "w") as f:
            json.dump({"rogues": {name: outcomes[name] for name in tries}, "rejected_samples": secure["rejected_samples"],
                       "equals_inproc": equal}, f, indent=1)
    check_same_summary(a, b, "the secure mission under rogues and the in-process run differ")
    check_clean(domain, shm)
    for name, o in outcomes.items():
        writers = o.get("writers", {})
        made = [t for t, w in writers.items() if "refused" not in w]
        print(f"ok: {name}: participant {o['participant'][:60]}; writers made on {len(made)} of {len(writers)} "
              f"topics, matched {writers_matched(o)} readers, sent {sum(w.get('sent', 0) for w in writers.values())}, "
              f"read {read_any(o)} samples; accepted 0")
    print(f"ok: the mission rejected {secure['rejected_samples']} deliveries and equals the in-process run")


def main():
    run_named((secure_mission_equals_inproc, auto_keystore_is_made_and_removed,
               bad_keystores_are_refused_before_the_start, rogues_are_refused))


if __name__ == "__main__":
    main()
