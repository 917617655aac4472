/* "Your own run": the reader's files, checked in the page and shown beside the
 * reference's. Nothing is uploaded; every file is read with the File API.
 *
 * A file picker, a folder picker and drag-and-drop onto the player take:
 *   an ONNX actor     checked against the contract the builder checks (input and output
 *                     names, widths and element type, and the env fingerprint the
 *                     export carries, if it has one), then run for TRY_STEPS steps of
 *                     Live's own loop from the reference's start, in a worker with a
 *                     time limit (player-actor.js: a file that loops, runs out of
 *                     memory or answers NaN is refused there, and the tab never
 *                     freezes), then played in Live (still in its worker) with the
 *                     player's own seed, mass and shove controls, named as yours;
 *   run.json / training_curve.csv
 *                     that run's curve (mean and band) drawn over the reference's on
 *                     the training-curve poster, labelled with its seed and the flags
 *                     in which it differs from the reference; the actors of a dropped
 *                     folder (its final one and its snapshots) become points on it
 *                     that play live when chosen.
 * A bad file gets one line under the controls, and the player goes on as it was.
 *
 * Every rule comes from the manifest's `yours` entry, which the builder emits from the
 * Python definitions (build_site/yours.py: common/formats/actor_onnx.py contract(),
 * run_record.py contract()); nothing of the contract is written here. The robot is
 * whatever the page's env spec says: widths come from the contract, the fingerprint is
 * compared with the page's env data.
 *
 * Loaded after player.js (a classic script, so it also runs from file://); it attaches
 * to each player in window.Z2RPlayer.players through the player's hooks: addPolicy,
 * removePolicy, tryPolicy, choosePolicy, ensureRuntimes. */
