// Render the math that pymdownx.arithmatex (generic mode) leaves as \( \) and \[ \] in
// <span|div class="arithmatex">, with the vendored KaTeX (no network at reading time).
(function () {
  function render() {
    var nodes = document.querySelectorAll(".arithmatex");
    for (var i = 0; i < nodes.length; i++) {
      renderMathInElement(nodes[i], {
        delimiters: [
          { left: "\\[", right: "\\]", display: true },
          { left: "\\(", right: "\\)", display: false },
        ],
        throwOnError: false,
      });
    }
  }
  // Material's instant navigation exposes document$; without it, render on load.
  if (typeof document$ !== "undefined") {
    document$.subscribe(render);
  } else if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", render);
  } else {
    render();
  }
})();
