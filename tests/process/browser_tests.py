#!/usr/bin/env python3
"""The live view in a real browser: headless Chromium driven through ChromeDriver
(WebDriver over HTTP on loopback), opening the page of a running mission or of a replay.

Says skipped (exit 77) when Chromium or ChromeDriver is not installed (scripts/setup --test
installs them). Usage: browser_tests.py NAME --bin-dir DIR --scenarios DIR --artifacts DIR
"""
import argparse
import base64
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from process_tests import SKIPPED, check_clean, fail, shm_files, skip  # noqa: E402

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def http(method, url, body=None, timeout=30):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(url, data=data, method=method, headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(req, timeout=timeout) as res:
            return json.loads(res.read() or b"{}")
    except urllib.error.HTTPError as e:
        fail(f"{method} {url}: HTTP {e.code}: {e.read()[:500]!r}")


class Browser:
    """A headless Chromium session through ChromeDriver, with a fresh profile."""

    def __init__(self):
        if not (os.access(CHROMIUM, os.X_OK) and os.access(CHROMEDRIVER, os.X_OK)):
            skip(f"{CHROMIUM} or {CHROMEDRIVER} is not installed (scripts/setup --test installs chromium and "
                 "chromium-driver)")
        self.profile = tempfile.mkdtemp(prefix="swarm_chromium_")
        self.port = free_port()
        self.driver = subprocess.Popen([CHROMEDRIVER, f"--port={self.port}", "--allowed-ips=127.0.0.1"],
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.base = f"http://127.0.0.1:{self.port}"
        deadline = time.monotonic() + 20
        while True:
            try:
                urllib.request.urlopen(self.base + "/status", timeout=2)
                break
            except OSError:
                if time.monotonic() > deadline:
                    self.close()
                    fail("chromedriver did not answer in 20 s")
                time.sleep(0.1)
        args = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--no-first-run",
                "--disable-dev-shm-usage", f"--user-data-dir={self.profile}", "--window-size=1100,800"]
        caps = {"capabilities": {"alwaysMatch": {"browserName": "chrome",
                                                 "goog:chromeOptions": {"binary": CHROMIUM, "args": args}}}}
        self.session = http("POST", self.base + "/session", caps, timeout=60)["value"]["sessionId"]

    def call(self, method, path, body=None):
        return http(method, f"{self.base}/session/{self.session}{path}", body)["value"]

    def open(self, url):
        self.call("POST", "/url", {"url": url})

    def js(self, script):
        return self.call("POST", "/execute/sync", {"script": script, "args": []})

    def click(self, css):
        element = self.call("POST", "/element", {"using": "css selector", "value": css})
        key = next(iter(element))  # the W3C element reference key
        self.call("POST", f"/element/{element[key]}/click", {})

    def screenshot(self, path):
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "wb") as f:
            f.write(base64.b64decode(self.call("GET", "/screenshot")))

    def close(self):
        try:
            if getattr(self, "session", None):
                http("DELETE", f"{self.base}/session/{self.session}")
        finally:
            self.driver.terminate()
            try:
                self.driver.wait(10)
            except subprocess.TimeoutExpired:
                self.driver.kill()
            shutil.rmtree(self.profile, ignore_errors=True)


PAGE_STATE = """
const c = document.getElementById('field');
return {step: document.getElementById('step').textContent, drawn: Number(c.dataset.robotsDrawn),
        canvas_step: Number(c.dataset.step), updates: Number(c.dataset.updates || 0),
        finished: c.dataset.finished === '1',
        live: document.getElementById('live').textContent, events: document.getElementById('events').textContent,
        message: document.getElementById('message').textContent, mode: document.getElementById('mode').textContent,
        canvas_box: (() => { const r = c.getBoundingClientRect();
                             return [r.left, r.top, r.right, r.bottom, window.innerWidth, window.innerHeight]; })()};
"""

# The server batches frames into at most 20 updates a second (kTailPeriod of 50 ms in
# deploy/view/view_server.cpp);
# with a step every 30 ms there is always a frame to send, so a healthy page gets about 20.
UPDATES_PER_S_CAP = 20.0
UPDATES_PER_S_LOW = 15.0


def check_fits(state, what):
    """The whole canvas lies inside the window (1100 x 800 here), nothing cut off."""
    left, top, right, bottom, width, height = state["canvas_box"]
    if left < 0 or top < 0 or right > width or bottom > height:
        fail(f"{what}: the field ({left:.0f}, {top:.0f}) - ({right:.0f}, {bottom:.0f}) does not fit the window "
             f"{width} x {height}")


def wait_for(browser, what, predicate, timeout):
    deadline = time.monotonic() + timeout
    while True:
        state = browser.js(PAGE_STATE)
        if predicate(state):
            return state
        if time.monotonic() > deadline:
            fail(f"the page did not show {what} within {timeout} s; it shows {state}")
        time.sleep(0.1)


def read_url(proc, timeout=30):
    """The live view's address, from the 'live view: URL' line of `proc`'s stderr."""
    deadline = time.monotonic() + timeout
    line = ""
    while time.monotonic() < deadline:
        line = proc.stderr.readline()
        if "http://" in line:
            return line[line.index("http://"):].split()[0]
        if not line and proc.poll() is not None:
            break
    fail(f"no live view address printed (last line: {line!r})")


