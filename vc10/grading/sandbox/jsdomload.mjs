// jsdom for the tangent test's page (vc10.grading.sandbox.jsdombundle): the installed jsdom as the
// one script esbuild bundled it into, compiled with the V8 code cache a trusted run of this file
// wrote for it; else (no bundle, or one that cannot be read) jsdom as npm installed it. The code
// is jsdom's either way: the bundle only saves resolving and compiling its 600-odd files.
//
// Run as a program (`node jsdomload.mjs NODE_MODULES BUNDLE CACHE_OUT INDEX_HTML`), by vc10, never
// by a student's grade: loads the bundle, builds the page's DOM as modulepage.mjs does, and writes
// V8's code cache of every function compiled so far.
import fs from "node:fs";
import path from "node:path";
import vm from "node:vm";
import { createRequire } from "node:module";
import { pathToFileURL } from "node:url";

// jsdom's exports and the script they came from (null: npm's jsdom). The bundle's own requires
// (Node's built-in modules; an optional package jsdom tries) resolve from jsdom's own folder, as
// jsdom's do. V8 takes the cache only where its version, its flags and the source's length are
// those it was made with, else compiles afresh (script.cachedDataRejected); it does not check the
// source's content: both files are vc10's, in a folder only vc10's grading parent writes.
export function loadJsdom(nodeModules, bundle, codeCache) {
  if (bundle) {
    let source, cachedData;
    try {
      source = fs.readFileSync(bundle, "utf8");
      cachedData = codeCache ? fs.readFileSync(codeCache) : undefined;
    } catch {
      source = undefined; // unreadable (another account's cache): npm's jsdom
    }
    if (source !== undefined) {
      const wrapped = `(function (exports, require, module, __filename, __dirname) {${source}\n})`;
      const script = new vm.Script(wrapped, { filename: bundle, cachedData });
      const module = { exports: {} };
      const jsdomRequire = createRequire(path.join(nodeModules, "jsdom", "lib", "api.js"));
      script.runInThisContext()(module.exports, jsdomRequire, module, bundle, path.dirname(bundle));
      return { jsdom: module.exports, script };
    }
  }
  return { jsdom: createRequire(nodeModules + "/")("jsdom"), script: null };
}

// The page's DOM: the course's index.html (less its OBJ text) at the page's URL, scripts run only
// from outside, nothing printed.
export function pageDom(jsdom, htmlPath, origin) {
  const { JSDOM, VirtualConsole } = jsdom;
  const html = fs.readFileSync(htmlPath, "utf8");
  return new JSDOM(html, { url: origin + "/index.html", runScripts: "outside-only", virtualConsole: new VirtualConsole() });
}

if (process.argv[1] && import.meta.url === pathToFileURL(process.argv[1]).href) {
  const [nodeModules, bundle, cacheOut, htmlPath] = process.argv.slice(2);
  const { jsdom, script } = loadJsdom(nodeModules, bundle, null);
  pageDom(jsdom, htmlPath, "http://localhost");
  fs.writeFileSync(cacheOut, script.createCachedData());
}
