#!/usr/bin/env node
// End-to-end test of the web view: starts `rtls serve --demo` on a free loopback port, opens the page
// in Debian's headless Chromium through playwright-core and checks what a fire-rescue commander relies
// on: tags appear and move, each shows its floor, the floor selector dims the others, a no-motion
// ("man down") alert arrives and marks its tag. Leaves a screenshot at <out>/web-view.png.
//
//   node tests/web/e2e.mjs --rtls build/bin/rtls [--out build/artifacts] [--update-doc] [--url URL]
//
// --url tests an already running server instead of starting one. Exit 77 (skipped) when
// web/node_modules/playwright-core or /usr/bin/chromium is missing (scripts/setup.sh installs both).

import { spawnSync } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { check, launchBrowser, loadPlaywright, log, repo, SKIP, startServer, stopServer } from "./harness.mjs";

function parseArgs(argv) {
  const a = {
    rtls: null,
    out: process.env.RTLS_ARTIFACTS || path.join(repo, "build/artifacts"),
    updateDoc: false,
    url: null,
  };
  for (let i = 0; i < argv.length; i++) {
    const k = argv[i];
    if (k === "--rtls") a.rtls = argv[++i];
    else if (k === "--out") a.out = argv[++i];
    else if (k === "--url") a.url = argv[++i];
    else if (k === "--update-doc") a.updateDoc = true;
    else throw new Error(`unknown argument ${k}`);
  }
  if (!a.rtls && !a.url) throw new Error("give --rtls PATH (or --url of a running server)");
  return a;
}

/** The acceleration option of `rtls serve`, if this build has one (the demo's man-down takes ~1 min). */
function speedArgs(rtls) {
  const help = spawnSync(rtls, ["serve", "--help"], { encoding: "utf8" });
  const text = `${help.stdout}${help.stderr}`;
  for (const opt of ["--demo-speed", "--speed"]) if (new RegExp(`${opt}\\b`).test(text)) return [opt, "4"];
  return [];
}

/** The demo on a free port, serving this checkout's web/ and keeping its history in `scratch`. */
function startDemo(rtls, scratch) {
  const args = ["serve", "--demo", "--listen", "127.0.0.1:0", "--history", path.join(scratch, "history.db")];
  return startServer(rtls, [...args, ...speedArgs(rtls)]);
}

const tagRows = (page) =>
  page.$$eval("#tag-list li[data-tag]", (lis) =>
    lis.map((li) => ({
      id: li.dataset.tag,
      floor: li.dataset.floor,
      floorText: li.querySelector(".floor b")?.textContent ?? "",
      x: Number(li.dataset.x),
      y: Number(li.dataset.y),
      z: Number(li.dataset.z),
      radius: Number(li.dataset.radius),
      ellipse: Number(li.dataset.ellipse),
      dimmed: li.classList.contains("other-floor"),
      alert: li.dataset.alert ?? null,
    })),
  );

