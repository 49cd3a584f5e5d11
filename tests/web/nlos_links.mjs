#!/usr/bin/env node
// The web view's NLOS display end to end: trains a channel model on a short simulation of the
// nlos-hall scenario (walkers whose bodies block links), serves that scenario as a demo through a
// pipeline with the model and checks, in headless Chromium, that the page shows each fix's `channel`:
// the link legend appears, every tag row says "NLOS n/m" as its fix does (or "no diagnostics" for a
// tag that sends none, nothing for a pipeline without a model), and the links drawn on the plan and
// the elevation are the selected tag's channel.links in their class colours (every tag's with the
// "links" toggle). A second, short phase runs the fire-rescue demo with the model to check that a
// link to an anchor on another floor is dimmed. Leaves a screenshot at <out>/web-nlos.png.
//
//   node tests/web/nlos_links.mjs --rtls build/bin/rtls [--out build/artifacts]
//
// The WebSocket passes through the test (Playwright's routeWebSocket): it records the last fix of
// every tag handed to the page and can hold the stream back, so the fixes the page shows are known
// exactly. Exit 77 (skipped) when web/node_modules/playwright-core or /usr/bin/chromium is missing.

import { spawnSync } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import {
  check,
  launchBrowser,
  loadPlaywright,
  log,
  repo,
  SKIP,
  startServer,
  stopServer,
} from "./harness.mjs";

const FEATURES = "fp_ampl1,fp_ampl2,fp_ampl3,cir_power,std_noise,rxpacc,fp_level,rx_level,power_diff";
const CLASSES = ["los", "nlos", "mp"];

function parseArgs(argv) {
  const a = { rtls: null, out: process.env.RTLS_ARTIFACTS || path.join(repo, "build/artifacts") };
  for (let i = 0; i < argv.length; i++) {
    const k = argv[i];
    if (k === "--rtls") a.rtls = argv[++i];
    else if (k === "--out") a.out = argv[++i];
    else throw new Error(`unknown argument ${k}`);
  }
  if (!a.rtls) throw new Error("give --rtls PATH");
  a.rtls = path.resolve(a.rtls); // the servers run in the scratch directory
  return a;
}

function rtlsRun(rtls, args) {
  const r = spawnSync(rtls, args, { encoding: "utf8" });
  if (r.status !== 0) throw new Error(`rtls ${args[0]} failed (${r.status}): ${r.stderr || r.stdout}`);
}

/**
 * A channel model trained on 30 s of nlos-hall (seed 101) and a server config that plays nlos-hall
 * (its own seed) through it; tags P* go to a pipeline without a model.
 */
function prepare(rtls, scratch) {
  const scenario = path.join(repo, "scenarios/nlos-hall.yaml");
  const sim = path.join(scratch, "sim");
  const simulate = ["--scenario", scenario, "--out", sim, "--seed", "101", "--duration", "30", "--quiet"];
  rtlsRun(rtls, ["simulate", ...simulate]);
  const model = path.join(scratch, "model.json");
  const data = path.join(sim, "diagnostics.csv");
  const train = ["--data", data, "--model", "xgb", "--classes", "2", "--features", FEATURES, "--out", model];
  rtlsRun(rtls, ["nlos", "train", ...train]);
  const config = path.join(scratch, "site.yaml");
  fs.writeFileSync(
    config,
    [
      `demo: {scenario: ${JSON.stringify(scenario)}, speed: 4, duration: 120}`,
      "pipelines:",
      '  - {name: plain, tags: ["P*"], solver: gn, filter: none}',
      "  - {name: walkers, solver: gn, filter: ekf, nlos: {model: model.json, mitigation: weight}}",
      "",
    ].join("\n"),
  );
  log("model trained, config written");
  return { config, model };
}

/** Whole epochs of exact ranges from `p` to every anchor, without receive diagnostics. */
async function postEpochs(url, anchors, tag, p, t0) {
  const lines = [0, 0.1, 0.2].map((dt) =>
    JSON.stringify({
      t: t0 + dt,
      tag,
      ranges: anchors.map((a) => ({ anchor: a.id, range: Math.hypot(p[0] - a.x, p[1] - a.y, p[2] - a.z) })),
    }),
  );
  const res = await fetch(new URL("api/ingest", url), { method: "POST", body: lines.join("\n") });
  const body = await res.json();
  if (!res.ok || body.accepted !== lines.length) throw new Error(`ingest of ${tag}: ${JSON.stringify(body)}`);
}

