// The live web view of rtls serve: keeps the site, anchors, tags (latest fix and a 30 s trail) and
// alerts, fed by REST at start / after each reconnection and by the /ws stream, and renders the
// canvases (views.js) and the side panels. Element ids and data-* attributes are the test's handles
// (docs/web.md).

import { getJson, LiveStream } from "./api.js";
import { covBlocks, ellipse95, trailJoins } from "./geometry.js";
import { attachPlanZoom, drawElevation, drawPlan, LINK_STYLE } from "./views.js";

const TRAIL_SECONDS = 30;
const PALETTE = ["#4fa3ff", "#ffb03a", "#55d68a", "#c88bff", "#3fd6d0", "#ff7ac8", "#d9d45a", "#9fb4ff"];
const $ = (sel) => document.querySelector(sel);

const st = {
  site: { name: "", volume: { min: [0, 0, 0], max: [10, 10, 3] }, floors: [], zones: [] },
  anchors: new Map(), // id -> anchor JSON (+ sync from /api/health)
  // id -> { id, colour, fix, trail: [{t,x,y,z,brk}], recv (ms), fromRest, alert: kind | null }; a trail
  // point with brk is not joined to the one before it (geometry.js trailJoins)
  tags: new Map(),
  alerts: new Map(), // kind/id -> alert JSON (+ recv)
  floor: "all", // "all" or a floor index
  elevAxis: "x",
  selected: null,
  showLinks: false, // every tag's channel links, not only the selected tag's (views.js drawLinks)
  latestT: -Infinity, // newest fix time seen, site clock (trails are cut relative to it)
  now: 0,
  /** Short floor label on the plan's tag labels: F3. */
  floorLabel(index) {
    if (index === undefined || index === null || index < 0) return "–";
    return `F${index}`;
  },
  /** The floor with its configured name when that is not just the index: "3 · mezzanine", "3". */
  floorText(index) {
    if (index === undefined || index === null || index < 0) return "–";
    const name = configuredName(index);
    return name ? `${index} · ${name}` : String(index);
  },
  /**
   * Seconds since the tag's last fix, the one age every panel shows (docs/web.md §Time): on the
   * browser's clock from the arrival of that fix (tag.recv; for a fix known only from REST, set
   * from /api/health's age). NaN for a tag without a fix.
   */
  tagAge(tag, now = performance.now()) {
    return tag?.fix ? Math.max(0, (now - tag.recv) / 1000) : NaN;
  },
  ageText,
};

function tagState(id) {
  let tag = st.tags.get(id);
  if (!tag) {
    tag = { id, colour: "#888", fix: null, trail: [], recv: performance.now(), alert: null };
    st.tags.set(id, tag);
    [...st.tags.keys()]
      .sort(naturalOrder)
      .forEach((k, i) => (st.tags.get(k).colour = PALETTE[i % PALETTE.length]));
  }
  return tag;
}

function naturalOrder(a, b) {
  return a.localeCompare(b, undefined, { numeric: true });
}

function onFix(fix, recv = performance.now(), live = false) {
  if (typeof fix.id !== "string" || ![fix.t, fix.x, fix.y, fix.z].every(Number.isFinite)) return;
  const tag = tagState(fix.id);
  // a late frame must not move the tag back; the same fix again (REST after a reconnection) must
  // not make a silent tag look fresh
  if (tag.fix && fix.t <= tag.fix.t) return;
  tag.fix = fix;
  tag.recv = recv;
  tag.fromRest = !live; // its age comes from /api/health until a live fix arrives
  const p = { t: fix.t, x: fix.x, y: fix.y, z: fix.z, brk: false };
  const prev = tag.trail[tag.trail.length - 1];
  p.brk = Boolean(prev) && !trailJoins(prev, p);
  tag.trail.push(p);
  st.latestT = Math.max(st.latestT, fix.t);
  const cut = st.latestT - TRAIL_SECONDS;
  let drop = 0;
  while (drop < tag.trail.length && tag.trail[drop].t < cut) drop++;
  if (drop) tag.trail.splice(0, drop);
}

