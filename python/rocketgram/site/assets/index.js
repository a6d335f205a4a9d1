/* rocketgram site: the motor table of index.html (sort, search, filters, guide column).
 *
 * The table's data is the JSON in <script id="rg-catalog"> (layout: rocketgram/site). The
 * guide columns need every motor's surfaces: surfaces.js, loaded once a rocket is given.
 */
(function (RG) {
  "use strict";

  var catalog = JSON.parse(document.getElementById("rg-catalog").textContent);
  var motors = catalog.motors;
  var surfaces = null;      // decoded lazily, per motor
  var rawSurfaces = null;   // from surfaces.js
  var guide = null;         // per motor: readout for the current rocket
  var sort = { key: null, dir: 1 };
  var loading = false;

  var CLASS_ORDER = "1/8A 1/4A 1/2A A B C D E F G H I J K L M N O P Q R S T".split(" ");

  function fmt(v, digits) { return v.toFixed(digits); }
  function delaysText(m) {
    var t = m.delays_s.map(function (d) { return String(d); }).join(", ");
    if (m.plugged) { t = t ? t + ", P" : "P"; }
    return t || "–";
  }

  function statusOf(r) {
    if (!r) { return { text: "", cls: "" }; }
    if (r.status === "off_chart") {
      var why = { light: "lighter than the chart", heavy: "too heavy (T/W < 3)",
        low_k: "K below the chart", high_k: "K above the chart" };
      return { text: r.offChart.map(function (w) { return why[w]; }).join(", "), cls: "off" };
    }
    if (r.status === "no_reading" || (r.flags & RG.surface.FLAG.noLiftoff)) {
      return { text: "no liftoff", cls: "off" };
    }
    var notes = [];
    if (r.flags & RG.surface.FLAG.lowThrustToWeight) { notes.push("T/W < 5"); }
    if (r.flags & RG.surface.FLAG.highMach) { notes.push("Mach > 0.8"); }
    if (r.status === "approximate") { notes.push("approx."); }
    return notes.length ? { text: notes.join(", "), cls: "warn" } : { text: "ok", cls: "ok" };
  }

  /* The columns: key, heading, sort value, cell text, numeric. */
  var COLUMNS = [
    { key: "designation", head: "motor", value: function (m) { return m.designation; },
      cell: function (m) {
        var a = document.createElement("a");
        a.href = m.page + RG.rocket.query();
        a.textContent = m.designation;
        a.className = "motor-link";
        return a;
      } },
    { key: "manufacturer", head: "manufacturer", value: function (m) { return m.manufacturer; },
      text: function (m) { return m.manufacturer; } },
    { key: "impulse_class", head: "class", value: function (m) {
        var i = CLASS_ORDER.indexOf(m.impulse_class); return i < 0 ? 99 : i; },
      text: function (m) { return m.impulse_class; } },
    { key: "total_impulse_ns", head: "total impulse (N·s)", num: true,
      value: function (m) { return m.total_impulse_ns; },
      text: function (m) { return fmt(m.total_impulse_ns, 1); } },
    { key: "burn_time_s", head: "burn time (s)", num: true, value: function (m) { return m.burn_time_s; },
      text: function (m) { return fmt(m.burn_time_s, 2); } },
    { key: "average_thrust_n", head: "avg. thrust (N)", num: true,
      value: function (m) { return m.average_thrust_n; },
      text: function (m) { return fmt(m.average_thrust_n, 1); } },
    { key: "diameter_mm", head: "diameter (mm)", num: true, value: function (m) { return m.diameter_mm; },
      text: function (m) { return String(Number(m.diameter_mm.toFixed(1))); } },
    { key: "delays", head: "delays (s)", value: function (m) {
        return m.delays_s.length ? m.delays_s[0] : (m.plugged ? 1e6 : 1e7); },
      text: delaysText },
    { key: "g_apogee", head: "apogee", num: true, guide: true,
      value: function (m, g) { return g && g.apogee !== null ? g.apogee : null; },
      text: function (m, g) { return g && g.apogee !== null ? RG.units.height(g.apogee, RG.rocket.units()) : "–"; } },
    { key: "g_time", head: "time to apogee", num: true, guide: true,
      value: function (m, g) { return g && g.apexTime !== null ? g.apexTime : null; },
      text: function (m, g) { return g && g.apexTime !== null ? RG.units.seconds(g.apexTime) : "–"; } },
    { key: "g_ideal", head: "ideal delay", num: true, guide: true,
      value: function (m, g) { return g && g.idealDelay !== null ? g.idealDelay : null; },
      text: function (m, g) { return g && g.idealDelay !== null ? RG.units.seconds(g.idealDelay) : "–"; } },
    { key: "g_nearest", head: "nearest delay", num: true, guide: true,
      value: function (m, g) { return g && g.nearestDelay !== null ? Math.abs(g.delayError) : null; },
      text: function (m, g) {
        if (!g || g.idealDelay === null) { return "–"; }
        if (g.nearestDelay === null) { return m.plugged ? "plugged" : "none sold"; }
        var e = g.delayError;
        return g.nearestDelay + " s (" + fmt(Math.abs(e), 1) + (e >= 0 ? " late)" : " early)");
      } },
    { key: "g_status", head: "status", guide: true,
      value: function (m, g) { var s = statusOf(g); return s.cls === "ok" ? 0 : s.cls === "warn" ? 1 : s.cls ? 2 : 3; },
      cell: function (m, g) {
        var s = statusOf(g), span = document.createElement("span");
        span.className = "status " + s.cls;
        span.textContent = s.text;
        return span;
      } }
  ];

  // The guide columns come right after the motor (on a phone they are what is looked for);
  // the manufacturer column only when there are several.
  var several = motors.some(function (m) { return m.manufacturer !== motors[0].manufacturer; });
  COLUMNS = [COLUMNS[0]].concat(COLUMNS.filter(function (c) { return c.guide; }),
    COLUMNS.slice(1).filter(function (c) { return !c.guide && (several || c.key !== "manufacturer"); }));

  var table = document.getElementById("motors");
  var headRow = table.tHead.rows[0];
  var body = table.tBodies[0];
  var search = document.getElementById("search");
  var fDiam = document.getElementById("filter-diameter");
  var fClass = document.getElementById("filter-class");
  var count = document.getElementById("count");
  var fFits = document.getElementById("filter-fits");
  var fitsBox = document.getElementById("fits-box");
  var note = document.getElementById("guide-note");

  function header() {
    headRow.textContent = "";
    COLUMNS.forEach(function (c) {
      if (c.guide && !guide) { return; }
      var th = document.createElement("th");
      th.scope = "col";
      th.className = (c.num ? "num " : "") + (c.guide ? "guide " : "") + "col-" + c.key;
      var b = document.createElement("button");
      b.type = "button";
      b.textContent = c.head;
      b.setAttribute("data-key", c.key);
      b.addEventListener("click", function () {
        sort.dir = sort.key === c.key ? -sort.dir : 1;
        sort.key = c.key;
        render();
      });
      th.appendChild(b);
      if (sort.key === c.key) { th.setAttribute("aria-sort", sort.dir > 0 ? "ascending" : "descending"); }
      headRow.appendChild(th);
    });
  }

  function compare(a, b) {
    if (a === null && b === null) { return 0; }
    if (a === null) { return 1; }     // no value last, either direction
    if (b === null) { return -1; }
    if (typeof a === "string") { return a.localeCompare(b, undefined, { numeric: true }) * sort.dir; }
    return (a - b) * sort.dir;
  }

  function matches(m, words) {
    var hay = (m.designation + " " + m.common_name + " " + m.manufacturer + " " +
      m.manufacturer_abbrev + " " + m.impulse_class + " " + m.diameter_mm + "mm " +
      m.diameter_mm + " mm").toLowerCase();
    return words.every(function (w) { return hay.indexOf(w) >= 0; });
  }

  function render() {
    header();
    var words = search.value.toLowerCase().split(/\s+/).filter(Boolean);
    var idx = [];
    motors.forEach(function (m, i) {
      if (fDiam.value && String(m.diameter_mm) !== fDiam.value) { return; }
      if (fClass.value && m.impulse_class !== fClass.value) { return; }
      if (words.length && !matches(m, words)) { return; }
      if (guide && fFits.checked && guide[i].apogee === null) { return; }
      idx.push(i);
    });
    if (sort.key) {
      var col = COLUMNS.filter(function (c) { return c.key === sort.key; })[0];
      idx.sort(function (a, b) {
        var g = guide || [];
        return compare(col.value(motors[a], g[a]), col.value(motors[b], g[b])) || a - b;
      });
    }
    var frag = document.createDocumentFragment();
    idx.forEach(function (i) {
      var m = motors[i], g = guide ? guide[i] : null;
      var tr = document.createElement("tr");
      tr.setAttribute("data-slug", m.slug);
      if (g) {
        // The guide's numbers at full precision, for scripts and tests.
        tr.setAttribute("data-status", g.status);
        tr.setAttribute("data-flags", g.flags);
        ["apogee", "apexTime", "idealDelay", "nearestDelay"].forEach(function (key) {
          if (g[key] !== null) {
            tr.setAttribute("data-" + key.replace(/[A-Z]/g, function (c) { return "-" + c.toLowerCase(); }), g[key]);
          }
        });
      }
      COLUMNS.forEach(function (c) {
        if (c.guide && !guide) { return; }
        var td = document.createElement(c.key === "designation" ? "th" : "td");
        if (c.key === "designation") { td.scope = "row"; }
        td.className = (c.num ? "num " : "") + (c.guide ? "guide " : "") + "col-" + c.key;
        if (c.cell) { td.appendChild(c.cell(m, g)); } else { td.textContent = c.text(m, g); }
        tr.appendChild(td);
      });
      frag.appendChild(tr);
    });
    body.textContent = "";
    body.appendChild(frag);
    count.textContent = idx.length === motors.length ? motors.length + " motors" :
      idx.length + " of " + motors.length + " motors";
  }

  function options(select, values, label) {
    values.forEach(function (v) {
      var o = document.createElement("option");
      o.value = String(v);
      o.textContent = label(v);
      select.appendChild(o);
    });
  }

  function surfaceOf(i) {
    if (!surfaces[i]) { surfaces[i] = RG.surface.load(rawSurfaces[i]); }
    return surfaces[i];
  }

  function computeGuide(r) {
    guide = motors.map(function (m, i) {
      var s = surfaceOf(i);
      var p = RG.rocket.point(r, m.loaded_mass_kg, s.block.density_kg_m3);
      return RG.surface.readout(s, p.m, p.k);
    });
    var u = r.units;
    note.hidden = false;
    note.textContent = "Guide columns for " + RG.units.mass(r.mass, u) + " dry, " +
      RG.units.diameter(r.diameter, u) + ", Cd " + r.cd + " (liftoff mass: plus the loaded motor).";
  }

  RG.receiveSurfaces = function (data) {
    if (data.format !== catalog.format || data.version !== catalog.version) {
      throw new Error("surfaces.js has format " + data.format + " " + data.version +
        ", the page expects " + catalog.format + " " + catalog.version);
    }
    rawSurfaces = data.surfaces;
    surfaces = new Array(rawSurfaces.length);
    RG.siteSurfaces = rawSurfaces;
  };

  function onRocket(r) {
    fitsBox.hidden = !r;
    if (!r) {
      guide = null;
      note.hidden = true;
      if (sort.key && sort.key.indexOf("g_") === 0) { sort.key = null; }
      render();
      return;
    }
    if (rawSurfaces) {
      computeGuide(r);
      render();
      return;
    }
    note.hidden = false;
    note.textContent = "Loading the charts' surfaces…";
    if (loading) { return; }
    loading = true;
    var s = document.createElement("script");
    s.src = "surfaces.js";
    s.onload = function () {
      loading = false;
      var now = RG.rocket.current();
      if (now) { computeGuide(now); }
      render();
      document.body.setAttribute("data-guide", "ready");
    };
    s.onerror = function () {
      loading = false;
      note.textContent = "surfaces.js could not be loaded: the guide column needs it beside index.html.";
    };
    document.head.appendChild(s);
  }

  var diams = motors.map(function (m) { return m.diameter_mm; })
    .filter(function (v, i, a) { return a.indexOf(v) === i; }).sort(function (a, b) { return a - b; });
  options(fDiam, diams, function (v) { return Number(v.toFixed(1)) + " mm"; });
  var classes = motors.map(function (m) { return m.impulse_class; })
    .filter(function (v, i, a) { return a.indexOf(v) === i; })
    .sort(function (a, b) { return CLASS_ORDER.indexOf(a) - CLASS_ORDER.indexOf(b); });
  options(fClass, classes, function (v) { return v; });

  [search, fDiam, fClass, fFits].forEach(function (el) {
    el.addEventListener("input", render);
    el.addEventListener("change", render);
  });
  render();
  RG.rocket.init(onRocket);
  document.body.setAttribute("data-ready", "1");
})(window.RG = window.RG || {});
