#!/usr/bin/env node
// The web view against a server with TLS and two tokens: the page is opened as https://…/#token=READ
// (a self-signed certificate made here with openssl), goes live with the read token alone, takes the
// token out of its address at once, keeps working after a reload (sessionStorage), and no request
// it makes (page, fetches, WebSocket) carries the token in its URL. A wrong token shows the 401.
//
//   node tests/web/token_tls.mjs --rtls build/bin/rtls [--out build/artifacts]
//
// Exit 77 (skipped) when web/node_modules/playwright-core or /usr/bin/chromium is missing.

import { spawnSync } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { check, launchBrowser, loadPlaywright, log, SKIP, startServer, stopServer } from "./harness.mjs";

function parseArgs(argv) {
  const a = { rtls: null };
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === "--rtls") a.rtls = path.resolve(argv[++i]);
    else if (argv[i] === "--out") i++; // no artifacts of its own
    else throw new Error(`unknown argument ${argv[i]}`);
  }
  if (!a.rtls) throw new Error("give --rtls PATH");
  return a;
}

async function main() {
  const args = parseArgs(process.argv.slice(2));
  const pw = await loadPlaywright();
  if (!pw) process.exit(SKIP);
  const scratch = fs.mkdtempSync(path.join(os.tmpdir(), "rtls-web-tls-"));
  const cert = path.join(scratch, "server.crt");
  const key = path.join(scratch, "server.key");
  const made = spawnSync("openssl", [
    "req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:P-256", "-nodes", "-keyout", key,
    "-out", cert, "-days", "1", "-subj", "/CN=localhost",
  ], { encoding: "utf8" });
  if (made.status !== 0) throw new Error(`openssl req failed: ${made.stderr}`);
  const WRITE = "write-0123456789abcdef";
  const READ = "read-fedcba9876543210";
  fs.writeFileSync(path.join(scratch, "write.token"), `${WRITE}\n`);
  fs.writeFileSync(path.join(scratch, "read.token"), `${READ}\n`);

  const { child, url } = startServer(args.rtls, [
    "serve", "--demo", "--listen", "127.0.0.1:0", "--history", "none", "--speed", "5",
    "--token-file", path.join(scratch, "write.token"), "--read-token-file", path.join(scratch, "read.token"),
    "--tls-cert", cert, "--tls-key", key,
  ], { cwd: scratch });
  let context;
  try {
    const base = await url;
    check(base.startsWith("https://"), `the server says it serves ${base}`);
    context = await launchBrowser(pw, path.join(scratch, "profile"), { ignoreHTTPSErrors: true });
    const page = context.pages()[0] || (await context.newPage());
    const urls = [];
    page.on("request", (r) => urls.push(r.url()));
    page.on("websocket", (ws) => urls.push(ws.url()));
    const pageErrors = [];
    page.on("pageerror", (e) => pageErrors.push(e.message));

    await page.goto(`${base}#token=${READ}`);
    await page.waitForSelector('#status[data-state="live"]', { timeout: 20000 });
    await page.waitForSelector("#tag-list li[data-tag]", { timeout: 20000 });
    check(true, "live over wss:// with the read token");
    const href = await page.evaluate(() => location.href);
    check(!href.includes(READ) && !href.includes("token"), `the address no longer holds the token (${href})`);

    await page.reload();
    await page.waitForSelector('#status[data-state="live"]', { timeout: 20000 });
    await page.waitForSelector("#tag-list li[data-tag]", { timeout: 20000 });
    check(true, "live again after a reload (the tab kept the token)");
    const leaked = urls.filter((u) => u.includes(READ) || u.includes(WRITE));
    check(urls.length > 3, `${urls.length} requests recorded`);
    check(leaked.length === 0, `no request URL carries the token (${leaked.join(", ")})`);
    check(
      urls.some((u) => u.startsWith("wss://")),
      "the WebSocket is wss://",
    );

    // A tag heard with two ranges only gets no fix: the view names it with the reason, from /api/health.
    const posted = await page.evaluate(
      async ([token]) => {
        const body = '{"t":1,"tag":"U9","ranges":[{"anchor":"1","range":5},{"anchor":"2","range":6}]}\n';
        const r = await fetch("/api/ingest", {
          method: "POST",
          body,
          headers: { Authorization: `Bearer ${token}` },
        });
        return r.status;
      },
      [WRITE],
    );
    check(posted === 200, `an epoch of two ranges posted with the write token (${posted})`);
    await page.waitForSelector('#unsolved-list li[data-tag="U9"]', { timeout: 10000 });
    const why = await page.textContent('#unsolved-list li[data-tag="U9"]');
    check(/no fix/.test(why), `the unsolved tag is listed: "${why}"`);

    // A wrong token: the status shows the server's refusal.
    const other = await context.newPage();
    await other.goto(`${base}#token=wrong`);
    await other.evaluate(() => sessionStorage.clear());
    await other.goto(`${base}#token=wrong`);
    await other.waitForSelector('#status[data-state="error"]', { timeout: 20000 });
    const status = await other.textContent("#status");
    check(/unauthori[sz]ed|401/.test(status), `a wrong token is shown: "${status}"`);
    check(pageErrors.length === 0, `no page errors (${pageErrors.join("; ")})`);
  } finally {
    if (context) await context.close();
    await stopServer(child);
  }
  log("passed");
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});
