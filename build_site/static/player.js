/* The hero player: recorded playback over the hero poster's own SVG, its controls,
 * the training-curve points that choose which policy it shows, and the loader of live
 * play.
 *
 * Our own small script, no framework, no bundler, a classic script so it also runs from
 * file://. The poster is frame 0: the viewer moves the poster's per-geom elements
 * (id="hero-geom-<geom>") rigidly with their bodies, scrolls the ground with a camera
 * that frames the whole body (from the drawn geoms' extents, whatever the robot; a
 * robot that stays put is framed still, around the sweep of its whole episode), and
 * updates the robot's readouts (common/envs `Live`): for the quadruped the progress
 * bar, the distance and speed and a gait strip; for the pendulum its angle and its
 * time upright so far.
 *
 * Frames come from a frame source, and the viewer does not know which:
 *   RecordedSource  poses baked at build time by MuJoCo's kinematics (player.py); needs
 *                   no WebAssembly. The final policy's episode is in the page; a
 *                   training snapshot's is a small data script fetched when chosen.
 *   LiveSim         (player-sim.js) MuJoCo's own wasm build stepped in the page, the
 *                   ONNX actor run by onnxruntime-web (player-runtimes.js loads both);
 *                   poses from mj_kinematics on the live qpos. Both files load only
 *                   when Live is pressed. Its body is the sliders' (CONTROLS), and
 *                   its actor this chapter's or, where meta.yaml names one to compare
 *                   with, that earlier run's (the actor switch, chooseActor).
 * A frame is {step, poses (Float64Array: x, z, pitch per body), contacts} and the
 * robot's readouts it has: distance, speed (metres, m/s), angle (radians),
 * upright_time (seconds).
 *
 * Every data file arrives as a classic script that registers its payload under its key
 * in window.Z2R_DATA (loadData below), because pages opened from file:// can neither
 * fetch nor import modules.
 */
