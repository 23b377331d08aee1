// ex11.js (vc10 test corpus): the exercise's main file as the page loads it (EXERCISE.md, "The
// JavaScript tangent task (3a), as the framework runs it"; "Mesh and per-vertex data").

import vsSource from './shaders/vertexShader.js';
import fsSource from './shaders/fragmentShader.js';
import vsSkyboxSource from './shaders/skyboxVertexShader.js';
import fsSkyboxSource from './shaders/skyboxFragmentShader.js';

let rotation = 0.0;

main();

function vertexColor(p) {
  if (p[1] < -8) return vec4.fromValues(1.0, 0.25, 0.25, 1.0);
  if (p[1] < 9) return vec4.fromValues(0.25, 1.0, 0.25, 1.0);
  return vec4.fromValues(0.25, 0.25, 1.0, 1.0);
}

function vec3FromArray(arr, i) { return vec3.fromValues(arr[3*i], arr[3*i+1], arr[3*i+2]); }
function vec2FromArray(arr, i) { return vec2.fromValues(arr[2*i], arr[2*i+1]); }

function main() {
  const canvas = document.getElementById("glcanvas");
  const gl = canvas.getContext("webgl");
  if (gl === null) {
    alert("Unable to initialize WebGL.");
    return;
  }
  const mesh = new OBJ.Mesh(document.getElementById("decorations.obj").innerHTML);
  OBJ.initMeshBuffers(gl, mesh);
  computeNormalsAndTangents(mesh);

  const skybox = initShaderProgram(gl, vsSkyboxSource, fsSkyboxSource);
  const program = initShaderProgram(gl, vsSource, fsSource);
  const projection = mat4.create();
  mat4.perspective(projection, (45 * Math.PI) / 180, gl.canvas.clientWidth / gl.canvas.clientHeight, 0.1, 100.0);

  function attribute(name, data, size) {
    const buffer = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(data), gl.STATIC_DRAW);
    const location = gl.getAttribLocation(program, name);
    gl.vertexAttribPointer(location, size, gl.FLOAT, false, 0, 0);
    gl.enableVertexAttribArray(location);
  }

  function render(now) {
    gl.useProgram(program);
    gl.clearColor(0.0, 0.0, 0.0, 1.0);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    attribute("aVertexPosition", mesh.vertices, 3);
    attribute("aVertexNormal", mesh.vertexNormals, 3);
    attribute("aVertexTangent", mesh.tangents, 3);
    attribute("aVertexBitangent", mesh.bitangents, 3);
    attribute("aVertexColor", mesh.vertexColors, 4);
    attribute("aTextureCoord", mesh.textures, 2);
    const indices = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, indices);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, new Uint16Array(mesh.indices), gl.STATIC_DRAW);
    const view = mat4.create();
    mat4.translate(view, view, [0.0, -25.0, -60.0]);
    mat4.rotate(view, view, -3.14 / 2, [1, 0, 0]);
    mat4.rotate(view, view, 3.14 / 3 + rotation / 2, [0, 0, 1]);
    gl.uniformMatrix4fv(gl.getUniformLocation(program, "uProjectionMatrix"), false, projection);
    gl.uniformMatrix4fv(gl.getUniformLocation(program, "uViewMatrix"), false, view);
    gl.drawElements(gl.TRIANGLES, mesh.indices.length, gl.UNSIGNED_SHORT, 0);
    gl.useProgram(skybox);
    gl.drawArrays(gl.TRIANGLES, 0, 6);
    rotation = now * 0.001;
    requestAnimationFrame(render);
  }
  requestAnimationFrame(render);
}

