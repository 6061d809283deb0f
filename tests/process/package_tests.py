#!/usr/bin/env python3
"""The Debian packages (deploy/packaging.cmake): cpack makes swarm-bc-agent and
swarm-bc-world, with what each must hold; unpacked into a folder, their binaries run a
mission with the QoS profiles installed beside them (not the source tree's).
Usage: package_tests.py NAME --bin-dir DIR --scenarios DIR
"""
import glob
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from process_tests import check_clean, fail, run_named, shm_files, skip  # noqa: E402
from robot_computer_tests import run_arm64_beside_x86  # noqa: E402

AGENT_FILES = ["./usr/bin/swarm_agent", "./usr/bin/swarm_bridge_sim", "./usr/bin/swarm_estop",
               "./usr/share/swarm-bc/qos/swarm_profiles.xml", "./usr/share/swarm-bc/qos/discovery_server.xml",
               "./usr/lib/systemd/system/swarm-agent@.service", "./usr/share/swarm-bc/systemd/agent.env.example",
               "./usr/lib/swarm-bc/libswarm_bridge.a", "./usr/include/swarm-bc/deploy/bridge/robot_bridge.hpp",
               "./usr/include/swarm-bc/swarmPubSubTypes.h", "./usr/include/swarm-bc/idl/dds/writer_binding.hpp",
               "./usr/include/swarm-bc/idl/dds/discovery_repair.hpp", "./usr/lib/swarm-bc/libswarm_security.a"]
WORLD_FILES = ["./usr/bin/swarm_world", "./usr/bin/swarm_launch", "./usr/bin/swarm_observe", "./usr/bin/swarm_render",
               "./usr/bin/swarm_keystore",
               "./usr/share/swarm-bc/scenarios/small_5.pbtxt"]


