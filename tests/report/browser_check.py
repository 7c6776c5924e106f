#!/usr/bin/env python3
"""Opens an HTML page in headless Chromium and checks it as a person's browser would show it.

    browser_check.py --chromium PATH --page FILE.html --screenshot OUT.png --expect ID[,ID...] [--expect-errors T,...]

Talks to Chromium over the DevTools protocol on a pipe (--remote-debugging-pipe: no port, no network), so it needs
nothing but Python's standard library. Fails (exit 1) on any uncaught exception, console error, log entry of level
error (a refused or failed load, a Content-Security-Policy violation) or failed network request; on a page that
does not set <body data-rendered="ok"> within the time limit; on an expected plot (an element id) that is missing,
has no series (data-series) or draws nothing; on an <img> that did not decode. Saves a full-page screenshot.
--expect-errors inverts the verdict, to show on a broken page that the check does catch what it claims to: it
passes only when the check fails with, for each text given, a problem that contains it.
Exit 77 (ctest's skip) when Chromium is absent, unless CI=true, where that is a failure.
"""
import argparse
import base64
import fcntl
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

SKIP = 77


class Browser:
    def __init__(self, chromium, width):
        self.profile = tempfile.mkdtemp(prefix="attslam-chromium-")
        # The child's ends are moved above 4 first, so that placing them at 3 and 4 cannot overwrite one another.
        to_child_r, self.to_child = os.pipe()
        self.from_child, from_child_w = os.pipe()
        to_child_r = self._above_four(to_child_r)
        from_child_w = self._above_four(from_child_w)

        def wire():  # in the child: the protocol's fds are 3 (commands in) and 4 (replies out)
            os.dup2(to_child_r, 3)
            os.dup2(from_child_w, 4)

        args = [chromium, "--headless=new", "--remote-debugging-pipe", "--no-sandbox", "--disable-gpu",
                "--no-first-run", "--no-default-browser-check", "--disable-extensions", "--disable-sync",
                "--disable-background-networking", "--disable-component-update", "--mute-audio",
                f"--user-data-dir={self.profile}", f"--window-size={width},900", "about:blank"]
        self.proc = subprocess.Popen(args, preexec_fn=wire, pass_fds=(3, 4, to_child_r, from_child_w),
                                     stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        os.close(to_child_r)
        os.close(from_child_w)
        self.buffer = b""
        self.next_id = 0
        self.events = []

    @staticmethod
    def _above_four(fd):
        moved = fcntl.fcntl(fd, fcntl.F_DUPFD, 10)
        os.close(fd)
        return moved

    def send(self, method, params=None, session=None):
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self.to_child, json.dumps(message).encode() + b"\0")
        return self.next_id

    def read_message(self, deadline):
        while b"\0" not in self.buffer:
            if time.time() > deadline:
                raise TimeoutError("no reply from Chromium in time")
            chunk = os.read(self.from_child, 1 << 20)
            if not chunk:
                raise RuntimeError("Chromium closed the DevTools pipe: " +
                                   self.proc.stderr.read().decode(errors="replace")[-2000:])
            self.buffer += chunk
        raw, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(raw)

    def call(self, method, params=None, session=None, timeout=30):
        wanted = self.send(method, params, session)
        deadline = time.time() + timeout
        while True:
            m = self.read_message(deadline)
            if m.get("id") == wanted:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})
            if "method" in m:
                self.events.append(m)

    def close(self):
        try:
            self.send("Browser.close")
            self.proc.wait(timeout=10)
        except Exception:
            self.proc.kill()
        shutil.rmtree(self.profile, ignore_errors=True)


def problems_in(events):
    found = []
    for e in events:
        m, p = e["method"], e.get("params", {})
        if m == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            found.append("uncaught exception: " + (d.get("exception", {}).get("description") or d.get("text", "?")))
        elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            found.append("console." + p["type"] + ": " + " ".join(str(a.get("value", a.get("description", "")))
                                                              for a in p.get("args", [])))
        elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
            entry = p["entry"]
            found.append(f"log error ({entry.get('source')}): {entry.get('text')} {entry.get('url', '')}".strip())
        elif m == "Network.loadingFailed":
            found.append(f"failed load: {p.get('errorText')} ({p.get('type')})")
    return found


