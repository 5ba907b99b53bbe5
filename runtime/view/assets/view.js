// boxfish's browser view: a run, a sweep or an optimisation as one page.
// The page carries everything it shows: the data in #boxfish-data, three.js,
// its OrbitControls and uPlot in <script type="text/plain"> elements, loaded
// from blob URLs, so no request leaves the page. `window.boxfishView` is the
// page's state for a person's console and for the browser tests.

"use strict";

// ------------------------------------------------------------------ data

// `{"f64": B64}` or `{"f32": B64}` (runtime/view/src/encode.rs): zlib of the
// values' bytes grouped by place (every first byte, then every second, ...).
async function unpack(b64, width) {
  const s = atob(b64);
  const z = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) z[i] = s.charCodeAt(i);
  const stream = new Blob([z]).stream().pipeThrough(new DecompressionStream("deflate"));
  const g = new Uint8Array(await new Response(stream).arrayBuffer());
  const n = g.length / width;
  const out = new Uint8Array(g.length);
  for (let k = 0; k < width; k++) for (let i = 0; i < n; i++) out[i * width + k] = g[k * n + i];
  return out.buffer;
}

// Every packed array in `v`, in place, as a typed array.
async function decodeAll(v) {
  if (Array.isArray(v)) { for (let i = 0; i < v.length; i++) v[i] = await decodeAll(v[i]); return v; }
  if (v === null || typeof v !== "object") return v;
  if (typeof v.f64 === "string") return new Float64Array(await unpack(v.f64, 8));
  if (typeof v.f32 === "string") return new Float32Array(await unpack(v.f32, 4));
  for (const k of Object.keys(v)) v[k] = await decodeAll(v[k]);
  return v;
}

function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (k === "class") e.className = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}

function fmt(v) {
  if (typeof v !== "number") return String(v);
  if (Number.isNaN(v)) return "-";
  if (v === 0 || !isFinite(v)) return String(v);
  const a = Math.abs(v);
  return a >= 1e-3 && a < 1e5 ? String(+v.toPrecision(6)) : v.toExponential(4);
}

// A colour scale (dark blue - teal - yellow) for heat maps and scatter plots.
function colour(x) {
  const stops = [[0.27, 0.0, 0.33], [0.23, 0.32, 0.55], [0.13, 0.57, 0.55], [0.37, 0.79, 0.38], [0.99, 0.91, 0.14]];
  const u = Math.min(1, Math.max(0, isFinite(x) ? x : 0)) * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(u));
  const f = u - i;
  const c = stops[i].map((s, k) => Math.round(255 * (s + f * (stops[i + 1][k] - s))));
  return `rgb(${c[0]},${c[1]},${c[2]})`;
}

