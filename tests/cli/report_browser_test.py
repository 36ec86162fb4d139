#!/usr/bin/python3
"""Opens a `vild report` page in a real headless browser (Debian's chromium) over the DevTools protocol and checks
that it renders: every figure is an <svg> with data series whose drawn points have a non-empty layout box, the
page makes no request beyond its own file, and nothing is logged to the console as an error or warning. Saves a
screenshot as a test artifact.

Usage: report_browser_test.py REPORT.html SCREENSHOT.png MIN_FIGURES
Needs: chromium, python3-websocket (both installed by scripts/setup.sh).
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request

import websocket  # python3-websocket

CHECK_JS = r"""
(() => {
  const figures = [];
  for (const svg of document.querySelectorAll('svg.figure')) {
    const series = [];
    for (const g of svg.querySelectorAll('g.series')) {
      let points = 0, drawn = 0;
      for (const el of g.querySelectorAll('polyline.line, circle')) {
        const box = el.getBBox();
        if (el.tagName === 'polyline') {
          points += el.points.numberOfItems;
          if (box.width > 0 || box.height > 0) drawn += el.points.numberOfItems;
        } else {
          points += 1;
          if (box.width > 0 && box.height > 0) drawn += 1;
        }
      }
      series.push({label: g.dataset.label, declared: +g.dataset.points, points, drawn});
    }
    const r = svg.getBoundingClientRect();
    figures.push({id: svg.id, width: r.width, height: r.height, series});
  }
  return JSON.stringify({figures, tables: document.querySelectorAll('table').length,
                         title: document.title, scripts: document.scripts.length});
})()
"""


class Page:
    def __init__(self, ws_url):
        self.ws = websocket.create_connection(ws_url, timeout=30)
        self.next_id = 0
        self.events = []

    def call(self, method, **params):
        self.next_id += 1
        my_id = self.next_id
        self.ws.send(json.dumps({"id": my_id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == my_id:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            self.events.append(msg)

    def wait_for(self, method, timeout=30):
        deadline = time.time() + timeout
        for e in self.events:
            if e.get("method") == method:
                return e
        while time.time() < deadline:
            msg = json.loads(self.ws.recv())
            self.events.append(msg)
            if msg.get("method") == method:
                return msg
        raise TimeoutError(method)

    def drain(self, seconds):
        self.ws.settimeout(seconds)
        try:
            while True:
                self.events.append(json.loads(self.ws.recv()))
        except websocket.WebSocketTimeoutException:
            pass


def main():
    report, screenshot, min_figures = os.path.abspath(sys.argv[1]), sys.argv[2], int(sys.argv[3])
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if not browser:
        print("FAIL: chromium not found (scripts/setup.sh installs Debian's chromium)")
        return 1
    profile = tempfile.mkdtemp(prefix="vild_chromium_")
    proc = subprocess.Popen([browser, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
                             "--remote-debugging-port=0", f"--user-data-dir={profile}", "--window-size=1280,2000",
                             "about:blank"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        port = None
        deadline = time.time() + 60
        while port is None and time.time() < deadline:  # chromium writes its port here once it listens
            try:
                with open(os.path.join(profile, "DevToolsActivePort")) as f:
                    port = int(f.readline())
            except (OSError, ValueError):
                time.sleep(0.1)
        if port is None:
            print("FAIL: chromium did not open its DevTools port in 60 s")
            return 1
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list") as r:
            targets = [t for t in json.load(r) if t.get("type") == "page"]
        page = Page(targets[0]["webSocketDebuggerUrl"])
        for domain in ("Page", "Runtime", "Log", "Network"):
            page.call(f"{domain}.enable")
        page.call("Page.navigate", url="file://" + report)
        page.wait_for("Page.loadEventFired")
        page.drain(1.0)
        result = json.loads(page.call("Runtime.evaluate", expression=CHECK_JS, returnByValue=True)["result"]["value"])
        shot = page.call("Page.captureScreenshot", format="png", captureBeyondViewport=True)
        os.makedirs(os.path.dirname(os.path.abspath(screenshot)), exist_ok=True)
        import base64
        with open(screenshot, "wb") as f:
            f.write(base64.b64decode(shot["data"]))

        failures = []
        requests = [e["params"]["request"]["url"] for e in page.events if e.get("method") == "Network.requestWillBeSent"]
        foreign = [u for u in requests if not (u.startswith("file://" + report) or u.startswith("data:"))]
        if foreign:
            failures.append(f"the page requested other resources: {foreign}")
        for e in page.events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.exceptionThrown":
                failures.append(f"exception: {p['exceptionDetails'].get('text')}")
            if m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "warning", "assert"):
                failures.append(f"console {p['type']}: {[a.get('value') for a in p.get('args', [])]}")
            if m == "Log.entryAdded" and p["entry"].get("level") in ("error", "warning"):
                failures.append(f"log {p['entry']['level']}: {p['entry'].get('text')} ({p['entry'].get('url', '')})")
        figures = result["figures"]
        if len(figures) < min_figures:
            failures.append(f"{len(figures)} figures rendered, expected at least {min_figures}")
        if result["scripts"]:
            failures.append(f"{result['scripts']} <script> elements (the report has none)")
        if result["tables"] < 3:
            failures.append(f"{result['tables']} tables (expected Table 3, the demonstrators and the jobs)")
        for fig in figures:
            if fig["width"] < 100 or fig["height"] < 100:
                failures.append(f"figure {fig['id']} laid out at {fig['width']}x{fig['height']} px")
            if not fig["series"]:
                failures.append(f"figure {fig['id']} has no data series")
            for s in fig["series"]:
                if s["points"] != s["declared"] or s["drawn"] < 2:
                    failures.append(f"figure {fig['id']}, series {s['label']}: {s['drawn']} of {s['points']} points "
                                    f"drawn, {s['declared']} declared")
        print(f"{len(figures)} figures, {sum(len(f['series']) for f in figures)} series, "
              f"{sum(s['drawn'] for f in figures for s in f['series'])} points drawn, {result['tables']} tables, "
              f"{len(requests)} request(s); screenshot {screenshot}")
        for f in failures:
            print("FAIL:", f)
        return 1 if failures else 0
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
        shutil.rmtree(profile, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