function onAlert(alert, recv = performance.now()) {
  if (typeof alert.id !== "string" || typeof alert.kind !== "string") return;
  const key = `${alert.kind}/${alert.id}`;
  const prev = st.alerts.get(key);
  st.alerts.set(key, { ...alert, recv: prev && prev.active === alert.active ? prev.recv : recv });
  refreshTagAlert(alert.id);
}

/** A tag's marked alert: man down before lost when it has both. */
function refreshTagAlert(id) {
  const kinds = [...st.alerts.values()].filter((a) => a.id === id && a.active !== false).map((a) => a.kind);
  tagState(id).alert = kinds.includes("no_motion") ? "no_motion" : kinds[0] || null;
}

async function loadSite() {
  const site = await getJson("/api/site");
  st.site = {
    ...st.site,
    ...site,
    floors: (site.floors || []).map((f, i) => ({ index: i, ...f })).sort((a, b) => a.z - b.z),
  };
  document.title = `${site.name || "site"} · rtls`;
  $("#site-name").textContent = site.name || "site";
  renderFloorButtons();
}

/** Zones change at run time (PUT / DELETE /api/zones/<name>): the plan follows within one poll. */
async function loadZones() {
  st.site = { ...st.site, zones: await getJson("/api/zones") };
}

async function loadState() {
  const asked = performance.now();
  const [anchors, tags, alerts] = await Promise.all([
    getJson("/api/anchors"),
    getJson("/api/tags"),
    getJson("/api/alerts"),
  ]);
  for (const a of anchors) st.anchors.set(a.id, { ...st.anchors.get(a.id), ...a });
  const now = performance.now();
  for (const fix of tags) onFix(fix, now);
  // an alert we knew before asking that the server no longer lists has ended (we missed its end frame)
  const listed = new Set(alerts.map((a) => `${a.kind}/${a.id}`));
  for (const [key, a] of st.alerts) if (a.recv < asked && !listed.has(key)) a.active = false;
  for (const alert of alerts) onAlert(alert, now);
  for (const id of st.tags.keys()) refreshTagAlert(id);
  await loadHealth();
}

async function loadHealth() {
  const h = await getJson("/api/health");
  const now = performance.now();
  for (const a of h.anchors || []) st.anchors.set(a.id, { ...st.anchors.get(a.id), ...a });
  // the server's tag ages give "last update" of tags known only from REST so far
  for (const t of h.tags || []) {
    const tag = st.tags.get(t.id);
    if (tag?.fromRest && Number.isFinite(t.age)) tag.recv = now - 1000 * t.age;
  }
  st.health = h;
  renderHealth();
}

// ---- panels -------------------------------------------------------------------------------------

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v;
    else if (k.startsWith("data-")) e.setAttribute(k, v);
    else e[k] = v;
  }
  e.append(...children);
  return e;
}

function ageText(seconds) {
  if (!Number.isFinite(seconds)) return "";
  if (seconds < 1) return "now";
  if (seconds < 90) return `${seconds.toFixed(0)} s ago`;
  return `${(seconds / 60).toFixed(0)} min ago`;
}

function renderFloorButtons() {
  const box = $("#floor-select");
  const button = (value, label, title) => {
    const b = el(
      "button",
      { type: "button", title, "data-floor": String(value) },
      label,
      el("span", { class: "count" }),
    );
    b.onclick = () => {
      st.floor = value;
      updateFloorButtons();
    };
    return b;
  };
  box.replaceChildren(button("all", "All", "every floor"));
  for (const fl of [...st.site.floors].reverse()) {
    box.append(button(fl.index, st.floorText(fl.index), `${floorName(fl.index)}, slab at z = ${fl.z} m`));
  }
  updateFloorButtons();
}

/** Pressed state and the number of tags on each floor (what a commander counts first). */
function updateFloorButtons() {
  const counts = new Map();
  for (const tag of st.tags.values())
    if (tag.fix) counts.set(tag.fix.floor, (counts.get(tag.fix.floor) || 0) + 1);
  for (const b of document.querySelectorAll("#floor-select button")) {
    const value = b.dataset.floor === "all" ? "all" : Number(b.dataset.floor);
    const n = value === "all" ? [...counts.values()].reduce((x, y) => x + y, 0) : counts.get(value) || 0;
    b.querySelector(".count").textContent = String(n);
    b.classList.toggle("empty", n === 0);
    b.setAttribute("aria-pressed", String(st.floor === value));
  }
}

