// The tangent task's page in Node (vc10.grading.sandbox.modulepage): the student's main JavaScript
// file as the ES module the course page loads, in a realm whose browser globals are jsdom's (built
// from the course's index.html) with page.js's canvas context, mesh and first frame on top.
//
// Started before anything of the student's is known, under Node's permission model (no file but
// the ones it was started with, no network, no child process, no worker: jsdom's realm is no
// sandbox, Node's permissions are), it loads jsdom (from vc10's bundle of it and V8's code cache
// where they are made, jsdomload.mjs), the DOM, gl-matrix (the page's deferred
// classic script), structuredClone (@ungap/structured-clone, jsdom has none) and page.js. Then
// from stdin one JSON request: the mesh, the harness's setup, the program and the modules its
// imports name (URL path -> source). It answers on stdout as the mini-racer child does: "OK", the
// length of a JSON head (the first error, or null), the head, the Float64Array's bytes.
import fs from "node:fs";
import vm from "node:vm";
import { loadJsdom, pageDom } from "./jsdomload.mjs";

const [nodeModules, glMatrixPath, pageJsPath, htmlPath, meshName, pageName, source, bundle, codeCache] = process.argv.slice(2);
const ORIGIN = "http://localhost";
// jsdom from its bundle and V8's code cache where vc10 made them (jsdomload.mjs), else from npm
const dom = pageDom(loadJsdom(nodeModules, bundle, codeCache).jsdom, htmlPath, ORIGIN);
const ctx = browserRealm(dom.window);

// The student's realm: a V8 context with an ordinary global object (jsdom's own is a contextified
// Window, where a strict-mode assignment to an undeclared name does not throw), given every global
// of jsdom's Window that the language lacks: its interfaces as they are, its functions bound to
// it (window.addEventListener, setTimeout, getComputedStyle), window/self/top the realm's own global.
function browserRealm(win) {
  const realm = vm.createContext(vm.constants.DONT_CONTEXTIFY);
  const global = vm.runInContext("globalThis", realm);
  const define = vm.runInContext(
    "(name, get) => Object.defineProperty(globalThis, name, { get, configurable: true, enumerable: true," +
      " set(v) { Object.defineProperty(globalThis, name, { value: v, writable: true, configurable: true, enumerable: true }); } })",
    realm,
  );
  const taken = new Set(vm.runInContext("Object.getOwnPropertyNames(globalThis)", realm));
  for (const name of ["window", "self", "top", "parent", "frames"]) {
    define(name, () => global);
    taken.add(name);
  }
  vm.runInContext("Object.defineProperty(globalThis, Symbol.toStringTag, { value: 'Window', configurable: true })", realm);
  // named access on the Window object: index.html's elements by their ids (the canvas: glcanvas)
  for (const el of win.document.querySelectorAll("[id]")) {
    if (!taken.has(el.id)) define(el.id, () => win.document.getElementById(el.id));
  }
  for (let o = win; Object.getPrototypeOf(o) !== null; o = Object.getPrototypeOf(o)) { // Object.prototype's stay
    for (const name of Object.getOwnPropertyNames(o)) {
      if (taken.has(name) || name === "constructor") continue;
      taken.add(name);
      let bound;
      define(name, () => {
        const v = win[name];
        if (typeof v !== "function" || /^[A-Z]/.test(name)) return v;
        if (bound === undefined || bound.of !== v) bound = { of: v, fn: v.bind(win) };
        return bound.fn;
      });
    }
  }
  return realm;
}

function write(head, data) {
  const h = Buffer.from(JSON.stringify(head));
  const len = Buffer.alloc(4);
  len.writeUInt32LE(h.length);
  const out = Buffer.concat([Buffer.from("OK"), len, h, data]);
  for (let at = 0; at < out.length; ) at += fs.writeSync(1, out, at);
}

