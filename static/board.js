// The supervisor's board: keeps the connection to /ws/board and draws every cell from what
// it sends (a whole `floor` on connect, then a `cell` whenever one changes). Everything
// is built with createElement and textContent, so no text from a cell, a job or an operator
// is ever read as markup. Reconnects by itself with backoff. A cell that becomes blocked or
// waits for a supervisor, and a new call for help, sound once when the sound is on.
(function () {
  "use strict";
  const root = document.getElementById("board");
  const silenceMs = Number(root.dataset.silenceMs);
  const zone = root.dataset.zone || undefined;
  const list = document.getElementById("board-cells");
  const status = document.getElementById("board-connection");
  const sound = document.getElementById("board-sound");
  const cells = new Map(); // id -> the cell as last sent
  const alarmed = new Set(); // what has sounded already: "run:ID:state", "call:ID"
  let offset = 0; // server clock minus this browser's, ms
  let socket = null;
  let backoff = 250;
  let heard = Date.now();
  let first = true;

  sound.checked = localStorage.getItem("tandem.board.sound") === "on";
  sound.addEventListener("change", function () {
    localStorage.setItem("tandem.board.sound", sound.checked ? "on" : "off");
  });

  function el(tag, cls, text) {
    const node = document.createElement(tag);
    if (cls) node.className = cls;
    if (text !== undefined && text !== null) node.textContent = String(text);
    return node;
  }

  function clock(ms) {
    return new Date(ms).toLocaleTimeString([], { hour: "2-digit", minute: "2-digit", hourCycle: "h23", timeZone: zone });
  }

  function span(seconds) {
    const s = Math.max(0, Math.round(seconds));
    const m = Math.floor(s / 60);
    return m + ":" + String(s % 60).padStart(2, "0");
  }

  function form(action, label, fields, cls) {
    const f = el("form", "board-form " + (cls || ""));
    f.method = "post";
    f.action = action;
    for (const [name, value, placeholder] of fields) {
      const input = el("input");
      input.name = name;
      if (placeholder) {
        input.type = "text";
        input.placeholder = placeholder;
        input.required = true;
        input.maxLength = 500;
      } else {
        input.type = "hidden";
        input.value = value;
      }
      f.appendChild(input);
    }
    const button = el("button", "", label);
    button.type = "submit";
    f.appendChild(button);
    return f;
  }

  function line(dl, term, value, cls) {
    if (value === null || value === undefined || value === "") return;
    dl.appendChild(el("dt", "", term));
    dl.appendChild(el("dd", cls, value));
  }

  function elapsedText(run) {
    const now = Date.now() + offset;
    const elapsed = (now - run.started_at) / 1000;
    if (run.nominal_s === null || run.nominal_s === undefined) {
      return { text: span(elapsed), late: false };
    }
    const late = elapsed > run.nominal_s;
    return { text: span(elapsed) + " of " + span(run.nominal_s) + (late ? " (late)" : ""), late: late };
  }

  function card(cell) {
    const card = el("article", "board-cell state-" + cell.state);
    card.id = "board-cell-" + cell.id;
    card.dataset.state = cell.state;
    const run = cell.run;
    const head = el("h2");
    const link = el("a", "", cell.name);
    link.href = run ? "/runs/" + run.id : "/runs?cell=" + cell.id;
    head.appendChild(link);
    card.appendChild(head);
    card.appendChild(el("p", "board-state", cell.words));
    if (run) {
      const dl = el("dl", "board-run");
      line(dl, "Job", run.job);
      line(dl, "Order", run.order, "board-order");
      line(dl, "Serial", run.serial, "board-serial");
      line(dl, "Operator", run.operator, "board-operator");
      line(dl, "Step", run.step + " of " + run.steps, "board-step");
      const elapsed = elapsedText(run);
      line(dl, "Elapsed", elapsed.text, "board-elapsed" + (elapsed.late ? " late" : ""));
      card.appendChild(dl);
    }
    const robots = el("ul", "board-robots");
    for (const robot of cell.robots) {
      const text = robot.actor + ": " + (robot.connected ? (robot.doing ? robot.doing : "ready") : "offline" + (robot.doing ? " (was: " + robot.doing + ")" : ""));
      robots.appendChild(el("li", robot.connected ? "robot-online" : "robot-offline", text));
    }
    card.appendChild(robots);
    if (cell.help) {
      const help = cell.help;
      const box = el("div", "board-help" + (help.coming ? " coming" : ""));
      box.appendChild(el("p", "board-help-reason", "Help called: " + help.words));
      if (help.note) box.appendChild(el("p", "board-help-note", help.note));
      box.appendChild(el("p", "muted", "by " + help.raised_by + " at " + clock(help.raised_at)));
      if (help.coming) {
        box.appendChild(el("p", "board-help-coming", help.coming + " is coming"));
        box.appendChild(form("/board/help/" + help.id + "/resolve", "Resolved", [], "resolve"));
      } else {
        box.appendChild(form("/board/help/" + help.id + "/acknowledge", "I'm coming", [], "acknowledge"));
      }
      card.appendChild(box);
    }
    // A run that stands still is decided here: a held one resumed, either one aborted.
    if (run && (cell.state === "waiting" || cell.state === "blocked")) {
      const box = el("div", "board-resume");
      if (run.held) {
        box.appendChild(el("p", "", "Held: " + run.held));
        box.appendChild(form("/runs/" + run.id + "/resume", "Retry the step", [["how", "retry"], ["back", "board"]], "retry"));
        box.appendChild(form("/runs/" + run.id + "/resume", "Mark done by hand", [["how", "done_by_hand"], ["back", "board"], ["note", "", "who did it, and how"]], "by-hand"));
      }
      box.appendChild(form("/runs/" + run.id + "/abort", "Abort the run", [["back", "board"], ["reason", "", "why the run is aborted"]], "abort"));
      card.appendChild(box);
    }
    card.addEventListener("click", function (event) {
      if (event.target.closest("form, a, input, button")) return;
      location.href = link.href;
    });
    return card;
  }

  function alarm(cell) {
    const keys = [];
    if (cell.run && (cell.state === "blocked" || cell.state === "waiting")) {
      keys.push("run:" + cell.run.id + ":" + cell.state);
    }
    if (cell.help) keys.push("call:" + cell.help.id);
    let fresh = false;
    for (const key of keys) {
      if (!alarmed.has(key)) {
        alarmed.add(key);
        fresh = true;
      }
    }
    if (fresh && !first && sound.checked) beep();
  }

  function beep() {
    try {
      const audio = new AudioContext();
      const tone = audio.createOscillator();
      tone.frequency.value = 880;
      tone.connect(audio.destination);
      tone.start();
      tone.stop(audio.currentTime + 0.3);
    } catch (e) {
      // No sound on this browser: the board still shows it.
    }
  }

  function show(cell) {
    cells.set(cell.id, cell);
    alarm(cell);
    const drawn = card(cell);
    const old = document.getElementById(drawn.id);
    if (old) {
      // Leave a form being filled in alone until it is sent.
      if (old.contains(document.activeElement) && document.activeElement.tagName === "INPUT") return;
      old.replaceWith(drawn);
    } else {
      list.appendChild(drawn);
    }
  }

  function connect() {
    const scheme = location.protocol === "https:" ? "wss" : "ws";
    socket = new WebSocket(scheme + "://" + location.host + "/ws/board");
    socket.onopen = function () {
      backoff = 250;
      heard = Date.now();
      status.textContent = "live";
      status.className = "board-connection live";
    };
    socket.onmessage = function (event) {
      heard = Date.now();
      let message;
      try {
        message = JSON.parse(event.data);
      } catch (e) {
        return;
      }
      if (message.now) offset = message.now - Date.now();
      if (message.type === "floor") {
        list.replaceChildren();
        for (const cell of message.cells) show(cell);
        document.getElementById("board-empty").hidden = message.cells.length > 0;
        first = false;
      } else if (message.type === "cell") {
        // A cell added while the board is open comes as a cell of its own.
        show(message.cell);
        document.getElementById("board-empty").hidden = true;
      }
    };
    socket.onclose = function () {
      socket = null;
      status.textContent = "offline: reconnecting…";
      status.className = "board-connection offline";
      setTimeout(connect, backoff);
      backoff = Math.min(backoff * 2, 5000);
    };
  }

  // Each second: the elapsed times move on, and a connection silent too long is dropped
  // (the reconnect brings the whole floor again).
  setInterval(function () {
    for (const cell of cells.values()) {
      if (!cell.run) continue;
      const node = document.querySelector("#board-cell-" + cell.id + " .board-elapsed");
      if (!node) continue;
      const elapsed = elapsedText(cell.run);
      node.textContent = elapsed.text;
      node.classList.toggle("late", elapsed.late);
    }
    if (socket && Date.now() - heard > silenceMs) socket.close();
  }, 1000);

  connect();
})();