(function () {
  "use strict";
  if (window.Z2RPlayer) return;

  var SVGNS = "http://www.w3.org/2000/svg";
  // live play never runs more than this per animation frame
  var MAX_STEPS_PER_FRAME = 16;
  // The close-up's gauge (Viewer.placeProgress), in CSS px: its inset from the window's
  // edges, its readout's text size and the room left for it, the bar's thickness.
  var GAUGE_PAD = 8,
    GAUGE_TEXT = 13,
    GAUGE_READOUT = 80,
    GAUGE_BAR = 6;
  // The close-up window: at least ZOOM_MIN metres wide where the stage has the room,
  // never drawn below 1 CSS px per SVG unit (so the poster's text keeps its size on a
  // phone), and always the body's widest extent plus ZOOM_AIR metres each side.
  var ZOOM_MIN = 2.4,
    ZOOM_AIR = 0.25;
  // A robot that stays put: the window is the sweep of its whole episode, mirrored
  // about its first body (it swings either way) and SWEEP_AIR metres round it.
  var SWEEP_AIR = 0.08;

  /* As build_site/values.py formats distances and velocities everywhere on the site:
   * signed, 3 decimals, and never "-0.000". */
  function signed(x, digits) {
    var s = Math.abs(x).toFixed(digits);
    return (x < 0 && Number(s) !== 0 ? "-" : "+") + s;
  }
  function fmtDistance(m) {
    return signed(m, 3) + " m";
  }
  function fmtSteps(n) {
    return Number(n).toLocaleString("en-US");
  }

  /* Live.readouts, as the player shows them (build_site/player.py READOUTS names and
   * bakes the same; player-sim.js READOUTS computes them live): `baked` reads frame i
   * of a recording's baked series, `text` is the readout's text. */
  var READOUTS = {
    distance: {
      baked: function (rec, i) {
        return i === rec.steps ? rec.final_distance : rec.distance[i] * rec.pos_unit;
      },
      text: fmtDistance,
    },
    speed: {
      baked: function (rec, i) {
        return rec.speed[i] * rec.pos_unit;
      },
      text: function (v) {
        return signed(v, 3) + " m/s";
      },
    },
    angle: {
      baked: function (rec, i) {
        return rec.angle[i] * rec.ang_unit;
      },
      text: function (a) {
        return signed((a * 180) / Math.PI, 0) + "\u00b0";
      },
    },
    // upright control steps so far, times the period: evaluate.py's upright_time
    upright_time: {
      baked: function (rec, i) {
        return rec.upright_time[i] * rec.control_period;
      },
      text: function (s) {
        return s.toFixed(2) + " s";
      },
    },
  };

  /* The `hidden` attribute, set or removed (SVG elements have no `hidden` property to
   * assign). */
  function show(el, on) {
    if (on) el.removeAttribute("hidden");
    else el.setAttribute("hidden", "");
  }

  function readJson(root, cls) {
    var el = root.querySelector("script." + cls);
    return el ? JSON.parse(el.textContent) : null;
  }

  function prefersReducedMotion() {
    return !!(
      window.matchMedia && window.matchMedia("(prefers-reduced-motion: reduce)").matches
    );
  }

  // -- classic-script loading, shared with player-runtimes.js
  // --------------------------------
  function loadScript(url) {
    return new Promise(function (resolve, reject) {
      var s = document.createElement("script");
      s.src = url;
      s.async = false;
      s.onload = function () {
        resolve();
      };
      s.onerror = function () {
        reject(new Error("could not load " + url.split("/").pop()));
      };
      document.head.appendChild(s);
    });
  }
  /* A data script written by build_site/player.py: `file` is {path, key, bytes};
   * resolves to the payload the script registered under its key. */
  function loadData(base, file) {
    return loadScript(base + file.path).then(function () {
      var store = window.Z2R_DATA || {},
        payload = store[file.key];
      if (!payload)
        throw new Error(file.path.split("/").pop() + " did not register " + file.key);
      delete store[file.key];
      return payload;
    });
  }

  // -- the world -> SVG mapping the poster was drawn with
  // -----------------------------------
  // svg_x = originX + scale * x, svg_y = originY - scale * z  (z up in the world, y
  // down in SVG)
  function svgMapping(svg) {
    var d = svg.dataset,
      scale = Number(d.scale),
      ox = Number(d.originX),
      oy = Number(d.originY);
    if (!(scale > 0) || !isFinite(ox) || !isFinite(oy)) {
      throw new Error(
        "hero SVG lacks its world mapping (data-scale, data-origin-x, data-origin-y)"
      );
    }
    return {
      scale: scale,
      x: function (wx) {
        return ox + scale * wx;
      },
      worldX: function (sx) {
        return (sx - ox) / scale;
      },
      worldZ: function (sy) {
        return (oy - sy) / scale;
      },
      y: function (wz) {
        return oy - scale * wz;
      },
    };
  }

  /* An element's own transform, kept behind the motion the viewer composes in front of
   * it. */
  function baseTransform(el) {
    var t = el && el.getAttribute("transform");
    return t ? " " + t : "";
  }

  // -- recorded playback: poses baked in Python
  // --------------------------------------------
  /* Undo the baking's difference coding (player.py POSE_FORMAT): running sums, row by
   * row, of rows that each store their change from the row before. */
  function runningSums(rows) {
    var out = [],
      acc = null;
    for (var i = 0; i < rows.length; i++) {
      var row = rows[i];
      if (typeof row === "number") {
        acc = (acc || 0) + row;
        out.push(acc);
        continue;
      }
      acc = acc ? acc.map(function (v, k) { return v + row[k]; }) : row.slice();
      out.push(acc);
    }
    return out;
  }

  function RecordedSource(rec) {
    this.rec = {};
    for (var key in rec) this.rec[key] = rec[key];
    this.rec.poses = runningSums(rec.poses);
    // the robot's readouts, each a baked series of its name (player.py recorded_data)
    rec.readouts.forEach(function (name) {
      this.rec[name] = runningSums(rec[name]);
    }, this);
    this.length = rec.steps + 1;
    this.contacts = rec.contacts.map(function (s) {
      return s.split("").map(function (c) {
        return c === "1";
      });
    });
  }
  RecordedSource.prototype.poses = function (i) {
    var row = this.rec.poses[i],
      out = new Float64Array(row.length);
    var posUnit = this.rec.pos_unit,
      angUnit = this.rec.ang_unit;
    for (var k = 0; k < row.length; k += 3) {
      out[k] = row[k] * posUnit;
      out[k + 1] = row[k + 1] * posUnit;
      out[k + 2] = row[k + 2] * angUnit;
    }
    return out;
  };
  RecordedSource.prototype.frame = function (i) {
    var rec = this.rec,
      f = { step: i, poses: this.poses(i), contacts: this.contacts.slice(0, i) };
    rec.readouts.forEach(function (name) {
      f[name] = READOUTS[name].baked(rec, i);
    });
    return f;
  };

  /* SVG x of the episode's start: data-start-x, the torso x after reset. */
  function startSvgX(svg, map) {
    var x = Number(svg.dataset.startX);
    return isFinite(x) ? map.x(x) : 0;
  }

  /* A geom element's outline in its body's frame at the poster's pose `ref`: the
   * points (metres) its shape is swept around and the radius around them (a line's half
   * stroke, a circle's radius), read from the drawing itself. */
  function geomOutline(g, svg, map, ref) {
    var el = g.el,
      pts = [],
      r = 0;
    if (el.tagName === "line") {
      pts = [
        [el.x1.baseVal.value, el.y1.baseVal.value],
        [el.x2.baseVal.value, el.y2.baseVal.value],
      ];
      r = parseFloat(getComputedStyle(el).strokeWidth) / 2 || 0;
    } else if (el.tagName === "circle") {
      pts = [[el.cx.baseVal.value, el.cy.baseVal.value]];
      r = el.r.baseVal.value;
    } else {
      var bb = el.getBBox();
      pts = [
        [bb.x, bb.y],
        [bb.x + bb.width, bb.y],
        [bb.x, bb.y + bb.height],
        [bb.x + bb.width, bb.y + bb.height],
      ];
    }
    var m = el.transform.baseVal.consolidate();
    var b = g.body * 3,
      c = Math.cos(ref[b + 2]),
      s = Math.sin(ref[b + 2]);
    return {
      body: g.body,
      r: r / map.scale,
      points: pts.map(function (q) {
        if (m) {
          var pt = svg.createSVGPoint();
          pt.x = q[0];
          pt.y = q[1];
          pt = pt.matrixTransform(m.matrix);
          q = [pt.x, pt.y];
        }
        var dx = map.worldX(q[0]) - ref[b],
          dz = map.worldZ(q[1]) - ref[b + 1];
        return [c * dx + s * dz, -s * dx + c * dz];
      }),
    };
  }

  /* The stage holds the filmstrip twice (hero.py): `svg`, the wide drawing the player
   * moves, and the one laid out for a phone's column, which only a page without JS
   * shows. The player draws in `svg` at every width: the other goes, and an inline
   * display outranks the container query that hides `svg` in a narrow column. */
  function takeStage(svg) {
    var stage = svg.parentNode;
    Array.prototype.slice.call(stage.children).forEach(function (el) {
      if (el !== svg && el.tagName.toLowerCase() === "svg") stage.removeChild(el);
    });
    svg.style.display = "block";
  }

  // -- the viewer: the poster's SVG, moved
  // -------------------------------------------------
  function Viewer(root, svg, rec) {
    takeStage(svg);
    this.svg = svg;
    this.map = svgMapping(svg);
    this.ref = new RecordedSource(rec).poses(0); // the poses the poster was drawn at
    this.geoms = [];
    for (var name in rec.geom_body) {
      var el = svg.querySelector("#hero-geom-" + CSS.escape(name));
      if (el)
        this.geoms.push({ el: el, body: rec.geom_body[name], base: baseTransform(el) });
    }
    if (!this.geoms.length) throw new Error("hero SVG has no hero-geom-* elements");
    this.ground = svg.querySelector("#hero-ground");
    this.groundBase = baseTransform(this.ground);
    this.progress = svg.querySelector("#hero-progress");
    this.progressBase = baseTransform(this.progress);
    this.readout = svg.querySelector("#hero-distance");
    // The bar grows from its left end with travel (placeProgress puts it in the window),
    // over a track that shows how far the episode goes.
    this.progressAnchor = startSvgX(svg, this.map);
    if (this.progress) {
      this.track = this.progress.cloneNode(false);
      this.track.removeAttribute("id");
      this.track.removeAttribute("style");
      this.track.setAttribute("class", "progress-track");
      this.progress.parentNode.insertBefore(this.track, this.progress);
    }
    // the poster's moments
    this.ghosts = svg.querySelectorAll(".hero-ghost, .frame-label");
    this.gait = new GaitStrip(
      root.querySelector(".z2r-gait"),
      rec.feet,
      rec.episode_steps
    );
    // The poster shows the whole walk at once; the moving robot gets a close-up that
    // frames the body: each geom's drawn outline, in its body's frame, is what is kept
    // in view, so the camera knows no body names.
    this.posterViewBox = svg.getAttribute("viewBox");
    this.outlines = this.geoms.map(function (g) {
      return geomOutline(g, svg, this.map, this.ref);
    }, this);
    this.refCentre = this.extent(this.ref).centre;
    // a robot that stays put (player.py `stays_put`) is held at its first body's x
    this.staysPut = !!rec.stays_put;
    this.pivot = this.ref[0];
    this.leavePoster();
    this.setRecording(rec);
    var self = this;
    window.addEventListener("resize", function () {
      self.frameWindow();
      if (self.lastFrame) self.draw(self.lastFrame.f, self.lastFrame.live);
    });
  }
  /* Where the drawn body reaches at `poses`: x from lo to hi, z from bottom up to top
   * (metres). */
  Viewer.prototype.extent = function (poses) {
    var lo = Infinity,
      hi = -Infinity,
      top = -Infinity,
      bottom = Infinity;
    for (var i = 0; i < this.outlines.length; i++) {
      var o = this.outlines[i],
        b = o.body * 3,
        c = Math.cos(poses[b + 2]),
        s = Math.sin(poses[b + 2]);
      for (var k = 0; k < o.points.length; k++) {
        var lx = o.points[k][0],
          lz = o.points[k][1];
        var x = poses[b] + c * lx - s * lz,
          z = poses[b + 1] + s * lx + c * lz;
        lo = Math.min(lo, x - o.r);
        hi = Math.max(hi, x + o.r);
        top = Math.max(top, z + o.r);
        bottom = Math.min(bottom, z - o.r);
      }
    }
    return { lo: lo, hi: hi, top: top, bottom: bottom, centre: (lo + hi) / 2 };
  };
  /* The episode being drawn: its final distance fills the progress bar, and the
   * close-up is sized to the widest and tallest the body gets in it (for a robot that
   * stays put, to where it reaches over the whole episode: its sweep). */
  Viewer.prototype.setRecording = function (rec) {
    this.finalDistance = rec.final_distance;
    this.gait.clear();
    var source = new RecordedSource(rec);
    this.span = 0;
    this.top = -Infinity;
    this.sweep = { lo: Infinity, hi: -Infinity, top: -Infinity, bottom: Infinity };
    for (var i = 0; i < source.length; i++) this.reach(this.extent(source.poses(i)));
    this.frameWindow();
  };
  /* Widens what the close-up must hold to extent `e`; whether it had to. */
  Viewer.prototype.reach = function (e) {
    var s = this.sweep,
      wider = e.hi - e.lo > this.span || e.top > this.top,
      swept = e.lo < s.lo || e.hi > s.hi || e.top > s.top || e.bottom < s.bottom;
    this.span = Math.max(this.span, e.hi - e.lo);
    this.top = Math.max(this.top, e.top);
    s.lo = Math.min(s.lo, e.lo);
    s.hi = Math.max(s.hi, e.hi);
    s.top = Math.max(s.top, e.top);
    s.bottom = Math.min(s.bottom, e.bottom);
    return this.staysPut ? swept : wider;
  };
  /* The close-up's viewBox. A robot that stays put: its sweep, as far either side of
   * its first body as it reaches on the farther, SWEEP_AIR round it. Else the body's
   * span and the stage's width in CSS px, centred where the poster drew the body at
   * frame 0 (the camera moves the body there). */
  Viewer.prototype.frameWindow = function () {
    var vb = this.posterViewBox.split(/[\s,]+/).map(Number),
      map = this.map,
      box;
    if (this.staysPut) {
      var s = this.sweep,
        half = Math.max(this.pivot - s.lo, s.hi - this.pivot) + SWEEP_AIR;
      box = [
        map.x(this.pivot - half),
        map.y(s.top + SWEEP_AIR),
        2 * half * map.scale,
        (s.top - s.bottom + 2 * SWEEP_AIR) * map.scale,
      ];
    } else {
      var px = this.svg.getBoundingClientRect().width || vb[2],
        need = this.span + 2 * ZOOM_AIR,
        metres = Math.max(need, Math.min(ZOOM_MIN, px / map.scale)),
        top = Math.min(vb[1], map.y(this.top + ZOOM_AIR / 2));
      box = [
        map.x(this.refCentre) - (metres * map.scale) / 2,
        top,
        metres * map.scale,
        vb[1] + vb[3] - top,
      ];
    }
    this.zoomViewBox = box
      .map(function (v) {
        return v.toFixed(2);
      })
      .join(" ");
    this.svg.setAttribute("viewBox", this.zoomViewBox);
    this.placeProgress(box);
  };
  /* The progress bar and the measure's readout as the close-up's own gauge: along the
   * window's bottom edge whatever the camera does (the poster draws them under the
   * whole walk, mostly outside the window), each at a fixed CSS size: a track the
   * window wide but for the readout's room, filled by draw() as the episode goes. */
  Viewer.prototype.placeProgress = function (box) {
    var r = this.svg.getBoundingClientRect();
    if (!r.width || !r.height || (!this.progress && !this.readout)) return;
    // SVG units per CSS px: the window is fitted whole into the stage (its height is
    // capped so that the controls fit on the screen too)
    var u = Math.max(box[2] / r.width, box[3] / r.height),
      left = box[0] + GAUGE_PAD * u,
      base = box[1] + box[3] - GAUGE_PAD * u; // the readout's baseline
    if (this.readout && !this.progress) {
      // a robot with no distance: the poster's line of its measure is the recorded
      // episode's summary, which the readouts under the drawing count up live
      this.readout.style.display = "none";
    } else if (this.readout) {
      this.readout.setAttribute("x", left.toFixed(2));
      this.readout.setAttribute("y", base.toFixed(2));
      this.readout.style.fontSize = (GAUGE_TEXT * u).toFixed(2) + "px";
    }
    if (!this.progress) return;
    var x = left + (this.readout ? GAUGE_READOUT * u : 0),
      w = Math.max(box[0] + box[2] - GAUGE_PAD * u - x, 0),
      h = GAUGE_BAR * u,
      y = base - GAUGE_TEXT * u * 0.35 - h / 2; // level with the readout's middle
    var bar = {
      x: x.toFixed(2),
      y: y.toFixed(2),
      width: w.toFixed(2),
      height: h.toFixed(2),
      rx: (h / 2).toFixed(2),
    };
    for (var k in bar) {
      this.progress.setAttribute(k, bar[k]);
      if (this.track) this.track.setAttribute(k, bar[k]);
    }
    this.progressAnchor = x;
  };
  /* Ghosts belong to the filmstrip poster, which only a page without JS shows: the
     player draws every frame, the first too, in the close-up window. */
  Viewer.prototype.leavePoster = function () {
    for (var i = 0; i < this.ghosts.length; i++) this.ghosts[i].style.display = "none";
    this.svg.style.minWidth = "0"; // the poster's own minimum is for its filmstrip
  };
  Viewer.prototype.draw = function (f, live) {
    this.lastFrame = { f: f, live: live };
    var map = this.map,
      ref = this.ref,
      p = f.poses,
      e = this.extent(p);
    // a live body reaching further than the recording did: widen the window to it
    if (this.reach(e)) this.frameWindow();
    // the body's middle stays in the middle; a robot that stays put stays where it is
    var cam = this.staysPut ? 0 : e.centre - this.refCentre;
    for (var i = 0; i < this.geoms.length; i++) {
      var g = this.geoms[i],
        b = g.body * 3;
      var dphi = ((p[b + 2] - ref[b + 2]) * 180) / Math.PI;
      g.el.setAttribute(
        "transform",
        "translate(" +
          map.x(p[b] - cam).toFixed(2) +
          " " +
          map.y(p[b + 1]).toFixed(2) +
          ") rotate(" +
          (-dphi).toFixed(3) +
          ") translate(" +
          (-map.x(ref[b])).toFixed(2) +
          " " +
          (-map.y(ref[b + 1])).toFixed(2) +
          ")" +
          g.base
      );
    }
    if (this.ground) {
      this.ground.setAttribute(
        "transform",
        "translate(" + (-cam * map.scale).toFixed(2) + " 0)" + this.groundBase
      );
    }
    if (this.progress && f.distance !== undefined) {
      var frac =
        this.finalDistance !== 0
          ? Math.max(0, Math.min(1, f.distance / this.finalDistance))
          : 1;
      var x0 = this.progressAnchor;
      this.progress.setAttribute(
        "transform",
        "translate(" +
          x0 +
          " 0) scale(" +
          frac.toFixed(4) +
          " 1) translate(" +
          -x0 +
          " 0)" +
          this.progressBase
      );
    }
    if (this.readout && f.distance !== undefined)
      this.readout.textContent = fmtDistance(f.distance);
    this.gait.draw(f.contacts, f.step);
  };

  // -- the gait strip: stance bars per foot that grow with the episode, a cursor at now
  // -----
  // One SVG unit is one CSS px (the viewBox follows the strip's width), so the feet's
  // labels read at their CSS size on any screen.
  var GAIT_WIDTH = 530,
    GAIT_ROW = 15,
    GAIT_LABEL = 30;
  function GaitStrip(svg, feet, steps) {
    this.svg = svg;
    this.feet = feet;
    this.steps = steps;
    this.paths = [];
    if (!svg) return;
    this.width = GAIT_WIDTH;
    svg.setAttribute(
      "viewBox",
      "0 0 " + GAIT_WIDTH + " " + (feet.length * GAIT_ROW + 4)
    );
    for (var k = 0; k < feet.length; k++) {
      var label = document.createElementNS(SVGNS, "text");
      label.setAttribute("x", "0");
      label.setAttribute("y", String(k * GAIT_ROW + GAIT_ROW - 1));
      label.setAttribute("class", "z2r-gait-label");
      label.textContent = feet[k];
      svg.appendChild(label);
      var path = document.createElementNS(SVGNS, "path");
      path.setAttribute("class", "z2r-gait-stance");
      svg.appendChild(path);
      this.paths.push(path);
    }
    this.cursor = document.createElementNS(SVGNS, "line");
    this.cursor.setAttribute("class", "z2r-gait-cursor");
    this.cursor.setAttribute("y1", "0");
    this.cursor.setAttribute("y2", String(feet.length * GAIT_ROW + 2));
    svg.appendChild(this.cursor);
    this.clear();
  }
  GaitStrip.prototype.x = function (step) {
    return GAIT_LABEL + ((this.width - GAIT_LABEL - 2) * step) / this.steps;
  };
  GaitStrip.prototype.clear = function () {
    this.drawn = 0;
    this.pathData = this.feet.map(function () {
      return "";
    });
    this.paths.forEach(function (p) {
      p.setAttribute("d", "");
    });
  };
  GaitStrip.prototype.draw = function (contacts, step) {
    if (!this.svg) return;
    var px = Math.round(this.svg.getBoundingClientRect().width);
    if (px > GAIT_LABEL && px !== this.width) {
      this.width = px; // shown, or resized: draw the strip again at the new width
      var h = this.svg.viewBox.baseVal.height;
      this.svg.setAttribute("viewBox", "0 0 " + px + " " + h);
      this.clear();
    }
    if (contacts.length < this.drawn) this.clear();
    var w = (this.x(1) - this.x(0)).toFixed(3),
      k;
    for (var t = this.drawn; t < contacts.length; t++) {
      for (k = 0; k < this.feet.length; k++) {
        if (contacts[t][k]) {
          this.pathData[k] +=
            "M" +
            this.x(t).toFixed(2) +
            " " +
            (k * GAIT_ROW + 1) +
            "h" +
            w +
            "v" +
            (GAIT_ROW - 2) +
            "h-" +
            w +
            "z";
        }
      }
    }
    if (contacts.length !== this.drawn) {
      for (k = 0; k < this.feet.length; k++)
        this.paths[k].setAttribute("d", this.pathData[k]);
      this.drawn = contacts.length;
    }
    var cx = this.x(step).toFixed(2);
    this.cursor.setAttribute("x1", cx);
    this.cursor.setAttribute("x2", cx);
  };

  /* The training-curve poster's drawings (build_site/curve.py draws it wide and for a
   * phone's column, svg.py suffixes the narrow one's ids; the page shows one). */
  function curveDrawings() {
    return ["training-curve-svg", "training-curve-svg-narrow"]
      .map(function (id) {
        return document.getElementById(id);
      })
      .filter(Boolean);
  }

  // -- the training curve's points: each chooses the policy the player shows
  // ---------------
  /* The curve poster (build_site/curve.py) marks each evaluation as
   * `.tc-point[data-step]` with a <title>. Points with a snapshot (or the final policy)
   * become a radio group: click or tap one, or Tab to the group and move along it with
   * the arrow keys, Home and End. */
  function CurveChooser(player, svg) {
    var self = this;
    this.player = player;
    this.points = [];
    svg.querySelectorAll(".tc-point[data-step]").forEach(function (el) {
      var key = player.policyKeyOf(Number(el.dataset.step));
      if (key !== null) self.points.push({ el: el, key: key });
    });
    if (!this.points.length) return;
    var group = svg.querySelector(".tc-points") || svg;
    // an img's children are presentational; these are controls
    svg.setAttribute("role", "group");
    group.setAttribute("role", "radiogroup");
    group.setAttribute(
      "aria-label",
      "Evaluation points: choose one to play its policy in the player"
    );
    svg.classList.add("tc-interactive");
    this.points.forEach(function (p, i) {
      var title = p.el.querySelector("title");
      p.el.setAttribute("role", "radio");
      p.el.setAttribute(
        "aria-label",
        (title ? title.textContent : "step " + p.el.dataset.step) +
          (p.key === "final" ? " (the final policy)" : "")
      );
      p.el.addEventListener("click", function () {
        self.choose(i, false);
      });
      p.el.addEventListener("keydown", function (ev) {
        self.onKey(ev, i);
      });
    });
    this.mark(player.policyKey);
  }
  CurveChooser.prototype.choose = function (i, focus) {
    var p = this.points[Math.max(0, Math.min(this.points.length - 1, i))];
    if (focus) p.el.focus();
    this.player.choosePolicy(p.key);
  };
  CurveChooser.prototype.onKey = function (ev, i) {
    var next = {
      ArrowRight: i + 1,
      ArrowDown: i + 1,
      ArrowLeft: i - 1,
      ArrowUp: i - 1,
      Home: 0,
      End: this.points.length - 1,
    }[ev.key];
    if (next !== undefined) {
      ev.preventDefault();
      this.choose(next, true);
    } else if (ev.key === " " || ev.key === "Enter") {
      ev.preventDefault();
      this.choose(i, false);
    }
  };
  /* Roving tabindex: the chosen point is the group's one tab stop. */
  CurveChooser.prototype.mark = function (key) {
    this.points.forEach(function (p) {
      var on = p.key === key;
      p.el.setAttribute("aria-checked", on ? "true" : "false");
      p.el.setAttribute("tabindex", on ? "0" : "-1");
    });
  };

  // -- the player: controls, the clock, the two modes, the policy shown
  // --------------------
  function Player(root) {
    this.root = root;
    this.manifest = readJson(root, "z2r-manifest");
    this.base = root.dataset.assetPrefix || "";
    this.svg = root.querySelector(".z2r-stage svg");
    var rec = readJson(root, "z2r-recorded");
    this.recordings = { final: rec };
    this.snapshots = {};
    var self = this;
    (this.manifest.snapshots || []).forEach(function (s) {
      self.snapshots[String(s.step)] = s;
    });
    this.policies = {}; // key -> promise of a loaded policy, once Live has run it
    this.own = {}; // key -> a policy the reader brought (addPolicy)
    this.policyKey = "final";
    this.sliders = []; // the body's sliders (CONTROLS), bound below
    this.rec = rec;
    this.viewer = new Viewer(root, this.svg, rec);
    this.source = new RecordedSource(rec);
    this.mode = "recorded";
    this.i = 0;
    this.playing = false;
    this.speed = 1;
    this.acc = 0;
    this.last = null;
    this.status = root.querySelector(".z2r-status");
    this.readouts = {};
    root.querySelectorAll("[data-readout]").forEach(function (el) {
      self.readouts[el.dataset.readout] = el;
    });
    root.classList.add("z2r-js");
    root.querySelectorAll("[data-js-only]").forEach(function (el) {
      show(el, true);
    });
    root.querySelectorAll("[data-poster-only]").forEach(function (el) {
      show(el, false);
    });
    var policyLine = root.querySelector(".z2r-policy");
    if (policyLine) show(policyLine, Object.keys(this.snapshots).length > 0);
    this.bind();
    this.markActor("chapter");
    // both drawings of the curve (wide and narrow: the page shows one) choose
    this.choosers = Object.keys(this.snapshots).length
      ? curveDrawings().map(function (svg) {
          return new CurveChooser(self, svg);
        })
      : [];
    this.showPolicy();
    this.show(this.source.frame(0));
    if (!prefersReducedMotion()) this.play();
  }

  /* A slider over one body parameter (build_site/player.py SLIDERS): on input its
   * value goes to the live sim's setter `method` (which refuses one outside the
   * slider's range), and its readout reads `text(value, player)`. Each sets a model
   * field that holds until changed, so Player.applyBody sets them all again whenever
   * Live starts or switches actor. */
  function slider(method, text) {
    return function (player, el, name) {
      var s = { name: name, el: el, method: method, text: text };
      player.sliders.push(s);
      el.addEventListener("input", function () {
        player.applySlider(s);
      });
      player.readout(name, text(Number(el.value), player));
    };
  }
  function times(v) {
    return v.toFixed(2) + "x";
  }

  /* Live.controls: what the reader may do to the live body besides Reset
   * (build_site/player.py LIVE_RULES names the same; templates/player.html renders the
   * element of each a robot offers), each bound to its element here. */
  var CONTROLS = {
    // push the torso backwards, or away from where the reader clicks the drawing
    shove: function (player, el) {
      el.addEventListener("click", function () {
        player.shove(-1);
      });
      player.svg.addEventListener("click", function (ev) {
        if (player.mode !== "live" || !player.sim) return;
        var r = player.svg.getBoundingClientRect();
        player.shove(ev.clientX < r.left + r.width / 2 ? 1 : -1);
      });
    },
    // the torso's mass scale, as QuadrupedEnv.set_torso_mass_scale
    mass: slider("setMassScale", times),
    // the floor's sliding friction coefficient, as QuadrupedEnv.set_floor_friction
    friction: slider("setFloorFriction", function (mu) {
      return mu.toFixed(2);
    }),
    // every servo's stiffness scale, as QuadrupedEnv.set_motor_strength
    strength: slider("setMotorStrength", times),
    // control steps between a target sent and acted on, as
    // QuadrupedEnv.set_action_latency; in milliseconds too, which a reader thinks in
    latency: slider("setLatency", function (steps, player) {
      var ms = Math.round(steps * player.rec.control_period * 1000);
      return steps + (steps === 1 ? " step" : " steps") + " (" + ms + " ms)";
    }),
  };

  Player.prototype.$ = function (act) {
    return this.root.querySelector('[data-act="' + act + '"]');
  };

  Player.prototype.bind = function () {
    var self = this;
    this.$("play").addEventListener("click", function () {
      if (self.playing) self.pause();
      else self.play();
    });
    this.$("restart").addEventListener("click", function () {
      self.restart();
    });
    var scrub = this.$("scrub");
    scrub.max = String(this.source.length - 1);
    scrub.addEventListener("input", function () {
      self.pause();
      self.seek(Number(scrub.value));
    });
    var speed = this.$("speed");
    speed.addEventListener("change", function () {
      self.speed = Number(speed.value);
    });
    this.$("live").addEventListener("click", function () {
      self.startLive();
    });
    this.$("recorded").addEventListener("click", function () {
      self.toRecorded();
    });
    for (var name in CONTROLS) {
      var el = this.$(name); // only where the robot offers it
      if (el) CONTROLS[name](this, el, name);
    }
    this.root.querySelectorAll('[data-act="actor"]').forEach(function (button) {
      button.addEventListener("click", function () {
        self.chooseActor(button.dataset.actor);
      });
    });
    this.$("reset").addEventListener("click", function () {
      self.resetLive();
    });
    var toFinal = this.$("final");
    if (toFinal)
      toFinal.addEventListener("click", function () {
        self.choosePolicy("final");
      });
    this.root.addEventListener("keydown", function (ev) {
      if (ev.target.closest("input, select, button") && ev.key !== "Escape") return;
      if (ev.key === " " || ev.key === "k") {
        ev.preventDefault();
        if (self.playing) self.pause();
        else self.play();
      } else if (self.mode === "recorded" && ev.key === "ArrowRight") {
        self.pause();
        self.seek(self.i + 1);
      } else if (self.mode === "recorded" && ev.key === "ArrowLeft") {
        self.pause();
        self.seek(self.i - 1);
      } else if (ev.key === "Home") {
        self.restart();
      }
    });
  };

  Player.prototype.readout = function (name, text) {
    if (this.readouts[name]) this.readouts[name].textContent = text;
  };
  Player.prototype.say = function (text) {
    this.status.textContent = text;
    show(this.status, !!text);
  };

  /* Draws frame `f` and its readouts, each also on the root as data-<name> (for
   * tests: data-upright-time for upright_time). */
  Player.prototype.show = function (f) {
    this.viewer.draw(f, this.mode === "live");
    this.rec.readouts.forEach(function (name) {
      if (f[name] === undefined) return;
      this.readout(name, READOUTS[name].text(f[name]));
      var key = name.replace(/_(\w)/g, function (m, c) {
        return c.toUpperCase();
      });
      this.root.dataset[key] = String(f[name]);
    }, this);
    this.readout("step", f.step + " / " + this.rec.episode_steps);
    if (this.mode === "recorded") this.$("scrub").value = String(f.step);
    this.root.dataset.step = String(f.step);
  };

  Player.prototype.play = function () {
    if (this.mode === "recorded" && this.i >= this.source.length - 1) this.seek(0);
    if (this.mode === "live" && this.sim && this.sim.done) return;
    this.playing = true;
    this.last = null;
    this.acc = 0;
    this.$("play").textContent = "Pause";
    this.$("play").setAttribute("aria-pressed", "true");
    this.root.dataset.state = "playing";
    this.tick();
  };
  Player.prototype.pause = function () {
    this.playing = false;
    this.$("play").textContent = "Play";
    this.$("play").setAttribute("aria-pressed", "false");
    this.root.dataset.state =
      this.mode === "recorded" && this.i >= this.source.length - 1 ? "ended" : "paused";
  };
  /* Resolves once no control step is in flight (after pause): for tests and benchmarks
   * that drive the live sim directly. */
  Player.prototype.whenIdle = function () {
    return this.inflight || Promise.resolve();
  };
  Player.prototype.restart = function () {
    if (this.mode === "live") {
      this.resetLive();
      return;
    }
    this.seek(0);
    this.play();
  };
  Player.prototype.seek = function (i) {
    this.i = Math.max(0, Math.min(this.source.length - 1, i));
    this.show(this.source.frame(this.i));
  };

  Player.prototype.tick = function () {
    var self = this;
    if (this.ticking) return;
    this.ticking = true;
    requestAnimationFrame(function frame(now) {
      if (!self.playing) {
        self.ticking = false;
        return;
      }
      var dt = self.last === null ? 0 : Math.min(0.1, (now - self.last) / 1000);
      self.last = now;
      self.acc += dt * self.speed;
      var period = self.rec.control_period,
        due = Math.floor(self.acc / period);
      self.acc -= due * period;
      var next =
        self.mode === "live" ? self.advanceLive(due) : self.advanceRecorded(due);
      self.inflight = Promise.resolve(next).then(
        function () {
          if (self.playing) requestAnimationFrame(frame);
          else self.ticking = false;
        },
        function (e) {
          self.fail(e);
          self.ticking = false;
        }
      );
    });
  };
  Player.prototype.advanceRecorded = function (due) {
    if (due > 0) this.seek(this.i + due);
    if (this.i >= this.source.length - 1) {
      this.pause();
      this.root.dataset.state = "ended";
    }
  };
  Player.prototype.advanceLive = function (due) {
    var self = this,
      sim = this.sim;
    return sim.run(Math.min(due, MAX_STEPS_PER_FRAME)).then(function () {
      if (due > 0) self.show(sim.frame());
      if (sim.done) {
        self.pause();
        self.liveEnded();
      }
    });
  };

  // -- which policy: the final one or a training snapshot
  // ----------------------------------
  /* "final", a snapshot's key, or null: what an evaluation at env step `step` can show.
   */
  Player.prototype.policyKeyOf = function (step) {
    if (this.manifest.final && step === this.manifest.final.step) return "final";
    return this.snapshots[String(step)] ? String(step) : null;
  };
  Player.prototype.policyStep = function (key) {
    if (this.own[key]) return this.own[key].step;
    return key === "final" ? this.manifest.final.step : this.snapshots[key].step;
  };
  Player.prototype.showPolicy = function () {
    var key = this.policyKey,
      step = this.policyStep(key),
      own = this.own[key];
    var total = this.manifest.final ? this.manifest.final.step : step;
    var line = this.root.querySelector(".z2r-policy");
    if (line && own) show(line, true);
    var toReference = this.$("reference");
    if (toReference) show(toReference, !!own);
    this.readout(
      "policy",
      own
        ? own.label
        : key === "final"
        ? "the final policy, after " + fmtSteps(step) + " env steps"
        : "the snapshot after " +
            fmtSteps(step) +
            " of " +
            fmtSteps(total) +
            " env steps"
    );
    var toFinal = this.$("final");
    if (toFinal) show(toFinal, key !== "final" && !own);
    this.root.dataset.policy = own ? key : String(step);
    this.choosers.forEach(function (c) {
      c.mark(key);
    });
  };

  /* Shows the recorded episode of policy `key` (a training snapshot's is fetched now,
   * the first time). Live, if running, goes back to the recording; pressing Live again
   * runs this policy's ONNX. Resolves when its first frame is drawn. */
  Player.prototype.choosePolicy = function (key) {
    if (this.own[key]) return this.chooseOwn(key);
    var self = this,
      t0 = performance.now(),
      choice = (this.choice = (this.choice || 0) + 1);
    this.cancelLiveLoad();
    if (this.mode === "live") this.toRecorded();
    this.markActor("chapter"); // the policy chosen
    this.pause();
    this.root.dataset.policyState = "loading";
    var recording = this.recordings[key]
      ? Promise.resolve(this.recordings[key])
      : loadData(this.base, this.snapshots[key].playback).then(function (rec) {
          self.recordings[key] = rec;
          return rec;
        });
    return recording.then(
      function (rec) {
        if (choice !== self.choice) return; // the reader chose another point meanwhile
        self.policyKey = key;
        self.rec = rec;
        self.source = new RecordedSource(rec);
        self.viewer.setRecording(rec);
        self.$("scrub").max = String(self.source.length - 1);
        self.showPolicy();
        self.say("");
        self.seek(0);
        self.root.dataset.policyState = "ready";
        self.root.dataset.policyReadyMs = String(Math.round(performance.now() - t0));
        if (!prefersReducedMotion()) self.play();
      },
      function (e) {
        if (choice !== self.choice) return;
        self.root.dataset.policyState = "failed";
        self.say(
          "The snapshot at step " +
            fmtSteps(self.policyStep(key)) +
            " could not load (" +
            (e && e.message ? e.message : e) +
            "); still showing " +
            self.readouts.policy.textContent +
            "."
        );
        self.choosers.forEach(function (c) {
          c.mark(self.policyKey);
        });
      }
    );
  };

  // -- policies the reader brought (player-yours.js checks them)
  // ---------------------------
  /* `entry` {label, step, session}: an onnxruntime session of an actor the page has
   * checked against the builder's contract. Live runs it from the reference's start
   * states, so the seed, mass and shove controls mean what they mean for the reference.
   */
  Player.prototype.addPolicy = function (key, entry) {
    this.own[key] = entry;
    delete this.policies[key];
  };
  Player.prototype.removePolicy = function (key) {
    delete this.own[key];
    delete this.policies[key];
  };
  /* The reader's `session` on Live's own loop before Live gets it: `steps` control
   * steps from the reference's start (its recorded seed), on a sim of its own, so the
   * one shown is untouched. Rejects with the first error, its `step` set to the
   * control steps that ran before it. */
  Player.prototype.tryPolicy = function (rt, session, steps) {
    var bodies = this.recordings.final.bodies;
    return this.referencePolicy(rt).then(function (reference) {
      var sim = new rt.live.LiveSim(rt, bodies);
      sim.usePolicy({ session: session, initial: reference.initial, step: null });
      return sim.run(steps).then(
        function () {
          sim.free();
        },
        function (e) {
          e.step = sim.t;
          sim.free();
          throw e;
        }
      );
    });
  };
  /* Plays the reader's policy `key` live, over the reference's recording. */
  Player.prototype.chooseOwn = function (key) {
    this.choice = (this.choice || 0) + 1; // a snapshot still loading is dropped
    this.cancelLiveLoad();
    if (this.mode === "live") this.toRecorded();
    this.markActor("chapter"); // the reader's policy
    this.pause();
    this.policyKey = key;
    this.rec = this.recordings.final;
    this.source = new RecordedSource(this.rec);
    this.viewer.setRecording(this.rec);
    this.$("scrub").max = String(this.source.length - 1);
    this.showPolicy();
    this.say("");
    this.seek(0);
    return this.startLive();
  };
  /* The reference's policy (its session, its recorded start), loaded once. */
  Player.prototype.referencePolicy = function (rt) {
    var self = this;
    if (!this.policies.final) {
      var loading = (this.policies.final = rt.live.loadPolicy(
        rt.ort,
        this.base,
        this.policyFile("final")
      ));
      loading.catch(function () {
        // a later press tries again
        if (self.policies.final === loading) delete self.policies.final;
      });
    }
    return this.policies.final;
  };
  Player.prototype.loadOwn = function (rt, key) {
    var entry = this.own[key];
    return this.referencePolicy(rt).then(function (reference) {
      return { session: entry.session, initial: reference.initial, step: entry.step };
    });
  };

  // -- live play
  // --------------------------------------------------------------------------
  /* player-runtimes.js and player-sim.js, injected once. */
  Player.prototype.loadLiveCode = function () {
    var base = this.base;
    return Promise.all(
      this.manifest.code.map(function (f) {
        return loadScript(base + f.path);
      })
    ).then(function () {
      return window.Z2RLive;
    });
  };
  Player.prototype.policyFile = function (key) {
    if (key === "compare") return this.manifest.compare.policy;
    return key === "final" ? this.manifest.final.policy : this.snapshots[key].policy;
  };
  /* The policy Live runs now, loaded once: the compare run's actor when the reader
   * chose it, else the policy the player shows (the final one, a snapshot, the
   * reader's own). */
  Player.prototype.livePolicy = function (rt) {
    var self = this,
      key = this.actor === "compare" ? "compare" : this.policyKey;
    if (!this.policies[key]) {
      var loading = (this.policies[key] = this.own[key]
        ? this.loadOwn(rt, key)
        : rt.live.loadPolicy(rt.ort, this.base, this.policyFile(key)));
      loading.catch(function () {
        // a later press tries again
        if (self.policies[key] === loading) delete self.policies[key];
      });
    }
    return this.policies[key];
  };
  /* Live from the seed's start with `policy`: the sliders' body first, since each sets
   * a model field that reset keeps (QuadrupedEnv's setters, then reset). The root's
   * data-live-actor says which actor it is. */
  Player.prototype.runLive = function (policy) {
    this.sim.usePolicy(policy);
    this.applyBody();
    this.sim.reset(this.seedValue());
    this.root.dataset.liveActor = this.actor;
    this.say("");
    this.show(this.sim.frame());
  };
  Player.prototype.applyBody = function () {
    this.sliders.forEach(this.applySlider, this);
  };
  /* Slider `s`'s value into the live sim, if running, and its readout. */
  Player.prototype.applySlider = function (s) {
    var value = Number(s.el.value);
    if (this.sim) {
      try {
        this.sim[s.method](value);
      } catch (e) {
        this.say("The body is unchanged: " + e.message + ".");
        return;
      }
    }
    this.readout(s.name, s.text(value, this));
  };

  /* The actor switch (meta.yaml `compare`): Live runs `which` ("chapter" or "compare")
   * from the seed's start on the body the sliders set, so the reader can watch one
   * gait fall where the other walks. From the recording it starts Live. */
  Player.prototype.chooseActor = function (which) {
    var self = this;
    if (which === this.actor && this.mode === "live") return Promise.resolve();
    this.markActor(which);
    if (this.mode !== "live") return this.startLive();
    this.pause();
    return Promise.all([this.runtimes, this.whenIdle()])
      .then(function (r) {
        return self.livePolicy(r[0]);
      })
      .then(
        function (policy) {
          // the reader switched again, or left Live, meanwhile
          if (which !== self.actor || self.mode !== "live") return;
          self.runLive(policy);
          self.play();
        },
        function (e) {
          if (which === self.actor) self.fail(e);
        }
      );
  };
  /* Which actor Live runs, "chapter" (the policy the player shows) or "compare" (the
   * manifest's compare entry), on the switch's buttons and the root (data-actor). */
  Player.prototype.markActor = function (which) {
    this.actor = which;
    this.root.dataset.actor = which;
    this.root.querySelectorAll('[data-act="actor"]').forEach(function (button) {
      var on = button.dataset.actor === which;
      button.setAttribute("aria-pressed", on ? "true" : "false");
    });
  };

  Player.prototype.startLive = function () {
    var self = this;
    if (this.mode === "live") return Promise.resolve();
    if (typeof WebAssembly !== "object") {
      this.say(
        "Live play needs WebAssembly, which this browser does not offer; " +
          "showing the recorded walk."
      );
      return Promise.resolve();
    }
    this.pause();
    var bar = this.root.querySelector(".z2r-loading"),
      t0 = performance.now();
    this.root.dataset.state = "loading";
    show(bar, true);
    this.$("live").disabled = true;
    var attempt = (this.attempt = (this.attempt || 0) + 1);
    function onProgress(done, total) {
      // a failed or finished load
      if (attempt !== self.attempt || self.mode === "live") return;
      bar.max = total;
      bar.value = done;
      self.say(
        "Loading the physics and the policy: " +
          (done / 1e6).toFixed(1) +
          " / " +
          (total / 1e6).toFixed(1) +
          " MB"
      );
    }
    this.loadingLive = true;
    return this.ensureRuntimes(onProgress)
      .then(function (rt) {
        return self.livePolicy(rt).then(function (policy) {
          rt.countOrtWasm();
          return [rt, policy];
        });
      })
      .then(
        function (loaded) {
          // the reader chose another policy meanwhile
          if (attempt !== self.attempt) return;
          self.loadingLive = false;
          var rt = loaded[0];
          self.sim = self.sim || new rt.live.LiveSim(rt, self.rec.bodies);
          self.mode = "live";
          self.root.dataset.mode = "live";
          self.root.querySelectorAll("[data-live-only]").forEach(function (el) {
            show(el, true);
          });
          self.$("scrub").disabled = true;
          show(bar, false);
          self.runLive(loaded[1]);
          self.root.dataset.liveReadyMs = String(Math.round(performance.now() - t0));
          self.play();
        },
        function (e) {
          if (attempt === self.attempt) self.fail(e);
        }
      );
  };
  /* The runtimes, the env data and the live code, loaded once (the first Live press,
   * or the first check of a reader's file); `onProgress(done, total)` gets the bytes
   * of this load from now on. */
  Player.prototype.ensureRuntimes = function (onProgress) {
    var self = this;
    this.onRuntimeProgress = onProgress;
    if (!this.runtimes) {
      this.runtimes = this.loadLiveCode()
        .then(function (live) {
          return live
            .loadRuntimes(self.manifest, self.base, function (done, total) {
              if (self.onRuntimeProgress) self.onRuntimeProgress(done, total);
            })
            .then(function (rt) {
              rt.live = live;
              return rt;
            });
        })
        .catch(function (e) {
          self.runtimes = null;
          throw e;
        });
    }
    return this.runtimes;
  };
  /* Drops a Live press still loading (its result is ignored when it arrives). */
  Player.prototype.cancelLiveLoad = function () {
    if (!this.loadingLive) return;
    this.attempt++;
    this.loadingLive = false;
    show(this.root.querySelector(".z2r-loading"), false);
    this.$("live").disabled = false;
  };
  Player.prototype.shove = function (direction) {
    if (!this.sim) return;
    try {
      this.sim.shove(direction);
    } catch (e) {
      this.say("Shove is unavailable: " + e.message + ".");
    }
  };
  Player.prototype.fail = function (e) {
    var bar = this.root.querySelector(".z2r-loading");
    this.attempt = (this.attempt || 0) + 1;
    this.loadingLive = false;
    show(bar, false);
    this.$("live").disabled = false;
    var playing = this.mode === "live"; // e.g. a reader's actor that misbehaved
    this.toRecorded();
    this.say(
      (playing ? "Live play stopped (" : "Live play could not start (") +
        (e && e.message ? e.message : e) +
        "); showing the recorded walk."
    );
    this.root.dataset.liveError = String(e && e.message ? e.message : e);
  };
  Player.prototype.seedValue = function () {
    var v = parseInt(this.$("seed").value, 10);
    return isFinite(v) ? v : this.rec.seed;
  };
  Player.prototype.resetLive = function () {
    if (!this.sim) return;
    this.sim.reset(this.seedValue());
    this.say("");
    this.show(this.sim.frame());
    this.play();
  };
  Player.prototype.liveEnded = function () {
    var s = this.sim;
    this.root.dataset.state = "ended";
    this.say(
      s.fellAt !== null
        ? "Fell at step " + s.fellAt + "."
        : "Episode complete: " + s.t + " steps."
    );
  };
  Player.prototype.toRecorded = function () {
    this.pause();
    this.markActor("chapter"); // the recording's actor
    if (this.own[this.policyKey]) {
      // the recording is the reference's: say so
      this.policyKey = "final";
      this.showPolicy();
    }
    this.mode = "recorded";
    this.root.dataset.mode = "recorded";
    this.root.querySelectorAll("[data-live-only]").forEach(function (el) {
      show(el, false);
    });
    this.$("scrub").disabled = false;
    this.$("live").disabled = false;
    this.say("");
    this.seek(this.i);
  };

  // each page's players, for the browser tests and benchmarks; the loaders for player-
  // runtimes.js
  window.Z2RPlayer = {
    players: [],
    loadScript: loadScript,
    loadData: loadData,
    curveDrawings: curveDrawings,
  };
  function init() {
    document.querySelectorAll(".z2r-player").forEach(function (root) {
      try {
        window.Z2RPlayer.players.push(new Player(root));
      } catch (e) {
        var s = root.querySelector(".z2r-status");
        if (s) {
          s.textContent =
            "The player could not start (" +
            e.message +
            "); the poster shows the walk.";
          show(s, true);
        }
      }
    });
  }
  if (document.readyState === "loading")
    document.addEventListener("DOMContentLoaded", init);
  else init();
})();