async function loadLibraries() {
  const text = (id) => document.getElementById(id).textContent;
  const blob = (src) => URL.createObjectURL(new Blob([src], { type: "text/javascript" }));
  const threeUrl = blob(text("lib-three"));
  const THREE = await import(threeUrl);
  const orbit = text("lib-orbit").replace(/from\s*['"]three['"]/g, `from '${threeUrl}'`);
  const { OrbitControls } = await import(blob(orbit));
  return { THREE, OrbitControls };
}

// ------------------------------------------------------------------ plots

// One uPlot chart of columns against time, with a cursor line that follows
// the animation; a click on it asks `onSeek(t)`.
function timePlot(container, title, unit, t, series, onSeek) {
  const box = el("div", { class: "plot" }, el("h3", {}, `${title} (${unit})`));
  container.append(box);
  const palette = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"];
  const opts = {
    width: Math.max(300, container.clientWidth - 36),
    height: 170,
    legend: { show: true },
    cursor: { drag: { x: false, y: false } },
    scales: { x: { time: false } },
    axes: [{ label: "t (s)" }, { size: 60 }],
    series: [{ label: "t" }].concat(series.map((s, i) => ({ label: s.label, stroke: palette[i % palette.length], width: 1.5 }))),
  };
  const u = new uPlot(opts, [Array.from(t), ...series.map((s) => Array.from(s.values))], box);
  const marker = el("div", { class: "marker" });
  u.over.append(marker);
  u.over.addEventListener("click", (e) => {
    const rect = u.over.getBoundingClientRect();
    onSeek(u.posToVal(e.clientX - rect.left, "x"));
  });
  return {
    title,
    u,
    setTime(time, i) {
      marker.style.left = `${u.valToPos(time, "x")}px`;
      // The legend reads the values at the animation's sample.
      if (i !== undefined) u.setLegend({ idx: i });
    },
    points() {
      return { title, points: u.data[0].length, series: u.data.slice(1).map((d) => d.length) };
    },
    // The plotting area in the viewport's CSS pixels and the times at its edges (for a test's click).
    area() {
      const r = u.over.getBoundingClientRect();
      return { left: r.left, top: r.top, width: r.width, height: r.height, t0: u.posToVal(0, "x"), t1: u.posToVal(r.width, "x") };
    },
  };
}

// ------------------------------------------------------------------ run

function runView(root, data, lib) {
  const { THREE, OrbitControls } = lib;
  const t = data.t;
  const n = t.length;
  const columns = data.columns.map((c) => ({ ...c, values: c.values }));
  const frames = data.frames.map((f) => ({ name: f.name, position: f.position, rotation: f.rotation }));

  // Layout.
  const canvasBox = el("div", { class: "canvas" });
  const play = el("button", { type: "button", id: "play" }, "Play");
  const speed = el("select", { id: "speed", title: "playback speed" });
  for (const s of [0.1, 0.25, 0.5, 1, 2, 4]) speed.append(el("option", { value: s }, `${s}x`));
  speed.value = "1";
  const slider = el("input", { type: "range", id: "slider", min: 0, max: n - 1, step: 1, value: 0 });
  const clock = el("span", { class: "clock" });
  // The cameras, one click each.
  const camera = { value: "follow" };
  const cameraButtons = el("span", { class: "cameras", id: "camera" });
  for (const [v, label, tip] of [["follow", "follow", "follow the robot (drag to turn around it)"], ["orbit", "orbit", "orbit freely (drag, scroll to zoom)"], ["top", "top", "top view"], ["side", "side", "side view"], ["fixed", "whole path", "a fixed camera on the whole path"]]) {
    const b = el("button", { type: "button", "data-camera": v, title: tip }, label);
    b.addEventListener("click", () => setCamera(v));
    cameraButtons.append(b);
  }
  const trailBox = el("input", { type: "checkbox", id: "trail", checked: "" });
  const arrowsBox = el("input", { type: "checkbox", id: "arrows" });
  const controls = el("div", { class: "controls" }, play, speed, slider, clock,
    el("span", {}, "camera ", cameraButtons),
    el("label", {}, trailBox, " path"),
    el("label", {}, arrowsBox, " forces"));
  const plotsBox = el("div", { class: "plots" });
  const panel = el("div", { class: "panel" });
  root.append(el("div", { class: "run" }, el("div", { class: "stage" }, canvasBox, controls), plotsBox), panel);

  // The scene: earth axes (x forward, y starboard, z down) inside a group
  // turned so that three.js's y is up.
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  canvasBox.append(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xeaf2f8);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8899aa, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(1, 3, 2);
  scene.add(sun);
  const earth = new THREE.Group();
  earth.rotation.x = Math.PI / 2;
  scene.add(earth);
  const toThree = (p) => new THREE.Vector3(p[0], -p[2], p[1]);

  // Characteristic length: the spec's body length, else the bodies' extent.
  let length = data.body_length || 0;
  if (!length) for (const b of data.bodies) length = Math.max(length, ...b.size, 0.05);
  const cam = new THREE.PerspectiveCamera(45, 1, length / 100, length * 1000);
  const orbit = new OrbitControls(cam, renderer.domElement);

  const frameGroups = frames.map(() => { const g = new THREE.Group(); earth.add(g); return g; });
  const bodyColours = [0xf2b134, 0x3a7ca5, 0xd1495b, 0x66a182, 0x8e6c8a, 0x2e4057, 0xedae49, 0x00798c];
  data.bodies.forEach((b, i) => {
    const thin = Math.max(...b.size) * 0.02;
    const s = b.size.map((x) => Math.max(x, thin));
    let geometry;
    const holder = new THREE.Group();
    if (b.kind === "ellipsoid") {
      geometry = new THREE.SphereGeometry(0.5, 32, 16);
      holder.scale.set(s[0], s[1], s[2]);
    } else if (b.kind === "cylinder") {
      // three.js's cylinder runs along its y axis: turned onto the body's axis below.
      geometry = new THREE.CylinderGeometry(0.5, 0.5, 1, 32);
    } else {
      geometry = new THREE.BoxGeometry(1, 1, 1);
      holder.scale.set(s[0], s[1], s[2]);
    }
    const material = new THREE.MeshStandardMaterial({
      color: i === data.root ? 0xf2b134 : bodyColours[1 + (i % (bodyColours.length - 1))],
      roughness: 0.6,
      transparent: !b.from_spec,
      opacity: b.from_spec ? 1 : 0.55,
      side: THREE.DoubleSide,
    });
    const mesh = new THREE.Mesh(geometry, material);
    mesh.name = b.name;
    if (b.kind === "cylinder") {
      // Turned so that its y axis is the body's axis: about z onto x, about x onto z.
      const turn = new THREE.Group();
      if (b.axis === 0) { turn.rotation.z = -Math.PI / 2; mesh.scale.set(s[1], s[0], s[2]); }
      else if (b.axis === 2) { turn.rotation.x = Math.PI / 2; mesh.scale.set(s[0], s[2], s[1]); }
      else mesh.scale.set(s[0], s[1], s[2]);
      turn.add(mesh);
      holder.add(turn);
    } else {
      holder.add(mesh);
      // A box's edges help the eye; an ellipsoid's mesh lines would not.
      if (b.kind !== "ellipsoid") holder.add(new THREE.LineSegments(new THREE.EdgesGeometry(geometry), new THREE.LineBasicMaterial({ color: 0x334455, transparent: true, opacity: 0.35 })));
    }
    holder.position.set(...b.center);
    frameGroups[b.frame].add(holder);
  });

  // The path of the root frame's origin and a grid on the start's level.
  const rootFrame = data.bodies[data.root] ? data.bodies[data.root].frame : 0;
  const rootPos = frames[rootFrame].position;
  const trailGeometry = new THREE.BufferGeometry();
  trailGeometry.setAttribute("position", new THREE.BufferAttribute(new Float32Array(rootPos), 3));
  const trail = new THREE.Line(trailGeometry, new THREE.LineBasicMaterial({ color: 0xc0392b }));
  earth.add(trail);
  let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < n; i++) for (let k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], rootPos[3 * i + k]); hi[k] = Math.max(hi[k], rootPos[3 * i + k]); }
  const span = Math.max(hi[0] - lo[0], hi[1] - lo[1], 4 * length);
  const gridSize = Math.pow(10, Math.ceil(Math.log10(span * 1.5)));
  // Grid squares of about a body length, rounded to 1, 2 or 5 times a power of ten.
  const decade = Math.pow(10, Math.floor(Math.log10(length)));
  const step = [1, 2, 5, 10].map((k) => k * decade).find((s) => s >= length * 0.75) || 10 * decade;
  const grid = new THREE.GridHelper(gridSize, Math.round(gridSize / step), 0x7f8c8d, 0xbdc3c7);
  const mid = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, hi[2] + 0.6 * length];
  grid.position.copy(toThree(mid));
  grid.position.x = Math.round(mid[0] / (gridSize / 10)) * (gridSize / 10);
  grid.position.z = Math.round(mid[1] / (gridSize / 10)) * (gridSize / 10);
  scene.add(grid);

  // Forces: an arrow at each point of application, the largest force of the
  // run half a body length long.
  let fmax = 0;
  const forces = data.forces.map((f) => {
    const cs = f.columns.map((j) => columns[j].values);
    for (let i = 0; i < n; i++) fmax = Math.max(fmax, Math.hypot(cs[0][i], cs[1][i], cs[2][i]));
    const arrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), length / 4, 0x117a65, length / 20, length / 40);
    arrow.visible = false;
    earth.add(arrow);
    return { f, cs, arrow };
  });
  const arrowScale = fmax > 0 ? length / 2 / fmax : 0;

  // Plots.
  const plots = [];
  let index = 0;
  const seekTime = (time) => seek(indexAt(time));
  const addPlot = (title, unit, idx) => {
    const p = timePlot(plotsBox, title, unit, t, idx.map((j) => ({
      label: columns[j].name,
      values: columns[j].scale === 1 ? columns[j].values : columns[j].values.map((v) => v * columns[j].scale),
    })), seekTime);
    plots.push(p);
    p.setTime(t[index], index);
    return p;
  };
  for (const p of data.plots) addPlot(p.title, p.unit, p.columns);
  const plotted = new Set(data.plots.flatMap((p) => p.columns));
  const chooser = el("select", { id: "chooser" }, el("option", { value: "" }, "plot another column..."));
  columns.forEach((c, j) => { if (!plotted.has(j)) chooser.append(el("option", { value: j, title: c.doc }, `${c.name} (${c.unit})`)); });
  chooser.addEventListener("change", () => {
    const j = +chooser.value;
    if (chooser.value === "") return;
    addPlot(columns[j].doc, columns[j].unit, [j]);
    chooser.value = "";
  });
  plotsBox.append(chooser);

  // The panel: the summary, the bodies and the scenario that reruns it.
  const rows = [];
  const flatten = (prefix, v) => {
    if (v === null || v === undefined) return;
    if (typeof v === "object" && !Array.isArray(v)) for (const [k, x] of Object.entries(v)) flatten(prefix ? `${prefix}.${k}` : k, x);
    else rows.push([prefix, Array.isArray(v) ? v.map(fmt).join(", ") : fmt(v)]);
  };
  if (data.summary) {
    const { scenario_toml, final_qdd, ...shown } = data.summary;
    flatten("", shown);
    panel.append(el("div", {}, el("h2", {}, "Summary"), el("table", { class: "summary" }, ...rows.map(([k, v]) => el("tr", {}, el("td", {}, k), el("td", {}, v))))));
  } else panel.append(el("div", {}, el("h2", {}, "Summary"), el("p", {}, "No summary with these samples (simulate --summary FILE.json writes one; boxfish view --summary FILE.json shows it).")));
  panel.append(el("div", {},
    el("h2", {}, "Bodies"),
    el("ul", {}, ...data.bodies.map((b) => el("li", {}, `${b.name}: ${b.kind} ${b.size.map((x) => fmt(x)).join(" x ")} m${b.note ? " - " + b.note : ""}`))),
    el("h2", {}, "Scenario"), el("pre", { class: "scenario" }, data.scenario)));

  function indexAt(time) {
    let a = 0, b = n - 1;
    if (time <= t[0]) return 0;
    if (time >= t[b]) return b;
    while (b - a > 1) { const m = (a + b) >> 1; if (t[m] <= time) a = m; else b = m; }
    return time - t[a] < t[b] - time ? a : b;
  }

  const where = (k, i) => [frames[k].position[3 * i], frames[k].position[3 * i + 1], frames[k].position[3 * i + 2]];
  function place(i) {
    frames.forEach((f, k) => {
      frameGroups[k].position.set(...where(k, i));
      frameGroups[k].quaternion.set(f.rotation[4 * i], f.rotation[4 * i + 1], f.rotation[4 * i + 2], f.rotation[4 * i + 3]);
    });
    trailGeometry.setDrawRange(0, i + 1);
    trail.visible = trailBox.checked;
    for (const { f, cs, arrow } of forces) {
      const v = new THREE.Vector3(cs[0][i], cs[1][i], cs[2][i]);
      const len = v.length() * arrowScale;
      arrow.visible = arrowsBox.checked && len > length / 200;
      if (!arrow.visible) continue;
      const g = frameGroups[f.frame];
      arrow.position.copy(new THREE.Vector3(...f.point).applyQuaternion(g.quaternion).add(g.position));
      arrow.setDirection(v.normalize());
      arrow.setLength(len, Math.min(len / 3, length / 20), Math.min(len / 6, length / 40));
    }
  }

  let simTime = t[0];
  let playing = false;
  const lastSeen = new THREE.Vector3();
  function seek(i) {
    index = Math.max(0, Math.min(n - 1, i));
    simTime = t[index];
    slider.value = index;
    place(index);
    clock.textContent = `t = ${t[index].toFixed(3)} s / ${t[n - 1].toFixed(2)} s`;
    for (const p of plots) p.setTime(t[index], index);
  }

  function aim(reset) {
    const c = toThree(where(rootFrame, index));
    const mode = camera.value;
    if (mode === "orbit") { if (reset) { cam.position.copy(c).add(new THREE.Vector3(-1.1 * length, 0.7 * length, 1.4 * length)); orbit.target.copy(c); } }
    else if (mode === "follow") {
      if (reset) cam.position.copy(c).add(new THREE.Vector3(-1.1 * length, 0.7 * length, 1.4 * length));
      else cam.position.add(c.clone().sub(lastSeen));
      orbit.target.copy(c);
    } else if (mode === "top") { cam.position.copy(c).add(new THREE.Vector3(0, 4 * length, 0.001)); orbit.target.copy(c); }
    else if (mode === "side") { cam.position.copy(c).add(new THREE.Vector3(0, 0, 4 * length)); orbit.target.copy(c); }
    else if (reset) {
      const centre = toThree([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2]);
      cam.position.copy(centre).add(new THREE.Vector3(-0.3 * span, 0.8 * span + length, 1.2 * span + 2 * length));
      orbit.target.copy(centre);
    }
    orbit.enableRotate = mode === "orbit" || mode === "follow" || mode === "fixed";
    lastSeen.copy(c);
    orbit.update();
  }

  function resize() {
    const w = canvasBox.clientWidth || 640, h = canvasBox.clientHeight || 420;
    renderer.setSize(w, h, false);
    cam.aspect = w / h;
    cam.updateProjectionMatrix();
  }

  play.addEventListener("click", () => api.playing() ? api.pause() : api.play());
  slider.addEventListener("input", () => seek(+slider.value));
  function setCamera(v) {
    camera.value = v;
    for (const b of cameraButtons.children) b.classList.toggle("active", b.dataset.camera === v);
    aim(true);
  }
  trailBox.addEventListener("change", () => place(index));
  arrowsBox.addEventListener("change", () => place(index));
  window.addEventListener("resize", resize);
  window.addEventListener("keydown", (e) => { if (e.key === " " && e.target === document.body) { e.preventDefault(); play.click(); } });

  let last = null;
  function frame(now) {
    if (playing && last !== null) {
      simTime += ((now - last) / 1000) * +speed.value;
      if (simTime >= t[n - 1]) { simTime = t[n - 1]; api.pause(); }
      const before = index;
      const i = indexAt(simTime);
      if (i !== before) { const keep = simTime; seek(i); simTime = keep; }
    }
    last = now;
    aim(false);
    renderer.render(scene, cam);
    requestAnimationFrame(frame);
  }

  resize();
  seek(0);
  setCamera("follow");
  requestAnimationFrame(frame);
  // uPlot clears its legends when it first draws: show the sample's values again.
  requestAnimationFrame(() => seek(index));

  const api = {
    kind: "run",
    samples: n,
    time: () => simTime,
    index: () => index,
    play() { if (index >= n - 1) seek(0); playing = true; last = null; play.textContent = "Pause"; },
    pause() { playing = false; play.textContent = "Play"; },
    playing: () => playing,
    seek,
    rootPosition: () => frameGroups[rootFrame].position.toArray(),
    rootBody: () => data.bodies[data.root].name,
    plots: () => plots.map((p) => p.points()),
    plotArea: (k) => plots[k].area(),
    setCamera,
    camera: () => camera.value,
  };
  return api;
}