(function () {
  "use strict";
  if (!window.Z2RPlayer || window.Z2RPlayer.yours) return;
  var SVGNS = "http://www.w3.org/2000/svg";

  function fmtSteps(n) {
    return Number(n).toLocaleString("en-US");
  }
  function fmtMB(bytes) {
    return (bytes / 2 ** 20).toFixed(1) + " MB";
  }
  function show(el, on) {
    if (on) el.removeAttribute("hidden");
    else el.setAttribute("hidden", "");
  }
  function message(e) {
    return String(e && e.message ? e.message : e).split("\n")[0];
  }

  var TRY_STEPS = 20;
  /* Control steps a reader's actor runs from the reference's start, in its worker with
   * a time limit, before Live gets it (Python's actor check re-runs as many:
   * common/formats/actor_onnx.py CHECK_STEPS). */

  /* A refusal: `text` is the one line the reader sees. */
  function Refusal(text) {
    this.message = text;
  }

  // -- ONNX metadata_props: protobuf, read by hand (no runtime exposes them)
  // ----------------
  /* The wire format (protobuf.dev/programming-guides/encoding): each field a varint key
   * (number << 3 | wire type), then a varint, 8 bytes, a length-prefixed run or 4
   * bytes. ModelProto (onnx.proto) holds the graph in field 7 and metadata_props in
   * field 14, each a StringStringEntryProto {key = 1, value = 2}. */
  var MODEL_GRAPH = 7,
    MODEL_METADATA_PROPS = 14,
    ENTRY_KEY = 1,
    ENTRY_VALUE = 2;

  function fields(bytes, start, end) {
    var out = [],
      i = start;
    function varint() {
      var value = 0,
        scale = 1;
      for (var n = 0; n < 10; n++) {
        if (i >= end) throw new Error("truncated");
        var b = bytes[i++];
        value += (b & 0x7f) * scale;
        if (b < 0x80) return value;
        scale *= 128;
      }
      throw new Error("a varint longer than 10 bytes");
    }
    while (i < end) {
      var key = varint(),
        number = Math.floor(key / 8),
        wire = key % 8;
      if (number < 1) throw new Error("field number 0");
      if (wire === 0) varint();
      else if (wire === 1) i += 8;
      else if (wire === 5) i += 4;
      else if (wire === 2) {
        var length = varint();
        out.push({ number: number, start: i, end: i + length });
        i += length;
      } else throw new Error("wire type " + wire);
      if (i > end) throw new Error("truncated");
    }
    return out;
  }
  var utf8 = new TextDecoder("utf-8");
  /* {key: value} of the model's metadata_props; throws when the bytes are not a
   * protobuf message with a graph. */
  function metadataProps(bytes) {
    var top = fields(bytes, 0, bytes.length),
      props = {};
    if (
      !top.some(function (f) {
        return f.number === MODEL_GRAPH;
      })
    )
      throw new Error("no graph");
    top.forEach(function (f) {
      if (f.number !== MODEL_METADATA_PROPS) return;
      var entry = {};
      fields(bytes, f.start, f.end).forEach(function (g) {
        entry[g.number] = utf8.decode(bytes.subarray(g.start, g.end));
      });
      if (entry[ENTRY_KEY] !== undefined)
        props[entry[ENTRY_KEY]] = entry[ENTRY_VALUE] || "";
    });
    return props;
  }

  /* Where `a` and `b` (JSON values) first differ, as a path, or null if they are equal
   * (objects compared key by key, in any order, as Python compares dicts). */
  function firstDifference(a, b, path) {
    if (a === b) return null;
    var arrays = Array.isArray(a) && Array.isArray(b);
    var objects =
      a &&
      b &&
      typeof a === "object" &&
      typeof b === "object" &&
      !Array.isArray(a) &&
      !Array.isArray(b);
    if (arrays) {
      if (a.length !== b.length)
        return path + " (" + a.length + " entries, not " + b.length + ")";
      for (var i = 0; i < a.length; i++) {
        var d = firstDifference(a[i], b[i], path + "[" + i + "]");
        if (d) return d;
      }
      return null;
    }
    if (objects) {
      var keys = Object.keys(a).concat(Object.keys(b)).sort();
      for (var k = 0; k < keys.length; k++) {
        if (!(keys[k] in a) || !(keys[k] in b)) return path + "." + keys[k];
        var e = firstDifference(a[keys[k]], b[keys[k]], path + "." + keys[k]);
        if (e) return e;
      }
      return null;
    }
    return path;
  }

  /* The contract's input or output against what onnxruntime read from the file. */
  function ioProblems(session, actor) {
    var out = [];
    [
      ["input", session.inputNames, session.inputMetadata, actor.input],
      ["output", session.outputNames, session.outputMetadata, actor.output],
    ].forEach(function (io) {
      var kind = io[0],
        names = io[1],
        meta = io[2] || [],
        want = io[3];
      if (names.length !== 1 || names[0] !== want.name) {
        out.push(
          kind + "s are " + JSON.stringify(names) + ", expected one named " + want.name
        );
        return;
      }
      var m = meta[0] || {};
      if (m.type !== want.type)
        out.push(kind + " " + want.name + " is " + m.type + ", expected " + want.type);
      var dims = m.shape || [];
      if (dims.length !== 2 || typeof dims[0] === "number" || dims[1] !== want.width)
        out.push(
          kind +
            " " +
            want.name +
            " has shape " +
            JSON.stringify(dims) +
            ", expected [batch, " +
            want.width +
            "]"
        );
    });
    return out;
  }

  // -- run.json and training_curve.csv
  // -------------------------------------------------------
  var DECIMAL = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/;
  function parseCurve(name, text, rules) {
    var lines = text.split(/\r?\n/);
    while (lines.length && lines[lines.length - 1] === "") lines.pop();
    var header = (lines[0] || "").split(",");
    var missing = rules.curve_columns.filter(function (c) {
      return header.indexOf(c) < 0;
    });
    if (missing.length)
      throw new Refusal(
        name +
          ":1: header lacks " +
          missing.join(", ") +
          " (expected " +
          rules.curve_columns.join(",") +
          ")"
      );
    var rows = [];
    for (var n = 1; n < lines.length; n++) {
      var cells = lines[n].split(","),
        row = {};
      header.forEach(function (column, k) {
        if (rules.curve_columns.indexOf(column) < 0) return;
        var text = (cells[k] || "").trim();
        if (rules.bool_columns.indexOf(column) >= 0) {
          var low = text.toLowerCase();
          if (low !== "true" && low !== "false" && low !== "1" && low !== "0")
            throw new Refusal(
              name +
                ":" +
                (n + 1) +
                ": " +
                column +
                " must be True or False, got '" +
                text +
                "'"
            );
          row[column] = low === "true" || low === "1";
          return;
        }
        // a decimal number, as Python's float() reads the file (JS's Number() would
        // also take 0x10, 0b1 and 0o7)
        var value = DECIMAL.test(text) ? Number(text) : NaN;
        if (!isFinite(value))
          throw new Refusal(
            name +
              ":" +
              (n + 1) +
              ": " +
              column +
              " must be a finite number, got '" +
              text +
              "'"
          );
        row[column] =
          rules.int_columns.indexOf(column) >= 0 ? Math.trunc(value) : value;
      });
      var key = rules.increasing;
      if (rows.length && row[key] <= rows[rows.length - 1][key])
        throw new Refusal(
          name + ":" + (n + 1) + ": " + key + " must increase row by row"
        );
      rows.push(row);
    }
    if (!rows.length) throw new Refusal(name + ":1: no evaluation rows");
    return rows;
  }

  function parseRecord(name, text, rules) {
    var run;
    try {
      run = JSON.parse(text);
    } catch (e) {
      throw new Refusal(name + ": not JSON (" + message(e) + ")");
    }
    var format = run && typeof run === "object" ? run.format : typeof run;
    if (format !== rules.format)
      throw new Refusal(
        name +
          ": not a " +
          rules.format +
          " record (format is " +
          JSON.stringify(format) +
          ")"
      );
    var final = run.final && run.final[rules.measure];
    if (
      !run.args ||
      typeof run.args !== "object" ||
      !Number.isInteger(run.total_steps) ||
      !final ||
      !isFinite(final.mean)
    )
      throw new Refusal(
        name +
          ": a " +
          rules.format +
          " record needs args, an integer total_steps and its final evaluation"
      );
    return run;
  }

  /* "--key value" for each flag in which `args` differs from the reference's. */
  function differingFlags(args, reference, placement) {
    var ref = (reference && reference.args) || {};
    var keys = Object.keys(args)
      .concat(Object.keys(ref))
      .filter(function (k, i, all) {
        return all.indexOf(k) === i && placement.indexOf(k) < 0;
      });
    return keys
      .sort()
      .filter(function (k) {
        return JSON.stringify(args[k]) !== JSON.stringify(ref[k]);
      })
      .map(function (k) {
        var v = args[k];
        if (v === true) return "--" + k;
        if (v === false) return "--no-" + k;
        return "--" + k + " " + v;
      });
  }

  // -- the reader's curve, drawn over the reference's poster
  // ---------------------------------
  function svgEl(tag, attrs) {
    var el = document.createElementNS(SVGNS, tag);
    for (var k in attrs) el.setAttribute(k, attrs[k]);
    return el;
  }
  function Overlay(svg) {
    var d = svg.dataset;
    this.svg = svg;
    this.xMax = Number(d.xMax);
    this.left = Number(d.left);
    this.right = Number(d.right);
    this.top = Number(d.top);
    this.bottom = Number(d.bottom);
    this.yLo = Number(d.yLo);
    this.yHi = Number(d.yHi);
    if (
      ![
        this.xMax,
        this.left,
        this.right,
        this.top,
        this.bottom,
        this.yLo,
        this.yHi,
      ].every(isFinite)
    )
      throw new Error(
        "the training curve lacks its mapping (data-x-max, data-y-lo, ...)"
      );
  }
  Overlay.prototype.x = function (step) {
    return this.left + ((this.right - this.left) * step) / this.xMax;
  };
  /* A value far off the plot is drawn at ten plots' heights from it: the clip hides
   * it either way, and 1e308 would map to Infinity, which no path can hold. */
  Overlay.prototype.y = function (d) {
    var span = this.yHi - this.yLo,
      v = Math.max(this.yLo - 10 * span, Math.min(this.yHi + 10 * span, d));
    return this.bottom - ((this.bottom - this.top) * (v - this.yLo)) / span;
  };
  /* points: [{step, mean, sd, label, key?}]; a point with a key plays that policy. */
  Overlay.prototype.draw = function (points, onChoose) {
    var self = this,
      old = this.svg.querySelector(".tc-yours");
    if (old) old.remove();
    var g = svgEl("g", { class: "tc-yours" });
    var clipId = this.svg.id + "-yours-clip"; // one per drawing of the curve
    var defs = svgEl("defs", {}),
      clip = svgEl("clipPath", { id: clipId });
    clip.appendChild(
      svgEl("rect", {
        x: this.left,
        y: this.top,
        width: this.right - this.left,
        height: this.bottom - this.top,
      })
    );
    defs.appendChild(clip);
    g.appendChild(defs);
    var shown = points.filter(function (p) {
      return p.step <= self.xMax;
    });
    var plot = svgEl("g", { "clip-path": "url(#" + clipId + ")" });
    if (
      shown.some(function (p) {
        return p.sd > 0;
      })
    ) {
      var outline = shown
        .map(function (p) {
          return self.x(p.step).toFixed(2) + " " + self.y(p.mean + p.sd).toFixed(2);
        })
        .concat(
          shown
            .slice()
            .reverse()
            .map(function (p) {
              return self.x(p.step).toFixed(2) + " " + self.y(p.mean - p.sd).toFixed(2);
            })
        );
      plot.appendChild(
        svgEl("path", { class: "tc-yours-band", d: "M" + outline.join(" L") + " Z" })
      );
    }
    if (shown.length > 1)
      plot.appendChild(
        svgEl("polyline", {
          class: "tc-yours-mean",
          fill: "none",
          points: shown
            .map(function (p) {
              return self.x(p.step).toFixed(2) + "," + self.y(p.mean).toFixed(2);
            })
            .join(" "),
        })
      );
    g.appendChild(plot);
    shown.forEach(function (p) {
      var cy = Math.max(self.top, Math.min(self.bottom, self.y(p.mean)));
      var point = svgEl("g", { class: "tc-yours-point" });
      var title = svgEl("title", {});
      title.textContent = p.label;
      point.appendChild(title);
      point.appendChild(
        svgEl("circle", {
          class: "tc-yours-dot",
          cx: self.x(p.step),
          cy: cy,
          r: p.key ? 4.5 : 3,
        })
      );
      if (p.key) {
        point.classList.add("tc-yours-choosable");
        point.setAttribute("tabindex", "0");
        point.setAttribute("role", "button");
        point.setAttribute("aria-label", p.label + ": play it live");
        point.dataset.key = p.key;
        point.addEventListener("click", function () {
          onChoose(p.key);
        });
        point.addEventListener("keydown", function (ev) {
          if (ev.key === "Enter" || ev.key === " ") {
            ev.preventDefault();
            onChoose(p.key);
          }
        });
      }
      g.appendChild(point);
    });
    this.svg.appendChild(g);
  };

  // -- one player's "Your own run" controls
  // -------------------------------------------------
  function Yours(player) {
    var self = this;
    this.player = player;
    this.root = player.root;
    this.rules = player.manifest.yours;
    this.status = this.root.querySelector(".z2r-yours-status");
    this.actors = {}; // a curve point's key -> {actor: {entry, snapshot}, total}
    this.checked = {}; // key -> the File whose checked session the player holds
    var files = player.$("yours-files"),
      folder = player.$("yours-folder");
    function fromInput(input) {
      return function () {
        var list = Array.prototype.map.call(input.files, function (f) {
          return { path: f.webkitRelativePath || f.name, file: f };
        });
        input.value = "";
        self.take(list);
      };
    }
    // set here, not in the HTML: the attribute is not in the HTML standard yet
    folder.webkitdirectory = true;
    files.addEventListener("change", fromInput(files));
    folder.addEventListener("change", fromInput(folder));
    player.$("reference").addEventListener("click", function () {
      player.choosePolicy("final");
      self.say("");
    });
    this.root.addEventListener("dragover", function (ev) {
      ev.preventDefault();
      ev.dataTransfer.dropEffect = "copy";
    });
    this.root.addEventListener("drop", function (ev) {
      ev.preventDefault();
      dropped(ev.dataTransfer).then(
        function (list) {
          self.take(list);
        },
        function (e) {
          self.refuse(
            new Refusal("The dropped files could not be read (" + message(e) + ").")
          );
        }
      );
    });
  }

  Yours.prototype.say = function (text, state) {
    this.status.textContent = text;
    show(this.status, !!text);
    if (state) this.root.dataset.yoursState = state;
  };
  /* One line for a refused file (a Refusal, or an error no check foresaw). */
  Yours.prototype.refuse = function (e) {
    var text =
      e instanceof Refusal
        ? e.message
        : "Your file could not be used (" +
          message(e) +
          "); the reference is still shown.";
    this.root.dataset.yoursError = text;
    this.say(text, "refused");
  };
  Yours.prototype.tooLarge = function (entry, limit) {
    if (entry.file.size === 0) throw new Refusal(entry.path + ": the file is empty");
    if (entry.file.size > limit)
      throw new Refusal(
        entry.path +
          ": " +
          fmtMB(entry.file.size) +
          ", more than the " +
          fmtMB(limit) +
          " this page reads"
      );
  };

  /* Files from a picker or a drop: [{path, file}]. */
  Yours.prototype.take = function (list) {
    var self = this,
      run = this.rules.run,
      found = { actors: [], record: null, curve: null };
    delete this.root.dataset.yoursError;
    var snapshot = new RegExp("(?:^|/)" + run.snapshot_folder + "(\\d+)/[^/]+\\.onnx$");
    list.forEach(function (entry) {
      var name = entry.path.split("/").pop();
      if (/\.onnx$/i.test(name)) {
        var m = entry.path.match(snapshot);
        found.actors.push({ entry: entry, snapshot: m ? Number(m[1]) : null });
      } else if (name === run.file) found.record = found.record || entry;
      else if (name === run.curve_file) found.curve = found.curve || entry;
    });
    if (!found.actors.length && !found.record && !found.curve) {
      var first = list.length ? list[0].path : "nothing";
      this.refuse(
        new Refusal(
          first +
            ": not an ONNX actor (.onnx), a " +
            run.file +
            " or a " +
            run.curve_file +
            "; the reference is still shown"
        )
      );
      return Promise.resolve();
    }
    var job = Promise.resolve().then(function () {
      return found.record || found.curve
        ? self.drawRun(found)
        : self.playActor(found.actors[0], null);
    });
    return job.catch(function (e) {
      self.refuse(e);
    });
  };

  /* The file's text; a file too large or empty is a rejected promise, never a throw:
   * every refusal reaches take()'s one catch. */
  Yours.prototype.readText = function (entry) {
    try {
      this.tooLarge(entry, this.rules.max_bytes.text);
    } catch (e) {
      return Promise.reject(e);
    }
    return entry.file.text();
  };

  /* The legend of the reader's curve, under the poster's drawings (where it cannot
   * cover the reference's), saying how many evaluations lie past the plot's last step
   * and were not drawn. */
  function writeLegend(last, legend, points) {
    var figure = last.parentNode,
      old = figure.querySelector(".tc-yours-legend");
    if (old) old.remove();
    var xMax = Number(last.dataset.xMax),
      cut = points.filter(function (p) {
        return p.step > xMax;
      }).length;
    var caption = document.createElement("p");
    caption.className = "tc-yours-legend";
    caption.textContent =
      legend +
      (cut
        ? " (" +
          cut +
          " evaluation" +
          (cut > 1 ? "s" : "") +
          " past step " +
          fmtSteps(xMax) +
          " not drawn)"
        : "");
    figure.insertBefore(caption, last.nextSibling);
  }

  /* The run's curve over the reference's, its actors as points. */
  Yours.prototype.drawRun = function (found) {
    var self = this,
      rules = this.rules.run;
    var svgs = window.Z2RPlayer.curveDrawings();
    if (!svgs.length)
      return Promise.reject(
        new Refusal("This page has no training curve to draw your run on.")
      );
    return Promise.all([
      found.record ? this.readText(found.record) : null,
      found.curve ? this.readText(found.curve) : null,
    ]).then(function (texts) {
      var record =
        texts[0] === null ? null : parseRecord(found.record.path, texts[0], rules);
      var rows =
        texts[1] === null ? null : parseCurve(found.curve.path, texts[1], rules);
      var total = record ? record.total_steps : rows[rows.length - 1][rules.increasing];
      var measure = rules.measure,
        outcome = self.rules.outcome;
      var points = rows
        ? rows.map(function (r) {
            return {
              step: r.step,
              mean: r[measure + "_mean"],
              sd: r.episodes > 1 ? r[measure + "_sd"] : 0,
              label:
                "your run, step " +
                fmtSteps(r.step) +
                ": mean " +
                outcome.noun +
                " " +
                r[measure + "_mean"].toFixed(3) +
                " " +
                outcome.unit +
                " over " +
                r.episodes +
                " held-out starts",
            };
          })
        : [
            {
              step: record.total_steps,
              mean: record.final[measure].mean,
              sd: record.final.episodes > 1 ? record.final[measure].sd : 0,
              label:
                "your run's final evaluation, step " + fmtSteps(record.total_steps),
            },
          ];
      var chosen = 0;
      found.actors.forEach(function (a) {
        var step = a.snapshot === null ? total : a.snapshot;
        var point = points.filter(function (p) {
          return p.step === step;
        })[0];
        if (!point) return;
        point.key = "yours-" + step;
        chosen++;
        self.actors[point.key] = { actor: a, total: total };
      });
      var legend = "Dashed, with its band: your run, " + self.describeRun(record) + ".";
      svgs.forEach(function (svg) {
        new Overlay(svg).draw(points, function (key) {
          var own = self.actors[key];
          self.playActor(own.actor, own.total).catch(function (e) {
            self.refuse(e);
          });
        });
      });
      writeLegend(svgs[svgs.length - 1], legend, points);
      self.root.dataset.yoursCurve = String(points.length);
      self.say(
        "Your run (" +
          self.describeRun(record) +
          ") is drawn on the training curve" +
          (rows
            ? ""
            : ": only its final evaluation, since " +
              rules.curve_file +
              " was not among the files") +
          (chosen
            ? "; choose one of its " +
              chosen +
              " larger points to run that policy live."
            : "."),
        "drawn"
      );
    });
  };
  Yours.prototype.describeRun = function (record) {
    if (!record) return "seed and flags unknown without its " + this.rules.run.file;
    var flags = differingFlags(
      record.args,
      this.rules.reference,
      this.rules.run.placement_args
    );
    return (
      "seed " +
      record.seed +
      ", " +
      (flags.length ? flags.join(" ") : "the reference's flags")
    );
  };

  /* Checks actor `a` ({entry, snapshot}) and plays it live; `total`: its run's
   * total_steps, when known. */
  Yours.prototype.playActor = function (a, total) {
    var self = this,
      player = this.player,
      actor = this.rules.actor,
      entry = a.entry;
    var key = a.snapshot === null ? "yours-final" : "yours-" + a.snapshot;
    if (player.own[key] && this.checked[key] === entry.file)
      return player.choosePolicy(key);
    return Promise.resolve()
      .then(function () {
        self.tooLarge(entry, self.rules.max_bytes.actor);
        self.say("Checking " + entry.path + "…", "checking");
        return entry.file.arrayBuffer();
      })
      .then(function (buffer) {
        var bytes = new Uint8Array(buffer),
          props;
        try {
          props = metadataProps(bytes);
        } catch (e) {
          throw new Refusal(entry.path + ": not an ONNX model (" + message(e) + ")");
        }
        return player
          .ensureRuntimes(function (done, all) {
            self.say(
              "Loading the physics and onnxruntime to check " +
                entry.path +
                ": " +
                (done / 1e6).toFixed(1) +
                " / " +
                (all / 1e6).toFixed(1) +
                " MB",
              "checking"
            );
          })
          .then(function (rt) {
            return rt
              .ortForWorker()
              .then(function (parts) {
                return rt.live.openActor(parts, bytes, actor.output.width);
              })
              .then(
                function (session) {
                  return [rt, session, props];
                },
                function (e) {
                  throw new Refusal(entry.path + ": " + message(e));
                }
              );
          });
      })
      .then(function (loaded) {
        var rt = loaded[0],
          session = loaded[1],
          props = loaded[2];
        var problems = ioProblems(session, actor);
        var fingerprint = props[actor.fingerprint];
        if (fingerprint !== undefined) {
          var spec;
          try {
            spec = JSON.parse(fingerprint);
          } catch (e) {
            problems.push("its " + actor.fingerprint + " metadata is not JSON");
          }
          var where =
            spec === undefined ? null : firstDifference(spec, rt.env.spec, "spec");
          if (where)
            problems.push(
              "it was exported for another env (its " +
                actor.fingerprint +
                " differs from this page's at " +
                where +
                ")"
            );
        }
        if (problems.length) {
          session.release();
          throw new Refusal(
            entry.path +
              ": " +
              problems[0] +
              (problems.length > 1 ? " (and " + (problems.length - 1) + " more)" : "")
          );
        }
        self.say("Running " + entry.path + " on this env…", "checking");
        return player.tryPolicy(rt, session, TRY_STEPS).then(
          function () {
            return [session, props, fingerprint];
          },
          function (e) {
            session.release();
            throw new Refusal(
              entry.path +
                ": " +
                (e.step
                  ? "after " + e.step + " steps from the reference's start"
                  : "on the reference's first observation") +
                ", " +
                message(e) +
                "; Live does not play it"
            );
          }
        );
      })
      .then(function (checked) {
        var session = checked[0],
          props = checked[1],
          fingerprint = checked[2];
        var step = props.step !== undefined ? Number(props.step) : a.snapshot;
        var runSteps =
          total || (props.total_steps !== undefined ? Number(props.total_steps) : null);
        var label =
          a.snapshot !== null
            ? "your snapshot after " +
              fmtSteps(a.snapshot) +
              (runSteps ? " of " + fmtSteps(runSteps) : "") +
              " env steps (" +
              entry.path +
              ")"
            : "your policy, " +
              entry.path +
              (props.seed !== undefined ? ", seed " + props.seed : "") +
              (step !== null && isFinite(step)
                ? ", after " + fmtSteps(step) + " env steps"
                : "");
        self.retire(session);
        player.addPolicy(key, { label: label, step: step, session: session });
        self.checked[key] = entry.file;
        // an actor that misbehaves later in Live (it stopped there with its reason):
        // this line says so too, and choosing it again checks it again
        session.onFailure = function (e) {
          if (player.own[key] && player.own[key].session === session) {
            player.removePolicy(key);
            delete self.checked[key];
          }
          self.refuse(
            new Refusal(entry.path + ": in Live, " + message(e) + "; Live stopped")
          );
        };
        self.say(
          "Your " +
            entry.path +
            " meets the contract" +
            (fingerprint === undefined
              ? " (it carries no env fingerprint to compare)"
              : " and was exported for this env") +
            "; Live plays it. “Back to the reference” returns.",
          "playing"
        );
        return player.choosePolicy(key);
      });
  };

  /* Each of the reader's actors runs in a worker of its own (player-actor.js); before
   * `fresh` is played, every other one is put away but the one Live may still be
   * stepping (it goes at the next check), and choosing one again checks it again. */
  Yours.prototype.retire = function (fresh) {
    var player = this.player,
      self = this,
      held = player.sim && player.sim.policy && player.sim.policy.session;
    this.sessions = (this.sessions || []).filter(function (s) {
      if (s === held) return true;
      Object.keys(player.own).forEach(function (k) {
        if (player.own[k].session !== s) return;
        player.removePolicy(k);
        delete self.checked[k];
      });
      s.release();
      return false;
    });
    this.sessions.push(fresh);
  };

  /* The files of a drop, folders walked: [{path, file}]. */
  function dropped(transfer) {
    var items = Array.prototype.slice.call(transfer.items || []);
    var entries = items
      .map(function (it) {
        return it.webkitGetAsEntry ? it.webkitGetAsEntry() : null;
      })
      .filter(Boolean);
    if (!entries.length) {
      return Promise.resolve(
        Array.prototype.map.call(transfer.files, function (f) {
          return { path: f.name, file: f };
        })
      );
    }
    function walk(entry, prefix) {
      if (entry.isFile)
        return new Promise(function (resolve, reject) {
          entry.file(function (f) {
            resolve([{ path: prefix + f.name, file: f }]);
          }, reject);
        });
      var reader = entry.createReader(),
        all = [];
      return new Promise(function (resolve, reject) {
        (function more() {
          reader.readEntries(function (batch) {
            if (!batch.length) return resolve(all);
            all = all.concat(batch);
            more();
          }, reject);
        })();
      }).then(function (children) {
        return Promise.all(
          children.map(function (c) {
            return walk(c, prefix + entry.name + "/");
          })
        ).then(function (lists) {
          return [].concat.apply([], lists);
        });
      });
    }
    return Promise.all(
      entries.map(function (e) {
        return walk(e, "");
      })
    ).then(function (lists) {
      return [].concat.apply([], lists);
    });
  }

  var attached = [];
  window.Z2RPlayer.players.forEach(function (player) {
    if (player.manifest.yours && player.$("yours-files"))
      attached.push(new Yours(player));
  });
  window.Z2RPlayer.yours = { attached: attached, metadataProps: metadataProps };
})();
