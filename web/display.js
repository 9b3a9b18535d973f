// The feed of the display (docs/display.md): Server-Sent Events from
// /events, one event per sample named by its topic, data one JSON line.
// Keeps the state (curves, track, the latest limits), draws the DMI and
// engineering views, and decides the feed state:
//   live          a SupervisionLimits sample arrived within STALE_MS;
//   stale         the server is there (heartbeats) but no limits for STALE_MS:
//                 the daemon stopped publishing or the record ended;
//   disconnected  no event at all (not even the server's 250 ms heartbeat)
//                 for STALE_MS, or the event stream failed.
// In both last states nothing of the old sample stays on the DMI.
"use strict";

(() => {
  // The daemon publishes every cycle (100 ms in the demo) and offers a
  // 500 ms deadline on SupervisionLimits (docs/dds.md): beyond it the
  // sample is not current. Checked every 100 ms: stale shows within 0.6 s.
  const STALE_MS = 500, CHECK_MS = 100;
  const S = { curves: null, track: null, lim: null, lastLimits: 0, lastEvent: 0, feed: "waiting",
              errored: false, updates: 0 };
  window.bcDisplay = S; // for the browser test and the latency benchmark

  const $ = (id) => document.getElementById(id);

  function setFeed(state, detail) {
    if (S.feed === state) {
      if (state !== "live") $("stale-detail").textContent = detail || "";
      return;
    }
    S.feed = state;
    document.body.setAttribute("data-feed", state);
    const f = $("feed-state");
    f.setAttribute("data-state", state);
    f.textContent = { live: "live", stale: "STALE: no samples", disconnected: "DISCONNECTED",
                      waiting: "waiting for samples" }[state];
    if (state !== "live") {
      DMI.blank(state === "waiting" ? "" : state.toUpperCase());
      $("stale-title").textContent = state === "waiting" ? "WAITING FOR DATA" : "NO CURRENT DATA";
      $("stale-detail").textContent = detail || "";
    } else {
      DMI.unblank();
    }
  }

  function vmaxKmh() {
    let v = 0;
    for (const m of (S.track && S.track.mrsp) || []) v = Math.max(v, m.speed_mps * 3.6);
    return v || 140;
  }

  let needRebuild = true;
  function onLimits(lim) {
    const first = !S.lim;
    S.lim = lim;
    S.lastLimits = performance.now();
    if (S.feed !== "live") setFeed("live");
    if (first || needRebuild || (S.curves && lim.curves_version !== S.builtVersion)) {
      DMI.drawDial(vmaxKmh());
      ENG.rebuild(S.curves, S.track, lim);
      S.builtVersion = lim.curves_version;
      needRebuild = false;
    }
    DMI.update(lim, S.track);
    ENG.moveFront(lim);
    $("cycle").textContent = String(lim.cycle);
    $("train-id").textContent = lim.train_id;
    S.updates++;
    S.lastUpdate = { cycle: lim.cycle, wall_ms: performance.timeOrigin + performance.now(),
                     source_time_ns: lim.source_time_ns };
    if (S.onUpdate) S.onUpdate(S.lastUpdate);
  }

  function handle(topic, data) {
    S.lastEvent = performance.now();
    let o;
    try { o = JSON.parse(data); } catch (e) { return; }
    switch (topic) {
      case "SupervisionLimits": onLimits(o); break;
      case "BrakingCurves":
        S.curves = o;
        needRebuild = true;
        $("model").textContent = `model ${o.model_source}` +
          (o.confidence_level_pct != null ? `, ${o.confidence_level_pct} %` : "");
        break;
      case "TrackProfile": S.track = o; needRebuild = true; break;
      case "MovementAuthority": S.ma = o; break;
      case "Health": S.health = o; break;
      case "SpeedPosition": S.speed = o; break;
      case "display":
        S.server = o;
        $("source").textContent = o.source + (o.ended ? " (ended)" : "");
        break;
    }
  }

  function check() {
    const now = performance.now();
    if (S.errored || (S.lastEvent && now - S.lastEvent > STALE_MS)) {
      setFeed("disconnected", "the display server does not answer");
      return;
    }
    if (S.lim && now - S.lastLimits > STALE_MS) {
      const age = ((now - S.lastLimits) / 1000).toFixed(1);
      setFeed("stale", `last supervision sample (cycle ${S.lim.cycle}) ${age} s ago`);
    }
  }

  function connect() {
    const es = new EventSource("events");
    const topics = ["SupervisionLimits", "BrakingCurves", "TrackProfile", "MovementAuthority",
                    "Health", "SpeedPosition", "display"];
    for (const t of topics) es.addEventListener(t, (ev) => handle(t, ev.data));
    es.onopen = () => { S.errored = false; };
    es.onerror = () => { S.errored = true; check(); }; // EventSource reconnects by itself
  }

  DMI.drawDial(140);
  setFeed("waiting");
  connect();
  setInterval(check, CHECK_MS);
})();
