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

/**
 * The site of a second demo as the page gets it: floors 0, 1, 2 and 9 named (3 keeps the server's
 * name "3", which is its index) and a zone on the top floor only, to check names and zone dimming.
 */
const FLOOR_NAMES = { 0: "ground", 1: "first", 2: "second", 9: "roof" };
async function renameFloors(route) {
  const res = await route.fetch();
  const site = await res.json();
  for (const fl of site.floors) if (FLOOR_NAMES[fl.index]) fl.name = FLOOR_NAMES[fl.index];
  site.zones = withRoofDeck(site.zones);
  await route.fulfill({ response: res, json: site });
}
/** The roof deck, in the box form older servers sent (the view still reads it), added to a zone list. */
const withRoofDeck = (zones) => [...(zones || []), { name: "roof deck", min: [15, 15, 27], max: [45, 45, 30] }];
async function addRoofDeck(route) {
  const res = await route.fetch();
  await route.fulfill({ response: res, json: withRoofDeck(await res.json()) });
}

/** A step a trail must not draw: more than a floor (3 m) up or down, or 6 m across, within 1 s. */
const impossibleStep = (p, q) => q[0] - p[0] < 1 && (Math.abs(q[3] - p[3]) > 3 || Math.hypot(q[1] - p[1], q[2] - p[2]) > 6);

/**
 * A second, fast demo (100 s cycle at speed 8: FF6 lost from 70 s, i.e. 9 s in; the loop back to
 * the stairwell 12.5 s in) with floor names: checks floor names, zone dimming, that a lost tag's age
 * agrees between the list, the plan and its alert, and that no trail joins a cycle's end to the next
 * cycle's start while stair climbing stays one line. About 15 s.
 */
