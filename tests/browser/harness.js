// Shared by the browser test (display.test.js) and the latency benchmark
// (bench/display-latency.js): the bundled demo's approach replayed in real
// time into brakecurved on loopback DDS, `bcurve display` subscribed to it,
// and Debian's /usr/bin/chromium driven by playwright-core (nothing is
// downloaded: the browser is the system's, launched with a fresh profile).
"use strict";

const { spawn } = require("child_process");
const fs = require("fs");
const os = require("os");
const path = require("path");

const CHROMIUM = "/usr/bin/chromium";
const CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                        "--disable-background-networking", "--disable-component-update", "--disable-sync"];

// Why this machine cannot run the browser parts, or null.
function missing() {
  try { fs.accessSync(CHROMIUM, fs.constants.X_OK); } catch (e) { return `${CHROMIUM} not installed`; }
  try { require.resolve("playwright-core"); } catch (e) {
    return "playwright-core not installed (npm ci in tests/browser)";
  }
  return null;
}

function tmpdir(tag) { return fs.mkdtempSync(path.join(os.tmpdir(), `bc-${tag}-`)); }

// The demo configuration with absolute paths and the given domain, and the
// log of the approach between log times from_s and to_s (seconds after
// 1700000000, as scripts/demo-daemon cuts it).
function prepareDemo(srcDir, dir, domain, fromS, toS) {
  const src = path.resolve(srcDir);
  const demo = path.join(src, "sim-feeds", "demo");
  const conf = JSON.parse(fs.readFileSync(path.join(demo, "demo.conf"), "utf8"));
  conf.scenario = path.join(demo, "demo-scenario.json");
  conf.train.file = path.join(src, "sim-feeds", "trains", path.basename(conf.train.file));
  conf.inputs.can.dbc = path.join(src, "sim-feeds", "can", path.basename(conf.inputs.can.dbc));
  const log = path.join(dir, "approach.candump");
  conf.inputs.can.log = log;
  conf.dds.domain = domain;
  const confPath = path.join(dir, "demo.conf");
  fs.writeFileSync(confPath, JSON.stringify(conf, null, 2));
  const lines = fs.readFileSync(path.join(demo, "demo.candump"), "utf8").split("\n").filter((l) => {
    const t = parseFloat(l.slice(1, 18));
    return t >= 1700000000 + fromS && t < 1700000000 + toS;
  });
  fs.writeFileSync(log, lines.join("\n") + "\n");
  return { conf: confPath, log };
}

// A loopback-only Cyclone configuration with a discovery tag of our own.
function ddsEnv(tag) {
  return Object.assign({}, process.env, {
    CYCLONEDDS_URI: "<CycloneDDS><Domain><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>" +
      "<AllowMulticast>false</AllowMulticast></General><Discovery><Tag>" + tag + "-" + process.pid +
      "</Tag><Peers><Peer address=\"127.0.0.1\"/></Peers><ParticipantIndex>auto</ParticipantIndex>" +
      "<MaxAutoParticipantIndex>20</MaxAutoParticipantIndex></Discovery></Domain></CycloneDDS>",
  });
}

// Start `bcurve display` on an ephemeral loopback port; resolves with
// { proc, url } once it prints its address.
function startDisplay(bcurve, args, env) {
  return new Promise((resolve, reject) => {
    const proc = spawn(bcurve, ["display", "--listen", "127.0.0.1:0", ...args], { env, stdio: ["ignore", "pipe", "pipe"] });
    let out = "", err = "";
    const timer = setTimeout(() => reject(new Error("bcurve display did not start: " + err)), 15000);
    proc.stdout.on("data", (d) => {
      out += d;
      const m = out.match(/bcurve display: (http:\/\/\S+)/);
      if (m) { clearTimeout(timer); resolve({ proc, url: m[1], stderr: () => err }); }
    });
    proc.stderr.on("data", (d) => { err += d; });
    proc.on("exit", (code) => { clearTimeout(timer); reject(new Error(`bcurve display exited ${code}: ${err}`)); });
  });
}

function run(cmd, args, env) {
  return new Promise((resolve) => {
    const p = spawn(cmd, args, { env, stdio: ["ignore", "ignore", "pipe"] });
    let err = "";
    p.stderr.on("data", (d) => { err += d; });
    p.on("exit", (code) => resolve({ code, stderr: err }));
  });
}

async function launchBrowser(profileDir) {
  const { chromium } = require("playwright-core");
  const ctx = await chromium.launchPersistentContext(profileDir, {
    executablePath: CHROMIUM, headless: true, args: CHROMIUM_FLAGS, viewport: { width: 1500, height: 790 },
  });
  const page = ctx.pages()[0] || await ctx.newPage();
  return { ctx, page };
}

// The whole set-up: a scratch folder, loopback DDS with a tag of its own,
// the demo's approach between log times fromS and toS on domain, `bcurve
// display` of train demo on it, chromium on the page (loaded). Resolves
// with { dir, env, demo, disp, ctx, page }; close() ends it all.
async function openDemoPage(tag, src, bcurve, domain, fromS, toS) {
  const dir = tmpdir(tag);
  const env = ddsEnv("bc-" + tag);
  const demo = prepareDemo(src, dir, Number(domain), fromS, toS);
  const disp = await startDisplay(bcurve, ["--train-id", "demo", "--domain", String(domain)], env);
  const { ctx, page } = await launchBrowser(path.join(dir, "profile"));
  await page.goto(disp.url);
  await page.waitForSelector("#dmi");
  const close = async () => {
    await ctx.close();
    disp.proc.kill("SIGTERM");
    fs.rmSync(dir, { recursive: true, force: true });
  };
  return { dir, env, demo, disp, ctx, page, close };
}

// The record's SupervisionLimits by cycle.
function readRecord(file) {
  const byCycle = new Map();
  for (const line of fs.readFileSync(file, "utf8").split("\n")) {
    if (!line.includes("\"topic\":\"SupervisionLimits\"")) continue;
    const o = JSON.parse(line);
    byCycle.set(o.cycle, o);
  }
  return byCycle;
}

function quantile(sorted, q) {
  if (!sorted.length) return NaN;
  return sorted[Math.min(sorted.length - 1, Math.ceil(q * sorted.length) - 1)];
}

module.exports = { missing, tmpdir, prepareDemo, ddsEnv, startDisplay, run, launchBrowser, openDemoPage, readRecord,
                   quantile };
