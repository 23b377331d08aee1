// vc10's WebGL 1 page: draws one frame of a vc10 scene the way the course's framework does
// (EXERCISE.md): gl-matrix 2.8.1 for the matrices (its globals, loaded before this file), the
// mesh arrays vc10 built, the course's texture set-up and draw order. The inputs are fetched as
// binary bodies from vc10's loopback server (the page's own origin), and the pixels posted back.
"use strict";

async function vc10Fetch(name) {
  const r = await fetch("data/" + name);
  if (!r.ok) throw new Error("vc10: no " + name);
  return r.arrayBuffer();
}

function vc10Compile(gl, type, source, label) {
  const s = gl.createShader(type);
  gl.shaderSource(s, source);
  gl.compileShader(s);
  if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(label + ": " + gl.getShaderInfoLog(s));
  return s;
}

function vc10Program(gl, vs, fs, label) {
  const p = gl.createProgram();
  gl.attachShader(p, vc10Compile(gl, gl.VERTEX_SHADER, vs, label + " (vertex)"));
  gl.attachShader(p, vc10Compile(gl, gl.FRAGMENT_SHADER, fs, label + " (fragment)"));
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(label + ": " + gl.getProgramInfoLog(p));
  return p;
}

function vc10Texture2D(gl, rgba, w, h) {
  const tex = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, tex);
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, w, h, 0, gl.RGBA, gl.UNSIGNED_BYTE, rgba);
  // the course: mipmaps generated, then MIN_FILTER set to LINEAR (they go unused)
  if ((w & (w - 1)) === 0 && (h & (h - 1)) === 0) gl.generateMipmap(gl.TEXTURE_2D);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
  return tex;
}

function vc10Cube(gl, faces, n) {
  const tex = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_CUBE_MAP, tex);
  for (let i = 0; i < 6; i++) {
    gl.texImage2D(gl.TEXTURE_CUBE_MAP_POSITIVE_X + i, 0, gl.RGBA, n, n, 0, gl.RGBA, gl.UNSIGNED_BYTE, faces[i]);
  }
  gl.generateMipmap(gl.TEXTURE_CUBE_MAP);
  gl.texParameteri(gl.TEXTURE_CUBE_MAP, gl.TEXTURE_MIN_FILTER, gl.LINEAR_MIPMAP_LINEAR);
  gl.texParameteri(gl.TEXTURE_CUBE_MAP, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
  return tex;
}

