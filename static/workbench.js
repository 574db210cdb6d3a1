// The job page's help while typing; the page works without it (every field is shown, the
// server checks every field).
// - The task form shows the fields of the chosen actor's kind: a fieldset for the other
//   kind is hidden and disabled, so what it holds is kept in the page but not sent.
// - The precedence field offers the job's task ids for the word being typed: the list
//   holds the text so far with each id that completes it.
"use strict";

(() => {
  const actor = document.getElementById("task-actor");
  const actors = document.getElementById("actor-ids");
  if (actor && actors) {
    const kindOf = (id) => {
      const option = [...actors.options].find((o) => o.value === id.trim());
      return option ? option.dataset.kind : "";
    };
    const showKind = () => {
      const kind = kindOf(actor.value);
      for (const set of document.querySelectorAll("#task-form fieldset.for-kind")) {
        // An actor the job does not have yet: every field stays.
        const other = kind !== "" && set.dataset.kind !== kind;
        set.hidden = other;
        set.disabled = other;
      }
    };
    actor.addEventListener("input", showKind);
    actor.addEventListener("change", showKind);
    showKind();
  }

  const precedence = document.getElementById("task-precedence");
  const ids = document.getElementById("task-ids");
  if (precedence && ids) {
    const all = [...ids.options].map((o) => o.value);
    const offer = () => {
      const text = precedence.value;
      const word = text.match(/[^\s()&|]*$/)[0];
      const head = text.slice(0, text.length - word.length);
      const options = all
        .filter((id) => id.startsWith(word) && id !== word)
        .map((id) => {
          const option = document.createElement("option");
          option.value = head + id;
          return option;
        });
      ids.replaceChildren(...options);
    };
    precedence.addEventListener("input", offer);
    offer();
  }
})();

// The drawing: zoom (buttons, + − 0 f, Ctrl and the wheel), pan (drag with the mouse;
// touch and the arrow keys scroll the box natively), fit to screen as a choice, the whole
// description of the task pointed at or focused, and a task highlighted in the table when
// clicked in the drawing, and in the drawing when its id is clicked in the table.
(() => {
  const view = document.getElementById("drawing-view");
  const svg = view && view.querySelector("svg");
  if (!svg) return;
  const size = { w: svg.viewBox.baseVal.width, h: svg.viewBox.baseVal.height };
  const level = document.getElementById("zoom-level");
  let zoom = 1;
  const setZoom = (z) => {
    zoom = Math.min(4, Math.max(0.1, z));
    svg.setAttribute("width", Math.round(size.w * zoom));
    svg.setAttribute("height", Math.round(size.h * zoom));
    level.textContent = Math.round(zoom * 100) + "%";
  };
  const fit = () =>
    setZoom(Math.min(view.clientWidth / size.w, (window.innerHeight * 0.7) / size.h));
  const actions = {
    "zoom-in": () => setZoom(zoom * 1.25),
    "zoom-out": () => setZoom(zoom / 1.25),
    "zoom-reset": () => setZoom(1),
    "zoom-fit": fit,
  };
  for (const [id, act] of Object.entries(actions)) {
    document.getElementById(id).addEventListener("click", act);
  }
  document.getElementById("drawing-tools").hidden = false;
  view.addEventListener("keydown", (e) => {
    const key = { "+": "zoom-in", "=": "zoom-in", "-": "zoom-out", "0": "zoom-reset", f: "zoom-fit" }[e.key];
    if (key && !e.ctrlKey && !e.metaKey) {
      actions[key]();
      e.preventDefault();
    } else if (e.key === "Enter" && e.target.matches("g.task")) {
      highlight(e.target.dataset.id, "table");
    }
  });
  view.addEventListener(
    "wheel",
    (e) => {
      if (!e.ctrlKey) return;
      setZoom(zoom * (e.deltaY < 0 ? 1.1 : 1 / 1.1));
      e.preventDefault();
    },
    { passive: false },
  );

  // A drag with the mouse moves the drawing; the click that ends a drag is no click.
  let drag = null;
  let dragged = false;
  view.addEventListener("pointerdown", (e) => {
    if (e.pointerType !== "mouse" || e.button !== 0) return;
    drag = { x: e.clientX, y: e.clientY, left: view.scrollLeft, top: view.scrollTop };
    dragged = false;
  });
  view.addEventListener("pointermove", (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x;
    const dy = e.clientY - drag.y;
    if (Math.abs(dx) + Math.abs(dy) > 3) dragged = true;
    view.scrollLeft = drag.left - dx;
    view.scrollTop = drag.top - dy;
  });
  window.addEventListener("pointerup", () => {
    drag = null;
  });

  const detail = document.getElementById("drawing-detail");
  const describe = (e) => {
    const task = e.target.closest && e.target.closest("g.task");
    if (task) detail.textContent = task.querySelector("title").textContent;
  };
  svg.addEventListener("mouseover", describe);
  svg.addEventListener("focusin", describe);

  const highlight = (id, scrollTo) => {
    for (const old of document.querySelectorAll(".highlight")) old.classList.remove("highlight");
    const node = [...svg.querySelectorAll("g.task")].find((g) => g.dataset.id === id);
    const row = document.getElementById("task-" + id);
    if (node) node.classList.add("highlight");
    if (row) row.classList.add("highlight");
    const target = scrollTo === "table" ? row : node;
    if (target) target.scrollIntoView({ block: "center", inline: "center" });
  };
  view.addEventListener("click", (e) => {
    if (dragged) {
      dragged = false;
      return;
    }
    const task = e.target.closest("g.task");
    if (task) highlight(task.dataset.id, "table");
  });
  for (const link of document.querySelectorAll("a.find-in-drawing")) {
    link.addEventListener("click", (e) => {
      highlight(link.dataset.id, "drawing");
      e.preventDefault();
    });
  }
})();