async function run(args, pw) {
  const scratch = fs.mkdtempSync(path.join(os.tmpdir(), "rtls-e2e-"));
  const profile = path.join(scratch, "chromium-profile");
  const server = args.url ? null : startDemo(args.rtls, scratch);
  let context;
  try {
    const url = args.url || (await server.url);
    context = await launchBrowser(pw, profile);
    log("chromium started");
    const page = context.pages()[0] || (await context.newPage());
    const pageErrors = [];
    page.on("pageerror", (e) => pageErrors.push(e.message));
    page.on("console", (m) => m.type() === "error" && log(`page console: ${m.text()}`));
    await page.goto(url);
    log(`page ${url} loaded`);

    await page.waitForSelector('#status[data-state="live"]', { timeout: 15000 });
    check(true, "WebSocket live");
    await page.waitForSelector("#tag-list li[data-tag]", { timeout: 15000 });
    await page.waitForTimeout(2000); // let every tag report once
    const first = await tagRows(page);
    check(first.length >= 1, `${first.length} tags listed (${first.map((t) => t.id).join(" ")})`);
    check(
      first.every((t) => /^\d+$/.test(t.floor) && t.floorText === t.floor),
      `every tag shows a floor number (${first.map((t) => `${t.id}:${t.floor}`).join(" ")})`,
    );
    check(
      first.every((t) => t.radius > 0 && Math.abs(t.ellipse - t.radius) <= 1e-3 + 0.01 * t.radius),
      `drawn 95 % ellipses agree with the server's radius (${first.map((t) => `${t.radius.toFixed(3)}/${t.ellipse.toFixed(3)}`).join(" ")} m)`,
    );
    const anchors = await page.$$eval("#anchor-health li[data-anchor]", (l) =>
      l.map((li) => li.dataset.sync),
    );
    check(
      anchors.length >= 3 && anchors.every((s) => ["ok", "stale", "unknown"].includes(s)),
      `${anchors.length} anchors with a sync state listed`,
    );

    // movement: most tags change position within a few seconds (one may be the man down, one lost)
    const need = Math.max(1, Math.ceil(first.length / 2));
    let moved = [];
    for (let i = 0; i < 20 && moved.length < need; i++) {
      await page.waitForTimeout(500);
      const now = new Map((await tagRows(page)).map((t) => [t.id, t]));
      moved = first.filter(
        (t) =>
          now.has(t.id) &&
          Math.hypot(now.get(t.id).x - t.x, now.get(t.id).y - t.y, now.get(t.id).z - t.z) > 0.02,
      );
    }
    check(moved.length >= need, `tags move (${moved.map((t) => t.id).join(" ")} of ${first.length})`);

    // floor selector: pick the floor of the first tag; tags elsewhere are dimmed, the others not
    const floor = first[0].floor;
    await page.click(`#floor-select button[data-floor="${floor}"]`);
    await page.waitForTimeout(400);
    check(
      (await page.getAttribute(`#floor-select button[data-floor="${floor}"]`, "aria-pressed")) === "true",
      `floor ${floor} selected`,
    );
    const rows = await tagRows(page);
    check(
      rows.every((t) => t.dimmed === (t.floor !== floor)),
      "tags on other floors dimmed, tags on the floor not",
    );

    // man down: the demo keeps one firefighter still until the no-motion alert fires
    const alertSel = '#alerts li[data-kind="no_motion"][data-active="true"]';
    await page.waitForSelector(alertSel, { timeout: 90000 });
    const who = await page.getAttribute(alertSel, "data-tag");
    check(Boolean(who), `no-motion alert for ${who}`);
    await page.waitForSelector(`#tag-list li[data-tag="${who}"][data-alert]`, { timeout: 2000 });
    check(true, `${who} marked in the tag list`);
    const lost = await page.$$('#alerts li[data-kind="lost"]');
    log(`lost alerts seen so far: ${lost.length}`);

    // zoom: the wheel zooms the plan about the pointer, a double click shows the whole site again
    const plan = await page.$("#plan");
    const box = await plan.boundingBox();
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.wheel(0, -500);
    await page.waitForTimeout(300);
    const zoomed = Number(await page.getAttribute("#plan", "data-zoom"));
    await plan.dblclick();
    await page.waitForTimeout(300);
    const reset = Number(await page.getAttribute("#plan", "data-zoom"));
    check(zoomed > 1.5 && reset === 1, `plan zooms (×${zoomed}) and resets (×${reset})`);
    await page.mouse.wheel(0, -500); // the picture is taken zoomed in on the building

    // the picture: the man-down tag's floor, the others dimmed
    const downFloor = (await tagRows(page)).find((t) => t.id === who)?.floor ?? floor;
    await page.click(alertSel);
    await page.waitForTimeout(400);
    check(
      (await page.getAttribute(`#floor-select button[data-floor="${downFloor}"]`, "aria-pressed")) ===
        "true" && (await page.$(`#tag-list li[data-tag="${who}"].selected`)) !== null,
      `clicking the alert shows ${who} on floor ${downFloor}`,
    );
    // the demo's pipeline has no NLOS model: its fixes carry no channel, so no link legend, no NLOS
    // counts and no links drawn, even for the selected tag (tests/web/nlos_links.mjs has the rest)
    const channel = await page.evaluate(() => ({
      legend: !document.querySelector("#link-controls").hidden,
      counted: document.querySelectorAll("#tag-list li[data-nlos], #tag-list li[data-diagnostics]").length,
      plan: document.querySelector("#plan").dataset.links,
      elevation: document.querySelector("#elevation").dataset.links,
    }));
    check(
      !channel.legend && channel.counted === 0 && channel.plan === "[]" && channel.elevation === "[]",
      `no channel in the fixes: no link legend, no NLOS counts, no links (${JSON.stringify(channel)})`,
    );
    await page.waitForTimeout(1100);
    check(
      pageErrors.length === 0,
      `no script errors on the page${pageErrors.length ? `: ${pageErrors.join("; ")}` : ""}`,
    );
    fs.mkdirSync(args.out, { recursive: true });
    const shot = path.join(args.out, "web-view.png");
    await page.screenshot({ path: shot });
    log(`screenshot ${shot}`);
    if (args.updateDoc) {
      fs.copyFileSync(shot, path.join(repo, "docs/img/web-view.png"));
      log("copied to docs/img/web-view.png");
    }
  } finally {
    if (context) await context.close();
    await stopServer(server?.child);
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
