// The browser page around a student's main JavaScript file, for V8 (vc10.grading.sandbox.pagescript).
//
// What ex11.js touches of its page, and nothing more: the canvas (1200 x 900, as index.html sets it)
// and its WebGL 1 context, the OBJ text element and webgl-obj-loader's OBJ.Mesh (the mesh vc10
// unpacked, as the loader unpacks it), Image, requestAnimationFrame, and the globals any page has
// (window, document, navigator, location, performance, console, alert, timers). The context has
// WebGL 1's methods and constants, names and values as Chromium 156's WebGLRenderingContext.prototype
// lists them (tests/test_page_semantics.py holds them against the browser's): a misspelt method is
// undefined here as there. Shaders compile and link (the browser judges them, vc10.grading.pagejudge);
// buffers keep the bytes bufferData gave them, attributes the buffer bound at vertexAttribPointer,
// and the first drawElements keeps the aVertexTangent and aVertexBitangent data it would draw with:
// what the page uploads. Textures and images never load, no frame but the first is drawn.
//
// Evaluated once, before the student's code, as a function of the global object; it returns the
// harness's handle (kept under a name the student cannot know). Everything the handle uses was taken
// from the realm before any student code ran, so a replaced Array, Math or prototype cannot reach it.
(function (global, withDom) {
  "use strict";
  const F32 = Float32Array, F64 = Float64Array, U8 = Uint8Array, isView = ArrayBuffer.isView;
  const TA = Object.getPrototypeOf(Int8Array.prototype), apply = Reflect.apply;
  const get = (proto, name) => Object.getOwnPropertyDescriptor(proto, name).get;
  const taBuffer = get(TA, "buffer"), taOffset = get(TA, "byteOffset"), taBytes = get(TA, "byteLength");
  const dvBuffer = get(DataView.prototype, "buffer"), dvOffset = get(DataView.prototype, "byteOffset");
  const dvBytes = get(DataView.prototype, "byteLength"), abBytes = get(ArrayBuffer.prototype, "byteLength");
  const isDataView = (d) => { try { apply(dvBytes, d, []); return true; } catch (e) { return false; } };
  const defineProperty = Object.defineProperty, create = Object.create, Arr = Array;
  const fill = Array.prototype.fill, slice = Array.prototype.slice;
  const METHODS = "activeTexture attachShader bindAttribLocation bindBuffer bindFramebuffer bindRenderbuffer bindTexture blendColor blendEquation blendEquationSeparate blendFunc blendFuncSeparate bufferData bufferSubData checkFramebufferStatus clear clearColor clearDepth clearStencil colorMask compileShader compressedTexImage2D compressedTexSubImage2D copyTexImage2D copyTexSubImage2D createBuffer createFramebuffer createProgram createRenderbuffer createShader createTexture cullFace deleteBuffer deleteFramebuffer deleteProgram deleteRenderbuffer deleteShader deleteTexture depthFunc depthMask depthRange detachShader disable disableVertexAttribArray drawArrays drawElements drawingBufferStorage enable enableVertexAttribArray finish flush framebufferRenderbuffer framebufferTexture2D frontFace generateMipmap getActiveAttrib getActiveUniform getAttachedShaders getAttribLocation getBufferParameter getContextAttributes getError getExtension getFramebufferAttachmentParameter getParameter getProgramInfoLog getProgramParameter getRenderbufferParameter getShaderInfoLog getShaderParameter getShaderPrecisionFormat getShaderSource getSupportedExtensions getTexParameter getUniform getUniformLocation getVertexAttrib getVertexAttribOffset hint isBuffer isContextLost isEnabled isFramebuffer isProgram isRenderbuffer isShader isTexture lineWidth linkProgram pixelStorei polygonOffset readPixels renderbufferStorage sampleCoverage scissor shaderSource stencilFunc stencilFuncSeparate stencilMask stencilMaskSeparate stencilOp stencilOpSeparate texImage2D texParameterf texParameteri texSubImage2D uniform1f uniform1fv uniform1i uniform1iv uniform2f uniform2fv uniform2i uniform2iv uniform3f uniform3fv uniform3i uniform3iv uniform4f uniform4fv uniform4i uniform4iv uniformMatrix2fv uniformMatrix3fv uniformMatrix4fv useProgram validateProgram vertexAttrib1f vertexAttrib1fv vertexAttrib2f vertexAttrib2fv vertexAttrib3f vertexAttrib3fv vertexAttrib4f vertexAttrib4fv vertexAttribPointer viewport".split(" ");
  const CONSTANTS = {"DEPTH_BUFFER_BIT":256,"STENCIL_BUFFER_BIT":1024,"COLOR_BUFFER_BIT":16384,"POINTS":0,"LINES":1,"LINE_LOOP":2,"LINE_STRIP":3,"TRIANGLES":4,"TRIANGLE_STRIP":5,"TRIANGLE_FAN":6,"ZERO":0,"ONE":1,"SRC_COLOR":768,"ONE_MINUS_SRC_COLOR":769,"SRC_ALPHA":770,"ONE_MINUS_SRC_ALPHA":771,"DST_ALPHA":772,"ONE_MINUS_DST_ALPHA":773,"DST_COLOR":774,"ONE_MINUS_DST_COLOR":775,"SRC_ALPHA_SATURATE":776,"FUNC_ADD":32774,"BLEND_EQUATION":32777,"BLEND_EQUATION_RGB":32777,"BLEND_EQUATION_ALPHA":34877,"FUNC_SUBTRACT":32778,"FUNC_REVERSE_SUBTRACT":32779,"BLEND_DST_RGB":32968,"BLEND_SRC_RGB":32969,"BLEND_DST_ALPHA":32970,"BLEND_SRC_ALPHA":32971,"CONSTANT_COLOR":32769,"ONE_MINUS_CONSTANT_COLOR":32770,"CONSTANT_ALPHA":32771,"ONE_MINUS_CONSTANT_ALPHA":32772,"BLEND_COLOR":32773,"ARRAY_BUFFER":34962,"ELEMENT_ARRAY_BUFFER":34963,"ARRAY_BUFFER_BINDING":34964,"ELEMENT_ARRAY_BUFFER_BINDING":34965,"STREAM_DRAW":35040,"STATIC_DRAW":35044,"DYNAMIC_DRAW":35048,"BUFFER_SIZE":34660,"BUFFER_USAGE":34661,"CURRENT_VERTEX_ATTRIB":34342,"FRONT":1028,"BACK":1029,"FRONT_AND_BACK":1032,"TEXTURE_2D":3553,"CULL_FACE":2884,"BLEND":3042,"DITHER":3024,"STENCIL_TEST":2960,"DEPTH_TEST":2929,"SCISSOR_TEST":3089,"POLYGON_OFFSET_FILL":32823,"SAMPLE_ALPHA_TO_COVERAGE":32926,"SAMPLE_COVERAGE":32928,"NO_ERROR":0,"INVALID_ENUM":1280,"INVALID_VALUE":1281,"INVALID_OPERATION":1282,"OUT_OF_MEMORY":1285,"CW":2304,"CCW":2305,"LINE_WIDTH":2849,"ALIASED_POINT_SIZE_RANGE":33901,"ALIASED_LINE_WIDTH_RANGE":33902,"CULL_FACE_MODE":2885,"FRONT_FACE":2886,"DEPTH_RANGE":2928,"DEPTH_WRITEMASK":2930,"DEPTH_CLEAR_VALUE":2931,"DEPTH_FUNC":2932,"STENCIL_CLEAR_VALUE":2961,"STENCIL_FUNC":2962,"STENCIL_FAIL":2964,"STENCIL_PASS_DEPTH_FAIL":2965,"STENCIL_PASS_DEPTH_PASS":2966,"STENCIL_REF":2967,"STENCIL_VALUE_MASK":2963,"STENCIL_WRITEMASK":2968,"STENCIL_BACK_FUNC":34816,"STENCIL_BACK_FAIL":34817,"STENCIL_BACK_PASS_DEPTH_FAIL":34818,"STENCIL_BACK_PASS_DEPTH_PASS":34819,"STENCIL_BACK_REF":36003,"STENCIL_BACK_VALUE_MASK":36004,"STENCIL_BACK_WRITEMASK":36005,"VIEWPORT":2978,"SCISSOR_BOX":3088,"COLOR_CLEAR_VALUE":3106,"COLOR_WRITEMASK":3107,"UNPACK_ALIGNMENT":3317,"PACK_ALIGNMENT":3333,"MAX_TEXTURE_SIZE":3379,"MAX_VIEWPORT_DIMS":3386,"SUBPIXEL_BITS":3408,"RED_BITS":3410,"GREEN_BITS":3411,"BLUE_BITS":3412,"ALPHA_BITS":3413,"DEPTH_BITS":3414,"STENCIL_BITS":3415,"POLYGON_OFFSET_UNITS":10752,"POLYGON_OFFSET_FACTOR":32824,"TEXTURE_BINDING_2D":32873,"SAMPLE_BUFFERS":32936,"SAMPLES":32937,"SAMPLE_COVERAGE_VALUE":32938,"SAMPLE_COVERAGE_INVERT":32939,"COMPRESSED_TEXTURE_FORMATS":34467,"DONT_CARE":4352,"FASTEST":4353,"NICEST":4354,"GENERATE_MIPMAP_HINT":33170,"BYTE":5120,"UNSIGNED_BYTE":5121,"SHORT":5122,"UNSIGNED_SHORT":5123,"INT":5124,"UNSIGNED_INT":5125,"FLOAT":5126,"DEPTH_COMPONENT":6402,"ALPHA":6406,"RGB":6407,"RGBA":6408,"LUMINANCE":6409,"LUMINANCE_ALPHA":6410,"UNSIGNED_SHORT_4_4_4_4":32819,"UNSIGNED_SHORT_5_5_5_1":32820,"UNSIGNED_SHORT_5_6_5":33635,"FRAGMENT_SHADER":35632,"VERTEX_SHADER":35633,"MAX_VERTEX_ATTRIBS":34921,"MAX_VERTEX_UNIFORM_VECTORS":36347,"MAX_VARYING_VECTORS":36348,"MAX_COMBINED_TEXTURE_IMAGE_UNITS":35661,"MAX_VERTEX_TEXTURE_IMAGE_UNITS":35660,"MAX_TEXTURE_IMAGE_UNITS":34930,"MAX_FRAGMENT_UNIFORM_VECTORS":36349,"SHADER_TYPE":35663,"DELETE_STATUS":35712,"LINK_STATUS":35714,"VALIDATE_STATUS":35715,"ATTACHED_SHADERS":35717,"ACTIVE_UNIFORMS":35718,"ACTIVE_ATTRIBUTES":35721,"SHADING_LANGUAGE_VERSION":35724,"CURRENT_PROGRAM":35725,"NEVER":512,"LESS":513,"EQUAL":514,"LEQUAL":515,"GREATER":516,"NOTEQUAL":517,"GEQUAL":518,"ALWAYS":519,"KEEP":7680,"REPLACE":7681,"INCR":7682,"DECR":7683,"INVERT":5386,"INCR_WRAP":34055,"DECR_WRAP":34056,"VENDOR":7936,"RENDERER":7937,"VERSION":7938,"NEAREST":9728,"LINEAR":9729,"NEAREST_MIPMAP_NEAREST":9984,"LINEAR_MIPMAP_NEAREST":9985,"NEAREST_MIPMAP_LINEAR":9986,"LINEAR_MIPMAP_LINEAR":9987,"TEXTURE_MAG_FILTER":10240,"TEXTURE_MIN_FILTER":10241,"TEXTURE_WRAP_S":10242,"TEXTURE_WRAP_T":10243,"TEXTURE":5890,"TEXTURE_CUBE_MAP":34067,"TEXTURE_BINDING_CUBE_MAP":34068,"TEXTURE_CUBE_MAP_POSITIVE_X":34069,"TEXTURE_CUBE_MAP_NEGATIVE_X":34070,"TEXTURE_CUBE_MAP_POSITIVE_Y":34071,"TEXTURE_CUBE_MAP_NEGATIVE_Y":34072,"TEXTURE_CUBE_MAP_POSITIVE_Z":34073,"TEXTURE_CUBE_MAP_NEGATIVE_Z":34074,"MAX_CUBE_MAP_TEXTURE_SIZE":34076,"TEXTURE0":33984,"TEXTURE1":33985,"TEXTURE2":33986,"TEXTURE3":33987,"TEXTURE4":33988,"TEXTURE5":33989,"TEXTURE6":33990,"TEXTURE7":33991,"TEXTURE8":33992,"TEXTURE9":33993,"TEXTURE10":33994,"TEXTURE11":33995,"TEXTURE12":33996,"TEXTURE13":33997,"TEXTURE14":33998,"TEXTURE15":33999,"TEXTURE16":34000,"TEXTURE17":34001,"TEXTURE18":34002,"TEXTURE19":34003,"TEXTURE20":34004,"TEXTURE21":34005,"TEXTURE22":34006,"TEXTURE23":34007,"TEXTURE24":34008,"TEXTURE25":34009,"TEXTURE26":34010,"TEXTURE27":34011,"TEXTURE28":34012,"TEXTURE29":34013,"TEXTURE30":34014,"TEXTURE31":34015,"ACTIVE_TEXTURE":34016,"REPEAT":10497,"CLAMP_TO_EDGE":33071,"MIRRORED_REPEAT":33648,"FLOAT_VEC2":35664,"FLOAT_VEC3":35665,"FLOAT_VEC4":35666,"INT_VEC2":35667,"INT_VEC3":35668,"INT_VEC4":35669,"BOOL":35670,"BOOL_VEC2":35671,"BOOL_VEC3":35672,"BOOL_VEC4":35673,"FLOAT_MAT2":35674,"FLOAT_MAT3":35675,"FLOAT_MAT4":35676,"SAMPLER_2D":35678,"SAMPLER_CUBE":35680,"VERTEX_ATTRIB_ARRAY_ENABLED":34338,"VERTEX_ATTRIB_ARRAY_SIZE":34339,"VERTEX_ATTRIB_ARRAY_STRIDE":34340,"VERTEX_ATTRIB_ARRAY_TYPE":34341,"VERTEX_ATTRIB_ARRAY_NORMALIZED":34922,"VERTEX_ATTRIB_ARRAY_POINTER":34373,"VERTEX_ATTRIB_ARRAY_BUFFER_BINDING":34975,"IMPLEMENTATION_COLOR_READ_TYPE":35738,"IMPLEMENTATION_COLOR_READ_FORMAT":35739,"COMPILE_STATUS":35713,"LOW_FLOAT":36336,"MEDIUM_FLOAT":36337,"HIGH_FLOAT":36338,"LOW_INT":36339,"MEDIUM_INT":36340,"HIGH_INT":36341,"FRAMEBUFFER":36160,"RENDERBUFFER":36161,"RGBA4":32854,"RGB5_A1":32855,"RGB565":36194,"DEPTH_COMPONENT16":33189,"STENCIL_INDEX8":36168,"DEPTH_STENCIL":34041,"RENDERBUFFER_WIDTH":36162,"RENDERBUFFER_HEIGHT":36163,"RENDERBUFFER_INTERNAL_FORMAT":36164,"RENDERBUFFER_RED_SIZE":36176,"RENDERBUFFER_GREEN_SIZE":36177,"RENDERBUFFER_BLUE_SIZE":36178,"RENDERBUFFER_ALPHA_SIZE":36179,"RENDERBUFFER_DEPTH_SIZE":36180,"RENDERBUFFER_STENCIL_SIZE":36181,"FRAMEBUFFER_ATTACHMENT_OBJECT_TYPE":36048,"FRAMEBUFFER_ATTACHMENT_OBJECT_NAME":36049,"FRAMEBUFFER_ATTACHMENT_TEXTURE_LEVEL":36050,"FRAMEBUFFER_ATTACHMENT_TEXTURE_CUBE_MAP_FACE":36051,"COLOR_ATTACHMENT0":36064,"DEPTH_ATTACHMENT":36096,"STENCIL_ATTACHMENT":36128,"DEPTH_STENCIL_ATTACHMENT":33306,"NONE":0,"FRAMEBUFFER_COMPLETE":36053,"FRAMEBUFFER_INCOMPLETE_ATTACHMENT":36054,"FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT":36055,"FRAMEBUFFER_INCOMPLETE_DIMENSIONS":36057,"FRAMEBUFFER_UNSUPPORTED":36061,"FRAMEBUFFER_BINDING":36006,"RENDERBUFFER_BINDING":36007,"MAX_RENDERBUFFER_SIZE":34024,"INVALID_FRAMEBUFFER_OPERATION":1286,"UNPACK_FLIP_Y_WEBGL":37440,"UNPACK_PREMULTIPLY_ALPHA_WEBGL":37441,"CONTEXT_LOST_WEBGL":37442,"UNPACK_COLORSPACE_CONVERSION_WEBGL":37443,"BROWSER_DEFAULT_WEBGL":37444,"RGB8":32849,"RGBA8":32856};
  const FLOAT = CONSTANTS.FLOAT, ARRAY_BUFFER = CONSTANTS.ARRAY_BUFFER;

  // bytes of a BufferSource (a copy, as GL copies); null for anything else (a plain Array: size 0)
  function bytesOf(d) {
    if (d === null || typeof d !== "object") return null;
    let buf, off, len;
    if (isView(d)) {
      if (isDataView(d)) { buf = apply(dvBuffer, d, []); off = apply(dvOffset, d, []); len = apply(dvBytes, d, []); }
      else { buf = apply(taBuffer, d, []); off = apply(taOffset, d, []); len = apply(taBytes, d, []); }
    } else {
      try { len = apply(abBytes, d, []); } catch (e) { return null; }
      buf = d; off = 0;
    }
    const src = new U8(buf, off, len), out = new U8(len);
    for (let k = 0; k < len; k++) out[k] = src[k];
    return out;
  }

  const state = {
    buffers: create(null), attribs: create(null), program: null, drawn: null,
    raf: [], alerts: [], nextId: 1,
  };
  function Obj(kind) { this.kind = kind; }
  function attribLocations(p) {
    if (p.locations === undefined) { p.locations = create(null); p.names = []; }
    return p;
  }

  function WebGLRenderingContext() { throw new TypeError("Illegal constructor"); }
  const P = WebGLRenderingContext.prototype;
  for (const name in CONSTANTS) {
    defineProperty(WebGLRenderingContext, name, { value: CONSTANTS[name], enumerable: true });
    defineProperty(P, name, { value: CONSTANTS[name], enumerable: true });
  }
  const impl = {
    createBuffer: () => new Obj("buffer"), createTexture: () => new Obj("texture"),
    createProgram: () => attribLocations(new Obj("program")), createShader: (type) => new Obj("shader"),
    createFramebuffer: () => new Obj("framebuffer"), createRenderbuffer: () => new Obj("renderbuffer"),
    bindBuffer(target, b) { state.buffers[target] = b || null; },
    bufferData(target, data, usage) {
      const b = state.buffers[target];
      if (b) b.bytes = bytesOf(data) || new U8(0);
    },
    useProgram(p) { state.program = p || null; },
    getAttribLocation(p, name) {
      if (!(p instanceof Obj)) throw new TypeError("Failed to execute 'getAttribLocation' on 'WebGLRenderingContext': parameter 1 is not of type 'WebGLProgram'.");
      const key = String(name);
      if (p.locations[key] === undefined) { p.locations[key] = p.names.length; p.names[p.names.length] = key; }
      return p.locations[key];
    },
    vertexAttribPointer(loc, size, type, normalized, stride, offset) {
      const b = state.buffers[ARRAY_BUFFER];
      if (b) state.attribs[loc] = { buffer: b, size: size, type: type, stride: stride, offset: offset };
    },
    drawElements(mode, count, type, offset) {
      const p = state.program;
      if (state.drawn !== null || !(p instanceof Obj) || p.names === undefined) return;
      const seen = create(null);
      for (let k = 0; k < p.names.length; k++) {
        const a = state.attribs[k];
        if (a && a.buffer.bytes) seen[p.names[k]] = { bytes: a.buffer.bytes, size: a.size, type: a.type, stride: a.stride, offset: a.offset };
      }
      state.drawn = seen;
    },
    getShaderParameter: () => true, getProgramParameter: () => true, getShaderInfoLog: () => "",
    getProgramInfoLog: () => "", getUniformLocation: () => new Obj("uniform"), getExtension: () => null,
    getSupportedExtensions: () => [], getError: () => 0, isContextLost: () => false,
    getContextAttributes: () => ({ alpha: true, antialias: true, depth: true, premultipliedAlpha: true }),
  };
  for (const name of METHODS) {
    const f = impl[name] || function () { return null; };
    defineProperty(P, name, { value: f, writable: true, configurable: true, enumerable: true });
  }
  // with a DOM (jsdom's, vc10.grading.sandbox.modulepage): index.html's own canvas element, whose
  // WebGL context is this one (jsdom has none) and whose layout size index.html's (jsdom lays out nothing)
  const canvas = (withDom && global.document.getElementById("glcanvas")) || {
    id: "glcanvas", width: 1200, height: 900, style: {},
    addEventListener() {}, removeEventListener() {},
    getBoundingClientRect: () => ({ x: 0, y: 0, left: 0, top: 0, width: 1200, height: 900, right: 1200, bottom: 900 }),
  };
  defineProperty(canvas, "clientWidth", { value: 1200, configurable: true });
  defineProperty(canvas, "clientHeight", { value: 900, configurable: true });
  const gl = create(P);
  defineProperty(gl, "canvas", { value: canvas });
  defineProperty(gl, "drawingBufferWidth", { value: 1200 });
  defineProperty(gl, "drawingBufferHeight", { value: 900 });
  const getContext = function (kind) { return this === canvas && (kind === "webgl" || kind === "experimental-webgl") ? gl : null; };
  if (withDom) defineProperty(global.HTMLCanvasElement.prototype, "getContext", { value: getContext, writable: true, configurable: true });
  else canvas.getContext = getContext;

  let mesh = null;
  function Mesh(objectData) {
    const zeros = (n) => apply(fill, new Arr(n), [0]);
    this.vertices = apply(slice, mesh.vertices, []);
    this.textures = apply(slice, mesh.textures, []);
    this.indices = apply(slice, mesh.indices, []);
    this.vertexNormals = zeros(mesh.vertices.length);
    this.tangents = zeros(mesh.vertices.length);
    this.bitangents = zeros(mesh.vertices.length);
  }
  const OBJ = { Mesh: Mesh, initMeshBuffers: (gl, m) => m };
  const element = (id) => ({ id: id, style: {}, innerHTML: "", textContent: "", appendChild() {}, addEventListener() {} });
  const document = {
    getElementById: (id) => (id === "glcanvas" ? canvas : id === "decorations.obj" ? element(id) : null),
    querySelector: () => null, querySelectorAll: () => [], createElement: (tag) => element(""),
    addEventListener() {}, body: element("body"), readyState: "complete",
  };
  function Image() { this.src = ""; this.onload = null; this.width = 0; this.height = 0; this.complete = false; }
  Image.prototype.addEventListener = function () {};
  Image.prototype.removeEventListener = function () {};
  let now = 0;
  const timer = () => state.nextId++;
  const noop = function () {};
  const globals = {
    window: global, self: global, document: document, Image: Image, OBJ: OBJ,
    WebGLRenderingContext: WebGLRenderingContext,
    navigator: { userAgent: "Mozilla/5.0 (X11; Linux x86_64) AppleWebKit/537.36 (KHTML, like Gecko) Chrome/156.0.0.0 Safari/537.36", platform: "Linux x86_64", language: "en-US", languages: ["en-US"], hardwareConcurrency: 2 },
    location: { href: "http://localhost/index.html", origin: "http://localhost", protocol: "http:", host: "localhost", hostname: "localhost", port: "", pathname: "/index.html", search: "", hash: "", reload() {} },
    performance: { now: () => now, timeOrigin: 0 },
    console: { log: noop, warn: noop, error: noop, info: noop, debug: noop, assert: noop, table: noop, group: noop, groupEnd: noop, time: noop, timeEnd: noop, trace: noop },
    alert: (msg) => { state.alerts[state.alerts.length] = String(msg); },
    requestAnimationFrame: (cb) => { state.raf[state.raf.length] = cb; return state.nextId++; },
    cancelAnimationFrame: noop, setTimeout: timer, setInterval: timer, clearTimeout: noop, clearInterval: noop,
    addEventListener: noop, removeEventListener: noop, devicePixelRatio: 1, innerWidth: 1200, innerHeight: 900,
  };
  // with a DOM, the DOM's own globals stay: page.js adds the mesh's loader, WebGL, the alerts it
  // records and the frames it draws
  const OWN = { OBJ: 1, WebGLRenderingContext: 1, alert: 1, requestAnimationFrame: 1, cancelAnimationFrame: 1 };
  for (const name in globals) {
    if (withDom && !OWN[name]) continue;
    try { defineProperty(global, name, { value: globals[name], writable: true, configurable: true }); }
    catch (e) { /* V8's own (setTimeout in mini-racer): it stays */ }
  }

  // a float attribute's values, one Float64Array of count * size (NaN past the buffer's end)
  function values(a, count, size) {
    const out = new F64(count * size);
    if (a.type !== FLOAT || a.size !== size) { for (let k = 0; k < out.length; k++) out[k] = NaN; return out; }
    const f = new F32(1), b = new U8(f.buffer), stride = a.stride || 4 * size;
    for (let v = 0; v < count; v++) for (let c = 0; c < size; c++) {
      const at = a.offset + v * stride + 4 * c;
      if (at + 4 > a.bytes.length) { out[v * size + c] = NaN; continue; }
      for (let k = 0; k < 4; k++) b[k] = a.bytes[at + k];
      out[v * size + c] = f[0];
    }
    return out;
  }

  return {
    setMesh(m) { mesh = m; },
    // the first frame, as the browser's next animation frame would draw it: every callback runs,
    // one that throws is reported and the next still runs (HTML's "run the animation frame
    // callbacks"); the first error is thrown once they all have (a thrown Error keeps its stack,
    // so its line; a thrown string or number is located here, its line lost)
    frame() {
      const pending = state.raf; state.raf = [];
      now = 16.7;
      let first = null;
      for (let k = 0; k < pending.length; k++) {
        try { pending[k](now); } catch (exc) { if (first === null) first = { exc }; }
      }
      if (first !== null) throw first.exc;
    },
    // what the first drawElements drew with: [flags, 3V tangents, 3V bitangents] into out at at
    collect(out, at, count) {
      let flags = 0;
      const d = state.drawn;
      if (d !== null) {
        flags = 1;
        const t = d.aVertexTangent, b = d.aVertexBitangent;
        const tv = t ? values(t, count, 3) : null, bv = b ? values(b, count, 3) : null;
        if (tv) { flags |= 2; for (let k = 0; k < 3 * count; k++) out[at + 1 + k] = tv[k]; }
        if (bv) { flags |= 4; for (let k = 0; k < 3 * count; k++) out[at + 1 + 3 * count + k] = bv[k]; }
      }
      out[at] = flags;
      return out;
    },
  };
})