const tagItems = new Map(); // id -> li, updated in place so clicks are not lost to re-rendering

function tagItem(tag) {
  let li = tagItems.get(tag.id);
  if (li) return li;
  li = el(
    "li",
    { "data-tag": tag.id },
    el("span", { class: "floor" }, el("small", {}, "floor"), el("b"), el("small", { class: "name" })),
    el("span", { class: "swatch" }),
    el("span", { class: "id" }, tag.id),
    el(
      "span",
      { class: "meta" },
      el("span", { class: "age" }),
      el("span", { class: "radius", title: "horizontal 95 % radius" }),
      el("span", { class: "pos" }),
    ),
    el("span", { class: "channel" }),
  );
  li.onclick = () => {
    st.selected = st.selected === tag.id ? null : tag.id;
  };
  tagItems.set(tag.id, li);
  return li;
}

function renderTags() {
  const list = $("#tag-list");
  const now = performance.now();
  const items = [...st.tags.values()].filter((t) => t.fix).sort((a, b) => naturalOrder(a.id, b.id));
  items.forEach((tag, i) => {
    const f = tag.fix;
    const age = st.tagAge(tag, now);
    const li = tagItem(tag);
    const xy = covBlocks(f.cov)?.xy;
    Object.assign(li.dataset, {
      floor: String(f.floor),
      t: f.t.toFixed(6), // the fix shown (site clock)
      x: f.x.toFixed(3),
      y: f.y.toFixed(3),
      z: f.z.toFixed(3),
      age: age.toFixed(1),
      radius: Number.isFinite(f.radius) ? f.radius.toFixed(4) : "", // the server's 95 % radius
      ellipse: xy ? ellipse95(...xy).major.toFixed(4) : "", // the drawn ellipse's major semi-axis
    });
    if (tag.alert) li.dataset.alert = tag.alert;
    else delete li.dataset.alert;
    li.classList.toggle("alert", Boolean(tag.alert));
    li.classList.toggle("other-floor", st.floor !== "all" && f.floor !== st.floor);
    li.classList.toggle("selected", st.selected === tag.id);
    li.querySelector(".swatch").style.background = tag.colour;
    li.querySelector(".floor").title = floorName(f.floor);
    li.querySelector(".floor b").textContent = f.floor >= 0 ? String(f.floor) : "–";
    li.querySelector(".floor .name").textContent = configuredName(f.floor);
    const ageEl = li.querySelector(".age");
    ageEl.textContent = ageText(age);
    ageEl.classList.toggle("late", age > 5);
    li.querySelector(".radius").textContent = Number.isFinite(f.radius) ? `±${f.radius.toFixed(2)} m` : "";
    li.querySelector(".pos").textContent = `${f.x.toFixed(1)}, ${f.y.toFixed(1)}, ${f.z.toFixed(1)} m`;
    renderChannel(li, f.channel);
    if (list.children[i] !== li) list.insertBefore(li, list.children[i] || null);
  });
  $("#tag-count").textContent = String(items.length);
}

/**
 * The fix's channel (the server's NLOS identification) in a tag row: "NLOS n/m", links judged NLOS
 * or multipath out of those judged, or "no diagnostics" when the tag's measurements came without
 * receive diagnostics, so none could be judged. Nothing for a pipeline without a model (no channel).
 */
function renderChannel(li, ch) {
  const span = li.querySelector(".channel");
  const judged = Number(ch?.judged) || 0;
  const bad = (Number(ch?.nlos) || 0) + (Number(ch?.mp) || 0);
  const noDiag = Boolean(ch) && judged === 0 && Number(ch.without_diagnostics) > 0;
  if (ch && !noDiag) li.dataset.nlos = `${bad}/${judged}`;
  else delete li.dataset.nlos;
  if (noDiag) li.dataset.diagnostics = "none";
  else delete li.dataset.diagnostics;
  span.classList.toggle("some", bad > 0);
  span.classList.toggle("no-diag", noDiag);
  if (!ch) {
    span.textContent = span.title = "";
    return;
  }
  span.textContent = noDiag ? "no diagnostics" : `NLOS ${bad}/${judged}`;
  const links = (Array.isArray(ch.links) ? ch.links : []).map((l) => `${l.anchor} ${l.class}`);
  const without = Number(ch.without_diagnostics) || 0;
  span.title = noDiag
    ? `${without} links came without receive diagnostics: not judged`
    : `NLOS or multipath links of those judged${links.length ? `: ${links.join(", ")}` : ""}` +
      (without ? ` · ${without} without diagnostics` : "");
}

