/* rocketgram site: a motor's surfaces and the readout at a point (RG.surface).
 *
 * The surfaces (apogee and time to apogee over liftoff mass m and K) come from the record as
 * 16-bit codes on the record's grid, refined by half steps in the two outer cells of each axis
 * (layout: rocketgram/site/__init__.py). They are interpolated in the chart's coordinates (m
 * linear, log10 K when the K axis is logarithmic) by a tensor-product cubic (4 x 4 nodes,
 * Lagrange weights on the nodes' positions): exact for cubics, error O(h^4). Grid points where the rocket does not lift off carry no value; next to them the 4 x 4
 * stencil is shifted away from them (same order), and where no such stencil exists but the
 * cell's four corners fly, the readout is bilinear and marked approximate. A point in a cell
 * with a corner that does not fly has no reading. The error of exactly this code against the
 * engine is measured by benches/site_interpolation.py and asserted by
 * tests/python/test_site_browser.py.
 *
 * The masks a point lies in (readout.flags) come from the masked regions of the block
 * (rocketgram.masks: the traced limit lines joined along the chart's border): a point is in a
 * region where the winding number of its loops (each Bézier segment flattened to 16 chords,
 * in the chart's unit square) is not zero, or, for a region that keeps grid cells (rockets
 * that sink back before burnout; every region of a record without limit lines), where the
 * bilinear interpolation of the flag's 0/1 grid exceeds 1/2 there.
 */