async function loopPhase(rtls, context) {
  const args = ["serve", "--demo", "--listen", "127.0.0.1:0", "--history", "none", "--duration", "100", "--speed", "8"];
  const server = startServer(rtls, args);
  const page = await context.newPage();
  try {
    const pageErrors = [];
    page.on("pageerror", (e) => pageErrors.push(e.message));
    await page.route("**/api/site", renameFloors);
    await page.route("**/api/zones", addRoofDeck);
    await page.goto(await server.url);
    await page.waitForSelector('#status[data-state="live"]', { timeout: 15000 });
    await page.waitForSelector("#tag-list li[data-tag]", { timeout: 15000 });
    await page.waitForTimeout(600);

    // floor names: buttons, the elevation's labels, the tag list's badges
    const names = await page.evaluate(() => ({
      buttons: Object.fromEntries(
        [...document.querySelectorAll("#floor-select button[data-floor]")].map((b) => [b.dataset.floor, b.firstChild.textContent]),
      ),
      elevation: JSON.parse(document.querySelector("#elevation").dataset.floors || "[]"),
    }));
    check(
      names.buttons["0"] === "0 · ground" && names.buttons["9"] === "9 · roof" && names.buttons["3"] === "3",
      `floor buttons carry the names (${Object.values(names.buttons).join(" | ")})`,
    );
    const elev = new Map(names.elevation.map((l) => [l.floor, l.text]));
    check(
      elev.get(0) === "0 · ground" && elev.get(2) === "2 · second" && elev.get(3) === "3",
      `elevation floor labels carry the names (${names.elevation.map((l) => l.text).join(" | ")})`,
    );
    let badges = [];
    for (let i = 0; i < 20; i++) {
      badges = await page.$$eval("#tag-list li[data-tag]", (lis) =>
        lis.map((li) => ({ floor: li.dataset.floor, b: li.querySelector(".floor b").textContent, name: li.querySelector(".floor .name").textContent })),
      );
      if (badges.some((x) => FLOOR_NAMES[x.floor])) break;
      await page.waitForTimeout(250);
    }
    check(
      badges.some((x) => FLOOR_NAMES[x.floor]) &&
        badges.every((x) => x.b === x.floor && x.name === (FLOOR_NAMES[x.floor] || "")),
      `tag badges show the floor's number and name (${badges.map((x) => `${x.b}${x.name ? ` ${x.name}` : ""}`).join(", ")})`,
    );

    // zones: on floor 0 the roof-deck zone (27…30 m) is dimmed, the building (0…30 m) is not
    await page.click('#floor-select button[data-floor="0"]');
    await page.waitForTimeout(300);
    const zones = JSON.parse((await page.getAttribute("#plan", "data-zones")) || "[]");
    const dim = Object.fromEntries(zones.map((z) => [z.name, z.dim]));
    check(dim.building === false && dim["roof deck"] === true, `zones dimmed by floor height (${JSON.stringify(dim)})`);
    await page.click('#floor-select button[data-floor="all"]');

    // the lost tag: the same age in the list, on the plan and in its alert
    const lostSel = '#alerts li[data-kind="lost"][data-active="true"]';
    await page.waitForSelector(lostSel, { timeout: 30000 });
    await page.waitForTimeout(500);
    const seen = await page.evaluate((sel) => {
      const li = document.querySelector(sel);
      const id = li.dataset.tag;
      const row = document.querySelector(`#tag-list li[data-tag="${id}"]`);
      const label = JSON.parse(document.querySelector("#plan").dataset.labels || "[]").find((l) => l.tag === id);
      return { id, alert: Number(li.dataset.age), list: Number(row?.dataset.age), plan: label?.age, text: li.querySelector(".dur").textContent };
    }, lostSel);
    check(
      seen.list > 1 && Math.abs(seen.alert - seen.list) <= 0.6 && Math.abs(seen.plan - seen.list) <= 0.6,
      `lost ${seen.id}: list ${seen.list} s, plan ${seen.plan} s, alert ${seen.alert} s ("${seen.text}")`,
    );

    // the loop: trails broken at the jump back to the stairwell, never joined across it
    let jumpBreak = null,
      climbing = null,
      bad = null;
    for (let i = 0; i < 40 && !(jumpBreak && climbing); i++) {
      const trails = JSON.parse((await page.getAttribute("#plan", "data-trails")) || "[]");
      for (const { tag, segments } of trails) {
        segments.forEach((seg, k) => {
          for (let j = 1; j < seg.length; j++) if (impossibleStep(seg[j - 1], seg[j])) bad ||= { tag, p: seg[j - 1], q: seg[j] };
          const zs = seg.map((p) => p[3]);
          if (Math.max(...zs) - Math.min(...zs) > 4) climbing ||= { tag, n: seg.length, dz: Math.max(...zs) - Math.min(...zs) };
          const next = segments[k + 1];
          if (next && seg.length && next.length) {
            const p = seg[seg.length - 1],
              q = next[0];
            if (impossibleStep(p, q)) jumpBreak ||= { tag, from: p, to: q };
          }
        });
      }
      if (bad) break;
      await page.waitForTimeout(500);
    }
    check(!bad, `no trail segment joins an impossible step${bad ? `: ${JSON.stringify(bad)}` : ""}`);
    check(Boolean(jumpBreak), `the loop's jump breaks a trail (${JSON.stringify(jumpBreak)})`);
    check(Boolean(climbing), `stair climbing stays one trail segment (${JSON.stringify(climbing)})`);
    check(pageErrors.length === 0, `no script errors on the second page${pageErrors.length ? `: ${pageErrors.join("; ")}` : ""}`);
  } finally {
    await page.close();
    await stopServer(server.child);
  }
}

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
    // zones: the demo's site has one ("building", the whole height), drawn on the plan, not dimmed
    const zonesDrawn = JSON.parse((await page.getAttribute("#plan", "data-zones")) || "[]");
    check(
      zonesDrawn.some((z) => z.name === "building" && !z.dim && z.px.length === 4),
      `the site's zone is drawn on the plan (${zonesDrawn.map((z) => `${z.name}${z.dim ? " dim" : ""}`).join(", ")})`,
    );
    // a zone added at run time (PUT /api/zones/<name>) is drawn as its polygon within one poll (2 s)
    if (!args.url) {
      const polygon = [[20, 20], [30, 20], [32, 28], [25, 34], [18, 28]];
      const put = await fetch(new URL("api/zones/landing", url), { method: "PUT", body: JSON.stringify({ polygon, floor: 3 }) });
      check(put.status === 201, `PUT /api/zones/landing answers 201 (${put.status}: ${await put.text()})`);
      let landing;
      for (let i = 0; i < 20 && !landing; i++) {
        await page.waitForTimeout(250);
        landing = JSON.parse((await page.getAttribute("#plan", "data-zones")) || "[]").find((z) => z.name === "landing");
      }
      check(landing?.px.length === 5, `a zone PUT at run time is drawn as its polygon (${JSON.stringify(landing)})`);
    }
    // ages: the plan's labels and the tag list give every tag the same age
    const ages = await page.evaluate(() => ({
      list: [...document.querySelectorAll("#tag-list li[data-tag]")].map((li) => [li.dataset.tag, Number(li.dataset.age)]),
      plan: JSON.parse(document.querySelector("#plan").dataset.labels || "[]"),
    }));
    const planAge = new Map(ages.plan.map((l) => [l.tag, l.age]));
    check(
      ages.list.length > 0 && ages.list.every(([id, a]) => Math.abs(a - planAge.get(id)) <= 0.6),
      `plan and list ages agree (${ages.list.map(([id, a]) => `${id} ${a}/${planAge.get(id)}`).join(" ")} s)`,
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
    if (!args.url) await loopPhase(args.rtls, context);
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
