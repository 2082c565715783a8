// The scanline playground page: loads the WebAssembly module (inlined as
// base64 by wasm.js, so that the page works from file://), the example
// scenes (files.js), and wires the editor, toggles, image, explanation
// scrubber and LUT plot to the `Playground` of web/src/lib.rs.
//
// URL parameters: ?scene=NAME loads and renders example scene NAME on load
// and writes the SHA-256 of its RGBA8 pixels into <output id="digest">;
// &source=TEXT replaces the scene's text (still labelled NAME); &bench=N
// renders N more times and shows the median time; &explain=X,Y explains
// the triangle at pixel (X, Y) (&click=pixel: its shading, &click=shadow:
// its shadow look-up) and &frame=K shows frame K. Rendering is
// synchronous, so a page load (and Chromium's --dump-dom) finishes after
// the first render.
"use strict";

const $ = (id) => document.getElementById(id);

/** base64 to bytes. */
function decode(b64) {
  const s = atob(b64);
  const bytes = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) bytes[i] = s.charCodeAt(i);
  return bytes;
}

wasm_bindgen.initSync({ module: decode(window.SCANLINE_WASM) });
const pg = new wasm_bindgen.Playground();
const utf8 = new TextDecoder("utf-8");
const scenes = new Map();
for (const [path, b64] of window.SCANLINE_FILES) {
  const bytes = decode(b64);
  const text = utf8.decode(bytes);
  pg.add_file(path, text);
  const m = path.match(/^examples\/scenes\/(.+)\.toml$/);
  if (m) scenes.set(m[1], text);
}

const editor = $("editor"), gutter = $("gutter"), highlight = $("highlight");
const canvas = $("image"), ctx = canvas.getContext("2d");
const pick = $("scene-pick");
const state = { name: "default", zoom: 1, probe: null, frames: 0, playing: null, timer: null, errorLine: 0 };

/** The error thrown by the module, as {message, line}. */
function failure(e) {
  if (e instanceof wasm_bindgen.PageError) {
    const f = { message: e.message, line: e.line, column: e.column };
    e.free();
    return f;
  }
  let why = "";
  try {
    why = pg.last_panic();
  } catch (_) {
    // The module is unusable after a trap.
  }
  return { message: String(e) + (why ? " (" + why + ")" : ""), line: 0, column: 0 };
}

// ---- editor: line numbers and the error line's highlight -------------
const LINE_PX = 18, PAD_PX = 6;
function updateGutter() {
  const n = editor.value.split("\n").length;
  let s = "";
  for (let i = 1; i <= n; i++) s += (i === state.errorLine ? "▶" : "") + i + "\n";
  gutter.textContent = s;
  gutter.scrollTop = editor.scrollTop;
  placeHighlight();
}
function placeHighlight() {
  if (state.errorLine > 0) {
    highlight.hidden = false;
    highlight.style.top = (PAD_PX + (state.errorLine - 1) * LINE_PX - editor.scrollTop) + "px";
  } else {
    highlight.hidden = true;
  }
}
function showError(f) {
  const box = $("error");
  box.hidden = false;
  box.textContent = f.message;
  box.dataset.line = String(f.line);
  state.errorLine = f.line;
  editor.setAttribute("aria-invalid", "true");
  updateGutter();
  if (f.line > 0) {
    // Scroll the line into view without moving the caret.
    const top = (f.line - 1) * LINE_PX;
    if (top < editor.scrollTop || top > editor.scrollTop + editor.clientHeight - 2 * LINE_PX) {
      editor.scrollTop = Math.max(0, top - 3 * LINE_PX);
    }
  }
}
function clearError() {
  $("error").hidden = true;
  $("error").textContent = "";
  delete $("error").dataset.line;
  state.errorLine = 0;
  editor.removeAttribute("aria-invalid");
  updateGutter();
}
// Clicking the error puts the caret on its line and column.
$("error").addEventListener("click", () => {
  if (state.errorLine <= 0) return;
  const lines = editor.value.split("\n");
  let at = 0;
  for (let i = 0; i < state.errorLine - 1 && i < lines.length; i++) at += lines[i].length + 1;
  editor.focus();
  editor.setSelectionRange(at, at + (lines[state.errorLine - 1] || "").length);
});

