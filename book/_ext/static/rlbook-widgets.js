// Loaded on pages with embedded ipywidgets state, after require.js and before the vendored
// html-manager (_static/html-manager/embed-amd.js); see nb_ipywidgets_js in _config.yml.
//
// 1. embed-amd.js defines the @jupyter-widgets/* AMD modules itself, and each webpack bundle
//    inside it loads its assets (the Font Awesome icon fonts of the controls) from the directory
//    of its AMD module URL. RequireJS would compute that URL from the page's own directory
//    (book/@jupyter-widgets/controls.js); map every module into _static/html-manager/, where
//    the Makefile copied the fonts.
// 2. A widget module the bundle does not contain would be fetched from the
//    `data-jupyter-widgets-cdn` attribute of any script tag (default: cdn.jsdelivr.net). Point it
//    at the site itself, so such a page fails visibly (a 404 the browser test reports) instead of
//    quietly asking a CDN.
// 3. The controls typeset their descriptions with the MathJax 2 API (MathJax.Hub.Queue) whenever
//    window.MathJax exists; the book loads MathJax 3, which has no Hub, so every labelled slider
//    threw "Cannot read properties of undefined (reading 'Queue')". Give whatever object is
//    window.MathJax (Sphinx's configuration first, then MathJax 3 itself, which replaces it) a
//    small Hub whose Queue(["Typeset", Hub, element]) calls MathJax 3's typesetPromise.
(function () {
  "use strict";
  function typeset() {
    var mj = window.MathJax;
    var elements = [];
    Array.prototype.forEach.call(arguments, function (cmd) {
      if (Array.isArray(cmd) && cmd[0] === "Typeset" && cmd[2]) elements.push(cmd[2]);
    });
    // Before MathJax 3 is ready there is nothing to call: its start-up typesets the whole page.
    if (mj && typeof mj.typesetPromise === "function" && elements.length) {
      var ready = (mj.startup && mj.startup.promise) || Promise.resolve();
      ready.then(function () { return mj.typesetPromise(elements); }).catch(function (err) {
        console.warn("MathJax could not typeset a widget label:", err);
      });
    }
  }
  function withHub(mj) {
    if (mj && typeof mj === "object" && !mj.Hub) {
      Object.defineProperty(mj, "Hub", { value: { Queue: typeset }, configurable: true });
    }
    return mj;
  }
  var current = withHub(window.MathJax);
  Object.defineProperty(window, "MathJax", {
    configurable: true,
    enumerable: true,
    get: function () { return current; },
    set: function (value) { current = withHub(value); },
  });
})();

(function () {
  "use strict";
  var script = document.currentScript;
  var base = new URL("html-manager/", script.src).href;
  var paths = {};
  ["base", "base7", "controls", "controls7", "html-manager"].forEach(function (name) {
    paths["@jupyter-widgets/" + name] = base + name;
  });
  paths["@jupyter-widgets/html-manager/dist/libembed-amd"] = base + "libembed-amd";
  window.requirejs.config({ paths: paths });
  script.setAttribute("data-jupyter-widgets-cdn", base + "no-cdn/");
})();
