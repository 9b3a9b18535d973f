// SVG helpers shared by the DMI view (dmi.js) and the engineering view
// (engineering.js).
"use strict";

const SVG = (() => {
  const NS = "http://www.w3.org/2000/svg";
  // A new SVG element with attributes, appended to parent if given.
  function el(name, attrs, parent) {
    const e = document.createElementNS(NS, name);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  function clear(g) { while (g.firstChild) g.removeChild(g.firstChild); }
  const $ = (id) => document.getElementById(id);
  return { NS, el, clear, $ };
})();
