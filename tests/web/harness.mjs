// What the browser tests of the web view share: playwright-core from web/node_modules, Debian's
// headless Chromium, an `rtls serve` on a free loopback port serving this checkout's web/, logging
// and checks. Not a test by itself.

import { spawn } from "node:child_process";
import fs from "node:fs";
import { createRequire } from "node:module";
import path from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";

export const SKIP = 77;
export const CHROMIUM = process.env.RTLS_CHROMIUM || "/usr/bin/chromium";
export const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "../..");
const started = Date.now();

export const log = (...m) => console.log(`[${((Date.now() - started) / 1000).toFixed(1)} s]`, ...m);

export function check(cond, what) {
  if (!cond) throw new Error(`check failed: ${what}`);
  log(`ok: ${what}`);
}

/** playwright-core, or null (after saying why) when it or Chromium is missing: the caller exits 77. */
export async function loadPlaywright() {
  const req = createRequire(path.join(repo, "web/package.json"));
  let entry;
  try {
    entry = req.resolve("playwright-core");
  } catch {
    console.log("skipped: web/node_modules/playwright-core is missing (run scripts/setup.sh)");
    return null;
  }
  if (!fs.existsSync(CHROMIUM)) {
    console.log(`skipped: ${CHROMIUM} is missing (Debian package chromium; scripts/setup.sh installs it)`);
    return null;
  }
  return (await import(pathToFileURL(entry).href)).default;
}

/**
 * `rtls <args>` (a serve command listening on port 0), serving this checkout's web/. Returns the child
 * and a promise of the URL it prints in its "listening on" line.
 */
export function startServer(rtls, args, opts = {}) {
  log(`starting ${rtls} ${args.join(" ")}`);
  const env = { ...process.env, RTLS_WEB_ROOT: path.join(repo, "web") };
  const child = spawn(rtls, args, { stdio: ["ignore", "pipe", "pipe"], env, ...opts });
  child.stderr.on("data", (d) => process.stderr.write(`[rtls] ${d}`));
  const url = new Promise((resolve, reject) => {
    let buf = "";
    const timer = setTimeout(
      () => reject(new Error("rtls serve printed no 'listening on' line in 20 s")),
      20000,
    );
    child.stdout.on("data", (d) => {
      buf += d;
      process.stdout.write(`[rtls] ${d}`);
      const m = buf.match(/listening on (https?:\/\/[^\s/]+\/?)/);
      if (m) {
        clearTimeout(timer);
        resolve(m[1].endsWith("/") ? m[1] : `${m[1]}/`);
      }
    });
    child.on("exit", (code, sig) =>
      reject(new Error(`rtls serve exited early (code ${code}, signal ${sig})`)),
    );
    child.on("error", (e) => reject(new Error(`cannot start ${rtls}: ${e.message}`)));
  });
  return { child, url };
}

export async function stopServer(child) {
  if (!child || child.exitCode !== null) return;
  const gone = new Promise((r) => child.once("exit", r));
  child.kill("SIGTERM");
  const t = setTimeout(() => child.kill("SIGKILL"), 5000);
  await gone;
  clearTimeout(t);
}

/** Headless Chromium with its profile in `profile`, 1440 × 900 (extra: more context options). */
export function launchBrowser(pw, profile, extra = {}) {
  return pw.chromium.launchPersistentContext(profile, {
    ...extra,
    executablePath: CHROMIUM,
    headless: true,
    viewport: { width: 1440, height: 900 },
    args: [
      "--headless",
      "--no-sandbox",
      "--disable-gpu",
      "--disable-quic",
      "--no-first-run",
      "--disable-background-networking",
      "--disable-component-update",
      "--disable-sync",
    ],
  });
}