(function (RG) {
  "use strict";

  var NO_VALUE = 65535;
  var SCALE = 10000;  // rocketgram.site.COORD_SCALE
  var CHORDS = 16;     // per Bézier segment, for the winding number
  var FLAG = { lowThrustToWeight: 1, highMach: 2, noLiftoff: 4 };

  function bytes(b64) {
    var bin = atob(b64);
    var out = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) { out[i] = bin.charCodeAt(i); }
    return out;
  }

  /* A quantised surface {offset, step, codes} to values (NaN where the code is NO_VALUE). */
  function decode(q, n) {
    var b = bytes(q.codes);
    if (b.length !== 2 * n) { throw new Error("surface has " + b.length / 2 + " values, not " + n); }
    var out = new Float64Array(n);
    for (var i = 0; i < n; i++) {
      var c = b[2 * i] | (b[2 * i + 1] << 8);
      out[i] = c === NO_VALUE ? NaN : q.offset + q.step * c;
    }
    return out;
  }

  /* The chart coordinate of a value on an axis: the value itself or its log10. */
  function coord(axis, v) {
    return axis.scale === "log" ? Math.log(v) / Math.LN10 : v;
  }
  function uncoord(axis, c) {
    return axis.scale === "log" ? Math.pow(10, c) : c;
  }

  /* A PIECE (flat control points, times SCALE) as a closed polygon in the unit square. */
  function flatten(piece) {
    var out = [];
    for (var s = 2; s + 5 < piece.length; s += 6) {
      var x0 = piece[s - 2], y0 = piece[s - 1], x1 = piece[s], y1 = piece[s + 1];
      var x2 = piece[s + 2], y2 = piece[s + 3], x3 = piece[s + 4], y3 = piece[s + 5];
      for (var q = 0; q < CHORDS; q++) {
        var t = q / CHORDS, u = 1 - t;
        var a = u * u * u, b = 3 * u * u * t, c = 3 * u * t * t, d = t * t * t;
        out.push([(a * x0 + b * x1 + c * x2 + d * x3) / SCALE, (a * y0 + b * y1 + c * y2 + d * y3) / SCALE]);
      }
    }
    return out;
  }

  /* The winding number of closed polygons around (x, y). */
  function winding(polys, x, y) {
    var w = 0;
    polys.forEach(function (p) {
      for (var i = 0; i < p.length; i++) {
        var a = p[i], b = p[(i + 1) % p.length];
        var cross = (b[0] - a[0]) * (y - a[1]) - (x - a[0]) * (b[1] - a[1]);
        if (a[1] <= y) {
          if (b[1] > y && cross > 0) { w++; }
        } else if (b[1] <= y && cross < 0) {
          w--;
        }
      }
    });
    return w;
  }

  /* Decodes one motor's surface block (see the data layout). nm, nk: nodes per axis; the
   * nodes' positions px, py are in steps of the record's grid (0 to n - 1). */
  function load(block) {
    var nm = block.mass.nodes.length, nk = block.k.nodes.length;
    var s = {
      block: block,
      nm: nm,
      nk: nk,
      px: block.mass.nodes,
      py: block.k.nodes,
      mass: block.mass,
      k: block.k,
      x0: coord(block.mass, block.mass.lo),
      x1: coord(block.mass, block.mass.hi),
      y0: coord(block.k, block.k.lo),
      y1: coord(block.k, block.k.hi),
      apogee: decode(block.apogee_m, nm * nk),
      apexTime: decode(block.apex_time_s, nm * nk),
      flags: bytes(block.flags),
      burnTime: block.burn_time_s,
      delays: block.delays_s,
      heaviest: block.heaviest_liftoff_mass_kg,
      masks: (block.masks || []).map(function (mk) {
        return { name: mk.name, bit: mk.bit, cls: mk["class"], hatch: mk.hatch, traced: mk.traced,
          cells: mk.cells, loops: mk.loops, boundary: mk.boundary, polys: mk.loops.map(flatten) };
      })
    };
    s.dx = (s.x1 - s.x0) / (block.mass.n - 1);
    s.dy = (s.y1 - s.y0) / (block.k.n - 1);
    return s;
  }

  function flies(s, i, j) {
    return (s.flags[j * s.nm + i] & FLAG.noLiftoff) === 0 && !isNaN(s.apogee[j * s.nm + i]);
  }

  /* Lagrange weights of the 4 nodes start..start+3 (positions pos) at position u. */
  function weights(u, pos, start) {
    var w = [1, 1, 1, 1];
    for (var a = 0; a < 4; a++) {
      for (var b = 0; b < 4; b++) {
        if (a !== b) { w[a] *= (u - pos[start + b]) / (pos[start + a] - pos[start + b]); }
      }
    }
    return w;
  }

  /* The cell [i, i+1] of the node positions pos that holds u (clamped to the ends). */
  function cellOf(pos, u) {
    var lo = 0, hi = pos.length - 2;
    while (lo < hi) {
      var mid = (lo + hi + 1) >> 1;
      if (pos[mid] <= u) { lo = mid; } else { hi = mid - 1; }
    }
    return lo;
  }

  /* Stencil starts for the cell [i, i+1] on an axis of n points, preferred first. */
  function starts(i, n) {
    var out = [];
    [i - 1, i, i - 2].forEach(function (st) {
      if (st >= 0 && st + 3 <= n - 1 && out.indexOf(st) < 0) { out.push(st); }
    });
    return out;
  }

  function stencilFlies(s, si, sj) {
    for (var j = sj; j < sj + 4; j++) {
      for (var i = si; i < si + 4; i++) {
        if (!flies(s, i, j)) { return false; }
      }
    }
    return true;
  }

  function tensor(values, s, si, sj, wi, wj) {
    var sum = 0;
    for (var b = 0; b < 4; b++) {
      var row = (sj + b) * s.nm;
      var acc = 0;
      for (var a = 0; a < 4; a++) { acc += wi[a] * values[row + si + a]; }
      sum += wj[b] * acc;
    }
    return sum;
  }

  /* The flag bits that hold at fractional grid position (u, v): a bit holds where the
   * bilinear interpolation of its 0/1 grid exceeds 1/2 (the shading's boundary). */
  function flagsAt(s, i, j, tu, tv) {
    var out = 0;
    [FLAG.lowThrustToWeight, FLAG.highMach, FLAG.noLiftoff].forEach(function (bit) {
      var f = function (ii, jj) { return (s.flags[jj * s.nm + ii] & bit) ? 1 : 0; };
      var v = (1 - tu) * (1 - tv) * f(i, j) + tu * (1 - tv) * f(i + 1, j) +
        (1 - tu) * tv * f(i, j + 1) + tu * tv * f(i + 1, j + 1);
      if (v > 0.5) { out |= bit; }
    });
    return out;
  }

  /* The mass (kg) at node i of the mass axis. */
  function nodeMass(s, i) {
    return s.mass.lo + s.px[i] / (s.mass.n - 1) * (s.mass.hi - s.mass.lo);
  }

  /* Whether a mask's grid cells hold the node (i, j): the flag is set there and, for a traced
   * region, the node is lighter than the heaviest liftoff mass (heavier ones are in the
   * region's loops). */
  function cellFlag(s, mk, i, j) {
    if (!(s.flags[j * s.nm + i] & mk.bit)) { return false; }
    return !mk.traced || s.heaviest === null || nodeMass(s, i) < s.heaviest;
  }

  /* The flag bits of the masked regions that hold (m, K); (i, j, tu, tv) locate it in the
   * node grid (see flagsAt). */
  function maskFlags(s, m, k, i, j, tu, tv) {
    if (!s.masks.length) { return flagsAt(s, i, j, tu, tv); }
    var x = (coord(s.mass, m) - s.x0) / (s.x1 - s.x0), y = (coord(s.k, k) - s.y0) / (s.y1 - s.y0);
    var out = 0;
    s.masks.forEach(function (mk) {
      var on = mk.polys.length > 0 && winding(mk.polys, x, y) !== 0;
      if (!on && mk.cells) {
        var f = function (ii, jj) { return cellFlag(s, mk, ii, jj) ? 1 : 0; };
        on = (1 - tu) * (1 - tv) * f(i, j) + tu * (1 - tv) * f(i + 1, j) +
          (1 - tu) * tv * f(i, j + 1) + tu * tv * f(i + 1, j + 1) > 0.5;
      }
      if (on) { out |= mk.bit; }
    });
    return out;
  }

  /* The sold delay nearest to an ideal delay (s), or null for a motor sold without one. */
  function nearestDelay(delays, ideal) {
    var best = null;
    delays.forEach(function (d) {
      if (best === null || Math.abs(d - ideal) < Math.abs(best - ideal)) { best = d; }
    });
    return best;
  }

  /* The readout at liftoff mass m (kg) and K (kg/m):
   *   {status: "ok" | "approximate" | "off_chart" | "no_reading", m, k, apogee, apexTime,
   *    idealDelay, nearestDelay, delayError, flags, offChart: "" | "light" | "heavy" | ...}
   * apogee and the times are null unless the status is "ok" or "approximate". */
  function readout(s, m, k) {
    var r = { m: m, k: k, status: "ok", apogee: null, apexTime: null, idealDelay: null,
      nearestDelay: null, delayError: null, flags: 0, offChart: [] };
    var u = (coord(s.mass, m) - s.x0) / s.dx;
    var v = (coord(s.k, k) - s.y0) / s.dy;
    var eps = 1e-9;
    if (u < -eps) { r.offChart.push("light"); }
    if (u > s.block.mass.n - 1 + eps) { r.offChart.push("heavy"); }
    if (v < -eps) { r.offChart.push("low_k"); }
    if (v > s.block.k.n - 1 + eps) { r.offChart.push("high_k"); }
    if (r.offChart.length || !isFinite(u) || !isFinite(v)) { r.status = "off_chart"; return r; }
    var i = cellOf(s.px, u), j = cellOf(s.py, v);
    var tu = Math.min(Math.max((u - s.px[i]) / (s.px[i + 1] - s.px[i]), 0), 1);
    var tv = Math.min(Math.max((v - s.py[j]) / (s.py[j + 1] - s.py[j]), 0), 1);
    r.flags = maskFlags(s, m, k, i, j, tu, tv);
    if (!(flies(s, i, j) && flies(s, i + 1, j) && flies(s, i, j + 1) && flies(s, i + 1, j + 1))) {
      r.status = "no_reading";
      return r;
    }
    var si = starts(i, s.nm), sj = starts(j, s.nk), found = false;
    for (var b = 0; b < sj.length && !found; b++) {
      for (var a = 0; a < si.length && !found; a++) {
        if (stencilFlies(s, si[a], sj[b])) {
          var wi = weights(u, s.px, si[a]), wj = weights(v, s.py, sj[b]);
          r.apogee = tensor(s.apogee, s, si[a], sj[b], wi, wj);
          r.apexTime = tensor(s.apexTime, s, si[a], sj[b], wi, wj);
          found = true;
        }
      }
    }
    if (!found) {
      var bl = [(1 - tu) * (1 - tv), tu * (1 - tv), (1 - tu) * tv, tu * tv];
      var at = function (vals) {
        return bl[0] * vals[j * s.nm + i] + bl[1] * vals[j * s.nm + i + 1] +
          bl[2] * vals[(j + 1) * s.nm + i] + bl[3] * vals[(j + 1) * s.nm + i + 1];
      };
      r.apogee = at(s.apogee);
      r.apexTime = at(s.apexTime);
      r.status = "approximate";
    }
    r.idealDelay = r.apexTime - s.burnTime;
    r.nearestDelay = nearestDelay(s.delays, r.idealDelay);
    if (r.nearestDelay !== null) { r.delayError = r.nearestDelay - r.idealDelay; }
    return r;
  }

  /* Readouts at many points [[m, K], ...] (used by the error measurement). */
  function readoutMany(s, points) {
    return points.map(function (p) { return readout(s, p[0], p[1]); });
  }

  RG.surface = {
    FLAG: FLAG,
    load: load,
    readout: readout,
    readoutMany: readoutMany,
    coord: coord,
    uncoord: uncoord,
    cellFlag: cellFlag,
    winding: winding,
    nearestDelay: nearestDelay
  };
})(window.RG = window.RG || {});
