#!/usr/bin/env python3
"""Process tests across hosts: network namespaces this test creates (scripts/netns-hosts:
each a host with its own address on one bridge), reached by swarm_launch through the
manifest's command prefixes ("ip netns exec NS sh -c"), as it would reach robot computers
through ssh. Needs root and ip netns. Usage: hosts_tests.py NAME --bin-dir DIR --scenarios DIR
"""
import glob
import os
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from process_tests import (check_clean, check_same_summary, fail, require_in_log, run_named, shm_files,  # noqa: E402
                           skip)

NETNS_HOSTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "netns-hosts")


class Hosts:
    """N namespace hosts h0..h{N-1} at 10.<net>.0.1.. on one bridge; h0 runs the world."""

    def __init__(self, n, net):
        self.tag = f"sbh{os.getpid() % 10000}"
        self.n = n
        self.net = net

    def __enter__(self):
        if os.geteuid() != 0:
            skip("the hosts tests need root (they create network namespaces)")
        if subprocess.run(["ip", "netns", "list"], capture_output=True).returncode != 0:
            skip("ip netns is not available (Debian package iproute2; scripts/setup --test installs it)")
        p = subprocess.run([NETNS_HOSTS, "up", self.tag, str(self.n), str(self.net)], capture_output=True, text=True)
        if p.returncode != 0:
            subprocess.run([NETNS_HOSTS, "down", self.tag], capture_output=True)
            fail(f"cannot make the namespace hosts: {p.stderr}")
        return self

    def __exit__(self, *exc):
        subprocess.run([NETNS_HOSTS, "down", self.tag], capture_output=True)
        subprocess.run(["fastdds", "shm", "clean"], capture_output=True)

    def address(self, i):
        return f"10.{self.net}.0.{i + 1}"

    def manifest(self, path, placement, servers=(), discovery=None, prefix_of=None):
        """Writes a manifest: the world on h0, `placement` a list of (host index, "robots")."""
        lines = []
        for i in range(self.n):
            prefix = prefix_of(i) if prefix_of else f"ip netns exec {self.tag}h{i} sh -c"
            lines.append(f'host {{ name: "h{i}" address: "{self.address(i)}" command_prefix: "{prefix}" }}')
        lines.append('world: "h0"')
        for host, robots in placement:
            lines.append(f'agents {{ host: "h{host}" robots: "{robots}" }}')
        for s in servers:
            lines.append(f'discovery_server: "h{s}"')
        if discovery:
            lines.append(f"discovery: {discovery}")
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
        return path

    def cut(self, i):
        subprocess.run([NETNS_HOSTS, "cut", self.tag, str(i)], check=True)

    def heal(self, i):
        subprocess.run([NETNS_HOSTS, "heal", self.tag, str(i)], check=True)


def three_hosts_lockstep_equals_inproc(r):
    """9 robots, 3 on each of 3 hosts, the world on a fourth: with the lan profile and
    with the discovery-server profile (servers on two hosts), the summary equals the
    in-process run's, and each process's log says its profile."""
    domain = 101
    shm = shm_files()
    args = ["--scenario", r.scenario("small_5.pbtxt"), "--robots", "9", "--domain", str(domain),
            "--log-level", "info"]
    rc, log, inproc, _ = r.run(args + ["--inproc"])
    if rc != 0 or inproc is None:
        fail(f"in-process run: exit code {rc}\n{log}")
    with Hosts(4, 78) as hosts:
        manifest = hosts.manifest(os.path.join(r.tmp, "hosts.pbtxt"), [(1, "0-2"), (2, "3-5"), (3, "6-8")],
                                  servers=(0, 1))
        for profile in ("lan", "discovery-server"):
            rc, log, s, _ = r.run(args + ["--hosts", manifest, "--discovery", profile], timeout=90)
            if rc != 0 or s is None:
                fail(f"{profile}: exit code {rc}\n{log[-4000:]}")
            check_same_summary(s, inproc, f"{profile}: the summary differs from the in-process run")
            if not s.get("discovery", "").startswith(profile):
                fail(f"{profile}: the summary says discovery '{s.get('discovery')}'")
            for host in (1, 2, 3):
                want = f"[h{host}] swarm_agent {3 * (host - 1)}: "
                line = next((l for l in log.splitlines() if l.startswith(want) and "DDS discovery: " + profile in l), None)
                if line is None or hosts.address(host) not in line:
                    fail(f"{profile}: no log line '{want}... DDS discovery: {profile} (address {hosts.address(host)}'"
                         f"\n{log[-3000:]}")
            print(f"ok: {profile}: {s['steps_to_full_coverage']} steps as in process, {s['steps_per_s']:.0f} steps/s")
    check_clean(domain, shm)


