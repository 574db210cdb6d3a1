// The station screen: shows the snapshot the server sends over /ws/hmi/{cell} and sends
// the operator's actions back. Reconnects by itself with backoff and shows when it is
// offline; an action pressed while offline is sent once the connection is back (the
// server counts each instruction once, so a resend is harmless). A Done or problem report
// is sent once per instruction, unless the server refused it or the connection it went
// out on closed: then pressing again sends it again.
(function () {
  "use strict";
  const root = document.getElementById("hmi");
  const cell = root.dataset.cell;
  // The operator signed in at this station ("" for nobody: the page shows the sign-in).
  const signedIn = root.dataset.operator !== "";
  // The server's timings (its heartbeat setting), written on the page.
  const heartbeatMs = Number(root.dataset.heartbeatMs);
  const silenceMs = Number(root.dataset.silenceMs);
  const $ = (id) => document.getElementById(id);
  let socket = null;
  let backoff = 250;
  let heard = Date.now();
  let snapshot = null;
  let pending = null; // an action waiting for the connection
  let sentFor = null; // the instruction id a Done or problem was sent for

  function connect() {
    const scheme = location.protocol === "https:" ? "wss" : "ws";
    socket = new WebSocket(scheme + "://" + location.host + "/ws/hmi/" + cell);
    socket.onopen = function () {
      backoff = 250;
      heard = Date.now();
      setOnline(true);
      // An answer to what went out on the old connection may have been lost with it.
      sentFor = null;
      if (pending) {
        socket.send(JSON.stringify(pending));
        pending = null;
      }
    };
    socket.onmessage = function (event) {
      heard = Date.now();
      let message;
      try {
        message = JSON.parse(event.data);
      } catch (e) {
        return;
      }
      if (message.type === "snapshot") {
        snapshot = message;
        render(message);
      } else if (message.type === "error") {
        // Refused (e.g. "the change could not be saved; try again"): what was sent did not
        // count, so the same instruction's Done may be pressed again.
        sentFor = null;
        showMessage(message.message);
      } else if (message.type === "idle_warning") {
        warnIdle(message.seconds);
      } else if (message.type === "signed_out") {
        // The sign-in shows again; a run in progress stays as it is.
        location.reload();
      }
    };
    socket.onclose = function () {
      setOnline(false);
      socket = null;
      setTimeout(connect, backoff);
      backoff = Math.min(backoff * 2, 4000);
    };
  }

  // Heartbeats both ways: ours as often as the server's; a connection that went quiet (no
  // heartbeat from the server for the silence the server allows) is closed so that a new
  // one is made.
  setInterval(function () {
    if (socket && socket.readyState === WebSocket.OPEN) {
      if (Date.now() - heard > silenceMs) {
        socket.close();
      } else if (Date.now() - (send.last || 0) > heartbeatMs) {
        send({ type: "heartbeat" });
      }
    }
  }, Math.min(1000, heartbeatMs));

  function setOnline(online) {
    const badge = $("connection");
    badge.textContent = online ? "Online" : "Offline: reconnecting…";
    badge.className = "connection " + (online ? "online" : "offline");
  }

  function send(message) {
    send.last = Date.now();
    if (socket && socket.readyState === WebSocket.OPEN) {
      socket.send(JSON.stringify(message));
    } else {
      pending = message;
    }
  }

  function showMessage(text) {
    const box = $("message");
    box.textContent = text;
    box.hidden = false;
    clearTimeout(showMessage.timer);
    showMessage.timer = setTimeout(function () { box.hidden = true; }, 6000);
  }

  // The inactivity warning: a countdown until the server signs the operator out; any touch
  // or key on the screen answers it.
  function warnIdle(seconds) {
    const box = $("idle-warning");
    let left = seconds;
    $("idle-left").textContent = left;
    box.hidden = false;
    clearInterval(warnIdle.timer);
    warnIdle.timer = setInterval(function () {
      left = Math.max(0, left - 1);
      $("idle-left").textContent = left;
    }, 1000);
  }

  function stillHere() {
    if ($("idle-warning").hidden) {
      return;
    }
    clearInterval(warnIdle.timer);
    $("idle-warning").hidden = true;
    send({ type: "still_here" });
  }

  function render(snap) {
    const run = snap.run;
    const open = run && (run.status === "running" || run.status === "blocked");
    $("start").hidden = open || !signedIn;
    $("work").hidden = !open || !signedIn;
    if (open) {
      $("serial").value = ""; // the next product gets its own
    }
    const product = run ? [run.order && "order " + run.order, run.serial].filter(Boolean).join(" · ") : "";
    $("run-line").textContent = run ? run.job + (product ? " · " + product : "") + " · " + run.operator + " (level " + run.level + ")" : "";
    const outcome = $("last-outcome");
    if (run && run.status === "finished") {
      outcome.textContent = "Run " + run.id + " finished: " + run.job + " is complete.";
      outcome.hidden = false;
      $("start-title").textContent = "Start the next run";
    } else if (run && run.status === "aborted") {
      outcome.textContent = "Run " + run.id + " was aborted: " + (run.reason || "");
      outcome.hidden = false;
      $("start-title").textContent = "Start the next run";
    } else {
      outcome.hidden = true;
    }
    if (open) {
      renderWork(run);
    }
    renderRobots(snap.robots);
  }

  const PHASES = {
    operator: "Your turn",
    robot: "Robot working",
    recovery: "Recovery",
    waiting: "Waiting",
    blocked: "Blocked",
  };

  function renderWork(run) {
    const ins = run.instruction;
    $("phase").textContent = PHASES[run.phase] || run.phase;
    $("phase").className = "phase phase-" + run.phase;
    $("progress").textContent = "Step " + run.step + " of " + run.steps;
    $("instruction").hidden = !ins;
    $("buttons").hidden = !ins;
    $("blocked").hidden = !(run.status === "blocked" && !ins);
    $("waiting").hidden = !!ins || run.status === "blocked";
    $("blocked-reason").textContent = run.reason || "";
    if (!ins) {
      $("kind").textContent = "";
      $("recovery").hidden = true;
      $("problem-dialog").hidden = true;
      return;
    }
    if (ins.id !== root.dataset.instruction) {
      root.dataset.instruction = ins.id;
      $("problem-dialog").hidden = true;
      $("note").value = "";
    }
    $("title").textContent = ins.title;
    // The default recovery tasks have no text of their own: the title says it all.
    $("text").textContent = ins.text === ins.title ? "" : ins.text;
    const image = $("image");
    if (ins.image) {
      image.src = "/static/" + ins.image;
      image.hidden = false;
    } else {
      image.hidden = true;
    }
    $("kind").textContent = ins.kind === "merged" ? "Merged instruction" : "Step by step";
    const recovery = $("recovery");
    if (ins.recovery_of) {
      recovery.textContent = "Recovery for " + ins.recovery_of +
        (ins.recovery_kind === "correct" ? " (corrective path)" : " (restoring path)");
      recovery.hidden = false;
    } else {
      recovery.hidden = true;
    }
  }

  function renderRobots(robots) {
    const parts = (robots || []).map(function (r) {
      const name = "Robot " + r.actor;
      if (!r.connected) {
        return name + ": offline";
      }
      if (r.doing) {
        return name + ": " + r.doing.title + " (" + Math.round(r.doing.progress * 100) + "%)";
      }
      return name + ": idle";
    });
    $("robot-status").textContent = parts.length ? parts.join(" · ") : "none";
  }

  function current() {
    const run = snapshot && snapshot.run;
    return run && run.instruction ? run.instruction : null;
  }

  function done() {
    const ins = current();
    if (!ins || sentFor === ins.id || !$("problem-dialog").hidden) {
      return;
    }
    sentFor = ins.id;
    send({ type: "done", instruction_id: ins.id });
  }

  function problem(retry) {
    const ins = current();
    if (!ins || sentFor === ins.id) {
      return;
    }
    sentFor = ins.id;
    const note = $("note").value.trim();
    const message = { type: "problem", instruction_id: ins.id, retry: retry };
    if (note) {
      message.note = note;
    }
    send(message);
    $("problem-dialog").hidden = true;
  }

  $("done").addEventListener("click", done);
  $("problem").addEventListener("click", function () {
    if (current()) {
      $("problem-dialog").hidden = false;
    }
  });
  $("retry").addEventListener("click", function () { problem(true); });
  $("cannot").addEventListener("click", function () { problem(false); });
  $("cancel-problem").addEventListener("click", function () { $("problem-dialog").hidden = true; });
  $("abort").addEventListener("click", function () {
    const reason = window.prompt("Why is the run aborted?");
    if (reason && reason.trim()) {
      send({ type: "abort", reason: reason.trim() });
    }
  });
  $("start-run").addEventListener("click", function () {
    // A work order or a serial makes the run one product's (docs/plant.md).
    const order = $("order") ? $("order").selectedOptions[0] : null;
    const serial = $("serial").value.trim();
    if ((order && order.value) || serial) {
      const job = order && order.value ? Number(order.dataset.job) : Number($("job").value);
      send({ type: "start_product", job: job, order: order && order.value ? order.value : undefined, serial: serial || undefined });
    } else {
      send({ type: "start_run", job: Number($("job").value) });
    }
  });
  // A scanner types the serial and Enter: that starts the run.
  $("serial").addEventListener("keydown", function (event) {
    if (event.key === "Enter") {
      event.preventDefault();
      $("start-run").click();
    }
  });
  $("still-here").addEventListener("click", stillHere);
  document.addEventListener("pointerdown", stillHere, true);
  document.addEventListener("keydown", function (event) {
    stillHere();
    if (event.key !== " " && event.key !== "Enter") {
      return;
    }
    const tag = event.target && event.target.tagName;
    if (tag === "INPUT" || tag === "SELECT" || tag === "TEXTAREA") {
      return;
    }
    if ($("work").hidden || !$("problem-dialog").hidden) {
      return;
    }
    event.preventDefault();
    done();
  });

  connect();
})();