/**
 * The page's /ws through the test: `last` holds the newest fix of each tag handed to the page;
 * while `tap.hold` is set, frames from the server are dropped, so the page keeps what it has.
 */
async function tapStream(page) {
  const tap = { last: new Map(), hold: false };
  await page.routeWebSocket(/\/ws(\?|$)/, (ws) => {
    const server = ws.connectToServer();
    ws.onMessage((m) => server.send(m));
    server.onMessage((m) => {
      if (tap.hold) return;
      for (const line of String(m).split("\n")) {
        let msg;
        try {
          msg = JSON.parse(line);
        } catch {
          continue;
        }
        const prev = tap.last.get(msg.id);
        if (msg.type === "fix" && !(prev && msg.t < prev.t)) tap.last.set(msg.id, msg);
      }
      ws.send(m);
    });
  });
  return tap;
}

const rowsOf = (page) =>
  page.$$eval("#tag-list li[data-tag]", (lis) =>
    lis.map((li) => ({
      id: li.dataset.tag,
      t: li.dataset.t,
      nlos: li.dataset.nlos ?? null,
      diagnostics: li.dataset.diagnostics ?? null,
      text: li.querySelector(".channel")?.textContent ?? "",
    })),
  );

/** What the canvas says it drew: [{tag, anchor, class, dim, px: [x0, y0, x1, y1]}]. */
async function drawnOf(page, sel) {
  const text = await page.getAttribute(sel, "data-links");
  if (text === null) throw new Error(`${sel} has no data-links`);
  return JSON.parse(text);
}

const linkKey = (tag, l) => `${tag}>${l.anchor}:${l.class}`;
const sameSet = (a, b) => a.length === b.length && [...a].sort().join(" ") === [...b].sort().join(" ");

/**
 * Whether each drawn link at least 30 px long shows its class colour on the canvas: of 21 points
 * along its middle, at least 2 within 45 (RGB distance) of the colour (the dashes leave gaps, a tag's
 * ellipse or label may cover a few). Answers the links that do not.
 */
