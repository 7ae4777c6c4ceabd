#!/usr/bin/python3
"""The report's HTML in a real browser: headless Chromium (Debian's `chromium`) opens report.html of
a shipped sweep (results/sweep_target, three factors: small multiples), and the test checks that
every figure loads (complete, with its pixel size), that the page logs no console error and throws
no exception, and that a screenshot shows what the page should: the title at the top, and each
figure drawn (coloured lines, not a blank or a broken-image box).

Usage: tests/scripts/test_report_browser.py [--chromium PATH] [--run DIR] [--screenshot FILE]
The browser is driven over the DevTools protocol on a pipe (--remote-debugging-pipe: fds 3 and 4,
NUL-separated JSON), so nothing but the standard library and matplotlib (to read the PNG) is needed.
Exit 0 pass, 1 fail.
"""
import argparse
import base64
import io
import json
import os
import subprocess
import sys
import tempfile

import matplotlib.image

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
VIEWPORT = (1400, 1000)
LOAD_TIMEOUT_S = 60


class Browser:
    """Headless Chromium and one page, over the DevTools pipe."""

    def __init__(self, chromium, profile):
        to_browser_r, self.to_browser = os.pipe()
        self.from_browser, from_browser_w = os.pipe()

        def wire():  # the child's fds 3 (commands) and 4 (replies); dup first so no pipe is clobbered
            commands, replies = os.dup(to_browser_r), os.dup(from_browser_w)
            os.dup2(commands, 3)
            os.dup2(replies, 4)

        self.process = subprocess.Popen(
            [chromium, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run", "--remote-debugging-pipe",
             f"--user-data-dir={profile}", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, preexec_fn=wire, pass_fds=(3, 4))
        os.close(to_browser_r)
        os.close(from_browser_w)
        self.buffer = b""
        self.next_id = 0
        self.events = []
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]

    def _read(self):
        while b"\0" not in self.buffer:
            chunk = os.read(self.from_browser, 1 << 20)
            if not chunk:
                raise RuntimeError("chromium closed its pipe")
            self.buffer += chunk
        message, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(message)

    def call(self, method, params=None, session=None):
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self.to_browser, json.dumps(message).encode() + b"\0")
        while True:
            reply = self._read()
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply["result"]
            self.events.append(reply)

    def page(self, method, params=None):
        return self.call(method, params, self.session)

    def wait_for(self, event):
        for e in self.events:
            if e.get("method") == event:
                return
        while True:
            e = self._read()
            self.events.append(e)
            if e.get("method") == event:
                return

    def close(self):
        try:
            self.call("Browser.close")
        except RuntimeError:
            pass
        self.process.wait(timeout=30)


def console_errors(events):
    out = []
    for e in events:
        method, params = e.get("method"), e.get("params", {})
        if method == "Runtime.exceptionThrown":
            out.append(params["exceptionDetails"].get("text", "exception"))
        elif method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            out.append(" ".join(str(a.get("value", a.get("description", ""))) for a in params.get("args", [])))
        elif method == "Log.entryAdded" and params["entry"]["level"] == "error":
            out.append(params["entry"]["text"])
    return out


def coloured_share(pixels):
    """Share of pixels that are clearly coloured (not white, grey or black): a figure's lines."""
    rgb = pixels[..., :3]
    spread = rgb.max(axis=2) - rgb.min(axis=2)
    return float((spread > 0.25).mean())


def dark_share(pixels):
    return float((pixels[..., :3].max(axis=2) < 0.35).mean())


def screenshot(browser, clip=None):
    params = {"format": "png", "captureBeyondViewport": clip is not None}
    if clip:
        params["clip"] = dict(clip, scale=1)
    data = base64.b64decode(browser.page("Page.captureScreenshot", params)["data"])
    return data, matplotlib.image.imread(io.BytesIO(data), format="png")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--chromium", default="/usr/bin/chromium")
    parser.add_argument("--run", default=os.path.join(ROOT, "results", "sweep_target"))
    parser.add_argument("--screenshot", help="where to keep the page's screenshot (PNG), to look at")
    args = parser.parse_args()
    failures = []
    with tempfile.TemporaryDirectory() as scratch:
        out = os.path.join(scratch, "report")
        subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "report.py"), args.run, "--html", "--out", out],
                       check=True, stdout=subprocess.DEVNULL)
        page = os.path.join(out, "report.html")
        with open(page) as f:
            text = f.read()
        if "http://" in text or "https://" in text or 'src="figures/' in text:
            failures.append("report.html refers to a file or the network: it must be self-contained")
        figures = len(os.listdir(os.path.join(out, "figures")))
        browser = Browser(args.chromium, os.path.join(scratch, "profile"))
        try:
            for domain in ("Page", "Runtime", "Log"):
                browser.page(f"{domain}.enable")
            browser.page("Emulation.setDeviceMetricsOverride",
                         {"width": VIEWPORT[0], "height": VIEWPORT[1], "deviceScaleFactor": 1, "mobile": False})
            browser.page("Page.navigate", {"url": "file://" + page})
            browser.wait_for("Page.loadEventFired")
            images = json.loads(browser.page("Runtime.evaluate", {
                "expression": "JSON.stringify([...document.images].map(i => {const r = i.getBoundingClientRect();"
                              " return {alt: i.alt, complete: i.complete, width: i.naturalWidth, height: i.naturalHeight,"
                              " x: r.left + scrollX, y: r.top + scrollY, w: r.width, h: r.height};}))",
                "returnByValue": True})["result"]["value"])
            if len(images) != figures or not images:
                failures.append(f"the page shows {len(images)} figure(s), the report drew {figures}")
            for i in images:
                if not (i["complete"] and i["width"] > 0 and i["height"] > 0):
                    failures.append(f"figure '{i['alt']}' did not load")
            errors = console_errors(browser.events)
            failures += [f"console: {e}" for e in errors]
            data, top = screenshot(browser)
            if top.shape[:2] != (VIEWPORT[1], VIEWPORT[0]):
                failures.append(f"screenshot {top.shape[1]}x{top.shape[0]}, expected {VIEWPORT[0]}x{VIEWPORT[1]}")
            if dark_share(top[:80]) < 0.002:
                failures.append("no title text at the top of the page")
            if args.screenshot:
                with open(args.screenshot, "wb") as f:
                    f.write(data)
            for i in images:
                if i["w"] < 100:
                    failures.append(f"figure '{i['alt']}' is drawn {i['w']:.0f} px wide")
                    continue
                _, shot = screenshot(browser, {"x": i["x"], "y": i["y"], "width": i["w"], "height": i["h"]})
                if coloured_share(shot) < 0.002:
                    failures.append(f"figure '{i['alt']}' shows no coloured lines ({coloured_share(shot):.4f})")
        finally:
            browser.close()
    for f in failures:
        print("FAIL:", f)
    print(f"report.browser: {len(images)} figure(s) checked, {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