def three_hosts_secure_lockstep_equals_inproc(r):
    """9 robots on 3 namespace hosts with --security auto and the lan profile: each host
    gets a copy of its own processes' enclaves only (robot 4's host holds no key of
    robot 0), every process runs with its host's copy, the summary equals the in-process
    run, and no copy is left on any host afterwards."""
    domain = 116
    shm = shm_files()
    before = set(glob.glob("/tmp/swarm_enclaves_*"))
    args = ["--scenario", r.scenario("small_5.pbtxt"), "--robots", "9", "--domain", str(domain)]
    rc, log, inproc, _ = r.run(args + ["--inproc"])
    if rc != 0 or inproc is None:
        fail(f"in-process run: exit code {rc}\n{log}")
    with Hosts(4, 84) as hosts:
        manifest = hosts.manifest(os.path.join(r.tmp, "hosts.pbtxt"), [(1, "0-2"), (2, "3-5"), (3, "6-8")])
        rc, log, s, _ = r.run(args + ["--hosts", manifest, "--discovery", "lan", "--security", "auto",
                                      "--log-level", "info"], timeout=120)
    if rc != 0 or s is None:
        fail(f"exit code {rc}\n{log[-4000:]}")
    check_same_summary(s, inproc, "the secure mission on 3 hosts differs from the in-process run")
    require_in_log(log, "host h0 got its own 1 enclaves (swarm_world ... swarm_world)",
                   "host h1 got its own 3 enclaves (swarm_agent_0 ... swarm_agent_2)",
                   "host h2 got its own 3 enclaves (swarm_agent_3 ... swarm_agent_5)",
                   "host h3 got its own 3 enclaves (swarm_agent_6 ... swarm_agent_8)")
    for host in (1, 2, 3):
        robot = 3 * (host - 1)
        want = f"[h{host}] swarm_agent {robot}: "
        line = next((l for l in log.splitlines() if l.startswith(want) and "DDS-Security on, enclave" in l), None)
        if line is None or f"_h{host}/enclaves/swarm_agent_{robot}" not in line:
            fail(f"no log line '{want}... DDS-Security on, enclave ..._h{host}/enclaves/swarm_agent_{robot}'"
                 f"\n{log[-3000:]}")
    left = set(glob.glob("/tmp/swarm_enclaves_*")) - before
    if left:
        fail(f"the hosts' enclave copies were left behind: {sorted(left)}")
    check_clean(domain, shm)
    print(f"ok: secure on 3 hosts, each with its own enclaves: {s['steps_to_full_coverage']} steps as in process, "
          f"{s['steps_per_s']:.0f} steps/s")


def three_hosts_wall_clock_full_coverage(r):
    """The wall-clock mission of wall_8 (8 robots at 20 Hz) on 3 hosts: full coverage,
    no collision."""
    domain = 102
    shm = shm_files()
    with Hosts(4, 79) as hosts:
        manifest = hosts.manifest(os.path.join(r.tmp, "hosts.pbtxt"), [(1, "0-2"), (2, "3-5"), (3, "6,7")])
        rc, log, s, _ = r.run(["--scenario", r.scenario("wall_8.pbtxt"), "--domain", str(domain), "--hosts", manifest],
                              timeout=90)
    if rc != 0 or s is None:
        fail(f"exit code {rc}\n{log[-4000:]}")
    if s["driver"] != "wall-dds" or not s["full_coverage"] or s["collisions"] != 0 or s["rejected_samples"] != 0:
        fail(f"driver {s['driver']}, coverage {s['coverage_pct']} %, {s['collisions']} collisions, "
             f"{s['rejected_samples']} rejected")
    print(f"ok: wall clock on 3 hosts: full coverage in {s['steps_to_full_coverage']} steps, no collision")
    check_clean(domain, shm)