// ---- rendering ---------------------------------------------------------
function drawImage() {
  const w = pg.width(), h = pg.height();
  let rgba;
  try {
    rgba = pg.shown();
  } catch (e) {
    showError(failure(e));
    return;
  }
  canvas.width = w;
  canvas.height = h;
  ctx.putImageData(new ImageData(new Uint8ClampedArray(rgba), w, h), 0, 0);
  applyZoom();
}
function applyZoom() {
  canvas.style.width = pg.width() * state.zoom + "px";
  canvas.style.height = pg.height() * state.zoom + "px";
  placeProbe();
}
/** Renders the editor's text; true on success. */
function render() {
  const t0 = performance.now();
  try {
    pg.render(editor.value, state.name);
  } catch (e) {
    showError(failure(e));
    return false;
  }
  const ms = performance.now() - t0;
  clearError();
  $("time").textContent = ms.toFixed(1) + " ms";
  $("stats").textContent = pg.stats();
  $("digest").textContent = pg.digest();
  drawImage();
  if ($("lut").open) drawLut();
  hideExplain();
  return true;
}
function scheduleRender() {
  clearTimeout(state.timer);
  if ($("auto").checked) state.timer = setTimeout(render, 600);
}

function loadScene(name) {
  state.name = name;
  pick.value = name;
  editor.value = scenes.get(name) || "";
  editor.scrollTop = 0;
  updateGutter();
}

// ---- toggles -----------------------------------------------------------
for (const sel of document.querySelectorAll("[data-option]")) {
  sel.addEventListener("change", () => setOption(sel.dataset.option, sel.value));
}
for (const box of document.querySelectorAll("[data-overlay]")) {
  box.addEventListener("change", () => {
    const on = [...document.querySelectorAll("[data-overlay]:checked")].map((b) => b.dataset.overlay);
    setOption("overlays", on.join(","));
  });
}
function setOption(key, value) {
  try {
    pg.set_option(key, value);
  } catch (e) {
    showError(failure(e));
    return;
  }
  render();
}

// ---- the probe (clicked or keyboard-moved pixel) and explanations -----
function placeProbe() {
  const mark = $("probe-mark");
  if (!state.probe) {
    mark.hidden = true;
    $("probe").textContent = "–";
    return;
  }
  const [x, y] = state.probe;
  mark.hidden = false;
  mark.style.left = canvas.offsetLeft + x * state.zoom + "px";
  mark.style.top = canvas.offsetTop + y * state.zoom + "px";
  mark.style.width = mark.style.height = Math.max(state.zoom, 1) + "px";
  $("probe").textContent = x + ", " + y;
}
function explainAt(x, y) {
  state.probe = [x, y];
  placeProbe();
  const mode = document.querySelector("input[name=click]:checked").value;
  let n;
  try {
    if (mode === "pixel") n = pg.explain_pixel(x, y);
    else if (mode === "shadow") n = pg.explain_shadow(x, y);
    else n = pg.explain_triangle(x, y);
  } catch (e) {
    hideExplain();
    const f = failure(e);
    $("explain").hidden = false;
    $("explain-title").textContent = f.message;
    for (const id of ["prev", "next", "play", "scrub", "frame", "frame-text"]) $(id).hidden = true;
    $("frame-no").textContent = "";
    return;
  }
  state.frames = n;
  const scrub = $("scrub");
  scrub.max = String(Math.max(0, n - 1));
  scrub.value = "0";
  $("explain").hidden = false;
  for (const id of ["prev", "next", "play", "scrub", "frame", "frame-text"]) $(id).hidden = false;
  showFrame(0);
}
function hideExplain() {
  stopPlay();
  state.frames = 0;
  $("explain").hidden = true;
}
function showFrame(k) {
  if (state.frames === 0) return;
  k = Math.max(0, Math.min(state.frames - 1, k));
  $("scrub").value = String(k);
  const w = pg.frame_width(k), h = pg.frame_height(k);
  const fc = $("frame");
  fc.width = w;
  fc.height = h;
  fc.getContext("2d").putImageData(new ImageData(new Uint8ClampedArray(pg.frame_rgba(k)), w, h), 0, 0);
  $("explain-title").textContent = pg.frame_title(k);
  $("frame-text").textContent = pg.frame_text(k);
  $("frame-no").textContent = "frame " + (k + 1) + " of " + state.frames;
}
function step(d) {
  showFrame(Number($("scrub").value) + d);
}
function stopPlay() {
  if (state.playing) clearInterval(state.playing);
  state.playing = null;
  $("play").textContent = "play";
}
$("scrub").addEventListener("input", () => showFrame(Number($("scrub").value)));
$("prev").addEventListener("click", () => step(-1));
$("next").addEventListener("click", () => step(1));
$("play").addEventListener("click", () => {
  if (state.playing) return stopPlay();
  $("play").textContent = "pause";
  state.playing = setInterval(() => {
    const k = Number($("scrub").value);
    if (k + 1 >= state.frames) stopPlay();
    else showFrame(k + 1);
  }, 700);
});