def interrupt(proc, name, seconds):
    """Ctrl-C for `proc` (if it runs), then waits; fails if it does not end in time."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    try:
        proc.wait(seconds)
    except subprocess.TimeoutExpired:
        proc.kill()
        fail(f"{name} did not end within {seconds} s of Ctrl-C")


def live_view_in_browser(a):
    """A mission of 6 agent processes with --view: the page draws the 6 robots and its step
    advances; the kill button kills agent 2 through the launcher, and the page then shows
    5 live robots and the failure. A screenshot is kept in the artifacts folder."""
    browser = Browser()  # skips before anything starts if Chromium is missing
    domain = 73
    shm_before = shm_files()
    cmd = [os.path.join(a.bin_dir, "swarm_launch"), "-q", "--scenario", os.path.join(a.scenarios, "paper_e1.pbtxt"),
           "--robots", "6", "--domain", str(domain), "--set", "field { width: 60 height: 60 }",
           "--view", "--view-port", "0", "--step-period-ms", "30", "--view-linger", "0", "--timeout", "100"]
    launch = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        url = read_url(launch)
        browser.open(url)
        first = wait_for(browser, "6 robots and a step past 0", lambda s: s["drawn"] == 6 and s["canvas_step"] > 0, 40)
        check_fits(first, "live view")
        t0 = time.monotonic()
        time.sleep(3.0)
        second = browser.js(PAGE_STATE)
        elapsed = time.monotonic() - t0
        if not (int(second["step"]) > int(first["step"]) and second["canvas_step"] > first["canvas_step"]):
            fail(f"the step shown did not advance: {first['step']} then {second['step']}")
        rate = (second["updates"] - first["updates"]) / elapsed
        # One update more than the cap allows can fall into the window's edges.
        if not UPDATES_PER_S_LOW <= rate <= UPDATES_PER_S_CAP + 1.0 / elapsed:
            fail(f"{rate:.1f} updates per second over {elapsed:.1f} s; expected {UPDATES_PER_S_LOW:.0f} to "
                 f"{UPDATES_PER_S_CAP:.0f} (the server's cap, with a frame always waiting)")
        browser.screenshot(os.path.join(a.artifacts, "live_view.png"))
        browser.click('#kill-robot option[value="2"]')
        browser.click("#kill")
        after = wait_for(browser, "robot 2 failed and 5 live robots",
                         lambda s: s["live"].startswith("5 /") and "robot 2 failed (lost)" in s["events"], 30)
        browser.screenshot(os.path.join(a.artifacts, "live_view_after_kill.png"))
        print(f"live view: {first['drawn']} robots drawn, step {first['step']} -> {second['step']} in {elapsed:.1f} s, "
              f"{rate:.1f} updates per second; after the kill at step {after['step']}: live {after['live']}; "
              f"page said: {after['message']!r}; screenshots in {a.artifacts}")
    finally:
        browser.close()
        interrupt(launch, "swarm_launch", 30)
    check_clean(domain, shm_before)


def replay_in_browser(a):
    """A recorded run served by swarm_render --replay: the page plays it to its end
    (the summary arrives, the step reaches the last one), and seeking back to the start
    shows step 0."""
    browser = Browser()
    tmp = tempfile.mkdtemp(prefix="swarm_replay_")
    record = os.path.join(tmp, "run.pb")
    summary = os.path.join(tmp, "summary.json")
    subprocess.run([os.path.join(a.bin_dir, "swarm_launch"), "-q", "--inproc", "--scenario",
                    os.path.join(a.scenarios, "small_5.pbtxt"), "--record", record, "--summary-json", summary],
                   check=True, stdout=subprocess.DEVNULL, timeout=60)
    with open(summary) as f:
        last = str(json.load(f)["steps"])
    serve = subprocess.Popen([os.path.join(a.bin_dir, "swarm_render"), record, "--replay", "--http", "0"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        browser.open(read_url(serve))
        wait_for(browser, "replay mode", lambda s: s["mode"] == "replay", 20)
        browser.click("#speed option[value='30']")
        end = wait_for(browser, "the run's last step", lambda s: s["drawn"] == 5 and s["step"] == last and s["finished"], 30)
        # Paused at the end of a finished run (the button offers "play"); seek to the start.
        wait_for(browser, "the play button", lambda s: browser.js("return document.getElementById('play').textContent")
                 == "play", 10)
        browser.js("const s = document.getElementById('seek'); s.value = '0'; s.dispatchEvent(new Event('input'));")
        start = wait_for(browser, "step 0 after seeking back", lambda s: s["step"] == "0", 10)
        browser.screenshot(os.path.join(a.artifacts, "replay.png"))
        print(f"replay: played to step {end['step']}, sought back to step {start['step']}")
    finally:
        browser.close()
        interrupt(serve, "swarm_render --replay", 10)
        shutil.rmtree(tmp, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("test")
    ap.add_argument("--bin-dir", required=True)
    ap.add_argument("--scenarios", required=True)
    ap.add_argument("--artifacts", required=True)
    a = ap.parse_args()
    tests = {f.__name__: f for f in (live_view_in_browser, replay_in_browser)}
    if a.test not in tests:
        fail(f"unknown test {a.test}; known: {', '.join(tests)}")
    tests[a.test](a)


if __name__ == "__main__":
    main()
