"""Self-contained HTML pages that play replays in a browser: Keepaway's, and a small canvas player.

The small player (:func:`canvas_player_page`: a canvas, play/pause, a seek
bar) serves the MSL skill and HFO replays, each with its own drawing code.
The rest of this docstring is the Keepaway page.

The page needs no network: the replay is embedded as JSON and the player is
inline JavaScript and CSS drawing on a ``<canvas>``.  It shows the region,
keepers (gold, numbered) and takers (red, numbered) with their body
directions, the ball and its recent path, and a white ring on the keeper
that holds the ball; a status line gives the cycle, the time into the
episode, the episode and the holder's decision.  Controls: play/pause,
step back/forward, a seek slider and a speed menu (0.25x to 8x real time,
where 1x is 10 cycles per second).  Keys: space = play/pause, left/right =
step, Home/End = first/last frame.

For scripts and tests the page exposes ``window.keepawayReplay`` with
``frame``, ``frames``, ``playing``, ``speed``, ``cycle()``, ``show(i)``,
``play()``, ``pause()`` and ``drawn`` (frames drawn so far).
"""

from __future__ import annotations

import html as _html
import json
import re
from pathlib import Path

from intertask.viz.draw import BALL_COLOR, GRASS, GRASS_OUT, KEEPER_COLOR, LINE, TAKER_COLOR, default_title

