// The browser test of `bcurve display` (docs/display.md): brakecurved replays
// the bundled demo's approach (log 111 s .. 123 s) in real time onto loopback
// DDS in a domain of its own, `bcurve display` subscribes, Debian's chromium
// opens the page. Asserted through the DOM:
//  * the DMI's supervision status passes normal, indication, overspeed,
//    warning, intervention in this order;
//  * every displayed speed (whole km/h) and target distance (10 m steps)
//    is the daemon's record's value of the displayed cycle or of a cycle
//    next to it (one cycle of tolerance), and the page showed at least 90 %
//    of the recorded cycles (none lost on the way);
//  * when the daemon stops, the page shows the stale state within 1 s of the
//    last sample and no speed any more;
//  * the engineering view draws every target's curves, the TrackProfile's
//    MRSP and the front's confidence band, with a legend of every style.
// Screenshots of each status and of the stale state go to OUTDIR.
// Usage: node display.test.js BRAKECURVED BCURVE SOURCE_DIR DOMAIN OUTDIR
// Exit 0 pass, 1 fail, 77 skipped (no chromium or no node_modules).
"use strict";

const fs = require("fs");
const path = require("path");
const H = require("./harness.js");

const [, , DAEMON, BCURVE, SRC, DOMAIN, OUTDIR] = process.argv;
const STATUSES = ["normal", "indication", "overspeed", "warning", "intervention"];
const STALE_LIMIT_MS = 1000;

let pass = 0, fail = 0;
const ok = (m) => { pass++; console.log("ok - " + m); };
const bad = (m) => { fail++; console.log("FAIL - " + m); };