/** A short line drawn as views.js draws a link of that style. */
function lineSample({ colour, dash }) {
  const svg = document.createElementNS("http://www.w3.org/2000/svg", "svg");
  svg.setAttribute("width", "22");
  svg.setAttribute("height", "6");
  const line = document.createElementNS("http://www.w3.org/2000/svg", "line");
  for (const [k, v] of Object.entries({ x1: 0, y1: 3, x2: 22, y2: 3, stroke: colour, "stroke-width": 1.5 }))
    line.setAttribute(k, String(v));
  if (dash.length) line.setAttribute("stroke-dasharray", dash.join(" "));
  svg.append(line);
  return svg;
}

/** The link legend and toggle, once some tag's latest fix carries a channel. */
function renderLinkControls() {
  const any = [...st.tags.values()].some((t) => t.fix?.channel);
  const box = $("#link-controls");
  if (box.hidden === any) box.hidden = !any;
}

/** The floor's configured name, "" when it has none of its own (the server names those by index). */
function configuredName(index) {
  const fl = st.site.floors.find((f) => f.index === index);
  return fl?.name && fl.name !== String(index) ? fl.name : "";
}

/** The configured floor name; the server names unnamed floors by their index. */
function floorName(index) {
  const fl = st.site.floors.find((f) => f.index === index);
  if (!fl) return "no floor";
  return !fl.name || fl.name === String(index) ? `floor ${index}` : `floor ${index}: ${fl.name}`;
}

const KIND_TEXT = { no_motion: "MAN DOWN", lost: "LOST" };

function renderAlerts() {
  const list = $("#alerts");
  const all = [...st.alerts.values()].sort(
    (a, b) =>
      Number(b.active !== false) - Number(a.active !== false) || (b.t ?? 0) - (a.t ?? 0) || b.recv - a.recv,
  );
  const shown = all.slice(0, 20);
  const now = performance.now();
  list.replaceChildren(
    ...shown.map((a) => {
      const active = a.active !== false;
      // the tag's last fix, aged as in the tag list and on the plan (st.tagAge); a man down still
      // reports, so for him the alert's own duration (site clock, as the server's message) is added
      const age = st.tagAge(st.tags.get(a.id), now);
      const still =
        a.kind === "no_motion" && Number.isFinite(a.since) && active
          ? `\nstill ${Math.max(0, st.latestT - a.since).toFixed(0)} s`
          : "";
      return el(
        "li",
        {
          "data-kind": a.kind,
          "data-tag": a.id,
          "data-floor": String(a.floor ?? ""),
          "data-active": String(active),
          "data-age": Number.isFinite(age) ? age.toFixed(1) : "",
          title: "show this tag on its floor",
          class: active ? "active" : "ended",
        },
        el("span", { class: "kind" }, KIND_TEXT[a.kind] || a.kind),
        el(
          "span",
          { class: "who" },
          `${a.id} · ${Number.isFinite(a.floor) ? `floor ${st.floorText(a.floor)}` : "floor ?"}`,
        ),
        el("span", { class: "msg" }, a.message || ""),
        el(
          "span",
          {
            class: "dur",
            title: "last fix: browser clock, as in the tag list; still: since the alert's start, site clock",
          },
          active && Number.isFinite(age) ? `last fix ${ageText(age)}${still}` : "",
        ),
      );
    }),
  );
  const nActive = all.filter((a) => a.active !== false).length;
  $("#alert-count").textContent = String(nActive);
  $("#alerts-box").classList.toggle("has-active", nActive > 0);
  if (!shown.length) list.append(el("li", { class: "none" }, "no alerts"));
}