// ------------------------------------------------------------------ sweep

// A measure over the grid: a heat map over two chosen axes, lines over one;
// the other axes held at a chosen value. A click selects a grid point.
function sweepView(root, data) {
  const axes = data.axes;
  const measures = data.measures.map((m) => ({ ...m, values: m.values }));
  const points = data.points; // per grid point: the value index on each axis
  const measureSel = el("select", { id: "measure" }, ...measures.map((m, j) => el("option", { value: j }, `${m.name}${m.unit ? " (" + m.unit + ")" : ""}`)));
  const xSel = el("select", { id: "xaxis" }, ...axes.map((a, k) => el("option", { value: k }, a.name)));
  const ySel = el("select", { id: "yaxis" }, el("option", { value: "-1" }, "(none: lines)"), ...axes.map((a, k) => el("option", { value: k }, a.name)));
  if (axes.length > 1) ySel.value = "1";
  const fixedBox = el("span", { class: "fixed" });
  const fixed = axes.map(() => 0);
  const chart = el("div", { class: "sweepchart" });
  const selected = el("div", { class: "selected", id: "selected" }, el("p", {}, "Click a point to see its row and the command that reruns it."));
  root.append(el("div", { class: "controls" }, el("label", {}, "measure ", measureSel), el("label", {}, " x ", xSel), el("label", {}, " y ", ySel), fixedBox), chart, selected);

  const key = (idx) => idx.join(",");
  const byKey = new Map(points.map((p, i) => [key(p), i]));
  let choice = null;
  let cells = [];

  function fixedControls() {
    fixedBox.replaceChildren();
    axes.forEach((a, k) => {
      if (k === +xSel.value || k === +ySel.value) return;
      const s = el("select", {}, ...a.values.map((v, i) => el("option", { value: i }, `${a.name} = ${v}`)));
      s.value = fixed[k];
      s.addEventListener("change", () => { fixed[k] = +s.value; draw(); });
      fixedBox.append(" ", s);
    });
  }

  function pointAt(ix, iy) {
    const idx = fixed.slice();
    idx[+xSel.value] = ix;
    if (+ySel.value >= 0) idx[+ySel.value] = iy;
    return byKey.get(key(idx));
  }

  function draw() {
    chart.replaceChildren();
    cells = [];
    const m = measures[+measureSel.value];
    const ax = axes[+xSel.value];
    const yk = +ySel.value;
    const finite = Array.from(m.values).filter((v) => isFinite(v));
    const vmin = Math.min(...finite), vmax = Math.max(...finite);
    const norm = (v) => (vmax > vmin ? (v - vmin) / (vmax - vmin) : 0.5);
    const W = Math.max(480, chart.clientWidth - 20), H = 420, L = 80, B = 50, T = 10, R = 90;
    const canvas = el("canvas", { width: W, height: H, id: "sweepcanvas" });
    chart.append(canvas);
    const g = canvas.getContext("2d");
    g.font = "12px sans-serif";
    const nx = ax.values.length;
    if (yk >= 0) {
      const ay = axes[yk], ny = ay.values.length;
      const cw = (W - L - R) / nx, ch = (H - T - B) / ny;
      for (let ix = 0; ix < nx; ix++) for (let iy = 0; iy < ny; iy++) {
        const p = pointAt(ix, iy);
        const v = p === undefined ? NaN : m.values[p];
        const x = L + ix * cw, y = H - B - (iy + 1) * ch;
        g.fillStyle = isFinite(v) ? colour(norm(v)) : "#ddd";
        g.fillRect(x, y, Math.ceil(cw), Math.ceil(ch));
        if (p !== undefined) cells.push({ p, x, y, w: cw, h: ch });
      }
      g.fillStyle = "#000";
      g.textAlign = "center";
      for (let iy = 0; iy < ny; iy += Math.max(1, Math.ceil(ny / 12))) { g.textAlign = "right"; g.fillText(ay.values[iy], L - 4, H - B - (iy + 0.5) * ch + 4); }
      g.save(); g.translate(14, (H - B) / 2); g.rotate(-Math.PI / 2); g.textAlign = "center"; g.fillText(ay.name, 0, 0); g.restore();
      // The colour bar.
      for (let k = 0; k < 100; k++) { g.fillStyle = colour(k / 99); g.fillRect(W - R + 20, H - B - (k + 1) * (H - T - B) / 100, 16, Math.ceil((H - T - B) / 100)); }
      g.fillStyle = "#000"; g.textAlign = "left";
      g.fillText(fmt(vmax), W - R + 40, T + 10); g.fillText(fmt(vmin), W - R + 40, H - B);
    } else {
      const ys = [];
      for (let ix = 0; ix < nx; ix++) { const p = pointAt(ix, 0); ys.push(p === undefined ? NaN : m.values[p]); }
      const py = (v) => H - B - norm(v) * (H - T - B);
      const cw = (W - L - R) / Math.max(1, nx - 1);
      g.strokeStyle = "#1f77b4"; g.lineWidth = 2; g.beginPath();
      ys.forEach((v, ix) => { if (isFinite(v)) { const x = L + ix * cw; ix === 0 ? g.moveTo(x, py(v)) : g.lineTo(x, py(v)); } });
      g.stroke();
      ys.forEach((v, ix) => {
        const p = pointAt(ix, 0);
        if (p === undefined) return;
        const x = L + ix * cw;
        g.fillStyle = "#1f77b4"; g.beginPath(); g.arc(x, isFinite(v) ? py(v) : H - B, 4, 0, 2 * Math.PI); g.fill();
        cells.push({ p, x: x - cw / 2, y: T, w: cw, h: H - T - B });
      });
      g.fillStyle = "#000"; g.textAlign = "right";
      g.fillText(fmt(vmax), L - 4, T + 10); g.fillText(fmt(vmin), L - 4, H - B);
    }
    g.fillStyle = "#000"; g.textAlign = "center";
    const cw = (W - L - R) / nx;
    for (let ix = 0; ix < nx; ix += Math.max(1, Math.ceil(nx / 12))) g.fillText(ax.values[ix], yk >= 0 ? L + (ix + 0.5) * cw : L + ix * (W - L - R) / Math.max(1, nx - 1), H - B + 16);
    g.fillText(ax.name, L + (W - L - R) / 2, H - 12);
    // The chosen point, ringed.
    const mine = choice && cells.find((c) => c.p === choice.index);
    if (mine) { g.strokeStyle = "#d62728"; g.lineWidth = 3; g.strokeRect(mine.x + 1.5, mine.y + 1.5, mine.w - 3, mine.h - 3); }
    canvas.addEventListener("click", (e) => {
      const r = canvas.getBoundingClientRect();
      const x = (e.clientX - r.left) * (canvas.width / r.width), y = (e.clientY - r.top) * (canvas.height / r.height);
      const c = cells.find((c) => x >= c.x && x < c.x + c.w && y >= c.y && y < c.y + c.h);
      if (c) select(c.p);
    });
  }

  function select(p) {
    const idx = points[p];
    const values = {};
    axes.forEach((a, k) => { values[a.name] = a.values[idx[k]]; });
    const row = measures.map((m) => el("tr", {}, el("td", {}, m.name), el("td", {}, fmt(m.values[p]))));
    const command = data.commands[p];
    choice = { index: p, values, command, status: data.status[p] };
    selected.replaceChildren(
      el("h2", {}, `Grid point ${p + 1} of ${points.length}: ${Object.entries(values).map(([k, v]) => `${k} = ${v}`).join(", ")}`),
      el("p", {}, `status: ${data.status[p]}${data.errors[p] ? " - " + data.errors[p] : ""}`),
      el("p", {}, "Rerun it, with its run page:"),
      el("pre", { class: "command" }, command),
      el("table", { class: "summary" }, ...row));
    draw();
  }

  measureSel.addEventListener("change", draw);
  xSel.addEventListener("change", () => { fixedControls(); draw(); });
  ySel.addEventListener("change", () => { fixedControls(); draw(); });
  fixedControls();
  draw();
  return {
    kind: "sweep",
    points: points.length,
    selected: () => choice,
    // Where grid point `p` is drawn, in the canvas's CSS pixels from the viewport's corner (for a test's click).
    cellCentre(p) {
      const c = cells.find((c) => c.p === p);
      if (!c) return null;
      const canvas = document.getElementById("sweepcanvas");
      const r = canvas.getBoundingClientRect(), s = r.width / canvas.width;
      return [r.left + (c.x + c.w / 2) * s, r.top + (c.y + c.h / 2) * s];
    },
    setMeasure(name) { measureSel.value = measures.findIndex((m) => m.name === name); draw(); },
  };
}