def host_link_cut_is_taken_over_and_rejoins(r):
    """Host h3's link is cut for 10 s: the world declares its robots lost (their leases
    expire) and the others take over; after the heal its agents learn they were declared
    dead, the launcher starts them again on h3 with --rejoin, and they come back with a
    peer's snapshot. Full coverage, every replica digest equal at the exchanges after."""
    domain = 103
    shm = shm_files()
    with Hosts(4, 80) as hosts:
        manifest = hosts.manifest(os.path.join(r.tmp, "hosts.pbtxt"), [(1, "0-1"), (2, "2-3"), (3, "4-5")])
        args = ["--scenario", r.scenario("small_5.pbtxt"), "--robots", "6", "--domain", str(domain), "--hosts",
                manifest, "--set", "field { width: 80 height: 80 }", "--step-period-ms", "20", "--log-level", "info"]
        def cut_and_heal():
            time.sleep(4.0)
            hosts.cut(3)
            time.sleep(10.0)
            hosts.heal(3)
        t = threading.Thread(target=cut_and_heal)
        t.start()
        rc, log, s, _ = r.run(args, timeout=100)
        t.join()
    if rc != 0 or s is None:
        fail(f"exit code {rc}\n{log[-4000:]}")
    lost = sorted(f["robot"] for f in s["failures"] if f["kind"] == "lost")
    if lost != [4, 5] or sorted(int(k) for k in s["rejoins"]) != [4, 5]:
        fail(f"lost {lost}, rejoined {s['rejoins']} (robots 4 and 5 expected in both)\n{log[-3000:]}")
    if not s["full_coverage"] or s["collisions"] != 0:
        fail(f"coverage {s['coverage_pct']} %, {s['collisions']} collisions")
    for robot in (4, 5):
        if f"[h3] swarm_agent {robot}: " not in log or f"agent {robot}: restored the replica of robot" not in log:
            fail(f"robot {robot} was not started again on h3 with a snapshot\n{log[-3000:]}")
    # After the rejoin every live agent's coverage digest agrees at each exchange.
    back = max(s["rejoins"].values())
    if s["replica_splits"] != 0:
        splits = [line for line in log.splitlines() if "replicas differ" in line]
        fail(f"{s['replica_splits']} exchanges with differing replicas: {splits[-3:]}")
    print(f"ok: h3 cut 10 s: robots 4 and 5 lost at step {s['failures'][0]['step']}, taken over, back from step {back}; "
          f"full coverage in {s['steps_to_full_coverage']} steps, {s['replica_checks']} exchanges all agreed")
    check_clean(domain, shm)


def discovery_server_kill_is_survived(r):
    """One discovery server (on h0) is killed with -9 at step 40. The launcher starts it
    again from its backup; the run goes on, and agent 4, killed at step 60 and started
    again after the server's restart, still matches everyone (it rejoins)."""
    domain = 104
    shm = shm_files()
    with Hosts(3, 81) as hosts:
        manifest = hosts.manifest(os.path.join(r.tmp, "hosts.pbtxt"), [(1, "0-2"), (2, "3-5")], servers=(0,),
                                  discovery="DISCOVERY_SERVER")
        args = ["--scenario", r.scenario("small_5.pbtxt"), "--robots", "6", "--domain", str(domain), "--hosts",
                manifest, "--set", "field { width: 60 height: 60 }", "--step-period-ms", "20", "--log-level", "info",
                "--kill-discovery-server", "0@40", "--kill", "4@60", "--restart", "4@300"]
        rc, log, s, _ = r.run(args, timeout=100)
    if rc != 0 or s is None:
        fail(f"exit code {rc}\n{log[-4000:]}")
    if "killed discovery server 0 on h0" not in log or "starting it again from its backup" not in log:
        fail(f"the discovery server was not killed and started again\n{log[-3000:]}")
    if "4" not in s["rejoins"] or not s["full_coverage"]:
        fail(f"rejoins {s['rejoins']}, coverage {s['coverage_pct']} %\n{log[-3000:]}")
    print(f"ok: discovery server killed at step 40 and started from its backup; agent 4 restarted after it rejoined "
          f"at step {s['rejoins']['4']}; full coverage in {s['steps_to_full_coverage']} steps")
    check_clean(domain, shm)