_TEMPLATE = r"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>@@TITLE@@</title>
<style>
  :root { color-scheme: dark; }
  body { margin: 0; background: #1d2a1d; color: #eef2ee; font: 14px/1.4 system-ui, sans-serif; }
  main { max-width: 900px; margin: 0 auto; padding: 12px; }
  h1 { font-size: 17px; font-weight: 600; margin: 4px 0 10px; }
  #field { width: 100%; height: auto; display: block; border-radius: 6px; background: @@GRASS_OUT@@; }
  #controls { display: flex; flex-wrap: wrap; gap: 8px; align-items: center; margin: 10px 0 6px; }
  button, select { font: inherit; background: #2f4a2f; color: #eef2ee; border: 1px solid #5f7f5f; border-radius: 5px; padding: 4px 10px; cursor: pointer; }
  button:hover, select:hover { background: #3d5d3d; }
  #seek { flex: 1 1 200px; accent-color: @@KEEPER@@; }
  #status { font-family: ui-monospace, monospace; white-space: pre; }
  .legend span { display: inline-block; margin-right: 14px; }
  .dot { display: inline-block; width: 11px; height: 11px; border-radius: 50%; vertical-align: -1px; margin-right: 4px; border: 1px solid #202020; }
</style>
</head>
<body>
<main>
<h1 id="title">@@TITLE@@</h1>
<canvas id="field" width="800" height="600" aria-label="Keepaway field"></canvas>
<div id="controls">
  <button id="play" type="button" title="play / pause (space)">Pause</button>
  <button id="prev" type="button" title="previous cycle (left arrow)">&#9664; step</button>
  <button id="next" type="button" title="next cycle (right arrow)">step &#9654;</button>
  <input id="seek" type="range" min="0" max="0" value="0" step="1" aria-label="frame">
  <label>speed <select id="speed">
    <option value="0.25">0.25&times;</option><option value="0.5">0.5&times;</option>
    <option value="1" selected>1&times;</option><option value="2">2&times;</option>
    <option value="4">4&times;</option><option value="8">8&times;</option>
  </select></label>
</div>
<div id="status"><span id="cycle">cycle 0</span>  <span id="clock"></span>  <span id="episode"></span>  <span id="holder"></span></div>
<p class="legend"><span><i class="dot" style="background:@@KEEPER@@"></i>keepers (left team)</span><span><i class="dot" style="background:@@TAKER@@"></i>takers (right team)</span><span><i class="dot" style="background:transparent;border:2px solid #fff"></i>keeper holding the ball</span><span id="summary"></span></p>
</main>
<script id="replay-data" type="application/json">@@DATA@@</script>
<script>
(function () {
  "use strict";
  var R = JSON.parse(document.getElementById("replay-data").textContent);
  var N = R.keepers, M = R.takers, P = N + M, T = R.frames;
  var canvas = document.getElementById("field"), ctx = canvas.getContext("2d");
  var el = function (id) { return document.getElementById(id); };
  var playBtn = el("play"), seek = el("seek"), speedSel = el("speed");
  var margin = 3.0, hl = R.length / 2, hw = R.width / 2;
  var x0 = -hl - margin, y0 = -hw - margin, vw = R.length + 2 * margin, vh = R.width + 2 * margin;
  canvas.height = Math.round(canvas.width * vh / vw);
  var scale = canvas.width / vw;
  var sx = function (x) { return (x - x0) * scale; }, sy = function (y) { return (y - y0) * scale; };
  var state = { frame: 0, playing: @@AUTOPLAY@@, speed: 1, drawn: 0, acc: 0, last: null };
  seek.max = String(T - 1);
  el("summary").textContent = R.episodes.length + " episode(s): " + R.episodes.map(function (e) { return (e.duration / 10).toFixed(1) + " s (" + e.ended + ")"; }).join(", ");

  function episodeOf(i) { return R.episodes[R.episode[i]]; }

  function draw(i) {
    ctx.fillStyle = "@@GRASS_OUT@@"; ctx.fillRect(0, 0, canvas.width, canvas.height);
    ctx.fillStyle = "@@GRASS@@"; ctx.fillRect(sx(-hl), sy(-hw), R.length * scale, R.width * scale);
    ctx.strokeStyle = "@@LINE@@"; ctx.lineWidth = 2; ctx.strokeRect(sx(-hl), sy(-hw), R.length * scale, R.width * scale);
    var ep = episodeOf(i), start = ep.start;
    // the ball's path over the last 15 cycles
    ctx.strokeStyle = "rgba(255,255,255,0.45)"; ctx.lineWidth = 1.5; ctx.beginPath();
    for (var t = Math.max(start, i - 15); t <= i; t++) {
      var bx = sx(R.ball[2 * t]), by = sy(R.ball[2 * t + 1]);
      if (t === Math.max(start, i - 15)) ctx.moveTo(bx, by); else ctx.lineTo(bx, by);
    }
    ctx.stroke();
    var h = R.holder[i], rad = Math.max(6, 0.7 * scale);
    for (var p = 0; p < P; p++) {
      var k = 2 * (i * P + p), x = sx(R.pos[k]), y = sy(R.pos[k + 1]);
      var a = R.body[i * P + p] * Math.PI / 180, keeper = p < N;
      if (keeper && p === h) {
        ctx.beginPath(); ctx.arc(x, y, rad * 1.6, 0, 2 * Math.PI);
        ctx.strokeStyle = "#ffffff"; ctx.lineWidth = 3; ctx.stroke();
      }
      ctx.beginPath(); ctx.arc(x, y, rad, 0, 2 * Math.PI);
      ctx.fillStyle = keeper ? "@@KEEPER@@" : "@@TAKER@@"; ctx.fill();
      ctx.strokeStyle = "#202020"; ctx.lineWidth = 1; ctx.stroke();
      ctx.beginPath(); ctx.moveTo(x + 0.35 * rad * Math.cos(a), y + 0.35 * rad * Math.sin(a));
      ctx.lineTo(x + 1.7 * rad * Math.cos(a), y + 1.7 * rad * Math.sin(a));
      ctx.strokeStyle = "#202020"; ctx.lineWidth = 2; ctx.stroke();
      ctx.fillStyle = keeper ? "#202020" : "#ffffff";
      ctx.font = "bold " + Math.round(rad * 1.1) + "px sans-serif"; ctx.textAlign = "center"; ctx.textBaseline = "middle";
      ctx.fillText(String(keeper ? p + 1 : p - N + 1), x, y);
    }
    ctx.beginPath(); ctx.arc(sx(R.ball[2 * i]), sy(R.ball[2 * i + 1]), Math.max(3.5, 0.35 * scale), 0, 2 * Math.PI);
    ctx.fillStyle = "@@BALL@@"; ctx.fill(); ctx.strokeStyle = "#000000"; ctx.lineWidth = 1; ctx.stroke();
    ctx.fillStyle = "rgba(255,255,255,0.85)"; ctx.font = "13px ui-monospace, monospace"; ctx.textAlign = "left"; ctx.textBaseline = "top";
    ctx.fillText("cycle " + R.cycle[i], 8, 6);
    state.drawn += 1;
  }

  function show(i) {
    i = Math.max(0, Math.min(T - 1, Math.round(i)));
    state.frame = i;
    draw(i);
    var ep = episodeOf(i), h = R.holder[i], a = R.action[i];
    el("cycle").textContent = "cycle " + R.cycle[i];
    el("clock").textContent = "t " + ((i - ep.start) / 10).toFixed(1) + " s";
    el("episode").textContent = "episode " + (R.episode[i] + 1) + "/" + R.episodes.length;
    el("holder").textContent = (h >= 0 ? "K" + (h + 1) + " holds" : "ball free") + (a >= 0 ? ": " + R.action_names[a] : "");
    seek.value = String(i);
    canvas.dataset.frame = String(i);
  }

  function setPlaying(on) {
    if (on && state.frame >= T - 1) show(0);
    state.playing = on; state.last = null; state.acc = 0;
    playBtn.textContent = on ? "Pause" : "Play";
  }

  function tick(now) {
    if (state.playing) {
      if (state.last !== null) {
        state.acc += (now - state.last) / 1000 * 10 * state.speed;
        var n = Math.floor(state.acc);
        if (n > 0) {
          state.acc -= n;
          if (state.frame + n >= T - 1) { show(T - 1); setPlaying(false); } else show(state.frame + n);
        }
      }
      state.last = now;
    }
    window.requestAnimationFrame(tick);
  }

  playBtn.addEventListener("click", function () { setPlaying(!state.playing); });
  el("prev").addEventListener("click", function () { setPlaying(false); show(state.frame - 1); });
  el("next").addEventListener("click", function () { setPlaying(false); show(state.frame + 1); });
  seek.addEventListener("input", function () { show(Number(seek.value)); });
  speedSel.addEventListener("change", function () { state.speed = Number(speedSel.value); state.acc = 0; });
  document.addEventListener("keydown", function (ev) {
    if (ev.target === speedSel) return;
    if (ev.key === " ") { ev.preventDefault(); setPlaying(!state.playing); }
    else if (ev.key === "ArrowRight") { setPlaying(false); show(state.frame + 1); }
    else if (ev.key === "ArrowLeft") { setPlaying(false); show(state.frame - 1); }
    else if (ev.key === "Home") { show(0); }
    else if (ev.key === "End") { show(T - 1); }
  });

  window.keepawayReplay = {
    get frame() { return state.frame; },
    get frames() { return T; },
    get playing() { return state.playing; },
    get speed() { return state.speed; },
    get drawn() { return state.drawn; },
    cycle: function () { return R.cycle[state.frame]; },
    show: function (i) { setPlaying(false); show(i); },
    play: function () { setPlaying(true); },
    pause: function () { setPlaying(false); }
  };
  setPlaying(state.playing);
  show(0);
  window.requestAnimationFrame(tick);
})();
</script>
</body>
</html>
"""


def html_page(replay, title: str | None = None, autoplay: bool = True) -> str:
    """The player page as a string (see the module docstring)."""
    if replay.n_frames == 0:
        raise ValueError("the replay has no frames")
    title = default_title(replay) if title is None else title
    data = _script_json(replay.to_json_dict())
    subs = {
        "@@TITLE@@": _html.escape(title),
        "@@AUTOPLAY@@": "true" if autoplay else "false",
        "@@GRASS_OUT@@": GRASS_OUT,
        "@@GRASS@@": GRASS,
        "@@LINE@@": LINE,
        "@@KEEPER@@": KEEPER_COLOR,
        "@@TAKER@@": TAKER_COLOR,
        "@@BALL@@": BALL_COLOR,
    }
    return _fill(_TEMPLATE, {**subs, "@@DATA@@": data})


def _script_json(obj) -> str:
    """``obj`` as compact JSON to embed in a ``<script>``: nothing in it can close the script."""
    return json.dumps(obj, separators=(",", ":")).replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def _fill(template: str, subs: dict[str, str]) -> str:
    """Every ``@@KEY@@`` of ``template`` replaced in one pass, so that nothing substituted (a title,
    the data) is scanned again for placeholders."""
    return re.sub(r"@@[A-Z_]+@@", lambda m: subs.get(m.group(0), m.group(0)), template)


def write_html(replay, path, title: str | None = None, autoplay: bool = True) -> Path:
    """Write the self-contained player page for ``replay`` to ``path``."""
    path = Path(path)
    path.write_text(html_page(replay, title, autoplay), encoding="utf-8")
    return path


# --------------------------------------------------------------------------- the small canvas player

# The MSL skill and HFO replays share this page: a canvas, play/pause and a
# seek bar.  Each brings its own drawing code, which defines ``n`` (the number
# of frames) and ``draw(i)`` and may use ``R`` (the data), ``cv``, ``g`` (the
# canvas and its context) and ``status`` (the status line).
_CANVAS_PAGE = r"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>@@TITLE@@</title>
<style>
 body { margin: 0; background: #1d2a1d; color: #eef2ee; font: 14px/1.4 system-ui, sans-serif; }
 main { max-width: @@MAX_WIDTH@@px; margin: 0 auto; padding: 12px; }
 canvas { width: 100%; height: auto; background: @@GROUND@@; border-radius: 6px; }
 button, input { font: inherit; }
</style></head>
<body><main>
<h1 style="font-size:15px">@@TITLE@@</h1>
<canvas id="field" width="@@WIDTH@@" height="@@HEIGHT@@"></canvas>
<div><button id="play">pause</button> <input id="seek" type="range" min="0" value="0" style="width:60%"> <span id="status"></span></div>
</main>
<script>
const R = @@DATA@@;
const cv = document.getElementById("field"), g = cv.getContext("2d");
const seek = document.getElementById("seek"), status = document.getElementById("status"), btn = document.getElementById("play");
const state = { frame: 0, playing: true, drawn: 0 };
@@DRAW@@
seek.max = n - 1;
function show(i) { draw(i); seek.value = i; state.frame = i; state.drawn++; }
btn.onclick = () => { state.playing = !state.playing; btn.textContent = state.playing ? "pause" : "play"; };
seek.oninput = () => show(+seek.value);
setInterval(() => { if (state.playing) show((state.frame + 1) % n); }, @@FRAME_MS@@);
window.@@HANDLE@@ = state; show(0);
</script></body></html>
"""


def canvas_player_page(title: str, data: dict, draw_js: str, *, width: int, height: int, max_width: int,
                       ground: str, frame_ms: float, handle: str, colors: dict[str, str]) -> str:
    """A self-contained page (no network) that plays ``data`` with ``draw_js`` in real time.

    ``draw_js`` defines ``n`` and ``draw(i)``; each ``@@KEY@@`` in it is
    replaced by ``colors[KEY]``.  The page exposes ``window.<handle>`` with
    ``frame``, ``playing`` and ``drawn`` for scripts and tests.
    """
    page = _CANVAS_PAGE.replace("@@DRAW@@", _fill(draw_js, {f"@@{k}@@": v for k, v in colors.items()}))
    text = _script_json(data)
    return _fill(page, {"@@TITLE@@": _html.escape(title), "@@MAX_WIDTH@@": str(max_width), "@@GROUND@@": ground,
                        "@@WIDTH@@": str(width), "@@HEIGHT@@": str(height), "@@FRAME_MS@@": f"{frame_ms:g}",
                        "@@HANDLE@@": handle, "@@DATA@@": text})
