/* A reader's own actor, run in a Web Worker with a time limit (issue 38).
 *
 * An ONNX file can meet the contract on paper (the right input, output and widths) and
 * still loop for ever (a Loop of 10^15 trips), ask for more memory than there is, or
 * answer NaN. onnxruntime runs a model synchronously inside its wasm, so on the page's
 * own thread such a file would freeze the tab. Here every call of a reader's actor goes
 * to a worker of its own, and a call that runs past its limit ends the worker
 * (Worker.terminate), which stops the wasm wherever it is. What comes back is judged
 * as the env judges an action: the contract's width, and finite (QuadrupedEnv.step and
 * PendulumEnv.step raise on NaN or inf).
 *
 * The worker is built from a blob: URL whose text is onnxruntime's classic script
 * followed by workerMain below, so it also starts from file://, where a worker can
 * neither importScripts nor import() a URL of the page's (not even a blob: the page
 * made). Over http onnxruntime in the worker fetches its stock loader and wasm; from
 * file:// the loader's text and the wasm bytes are handed in (player-runtimes.js
 * ortForWorker), and the worker makes its own blob: URL for the loader.
 *
 * Registers window.Z2RLive.openActor(parts, bytes, width) -> Promise of an
 * ActorSession: inputNames, outputNames, inputMetadata, outputMetadata and
 * run(feeds), as onnxruntime's InferenceSession has them, so LiveSim plays it as it
 * plays the reference's. */