class SshServers:
    """An sshd in each of `hosts`' namespaces 1..n-1, listening on its address only, with a
    host key, a client key and an ssh client configuration (ssh_config) made for the test."""

    def __init__(self, hosts, folder):
        self.hosts = hosts
        self.folder = folder
        self.servers = []
        self.logs = []

    def __enter__(self):
        sshd = "/usr/sbin/sshd"
        if not os.path.exists(sshd) or subprocess.run(["which", "ssh"], capture_output=True).returncode != 0:
            skip("the ssh hosts test needs sshd and ssh (Debian openssh-server, openssh-client; scripts/setup --test)")
        os.makedirs(self.folder, mode=0o700, exist_ok=True)
        # sshd's privilege separation folder (Debian's service makes it at start).
        os.makedirs("/run/sshd", mode=0o755, exist_ok=True)
        host_key = os.path.join(self.folder, "host_key")
        client_key = os.path.join(self.folder, "client_key")
        for key in (host_key, client_key):
            subprocess.run(["ssh-keygen", "-q", "-t", "ed25519", "-N", "", "-f", key], check=True)
        authorized = os.path.join(self.folder, "authorized_keys")
        with open(client_key + ".pub") as pub, open(authorized, "w") as out:
            out.write(pub.read())
        for i in range(1, self.hosts.n):
            config = os.path.join(self.folder, f"sshd_config_{i}")
            with open(config, "w") as f:
                f.write(f"ListenAddress {self.hosts.address(i)}\nHostKey {host_key}\n"
                        f"AuthorizedKeysFile {authorized}\nPidFile {self.folder}/sshd_{i}.pid\n"
                        "PermitRootLogin prohibit-password\nPasswordAuthentication no\n"
                        "KbdInteractiveAuthentication no\nUsePAM no\nStrictModes no\n")
            self.logs.append(open(os.path.join(self.folder, f"sshd_{i}.log"), "w"))
            self.servers.append(subprocess.Popen(
                ["ip", "netns", "exec", f"{self.hosts.tag}h{i}", sshd, "-D", "-e", "-f", config],
                stdout=subprocess.DEVNULL, stderr=self.logs[-1]))
        self.client_config = os.path.join(self.folder, "ssh_config")
        with open(self.client_config, "w") as f:
            f.write(f"Host *\n  User root\n  IdentityFile {client_key}\n  IdentitiesOnly yes\n"
                    f"  UserKnownHostsFile {self.folder}/known_hosts\n  StrictHostKeyChecking accept-new\n"
                    "  LogLevel ERROR\n")
        # Wait until every server answers (from the world's host, as the launcher will).
        deadline = time.monotonic() + 20
        for i in range(1, self.hosts.n):
            while subprocess.run(["ip", "netns", "exec", f"{self.hosts.tag}h0", "ssh", "-F", self.client_config,
                                  "-o", "BatchMode=yes", "-o", "ConnectTimeout=2", self.hosts.address(i), "true"],
                                 capture_output=True).returncode != 0:
                if time.monotonic() > deadline:
                    fail(f"sshd on h{i} does not answer:\n" + open(os.path.join(self.folder, f"sshd_{i}.log")).read())
                time.sleep(0.2)
        return self

    def __exit__(self, *exc):
        for server in self.servers:
            server.terminate()
        for server in self.servers:
            try:
                server.wait(timeout=5)
            except subprocess.TimeoutExpired:
                server.kill()
        for log in self.logs:
            log.close()