function unseenLinks(page, sel, drawn, colours) {
  return page.evaluate(
    ({ sel, drawn, colours }) => {
      const canvas = document.querySelector(sel);
      const ctx = canvas.getContext("2d");
      const k = canvas.width / canvas.clientWidth;
      const want = (hex) => [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
      const missing = [];
      for (const d of drawn) {
        const c = want(colours[d.class]);
        const [x0, y0, x1, y1] = d.px;
        if (Math.hypot(x1 - x0, y1 - y0) < 30) continue;
        let hits = 0;
        for (let i = 0; i <= 20; i++) {
          const f = 0.3 + (0.4 * i) / 20;
          const x = Math.round((x0 + f * (x1 - x0)) * k),
            y = Math.round((y0 + f * (y1 - y0)) * k);
          const px = ctx.getImageData(x - 1, y - 1, 3, 3).data;
          let near = false;
          for (let j = 0; j < px.length; j += 4)
            near ||= px[j + 3] > 60 && Math.hypot(px[j] - c[0], px[j + 1] - c[1], px[j + 2] - c[2]) < 45;
          hits += near;
        }
        if (hits < 2) missing.push(`${d.tag}>${d.anchor}:${d.class} (${hits}/21)`);
      }
      return missing;
    },
    { sel, drawn, colours },
  );
}

async function openPage(context, url, pageErrors) {
  const page = await context.newPage();
  page.on("pageerror", (e) => pageErrors.push(e.message));
  page.on("console", (m) => m.type() === "error" && log(`page console: ${m.text()}`));
  const tap = await tapStream(page);
  await page.goto(url);
  await page.waitForSelector('#status[data-state="live"]', { timeout: 15000 });
  log(`page ${url} live`);
  return { page, tap };
}

async function hallPhase(args, context, scratch, pageErrors) {
  const { config } = prepare(args.rtls, scratch);
  const serve = ["serve", "--config", config, "--listen", "127.0.0.1:0", "--history", "none"];
  const server = startServer(args.rtls, serve, { cwd: scratch });
  try {
    const url = await server.url;
    const { page, tap } = await openPage(context, url, pageErrors);
    const walkersListed = () => document.querySelectorAll('#tag-list li[data-tag^="W"]').length === 3;
    await page.waitForFunction(walkersListed, null, { timeout: 15000 });
    await page.waitForSelector("#link-controls:not([hidden])", { timeout: 5000 });
    const legend = await page.$$eval("#link-legend [data-class]", (l) => l.map((e) => e.dataset.class));
    check(sameSet(legend, CLASSES), `link legend shown (${legend.join(" ")})`);
    check(!(await page.isChecked("#links-toggle")), "the links toggle is off at the start");

    // a tag that sends no diagnostics (X9, the walkers' pipeline) and one of a pipeline without a model
    const anchors = await (await fetch(new URL("api/anchors", url))).json();
    const t0 = Date.now() / 1000;
    await postEpochs(url, anchors, "X9", [10, 5, 1.2], t0);
    await postEpochs(url, anchors, "P1", [4, 12, 1.0], t0);
    await page.waitForSelector('#tag-list li[data-tag="X9"]', { timeout: 5000 });
    await page.waitForSelector('#tag-list li[data-tag="P1"]', { timeout: 5000 });
    await page.waitForTimeout(1500); // the newest fixes are now the stream's, not the REST snapshot's
    tap.hold = true;
    await page.waitForTimeout(600); // frames in flight, a list refresh (250 ms) and a frame (50 ms)
    const fixes = new Map(tap.last);
    const rows = await rowsOf(page);
    check(
      rows.length === fixes.size && rows.every((r) => fixes.get(r.id)?.t.toFixed(6) === r.t),
      `the page shows the last fix handed to it of each tag (${rows.map((r) => r.id).join(" ")})`,
    );

    const walkers = [...fixes.values()].filter((f) => /^W/.test(f.id));
    const judged = walkers.map((f) => `${f.id}: ${f.channel?.judged} judged`).join(", ");
    check(
      walkers.length === 3 && walkers.every((f) => f.channel?.judged > 0 && f.channel.links.length > 0),
      `the walkers' fixes carry channel (${judged})`,
    );
    const classes = new Set(walkers.flatMap((f) => f.channel.links.map((l) => l.class)));
    check(classes.has("los") && classes.has("nlos"), `the links mix classes (${[...classes].join(" ")})`);
    const row = new Map(rows.map((r) => [r.id, r]));
    for (const f of walkers) {
      const n = `${f.channel.nlos + f.channel.mp}/${f.channel.judged}`;
      const r = row.get(f.id);
      check(
        r.nlos === n && r.text === `NLOS ${n}` && r.diagnostics === null,
        `${f.id} shows "${r.text}" (fix: ${n})`,
      );
    }
    const x9 = fixes.get("X9");
    check(
      x9.channel?.judged === 0 && x9.channel.without_diagnostics > 0,
      `X9's fix: nothing judged, ${x9.channel?.without_diagnostics} links without diagnostics`,
    );
    const r9 = row.get("X9");
    check(
      r9.diagnostics === "none" && r9.nlos === null && r9.text === "no diagnostics",
      `X9 shows "${r9.text}"`,
    );
    const p1 = row.get("P1");
    check(
      !("channel" in fixes.get("P1")) && p1.nlos === null && p1.diagnostics === null && p1.text === "",
      "P1 (no model, no channel) shows no NLOS count",
    );

    // nothing selected, toggle off: no links
    check(
      sameSet(await drawnOf(page, "#plan"), []) && sameSet(await drawnOf(page, "#elevation"), []),
      "no links drawn with no tag selected",
    );

    // the selected tag's links, on both views, in their colours
    const colours = Object.fromEntries(
      await page.$$eval("#link-legend [data-class]", (l) =>
        l.map((e) => [e.dataset.class, e.querySelector("line").getAttribute("stroke")]),
      ),
    );
    const w = walkers.reduce((a, b) => (b.channel.links.length > a.channel.links.length ? b : a));
    await page.click(`#tag-list li[data-tag="${w.id}"]`);
    await page.waitForTimeout(300);
    const want = w.channel.links.map((l) => linkKey(w.id, l));
    for (const sel of ["#plan", "#elevation"]) {
      const got = (await drawnOf(page, sel)).map((d) => linkKey(d.tag, d));
      check(sameSet(got, want), `${sel}: the links of selected ${w.id} are drawn (${got.join(" ")})`);
    }
    // on the plan (the elevation projects some anchors onto each other) the lines are there, in colour
    const unseen = await unseenLinks(page, "#plan", await drawnOf(page, "#plan"), colours);
    check(
      unseen.length === 0,
      `each link on the plan shows its class colour${unseen.length ? `: not ${unseen.join(", ")}` : ""}`,
    );
    fs.mkdirSync(args.out, { recursive: true });
    const shot = path.join(args.out, "web-nlos.png");
    await page.screenshot({ path: shot });
    log(`screenshot ${shot}`);

    // the toggle: every tag's links (X9 has none judged, P1 no channel)
    await page.click("#links-toggle");
    await page.waitForTimeout(300);
    const all = walkers.flatMap((f) => f.channel.links.map((l) => linkKey(f.id, l)));
    const drawnAll = (await drawnOf(page, "#plan")).map((d) => linkKey(d.tag, d));
    check(sameSet(drawnAll, all), `with the toggle every tag's links are drawn (${drawnAll.length})`);
    await page.click("#links-toggle");
    for (const id of ["P1", "X9"]) {
      await page.click(`#tag-list li[data-tag="${id}"]`);
      await page.waitForTimeout(300);
      check(sameSet(await drawnOf(page, "#plan"), []), `selected ${id} (no judged links): none drawn`);
    }
    await page.close();
  } finally {
    await stopServer(server.child);
  }
}

/**
 * The fire-rescue demo with the model (every link is judged NLOS there): with a floor chosen, a link
 * is dimmed when its tag or its anchor is on another floor, as the marks at its ends are.
 */
async function floorPhase(args, context, scratch, pageErrors) {
  const model = path.join(scratch, "model.json");
  const serve = ["serve", "--demo", "--nlos-model", model, "--listen", "127.0.0.1:0", "--history", "none"];
  const server = startServer(args.rtls, [...serve, "--speed", "4"], { cwd: scratch });
  try {
    const url = await server.url;
    const { page, tap } = await openPage(context, url, pageErrors);
    await page.waitForSelector("#tag-list li[data-tag][data-nlos]", { timeout: 15000 });
    const anchors = await (await fetch(new URL("api/anchors", url))).json();
    const anchorFloor = new Map(anchors.map((a) => [a.id, a.floor]));
    await page.waitForTimeout(1000);
    tap.hold = true; // tags climb stairs: hold them on their floors
    await page.waitForTimeout(600);
    // a tag with links, preferably one with anchors on its own floor too
    const fixes = [...tap.last.values()].filter((f) => f.channel?.links?.length);
    const mixed = (f) => f.channel.links.some((l) => anchorFloor.get(l.anchor) === f.floor);
    const fix = fixes.find(mixed) || fixes[0];
    check(Boolean(fix), `a tag with judged links (${fix?.id} on floor ${fix?.floor})`);
    await page.click(`#tag-list li[data-tag="${fix.id}"]`);
    const other = fix.floor === 0 ? 1 : 0;
    for (const floor of [fix.floor, other]) {
      await page.click(`#floor-select button[data-floor="${floor}"]`);
      await page.waitForTimeout(300);
      const drawn = await drawnOf(page, "#plan");
      const dimmed = (d) => fix.floor !== floor || anchorFloor.get(d.anchor) !== floor;
      const want = fix.channel.links.map((l) => linkKey(fix.id, l));
      const seen = drawn.map((d) => `${d.anchor}@${anchorFloor.get(d.anchor)}${d.dim ? " dim" : ""}`);
      check(
        sameSet(drawn.map((d) => linkKey(d.tag, d)), want) && drawn.every((d) => d.dim === dimmed(d)),
        `floor ${floor} chosen: ${fix.id}'s links drawn, dimmed where tag or anchor is on another floor ` +
          `(${seen.join(", ")})`,
      );
    }
    await page.close();
  } finally {
    await stopServer(server.child);
  }
}

async function run(args, pw) {
  const scratch = fs.mkdtempSync(path.join(os.tmpdir(), "rtls-nlos-web-"));
  let context;
  const pageErrors = [];
  try {
    context = await launchBrowser(pw, path.join(scratch, "chromium-profile"));
    log("chromium started");
    await hallPhase(args, context, scratch, pageErrors);
    await floorPhase(args, context, scratch, pageErrors);
    check(
      pageErrors.length === 0,
      `no script errors on the page${pageErrors.length ? `: ${pageErrors.join("; ")}` : ""}`,
    );
  } finally {
    if (context) await context.close();
    fs.rmSync(scratch, { recursive: true, force: true });
  }
}

const args = parseArgs(process.argv.slice(2));
const pw = await loadPlaywright();
if (!pw) process.exit(SKIP);
try {
  await run(args, pw);
  log("PASS");
} catch (e) {
  console.error(`FAIL: ${e.message}`);
  process.exitCode = 1;
}