DOM_PROBE = r"""JSON.stringify({
  rendered: document.body.getAttribute('data-rendered'),
  plots: Object.fromEntries([...document.querySelectorAll('[id]')].map(e => [e.id, {
    tag: e.tagName.toLowerCase(),
    series: Number(e.getAttribute('data-series') || 0),
    drawn: e.querySelectorAll('path, rect, line, circle, tr, img').length,
    visible: e.getBoundingClientRect().width > 0 && e.getBoundingClientRect().height > 0 }])),
  images: [...document.images].map(i => ({ alt: i.alt, ok: i.complete && i.naturalWidth > 0 })),
  height: Math.ceil(document.documentElement.scrollHeight),
})"""


def check(args):
    browser = Browser(args.chromium, args.width)
    failures = []
    try:
        target = browser.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = browser.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Runtime", "Log", "Network", "Page"):
            browser.call(domain + ".enable", session=session)
        url = "file://" + os.path.abspath(args.page)
        nav = browser.call("Page.navigate", {"url": url}, session=session)
        if nav.get("errorText"):
            failures.append(f"navigation to {url} failed: {nav['errorText']}")
        deadline = time.time() + args.timeout
        probe = None
        while time.time() < deadline:
            r = browser.call("Runtime.evaluate", {"expression": DOM_PROBE, "returnByValue": True}, session=session)
            probe = json.loads(r["result"]["value"]) if r.get("result", {}).get("type") == "string" else None
            if probe and probe["rendered"] == "ok":
                break
            time.sleep(0.2)
        if not probe or probe["rendered"] != "ok":
            failures.append(f"the page did not finish drawing in {args.timeout} s (no data-rendered=ok on <body>)")
        # Let late errors (an image decoding, a deferred load) arrive before judging.
        end = time.time() + 1.0
        while time.time() < end:
            browser.call("Runtime.evaluate", {"expression": "1"}, session=session)
            time.sleep(0.1)
        failures += problems_in(browser.events)
        if probe:
            for want in args.expect:
                p = probe["plots"].get(want)
                if p is None:
                    failures.append(f"expected element #{want} is not in the DOM")
                elif p["tag"] == "svg" and (p["series"] < 1 or p["drawn"] < 3):
                    failures.append(f"plot #{want} draws nothing (series {p['series']}, {p['drawn']} shapes)")
                elif p["drawn"] < 1:
                    failures.append(f"#{want} is empty")
                elif not p["visible"]:
                    failures.append(f"#{want} has no size on the page")
            for img in probe["images"]:
                if not img["ok"]:
                    failures.append(f"image '{img['alt']}' did not load or decode")
            height = min(max(900, probe["height"]), 16000)
            browser.call("Emulation.setDeviceMetricsOverride",
                         {"width": args.width, "height": height, "deviceScaleFactor": 1, "mobile": False},
                         session=session)
            shot = browser.call("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True},
                                session=session)
            with open(args.screenshot, "wb") as f:
                f.write(base64.b64decode(shot["data"]))
            print(f"browser_check: {len(probe['plots'])} elements with ids, {len(probe['images'])} images, "
                  f"page {args.width}x{height}, screenshot {args.screenshot}")
    finally:
        browser.close()
    return failures


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--chromium", default=shutil.which("chromium") or "chromium")
    ap.add_argument("--page", required=True)
    ap.add_argument("--screenshot", required=True)
    ap.add_argument("--expect", type=lambda s: [x for x in s.split(",") if x], default=[])
    ap.add_argument("--expect-errors", type=lambda s: [x for x in s.split(",") if x], default=None,
                    help="the check must fail, with a problem containing each of these texts")
    ap.add_argument("--width", type=int, default=1320)
    ap.add_argument("--timeout", type=float, default=30)
    args = ap.parse_args()
    if not (os.path.isfile(args.chromium) or shutil.which(args.chromium)):
        message = (f"browser_check: Chromium not found ('{args.chromium}'); "
                   "install it with toolchains/install-deps.sh --browser")
        if os.environ.get("CI") == "true":
            print(message + " (CI=true: a failure)", file=sys.stderr)
            return 1
        print("SKIPPED: " + message)
        return SKIP
    if not os.path.isfile(args.page):
        print(f"browser_check: no page at {args.page}", file=sys.stderr)
        return 1
    failures = check(args)
    for f in failures:
        print("browser_check: " + f, file=sys.stderr)
    if args.expect_errors is not None:
        missed = [want for want in args.expect_errors if not any(want in f for f in failures)]
        if not failures or missed:
            print("browser_check: the broken page should have failed with problems containing: " +
                  ", ".join(missed or args.expect_errors), file=sys.stderr)
            return 1
        print(f"browser_check: the broken page failed the check as it should ({len(failures)} problems)")
        return 0
    if failures:
        return 1
    print("browser_check: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