def ssh_hosts_lockstep_equals_inproc(r):
    """9 robots on 3 hosts reached through real ssh (an sshd in each namespace, the
    manifest's ssh and ssh_config), the launcher and the world on a fourth: the summary
    equals the in-process run's, and an agent killed on its host through ssh is taken
    over as on one host."""
    domain = 109
    shm = shm_files()
    args = ["--scenario", r.scenario("small_5.pbtxt"), "--robots", "9", "--domain", str(domain), "--log-level", "info"]
    rc, log, inproc, _ = r.run(args + ["--inproc"])
    if rc != 0 or inproc is None:
        fail(f"in-process run: exit code {rc}\n{log}")
    with Hosts(4, 83) as hosts, SshServers(hosts, os.path.join(r.tmp, "ssh")) as ssh:
        lines = [f'host {{ name: "h0" address: "{hosts.address(0)}" local: true }}']
        for i in (1, 2, 3):
            lines.append(f'host {{ name: "h{i}" address: "{hosts.address(i)}" ssh: "root@{hosts.address(i)}" '
                         f'ssh_config: "{ssh.client_config}" }}')
        lines += ['world: "h0"', 'agents { host: "h1" robots: "0-2" }', 'agents { host: "h2" robots: "3-5" }',
                  'agents { host: "h3" robots: "6-8" }']
        manifest = os.path.join(r.tmp, "ssh_hosts.pbtxt")
        with open(manifest, "w") as f:
            f.write("\n".join(lines) + "\n")
        in_h0 = ["ip", "netns", "exec", f"{hosts.tag}h0"]
        rc, log, s, _ = r.run(args + ["--hosts", manifest], timeout=90, prefix=in_h0)
        if rc != 0 or s is None:
            fail(f"exit code {rc}\n{log[-4000:]}")
        check_same_summary(s, inproc, "the summary differs from the in-process run")
        if not any(l.startswith("[h2] swarm_agent 4: ") for l in log.splitlines()):
            fail(f"no log line of h2's swarm_agent 4 through ssh:\n{log[-3000:]}")
        print(f"ok: through ssh: {s['steps_to_full_coverage']} steps as in process, {s['steps_per_s']:.0f} steps/s")
        kill = ["--kill", "4@20"]
        rc, log, s, _ = r.run(args + ["--hosts", manifest, "--step-period-ms", "20"] + kill, timeout=90, prefix=in_h0)
        if rc != 0 or s is None:
            fail(f"kill through ssh: exit code {rc}\n{log[-4000:]}")
        if "killed swarm_agent 4" not in log:
            fail(f"the launcher did not kill agent 4 on h2:\n{log[-3000:]}")
        rc, in_log, inproc_kill, _ = r.run(args + kill + ["--inproc"])
        if rc != 0 or inproc_kill is None:
            fail(f"in-process run with the kill: exit code {rc}\n{in_log}")
        check_same_summary(s, inproc_kill, "with robot 4 killed, the summary differs from the in-process run")
        print(f"ok: robot 4 killed on h2 through ssh at step 20 as in process: {s['failures']}, full coverage in "
              f"{s['steps_to_full_coverage']} steps")
    check_clean(domain, shm)


def unreachable_host_fails_fast(r):
    """A host whose prefix fails (as ssh does for a host that is down) and a host without
    the binaries: the launcher says which and what, starts nothing, and exits 4 at once."""
    domain = 105
    with Hosts(3, 82) as hosts:
        def prefix(i):
            if i == 2:
                return "ip netns exec no-such-namespace sh -c"
            return f"ip netns exec {hosts.tag}h{i} sh -c"
        manifest = hosts.manifest(os.path.join(r.tmp, "hosts.pbtxt"), [(1, "0-2"), (2, "3-4")], prefix_of=prefix)
        text = open(manifest).read().replace('name: "h1"', 'name: "h1" bin_dir: "/nonexistent/bin"')
        with open(manifest, "w") as f:
            f.write(text)
        started = time.monotonic()
        rc, log, s, seen = r.run(["--scenario", r.scenario("small_5.pbtxt"), "--domain", str(domain), "--hosts",
                                  manifest], watch_domain=domain)
        took = time.monotonic() - started
    if rc != 4 or s is not None or seen:
        fail(f"exit code {rc} (4 expected), summary {s is not None}, processes seen {seen}\n{log}")
    for want in ("not every host is ready, nothing was started", "host h2 cannot be reached",
                 "host h1 lacks /nonexistent/bin/swarm_agent"):
        if want not in log:
            fail(f"'{want}' not in the log:\n{log}")
    print(f"ok: refused in {took:.1f} s, nothing started:\n" + "\n".join(l for l in log.splitlines() if "host h" in l))


def main():
    run_named((three_hosts_lockstep_equals_inproc, three_hosts_secure_lockstep_equals_inproc,
               three_hosts_wall_clock_full_coverage,
               host_link_cut_is_taken_over_and_rejoins, discovery_server_kill_is_survived,
               unreachable_host_fails_fast, ssh_hosts_lockstep_equals_inproc))


if __name__ == "__main__":
    main()
