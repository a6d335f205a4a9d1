/* rocketgram site: values with units, typed in and shown (RG.units).
 *
 * Parsing mirrors the command line's parser (crates/rocketgram-io/src/units.rs): a number, an
 * optional space, an optional unit; a bare number is in the unit system's default unit (kg or
 * lb for masses, mm or in for diameters). tests/python/test_site_browser.py checks this parser
 * against rocketgram.parse_mass and rocketgram.parse_diameter on the same inputs.
 */
(function (RG) {
  "use strict";

  var LENGTH = { mm: 1e-3, cm: 1e-2, m: 1, km: 1e3, in: 0.0254, inch: 0.0254,
    inches: 0.0254, '"': 0.0254, ft: 0.3048, feet: 0.3048, foot: 0.3048, "'": 0.3048 };
  var MASS = { g: 1e-3, kg: 1, oz: 0.028349523125, lb: 0.45359237, lbs: 0.45359237 };
  var FT = 0.3048;
  var LB = 0.45359237;
  var OZ = 0.028349523125;
  var IN = 0.0254;

  /* The unit systems: a bare number's unit per quantity, and the names shown. */
  var SYSTEMS = {
    metric: { mass: "kg", diameter: "mm", massHint: "kg (or 850 g)", diameterHint: "mm" },
    imperial: { mass: "lb", diameter: "in", massHint: "lb (or 12 oz)", diameterHint: "in" }
  };

  /* Splits "4.5 kg" into [4.5, "kg"]; throws an Error naming the input. */
  function split(text) {
    var s = String(text).trim();
    var m = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?/.exec(s);
    if (!m) { throw new Error("“" + text + "” does not start with a number"); }
    var value = Number(m[0]);
    if (!isFinite(value)) { throw new Error("“" + text + "” is not a finite number"); }
    return [value, s.slice(m[0].length).trim().toLowerCase()];
  }

  function parseWith(text, table, bareUnit, quantity) {
    var parts = split(text);
    var unit = parts[1] || bareUnit;
    if (!Object.prototype.hasOwnProperty.call(table, unit)) {
      throw new Error("unknown " + quantity + " unit “" + parts[1] + "” (use " +
        Object.keys(table).filter(function (u) { return /^[a-z]+$/.test(u); }).join(", ") + ")");
    }
    return parts[0] * table[unit];
  }

  /* A mass in kg from text; a bare number is kg (metric) or lb (imperial). */
  function parseMass(text, system) {
    return parseWith(text, MASS, SYSTEMS[system || "metric"].mass, "mass");
  }

  /* A diameter in m from text; a bare number is mm (metric) or in (imperial). */
  function parseDiameter(text, system) {
    return parseWith(text, LENGTH, SYSTEMS[system || "metric"].diameter, "length");
  }

  function fixed(v, digits) {
    return v.toFixed(digits);
  }

  /* Height (m) for display: whole metres or feet. */
  function height(m, system) {
    return system === "imperial" ? fixed(m / FT, 0) + " ft" : fixed(m, 0) + " m";
  }

  /* Mass (kg) for display: g below 1 kg, oz below 1 lb. */
  function mass(kg, system) {
    if (system === "imperial") {
      return kg < LB ? fixed(kg / OZ, 1) + " oz" : fixed(kg / LB, 2) + " lb";
    }
    return kg < 1 ? fixed(kg * 1e3, 0) + " g" : fixed(kg, 3) + " kg";
  }

  /* Diameter (m) for display. */
  function diameter(m, system) {
    return system === "imperial" ? fixed(m / IN, 2) + " in" : fixed(m * 1e3, 1) + " mm";
  }

  /* A value as the text field shows it, in the system's bare unit (no unit written). */
  function massField(kg, system) {
    return String(Number((system === "imperial" ? kg / LB : kg).toPrecision(6)));
  }
  function diameterField(m, system) {
    return String(Number((system === "imperial" ? m / IN : m * 1e3).toPrecision(6)));
  }

  /* Time (s) for display. */
  function seconds(s, digits) {
    return fixed(s, digits === undefined ? 1 : digits) + " s";
  }

  /* K (kg/m) for display: four significant digits. */
  function k(kgPerM) {
    return Number(kgPerM.toPrecision(4)).toString() + " kg/m";
  }

  RG.units = {
    SYSTEMS: SYSTEMS,
    parseMass: parseMass,
    parseDiameter: parseDiameter,
    height: height,
    mass: mass,
    diameter: diameter,
    massField: massField,
    diameterField: diameterField,
    seconds: seconds,
    k: k
  };
})(window.RG = window.RG || {});