async function structuredCloneModule() {
  const dir = nodeModules + "/@ungap/structured-clone/esm/";
  const made = new Map();
  const load = (name) => {
    if (!made.has(name)) made.set(name, new vm.SourceTextModule(fs.readFileSync(dir + name, "utf8"), { context: ctx, identifier: name }));
    return made.get(name);
  };
  const index = load("index.js");
  await index.link((spec) => load(spec.replace(/^\.\//, "")));
  await index.evaluate();
  return index.namespace.default;
}

vm.runInContext(fs.readFileSync(glMatrixPath, "utf8"), ctx, { filename: "gl-matrix-min.js" });
const clone = await structuredCloneModule();
vm.runInContext(`const ${pageName} = (${fs.readFileSync(pageJsPath, "utf8")})(globalThis, true);`, ctx, { filename: "page.js" });
vm.runInContext("(c) => { Object.defineProperty(globalThis, 'structuredClone', { value: c, writable: true, configurable: true }); }", ctx)(clone);

const text = fs.readFileSync(0, "utf8");
if (!text) process.exit(0); // closed unused
const req = JSON.parse(text);
const deadline = performance.now() + 1000 * req.timeout_s;
const left = () => Math.max(50, Math.floor(deadline - performance.now()));
vm.runInContext(`const ${meshName} = ${req.mesh};`, ctx);
vm.runInContext(req.setup, ctx);

function said(exc, kind) {
  let msg, stack;
  try {
    msg = typeof exc === "object" && exc !== null && "name" in exc ? `${exc.name}: ${exc.message}` : String(exc);
    stack = String((exc && exc.stack) || msg);
  } catch (e) {
    msg = stack = "an exception vc10 cannot print";
  }
  if (/Script execution timed out/.test(msg)) return { error: msg, kind: "JSTimeoutException", text: "" };
  return { error: msg, kind, text: stack.slice(0, 4000) };
}

// The line of a module's SyntaxError (Node's error has none): the first line whose prefix of the
// file fails to parse with the same words; one cut short of its end fails otherwise, or parses
function parseLine(code, words) {
  const lines = code.split(/\r\n|[\r\n\u2028\u2029]/); // V8's line terminators
  const fails = (k) => {
    try {
      new vm.SourceTextModule(lines.slice(0, k).join("\n"), { context: ctx });
      return false;
    } catch (exc) {
      return said(exc, "").error === words;
    }
  };
  if (!fails(lines.length)) return 0;
  let lo = 0, hi = lines.length; // fails(hi); the answer lies in (lo, hi]
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (fails(mid)) hi = mid;
    else lo = mid;
  }
  return hi;
}

// A module the page's imports reach: its URL path's source, as the page's server would send it
function loader(modules) {
  const made = new Map();
  const make = (path) => {
    if (!made.has(path)) {
      const body = modules[path];
      if (typeof body !== "string") throw vm.runInContext(`new TypeError(${JSON.stringify(`Failed to fetch module ${path}`)})`, ctx);
      try {
        made.set(path, new vm.SourceTextModule(body, { context: ctx, identifier: ORIGIN + path, importModuleDynamically: dynamic }));
      } catch (exc) {
        exc.vc10Module = path.slice(1); // a SyntaxError of the imported module's own
        throw exc;
      }
    }
    return made.get(path);
  };
  const resolve = (spec, referrer) => make(new URL(spec, referrer.identifier.startsWith(ORIGIN) ? referrer.identifier : ORIGIN + "/ex11.js").pathname);
  async function dynamic(spec, referrer) {
    const m = resolve(spec, referrer);
    if (m.status === "unlinked") await m.link(resolve);
    if (m.status === "linked") await m.evaluate();
    return m;
  }
  return { resolve, dynamic };
}

async function runModule() {
  const { resolve, dynamic } = loader(req.modules);
  let root;
  try {
    root = new vm.SourceTextModule(req.code, { context: ctx, identifier: source, importModuleDynamically: dynamic });
    await root.link(resolve);
  } catch (exc) {
    const head = said(exc, "JSParseException");
    if (root === undefined) {
      const line = parseLine(req.code, head.error);
      if (line) head.error = `${source}:${line}: ${head.error}`;
    } else if (exc && typeof exc.vc10Module === "string") {
      head.error += ` (in ${exc.vc10Module}, which the file imports)`;
    }
    return head;
  }
  // a top-level await that never settles leaves the page running (its frames are drawn): the
  // event loop emptying ("beforeExit") is the module waiting for ever
  const done = root.evaluate({ timeout: left() });
  return await new Promise((settle) => {
    process.once("beforeExit", () => settle(null));
    done.then(() => settle(null), (exc) => settle(said(exc, "JSEvalException")));
  });
}

let err = null;
try {
  if (req.module) err = await runModule();
  else await vm.runInContext(req.code, ctx, { timeout: left(), filename: source });
} catch (exc) {
  err = said(exc, "JSEvalException");
}
if (req.frame && (err === null || err.kind === "JSEvalException")) {
  try {
    vm.runInContext(pageName + ".frame()", ctx, { timeout: left() });
  } catch (exc) {
    err = err || said(exc, "JSEvalException");
  }
}
let data = Buffer.alloc(0);
try {
  const out = vm.runInContext(req.collect, ctx, { timeout: 5000 });
  data = Buffer.from(out.buffer, out.byteOffset, out.byteLength);
} catch (exc) {
  // nothing collected: the answer's length says so
}
write(err, data);
process.exit(0);
