// The DMI view (after ERA_ERTMS_015560, docs/display.md): area A (target
// distance digits and bar), area B (circular speed gauge: dial, pointer
// with digital speed, permitted and target speed on the CSG with its hook,
// release speed), area D (planning area: distance scale, gradient profile,
// PASP, speed-profile changes, indication marker), areas C/E/G (status,
// monitoring, EB/SB/TCO).
"use strict";

const DMI = (() => {
  const C = {
    grey: "rgb(195,195,195)", mgrey: "rgb(150,150,150)", dgrey: "rgb(85,85,85)",
    yellow: "rgb(223,223,0)", orange: "rgb(234,145,0)", red: "rgb(191,0,2)",
    white: "rgb(255,255,255)", black: "rgb(0,0,0)",
    paspDark: "rgb(33,49,74)", paspLight: "rgb(41,74,107)",
  };
  const CX = 140, CY = 150;         // dial centre in area B
  const KMH = 3.6;
  let vmaxDial = 140;               // 140, 180, 250 or 400 km/h (015560 dial ranges)

  const { el, clear, $ } = SVG;

  // Dial angle of a speed [km/h]: 0 at -144 deg, vmaxDial at +144 deg
  // (clockwise from the top).
  function angle(vkmh) {
    const v = Math.max(0, Math.min(vmaxDial, vkmh));
    return (-144 + 288 * v / vmaxDial) * Math.PI / 180;
  }
  function polar(r, a) { return [CX + r * Math.sin(a), CY - r * Math.cos(a)]; }
  function arc(r0, r1, v0, v1) {
    const a0 = angle(v0), a1 = angle(v1);
    if (a1 - a0 < 1e-4) return "";
    const large = a1 - a0 > Math.PI ? 1 : 0;
    const [x0, y0] = polar(r1, a0), [x1, y1] = polar(r1, a1);
    const [x2, y2] = polar(r0, a1), [x3, y3] = polar(r0, a0);
    return `M${x0},${y0} A${r1},${r1} 0 ${large} 1 ${x1},${y1} L${x2},${y2} ` +
           `A${r0},${r0} 0 ${large} 0 ${x3},${y3} Z`;
  }

  function drawDial(vmaxTrainKmh) {
    vmaxDial = [140, 180, 250, 400].find((v) => v >= vmaxTrainKmh) || 400;
    const g = $("dial");
    clear(g);
    const major = vmaxDial <= 180 ? 20 : 50, minor = vmaxDial <= 180 ? 10 : 25;
    for (let v = 0; v <= vmaxDial + 1e-9; v += minor) {
      const long = Math.abs(v / major - Math.round(v / major)) < 1e-9;
      const a = angle(v);
      const [x0, y0] = polar(long ? 100 : 107, a), [x1, y1] = polar(115, a);
      el("line", { x1: x0, y1: y0, x2: x1, y2: y1, class: "dial-tick", "stroke-width": long ? 2 : 1 }, g);
      if (long) {
        const [tx, ty] = polar(86, a);
        const t = el("text", { x: tx, y: ty + 6, class: "dial-label", "text-anchor": "middle" }, g);
        t.textContent = String(v);
      }
    }
    const pg = $("pointer");
    clear(pg);
    el("polygon", { id: "needle", points: "", fill: C.grey }, pg);
    el("circle", { id: "hub", cx: CX, cy: CY, r: 25, fill: C.grey }, pg);
    const d = el("text", { id: "speed-digits", x: CX + 19, y: CY + 8, "text-anchor": "end",
                           "font-size": 24, "font-weight": "bold", fill: C.black }, pg);
    d.textContent = "";
  }

  // The colours of 015560 for a supervision status and monitoring type:
  // the pointer, the part of the CSG up to the permitted speed (with its
  // hook), and the overspeed part.
  function colours(lim) {
    const st = lim.status, mon = lim.monitoring;
    let pointer = C.grey, permitted = C.dgrey, over = null;
    if (mon === "TSM" || mon === "RSM") permitted = st === "normal" ? C.white : C.yellow;
    if (st === "indication") pointer = C.yellow;
    else if (st === "overspeed" || st === "warning") { pointer = C.orange; over = C.orange; }
    else if (st === "intervention") { pointer = C.red; over = C.red; }
    return { pointer, permitted, over, digits: pointer === C.red ? C.white : C.black };
  }

  function drawCsg(lim, col) {
    const g = $("csg"), rg = $("release");
    clear(g);
    clear(rg);
    const v = lim.v_est_mps * KMH, vp = lim.v_permitted_mps * KMH;
    const vt = lim.v_target_mps == null ? null : lim.v_target_mps * KMH;
    if (Number.isFinite(vp)) {
      const mon = lim.monitoring;
      if ((mon === "TSM" || mon === "RSM") && vt != null && vt < vp) {
        el("path", { d: arc(118, 127, 0, vt), fill: C.dgrey, id: "csg-target" }, g);
        el("path", { d: arc(118, 127, vt, vp), fill: col.permitted, id: "csg-permitted" }, g);
      } else {
        el("path", { d: arc(118, 127, 0, vp), fill: col.permitted, id: "csg-permitted" }, g);
      }
      // the hook: the CSG widened over the last few km/h below V_perm
      el("path", { d: arc(118, 139, Math.max(0, vp - vmaxDial / 70), vp), fill: col.permitted,
                   id: "csg-hook" }, g);
      if (col.over && Number.isFinite(v) && v > vp)
        el("path", { d: arc(118, 127, vp, v), fill: col.over, id: "csg-over" }, g);
    }
    const vr = lim.v_release_mps == null ? null : lim.v_release_mps * KMH;
    if (vr != null && (lim.monitoring === "RSM" || lim.monitoring === "TSM")) {
      el("path", { d: arc(130, 136, 0, vr), fill: C.mgrey, id: "release-arc" }, rg);
      $("release-digits").textContent = String(Math.round(vr));
    } else {
      $("release-digits").textContent = "";
    }
  }

  function drawPointer(lim, col) {
    const vkmh = lim.v_est_mps * KMH;
    const needle = $("needle"), hub = $("hub"), digits = $("speed-digits");
    if (!Number.isFinite(vkmh)) {
      needle.setAttribute("points", "");
      digits.textContent = "";
      return;
    }
    const a = angle(vkmh), w = 4;
    const pts = [polar(25, a - w / 25), polar(108, a - 0.01), polar(108, a + 0.01), polar(25, a + w / 25)];
    needle.setAttribute("points", pts.map((p) => p.join(",")).join(" "));
    needle.setAttribute("fill", col.pointer);
    hub.setAttribute("fill", col.pointer);
    digits.setAttribute("fill", col.digits);
    digits.textContent = String(Math.round(vkmh)); // 015560: the speed in whole km/h
  }

  // Target distance (A2 digits in 10 m steps, A3 bar: linear to 100 m,
  // logarithmic to 1000 m).
  function barHeight(d) {
    const H = 180;
    if (d <= 0) return 0;
    if (d <= 100) return H * 0.4 * d / 100;
    return H * (0.4 + 0.6 * Math.min(1, Math.log10(d / 100)));
  }
  function drawTargetDistance(lim) {
    const g = $("target-distance-bar");
    clear(g);
    const d = lim.target_distance_m;
    const digits = $("target-distance-digits");
    if (d == null || !Number.isFinite(d) || lim.monitoring === "CSM") {
      digits.textContent = "";
      digits.removeAttribute("data-m");
      return;
    }
    const shown = Math.max(0, Math.round(d / 10) * 10);
    digits.textContent = String(shown);
    digits.setAttribute("data-m", String(shown));
    const x = 29, bottom = 84 + 186;
    for (const m of [0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 200, 300, 400, 500, 600, 700, 800, 900, 1000]) {
      const y = bottom - barHeight(m);
      const long = m === 0 || m === 100 || m === 1000 || m === 50 || m === 500;
      el("line", { x1: x - (long ? 12 : 7), y1: y, x2: x - 3, y2: y, stroke: C.grey, "stroke-width": 1 }, g);
    }
    const h = barHeight(Math.min(d, 1000));
    el("rect", { id: "target-distance-fill", x: x, y: bottom - h, width: 10, height: h,
                 fill: lim.status === "normal" ? C.grey : C.yellow }, g);
  }

  // Planning area: 0 .. 4000 m ahead; 0-500 m linear over five lines, then
  // 1000, 2000, 4000 m (ERA_ERTMS_015560 8.3: the default scale).
  const PA_TOP = 15, PA_BOTTOM = 285;
  function paY(d) {
    let f;
    if (d <= 0) f = 0;
    else if (d <= 500) f = (d / 500) * 5 / 8;
    else f = 5 / 8 + Math.min(3, Math.log2(d / 500)) / 8;
    return PA_BOTTOM - f * (PA_BOTTOM - PA_TOP);
  }
  function drawPlanning(lim, track) {
    const g = $("planning");
    clear(g);
    for (const m of [0, 100, 200, 300, 400, 500, 1000, 2000, 4000]) {
      const y = paY(m);
      el("line", { x1: 40, y1: y, x2: 240, y2: y, class: "pa-line" }, g);
      if (m === 0 || m === 500 || m >= 1000) {
        const t = el("text", { x: 36, y: y + 4, class: "pa-label", "text-anchor": "end" }, g);
        t.textContent = String(m);
      }
    }
    const front = lim.d_est_front_m ?? lim.front_m;
    if (!track || front == null) return;
    const ahead = (x) => x - front;
    // gradient profile column (uphill grey "+", downhill dark grey "-")
    const gr = track.gradients || [];
    for (let i = 0; i < gr.length; i++) {
      const from = ahead(gr[i].from_m), to = i + 1 < gr.length ? ahead(gr[i + 1].from_m) : 4000;
      if (to <= 0 || from >= 4000 || gr[i].permille === 0) continue;
      const y0 = paY(Math.max(0, from)), y1 = paY(Math.min(4000, to));
      const up = gr[i].permille > 0;
      el("rect", { x: 44, y: y1, width: 18, height: Math.max(1, y0 - y1), class: up ? "grad-up" : "grad-down" }, g);
      if (y0 - y1 > 14) {
        const t = el("text", { x: 53, y: (y0 + y1) / 2 + 4, "text-anchor": "middle", class: "grad-sign",
                               fill: up ? C.black : C.white }, g);
        t.textContent = (up ? "+" : "-") + Math.abs(gr[i].permille);
      }
    }
    // PASP: the MRSP ahead as a width relative to the ceiling speed now
    const mr = track.mrsp || [];
    const vnow = lim.v_mrsp_mps;
    const ind = lim.indication_distance_m;
    for (let i = 0; i < mr.length; i++) {
      const from = ahead(mr[i].from_m), to = i + 1 < mr.length ? ahead(mr[i + 1].from_m) : 1e9;
      if (to <= 0 || from >= 4000) continue;
      const y0 = paY(Math.max(0, from)), y1 = paY(Math.min(4000, to));
      const w = 130 * Math.max(0.1, Math.min(1, mr[i].speed_mps / vnow));
      const light = ind != null && Math.max(0, from) >= ind;
      el("rect", { x: 70, y: y1, width: w, height: Math.max(1, y0 - y1),
                   fill: light ? C.paspLight : C.paspDark }, g);
    }
    // speed-profile changes: the new speed at each change ahead, and the EoA
    const marks = [];
    for (let i = 1; i < mr.length; i++)
      marks.push({ d: ahead(mr[i].from_m), v: mr[i].speed_mps * KMH, down: mr[i].speed_mps < mr[i - 1].speed_mps });
    if (track.eoa_m != null) marks.push({ d: ahead(track.eoa_m), v: (track.v_target_mps || 0) * KMH, down: true, eoa: true });
    for (const m of marks) {
      if (m.d < 0 || m.d > 4000) continue;
      const y = paY(m.d);
      el("line", { x1: 205, y1: y, x2: 240, y2: y, stroke: m.eoa ? C.red : C.grey, "stroke-width": 2 }, g);
      const t = el("text", { x: 222, y: y - 3, "text-anchor": "middle", class: "pa-speed" }, g);
      t.textContent = (m.down ? "\u25BC" : "\u25B2") + Math.round(m.v);
    }
    if (ind != null && Number.isFinite(ind) && ind >= 0 && ind <= 4000) {
      const y = paY(ind);
      el("line", { x1: 66, y1: y, x2: 204, y2: y, class: "pa-indication", id: "pa-indication-marker" }, g);
    }
  }

  const STATUS_TEXT = { normal: "Normal", indication: "Indication", overspeed: "Overspeed",
                        warning: "Warning", intervention: "Intervention" };

  function drawText(lim) {
    const s = $("sup-status");
    s.textContent = "Status: " + (STATUS_TEXT[lim.status] || lim.status);
    s.setAttribute("data-status", lim.status);
    s.setAttribute("fill", colours(lim).pointer);
    $("monitoring").textContent = lim.monitoring + " monitoring";
    for (const c of ["tco", "sb", "eb"]) $("cmd-" + c).classList.toggle("on", !!lim[c]);
    const cmds = ["warning", "tco", "sb", "eb"].filter((c) => lim[c]).map((c) => c === "warning" ? "warning" : c.toUpperCase());
    $("commands-text").textContent = "commands: " + (cmds.length ? cmds.join(", ") : "none");
    const f = (v) => (v == null || !Number.isFinite(v) ? "-" : (v * KMH).toFixed(1));
    $("limits-text").textContent = `P ${f(lim.v_permitted_mps)}  W ${f(lim.v_warning_mps)}  ` +
      `SBI ${f(lim.v_sbi_mps)}  EBI ${f(lim.v_ebi_mps)} km/h`;
    $("safe-text").textContent = lim.safe_reason && lim.safe_reason !== "none" ? "safe reaction: " + lim.safe_reason : "";
  }

  function update(lim, track) {
    const col = colours(lim);
    const dmi = $("dmi");
    drawCsg(lim, col);
    drawPointer(lim, col);
    drawTargetDistance(lim);
    drawPlanning(lim, track);
    drawText(lim);
    dmi.setAttribute("data-status", lim.status);
    dmi.setAttribute("data-cycle", String(lim.cycle));
  }

  // No current data: nothing of the last sample may look current.
  function blank(reason) {
    for (const id of ["csg", "release", "target-distance-bar", "planning"]) clear($(id));
    const needle = $("needle");
    if (needle) needle.setAttribute("points", "");
    for (const id of ["speed-digits", "target-distance-digits", "release-digits"]) {
      const e = $(id);
      if (e) { e.textContent = ""; e.removeAttribute("data-m"); }
    }
    const hub = $("hub");
    if (hub) hub.setAttribute("fill", C.dgrey);
    $("stale-mark").textContent = reason;
    $("sup-status").textContent = "Status: -";
    $("sup-status").setAttribute("data-status", "none");
    $("dmi").setAttribute("data-status", "none");
    for (const c of ["tco", "sb", "eb"]) $("cmd-" + c).classList.remove("on");
    for (const id of ["monitoring", "commands-text", "limits-text", "safe-text"]) $(id).textContent = "";
  }
  function unblank() { $("stale-mark").textContent = ""; }

  return { drawDial, update, blank, unblank, colours };
})();