canvas.addEventListener("click", (ev) => {
  const r = canvas.getBoundingClientRect();
  const x = Math.floor(((ev.clientX - r.left) / r.width) * canvas.width);
  const y = Math.floor(((ev.clientY - r.top) / r.height) * canvas.height);
  explainAt(x, y);
});
canvas.addEventListener("keydown", (ev) => {
  const d = ev.shiftKey ? 10 : 1;
  const moves = { ArrowLeft: [-d, 0], ArrowRight: [d, 0], ArrowUp: [0, -d], ArrowDown: [0, d] };
  if (ev.key in moves) {
    const [x, y] = state.probe || [canvas.width >> 1, canvas.height >> 1];
    const [dx, dy] = moves[ev.key];
    state.probe = [Math.max(0, Math.min(canvas.width - 1, x + dx)), Math.max(0, Math.min(canvas.height - 1, y + dy))];
    placeProbe();
    ev.preventDefault();
  } else if (ev.key === "Enter" || ev.key === " ") {
    const [x, y] = state.probe || [canvas.width >> 1, canvas.height >> 1];
    explainAt(x, y);
    ev.preventDefault();
  }
});
document.addEventListener("keydown", (ev) => {
  if (ev.key === "Enter" && (ev.ctrlKey || ev.metaKey)) {
    clearTimeout(state.timer);
    render();
    ev.preventDefault();
  } else if ((ev.key === "[" || ev.key === "]") && ev.target !== editor) {
    step(ev.key === "[" ? -1 : 1);
  }
});

// ---- the LUT plot ------------------------------------------------------
function drawLut() {
  const c = $("lut-plot");
  try {
    const rgba = pg.lut_plot(c.width, c.height);
    c.getContext("2d").putImageData(new ImageData(new Uint8ClampedArray(rgba), c.width, c.height), 0, 0);
  } catch (e) {
    showError(failure(e));
  }
}
$("lut").addEventListener("toggle", () => {
  if ($("lut").open && pg.width() > 0) drawLut();
});

// ---- wiring ------------------------------------------------------------
for (const name of scenes.keys()) {
  const o = document.createElement("option");
  o.value = o.textContent = name;
  pick.appendChild(o);
}
pick.addEventListener("change", () => {
  loadScene(pick.value);
  render();
});
$("render").addEventListener("click", () => {
  clearTimeout(state.timer);
  render();
});
$("zoom").addEventListener("change", () => {
  state.zoom = Number($("zoom").value);
  applyZoom();
});
editor.addEventListener("input", () => {
  updateGutter();
  scheduleRender();
});
editor.addEventListener("scroll", () => {
  gutter.scrollTop = editor.scrollTop;
  placeHighlight();
});
editor.addEventListener("keydown", (ev) => {
  // Tab inserts two spaces; Escape leaves the editor (keyboard users).
  if (ev.key === "Tab" && !ev.shiftKey && !ev.ctrlKey) {
    ev.preventDefault();
    editor.setRangeText("  ", editor.selectionStart, editor.selectionEnd, "end");
    updateGutter();
    scheduleRender();
  } else if (ev.key === "Escape") {
    editor.blur();
    $("render").focus();
  }
});

// ---- the first render ----------------------------------------------------
/** Loads and renders the scene the URL names (or the default one). */
function firstRender() {
  const params = new URLSearchParams(location.search);
  const wanted = params.get("scene") || "default";
  if (!scenes.has(wanted) && !params.has("source")) {
    loadScene("default");
    showError({ message: "scene: unknown example scene " + JSON.stringify(wanted), line: 0 });
  } else {
    loadScene(scenes.has(wanted) ? wanted : "default");
    state.name = wanted;
    if (params.has("source")) {
      editor.value = params.get("source");
      updateGutter();
    }
    if (render() && params.has("bench")) {
      const times = [];
      for (let i = 0; i < Number(params.get("bench")); i++) {
        const t0 = performance.now();
        pg.render(editor.value, state.name);
        times.push(performance.now() - t0);
      }
      times.sort((a, b) => a - b);
      $("time").textContent = times[times.length >> 1].toFixed(1) + " ms (median of " + times.length + ")";
    }
  }
  // &explain=X,Y explains that pixel's triangle (&frame=K shows frame K).
  const at = (params.get("explain") || "").split(",").map(Number);
  if (at.length === 2 && at.every(Number.isInteger) && pg.width() > 0) {
    const mode = ["pixel", "shadow"].includes(params.get("click")) ? params.get("click") : "triangle";
    document.querySelector("input[name=click][value=" + mode + "]").checked = true;
    explainAt(at[0], at[1]);
    showFrame(Number(params.get("frame") || 0));
  }
  // Where the image is on the page, for the screenshot test.
  const r = canvas.getBoundingClientRect();
  document.body.dataset.canvasRect = [r.left + scrollX, r.top + scrollY, r.width, r.height].map(Math.round).join(",");
}
firstRender();