// ------------------------------------------------------------- optimisation

function optimizeView(root, data, lib) {
  const costs = data.costs;
  const best = [];
  let b = Infinity;
  // Penalised evaluations (failed, unsettled, infeasible) are no candidates.
  for (const c of costs) { if (isFinite(c) && c < data.penalty && c < b) b = c; best.push(isFinite(b) ? b : null); }
  const top = el("div", { class: "opt" });
  root.append(el("h2", {}, `Search: ${data.objective}`), top);
  const conv = el("div", { class: "plots" });
  top.append(conv);
  const idx = Array.from(costs, (_, i) => i + 1);
  const u = new uPlot({
    width: Math.max(360, conv.clientWidth - 16), height: 260, scales: { x: { time: false } },
    axes: [{ label: "evaluation" }, { label: "cost", size: 70 }],
    series: [{ label: "evaluation" }, { label: "cost", stroke: "#999", points: { show: true, size: 4 }, paths: () => null }, { label: "best so far", stroke: "#d62728", width: 2 }],
  }, [idx, Array.from(costs, (c) => (isFinite(c) && c < data.penalty ? c : null)), best], conv);
  // The evaluated points in the varied box, coloured by cost.
  const vars = data.vary;
  const values = vars.map((v) => v.values);
  const xs = el("select", { id: "optx" }, ...vars.map((v, k) => el("option", { value: k }, v.name)));
  const ys = el("select", { id: "opty" }, ...vars.map((v, k) => el("option", { value: k }, v.name)));
  if (vars.length > 1) ys.value = "1";
  const box = el("div", { class: "sweepchart" });
  top.append(el("div", {}, el("div", { class: "controls" }, "evaluated points, coloured by cost (best: yellow, ringed; grey: penalised) ", el("label", {}, "x ", xs), el("label", {}, " y ", ys)), box));
  function scatter() {
    box.replaceChildren();
    const W = 520, H = 380, L = 70, B = 45, T = 10, R = 20;
    const c = el("canvas", { width: W, height: H, id: "optcanvas" });
    box.append(c);
    const g = c.getContext("2d");
    const kx = +xs.value, ky = +ys.value;
    const [x0, x1] = vars[kx].bounds, [y0, y1] = vars[ky].bounds;
    const finite = Array.from(costs).filter((v) => isFinite(v) && v < data.penalty);
    const cmin = Math.min(...finite), cmax = Math.max(...finite);
    g.strokeStyle = "#555"; g.strokeRect(L, T, W - L - R, H - T - B);
    for (let i = 0; i < costs.length; i++) {
      const x = L + ((values[kx][i] - x0) / (x1 - x0 || 1)) * (W - L - R);
      const y = H - B - ((values[ky][i] - y0) / (y1 - y0 || 1)) * (H - T - B);
      const ok = isFinite(costs[i]) && costs[i] < data.penalty;
      g.fillStyle = ok ? colour(1 - (costs[i] - cmin) / (cmax - cmin || 1)) : "#bbb";
      g.beginPath(); g.arc(x, y, i === data.best ? 7 : 4, 0, 2 * Math.PI); g.fill();
      if (i === data.best) { g.strokeStyle = "#d62728"; g.lineWidth = 2; g.stroke(); }
    }
    g.fillStyle = "#000"; g.font = "12px sans-serif"; g.textAlign = "center";
    g.fillText(`${vars[kx].name}: ${fmt(x0)} .. ${fmt(x1)}`, L + (W - L - R) / 2, H - 12);
    g.save(); g.translate(14, (H - B) / 2); g.rotate(-Math.PI / 2); g.fillText(`${vars[ky].name}: ${fmt(y0)} .. ${fmt(y1)}`, 0, 0); g.restore();
  }
  xs.addEventListener("change", scatter);
  ys.addEventListener("change", scatter);
  scatter();
  let run = null;
  if (data.best_run) {
    root.append(el("h2", {}, `Best gait (evaluation ${data.best_evaluation} of evaluations.csv)`));
    const holder = el("div", {});
    root.append(holder);
    run = runView(holder, data.best_run, lib);
  }
  return {
    kind: "optimize",
    evaluations: costs.length,
    convergencePoints: () => u.data[0].length,
    run,
  };
}

// ------------------------------------------------------------------ main

(async () => {
  // Where the start-up goes (ms since navigation), for `boxfishView.timings`.
  const timings = { script: performance.now() };
  const [data, lib] = await Promise.all([
    decodeAll(JSON.parse(document.getElementById("boxfish-data").textContent)).then((d) => { timings.decoded = performance.now(); return d; }),
    (document.getElementById("lib-three").textContent ? loadLibraries() : Promise.resolve(null)).then((l) => { timings.libraries = performance.now(); return l; }),
  ]);
  const root = document.getElementById("view");
  const api = data.kind === "run" ? runView(root, data, lib)
    : data.kind === "sweep" ? sweepView(root, data)
    : optimizeView(root, data, lib);
  timings.built = performance.now();
  api.timings = timings;
  api.ready = true;
  window.boxfishView = api;
})().catch((e) => {
  console.error(e);
  document.getElementById("view").append(el("pre", { class: "error" }, `The page could not start: ${e && e.stack ? e.stack : e}`));
});
