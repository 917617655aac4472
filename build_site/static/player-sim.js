/* Live play's env: the chapter robot's env (common/envs/<robot>/env.py), in the page.
 *
 * Loaded only when the reader presses Live (player.js injects it as a classic script,
 * so it also loads from file://). Everything the loop needs comes from the env data the
 * builder ships (build_site/player.py): the env spec (the observation blocks by name,
 * the action scale, the fall rule, the unstable warnings, the shove, the body changes),
 * the ranges of the robot's sliders, and the robot's live rules (common/envs/__init__.py
 * `Live`: how an action, a reset, an ending, the per-step trace and each readout are
 * computed, each a named rule below, in a table whose names build_site/player.py
 * `LIVE_RULES` lists for the build to check). Nothing
 * is restated here except the formulas the envs compute, each named after the spec's
 * block or the rule it implements.
 *
 * Registers window.Z2RLive.LiveSim. A LiveSim holds MuJoCo's model and data (MuJoCo's
 * own wasm build, @mujoco/mujoco) and one policy at a time (an onnxruntime-web session
 * and the recorded state after reset of the episode it was recorded on), so a reader
 * can switch between training snapshots, or to another chapter's actor, without
 * recompiling the MJCF. */
(function () {
  "use strict";
  var live = (window.Z2RLive = window.Z2RLive || {});
  if (live.LiveSim) return;

  // xfrc_applied holds (force x, y, z, torque x, y, z) per body
  var AXES = { x: 0, y: 1, z: 2 };

  /* The documented JS reset RNG for seeds other than a recorded one (not numpy's). */
  function mulberry32(seed) {
    var state = seed >>> 0;
    return function () {
      state = (state + 0x6d2b79f5) >>> 0;
      var t = Math.imul(state ^ (state >>> 15), 1 | state);
      t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t;
      return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
    };
  }

  /* Each observation block by its name in the env spec, as env.py builds it: fill `out`
   * from `offset` and return how many entries were written (checked against the spec).
   */
  var OBS_BLOCKS = {
    joint_angle: function (sim, qpos, qvel, out, offset) {
      var adr = sim.qposAdr;
      for (var j = 0; j < adr.length; j++) out[offset + j] = qpos[adr[j]];
      return adr.length;
    },
    joint_velocity: function (sim, qpos, qvel, out, offset) {
      var adr = sim.dofAdr;
      for (var j = 0; j < adr.length; j++) out[offset + j] = qvel[adr[j]];
      return adr.length;
    },
    torso_height: function (sim, qpos, qvel, out, offset) {
      out[offset] = qpos[sim.rootQpos + 2];
      return 1;
    },
    torso_up: function (sim, qpos, qvel, out, offset) {
      // R(quat) @ [0, 0, 1] for the root quaternion (w, x, y, z), in env.py's operation
      // order
      var r = sim.rootQpos,
        w = qpos[r + 3],
        x = qpos[r + 4],
        y = qpos[r + 5],
        z = qpos[r + 6];
      out[offset] = 2.0 * (x * z + w * y);
      out[offset + 1] = 2.0 * (y * z - w * x);
      out[offset + 2] = 1.0 - 2.0 * (x * x + y * y);
      return 3;
    },
    torso_velocity: function (sim, qpos, qvel, out, offset) {
      for (var j = 0; j < 3; j++) out[offset + j] = qvel[sim.rootDof + j];
      return 3;
    },
    // PendulumEnv.observe: cos, sin of the (unwrapped) hinge angle, its velocity
    angle_cos: function (sim, qpos, qvel, out, offset) {
      out[offset] = Math.cos(qpos[sim.qposAdr[0]]);
      return 1;
    },
    angle_sin: function (sim, qpos, qvel, out, offset) {
      out[offset] = Math.sin(qpos[sim.qposAdr[0]]);
      return 1;
    },
    angular_velocity: function (sim, qpos, qvel, out, offset) {
      out[offset] = qvel[sim.dofAdr[0]];
      return 1;
    },
  };

  /* A body parameter a slider sets (player.py SLIDERS, shipped in the env data as
   * `sliders`): a number inside its slider's range, or a RangeError naming both, so a
   * value from outside the page's controls (a script) never reaches the model. */
  function checkSlider(sim, name, what, value) {
    var range = sim.sliders[name];
    if (!range)
      throw new Error("the robot's live controls have no " + name + " slider");
    if (typeof value !== "number" || !(value >= range.min && value <= range.max))
      throw new RangeError(
        what + " must be " + range.min + " to " + range.max + ", got " + value
      );
  }

  /* QuadrupedEnv's servo_delay: MuJoCo's actuator delay, in seconds, for a latency of
   * `steps` control steps, half a physics step short of whole control periods (so the
   * zero-order hold picks the target of exactly `steps` control steps before), in
   * env.py's operation order so the bits are Python's. */
  function servoDelay(spec, steps) {
    var halfStep = spec.control_period / spec.substeps / 2;
    return steps ? steps * spec.control_period - halfStep : 0;
  }

  function clip(spec, a) {
    return Math.min(spec.action_high, Math.max(spec.action_low, a));
  }

  /* Live.action: what ctrl holds after reset, and how an action becomes ctrl. */
  var ACTIONS = {
    // QuadrupedEnv: position servos, targets around the default pose
    servo_targets: {
      atReset: function (sim, ctrl) {
        for (var i = 0; i < sim.ctrlIdx.length; i++)
          ctrl[sim.ctrlIdx[i]] = sim.spec.default_pose[i];
      },
      apply: function (sim, ctrl, action) {
        var spec = sim.spec;
        for (var i = 0; i < sim.ctrlIdx.length; i++)
          ctrl[sim.ctrlIdx[i]] =
            spec.default_pose[i] + spec.action_scale * clip(spec, action[i]);
      },
    },
    // PendulumEnv: the motor's ctrl is the clipped action (mj_resetData zeroes it)
    torque: {
      atReset: function () {},
      apply: function (sim, ctrl, action) {
        for (var i = 0; i < sim.ctrlIdx.length; i++)
          ctrl[sim.ctrlIdx[i]] = clip(sim.spec, action[i]);
      },
    },
  };

  /* Live.reset: the start of a seed other than the recorded one, after mj_resetData,
   * drawn from `random` (mulberry32, documented in docs/player.md; not numpy). */
  var RESETS = {
    // QuadrupedEnv.reset: the crouch at the reset height, each joint jittered
    crouch_jitter: function (sim, qpos, qvel, random) {
      var spec = sim.spec,
        jitter = spec.reset.joint_jitter;
      qpos[sim.rootQpos + 2] = spec.reset.height;
      for (var i = 0; i < sim.qposAdr.length; i++) {
        qpos[sim.qposAdr[i]] = spec.default_pose[i] + (2 * random() - 1) * jitter;
      }
    },
    // PendulumEnv.reset: the angle uniform on the circle, then the speed uniform in
    // +-max_speed, in that order
    angle_draw: function (sim, qpos, qvel, random) {
      qpos[sim.qposAdr[0]] = Math.PI * (2 * random() - 1);
      qvel[sim.dofAdr[0]] = sim.spec.reset.max_speed * (2 * random() - 1);
    },
  };

  /* Live.ending: whether the episode ends (terminated) after this step. */
  var ENDINGS = {
    // QuadrupedEnv: unstable physics, or the torso below the fall height or tipped
    fall: function (sim, unstable) {
      var layout = sim.layout,
        fall = sim.spec.fall;
      return (
        unstable ||
        sim.obs[layout.torso_height.start] < fall.min_height ||
        sim.obs[layout.torso_up.start + 2] < fall.min_upright
      );
    },
    // PendulumEnv: only episode_steps ends it (its Outcome does not terminate)
    truncation: function () {
      return false;
    },
  };

  /* Live.trace: the rollout trace of the same name (common/formats/rollout.py), for
   * the current state. */
  var TRACES = {
    torso_x: function (sim) {
      return sim.data.qpos[sim.rootQpos];
    },
    // PendulumEnv.angle: the hinge angle wrapped into [-pi, pi)
    angle: function (sim) {
      var q = sim.data.qpos[sim.qposAdr[0]],
        turn = 2 * Math.PI;
      return ((((q + Math.PI) % turn) + turn) % turn) - Math.PI;
    },
  };

  /* Live.readouts: what the player reads out of the live episode, by the name
   * build_site/player.py bakes the same from a recording under: `value` of the
   * current state, and for a readout that adds up over the episode, `reset` (after
   * the reset) and `step` (after each control step). */
  var READOUTS = {
    // the root body's travel along x since reset
    distance: {
      reset: function (sim) {
        sim.x0 = sim.data.qpos[sim.rootQpos];
      },
      value: function (sim) {
        return sim.data.qpos[sim.rootQpos] - sim.x0;
      },
    },
    // the root body's forward velocity, as the observation has it
    speed: {
      value: function (sim) {
        return sim.obs[sim.layout.torso_velocity.start];
      },
    },
    angle: { value: TRACES.angle },
    // PendulumEnv's info["upright"] after each step (the wrapped angle within the
    // spec's upright_within), counted as its evaluation counts upright_time
    upright_time: {
      reset: function (sim) {
        sim.uprightSteps = 0;
      },
      step: function (sim) {
        if (Math.abs(TRACES.angle(sim)) <= sim.spec.upright_within) sim.uprightSteps++;
      },
      value: function (sim) {
        return sim.uprightSteps * sim.spec.control_period;
      },
    },
  };

  function rule(table, kind, name) {
    var found = table[name];
    if (!found)
      throw new Error(
        "the robot's live " + kind + " rule " + name + " is unknown to the live player"
      );
    return found;
  }

  /* runtimes: {mujoco, ort, env: {spec, mjcf, live}} from player-runtimes.js;
   * bodyNames: the bodies the viewer draws, in its order. Call usePolicy before
   * stepping. The root joint, the touch sensors, the torso, the unstable warnings, the
   * shove and the body changes are looked up where the spec names them (the
   * quadruped's); a robot without them (the pendulum) has no contacts, mass, shove,
   * friction, strength or latency. */
  function LiveSim(runtimes, bodyNames) {
    var mj = runtimes.mujoco,
      spec = runtimes.env.spec,
      live = runtimes.env.live;
    this.mj = mj;
    this.ort = runtimes.ort;
    this.spec = spec;
    this.controls = live.controls;
    this.rules = {
      action: rule(ACTIONS, "action", live.action),
      reset: rule(RESETS, "reset", live.reset),
      ending: rule(ENDINGS, "ending", live.ending),
      trace: rule(TRACES, "trace", live.trace),
    };
    this.traceName = live.trace;
    this.readouts = live.readouts.map(function (name) {
      return { name: name, rule: rule(READOUTS, "readout", name) };
    });
    // the MJCF through the Emscripten FS, under its own file name, as Python loads it
    // from disk (an error then names the file)
    var path = "/" + spec.mjcf;
    mj.FS.writeFile(path, runtimes.env.mjcf);
    var model = (this.model = mj.MjModel.from_xml_path(path));
    this.data = new mj.MjData(model);
    function idOf(kind, name) {
      var i = mj.mj_name2id(model, mj.mjtObj[kind].value, name);
      if (i < 0)
        throw new Error(
          "the MJCF has no " + kind.slice(6).toLowerCase() + " named " + name
        );
      return i;
    }
    var jointQposAdr = Array.from(model.jnt_qposadr),
      jointDofAdr = Array.from(model.jnt_dofadr);
    var sensorAdr = Array.from(model.sensor_adr);
    this.qposAdr = spec.joint_names.map(function (n) {
      return jointQposAdr[idOf("mjOBJ_JOINT", n)];
    });
    this.dofAdr = spec.joint_names.map(function (n) {
      return jointDofAdr[idOf("mjOBJ_JOINT", n)];
    });
    this.ctrlIdx = spec.actuator_names.map(function (n) {
      return idOf("mjOBJ_ACTUATOR", n);
    });
    if (spec.root_joint) {
      var root = idOf("mjOBJ_JOINT", spec.root_joint);
      this.rootQpos = jointQposAdr[root];
      this.rootDof = jointDofAdr[root];
    }
    this.touchAdr = (spec.foot_touch_sensors || []).map(function (n) {
      return sensorAdr[idOf("mjOBJ_SENSOR", n)];
    });
    this.bodyIds = bodyNames.map(function (n) {
      return idOf("mjOBJ_BODY", n);
    });
    if (spec.torso_body) {
      this.torsoId = idOf("mjOBJ_BODY", spec.torso_body);
      this.nominalMass = model.body_mass[this.torsoId];
      this.nominalInertia = Array.from(
        model.body_inertia.subarray(3 * this.torsoId, 3 * this.torsoId + 3)
      );
    }
    // what the body changes act on (env_spec()["body_changes"]): the floor geom by its
    // name, the servos' nominal stiffness (the first servo's, as QuadrupedEnv reads it)
    var changes = spec.body_changes;
    if (changes) {
      this.floorGeom = idOf("mjOBJ_GEOM", changes.floor_geom);
      this.nominalKp = model.actuator_gainprm[mj.mjNGAIN * this.ctrlIdx[0]];
      this.maxLatency = changes.max_latency_steps;
    }
    this.sliders = runtimes.env.sliders || {};
    this.unstableWarnings = (spec.unstable ? spec.unstable.warnings : []).map(
      function (w) {
        return mj.mjtWarning[w].value;
      }
    );
    this.shoveRule = spec.shove
      ? {
          force: spec.shove.force_n,
          steps: spec.shove.control_steps,
          index: 6 * idOf("mjOBJ_BODY", spec.shove.body) + AXES[spec.shove.axis],
        }
      : null;
    if (this.shoveRule && !(this.shoveRule.index >= 0)) {
      throw new Error(
        "the env spec's shove axis must be x, y or z, got " + spec.shove.axis
      );
    }
    this.layout = {};
    var self = this;
    spec.observation.forEach(function (b) {
      self.layout[b.name] = b;
    });
    this.blocks = spec.observation.map(function (b) {
      var fill = OBS_BLOCKS[b.name];
      if (!fill)
        throw new Error(
          "the env spec's observation block " +
            b.name +
            " is unknown to the live player"
        );
      return { fill: fill, start: b.start, stop: b.stop };
    });
    this.obs = new Float64Array(spec.obs_dim);
    this.massScale = 1;
    this.policy = null;
  }

  /* policy: {session, initial: {seed, qpos, qvel}, step} (player-runtimes.js
   * loadPolicy). */
  LiveSim.prototype.usePolicy = function (policy) {
    this.policy = policy;
    this.inputName = policy.session.inputNames[0];
    this.outputName = policy.session.outputNames[0];
    this.reset(policy.initial.seed);
  };

  LiveSim.prototype.observe = function () {
    var qpos = this.data.qpos,
      qvel = this.data.qvel;
    for (var i = 0; i < this.blocks.length; i++) {
      var b = this.blocks[i],
        n = b.fill(this, qpos, qvel, this.obs, b.start);
      if (n !== b.stop - b.start) {
        throw new Error(
          "observation block " +
            i +
            " has " +
            n +
            " entries, the spec says " +
            (b.stop - b.start)
        );
      }
    }
  };

  /* Python's reset: mj_resetData, the start (the robot's reset rule), ctrl as its
   * action rule has it after reset, mj_forward. The policy's recorded seed starts from
   * its rollout's recorded state (Python's numpy draw, exactly); any other seed draws
   * from mulberry32. */
  LiveSim.prototype.reset = function (seed) {
    var mj = this.mj,
      model = this.model,
      data = this.data;
    var initial = this.policy.initial;
    mj.mj_resetData(model, data);
    if (seed === initial.seed) {
      data.qpos.set(initial.qpos);
      data.qvel.set(initial.qvel);
    } else {
      this.rules.reset(this, data.qpos, data.qvel, mulberry32(seed));
    }
    this.rules.action.atReset(this, data.ctrl);
    this.initCtrlHistory();
    mj.mj_forward(model, data);
    this.seed = seed;
    this.t = 0;
    this.done = false;
    this.fellAt = null;
    this.shoveLeft = 0;
    this.contacts = [];
    this.observe();
    this.readouts.forEach(function (r) {
      if (r.rule.reset) r.rule.reset(this);
    }, this);
  };

  /* QuadrupedEnv.reset: each servo that keeps past targets (the MJCF's nsample) has
   * all of them set to its target after reset, as if held since long before, so a
   * latent servo acts on the crouch for its first steps, not on mj_resetData's zeros.
   * The values array holds exactly nsample entries: the wasm binding takes a shorter
   * one without an error. */
  LiveSim.prototype.initCtrlHistory = function () {
    var model = this.model,
      history = model.actuator_history,
      ctrl = this.data.ctrl;
    for (var k = 0; k < this.ctrlIdx.length; k++) {
      var i = this.ctrlIdx[k],
        samples = history[2 * i];
      if (samples) {
        var targets = new Float64Array(samples).fill(ctrl[i]);
        // times null: keep the buffer's own timestamps, as Python passes None
        this.mj.mj_initCtrlHistory(model, this.data, i, null, targets);
      }
    }
  };

  /* The actor on float32 observations (one row or a batch), as walk.py feeds it. */
  LiveSim.prototype.act = function (obs64) {
    var rows = obs64.length / this.spec.obs_dim,
      feeds = {},
      out = this.outputName;
    feeds[this.inputName] = new this.ort.Tensor("float32", new Float32Array(obs64), [
      rows,
      this.spec.obs_dim,
    ]);
    return this.policy.session.run(feeds).then(function (r) {
      return r[out].data;
    });
  };

  // -- the body: each setter writes MuJoCo's own model fields as QuadrupedEnv's setter
  //    of the same meaning does, and the change holds until the next (reset keeps it)

  LiveSim.prototype.setMassScale = function (scale) {
    // as QuadrupedEnv.set_torso_mass_scale
    if (this.torsoId === undefined)
      throw new Error("the env spec names no torso_body whose mass could change");
    checkSlider(this, "mass", "torso mass scale", scale);
    var model = this.model,
      b = this.torsoId,
      inertia = model.body_inertia;
    model.body_mass[b] = this.nominalMass * scale;
    for (var k = 0; k < 3; k++) inertia[3 * b + k] = this.nominalInertia[k] * scale;
    // the masses' derived constants (subtree masses, inverse weights), keeping the
    // state: mj_setConst leaves qpos0 in qpos
    var data = this.data,
      qpos = Float64Array.from(data.qpos);
    this.mj.mj_setConst(model, data);
    data.qpos.set(qpos);
    this.mj.mj_forward(model, data);
    this.massScale = scale;
  };

  /* Throws unless the env spec has body_changes (the pendulum's has none). */
  LiveSim.prototype.requireBodyChanges = function () {
    if (this.floorGeom === undefined)
      throw new Error("the env spec has no body_changes (floor, servos, latency)");
  };

  /* As QuadrupedEnv.set_floor_friction: the floor's sliding coefficient (slide, the
   * first of slide, spin, roll). The floor has contact priority in the MJCF, so its
   * value alone rules each foot's contact. */
  LiveSim.prototype.setFloorFriction = function (mu) {
    this.requireBodyChanges();
    checkSlider(this, "friction", "floor friction", mu);
    this.model.geom_friction[3 * this.floorGeom] = mu;
  };

  /* As QuadrupedEnv.set_motor_strength: every servo's stiffness kp scaled. A position
   * servo's force is kp * (target - q) - kv * qdot, with kp in gainprm[0] and -kp in
   * biasprm[1]: both move, or the servo pulls towards another target than it is sent. */
  LiveSim.prototype.setMotorStrength = function (scale) {
    this.requireBodyChanges();
    checkSlider(this, "strength", "motor strength", scale);
    var kp = scale * this.nominalKp,
      gain = this.model.actuator_gainprm,
      bias = this.model.actuator_biasprm;
    for (var k = 0; k < this.ctrlIdx.length; k++) {
      gain[this.mj.mjNGAIN * this.ctrlIdx[k]] = kp;
      bias[this.mj.mjNBIAS * this.ctrlIdx[k] + 1] = -kp;
    }
  };

  /* As QuadrupedEnv.set_action_latency: every servo acts on the target sent `steps`
   * control steps ago, by MuJoCo's own actuator delay; the past targets are in mjData's
   * history, which reset fills with the crouch (initCtrlHistory). A whole number from 0
   * to the spec's max_latency_steps, the history the MJCF keeps. */
  LiveSim.prototype.setLatency = function (steps) {
    this.requireBodyChanges();
    checkSlider(this, "latency", "latency in control steps", steps);
    if (!Number.isInteger(steps) || steps > this.maxLatency)
      throw new RangeError(
        "latency must be a whole number of control steps, 0 to " +
          this.maxLatency +
          " (the servos' history), got " +
          steps
      );
    var delay = servoDelay(this.spec, steps),
      field = this.model.actuator_delay;
    for (var k = 0; k < this.ctrlIdx.length; k++) field[this.ctrlIdx[k]] = delay;
  };

  /* The env spec's shove (env_spec()["shove"]): its force on its body along its axis,
   * for its number of control steps, in `direction` (+1 or -1). */
  LiveSim.prototype.shove = function (direction) {
    if (!this.shoveRule) {
      throw new Error(
        "the robot's env spec has no shove (env_spec()[\"shove\"]: its body, axis, " +
          "force_n and control_steps)"
      );
    }
    this.shoveLeft = this.shoveRule.steps;
    this.shoveDir = direction;
  };

  /* One control step, as the env's step: the action rule, the shove if any, substeps,
   * the ending rule, contacts. */
  LiveSim.prototype.step = function () {
    var self = this;
    if (this.done)
      return Promise.reject(new Error("the live episode has ended: reset first"));
    return this.act(this.obs).then(function (a) {
      return self.applyAndStep(a);
    });
  };
  LiveSim.prototype.applyAndStep = function (action) {
    var mj = this.mj,
      model = this.model,
      data = this.data,
      spec = this.spec;
    var i;
    this.rules.action.apply(this, data.ctrl, action);
    if (this.shoveRule) {
      data.xfrc_applied[this.shoveRule.index] =
        this.shoveLeft > 0 ? this.shoveDir * this.shoveRule.force : 0;
      if (this.shoveLeft > 0) this.shoveLeft--;
    }
    for (var k = 0; k < spec.substeps; k++) mj.mj_step(model, data);
    this.t++;
    var qpos = data.qpos,
      qvel = data.qvel,
      finite = true;
    for (i = 0; i < qpos.length; i++) if (!isFinite(qpos[i])) finite = false;
    for (i = 0; i < qvel.length; i++) if (!isFinite(qvel[i])) finite = false;
    var unstable = !finite;
    this.unstableWarnings.forEach(function (code) {
      var warning = data.warning.get(code);
      if (warning.number > 0) unstable = true;
      warning.delete();
    });
    // else keep the last finite observation, as Python does
    if (!unstable) this.observe();
    var fell = this.rules.ending(this, unstable);
    var sensordata = data.sensordata;
    this.contacts.push(
      this.touchAdr.map(function (adr) {
        return sensordata[adr] > 0;
      })
    );
    if (fell) this.fellAt = this.t;
    this.done = fell || this.t >= spec.episode_steps;
    this.readouts.forEach(function (r) {
      if (r.rule.step) r.rule.step(this);
    }, this);
    return { step: this.t, fell: fell, done: this.done, trace: this.rules.trace(this) };
  };

  /* Body poses for the live qpos, from MuJoCo's own kinematics: x, z, pitch per body.
   */
  LiveSim.prototype.poses = function () {
    this.mj.mj_kinematics(this.model, this.data);
    var xpos = this.data.xpos,
      xmat = this.data.xmat,
      out = new Float64Array(3 * this.bodyIds.length);
    for (var k = 0; k < this.bodyIds.length; k++) {
      var b = this.bodyIds[k];
      out[3 * k] = xpos[3 * b];
      out[3 * k + 1] = xpos[3 * b + 2];
      out[3 * k + 2] = Math.atan2(xmat[9 * b + 6], xmat[9 * b]);
    }
    return out;
  };
  /* What the player draws and reads out: the poses, the step, the trace under its
   * own name (Live.trace: `angle` for the pendulum), and each of the robot's readouts
   * under its name (Live.readouts: distance and speed, or angle and upright_time). */
  LiveSim.prototype.frame = function () {
    var f = { step: this.t, poses: this.poses(), contacts: this.contacts };
    f[this.traceName] = this.rules.trace(this);
    this.readouts.forEach(function (r) {
      f[r.name] = r.rule.value(this);
    }, this);
    return f;
  };

  /* Benchmarks and parity tests: n control steps as fast as possible, optionally
   * drawing each; resolves to the trace after each step. */
  LiveSim.prototype.run = function (n, onStep) {
    var self = this,
      xs = [];
    function loop(i) {
      if (i >= n || self.done) return Promise.resolve(xs);
      return self.step().then(function (info) {
        xs.push(info.trace);
        if (onStep) onStep(info);
        return loop(i + 1);
      });
    }
    return loop(0);
  };

  /* Frees MuJoCo's model and data (a sim made for one check of a reader's actor). */
  LiveSim.prototype.free = function () {
    this.data.delete();
    this.model.delete();
  };

  live.LiveSim = LiveSim;
})();
