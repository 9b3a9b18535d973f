// bench-display: publication -> page update latency of `bcurve display`,
// through the browser (docs/display.md). brakecurved replays the demo's
// approach (log 100 s .. 125 s, 250 cycles) in real time onto loopback DDS;
// `bcurve display` forwards every SupervisionLimits sample; Debian's
// chromium (playwright-core, tests/browser) shows the page. Per sample:
// latency = the page's next animation frame after its DOM update (the
// update is painted) minus the sample's DDS source timestamp (taken by the
// daemon's writer at dds_write), both on this machine's wall clock.
// Prints name: value lines; target display_latency_ms_p99 <= 100.
// Usage: node bench/display-latency.js BRAKECURVED BCURVE [DOMAIN]
// (run it in `unshare -n` with lo up on a shared machine). Exit 0, 1 setup
// failed, 77 no chromium or playwright-core.
"use strict";

const path = require("path");
const SRC = path.resolve(__dirname, "..");
const H = require(path.join(SRC, "tests", "browser", "harness.js"));

const [, , DAEMON, BCURVE, DOMAIN = "121"] = process.argv;

async function main() {
  const why = H.missing();
  if (why) { console.log("SKIP: " + why); process.exit(77); }
  const { env, demo, page, close } = await H.openDemoPage("bench-display", SRC, BCURVE, DOMAIN, 100, 125);
  try {
    await page.evaluate(() => {
      window.__lat = [];
      window.__dom = [];
      window.bcDisplay.onUpdate = (u) => {
        const src_ms = u.source_time_ns / 1e6;
        window.__dom.push(u.wall_ms - src_ms);
        requestAnimationFrame(() => window.__lat.push(performance.timeOrigin + performance.now() - src_ms));
      };
    });
    const d = await H.run(DAEMON, ["--config", demo.conf, "--replay", demo.log], env);
    if (d.code !== 0) throw new Error(`brakecurved exit ${d.code}: ${d.stderr}`);
    await new Promise((r) => setTimeout(r, 300));
    const lat = (await page.evaluate(() => window.__lat)).sort((a, b) => a - b);
    const dom = (await page.evaluate(() => window.__dom)).sort((a, b) => a - b);
    const f = (x) => x.toFixed(1);
    console.log(`display_latency_updates: ${lat.length}`);
    console.log(`display_latency_ms_median: ${f(H.quantile(lat, 0.5))}`);
    console.log(`display_latency_ms_p99: ${f(H.quantile(lat, 0.99))}`);
    console.log(`display_latency_ms_max: ${f(lat[lat.length - 1])}`);
    console.log(`display_dom_update_ms_p99: ${f(H.quantile(dom, 0.99))}`);
    console.log(`display_latency_target_ms_p99: 100 (${H.quantile(lat, 0.99) <= 100 ? "met" : "NOT met"})`);
  } finally {
    await close();
  }
}

main().catch((e) => { console.error("bench-display: " + (e.stack || e)); process.exit(1); });