function computeNormalsAndTangents(mesh) {
  for (var i = 0; i < mesh.vertices.length; i++) {
    mesh.vertexNormals[i] = 0;
    mesh.tangents[i] = 0;
    mesh.bitangents[i] = 0;
  }

  for (var i = 0; i < mesh.indices.length / 3; i++) {
    var v0 = vec3FromArray(mesh.vertices, mesh.indices[3*i+0]);
    var v1 = vec3FromArray(mesh.vertices, mesh.indices[3*i+1]);
    var v2 = vec3FromArray(mesh.vertices, mesh.indices[3*i+2]);
    var a = vec3.create();
    vec3.subtract(a, v1, v0);
    var b = vec3.create();
    vec3.subtract(b, v2, v0);
    var n = vec3.create();
    vec3.cross(n, a, b);
    vec3.normalize(n, n);

    var t0 = vec2FromArray(mesh.textures, mesh.indices[3*i+0]);
    var t1 = vec2FromArray(mesh.textures, mesh.indices[3*i+1]);
    var t2 = vec2FromArray(mesh.textures, mesh.indices[3*i+2]);
    var ta = vec2.create();
    vec2.subtract(ta, t1, t0);
    var tb = vec2.create();
    vec2.subtract(tb, t2, t0);
    var M = mat2.create();
    M[0] = ta[0];
    M[1] = ta[1];
    M[2] = tb[0];
    M[3] = tb[1];
    var M_inv = mat2.create();
    mat2.invert(M_inv, M);

    var tang = vec3.create();
    var bitang = vec3.create();

    // ================ TASK 3a) =======================
    // Compute the tangent and bitangent of this triangle from a, b and M_inv, and normalise them.
    tang[0] = M_inv[0] * a[0] + M_inv[1] * b[0];
    tang[1] = M_inv[0] * a[1] + M_inv[1] * b[1];
    tang[2] = M_inv[0] * a[2] + M_inv[1] * b[2];
    bitang[0] = M_inv[2] * a[0] + M_inv[3] * b[0];
    bitang[1] = M_inv[2] * a[1] + M_inv[3] * b[1];
    bitang[2] = M_inv[2] * a[2] + M_inv[3] * b[2];
    vec3.normalize(tang, tang);
    vec3.normalize(bitang, bitang);
    // ================ END TASK 3a) ===================

    for (var j = 0; j < 3; j++) {
      var vIndex = mesh.indices[3*i+j];
      for (var k = 0; k < 3; k++) {
        mesh.vertexNormals[3*vIndex+k] += n[k] * Math.acos(vec3.dot(a, b));
        mesh.tangents[3*vIndex+k] += tang[k];
        mesh.bitangents[3*vIndex+k] += bitang[k];
      }
    }
  }

  for (var i = 0; i < mesh.vertexNormals.length / 3; i++) {
    var n = vec3FromArray(mesh.vertexNormals, i);
    vec3.normalize(n, n);
    var t = vec3FromArray(mesh.tangents, i);
    vec3.normalize(t, t);
    var bt = vec3FromArray(mesh.bitangents, i);
    vec3.normalize(bt, bt);
    vec3.scaleAndAdd(t, t, n, -vec3.dot(n, t));
    vec3.scaleAndAdd(bt, bt, n, -vec3.dot(n, bt));
    vec3.normalize(t, t);
    vec3.normalize(bt, bt);
    for (var k = 0; k < 3; k++) {
      mesh.vertexNormals[3*i+k] = n[k];
      mesh.tangents[3*i+k] = t[k];
      mesh.bitangents[3*i+k] = bt[k];
    }
  }

  mesh.vertexColors = [];
  for (var i = 0; i < mesh.vertices.length / 3; i++) {
    var c = vertexColor(vec3FromArray(mesh.vertices, i));
    for (var k = 0; k < 4; k++) mesh.vertexColors.push(c[k]);
  }
}

function initShaderProgram(gl, vsSource, fsSource) {
  const program = gl.createProgram();
  gl.attachShader(program, loadShader(gl, gl.VERTEX_SHADER, vsSource));
  gl.attachShader(program, loadShader(gl, gl.FRAGMENT_SHADER, fsSource));
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) {
    alert(`Unable to initialize the shader program: ${gl.getProgramInfoLog(program)}`);
    return null;
  }
  return program;
}

function loadShader(gl, type, source) {
  const shader = gl.createShader(type);
  gl.shaderSource(shader, source);
  gl.compileShader(shader);
  if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) {
    alert(`An error occurred compiling the shaders: ${gl.getShaderInfoLog(shader)}`);
    gl.deleteShader(shader);
    return null;
  }
  return shader;
}