def debian_packages_install_and_run(r):
    for tool in ("cpack", "dpkg-deb", "dpkg-shlibdeps"):
        if shutil.which(tool) is None:
            skip(f"{tool} is not installed (Debian packages cmake, dpkg-dev; scripts/setup --test installs them)")
    build = os.path.dirname(os.path.dirname(os.path.abspath(r.launch)))  # <build>/bin/swarm_launch
    out = os.path.join(r.tmp, "packages")
    p = subprocess.run(["cpack", "-G", "DEB", "-B", out], cwd=build, capture_output=True, text=True, timeout=240)
    if p.returncode != 0:
        fail(f"cpack failed:\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
    debs = {os.path.basename(d).split("_")[0]: d for d in glob.glob(os.path.join(out, "*.deb"))}
    if set(debs) != {"swarm-bc-agent", "swarm-bc-world"}:
        fail(f"packages made: {sorted(debs)}")
    root = os.path.join(r.tmp, "root")
    for name, wanted in (("swarm-bc-agent", AGENT_FILES), ("swarm-bc-world", WORLD_FILES)):
        listing = subprocess.run(["dpkg-deb", "-c", debs[name]], capture_output=True, text=True, check=True).stdout
        paths = {line.split()[-1] for line in listing.splitlines()}
        missing = [f for f in wanted if f not in paths]
        if missing:
            fail(f"{name} lacks {missing}")
        depends = subprocess.run(["dpkg-deb", "-f", debs[name], "Depends"], capture_output=True, text=True).stdout
        if "libfastrtps" not in depends:
            fail(f"{name}: Depends does not name Fast DDS: {depends}")
        subprocess.run(["dpkg-deb", "-x", debs[name], root], check=True)
    world_depends = subprocess.run(["dpkg-deb", "-f", debs["swarm-bc-world"], "Depends"], capture_output=True,
                                   text=True).stdout
    if "swarm-bc-agent" not in world_depends or "fastdds-tools" not in world_depends:
        fail(f"swarm-bc-world: Depends {world_depends}")
    # The unpacked launcher runs the unpacked world and agents, with the installed profiles.
    domain = 110
    shm = shm_files()
    launch = os.path.join(root, "usr", "bin", "swarm_launch")
    p = subprocess.run([launch, "-q", "--scenario", os.path.join(root, "usr/share/swarm-bc/scenarios/small_5.pbtxt"),
                        "--domain", str(domain), "--log-level", "info"], capture_output=True, text=True, timeout=120)
    if p.returncode != 0 or "steps_to_full_coverage" not in p.stdout:
        fail(f"the installed swarm_launch ended with {p.returncode}:\n{p.stderr[-3000:]}")
    installed_qos = os.path.join(root, "usr", "share", "swarm-bc", "qos", "swarm_profiles.xml")
    used = [line for line in p.stderr.splitlines() if "DDS profiles: " in line]
    if len(used) != 6 or any(installed_qos not in line for line in used):
        fail(f"the installed processes did not all use {installed_qos}:\n" + "\n".join(used))
    sizes = {n: os.path.getsize(d) // 1024 for n, d in debs.items()}
    print(f"ok: {sizes} KiB; the unpacked binaries ran a mission with the installed profiles")
    check_clean(domain, shm)


def arm64_agent_package_runs_under_qemu(r):
    """The agent package of the arm64 cross build (scripts/package --arch arm64): cpack in
    build-arm64 makes swarm-bc-agent for arm64 only, with the agent's files and Fast DDS in
    its Depends. Unpacked, its swarm_agent (an AArch64 binary) runs agents 2-4 of a mission
    under qemu-aarch64 beside x86 agents 0-1 and the x86 world, with the QoS profiles
    installed beside it, and the lockstep summary equals the in-process run."""
    arm64_build = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "build-arm64")
    if not os.path.exists(os.path.join(arm64_build, "bin", "swarm_agent")):
        skip("no arm64 build (scripts/build --arch arm64 makes build-arm64)")
    for tool in ("cpack", "dpkg-deb", "dpkg-shlibdeps", "qemu-aarch64", "readelf"):
        if shutil.which(tool) is None:
            skip(f"{tool} is not installed (Debian packages cmake, dpkg-dev, qemu-user, binutils; "
                 "scripts/setup --test installs them)")
    out = os.path.join(r.tmp, "packages_arm64")
    p = subprocess.run(["cpack", "-G", "DEB", "-B", out], cwd=arm64_build, capture_output=True, text=True, timeout=240)
    if p.returncode != 0:
        fail(f"cpack in build-arm64 failed:\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
    debs = glob.glob(os.path.join(out, "*.deb"))
    if len(debs) != 1 or not os.path.basename(debs[0]).startswith("swarm-bc-agent_") or \
            not debs[0].endswith("_arm64.deb"):
        fail(f"packages made: {[os.path.basename(d) for d in debs]} (swarm-bc-agent_*_arm64.deb alone expected)")
    deb = debs[0]
    fields = {f: subprocess.run(["dpkg-deb", "-f", deb, f], capture_output=True, text=True).stdout.strip()
              for f in ("Architecture", "Depends")}
    if fields["Architecture"] != "arm64" or "libfastrtps" not in fields["Depends"]:
        fail(f"{os.path.basename(deb)}: {fields}")
    listing = subprocess.run(["dpkg-deb", "-c", deb], capture_output=True, text=True, check=True).stdout
    missing = [f for f in AGENT_FILES if f not in {line.split()[-1] for line in listing.splitlines()}]
    if missing:
        fail(f"{os.path.basename(deb)} lacks {missing}")
    root = os.path.join(r.tmp, "root_arm64")
    subprocess.run(["dpkg-deb", "-x", deb, root], check=True)
    agent = os.path.join(root, "usr", "bin", "swarm_agent")
    header = subprocess.run(["readelf", "-h", agent], capture_output=True, text=True).stdout
    if "AArch64" not in header:
        fail(f"the packaged swarm_agent is not an AArch64 binary:\n{header}")
    # qemu-user 7.2 fails setsockopt(IP_MULTICAST_IF), which Fast DDS sets on every UDP
    # socket; the shim of the arm64 build (not packaged) ignores that failure.
    shim = os.path.abspath(os.path.join(arm64_build, "libqemu_setsockopt_shim.so"))
    if not os.path.exists(shim):
        skip(f"no {shim} (scripts/build --arch arm64 makes it)")
    domain = 111
    shm = shm_files()
    s, log = run_arm64_beside_x86(r, os.path.join(root, "usr", "bin"), shim, domain)
    installed_qos = os.path.join(root, "usr", "share", "swarm-bc", "qos", "swarm_profiles.xml")
    for robot in (2, 3, 4):
        # Both hosts are local (no host prefix in the log): each agent names its profiles.
        want = f"[agent{robot}] [info] DDS profiles: {installed_qos}"
        if not any(l.endswith(want) for l in log.splitlines()):
            fail(f"agent {robot} on pi did not use the packaged profiles {installed_qos}:\n{log[-3000:]}")
    print(f"ok: {os.path.basename(deb)} ({os.path.getsize(deb) // 1024} KiB): its agents 2-4 under qemu-aarch64 "
          f"ran {s['steps_to_full_coverage']} steps as in process, {s['steps_per_s']:.1f} steps/s")
    check_clean(domain, shm)


def main():
    run_named((debian_packages_install_and_run, arm64_agent_package_runs_under_qemu))


if __name__ == "__main__":
    main()
