// viewer.js: the 3D viewers of a `qloss report` page, in plain WebGL 1 (no library).
//
// The page holds its data in <script type="application/json" id="qloss-data">: {"kind", "grids",
// "shapes": [view, ...]} with one view per test shape as tools/report/shape_view.h writes it
// (positions as 16-bit quantised base64, triangles as uint32, labels as uint8: geometry_blob.h),
// except that each reconstruction's "F" is an index into "grids" (report_page.h). For each shape
// this script builds a section with two canvases whose cameras are linked (left: the input by
// default, right: the first reconstruction; a <select> above each picks the input or any
// reconstruction, so two table rows can stand side by side) and one checkbox per layer:
//   mesh      the input mesh, shaded                     (input)
//   vertices  the input's vertices as points             (input)
//   sharp     the input's sharp-edge samples, green where a reconstruction point is within 1 % of
//             the diagonal, red where not: for a reconstruction view its own recall, for the input
//             view the recall of the reconstruction shown on the right
//   points    the reconstructed points, coloured by patch (reconstruction)
//   patches   the AtlasNet patch meshes, one colour per patch (reconstruction)
// Mouse: drag to orbit, right-drag or shift-drag to pan, wheel to zoom, double-click to reset;
// touch: one finger orbits, two pinch and pan.
//
// Self-test (what tests/tools/test_report.cpp reads through `chromium --headless --dump-dom`), when
// the page is opened as report.html#selftest: once everything is built, each section draws every
// layer alone, then toggles each checkbox, switches the right view, and zooms one canvas; after each
// draw it reads the canvas back (readPixels) and records the triangles and points it drew, the
// non-background pixels and a hash of the pixels. The record goes into <pre id="qloss-selftest"> as
// JSON; errors (window.onerror, console.error, set up in the page's head) go into
// <pre id="qloss-errors">.
(function () {
  'use strict';

  var BACKGROUND = [247, 247, 247];
  var LAYERS = [
    {key: 'mesh', label: 'input mesh', on: true},
    {key: 'vertices', label: 'input vertices', on: false},
    {key: 'sharp', label: 'sharp edges: recalled / missed at 1 %', on: true},
    {key: 'points', label: 'reconstructed points', on: false},
    {key: 'patches', label: 'patch meshes', on: true}
  ];
  var INPUT_LAYERS = {mesh: true, vertices: true, sharp: true};
  var RECON_LAYERS = {points: true, patches: true, sharp: true};

  // ---- decoding (geometry_blob.h) ----
  function bytesOf(blob) {
    var s = atob(blob.q), a = new Uint8Array(s.length);
    for (var i = 0; i < s.length; ++i) a[i] = s.charCodeAt(i);
    return a;
  }
  function positions(blob) {
    var b = bytesOf(blob), d = new DataView(b.buffer), p = new Float32Array(3 * blob.n);
    for (var i = 0; i < 3 * blob.n; ++i) {
      var k = i % 3;
      p[i] = blob.lo[k] + d.getUint16(2 * i, true) / 65535 * (blob.hi[k] - blob.lo[k]);
    }
    return p;
  }
  function triangles(blob) {
    var b = bytesOf(blob), d = new DataView(b.buffer), f = new Uint32Array(3 * blob.n);
    for (var i = 0; i < 3 * blob.n; ++i) f[i] = d.getUint32(4 * i, true);
    return f;
  }

  // ---- colours ----
  function patchColour(i) {  // hues a golden angle apart, as distinct as they come for 25 patches
    var h = (i * 137.508) % 360 / 60, c = 0.62, x = c * (1 - Math.abs(h % 2 - 1)), m = 0.3;
    var rgb = h < 1 ? [c, x, 0] : h < 2 ? [x, c, 0] : h < 3 ? [0, c, x] : h < 4 ? [0, x, c] : h < 5 ? [x, 0, c] : [c, 0, x];
    return [rgb[0] + m, rgb[1] + m, rgb[2] + m];
  }
  var INPUT_COLOUR = [176 / 255, 196 / 255, 222 / 255], VERTEX_COLOUR = [0.25, 0.25, 0.3];
  var RECALLED = [40 / 255, 170 / 255, 60 / 255], MISSED = [220 / 255, 40 / 255, 40 / 255];

  // ---- GL ----
  var VERTEX_SHADER =
      'attribute vec3 a_pos; attribute vec3 a_normal; attribute vec3 a_colour;\n' +
      'uniform mat4 u_mvp; uniform mat3 u_rot; uniform float u_size; uniform float u_lit;\n' +
      'varying vec3 v_colour;\n' +
      'void main() {\n' +
      '  gl_Position = u_mvp * vec4(a_pos, 1.0);\n' +
      '  gl_PointSize = u_size;\n' +
      '  float shade = 0.3 + 0.7 * abs(normalize(u_rot * a_normal).z);\n' +
      '  v_colour = mix(a_colour, a_colour * shade, u_lit);\n' +
      '}\n';
  var FRAGMENT_SHADER =
      'precision mediump float; varying vec3 v_colour; uniform float u_round;\n' +
      'void main() {\n' +
      '  if (u_round > 0.5 && length(gl_PointCoord - vec2(0.5)) > 0.5) discard;\n' +
      '  gl_FragColor = vec4(v_colour, 1.0);\n' +
      '}\n';

  function compile(gl, type, text) {
    var s = gl.createShader(type);
    gl.shaderSource(s, text);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error('shader: ' + gl.getShaderInfoLog(s));
    return s;
  }
  function program(gl) {
    var p = gl.createProgram();
    gl.attachShader(p, compile(gl, gl.VERTEX_SHADER, VERTEX_SHADER));
    gl.attachShader(p, compile(gl, gl.FRAGMENT_SHADER, FRAGMENT_SHADER));
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error('program: ' + gl.getProgramInfoLog(p));
    var names = ['a_pos', 'a_normal', 'a_colour', 'u_mvp', 'u_rot', 'u_size', 'u_lit', 'u_round'], loc = {p: p};
    names.forEach(function (n) { loc[n] = n[0] === 'a' ? gl.getAttribLocation(p, n) : gl.getUniformLocation(p, n); });
    return loc;
  }
  function buffer(gl, data) {
    var b = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, b);
    gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
    return b;
  }

  // Triangles F over P, expanded to three vertices each with the face's normal (flat shading) and
  // colourOf(face).
  function meshLayer(gl, P, F, colourOf) {
    var n = F.length / 3, pos = new Float32Array(9 * n), nor = new Float32Array(9 * n), col = new Float32Array(9 * n);
    for (var t = 0; t < n; ++t) {
      var a = 3 * F[3 * t], b = 3 * F[3 * t + 1], c = 3 * F[3 * t + 2];
      var u = [P[b] - P[a], P[b + 1] - P[a + 1], P[b + 2] - P[a + 2]];
      var v = [P[c] - P[a], P[c + 1] - P[a + 1], P[c + 2] - P[a + 2]];
      var normal = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]], colour = colourOf(t);
      for (var k = 0; k < 3; ++k) {
        var src = [a, b, c][k], dst = 9 * t + 3 * k;
        for (var j = 0; j < 3; ++j) {
          pos[dst + j] = P[src + j];
          nor[dst + j] = normal[j];
          col[dst + j] = colour[j];
        }
      }
    }
    return {mode: gl.TRIANGLES, count: 3 * n, pos: buffer(gl, pos), nor: buffer(gl, nor), col: buffer(gl, col), size: 1};
  }
  function pointLayer(gl, P, colourOf, size) {
    var n = P.length / 3, col = new Float32Array(3 * n);
    for (var i = 0; i < n; ++i) col.set(colourOf(i), 3 * i);
    return {mode: gl.POINTS, count: n, pos: buffer(gl, P), nor: null, col: buffer(gl, col), size: size};
  }

  // ---- matrices (column-major, as WebGL takes them) ----
  function multiply(a, b) {
    var r = new Float32Array(16);
    for (var i = 0; i < 4; ++i)
      for (var j = 0; j < 4; ++j) {
        var s = 0;
        for (var k = 0; k < 4; ++k) s += a[k * 4 + j] * b[i * 4 + k];
        r[i * 4 + j] = s;
      }
    return r;
  }
  function perspective(fovy, aspect, near, far) {
    var f = 1 / Math.tan(fovy / 2), r = new Float32Array(16);
    r[0] = f / aspect; r[5] = f; r[10] = (far + near) / (near - far); r[11] = -1; r[14] = 2 * far * near / (near - far);
    return r;
  }
  function rotation(yaw, pitch) {  // pitch about x after yaw about y, as a 4x4
    var cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
    return new Float32Array([cy, sp * sy, -cp * sy, 0, 0, cp, sp, 0, sy, -sp * cy, cp * cy, 0, 0, 0, 0, 1]);
  }

  // ---- the camera two viewers share ----
  function Camera() { this.viewers = []; this.reset(); }
  Camera.prototype.reset = function () { this.yaw = -0.6; this.pitch = 0.45; this.dist = 3.9; this.tx = 0; this.ty = 0; };
  Camera.prototype.changed = function () { this.viewers.forEach(function (v) { v.draw(); }); };

  function Viewer(canvas, camera, state) {
    this.canvas = canvas;
    this.camera = camera;
    this.state = state;  // the section's layers and sources
    this.layers = {};
    this.drawn = {triangles: 0, points: 0};
    var ratio = window.devicePixelRatio || 1;
    canvas.width = Math.round((canvas.clientWidth || 420) * ratio);
    canvas.height = Math.round((canvas.clientHeight || 315) * ratio);
    this.ratio = ratio;
    this.gl = canvas.getContext('webgl', {preserveDrawingBuffer: true, antialias: true});
    if (!this.gl) throw new Error('this browser gives no WebGL context');
    this.loc = program(this.gl);
    camera.viewers.push(this);
    listen(canvas, camera);
  }
  // The layers of `source` ('input' or a reconstruction's index), built once.
  Viewer.prototype.layersOf = function (source, sharpRecon) {
    var key = source + '/' + sharpRecon, view = this.state.view, gl = this.gl;
    if (this.layers[key]) return this.layers[key];
    var input = this.state.decoded, out = {};
    if (source === 'input') {
      out.mesh = meshLayer(gl, input.V, input.F, function () { return INPUT_COLOUR; });
      out.vertices = pointLayer(gl, input.V, function () { return VERTEX_COLOUR; }, 2.5);
    } else {
      var r = this.state.recon(source), patch = r.patch;
      out.points = pointLayer(gl, r.P, function (i) { return patchColour(patch[i]); }, 3.5);
      out.patches = meshLayer(gl, r.P, r.F, function (t) { return patchColour(patch[r.F[3 * t]]); });
    }
    if (view.recons.length > 0) {
      var hit = this.state.recon(sharpRecon).hit;
      out.sharp = pointLayer(gl, input.sharp, function (i) { return hit[i] ? RECALLED : MISSED; }, 4.5);
    }
    return (this.layers[key] = out);
  };
  Viewer.prototype.draw = function () {
    var gl = this.gl, loc = this.loc, cam = this.camera, c = this.canvas, st = this.state;
    var source = st.sources[this.side], sharpRecon = source === 'input' ? st.sources.right : source;
    if (sharpRecon === 'input') sharpRecon = st.sources.left === 'input' ? 0 : st.sources.left;
    var layers = this.layersOf(source, sharpRecon), allowed = source === 'input' ? INPUT_LAYERS : RECON_LAYERS;
    gl.viewport(0, 0, c.width, c.height);
    gl.clearColor(BACKGROUND[0] / 255, BACKGROUND[1] / 255, BACKGROUND[2] / 255, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.useProgram(loc.p);
    var rot = rotation(cam.yaw, cam.pitch), view = rot.slice();
    view[12] = -cam.tx; view[13] = -cam.ty; view[14] = -cam.dist;
    gl.uniformMatrix4fv(loc.u_mvp, false, multiply(perspective(0.52, c.width / c.height, 0.05, 50), view));
    var rot3 = [rot[0], rot[1], rot[2], rot[4], rot[5], rot[6], rot[8], rot[9], rot[10]];
    gl.uniformMatrix3fv(loc.u_rot, false, new Float32Array(rot3));
    this.drawn = {triangles: 0, points: 0};
    for (var i = 0; i < LAYERS.length; ++i) {
      var key = LAYERS[i].key, layer = layers[key];
      if (!layer || !allowed[key] || !st.on[key]) continue;
      gl.bindBuffer(gl.ARRAY_BUFFER, layer.pos);
      gl.enableVertexAttribArray(loc.a_pos);
      gl.vertexAttribPointer(loc.a_pos, 3, gl.FLOAT, false, 0, 0);
      if (layer.nor) {
        gl.bindBuffer(gl.ARRAY_BUFFER, layer.nor);
        gl.enableVertexAttribArray(loc.a_normal);
        gl.vertexAttribPointer(loc.a_normal, 3, gl.FLOAT, false, 0, 0);
      } else {
        gl.disableVertexAttribArray(loc.a_normal);
        gl.vertexAttrib3f(loc.a_normal, 0, 0, 1);
      }
      gl.bindBuffer(gl.ARRAY_BUFFER, layer.col);
      gl.enableVertexAttribArray(loc.a_colour);
      gl.vertexAttribPointer(loc.a_colour, 3, gl.FLOAT, false, 0, 0);
      var points = layer.mode === gl.POINTS;
      gl.uniform1f(loc.u_size, layer.size * this.ratio);
      gl.uniform1f(loc.u_lit, points ? 0 : 1);
      gl.uniform1f(loc.u_round, points ? 1 : 0);
      gl.drawArrays(layer.mode, 0, layer.count);
      if (points) this.drawn.points += layer.count; else this.drawn.triangles += layer.count / 3;
    }
  };
  // What the canvas shows: its non-background pixels and a hash of all its pixels.
  Viewer.prototype.readBack = function () {
    var gl = this.gl, w = this.canvas.width, h = this.canvas.height, px = new Uint8Array(4 * w * h);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    var lit = 0, hash = 2166136261;
    for (var i = 0; i < px.length; i += 4) {
      if (Math.abs(px[i] - BACKGROUND[0]) + Math.abs(px[i + 1] - BACKGROUND[1]) + Math.abs(px[i + 2] - BACKGROUND[2]) > 12) ++lit;
      hash = Math.imul(hash ^ (px[i] | px[i + 1] << 8 | px[i + 2] << 16), 16777619) >>> 0;
    }
    return {triangles: this.drawn.triangles, points: this.drawn.points, pixels: lit, hash: hash};
  };

  // ---- mouse and touch: pointer events, one camera for both canvases ----
  function listen(canvas, cam) {
    var pointers = {}, pan = false;
    function list() { return Object.keys(pointers).map(function (k) { return pointers[k]; }); }
    function spread(ps) { return Math.hypot(ps[0].x - ps[1].x, ps[0].y - ps[1].y); }
    canvas.addEventListener('pointerdown', function (e) {
      canvas.setPointerCapture(e.pointerId);
      pointers[e.pointerId] = {x: e.clientX, y: e.clientY};
      pan = e.button !== 0 || e.shiftKey;
    });
    canvas.addEventListener('pointermove', function (e) {
      var p = pointers[e.pointerId];
      if (!p) return;
      var before = list(), two = before.length === 2, s0 = two ? spread(before) : 0;
      var cx0 = two ? (before[0].x + before[1].x) / 2 : p.x, cy0 = two ? (before[0].y + before[1].y) / 2 : p.y;
      p.x = e.clientX; p.y = e.clientY;
      var after = list(), cx = two ? (after[0].x + after[1].x) / 2 : p.x, cy = two ? (after[0].y + after[1].y) / 2 : p.y;
      var dx = cx - cx0, dy = cy - cy0, unit = cam.dist * 0.55 / (canvas.clientHeight || 300);
      if (two) {
        if (s0 > 0) cam.dist *= s0 / Math.max(1, spread(after));
        cam.tx -= dx * unit; cam.ty += dy * unit;
      } else if (pan) {
        cam.tx -= dx * unit; cam.ty += dy * unit;
      } else {
        cam.yaw += dx * 0.01;
        cam.pitch = Math.max(-1.55, Math.min(1.55, cam.pitch + dy * 0.01));
      }
      cam.changed();
    });
    function up(e) { delete pointers[e.pointerId]; }
    canvas.addEventListener('pointerup', up);
    canvas.addEventListener('pointercancel', up);
    canvas.addEventListener('wheel', function (e) {
      e.preventDefault();
      cam.dist = Math.max(0.3, Math.min(30, cam.dist * Math.exp(e.deltaY * 0.0015)));
      cam.changed();
    }, {passive: false});
    canvas.addEventListener('dblclick', function () { cam.reset(); cam.changed(); });
    canvas.addEventListener('contextmenu', function (e) { e.preventDefault(); });
  }

  // ---- a section per shape ----
  function element(tag, cls, text) {
    var e = document.createElement(tag);
    if (cls) e.className = cls;
    if (text !== undefined) e.textContent = text;  // names are text, never markup
    return e;
  }
  function sourceName(view, s) { return s === 'input' ? 'input: ' + view.name : view.recons[s].label; }

  function Section(view, grids, parent) {
    var self = this, recons = [];
    this.view = view;
    this.on = {};
    LAYERS.forEach(function (l) { self.on[l.key] = l.on; });
    this.sources = {left: 'input', right: view.recons.length ? 0 : 'input'};
    this.decoded = {V: positions(view.input.V), F: triangles(view.input.F), sharp: positions(view.input.sharp)};
    this.recon = function (i) {
      if (!recons[i]) {
        var r = view.recons[i];
        recons[i] = {P: positions(r.P), F: triangles(grids[r.F]), patch: bytesOf(r.patch), hit: bytesOf(r.hit)};
      }
      return recons[i];
    };
    var box = element('section', 'shape');
    box.appendChild(element('h3', '', view.name));
    if (view.caption) box.appendChild(element('p', 'caption', view.caption));
    var controls = element('div', 'controls');
    this.boxes = {};
    LAYERS.forEach(function (l) {
      var label = element('label', 'toggle ' + l.key), input = element('input');
      input.type = 'checkbox';
      input.checked = l.on;
      input.addEventListener('change', function () { self.on[l.key] = input.checked; self.camera.changed(); });
      label.appendChild(input);
      label.appendChild(document.createTextNode(' ' + l.label));
      controls.appendChild(label);
      self.boxes[l.key] = input;
    });
    var reset = element('button', 'reset', 'reset view');
    reset.addEventListener('click', function () { self.camera.reset(); self.camera.changed(); });
    controls.appendChild(reset);
    box.appendChild(controls);
    var pair = element('div', 'pair');
    this.camera = new Camera();
    this.viewers = {};
    this.selects = {};
    ['left', 'right'].forEach(function (side) {
      var fig = element('figure'), select = element('select', 'source');
      ['input'].concat(view.recons.map(function (r, i) { return i; })).forEach(function (s) {
        var o = element('option', '', sourceName(view, s));
        o.value = String(s);
        select.appendChild(o);
      });
      select.value = String(self.sources[side]);
      select.addEventListener('change', function () {
        self.sources[side] = select.value === 'input' ? 'input' : Number(select.value);
        self.camera.changed();
      });
      fig.appendChild(select);
      var canvas = element('canvas');
      fig.appendChild(canvas);
      pair.appendChild(fig);
      self.selects[side] = select;
      self.viewers[side] = {canvas: canvas};
    });
    box.appendChild(pair);
    parent.appendChild(box);
    ['left', 'right'].forEach(function (side) {  // after layout, so the canvases have their size
      var v = new Viewer(self.viewers[side].canvas, self.camera, self);
      v.side = side;
      self.viewers[side] = v;
    });
    this.camera.changed();
  }
  Section.prototype.read = function () {
    return {left: this.viewers.left.readBack(), right: this.viewers.right.readBack()};
  };
  // Every layer alone, each checkbox clicked (and clicked back), the right view switched, a zoom.
  Section.prototype.selfTest = function () {
    var self = this, out = {name: this.view.name, solo: {}, toggled: {}};
    var saved = {};
    LAYERS.forEach(function (l) { saved[l.key] = self.on[l.key]; });
    LAYERS.forEach(function (l) {
      LAYERS.forEach(function (m) { self.on[m.key] = m.key === l.key; });
      self.camera.changed();
      out.solo[l.key] = self.read();
    });
    LAYERS.forEach(function (l) { self.on[l.key] = saved[l.key]; });
    this.camera.changed();
    out.initial = this.read();
    LAYERS.forEach(function (l) {
      self.boxes[l.key].click();
      out.toggled[l.key] = self.read();
      self.boxes[l.key].click();
    });
    if (this.view.recons.length > 1) {
      var select = this.selects.right;
      select.value = '1';
      select.dispatchEvent(new Event('change'));
      out.switched = this.read();
      select.value = '0';
      select.dispatchEvent(new Event('change'));
    }
    this.viewers.left.canvas.dispatchEvent(new WheelEvent('wheel', {deltaY: 300, cancelable: true}));
    out.zoomed = this.read();
    this.camera.reset();
    this.camera.changed();
    out.restored = this.read();
    return out;
  };

  function main() {
    var data = JSON.parse(document.getElementById('qloss-data').textContent);
    var parent = document.getElementById('viewers'), sections = [];
    data.shapes.forEach(function (view) { sections.push(new Section(view, data.grids, parent)); });
    if (location.hash !== '#selftest') return;  // a person's visit draws once, without the checks
    var report = {shapes: sections.map(function (s) { return s.selfTest(); }), curve_points: {}};
    ['train', 'test'].forEach(function (c) {
      report.curve_points[c] = document.querySelectorAll('svg circle.point.' + c).length;
    });
    document.getElementById('qloss-selftest').textContent = JSON.stringify(report);
  }

  try {
    main();
  } catch (e) {
    window.qlossError(e && e.stack ? e.stack : String(e));
  }
})();
