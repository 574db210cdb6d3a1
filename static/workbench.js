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