async function main() {
  const why = H.missing();
  if (why) { console.log("SKIP: " + why); process.exit(77); }
  fs.mkdirSync(OUTDIR, { recursive: true });
  const { dir, env, demo, page, close } = await H.openDemoPage("browser", SRC, BCURVE, DOMAIN, 111, 123);
  const record = path.join(dir, "record.jsonl");
  try {
    // Every DOM update of the DMI, as the page shows it.
    await page.evaluate(() => {
      window.__obs = [];
      window.__feed = [];
      const dmi = document.getElementById("dmi");
      new MutationObserver(() => {
        const dist = document.getElementById("target-distance-digits").textContent;
        window.__obs.push({ cycle: Number(dmi.getAttribute("data-cycle")), status: dmi.getAttribute("data-status"),
                            speed: document.getElementById("speed-digits").textContent, dist,
                            t: performance.now() });
      }).observe(dmi, { attributes: true, attributeFilter: ["data-cycle"] });
      new MutationObserver(() => {
        window.__feed.push({ state: document.body.getAttribute("data-feed"), t: performance.now(),
                             speed: document.getElementById("speed-digits").textContent });
      }).observe(document.body, { attributes: true, attributeFilter: ["data-feed"] });
    });
    const daemon = H.run(DAEMON, ["--config", demo.conf, "--replay", demo.log, "--record", record], env);
    // Screenshot each status as it first appears.
    const shot = new Set();
    let done = false;
    daemon.then(() => { done = true; });
    while (!done) {
      const st = await page.evaluate(() => document.getElementById("dmi").getAttribute("data-status"));
      if (STATUSES.includes(st) && !shot.has(st)) {
        shot.add(st);
        await page.screenshot({ path: path.join(OUTDIR, `display-${st}.png`) });
      }
      await new Promise((r) => setTimeout(r, 50));
    }
    const d = await daemon;
    if (d.code === 0) ok("the daemon replayed the approach in real time"); else bad(`daemon exit ${d.code}: ${d.stderr}`);
    await new Promise((r) => setTimeout(r, 1500));
    await page.screenshot({ path: path.join(OUTDIR, "display-stale.png") });
    const obs = await page.evaluate(() => window.__obs);
    const feed = await page.evaluate(() => window.__feed);

    // 1. status order
    const seq = [];
    for (const o of obs) if (seq[seq.length - 1] !== o.status) seq.push(o.status);
    let k = 0;
    for (const s of seq) if (s === STATUSES[k]) k++;
    if (k === STATUSES.length) ok("the DMI status passes " + STATUSES.join(", ") + " (seen: " + seq.join(" ") + ")");
    else bad("status sequence " + seq.join(" ") + " lacks " + STATUSES.slice(k).join(", ") + " in order");
    for (const s of STATUSES) if (!shot.has(s)) bad("no screenshot of " + s);

    // 2. values against the record, one cycle of tolerance
    const rec = H.readRecord(record);
    const kmh = (r) => (r.v_est_mps == null ? "" : String(Math.round(r.v_est_mps * 3.6)));
    const dist = (r) => (r.target_distance_m == null || r.monitoring === "CSM" ? ""
      : String(Math.max(0, Math.round(r.target_distance_m / 10) * 10)));
    let speedBad = 0, distBad = 0, distShown = 0;
    const firstBad = [];
    for (const o of obs) {
      const near = [o.cycle - 1, o.cycle, o.cycle + 1].map((c) => rec.get(c)).filter(Boolean);
      if (!near.some((r) => kmh(r) === o.speed)) { speedBad++; if (firstBad.length < 3) firstBad.push(o); }
      if (o.dist !== "") distShown++;
      if (!near.some((r) => dist(r) === o.dist)) { distBad++; if (firstBad.length < 3) firstBad.push(o); }
    }
    if (obs.length && speedBad === 0) ok(`displayed speed = record's within one cycle (${obs.length} updates)`);
    else bad(`${speedBad} of ${obs.length} displayed speeds differ from the record: ${JSON.stringify(firstBad)}`);
    if (distShown > 20 && distBad === 0) ok(`displayed target distance = record's within one cycle (${distShown} shown)`);
    else bad(`${distBad} displayed target distances differ (${distShown} shown): ${JSON.stringify(firstBad)}`);
    const cycles = new Set(obs.map((o) => o.cycle));
    if (cycles.size >= 0.9 * rec.size) ok(`the page showed ${cycles.size} of ${rec.size} recorded cycles`);
    else bad(`the page showed only ${cycles.size} of ${rec.size} recorded cycles`);

    // 3. stale within 1 s of the last sample, no speed shown then
    const last = obs.length ? obs[obs.length - 1].t : 0;
    const stale = feed.find((f) => f.t > last && (f.state === "stale" || f.state === "disconnected"));
    if (stale && stale.state === "stale" && stale.t - last <= STALE_LIMIT_MS && stale.speed === "")
      ok(`stale state ${(stale.t - last).toFixed(0)} ms after the last sample, no speed shown`);
    else bad("no stale state within 1 s of the last sample: " + JSON.stringify({ last, feed }));
    const overlay = await page.evaluate(() => getComputedStyle(document.getElementById("stale-overlay")).display);
    if (overlay !== "none") ok("the stale overlay is visible"); else bad("stale overlay hidden");

    // 4. the engineering view: every target's curves, the MRSP of the
    // TrackProfile (the demo's 100 km/h from 0 m, 40 km/h from 3000 m), the
    // front's confidence band
    const eng = await page.evaluate(() => {
      const S = window.bcDisplay;
      const groups = [...document.querySelectorAll("#eng g.target")];
      return {
        targets: S.curves ? S.curves.targets.length : 0,
        drawn: groups.map((g) => [...g.querySelectorAll("polyline")].map((p) => p.getAttribute("data-curve")).sort()),
        mrsp: S.track ? S.track.mrsp.map((m) => [m.from_m, Math.round(m.speed_mps * 3.6)]) : null,
        band: Number(document.getElementById("eng-front-band").getAttribute("width")),
        legend: document.getElementById("eng-legend").textContent,
      };
    });
    const everyTarget = eng.targets > 0 && eng.drawn.length === eng.targets &&
      eng.drawn.every((c) => ["EBD", "EBI", "I", "P", "W"].every((k) => c.includes(k)));
    if (everyTarget) ok(`engineering view: ${eng.targets} targets, each with EBD EBI W P I (${JSON.stringify(eng.drawn)})`);
    else bad("engineering view curves: " + JSON.stringify(eng));
    if (JSON.stringify(eng.mrsp) === JSON.stringify([[0, 100], [3000, 40]])) ok("the TrackProfile's MRSP: 100 km/h from 0 m, 40 km/h from 3000 m");
    else bad("MRSP " + JSON.stringify(eng.mrsp));
    if (eng.band > 0 && ["EBD", "SBD", "EBI", "SBI1", "W", "P", "I", "MRSP", "release speed", "confidence interval"].every((k) => eng.legend.includes(k)))
      ok("the front's confidence band is drawn and the legend names every curve");
    else bad("band " + eng.band + ", legend " + eng.legend);
  } finally {
    await close();
  }
  console.log(`${pass} passed, ${fail} failed`);
  process.exit(fail === 0 ? 0 : 1);
}

main().catch((e) => { console.log("FAIL - " + (e.stack || e)); process.exit(1); });
