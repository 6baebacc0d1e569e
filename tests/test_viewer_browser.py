"""The HTML replay player in a real headless browser (Debian's chromium), driven over the DevTools protocol.

The browser is started with ``--remote-debugging-pipe`` (DevTools messages
as NUL-terminated JSON on file descriptors 3 and 4), so no websocket
library is needed.  Skipped when no chromium is installed.
"""

from __future__ import annotations

import base64
import hashlib
import json
import os
import queue
import shutil
import subprocess
import tempfile
import threading
import time

import pytest

from intertask.viz import record, write_html

CHROMIUM = next((p for p in (shutil.which("chromium"), shutil.which("chromium-browser"), "/usr/bin/chromium") if p and os.path.exists(p)), None)
# slow: a headless browser per module; .ci/run runs it in its second step (pytest -m slow)
pytestmark = [pytest.mark.slow, pytest.mark.skipif(CHROMIUM is None, reason="no chromium browser installed (apt-get install chromium)")]
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync", "--mute-audio", "--window-size=1000,900"]


class Browser:
    """A headless chromium with one page, spoken to over --remote-debugging-pipe."""

    def __init__(self):
        self.profile = tempfile.mkdtemp(prefix="intertask-chromium-")
        to_r, self._to_w = os.pipe()
        self._from_r, from_w = os.pipe()

        def wire():  # in the child: the browser reads commands on fd 3 and writes answers on fd 4
            a, b = os.dup(to_r), os.dup(from_w)
            os.dup2(a, 3)
            os.dup2(b, 4)

        self.proc = subprocess.Popen([CHROMIUM, *FLAGS, f"--user-data-dir={self.profile}", "--remote-debugging-pipe", "about:blank"], pass_fds=(3, 4), preexec_fn=wire, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_r)
        os.close(from_w)
        self._next_id = 0
        self._answers: dict[int, dict] = {}
        self._cond = threading.Condition()
        self.events: queue.Queue = queue.Queue()
        self.log: list[dict] = []
        threading.Thread(target=self._read, daemon=True).start()
        target = next(t for t in self.call("Target.getTargets")["targetInfos"] if t["type"] == "page")
        self.session = self.call("Target.attachToTarget", targetId=target["targetId"], flatten=True)["sessionId"]
        for domain in ("Runtime", "Log", "Page", "Network"):
            self.call(f"{domain}.enable", session=True)

    def _read(self):
        buf = b""
        while True:
            try:
                chunk = os.read(self._from_r, 1 << 16)
            except OSError:
                chunk = b""
            if not chunk:
                with self._cond:
                    self._answers[-1] = {"error": {"message": "the browser closed its pipe"}}
                    self._cond.notify_all()
                return
            buf += chunk
            while b"\0" in buf:
                raw, buf = buf.split(b"\0", 1)
                msg = json.loads(raw)
                if "id" in msg:
                    with self._cond:
                        self._answers[msg["id"]] = msg
                        self._cond.notify_all()
                else:
                    self.log.append(msg)
                    self.events.put(msg)

    def call(self, method, session=False, timeout=20.0, **params):
        self._next_id += 1
        i = self._next_id
        msg = {"id": i, "method": method, "params": params}
        if session:
            msg["sessionId"] = self.session
        os.write(self._to_w, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        with self._cond:
            while i not in self._answers:
                if -1 in self._answers:
                    raise RuntimeError(f"{method}: {self._answers[-1]['error']['message']}")
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError(f"no answer to {method} within {timeout} s")
                self._cond.wait(left)
            ans = self._answers.pop(i)
        if "error" in ans:
            raise RuntimeError(f"{method}: {ans['error']}")
        return ans.get("result", {})

    def js(self, expression):
        r = self.call("Runtime.evaluate", session=True, expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in r:
            raise RuntimeError(f"{expression}: {r['exceptionDetails']}")
        return r["result"].get("value")

    def wait_for(self, method, timeout=20.0):
        deadline = time.monotonic() + timeout
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError(f"no {method} event within {timeout} s")
            try:
                ev = self.events.get(timeout=left)
            except queue.Empty:
                continue
            if ev.get("method") == method:
                return ev

    def click(self, selector):
        """A real mouse click at the middle of the element (pressed and released)."""
        box = self.js(f"(() => {{ const e = document.querySelector({json.dumps(selector)}); e.scrollIntoView({{block: 'center'}}); const r = e.getBoundingClientRect(); return [r.x + r.width / 2, r.y + r.height / 2]; }})()")
        for kind in ("mousePressed", "mouseReleased"):
            self.call("Input.dispatchMouseEvent", session=True, type=kind, x=box[0], y=box[1], button="left", clickCount=1)

    def key(self, key, code):
        for kind in ("keyDown", "keyUp"):
            self.call("Input.dispatchKeyEvent", session=True, type=kind, key=key, code=code, windowsVirtualKeyCode={" ": 32, "ArrowRight": 39, "ArrowLeft": 37}[key])

    def errors(self):
        out = []
        for ev in self.log:
            m, p = ev.get("method"), ev.get("params", {})
            if m == "Runtime.exceptionThrown":
                out.append(p["exceptionDetails"].get("exception", {}).get("description") or p["exceptionDetails"].get("text"))
            elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert", "warning"):
                out.append(" ".join(str(a.get("value", a.get("description"))) for a in p.get("args", [])))
            elif m == "Log.entryAdded" and p["entry"]["level"] in ("error", "warning") and not p["entry"].get("url", "").startswith("chrome"):
                out.append(p["entry"]["text"])
        return out

    def requests(self):
        return [ev["params"]["request"]["url"] for ev in self.log if ev.get("method") == "Network.requestWillBeSent"]

    def close(self):
        try:
            os.write(self._to_w, json.dumps({"id": 10**6, "method": "Browser.close"}).encode() + b"\0")
            self.proc.wait(timeout=10)
        except (OSError, subprocess.TimeoutExpired):
            self.proc.kill()
            self.proc.wait()
        finally:
            for fd in (self._to_w, self._from_r):
                try:
                    os.close(fd)
                except OSError:
                    pass
            shutil.rmtree(self.profile, ignore_errors=True)


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    rep = record(3, 2, policy="hand", episodes=2, seed=7)
    path = write_html(rep, tmp_path_factory.mktemp("html") / "replay.html")
    b = Browser()
    try:
        b.call("Page.navigate", session=True, url=path.resolve().as_uri())
        b.wait_for("Page.loadEventFired")
        yield b, rep
    finally:
        b.close()


def _canvas_hash(b):
    data = b.js("document.getElementById('field').toDataURL('image/png')")
    return hashlib.sha1(base64.b64decode(data.split(",", 1)[1])).hexdigest()


def _shown_cycle(b):
    text = b.js("document.getElementById('cycle').textContent")
    assert text.startswith("cycle "), text
    return int(text.split()[1])


def test_page_loads_plays_and_draws_without_errors(page):
    b, rep = page
    assert b.js("typeof window.keepawayReplay") == "object"
    assert b.js("window.keepawayReplay.frames") == rep.n_frames
    f0, h0 = b.js("window.keepawayReplay.frame"), _canvas_hash(b)
    time.sleep(1.0)  # autoplay at 10 cycles per second
    f1, h1 = b.js("window.keepawayReplay.frame"), _canvas_hash(b)
    assert f1 > f0, "the player does not advance"
    assert h1 != h0, "the canvas did not change while playing"
    frame, text = b.js("[window.keepawayReplay.frame, document.getElementById('cycle').textContent]")  # one JS turn: consistent
    assert text == f"cycle {rep.cycle[frame]}"
    assert b.js("window.keepawayReplay.drawn") > f1 - f0
    # the canvas is really drawn: grass, the region's lines, players of both colours
    colours = b.js(
        "(() => { const c = document.getElementById('field'); const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;"
        " const s = new Set(); for (let i = 0; i < d.length; i += 4 * 7) s.add(d[i] + ',' + d[i + 1] + ',' + d[i + 2]); return Array.from(s); })()"
    )
    assert {"58,143,58", "242,193,46", "214,39,40"} <= set(colours)
    assert b.errors() == []
    others = [u for u in b.requests() if not (u.startswith("file://") or u.startswith("data:") or u == "about:blank")]
    assert others == [], f"the page fetched from the network: {others}"


def test_controls_change_the_shown_cycle(page):
    b, rep = page
    b.click("#play")  # pause (or play, if the replay already ran to its end)
    if b.js("window.keepawayReplay.playing") is not False:
        b.click("#play")
    assert b.js("window.keepawayReplay.playing") is False
    assert b.js("document.getElementById('play').textContent") == "Play"
    f = b.js("window.keepawayReplay.frame")
    time.sleep(0.4)
    assert b.js("window.keepawayReplay.frame") == f, "paused, the frame must not move"
    if f >= rep.n_frames - 1:
        b.js("window.keepawayReplay.show(10)")
        f = 10
    b.click("#next")
    assert b.js("window.keepawayReplay.frame") == f + 1
    assert _shown_cycle(b) == rep.cycle[f + 1]
    b.click("#prev")
    b.click("#prev")
    assert b.js("window.keepawayReplay.frame") == f - 1
    assert _shown_cycle(b) == rep.cycle[f - 1]
    b.key("ArrowRight", "ArrowRight")
    assert b.js("window.keepawayReplay.frame") == f
    # the seek slider: jump into the second episode
    target = int(rep.episode_start_frame[1]) + 5
    b.js(f"(() => {{ const s = document.getElementById('seek'); s.value = '{target}'; s.dispatchEvent(new Event('input')); }})()")
    assert _shown_cycle(b) == rep.cycle[target]
    assert b.js("document.getElementById('episode').textContent") == "episode 2/2"
    h = int(rep.holder[target])
    assert b.js("document.getElementById('holder').textContent").startswith(f"K{h + 1} holds" if h >= 0 else "ball free")
    # speed: 8x plays about eight times as many cycles per second as 1x
    rates = {}
    for speed in ("1", "8"):
        b.js(f"(() => {{ const s = document.getElementById('speed'); s.value = '{speed}'; s.dispatchEvent(new Event('change')); }})()")
        b.js("window.keepawayReplay.show(0)")
        b.click("#play")
        t0 = time.monotonic()
        time.sleep(1.0)
        n = b.js("window.keepawayReplay.frame")
        rates[speed] = n / (time.monotonic() - t0)
        b.key(" ", "Space")  # space pauses
        assert b.js("window.keepawayReplay.playing") is False
    assert b.js("window.keepawayReplay.speed") == 8
    assert 4 <= rates["1"] <= 16, rates
    assert rates["8"] > 3 * rates["1"], rates
    assert b.errors() == []


def _plays_and_draws(path, handle):
    b = Browser()
    try:
        b.call("Page.navigate", session=True, url=path.resolve().as_uri())
        b.wait_for("Page.loadEventFired")
        f0, h0 = b.js(f"window.{handle}.frame"), _canvas_hash(b)
        time.sleep(1.0)
        f1, h1 = b.js(f"window.{handle}.frame"), _canvas_hash(b)
        assert f1 > f0 and h1 != h0, "the player does not advance or draw"
        status = b.js("document.getElementById('status').textContent")
        b.click("#play")  # pause: the frame stays
        f2 = b.js(f"window.{handle}.frame")
        time.sleep(0.5)
        assert b.js(f"window.{handle}.frame") == f2 and b.js(f"window.{handle}.playing") is False
        assert b.errors() == []
        return status
    finally:
        b.close()


def test_the_hfo_page_plays_and_draws_without_errors(tmp_path):
    from intertask.viz.hfo import record_hfo, write_hfo_html

    rep = record_hfo("hand", phase=6, goalie="agent2d", observation="partial", episodes=1, seed=0)
    assert _plays_and_draws(write_hfo_html(rep, tmp_path / "hfo.html"), "hfoReplay").startswith("episode 1 (")


def test_the_msl_page_plays_and_draws_without_errors(tmp_path):
    from intertask.viz.msl import record_skill, write_skill_html

    rep = record_skill("dribble", "hand", episodes=1, seed=0)
    assert _plays_and_draws(write_skill_html(rep, tmp_path / "msl.html"), "mslReplay").startswith("frame ")