function renderHealth() {
  const list = $("#anchor-health");
  const anchors = [...st.anchors.values()].sort((a, b) => naturalOrder(a.id, b.id));
  list.replaceChildren(
    ...anchors.map((a) =>
      el(
        "li",
        { "data-anchor": a.id, "data-sync": a.sync || "unknown", class: `sync-${a.sync || "unknown"}` },
        el("span", { class: "dot" }),
        el("span", { class: "id" }, a.id),
        el("span", { class: "sync" }, a.sync || "unknown"),
        el("span", { class: "age" }, Number.isFinite(a.age) ? ageText(a.age) : ""),
      ),
    ),
  );
  const h = st.health;
  // Tags heard but never solved have no place on the plan: name them under the tag list, with why.
  const unsolved = h?.unsolved?.tags || [];
  $("#unsolved-list").replaceChildren(
    ...unsolved.map((u) =>
      el(
        "li",
        { "data-tag": u.id, "data-reason": u.reason || u.stage },
        el("span", { class: "id" }, u.id),
        el("span", { class: "why" }, `no fix: ${u.reason || u.stage}`),
        el("span", { class: "age" }, `${u.epochs} epochs, ${u.measurements} meas.`),
      ),
    ),
  );
  if (h?.latency) {
    $("#server-stats").textContent =
      `latency p50 ${fmt(h.latency.p50_ms)} ms · p99 ${fmt(h.latency.p99_ms)} ms · up ${Math.round(h.uptime ?? 0)} s`;
  }
}

const fmt = (v) => (Number.isFinite(v) ? v.toFixed(2) : "–");

function setStatus(state, detail = "") {
  const s = $("#status");
  s.dataset.state = state;
  s.textContent =
    { connecting: "connecting…", live: "live", reconnecting: "reconnecting…", error: "error" }[state] +
    (detail ? ` (${detail})` : "");
}

// ---- loops --------------------------------------------------------------------------------------

let lastDraw = 0;
function frame(now) {
  requestAnimationFrame(frame);
  if (now - lastDraw < 50) return; // 20 frames/s is plenty and spares the CPU
  lastDraw = now;
  st.now = now;
  drawPlan($("#plan"), st);
  drawElevation($("#elevation"), st);
}

async function main() {
  $("#elev-axis").onchange = (e) => (st.elevAxis = e.target.value);
  $("#links-toggle").checked = st.showLinks;
  $("#links-toggle").onchange = (e) => (st.showLinks = e.target.checked);
  $("#link-legend").replaceChildren(
    ...Object.entries(LINK_STYLE).map(([cls, s]) =>
      el("span", { class: "entry", "data-class": cls }, lineSample(s), s.label),
    ),
  );
  attachPlanZoom($("#plan"), st);
  // one handler on the list, which outlives its re-rendered items: an alert shows its tag's floor
  $("#alerts").addEventListener("click", (e) => {
    const li = e.target.closest("li[data-tag]");
    if (!li) return;
    const floor = st.tags.get(li.dataset.tag)?.fix?.floor ?? Number(li.dataset.floor);
    if (Number.isInteger(floor) && floor >= 0) st.floor = floor;
    st.selected = li.dataset.tag;
    updateFloorButtons();
  });
  setStatus("connecting");
  for (;;) {
    try {
      await loadSite();
      break;
    } catch (e) {
      setStatus("error", e.message);
      await new Promise((r) => setTimeout(r, 2000));
    }
  }
  new LiveStream({
    onMessage: (m) => {
      if (m.type === "fix") onFix(m, performance.now(), true);
      else if (m.type === "alert") onAlert(m);
      else if (m.type === "error") setStatus("error", m.message);
    },
    onState: setStatus,
    onOpen: () => loadState().catch((e) => setStatus("error", e.message)),
  });
  setInterval(() => {
    loadHealth().catch(() => {});
    loadZones().catch(() => {}); // a server without /api/zones keeps the site's
  }, 2000);
  setInterval(() => {
    renderTags();
    renderLinkControls();
    renderAlerts();
    updateFloorButtons();
  }, 250);
  requestAnimationFrame(frame);
}

main();