// spec: {width, height, antialias, t, camera: {fovy_deg, near, far, translation, tilt, yaw, spin},
//        light: [x, y, z], shaders: {vertex, fragment, skybox_vertex, skybox_fragment} (or null),
//        mesh: {vertices, attributes: {name: [file, size]}, indices}, base_color, normal_map: {file, w, h},
//        cube: {files: [6], n} (or null), baubles, skybox}
async function vc10Render(spec) {
  const canvas = document.createElement("canvas");
  canvas.width = spec.width;
  canvas.height = spec.height;
  document.body.appendChild(canvas);
  const gl = canvas.getContext("webgl", {antialias: spec.antialias, preserveDrawingBuffer: true});
  if (!gl) throw new Error("vc10: this browser gives no WebGL 1 context");
  gl.viewport(0, 0, spec.width, spec.height);
  gl.clearColor(0, 0, 0, 1);
  gl.enable(gl.DEPTH_TEST);
  gl.depthFunc(gl.LEQUAL);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);

  const c = spec.camera;
  const deg = Math.PI / 180;
  const P = mat4.create();
  mat4.perspective(P, c.fovy_deg * deg, spec.width / spec.height, c.near, c.far);
  const V = mat4.create();
  mat4.translate(V, V, c.translation);
  mat4.rotateX(V, V, c.tilt);
  mat4.rotateZ(V, V, c.yaw);
  mat4.rotateZ(V, V, spec.t * c.spin);
  const M = mat4.create();
  const Mn = mat4.create();
  mat4.invert(Mn, M);
  mat4.transpose(Mn, Mn);
  const MV = mat4.create();
  mat4.multiply(MV, M, V);  // the framework's order (model is the identity)
  const Vsky = mat4.create();
  mat4.translate(Vsky, Vsky, c.translation);
  mat4.rotateY(Vsky, Vsky, -spec.t * c.spin);
  const PV = mat4.create();
  mat4.multiply(PV, P, Vsky);
  PV[3] = 0; PV[7] = 0; PV[11] = 0;  // the course's quirk: the bottom row's x, y, z
  const PVinv = mat4.create();
  mat4.invert(PVinv, PV);

  let cube = null;
  if (spec.cube) {
    const faces = [];
    for (const f of spec.cube.files) faces.push(new Uint8Array(await vc10Fetch(f)));
    cube = vc10Cube(gl, faces, spec.cube.n);
  }
  if (spec.baubles) {
    const prog = vc10Program(gl, spec.shaders.vertex, spec.shaders.fragment, "baubles");
    gl.useProgram(prog);
    for (const [name, [file, size]] of Object.entries(spec.mesh.attributes)) {
      const loc = gl.getAttribLocation(prog, name);
      if (loc < 0) continue;
      const buf = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, buf);
      gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(await vc10Fetch(file)), gl.STATIC_DRAW);
      gl.enableVertexAttribArray(loc);
      gl.vertexAttribPointer(loc, size, gl.FLOAT, false, 0, 0);
    }
    const ibo = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ibo);
    const indices = new Uint16Array(await vc10Fetch(spec.mesh.indices));
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, indices, gl.STATIC_DRAW);
    const u = (name) => gl.getUniformLocation(prog, name);
    gl.uniformMatrix4fv(u("uProjectionMatrix"), false, P);
    gl.uniformMatrix4fv(u("uModelMatrix"), false, M);
    gl.uniformMatrix4fv(u("uModelNormalMatrix"), false, Mn);
    gl.uniformMatrix4fv(u("uViewMatrix"), false, V);
    gl.uniformMatrix4fv(u("uModelViewMatrix"), false, MV);
    gl.uniformMatrix4fv(u("uViewSkyboxMatrix"), false, Vsky);
    gl.uniform4fv(u("lightPos"), [spec.light[0], spec.light[1], spec.light[2], 1.0]);
    // uCameraPos is never set (the framework's quirk): it stays (0, 0, 0, 0)
    const units = [["uSamplerTexture", spec.base_color, 0], ["uSamplerNormalMap", spec.normal_map, 1]];
    for (const [name, img, unit] of units) {
      gl.activeTexture(gl.TEXTURE0 + unit);
      const data = img ? new Uint8Array(await vc10Fetch(img.file)) : new Uint8Array([0, 0, 255, 255]);
      vc10Texture2D(gl, data, img ? img.w : 1, img ? img.h : 1);
      gl.uniform1i(u(name), unit);
    }
    if (cube) {
      gl.activeTexture(gl.TEXTURE2);
      gl.bindTexture(gl.TEXTURE_CUBE_MAP, cube);
      gl.uniform1i(u("uSamplerEnvMap"), 2);
    }
    gl.drawElements(gl.TRIANGLES, indices.length, gl.UNSIGNED_SHORT, 0);
  }
  if (spec.skybox && cube) {
    const prog = vc10Program(gl, spec.shaders.skybox_vertex, spec.shaders.skybox_fragment, "skybox");
    gl.useProgram(prog);
    for (let i = 0; i < 8; i++) gl.disableVertexAttribArray(i);
    const buf = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, buf);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-1, 1, 1, -1, -1, -1, -1, 1, 1, -1, 1, 1]), gl.STATIC_DRAW);
    const loc = gl.getAttribLocation(prog, "aPosition");
    gl.enableVertexAttribArray(loc);
    gl.vertexAttribPointer(loc, 2, gl.FLOAT, false, 0, 0);
    gl.uniformMatrix4fv(gl.getUniformLocation(prog, "uProjectionViewInvMatrix"), false, PVinv);
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_CUBE_MAP, cube);
    gl.uniform1i(gl.getUniformLocation(prog, "uSamplerSkybox"), 0);
    gl.drawArrays(gl.TRIANGLE_STRIP, 0, 6);
  }
  const px = new Uint8Array(spec.width * spec.height * 4);
  gl.readPixels(0, 0, spec.width, spec.height, gl.RGBA, gl.UNSIGNED_BYTE, px);
  const sent = await fetch("pixels", {method: "POST", body: px});
  if (!sent.ok) throw new Error("vc10: the pixels were not taken (" + sent.status + ")");
  const dbg = gl.getExtension("WEBGL_debug_renderer_info");
  const renderer = dbg ? gl.getParameter(dbg.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
  return {renderer: renderer, version: navigator.userAgent};
}
