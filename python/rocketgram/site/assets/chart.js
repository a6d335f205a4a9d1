/* rocketgram site: one motor's chart (motors/<slug>.html).
 *
 * Draws, as SVG at the figure's pixel size (so text stays legible on a phone), what the PDF
 * page shows (rocketgram/plot.py): the apogee and apex-time level lines from the records'
 * Bézier control points (affinely mapped to pixels, so the curves are exactly the record's),
 * the delay lines and bands, the masked regions (bounded by the traced limit lines), the best-mass curves, the K-axis helper
 * (body diameter and Cd to A·Cd, air density to K) and the thrust curve. Pointing at the chart
 * shows a crosshair and the readout of RG.surface at that (m, K); an entered rocket is marked.
 */
(function (RG) {
  "use strict";

  var NS = "http://www.w3.org/2000/svg";
  var data = JSON.parse(document.getElementById("rg-chart").textContent);
  var surface = RG.surface.load(data.surface);
  var SCALE = 10000;  // rocketgram.site.COORD_SCALE
  var figure = document.getElementById("chart");
  var helperFig = document.getElementById("helper");
  var thrustFig = document.getElementById("thrust");
  var readoutEl = document.getElementById("readout");
  var motor = data.motor;
  var view = null;        // the current drawing: scales and overlay elements
  var pinned = null;      // a point set by a tap: {m, k}
  var measureCtx = document.createElement("canvas").getContext("2d");

  function el(name, attrs, parent) {
    var e = document.createElementNS(NS, name);
    for (var a in attrs) { if (attrs[a] !== undefined && attrs[a] !== null) { e.setAttribute(a, attrs[a]); } }
    if (parent) { parent.appendChild(e); }
    return e;
  }
  function r2(v) { return Math.round(v * 100) / 100; }
  function textWidth(text, size) {
    measureCtx.font = size + "px system-ui, -apple-system, 'Segoe UI', Roboto, sans-serif";
    return measureCtx.measureText(text).width;
  }
  function fmtG(v) { return String(Number(v.toPrecision(6))); }

  /* ---------- ticks ---------- */

  function niceStep(span, count) {
    var raw = span / Math.max(count, 1);
    var p = Math.pow(10, Math.floor(Math.log(raw) / Math.LN10));
    var m = raw / p;
    return (m < 1.5 ? 1 : m < 3 ? 2 : m < 7 ? 5 : 10) * p;
  }
  function linearTicks(lo, hi, count) {
    var step = niceStep(hi - lo, count), out = [];
    for (var v = Math.ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) {
      out.push(Math.abs(v) < step * 1e-9 ? 0 : Number(v.toPrecision(12)));
    }
    return out;
  }
  /* Round 1-2-5 values within [lo, hi] (log axes), thinned to at most ``count``. */
  function logTicks(lo, hi, count) {
    var out = [];
    for (var e = Math.floor(Math.log(lo) / Math.LN10) - 1; Math.pow(10, e) <= hi * 10; e++) {
      [1, 2, 5].forEach(function (m) {
        var v = Number((m * Math.pow(10, e)).toPrecision(6));
        if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) { out.push(v); }
      });
    }
    if (out.length > count) {
      var ones = out.filter(function (v) { return Math.abs(Math.log(v) / Math.LN10 % 1) < 1e-6 || Math.abs(Math.log(v) / Math.LN10 % 1) > 1 - 1e-6; });
      var step = Math.ceil(out.length / count);
      out = ones.length >= 2 && ones.length <= count ? ones : out.filter(function (v, i) { return i % step === 0; });
    }
    return out;
  }

  /* ---------- the main panel's frame ---------- */

  function makeFrame(width, height, margin) {
    var f = {
      width: width, height: height,
      left: margin.left, top: margin.top,
      pw: width - margin.left - margin.right,
      ph: height - margin.top - margin.bottom
    };
    var m = surface.mass, k = surface.k;
    f.x = function (mass) { return f.left + (mass - m.lo) / (m.hi - m.lo) * f.pw; };
    f.cy = function (c) { return f.top + f.ph * (1 - (c - surface.y0) / (surface.y1 - surface.y0)); };
    f.y = function (kk) { return f.cy(RG.surface.coord(k, kk)); };
    f.nx = function (X) { return f.left + X / SCALE * f.pw; };
    f.ny = function (Y) { return f.top + f.ph * (1 - Y / SCALE); };
    // Node i of the surfaces (the record's grid, refined at the edges) in pixels.
    f.gx = function (i) { return f.left + surface.px[i] / (m.n - 1) * f.pw; };
    f.gy = function (j) { return f.top + f.ph * (1 - surface.py[j] / (k.n - 1)); };
    f.mass = function (x) { return m.lo + (x - f.left) / f.pw * (m.hi - m.lo); };
    f.k = function (y) {
      return RG.surface.uncoord(k, surface.y0 + (1 - (y - f.top) / f.ph) * (surface.y1 - surface.y0));
    };
    return f;
  }

  /* A piece (flat normalised control points) as SVG path data and as sampled points. */
  function pieceGeometry(f, piece) {
    var d = "M" + r2(f.nx(piece[0])) + "," + r2(f.ny(piece[1]));
    var pts = [];
    for (var s = 2; s + 5 < piece.length; s += 6) {
      var x0 = f.nx(piece[s - 2]), y0 = f.ny(piece[s - 1]);
      var x1 = f.nx(piece[s]), y1 = f.ny(piece[s + 1]);
      var x2 = f.nx(piece[s + 2]), y2 = f.ny(piece[s + 3]);
      var x3 = f.nx(piece[s + 4]), y3 = f.ny(piece[s + 5]);
      d += "C" + r2(x1) + "," + r2(y1) + " " + r2(x2) + "," + r2(y2) + " " + r2(x3) + "," + r2(y3);
      var len = Math.hypot(x1 - x0, y1 - y0) + Math.hypot(x2 - x1, y2 - y1) + Math.hypot(x3 - x2, y3 - y2);
      var n = Math.max(2, Math.min(200, Math.ceil(len / 2)));
      for (var q = 0; q < n; q++) {
        var t = q / n, u = 1 - t;
        pts.push([u * u * u * x0 + 3 * u * u * t * x1 + 3 * u * t * t * x2 + t * t * t * x3,
          u * u * u * y0 + 3 * u * u * t * y1 + 3 * u * t * t * y2 + t * t * t * y3]);
      }
      if (s + 6 >= piece.length - 1) { pts.push([x3, y3]); }
    }
    return { d: d, pts: pts };
  }

  /* ---------- label placement ---------- */

  /* Places one label per line where it hides the fewest other lines and no other label (the
   * rule of rocketgram.plot's labels, on a grid of 4 px cells); a line without such a place
   * on a small screen gets no label. */
  function Labels(f) {
    this.f = f;
    this.cell = 4;
    this.nx = Math.ceil(f.width / this.cell) + 1;
    this.ny = Math.ceil(f.height / this.cell) + 1;
    this.lines = new Float32Array(this.nx * this.ny);
    this.taken = new Uint8Array(this.nx * this.ny);
    this.pending = [];
    this.placed = [];
  }
  Labels.prototype.cellOf = function (x, y) {
    var i = Math.floor(x / this.cell), j = Math.floor(y / this.cell);
    if (i < 0 || j < 0 || i >= this.nx || j >= this.ny) { return -1; }
    return j * this.nx + i;
  };
  Labels.prototype.obstacle = function (pts, weight) {
    var cells = {};
    for (var p = 0; p < pts.length; p++) {
      var c = this.cellOf(pts[p][0], pts[p][1]);
      if (c >= 0 && !cells[c]) { cells[c] = true; this.lines[c] += weight; }
    }
    return cells;
  };
  Labels.prototype.add = function (pts, cells, text, cls) {
    if (pts.length > 4) { this.pending.push({ pts: pts, cells: cells, text: text, cls: cls }); }
  };
  Labels.prototype.placeAll = function (group, size) {
    var self = this, f = this.f, h = size + 4;
    var jobs = this.pending.map(function (job) {
      var w = textWidth(job.text, size) + 6;
      var step = Math.max(1, Math.floor(job.pts.length / 150)), cand = [];
      for (var i = 3; i < job.pts.length - 3; i += step) {
        var a = job.pts[Math.max(i - 4, 0)], b = job.pts[Math.min(i + 4, job.pts.length - 1)];
        var ang = Math.atan2(b[1] - a[1], b[0] - a[0]);
        if (ang > Math.PI / 2) { ang -= Math.PI; }
        if (ang < -Math.PI / 2) { ang += Math.PI; }
        cand.push({ x: job.pts[i][0], y: job.pts[i][1], a: ang });
      }
      job.w = w;
      job.cand = cand;
      job.inside = cand.filter(function (c) { return self.inside(c, w, h); }).length;
      return job;
    });
    jobs.sort(function (p, q) { return p.inside - q.inside; });
    jobs.forEach(function (job) {
      var best = null;
      [true, false].forEach(function (follow) {
        if (best && best.cost < 1000) { return; }
        job.cand.forEach(function (c0) {
          var c = { x: c0.x, y: c0.y, a: follow ? c0.a : 0 };
          if (!self.inside(c, job.w, h)) { return; }
          var cost = self.cost(c, job.w, h, job.cells);
          var dist = 200;
          self.placed.forEach(function (p) { dist = Math.min(dist, Math.hypot(p[0] - c.x, p[1] - c.y)); });
          var score = cost - dist / 100 + (follow ? 0 : 3);
          if (!best || score < best.score) { best = { score: score, cost: cost, c: c }; }
        });
      });
      if (!best || best.cost >= 1000) { return; }
      self.mark(best.c, job.w, h);
      self.placed.push([best.c.x, best.c.y]);
      // A white box under the text, as the PDF's labels: the line must not show through
      // between the words.
      var g = el("g", { "class": "label-box", transform: "translate(" + r2(best.c.x) + "," +
        r2(best.c.y) + ") rotate(" + r2(best.c.a * 180 / Math.PI) + ")" }, group);
      el("rect", { x: r2(-job.w / 2 + 1), y: r2(-h / 2 + 1), width: r2(job.w - 2), height: r2(h - 2),
        rx: 2, "class": "label-bg" }, g);
      var t = el("text", { "class": "label " + job.cls, "font-size": size }, g);
      t.textContent = job.text;
    });
  };
  Labels.prototype.boxPoints = function (c, w, h, grow) {
    var out = [], cos = Math.cos(c.a), sin = Math.sin(c.a);
    for (var v = 0; v < 4; v++) {
      for (var u = 0; u < 13; u++) {
        var gu = (u / 12 - 0.5) * grow * w, gv = (v / 3 - 0.5) * grow * h;
        out.push([c.x + gu * cos - gv * sin, c.y + gu * sin + gv * cos]);
      }
    }
    return out;
  };
  Labels.prototype.inside = function (c, w, h) {
    var f = this.f;
    var hx = 0.5 * (Math.abs(Math.cos(c.a)) * w + Math.abs(Math.sin(c.a)) * h);
    var hy = 0.5 * (Math.abs(Math.sin(c.a)) * w + Math.abs(Math.cos(c.a)) * h);
    return c.x - hx > f.left + 2 && c.x + hx < f.left + f.pw - 2 &&
      c.y - hy > f.top + 2 && c.y + hy < f.top + f.ph - 2;
  };
  Labels.prototype.cost = function (c, w, h, own) {
    var pts = this.boxPoints(c, w, h, 1.15), cost = 0, seen = {};
    for (var p = 0; p < pts.length; p++) {
      var i = this.cellOf(pts[p][0], pts[p][1]);
      if (i < 0 || seen[i]) { continue; }
      seen[i] = true;
      cost += Math.max(this.lines[i] - (own[i] ? 1 : 0), 0) + 1000 * this.taken[i];
    }
    return cost;
  };
  Labels.prototype.mark = function (c, w, h) {
    var pts = this.boxPoints(c, w, h, 1.3);
    for (var p = 0; p < pts.length; p++) {
      var i = this.cellOf(pts[p][0], pts[p][1]);
      if (i >= 0) { this.taken[i] = 1; }
    }
  };

  /* ---------- shaded regions from the grid ---------- */

  /* SVG path data of the region where inside(value) holds, cell by cell: a whole cell is a
   * rectangle (runs merged), a cut cell the polygon of its inside corners and the edge
   * crossings (linear along the edge, as matplotlib's contourf). */
  function regionPath(f, value, inside, level) {
    var nm = surface.nm, nk = surface.nk, d = [];
    function crossing(a, b) {
      var va = value(a[0], a[1]), vb = value(b[0], b[1]);
      var t = isFinite(va) && isFinite(vb) && va !== vb ? (level - va) / (vb - va) : 0.5;
      t = Math.min(Math.max(t, 0), 1);
      return [a, b, t];
    }
    // A corner [i, j] or an edge crossing [a, b, t], in pixels.
    function pt(p) {
      if (p.length === 3) {
        var xa = f.gx(p[0][0]), ya = f.gy(p[0][1]), xb = f.gx(p[1][0]), yb = f.gy(p[1][1]);
        return r2(xa + p[2] * (xb - xa)) + "," + r2(ya + p[2] * (yb - ya));
      }
      return r2(f.gx(p[0])) + "," + r2(f.gy(p[1]));
    }
    for (var j = 0; j < nk - 1; j++) {
      var run = -1;
      for (var i = 0; i <= nm - 1; i++) {
        var corners = i < nm - 1 ? [[i, j], [i + 1, j], [i + 1, j + 1], [i, j + 1]] : null;
        var ins = corners ? corners.map(function (c) { return inside(value(c[0], c[1])); }) : null;
        var full = ins && ins[0] && ins[1] && ins[2] && ins[3];
        if (full && run < 0) { run = i; }
        if (!full && run >= 0) {
          d.push("M" + pt([run, j]) + "L" + pt([i, j]) + "L" + pt([i, j + 1]) + "L" + pt([run, j + 1]) + "Z");
          run = -1;
        }
        if (!ins || full || !(ins[0] || ins[1] || ins[2] || ins[3])) { continue; }
        var poly = [];
        for (var e = 0; e < 4; e++) {
          var a = corners[e], b = corners[(e + 1) % 4];
          if (ins[e]) { poly.push(a); }
          if (ins[e] !== ins[(e + 1) % 4]) { poly.push(crossing(a, b)); }
        }
        d.push("M" + poly.map(pt).join("L") + "Z");
      }
    }
    return d.join("");
  }

  function delayMargin(i, j) {
    var n = j * surface.nm + i;
    if (surface.flags[n] & RG.surface.FLAG.noLiftoff) { return Infinity; }
    var coast = surface.apexTime[n] - surface.burnTime, best = Infinity;
    data.lines.delays.forEach(function (dl) {
      best = Math.min(best, Math.abs(coast - dl.delay_s) - dl.tolerance_s);
    });
    return best;
  }

  /* ---------- drawing ---------- */

  function defs(svg) {
    var d = el("defs", {}, svg);
    surface.masks.forEach(function (mk) {
      if (mk.hatch === null) { return; }
      var p = el("pattern", { id: "hatch-" + mk.cls, patternUnits: "userSpaceOnUse", width: 7, height: 7,
        patternTransform: "rotate(" + mk.hatch + ")" }, d);
      el("line", { x1: 0, y1: 0, x2: 0, y2: 7, "class": "hatch " + mk.cls }, p);
    });
    return d;
  }

  function axisText(parent, x, y, text, cls, anchor) {
    var t = el("text", { x: r2(x), y: r2(y), "class": cls || "tick", "text-anchor": anchor || "middle" }, parent);
    t.textContent = text;
    return t;
  }

  function drawMain(width, height, narrow) {
    var size = narrow ? 11 : 12;
    var margin = { left: narrow ? 58 : 62, right: narrow ? 8 : 14, top: narrow ? 34 : 40, bottom: narrow ? 38 : 44 };
    var f = makeFrame(width, height, margin);
    var svg = el("svg", { width: width, height: height, viewBox: "0 0 " + width + " " + height,
      "class": "nomogram", role: "img",
      "aria-label": "chart of " + motor.designation + ": apogee and time to apogee over liftoff mass and K" });
    defs(svg);
    var clip = el("clipPath", { id: "plot-clip" }, svg.firstChild);
    el("rect", { x: f.left, y: f.top, width: f.pw, height: f.ph }, clip);
    el("rect", { x: f.left, y: f.top, width: f.pw, height: f.ph, "class": "plot-bg" }, svg);

    // Grid and ticks.
    var grid = el("g", { "class": "grid" }, svg);
    var ticks = el("g", { "class": "ticks", "font-size": size }, svg);
    var mt = linearTicks(surface.mass.lo, surface.mass.hi, Math.max(3, Math.floor(f.pw / 70)));
    mt.forEach(function (v) {
      var x = f.x(v);
      el("line", { x1: r2(x), y1: f.top, x2: r2(x), y2: f.top + f.ph }, grid);
      axisText(ticks, x, f.top + f.ph + size + 4, fmtG(v));
    });
    var kt = surface.k.scale === "log" ?
      logTicks(surface.k.lo, surface.k.hi, Math.max(3, Math.floor(f.ph / 26))) :
      linearTicks(surface.k.lo, surface.k.hi, Math.max(3, Math.floor(f.ph / 40)));
    kt.forEach(function (v) {
      var y = f.y(v);
      el("line", { x1: f.left, y1: r2(y), x2: f.left + f.pw, y2: r2(y) }, grid);
      axisText(ticks, f.left - 5, y + size * 0.35, fmtG(v), "tick", "end");
    });
    // Burnt-out mass m0 = m - m_p on the top axis.
    var mp = motor.propellant_mass_kg;
    linearTicks(surface.mass.lo - mp, surface.mass.hi - mp, Math.max(3, Math.floor(f.pw / 80))).forEach(function (v) {
      var x = f.x(v + mp);
      el("line", { x1: r2(x), y1: f.top - 4, x2: r2(x), y2: f.top, "class": "tickmark" }, ticks);
      axisText(ticks, x, f.top - 7, fmtG(v), "tick top");
    });
    axisText(svg, f.left + f.pw / 2, height - 6, "liftoff mass m with the loaded motor (kg)", "axis-label");
    axisText(svg, f.left + f.pw / 2, 12, "burnt-out mass m₀ = m − mₚ (kg)", "axis-label small");
    var kl = axisText(svg, 0, 0, "K = ρ·A·Cd at the site (kg/m)", "axis-label");
    kl.setAttribute("transform", "translate(" + (narrow ? 12 : 14) + "," + r2(f.top + f.ph / 2) + ") rotate(-90)");

    var plot = el("g", { "clip-path": "url(#plot-clip)" }, svg);
    // Masked regions (the traced loops, and the grid cells a region keeps), delay bands.
    surface.masks.forEach(function (mk) {
      var paths = [];
      if (mk.cells) {
        var value = function (i, j) { return RG.surface.cellFlag(surface, mk, i, j) ? 1 : 0; };
        var cells = regionPath(f, value, function (v) { return v > 0.5; }, 0.5);
        if (cells) { paths.push(cells); }
      }
      if (mk.loops.length) {
        paths.push(mk.loops.map(function (loop) { return pieceGeometry(f, loop).d + "Z"; }).join(""));
      }
      paths.forEach(function (d) {
        el("path", { d: d, "class": "mask " + mk.cls, "data-mask": mk.name }, plot);
        if (mk.hatch !== null) { el("path", { d: d, "class": "mask-hatch", fill: "url(#hatch-" + mk.cls + ")" }, plot); }
      });
      mk.boundary.forEach(function (piece) {
        el("path", { d: pieceGeometry(f, piece).d, "class": "mask-edge " + mk.cls, "data-mask": mk.name }, plot);
      });
    });
    if (data.lines.delays.length) {
      el("path", { d: regionPath(f, delayMargin, function (v) { return v < 0; }, 0), "class": "band" }, plot);
    }

    var labels = new Labels(f);
    function drawLine(line, cls, weight, text) {
      var all = [];
      line.pieces.forEach(function (piece) {
        var g = pieceGeometry(f, piece);
        el("path", { d: g.d, "class": "level " + cls, "data-target": line.target }, plot);
        all = all.concat(g.pts);
      });
      var cells = labels.obstacle(all, weight);
      if (text) { labels.add(all, cells, text, cls); }
    }
    data.lines.delays.forEach(function (dl) {
      drawLine(dl.early, "delay-edge", 0.3, null);
      drawLine(dl.late, "delay-edge", 0.3, null);
      drawLine(dl.center, "delay", 1, "delay " + fmtG(dl.delay_s) + " s");
    });
    data.lines.apogee.forEach(function (ln) { drawLine(ln, "apogee", 1, fmtG(ln.target) + " m"); });
    data.lines.apex_time.forEach(function (ln) { drawLine(ln, "apex-time", 1, fmtG(ln.target) + " s"); });
    [["apogee", "best-apogee"], ["apex_time", "best-apex-time"]].forEach(function (b) {
      var p = data.best_mass[b[0]];
      if (!p || p.length < 4) { return; }
      var pts = [];
      for (var i = 0; i + 1 < p.length; i += 2) { pts.push([f.nx(p[i]), f.ny(p[i + 1])]); }
      el("polyline", { points: pts.map(function (q) { return r2(q[0]) + "," + r2(q[1]); }).join(" "),
        "class": "best " + b[1] }, plot);
      labels.obstacle(pts, 1);
    });
    // The rocket's mark and its label (drawn by drawRocket) are kept free of line labels.
    var rp = rocketPoint();
    if (rp) {
      var geo = rocketLabel(f, f.x(rp.m), f.y(rp.k));
      labels.mark({ x: f.x(rp.m), y: f.y(rp.k), a: 0 }, 18, 18);
      labels.mark({ x: geo.cx, y: geo.cy, a: 0 }, geo.w, geo.h);
    }
    labels.placeAll(el("g", { "class": "labels" }, plot), narrow ? 10.5 : 11.5);
    el("rect", { x: f.left, y: f.top, width: f.pw, height: f.ph, "class": "frame" }, svg);

    // The rocket's point, the crosshair, and the surface that takes the pointer.
    var rocketG = el("g", { "class": "rocket-mark", "clip-path": "url(#plot-clip)" }, svg);
    var cross = el("g", { "class": "crosshair", visibility: "hidden" }, svg);
    var ch = { v: el("line", { y1: f.top, y2: f.top + f.ph }, cross),
      h: el("line", { x1: f.left, x2: f.left + f.pw }, cross),
      dot: el("circle", { r: 4 }, cross) };
    var hit = el("rect", { x: f.left, y: f.top, width: f.pw, height: f.ph, "class": "hit", id: "chart-hit" }, svg);
    return { f: f, svg: svg, rocketG: rocketG, cross: cross, ch: ch, hit: hit };
  }

  /* ---------- the K helper: body diameter and Cd to A·Cd, air density to K ---------- */

  function roundLevels(lo, hi, count) {
    var out = [];
    for (var e = Math.floor(Math.log(lo) / Math.LN10) - 1; Math.pow(10, e) <= hi * 10; e++) {
      [1, 2, 5].forEach(function (m) {
        var v = m * Math.pow(10, e);
        if (v >= lo && v <= hi) { out.push(Number(v.toPrecision(6))); }
      });
    }
    if (out.length > count) {
      var step = Math.ceil(out.length / count);
      out = out.filter(function (v, i) { return i % step === 0; });
    }
    return out;
  }

  /* aligned: the helper stands beside the chart and shares its K axis (the PDF's layout);
   * else it stands below with a K axis of its own. */
  function drawHelper(width, main, aligned, rocket) {
    var narrow = width < 420;
    var size = narrow ? 10.5 : 11;
    var f = main.f;
    var rhoSite = data.site.density_kg_m3;
    var rhoLo = Math.min(0.55, 0.9 * rhoSite), rhoHi = Math.max(1.30, 1.05 * rhoSite);
    var atmH = narrow ? 110 : 130;
    var top = aligned ? f.top : 26, ph = aligned ? f.ph : Math.max(220, Math.min(320, width * 0.8));
    var height = top + ph + 44 + atmH + 40;
    var svg = el("svg", { width: width, height: height, viewBox: "0 0 " + width + " " + height,
      "class": "helper-svg", role: "img", "aria-label": "K from body diameter, Cd and air density" });
    var gap = narrow ? 14 : 18, left = narrow ? 42 : 52, right = aligned ? 8 : 50;
    var wD = (width - left - right - gap) * 0.5, wR = width - left - right - gap - wD;
    var dBox = { x: left, y: top, w: wD, h: ph }, rBox = { x: left + wD + gap, y: top, w: wR, h: ph };
    var aBox = { x: rBox.x, y: top + ph + 44, w: wR, h: atmH };
    // K scale of the density panel: the main panel's mapping (wide) or its own height.
    var yK = function (k) {
      var c = RG.surface.coord(surface.k, k);
      return rBox.y + rBox.h * (1 - (c - surface.y0) / (surface.y1 - surface.y0));
    };
    var acwLevels = roundLevels(surface.k.lo / rhoHi, surface.k.hi / rhoLo, narrow ? 6 : 9);
    var dMotor = motor.diameter_mm, dLo = 0.8 * dMotor, dHi = 4.5 * dMotor;
    var xCd = function (cd) { return dBox.x + (cd - 0.2) / 1.0 * dBox.w; };
    var yD = function (d) { return dBox.y + dBox.h * (1 - (d - dLo) / (dHi - dLo)); };
    var xR = function (rho) { return rBox.x + (rho - rhoLo) / (rhoHi - rhoLo) * rBox.w; };
    var hTop = Math.max(4000, data.site.altitude_m + 1500);
    var yA = function (h) { return aBox.y + aBox.h * (1 - h / hTop); };

    [dBox, rBox, aBox].forEach(function (b, n) {
      var id = "helper-clip-" + n;
      var c = el("clipPath", { id: id }, svg);
      el("rect", { x: b.x, y: b.y, width: b.w, height: b.h }, c);
      b.clip = "url(#" + id + ")";
      el("rect", { x: b.x, y: b.y, width: b.w, height: b.h, "class": "plot-bg" }, svg);
    });
    var grid = el("g", { "class": "grid" }, svg), ticks = el("g", { "class": "ticks", "font-size": size }, svg);
    linearTicks(0.2, 1.2, narrow ? 3 : 5).forEach(function (v) {
      el("line", { x1: r2(xCd(v)), y1: dBox.y, x2: r2(xCd(v)), y2: dBox.y + dBox.h }, grid);
      axisText(ticks, xCd(v), dBox.y + dBox.h + size + 4, fmtG(v));
    });
    linearTicks(dLo, dHi, Math.floor(dBox.h / 36)).forEach(function (v) {
      el("line", { x1: dBox.x, y1: r2(yD(v)), x2: dBox.x + dBox.w, y2: r2(yD(v)) }, grid);
      axisText(ticks, dBox.x - 4, yD(v) + size * 0.35, fmtG(v), "tick", "end");
    });
    linearTicks(rhoLo, rhoHi, narrow ? 3 : 4).forEach(function (v) {
      [rBox, aBox].forEach(function (b) {
        el("line", { x1: r2(xR(v)), y1: b.y, x2: r2(xR(v)), y2: b.y + b.h }, grid);
      });
      axisText(ticks, xR(v), aBox.y + aBox.h + size + 4, fmtG(v));
    });
    (surface.k.scale === "log" ? logTicks(surface.k.lo, surface.k.hi, Math.max(3, Math.floor(ph / 26))) :
      linearTicks(surface.k.lo, surface.k.hi, 6)).forEach(function (v) {
      el("line", { x1: rBox.x, y1: r2(yK(v)), x2: rBox.x + rBox.w, y2: r2(yK(v)) }, grid);
      if (!aligned) { axisText(ticks, rBox.x + rBox.w + 4, yK(v) + size * 0.35, fmtG(v), "tick", "start"); }
    });
    linearTicks(0, hTop / 1000, 3).forEach(function (v) {
      el("line", { x1: aBox.x, y1: r2(yA(v * 1000)), x2: aBox.x + aBox.w, y2: r2(yA(v * 1000)) }, grid);
      axisText(ticks, aBox.x - 4, yA(v * 1000) + size * 0.35, fmtG(v), "tick", "end");
    });

    var gD = el("g", { "clip-path": dBox.clip }, svg), gR = el("g", { "clip-path": rBox.clip }, svg);
    var gA = el("g", { "clip-path": aBox.clip }, svg), lab = el("g", { "class": "drag-labels", "font-size": size - 1 }, svg);
    function acwCurve(acw) {
      var pts = [];
      for (var q = 0; q <= 60; q++) {
        var cd = 0.2 + q / 60;
        pts.push([xCd(cd), yD(Math.sqrt(4 * acw / (Math.PI * cd)) * 1e3)]);
      }
      return pts;
    }
    function poly(pts, cls, parent) {
      return el("polyline", { points: pts.map(function (p) { return r2(p[0]) + "," + r2(p[1]); }).join(" "), "class": cls }, parent);
    }
    acwLevels.forEach(function (acw, n) {
      var pts = acwCurve(acw);
      poly(pts, "drag", gD);
      var inside = pts.filter(function (p) { return p[1] > dBox.y + 8 && p[1] < dBox.y + dBox.h - 8 && p[0] < dBox.x + dBox.w - 14; });
      if (inside.length) {
        var p = inside[Math.floor(inside.length * (n % 2 ? 0.35 : 0.65))];
        var t = el("text", { x: r2(p[0]), y: r2(p[1] + 3.5), "class": "drag-label", "text-anchor": "middle" }, lab);
        t.textContent = fmtG(acw * 1e4);
      }
      poly([[xR(rhoLo), yK(rhoLo * acw)], [xR(rhoHi), yK(rhoHi * acw)]], "drag", gR);
      var y0 = yK(rhoLo * acw);
      if (y0 > rBox.y + 12 && y0 < rBox.y + rBox.h - 4) {
        var t2 = el("text", { x: r2(xR(rhoLo) + 3), y: r2(y0 - 3), "class": "drag-label", "text-anchor": "start" }, lab);
        t2.textContent = fmtG(acw * 1e4);
      }
    });
    el("line", { x1: r2(xR(rhoSite)), y1: rBox.y, x2: r2(xR(rhoSite)), y2: rBox.y + rBox.h, "class": "site" }, gR);
    var atm = data.atmosphere;
    poly(atm.h_m.map(function (h, i) { return [xR(atm.rho[i]), yA(h)]; }), "drag", gA);
    poly([[aBox.x, yA(data.site.altitude_m)], [xR(rhoSite), yA(data.site.altitude_m)], [xR(rhoSite), aBox.y + aBox.h]], "site", gA);
    var st = el("text", { x: r2(xR(rhoSite) - 4), y: r2(yA(data.site.altitude_m) - 4), "class": "site-label", "text-anchor": "end", "font-size": size - 1 }, svg);
    st.textContent = "site " + data.site.altitude_m.toFixed(0) + " m: ρ = " + rhoSite.toFixed(3);

    if (rocket) {
      var acwR = Math.PI * rocket.diameter * rocket.diameter / 4 * rocket.cd;
      var kR = rhoSite * acwR;
      poly(acwCurve(acwR), "drag rocket-line", gD);
      el("circle", { cx: r2(xCd(rocket.cd)), cy: r2(yD(rocket.diameter * 1e3)), r: 5, "class": "rocket-dot" }, gD);
      poly([[xR(rhoLo), yK(rhoLo * acwR)], [xR(rhoHi), yK(rhoHi * acwR)]], "drag rocket-line", gR);
      el("circle", { cx: r2(xR(rhoSite)), cy: r2(yK(kR)), r: 5, "class": "rocket-dot" }, gR);
      if (aligned) {
        el("line", { x1: r2(xR(rhoSite)), y1: r2(yK(kR)), x2: rBox.x + rBox.w, y2: r2(yK(kR)), "class": "rocket-line" }, gR);
      }
    }
    [dBox, rBox, aBox].forEach(function (b) {
      el("rect", { x: b.x, y: b.y, width: b.w, height: b.h, "class": "frame" }, svg);
    });
    axisText(svg, dBox.x + dBox.w / 2, dBox.y + dBox.h + size + 20, "drag coefficient Cd", "axis-label");
    var dl = axisText(svg, 0, 0, "body diameter d (mm)", "axis-label");
    dl.setAttribute("transform", "translate(" + (narrow ? 10 : 13) + "," + r2(dBox.y + dBox.h / 2) + ") rotate(-90)");
    axisText(svg, dBox.x + dBox.w / 2, dBox.y - 8, "A·Cd in cm²", "axis-label small");
    axisText(svg, rBox.x + rBox.w / 2, rBox.y - 8, "A·Cd (cm²) → K = ρ·A·Cd", "axis-label small");
    axisText(svg, aBox.x + aBox.w / 2, aBox.y + aBox.h + size + 20, "air density ρ (kg/m³)", "axis-label");
    axisText(svg, aBox.x + aBox.w / 2, aBox.y - 8, "U.S. Standard Atmosphere 1976", "axis-label small");
    var al = axisText(svg, 0, 0, "site altitude (km)", "axis-label small");
    al.setAttribute("transform", "translate(" + r2(aBox.x - (narrow ? 28 : 34)) + "," + r2(aBox.y + aBox.h / 2) + ") rotate(-90)");
    return svg;
  }

  /* ---------- the thrust curve ---------- */

  function drawThrust(width) {
    var height = Math.max(160, Math.min(220, width * 0.4)), size = 11;
    var f = { left: 48, top: 12, pw: width - 48 - 12, ph: height - 12 - 38 };
    var t = data.thrust.t, F = data.thrust.f;
    var tMax = t[t.length - 1], fMax = Math.max.apply(null, F) * 1.08;
    var x = function (v) { return f.left + v / tMax * f.pw; };
    var y = function (v) { return f.top + f.ph * (1 - v / fMax); };
    var svg = el("svg", { width: width, height: height, viewBox: "0 0 " + width + " " + height,
      "class": "thrust-svg", role: "img", "aria-label": "thrust curve of " + motor.designation });
    var grid = el("g", { "class": "grid" }, svg), ticks = el("g", { "class": "ticks", "font-size": size }, svg);
    linearTicks(0, tMax, Math.max(3, Math.floor(f.pw / 90))).forEach(function (v) {
      el("line", { x1: r2(x(v)), y1: f.top, x2: r2(x(v)), y2: f.top + f.ph }, grid);
      axisText(ticks, x(v), f.top + f.ph + size + 4, fmtG(v));
    });
    linearTicks(0, fMax, 4).forEach(function (v) {
      el("line", { x1: f.left, y1: r2(y(v)), x2: f.left + f.pw, y2: r2(y(v)) }, grid);
      axisText(ticks, f.left - 4, y(v) + size * 0.35, fmtG(v), "tick", "end");
    });
    var pts = t.map(function (tv, i) { return r2(x(tv)) + "," + r2(y(F[i])); });
    el("polygon", { points: r2(x(t[0])) + "," + r2(y(0)) + " " + pts.join(" ") + " " + r2(x(tMax)) + "," + r2(y(0)), "class": "thrust-area" }, svg);
    el("polyline", { points: pts.join(" "), "class": "thrust-line" }, svg);
    var ya = y(motor.average_thrust_n);
    el("line", { x1: f.left, y1: r2(ya), x2: f.left + f.pw, y2: r2(ya), "class": "thrust-avg" }, svg);
    var at = el("text", { x: f.left + f.pw - 4, y: r2(ya - 4), "class": "tick", "text-anchor": "end", "font-size": size }, svg);
    at.textContent = "average " + motor.average_thrust_n.toFixed(1) + " N";
    el("rect", { x: f.left, y: f.top, width: f.pw, height: f.ph, "class": "frame" }, svg);
    axisText(svg, f.left + f.pw / 2, height - 4, "time from ignition (s)", "axis-label");
    var yl = axisText(svg, 0, 0, "thrust (N)", "axis-label");
    yl.setAttribute("transform", "translate(12," + r2(f.top + f.ph / 2) + ") rotate(-90)");
    return svg;
  }

  /* ---------- readout ---------- */

  function line(label, value, cls) {
    var div = document.createElement("div");
    div.className = "ro " + (cls || "");
    var l = document.createElement("span"); l.className = "ro-label"; l.textContent = label;
    var v = document.createElement("span"); v.className = "ro-value"; v.textContent = value;
    div.appendChild(l); div.appendChild(v);
    return div;
  }

  function showReadout(r, source) {
    var u = RG.rocket.units();
    readoutEl.textContent = "";
    readoutEl.setAttribute("data-source", source);
    readoutEl.setAttribute("data-status", r.status);
    readoutEl.setAttribute("data-m", r.m);
    readoutEl.setAttribute("data-k", r.k);
    ["apogee", "apexTime", "idealDelay", "nearestDelay"].forEach(function (key) {
      var name = "data-" + key.replace(/[A-Z]/g, function (c) { return "-" + c.toLowerCase(); });
      if (r[key] === null) { readoutEl.removeAttribute(name); } else { readoutEl.setAttribute(name, r[key]); }
    });
    var head = document.createElement("div");
    head.className = "ro-head";
    head.textContent = (source === "rocket" ? "Your rocket: " : "") + "m " + RG.units.mass(r.m, u) +
      " · m₀ " + RG.units.mass(r.m - motor.propellant_mass_kg, u) + " · K " + RG.units.k(r.k);
    readoutEl.appendChild(head);
    var grid = document.createElement("div");
    grid.className = "ro-grid";
    if (r.status === "off_chart") {
      var why = { light: "lighter than the chart's lightest rocket", heavy: "heavier than the chart (liftoff thrust/weight below 3)",
        low_k: "K below the chart", high_k: "K above the chart" };
      grid.appendChild(line("outside the chart", r.offChart.map(function (w) { return why[w]; }).join(", "), "warn"));
    } else if (r.status === "no_reading") {
      grid.appendChild(line("no reading", "the rocket does not lift off here, or this is the edge of that region", "warn"));
    } else {
      grid.appendChild(line("apogee", RG.units.height(r.apogee, u), "big apogee"));
      grid.appendChild(line("time to apogee", RG.units.seconds(r.apexTime, 2), "big apex-time"));
      grid.appendChild(line("ideal delay", RG.units.seconds(r.idealDelay, 1), "delay"));
      var nd;
      if (r.nearestDelay === null) {
        nd = motor.plugged ? "plugged motor (no ejection charge)" : "no delays listed";
      } else {
        nd = r.nearestDelay + " s (" + Math.abs(r.delayError).toFixed(1) + " s " +
          (r.delayError >= 0 ? "late" : "early") + ")";
      }
      grid.appendChild(line("nearest delay", nd, "delay"));
    }
    var notes = [];
    if (r.flags & RG.surface.FLAG.noLiftoff) { notes.push("no liftoff"); }
    if (r.flags & RG.surface.FLAG.lowThrustToWeight) { notes.push("thrust/weight < 5: unsafe"); }
    if (r.flags & RG.surface.FLAG.highMach) { notes.push("Mach > 0.8: Cd not credible"); }
    if (r.status === "approximate") { notes.push("next to the no-liftoff region: bilinear, approximate"); }
    if (notes.length) { grid.appendChild(line("⚠", notes.join("; "), "warn")); }
    readoutEl.appendChild(grid);
  }

  function showHint() {
    readoutEl.textContent = "";
    readoutEl.setAttribute("data-source", "none");
    var p = document.createElement("p");
    p.className = "readout-hint";
    p.textContent = "Point at the chart (or tap it) for the apogee, the time to apogee and the delay at that mass and K; enter your rocket to mark it.";
    readoutEl.appendChild(p);
  }

  function rocketPoint() {
    var r = RG.rocket.current();
    return r ? RG.rocket.point(r, motor.loaded_mass_kg, data.surface.density_kg_m3) : null;
  }

  function showAt(x, y, source) {
    var f = view.f;
    x = Math.min(Math.max(x, f.left), f.left + f.pw);
    y = Math.min(Math.max(y, f.top), f.top + f.ph);
    var m = f.mass(x), k = f.k(y);
    crosshair(x, y);
    showReadout(RG.surface.readout(surface, m, k), source);
  }

  function crosshair(x, y) {
    if (x === null) { view.cross.setAttribute("visibility", "hidden"); return; }
    view.ch.v.setAttribute("x1", r2(x)); view.ch.v.setAttribute("x2", r2(x));
    view.ch.h.setAttribute("y1", r2(y)); view.ch.h.setAttribute("y2", r2(y));
    view.ch.dot.setAttribute("cx", r2(x)); view.ch.dot.setAttribute("cy", r2(y));
    view.cross.setAttribute("visibility", "visible");
  }

  function showIdle() {
    if (pinned) {
      var f = view.f;
      crosshair(f.x(pinned.m), f.y(pinned.k));
      showReadout(RG.surface.readout(surface, pinned.m, pinned.k), "pointer");
      return;
    }
    crosshair(null);
    var p = rocketPoint();
    if (p) { showReadout(RG.surface.readout(surface, p.m, p.k), "rocket"); } else { showHint(); }
  }

  function drawRocket() {
    var g = view.rocketG, f = view.f;
    g.textContent = "";
    var p = rocketPoint();
    if (!p) { return; }
    var x = f.x(p.m), y = f.y(p.k);
    el("line", { x1: f.left, y1: r2(y), x2: f.left + f.pw, y2: r2(y), "class": "rocket-line" }, g);
    el("line", { x1: r2(x), y1: f.top, x2: r2(x), y2: f.top + f.ph, "class": "rocket-line" }, g);
    el("circle", { cx: r2(x), cy: r2(y), r: 7, "class": "rocket-dot" }, g);
    var geo = rocketLabel(f, x, y);
    var t = el("text", { x: r2(geo.x), y: r2(geo.y), "class": "rocket-label", "text-anchor": geo.anchor }, g);
    t.textContent = "your rocket";
  }

  /* Where the rocket's label goes: right of the dot, or left of it near the right edge,
   * above it, or below it near the top; with its box (centre, size) for the labels. */
  function rocketLabel(f, x, y) {
    var w = textWidth("your rocket", 13) + 4, h = 17;
    var right = x < f.left + f.pw - w - 16;
    var above = y > f.top + h + 10;
    var lx = x + (right ? 11 : -11), ly = above ? y - 9 : y + 19;
    return { x: lx, y: ly, anchor: right ? "start" : "end",
      cx: right ? lx + w / 2 : lx - w / 2, cy: ly - 5, w: w, h: h };
  }

  /* ---------- page ---------- */

  function draw() {
    var width = Math.floor(figure.clientWidth);
    if (width < 10) { return; }
    var narrow = width < 640;
    // The whole chart in view below the (sticky) readout.
    var room = window.innerHeight - readoutEl.offsetHeight - 24;
    var top = figure.getBoundingClientRect().top + window.scrollY;
    var height = narrow ? Math.round(Math.min(Math.max(width * 1.25, 340), Math.max(room, 400))) :
      Math.round(Math.min(width * 0.7, Math.max(window.innerHeight - top - 12, 460), room));
    view = drawMain(width, height, narrow);
    figure.textContent = "";
    figure.appendChild(view.svg);
    var hw = Math.floor(helperFig.clientWidth);
    var aligned = Math.abs(helperFig.getBoundingClientRect().top - figure.getBoundingClientRect().top) < 2;
    helperFig.textContent = "";
    helperFig.appendChild(drawHelper(hw, view, aligned, RG.rocket.current()));
    thrustFig.textContent = "";
    thrustFig.appendChild(drawThrust(Math.floor(thrustFig.clientWidth)));
    drawRocket();
    wire();
    showIdle();
  }

  function local(ev) {
    var rect = view.svg.getBoundingClientRect();
    return [ev.clientX - rect.left, ev.clientY - rect.top];
  }

  function wire() {
    var hit = view.hit;
    hit.addEventListener("pointermove", function (ev) {
      if (ev.pointerType !== "mouse") { return; }
      var p = local(ev);
      showAt(p[0], p[1], "pointer");
    });
    hit.addEventListener("pointerleave", function (ev) {
      if (ev.pointerType === "mouse") { showIdle(); }
    });
    hit.addEventListener("click", function (ev) {
      // A tap (or click) pins the point; a tap on the pinned crosshair's spot again unpins.
      var p = local(ev), f = view.f;
      var m = f.mass(Math.min(Math.max(p[0], f.left), f.left + f.pw));
      var k = f.k(Math.min(Math.max(p[1], f.top), f.top + f.ph));
      if (pinned && Math.hypot(f.x(pinned.m) - p[0], f.y(pinned.k) - p[1]) < 6) {
        pinned = null;
        showIdle();
        return;
      }
      pinned = { m: m, k: k };
      showAt(p[0], p[1], "pointer");
    });
  }

  function header() {
    var u = RG.rocket.units();
    var delays = motor.delays_s.length ? "delays " + motor.delays_s.join(", ") + " s" + (motor.plugged ? " or plugged" : "") :
      (motor.plugged ? "plugged (no ejection charge)" : "no delays listed");
    var parts = [
      "class " + motor.impulse_class,
      "total impulse " + motor.total_impulse_ns.toFixed(1) + " N·s",
      "average thrust " + motor.average_thrust_n.toFixed(1) + " N",
      "burn time " + motor.burn_time_s.toFixed(2) + " s",
      "propellant " + RG.units.mass(motor.propellant_mass_kg, u),
      "loaded " + RG.units.mass(motor.loaded_mass_kg, u),
      "diameter " + Number(motor.diameter_mm.toFixed(1)) + " mm",
      delays
    ];
    var md = document.getElementById("motor-data");
    md.textContent = "";
    parts.forEach(function (p) { var s = document.createElement("span"); s.textContent = p; md.appendChild(s); });
    var site = document.createElement("span");
    site.className = "site-data";
    site.textContent = "site altitude " + data.site.altitude_m.toFixed(0) + " m, air density " +
      data.site.density_kg_m3.toFixed(4) + " kg/m³, model " + data.site.model;
    md.appendChild(site);
    var q = RG.rocket.query();
    document.getElementById("back").href = "../index.html" + q;
    [["prev", data.prev], ["next", data.next]].forEach(function (pn) {
      var a = document.getElementById(pn[0]);
      if (pn[1]) {
        a.hidden = false;
        a.href = pn[1].page + q;
        a.textContent = pn[0] === "prev" ? "‹ " + pn[1].designation : pn[1].designation + " ›";
      }
    });
    var band = document.querySelector(".legend .band");
    if (band && data.lines.delays.length) {
      var tol = data.lines.delays[0].tolerance_s;
      band.parentNode.lastChild.textContent = "delay ± " + tol + " s: ejection within " + tol + " s of apogee";
    }
    document.getElementById("source").textContent = data.details.source_file + " (" +
      data.details.data_source + ", SHA-256 " + data.details.source_sha256.slice(0, 12) + "…)";
  }

  var resizeTimer = null;
  window.addEventListener("resize", function () {
    clearTimeout(resizeTimer);
    resizeTimer = setTimeout(draw, 120);
  });

  RG.chart = {
    /* Pixel position of (m, K) within the chart's SVG (for tests and links). */
    toPixel: function (m, k) { return { x: view.f.x(m), y: view.f.y(k) }; },
    frame: function () { return view.f; },
    surface: surface
  };

  RG.rocket.init(function () {
    header();
    if (view) {
      pinned = null;
      draw();
    }
  });
  draw();
  document.body.setAttribute("data-ready", "1");
})(window.RG = window.RG || {});
