// ex11.js (vc10 test corpus): the exercise's main file, reduced to the per-triangle loop in which
// the framework computes vertex normals, tangents and bitangents (EXERCISE.md, "The JavaScript
// tangent task (3a), as the framework runs it").

function vec3FromArray(arr, i) { return vec3.fromValues(arr[3*i], arr[3*i+1], arr[3*i+2]); }
function vec2FromArray(arr, i) { return vec2.fromValues(arr[2*i], arr[2*i+1]); }

function computeNormalsAndTangents(mesh) {
  mesh.vertexNormals = new Array(mesh.vertices.length).fill(0);
  mesh.tangents = new Array(mesh.vertices.length).fill(0);
  mesh.bitangents = new Array(mesh.vertices.length).fill(0);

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
        mesh.vertexNormals[3*vIndex+k] += n[k];
        mesh.tangents[3*vIndex+k] += tang[k];
        mesh.bitangents[3*vIndex+k] += bitang[k];
      }
    }
  }
}
