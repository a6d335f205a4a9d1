/* rocketgram site: the rocket form, shared by the index and the charts (RG.rocket).
 *
 * A rocket is {mass: dry mass without motor (kg), diameter (m), cd, units: "metric" |
 * "imperial"}. It comes from the page's URL (?mass=1.2kg&diameter=54mm&cd=0.5&units=metric,
 * values with units as on the command line), else from the last rocket entered (local
 * storage), and is written to both when the form is submitted, so a link can be shared and
 * every page shows the same rocket. On a motor, the liftoff mass is the dry mass plus the
 * loaded motor, and K = rho A Cd with A = pi d^2 / 4 at the site's air density.
 */
(function (RG) {
  "use strict";

  var KEY = "rocketgram.rocket";
  var listeners = [];
  var current = null;

  function valid(r) {
    return r && isFinite(r.mass) && r.mass > 0 && isFinite(r.diameter) && r.diameter > 0 &&
      isFinite(r.cd) && r.cd > 0;
  }

  /* Checks the numbers and names what is wrong (throws Error). */
  function check(r) {
    if (!(r.mass > 0) || r.mass > 1000) { throw new Error("dry mass: give a mass above 0 and up to 1000 kg"); }
    if (!(r.diameter > 0) || r.diameter > 2) { throw new Error("diameter: give a diameter above 0 and up to 2 m"); }
    if (!(r.cd > 0) || r.cd > 5) { throw new Error("Cd: give a drag coefficient above 0 and up to 5"); }
    return r;
  }

  function fromParams(search) {
    var p = new URLSearchParams(search);
    if (!p.has("mass") && !p.has("diameter") && !p.has("cd")) { return null; }
    var units = p.get("units") === "imperial" ? "imperial" : "metric";
    return check({
      mass: RG.units.parseMass(p.get("mass") || "", units),
      diameter: RG.units.parseDiameter(p.get("diameter") || "", units),
      cd: Number(p.get("cd")),
      units: units
    });
  }

  function fromStorage() {
    try {
      var r = JSON.parse(window.localStorage.getItem(KEY) || "null");
      return valid(r) ? r : null;
    } catch (e) {
      return null;
    }
  }

  /* The query string of a rocket ("" for none): SI values with their units. */
  function query(r) {
    r = r === undefined ? current : r;
    if (!valid(r)) { return ""; }
    var n = function (v) { return String(Number(v.toPrecision(7))); };
    return "?mass=" + n(r.mass) + "kg&diameter=" + n(r.diameter * 1e3) + "mm&cd=" + n(r.cd) +
      "&units=" + (r.units || "metric");
  }

  /* Liftoff mass (kg) and K (kg/m) of the rocket on a motor. */
  function point(r, loadedMassKg, densityKgM3) {
    return {
      m: r.mass + loadedMassKg,
      k: densityKgM3 * Math.PI * r.diameter * r.diameter / 4 * r.cd
    };
  }

  /* The unit system to show: the rocket's, else the form's choice. */
  function units() {
    var form = document.getElementById("rocket-form");
    return current ? current.units : (form ? form.units.value : "metric");
  }

  function set(r, fromForm) {
    current = r;
    try {
      if (r) { window.localStorage.setItem(KEY, JSON.stringify(r)); } else { window.localStorage.removeItem(KEY); }
    } catch (e) { /* storage may be off: the URL still carries the rocket */ }
    if (fromForm) {
      try { window.history.replaceState(null, "", window.location.pathname + query(r)); } catch (e2) { /* ignore */ }
    }
    listeners.forEach(function (f) { f(r); });
  }

  /* Wires the form of the page; onChange(rocket or null) runs now and on every change. */
  function init(onChange) {
    var form = document.getElementById("rocket-form");
    var error = document.getElementById("rocket-error");
    var link = document.getElementById("rocket-link");
    listeners.push(onChange);
    var summary = document.getElementById("rocket-summary");
    listeners.push(function (r) {
      link.hidden = !r;
      link.href = window.location.pathname.split("/").pop() + query(r);
      summary.textContent = r ? RG.units.mass(r.mass, r.units) + " dry, " +
        RG.units.diameter(r.diameter, r.units) + ", Cd " + r.cd : "none (open to enter one)";
    });

    function hints(system) {
      form.querySelectorAll("[data-hint]").forEach(function (el) {
        el.textContent = RG.units.SYSTEMS[system][el.getAttribute("data-hint") + "Hint"];
      });
    }
    function fill(r) {
      var system = r ? r.units : form.units.value;
      form.units.value = system;
      hints(system);
      if (!r) { return; }
      form.mass.value = RG.units.massField(r.mass, system);
      form.diameter.value = RG.units.diameterField(r.diameter, system);
      form.cd.value = String(r.cd);
    }

    var start = null;
    try {
      start = fromParams(window.location.search);
    } catch (e) {
      error.textContent = "The link's rocket: " + e.message;
    }
    if (!start) { start = fromStorage(); }
    fill(start);
    // With a rocket already given, the form folds to its one-line summary.
    if (start) { document.getElementById("rocket-box").open = false; }

    form.addEventListener("submit", function (ev) {
      ev.preventDefault();
      var system = form.units.value;
      try {
        var r = check({
          mass: RG.units.parseMass(form.mass.value, system),
          diameter: RG.units.parseDiameter(form.diameter.value, system),
          cd: Number(String(form.cd.value).trim()),
          units: system
        });
        if (!String(form.cd.value).trim() || !isFinite(r.cd)) { throw new Error("Cd: give a number such as 0.5"); }
        error.textContent = "";
        set(r, true);
      } catch (e) {
        error.textContent = e.message;
      }
    });
    form.units.addEventListener("change", function () {
      var system = form.units.value;
      hints(system);
      if (current) {
        var r = { mass: current.mass, diameter: current.diameter, cd: current.cd, units: system };
        fill(r);
        set(r, true);
      } else {
        listeners.forEach(function (f) { f(null); });
      }
    });
    document.getElementById("rocket-clear").addEventListener("click", function () {
      form.mass.value = "";
      form.diameter.value = "";
      form.cd.value = "";
      error.textContent = "";
      set(null, true);
    });
    set(start, false);
  }

  RG.rocket = {
    init: init,
    query: query,
    point: point,
    units: units,
    current: function () { return current; }
  };
})(window.RG = window.RG || {});
