// The engineering view (docs/display.md): speed against distance with the
// MRSP, every supervised target's curves (EBD, EBI, SBD, SBI1/SBI2, W, P, I
// as BrakingCurves publishes them), the release speed, the estimated front
// with its confidence interval moving along them; and a deceleration
// panel (A_safe, A_expected against speed). Coinciding curves stay apart by
// line style and width (wide translucent decelerations under thin dashed
// limits) and the legend.
"use strict";

const ENG = (() => {
  const SVGNS = SVG.NS; // the legend swatches are SVG elements in HTML
  const KMH = 3.6;
  const W = 820, H = 430, M = { l: 62, r: 18, t: 14, b: 46 };
  const DW = 820, DH = 230, DM = { l: 62, r: 18, t: 12, b: 42 };
  const CURVES = [
    { key: "ebd_m", name: "EBD", stroke: "#c00000", width: 5, dash: "", opacity: 0.45 },
    { key: "ebi_m", name: "EBI", stroke: "#c00000", width: 1.8, dash: "9 4", opacity: 1 },
    { key: "sbd_m", name: "SBD", stroke: "#e07000", width: 4, dash: "", opacity: 0.45 },
    { key: "sbi_m", name: "SBI", stroke: "#e07000", width: 1.8, dash: "6 3", opacity: 1 },
    { key: "w_m", name: "W", stroke: "#9a8600", width: 2, dash: "2 3", opacity: 1 },
    { key: "p_m", name: "P", stroke: "#1050c0", width: 1.6, dash: "", opacity: 1 },
    { key: "i_m", name: "I", stroke: "#606060", width: 1.5, dash: "10 3 2 3", opacity: 1 },
  ];
  let frame = null;      // {x0, x1, v1}
  const trail = [];      // recent (front [m], v [km/h]) of this feed

  const { el, clear, $ } = SVG;

  // Round ticks of 1, 2 or 5 times a power of ten, about n of them.
  function ticks(lo, hi, n) {
    const raw = (hi - lo) / Math.max(1, n);
    const p = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((m) => m * p).find((s) => s >= raw) || 10 * p;
    const out = [];
    for (let i = Math.ceil(lo / step - 1e-9); i * step <= hi + step * 1e-9; i++)
      out.push(Number((i * step).toPrecision(12)));
    return out;
  }

  // The smallest round (1-2-5) tick at or above hi, about n steps from 0.
  function niceMax(hi, n) {
    const t = ticks(0, hi, n), step = t.length > 1 ? t[1] - t[0] : hi;
    return Number((Math.ceil(hi / step - 1e-9) * step).toPrecision(12));
  }

  function axes(svg, box, xr, yr, xTitle, yTitle) {
    const sx = (x) => box.l + (x - xr[0]) / (xr[1] - xr[0]) * (box.w - box.l - box.r);
    const sy = (y) => box.h - box.b - (y - yr[0]) / (yr[1] - yr[0]) * (box.h - box.t - box.b);
    const g = el("g", { class: "axes" }, svg);
    for (const x of ticks(xr[0], xr[1], 10)) {
      el("line", { x1: sx(x), y1: box.t, x2: sx(x), y2: box.h - box.b, class: "grid" }, g);
      const t = el("text", { x: sx(x), y: box.h - box.b + 15, "text-anchor": "middle", class: "tick-label" }, g);
      t.textContent = String(x);
    }
    for (const y of ticks(yr[0], yr[1], 6)) {
      el("line", { x1: box.l, y1: sy(y), x2: box.w - box.r, y2: sy(y), class: "grid" }, g);
      const t = el("text", { x: box.l - 6, y: sy(y) + 4, "text-anchor": "end", class: "tick-label" }, g);
      t.textContent = String(y);
    }
    el("rect", { x: box.l, y: box.t, width: box.w - box.l - box.r, height: box.h - box.t - box.b,
                 fill: "none", class: "axis" }, g);
    const xt = el("text", { x: (box.l + box.w - box.r) / 2, y: box.h - 8, "text-anchor": "middle", class: "axis-title" }, g);
    xt.textContent = xTitle;
    const yt = el("text", { x: 12, y: (box.t + box.h - box.b) / 2, "text-anchor": "middle", class: "axis-title",
                            transform: `rotate(-90 12 ${(box.t + box.h - box.b) / 2})` }, g);
    yt.textContent = yTitle;
    return { sx, sy };
  }

  function polyline(parent, pts, style, extra) {
    if (pts.length < 2) return null;
    return el("polyline", Object.assign({
      points: pts.map((p) => p[0].toFixed(1) + "," + p[1].toFixed(1)).join(" "),
      fill: "none", stroke: style.stroke, "stroke-width": style.width,
      "stroke-dasharray": style.dash || "", "stroke-opacity": style.opacity ?? 1,
      "stroke-linejoin": "round",
    }, extra || {}), parent);
  }

  function legend(items) {
    const box = $("eng-legend");
    box.textContent = "";
    for (const it of items) {
      const span = document.createElement("span");
      const s = document.createElementNS(SVGNS, "svg");
      s.setAttribute("width", "34");
      s.setAttribute("height", "10");
      el("line", { x1: 1, y1: 5, x2: 33, y2: 5, stroke: it.stroke, "stroke-width": it.width,
                   "stroke-dasharray": it.dash || "", "stroke-opacity": it.opacity ?? 1 }, s);
      span.appendChild(s);
      span.appendChild(document.createTextNode(it.name));
      box.appendChild(span);
    }
  }

  // Rebuild the static layer: axes, MRSP, curves, release speed. mrdt: the
  // index of the most restrictive target (drawn opaque, the others faded).
  function rebuild(curves, track, lim) {
    const svg = $("eng");
    clear(svg);
    const targets = (curves && curves.targets) || [];
    let x1 = 0, vmax = 0;
    if (track) {
      x1 = Math.max(x1, (track.svl_m ?? track.eoa_m ?? 0) + 150);
      for (const m of track.mrsp || []) vmax = Math.max(vmax, m.speed_mps * KMH);
    }
    for (const t of targets) x1 = Math.max(x1, t.location_m + 150);
    const front = lim ? (lim.d_est_front_m ?? lim.front_m) : null;
    let x0 = 0;
    if (front != null) { x0 = Math.min(x0, front - 100); x1 = Math.max(x1, front + 200); }
    if (lim && lim.v_est_mps != null) vmax = Math.max(vmax, lim.v_est_mps * KMH);
    if (!(vmax > 0)) vmax = 100;
    if (!(x1 > x0)) x1 = x0 + 1000;
    const v1 = niceMax(vmax * 1.1, 6);
    frame = { x0, x1, v1 };
    const { sx, sy } = axes(svg, { l: M.l, r: M.r, t: M.t, b: M.b, w: W, h: H }, [x0, x1], [0, v1],
                            "location along the track [m]", "speed [km/h]");
    frame.sx = sx;
    frame.sy = sy;
    const clipId = "eng-clip";
    const defs = el("defs", {}, svg);
    const cp = el("clipPath", { id: clipId }, defs);
    el("rect", { x: M.l, y: M.t, width: W - M.l - M.r, height: H - M.t - M.b }, cp);
    const plot = el("g", { "clip-path": `url(#${clipId})` }, svg);
    const mrdt = lim ? lim.mrdt_index : -1;
    targets.forEach((t, i) => {
      const g = el("g", { class: "target", "data-kind": t.kind, opacity: i === mrdt || mrdt < 0 ? 1 : 0.4 }, plot);
      for (const c of CURVES) {
        const pts = [];
        for (const p of t.points) {
          const d = p[c.key];
          if (d == null || !Number.isFinite(d)) continue;
          pts.push([sx(t.location_m - d), sy(p.v_mps * KMH)]);
        }
        polyline(g, pts, c, { "data-curve": c.name });
      }
    });
    if (track) {
      const pts = [];
      const mr = track.mrsp || [];
      for (let i = 0; i < mr.length; i++) {
        const a = Math.max(x0, mr[i].from_m), b = i + 1 < mr.length ? mr[i + 1].from_m : x1;
        pts.push([sx(a), sy(mr[i].speed_mps * KMH)], [sx(b), sy(mr[i].speed_mps * KMH)]);
      }
      polyline(plot, pts, { stroke: "#000", width: 2.2 }, { id: "eng-mrsp" });
      for (const [loc, name] of [[track.eoa_m, "EoA"], [track.svl_m, "SvL"]]) {
        if (loc == null) continue;
        el("line", { x1: sx(loc), y1: M.t, x2: sx(loc), y2: H - M.b, stroke: "#800", "stroke-width": 1.2,
                     "stroke-dasharray": name === "SvL" ? "3 3" : "" }, plot);
        const t = el("text", { x: sx(loc) + 3, y: M.t + (name === "SvL" ? 26 : 12), class: "tick-label" }, plot);
        t.textContent = name;
      }
    }
    if (lim && lim.v_release_mps != null && track && track.eoa_m != null) {
      const vr = lim.v_release_mps * KMH;
      el("line", { id: "eng-release", x1: sx(track.eoa_m - 400), y1: sy(vr), x2: sx(track.svl_m ?? track.eoa_m),
                   y2: sy(vr), stroke: "#008040", "stroke-width": 1.8, "stroke-dasharray": "4 4" }, plot);
    }
    el("rect", { id: "eng-front-band", x: 0, y: M.t, width: 0, height: H - M.t - M.b, fill: "#3080ff", "fill-opacity": 0.18 }, plot);
    el("line", { id: "eng-front", x1: 0, y1: M.t, x2: 0, y2: H - M.b, stroke: "#3060d0", "stroke-width": 1.2 }, plot);
    el("polyline", { id: "eng-trail", points: trail.map((p) => sx(p[0]).toFixed(1) + "," + sy(p[1]).toFixed(1)).join(" "), fill: "none",
                     stroke: "#3060d0", "stroke-width": 1.2 }, plot);
    el("circle", { id: "eng-front-dot", cx: -10, cy: -10, r: 5, fill: "#3060d0" }, plot);
    const lbl = el("text", { id: "eng-front-label", x: 0, y: 0, class: "tick-label" }, plot);
    lbl.textContent = "";
    legend(CURVES.map((c) => c.name === "SBI" ? Object.assign({}, c, { name: "SBI1 (EoA) / SBI2" }) : c).concat([
      { name: "MRSP", stroke: "#000", width: 2.2 },
      { name: "release speed", stroke: "#008040", width: 1.8, dash: "4 4" },
      { name: "front, confidence interval", stroke: "#3060d0", width: 1.2 },
    ]));
    rebuildDecel(targets, mrdt);
  }

  function moveFront(lim) {
    if (!frame) return;
    const front = lim.d_est_front_m ?? lim.front_m;
    if (front == null || lim.v_est_mps == null) return;
    const { sx, sy } = frame;
    const lo = lim.d_min_safe_front_m ?? front, hi = lim.d_max_safe_front_m ?? front;
    const band = $("eng-front-band");
    band.setAttribute("x", sx(lo));
    band.setAttribute("width", Math.max(1, sx(hi) - sx(lo)));
    const line = $("eng-front");
    line.setAttribute("x1", sx(front));
    line.setAttribute("x2", sx(front));
    const v = lim.v_est_mps * KMH;
    const dot = $("eng-front-dot");
    dot.setAttribute("cx", sx(front));
    dot.setAttribute("cy", sy(v));
    // the path travelled: one point appended per sample (no re-serialisation)
    const tr = $("eng-trail"), pt = $("eng").createSVGPoint();
    pt.x = sx(front);
    pt.y = sy(v);
    tr.points.appendItem(pt);
    if (tr.points.numberOfItems > 6000) tr.points.removeItem(0);
    trail.push([front, v]);
    if (trail.length > 6000) trail.shift();
    const lbl = $("eng-front-label");
    lbl.setAttribute("x", sx(front) + 6);
    lbl.setAttribute("y", sy(v) - 8);
    lbl.textContent = `${front.toFixed(0)} m (${lo.toFixed(0)}..${hi.toFixed(0)}), ${v.toFixed(1)} km/h`;
  }

  // A deceleration between sampled speeds of a distance curve: the curve's
  // own (v2^2 - v1^2) / (2 (d2 - d1)), at the interval's mid speed.
  function decelOf(points, key) {
    const out = [];
    for (let i = 1; i < points.length; i++) {
      const a = points[i - 1], b = points[i];
      const da = a[key], db = b[key];
      if (da == null || db == null || !(db > da)) continue;
      out.push([(a.v_mps + b.v_mps) / 2 * KMH, (b.v_mps * b.v_mps - a.v_mps * a.v_mps) / (2 * (db - da))]);
    }
    return out;
  }

  function rebuildDecel(targets, mrdt) {
    const svg = $("decel");
    clear(svg);
    // A_safe: the EBD of the most restrictive target; A_expected: the SBD,
    // which only an EoA or LOA target has (SUBSET-026 3.13.8)
    const t = targets[mrdt >= 0 && mrdt < targets.length ? mrdt : 0];
    const te = targets.find((x) => x.kind !== "mrsp");
    const safe = t ? decelOf(t.points, "ebd_m") : [], expected = te ? decelOf(te.points, "sbd_m") : [];
    let amax = 0.1, vmax = 10;
    for (const p of safe.concat(expected)) { amax = Math.max(amax, p[1]); vmax = Math.max(vmax, p[0]); }
    const { sx, sy } = axes(svg, { l: DM.l, r: DM.r, t: DM.t, b: DM.b, w: DW, h: DH },
                            [0, niceMax(vmax, 8)], [0, niceMax(amax * 1.05, 5)],
                            "speed [km/h]" + (t ? ` (A_safe: ${t.kind} target at ${t.location_m.toFixed(0)} m` +
                              (te ? `, A_expected: ${te.kind} at ${te.location_m.toFixed(0)} m)` : ")") : ""),
                            "deceleration [m/s\u00B2]");
    polyline(svg, safe.map((p) => [sx(p[0]), sy(p[1])]), { stroke: "#c00000", width: 2 }, { id: "decel-safe" });
    polyline(svg, expected.map((p) => [sx(p[0]), sy(p[1])]), { stroke: "#e07000", width: 2, dash: "6 3" },
             { id: "decel-expected" });
    const lg = el("g", {}, svg);
    el("line", { x1: DW - 220, y1: DM.t + 14, x2: DW - 190, y2: DM.t + 14, stroke: "#c00000", "stroke-width": 2 }, lg);
    el("text", { x: DW - 185, y: DM.t + 18, class: "tick-label" }, lg).textContent = "A_safe (EBD)";
    el("line", { x1: DW - 220, y1: DM.t + 30, x2: DW - 190, y2: DM.t + 30, stroke: "#e07000", "stroke-width": 2,
                 "stroke-dasharray": "6 3" }, lg);
    el("text", { x: DW - 185, y: DM.t + 34, class: "tick-label" }, lg).textContent = "A_expected (SBD)";
  }

  function resetTrail() { trail.length = 0; }

  return { rebuild, moveFront, resetTrail, ticks, niceMax, decelOf };
})();
