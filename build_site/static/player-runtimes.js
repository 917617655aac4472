/* Live play's runtimes: MuJoCo's own WebAssembly build (npm @mujoco/mujoco, the
 * single-threaded one, at the MuJoCo version Python trains with) and onnxruntime-web,
 * the env data and the policies.
 *
 * Loaded only when the reader presses Live (player.js injects it as a classic script).
 * Over http each runtime fetches its own stock wasm (streaming compilation, and
 * Chromium's code cache on a warm load); from file://, where pages can neither fetch
 * nor import, every piece arrives as a classic script and the wasm bytes are handed
 * over (MuJoCo's `wasmBinary` option, `ort.env.wasm.wasmBinary`; docs/player.md).
 *
 * A reader's own actor runs in a worker (player-actor.js); ortForWorker hands it
 * onnxruntime the same way.
 *
 * Registers window.Z2RLive.loadRuntimes and window.Z2RLive.loadPolicy. */
(function () {
  "use strict";
  var live = (window.Z2RLive = window.Z2RLive || {});
  if (live.loadRuntimes) return;
  var shared = window.Z2RPlayer; // loadScript and loadData, from player.js

  function base64Bytes(text) {
    if (Uint8Array.fromBase64) return Uint8Array.fromBase64(text);
    var bin = atob(text),
      out = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
    return out;
  }

  /* Counts bytes of several files towards one progress bar. */
  function Progress(files, onProgress) {
    this.total = files.reduce(function (sum, f) {
      return sum + (f.bytes || 0);
    }, 0);
    this.done = 0;
    this.onProgress = onProgress;
    onProgress(0, this.total);
  }
  Progress.prototype.add = function (n) {
    this.done += n;
    this.onProgress(Math.min(this.done, this.total), this.total);
  };
  Progress.prototype.whole = function (file) {
    var self = this;
    return function (value) {
      self.add(file.bytes || 0);
      return value;
    };
  };

  /* Resolves to {mujoco, ort, env: {spec, mjcf}}; `manifest` is the player's
   * (player.py). */
  function loadRuntimes(manifest, base, onProgress) {
    var fromFile = location.protocol === "file:";
    var files = fromFile
      ? [
          manifest.env_data,
          manifest.mujoco,
          manifest.mujoco_wasm_file,
          manifest.ort,
          manifest.ort_file,
        ]
      : [
          manifest.env_data,
          manifest.mujoco,
          manifest.mujoco_wasm,
          manifest.ort,
          manifest.ort_loader,
          manifest.ort_wasm,
        ];
    var progress = new Progress(files, onProgress);
    function url(f) {
      return base + f.path;
    }

    var envP = shared
      .loadData(base, manifest.env_data)
      .then(progress.whole(manifest.env_data));
    var mujocoScript = shared
      .loadScript(url(manifest.mujoco))
      .then(progress.whole(manifest.mujoco));
    var mujocoP = fromFile
      ? Promise.all([
          mujocoScript,
          shared
            .loadScript(url(manifest.mujoco_wasm_file))
            .then(progress.whole(manifest.mujoco_wasm_file)),
        ]).then(function () {
          var wasm = base64Bytes(window.Z2R_MUJOCO_WASM);
          delete window.Z2R_MUJOCO_WASM; // 8 MB of text, no longer needed
          return window.loadMujoco({ wasmBinary: wasm });
        })
      : mujocoScript.then(function () {
          var wasmUrl = new URL(url(manifest.mujoco_wasm), location.href).href;
          return window
            .loadMujoco({
              locateFile: function () {
                return wasmUrl;
              },
            })
            .then(progress.whole(manifest.mujoco_wasm));
        });
    var fileParts = null; // from file://: onnxruntime's loader text and wasm bytes
    var ortP = shared
      .loadScript(url(manifest.ort))
      .then(progress.whole(manifest.ort))
      .then(function () {
        var ort = window.ort;
        // no cross-origin isolation needed, and no slower for this MLP
        ort.env.wasm.numThreads = 1;
        ort.env.logLevel = "error";
        if (fromFile) {
          return shared
            .loadScript(url(manifest.ort_file))
            .then(progress.whole(manifest.ort_file))
            .then(function () {
              var parts = window.Z2R_ORT_FILE;
              fileParts = { mjs: parts.mjs, wasm: base64Bytes(parts.wasm) };
              ort.env.wasm.wasmPaths = {
                mjs: URL.createObjectURL(
                  new Blob([parts.mjs], { type: "text/javascript" })
                ),
              };
              ort.env.wasm.wasmBinary = fileParts.wasm;
              return ort;
            });
        }
        ort.env.wasm.wasmPaths = {
          mjs: new URL(url(manifest.ort_loader), location.href).href,
          wasm: new URL(url(manifest.ort_wasm), location.href).href,
        };
        return ort;
      });
    /* onnxruntime for a worker of the reader's actor (player-actor.js): its script's
     * text and, from file://, its loader's text and its wasm bytes; over http the
     * worker fetches those itself. */
    var workerParts = null;
    function ortForWorker() {
      if (workerParts) return workerParts;
      var script = fromFile
        ? shared.loadScript(url(manifest.ort_script_file)).then(function () {
            var text = window.Z2R_ORT_SCRIPT;
            delete window.Z2R_ORT_SCRIPT;
            return text;
          })
        : fetch(url(manifest.ort)).then(function (r) {
            if (!r.ok) throw new Error("could not load " + manifest.ort.path);
            return r.text();
          });
      workerParts = script.then(
        function (text) {
          if (fromFile)
            return { script: text, mjs: fileParts.mjs, wasm: fileParts.wasm };
          return {
            script: text,
            wasmPaths: {
              mjs: new URL(url(manifest.ort_loader), location.href).href,
              wasm: new URL(url(manifest.ort_wasm), location.href).href,
            },
          };
        },
        function (e) {
          workerParts = null; // a later check tries again
          throw e;
        }
      );
      return workerParts;
    }
    return Promise.all([mujocoP, ortP, envP]).then(function (r) {
      // onnxruntime fetched its loader and wasm itself; the first session compiles
      // them.
      var counted = fromFile;
      return {
        mujoco: r[0],
        ort: r[1],
        env: r[2],
        ortForWorker: ortForWorker,
        countOrtWasm: function () {
          if (!counted)
            progress.add(
              (manifest.ort_loader.bytes || 0) + (manifest.ort_wasm.bytes || 0)
            );
          counted = true;
        },
      };
    });
  }

  /* One policy's data script (player.py: ONNX bytes as base64, the state after reset of
   * its recorded episode, its env step) made into an onnxruntime session. */
  function loadPolicy(ort, base, file) {
    return shared.loadData(base, file).then(function (data) {
      return ort.InferenceSession.create(base64Bytes(data.onnx_base64), {
        executionProviders: ["wasm"],
      }).then(function (session) {
        return { session: session, initial: data.initial, step: data.step };
      });
    });
  }

  live.loadRuntimes = loadRuntimes;
  live.loadPolicy = loadPolicy;
})();