(function () {
  "use strict";
  var live = (window.Z2RLive = window.Z2RLive || {});
  if (live.openActor) return;

  var OPEN_LIMIT_MS = 30000;
  /* onnxruntime's start in a new worker (compiling its 14 MB wasm: about a second on a
   * laptop, several on a busy 2-core machine) and the session's creation. */
  var RUN_LIMIT_MS = 2000;
  /* One call: an MLP actor of this course answers in 20-80 us, one eight times as wide
   * in a few milliseconds. */

  /* An actor that misbehaved: `message` says how, in words for the reader. */
  function ActorError(text) {
    this.message = text;
  }
  ActorError.prototype = Object.create(Error.prototype);
  ActorError.prototype.name = "ActorError";

  /* The worker's own code (made into its source text by toString, so it may use
   * nothing from around it): one session; "open" creates it, "run" runs it on one
   * float32 tensor. Each reply carries its request's id. */
  function workerMain() {
    var session = null;
    function meta(list) {
      return (list || []).map(function (m) {
        return { name: m.name, type: m.type, shape: m.shape };
      });
    }
    function open(m) {
      var ort = self.ort;
      ort.env.wasm.numThreads = 1;
      ort.env.logLevel = "error";
      if (m.wasmPaths) {
        ort.env.wasm.wasmPaths = m.wasmPaths;
      } else {
        var loader = new Blob([m.mjs], { type: "text/javascript" });
        ort.env.wasm.wasmPaths = { mjs: URL.createObjectURL(loader) };
        ort.env.wasm.wasmBinary = m.wasm;
      }
      return ort.InferenceSession.create(m.model, {
        executionProviders: ["wasm"],
      }).then(function (s) {
        session = s;
        return {
          inputNames: s.inputNames.slice(),
          outputNames: s.outputNames.slice(),
          inputMetadata: meta(s.inputMetadata),
          outputMetadata: meta(s.outputMetadata),
        };
      });
    }
    function run(m) {
      var feeds = {};
      feeds[m.input] = new self.ort.Tensor("float32", m.data, m.dims);
      return session.run(feeds).then(function (r) {
        var t = r[m.output];
        return { data: Float32Array.from(t.data), dims: t.dims.slice() };
      });
    }
    self.onmessage = function (ev) {
      var m = ev.data;
      Promise.resolve()
        .then(function () {
          return m.kind === "open" ? open(m) : run(m);
        })
        .then(
          function (result) {
            self.postMessage({ id: m.id, result: result });
          },
          function (e) {
            var text = String(e && e.message ? e.message : e).split("\n")[0];
            self.postMessage({ id: m.id, error: text });
          }
        );
    };
  }

  /* The worker and its calls in flight, each with its time limit. */
  function ActorWorker(script) {
    var self = this;
    this.url = URL.createObjectURL(
      new Blob([script, "\n;(", workerMain.toString(), ")();\n"], {
        type: "text/javascript",
      })
    );
    this.worker = new Worker(this.url);
    this.pending = {};
    this.next = 1;
    this.stopped = null; // the reason, once the worker is ended
    this.worker.onmessage = function (ev) {
      var m = ev.data,
        call = self.pending[m.id];
      if (!call) return;
      delete self.pending[m.id];
      clearTimeout(call.timer);
      if (m.error !== undefined) call.reject(new Error(m.error));
      else call.resolve(m.result);
    };
    this.worker.onerror = function (ev) {
      ev.preventDefault();
      var reason = ev.message || "no reason given";
      self.stop(new ActorError("its worker failed (" + reason + ")"));
    };
  }
  /* Posts `msg`; rejects with ActorError(`tooLong`) and ends the worker when no answer
   * comes within `limitMs`. */
  ActorWorker.prototype.call = function (msg, limitMs, tooLong) {
    if (this.stopped) return Promise.reject(this.stopped);
    var self = this,
      id = this.next++;
    msg.id = id;
    return new Promise(function (resolve, reject) {
      self.pending[id] = {
        resolve: resolve,
        reject: reject,
        timer: setTimeout(function () {
          self.stop(new ActorError(tooLong));
        }, limitMs),
      };
      self.worker.postMessage(msg);
    });
  };
  ActorWorker.prototype.stop = function (reason) {
    if (!this.stopped) {
      this.stopped = reason;
      this.worker.terminate();
      URL.revokeObjectURL(this.url);
    }
    var pending = this.pending;
    this.pending = {};
    Object.keys(pending).forEach(function (id) {
      clearTimeout(pending[id].timer);
      pending[id].reject(reason);
    });
  };

  /* What the env would say of action tensor `r` ({data, dims}) for `rows`
   * observations, or null if it takes it. */
  function actionProblem(r, rows, width) {
    var dims = r.dims || [];
    if (dims.length !== 2 || dims[0] !== rows || dims[1] !== width)
      return (
        "its action has shape " +
        JSON.stringify(dims) +
        ", expected [" +
        rows +
        ", " +
        width +
        "]"
      );
    var bad = [];
    for (var i = 0; i < r.data.length; i++)
      if (!isFinite(r.data[i])) bad.push(i % width);
    if (!bad.length) return null;
    return (
      "its action is NaN or infinite (at indices " +
      bad
        .filter(function (k, n) {
          return bad.indexOf(k) === n;
        })
        .join(", ") +
      "), which the env refuses"
    );
  }

  /* onnxruntime's reason without its wrapping: "failed to call OrtRun(). ERROR_CODE:
   * 2, ERROR_MESSAGE: <source file>:<line> <C++ function> [ONNXRuntimeError] : 2 :
   * INVALID_ARGUMENT : Tensor shape is too large" says "Tensor shape is too large". */
  function ortReason(text) {
    var m = /\[ONNXRuntimeError\] : \d+ : \w+ : (.*)$/.exec(text);
    return m ? m[1] : text;
  }

  /* The reader's session, in its worker; `width` is the contract's action width. */
  function ActorSession(worker, io, width) {
    this.worker = worker;
    this.width = width;
    this.inputNames = io.inputNames;
    this.outputNames = io.outputNames;
    this.inputMetadata = io.inputMetadata;
    this.outputMetadata = io.outputMetadata;
    this.onFailure = null; // called with the error of a call that failed
  }
  /* feeds: {input name: onnxruntime Tensor}, as InferenceSession.run takes them;
   * resolves to {output name: {data, dims}}. */
  ActorSession.prototype.run = function (feeds) {
    var self = this,
      input = this.inputNames[0],
      output = this.outputNames[0],
      t = feeds[input];
    var msg = {
      kind: "run",
      input: input,
      output: output,
      data: Float32Array.from(t.data),
      dims: t.dims.slice(),
    };
    var tooLong =
      "one run of it took more than " +
      RUN_LIMIT_MS / 1000 +
      " s, so it was stopped (a policy of this course answers in under a millisecond)";
    return this.worker
      .call(msg, RUN_LIMIT_MS, tooLong)
      .then(
        function (r) {
          var problem = actionProblem(r, msg.dims[0], self.width);
          if (problem) throw new ActorError(problem);
          var out = {};
          out[output] = r;
          return out;
        },
        function (e) {
          if (e instanceof ActorError) throw e;
          throw new ActorError(
            "onnxruntime could not run it (" + ortReason(e.message) + ")"
          );
        }
      )
      .catch(function (e) {
        if (self.onFailure) self.onFailure(e);
        throw e;
      });
  };
  /* Ends the worker; a later run rejects. */
  ActorSession.prototype.release = function () {
    this.worker.stop(new ActorError("it was put away"));
  };

  /* A session of ONNX `bytes` in a new worker, or a rejection with ActorError (its
   * worker then ended). `parts`: onnxruntime for a worker (ortForWorker). */
  function openActor(parts, bytes, width) {
    var worker = new ActorWorker(parts.script);
    var msg = { kind: "open", model: bytes };
    if (parts.wasmPaths) msg.wasmPaths = parts.wasmPaths;
    else {
      msg.mjs = parts.mjs;
      msg.wasm = parts.wasm;
    }
    var tooLong =
      "onnxruntime took more than " +
      OPEN_LIMIT_MS / 1000 +
      " s to load it, so it was stopped";
    return worker.call(msg, OPEN_LIMIT_MS, tooLong).then(
      function (io) {
        return new ActorSession(worker, io, width);
      },
      function (e) {
        worker.stop(e);
        if (e instanceof ActorError) throw e;
        throw new ActorError(
          "onnxruntime cannot load it as a model (" + ortReason(e.message) + ")"
        );
      }
    );
  }

  live.openActor = openActor;
  live.ActorError = ActorError;
})();
