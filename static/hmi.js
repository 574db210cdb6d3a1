// The station screen: keeps the connection to /ws/hmi/{cell} (hmi-view.js draws what it
// sends) and sends the operator's actions back. Reconnects by itself with backoff and
// shows when it is offline; an action pressed while offline is queued, visibly, and sent
// once the connection is back (the server counts each instruction once, so a resend is
// harmless).
//
// Done is guarded: it names the instruction it confirms, and takes effect only once that
// instruction has been on screen for the server's confirm time (a double tap, or a press
// meant for the step before, does nothing). The keyboard's Enter or Space count as Done
// only when no field or button has the focus, and not at the end of a scanner's burst of
// keys. Only the station that confirms the cell's steps may act; another shows them.
(function () {
  "use strict";
  const root = document.getElementById("hmi");
  const cell = root.dataset.cell;
  // The operator signed in at this station ("" for nobody: the page shows the sign-in).
  const signedIn = root.dataset.operator !== "";
  // The server's timings, written on the page.
  const heartbeatMs = Number(root.dataset.heartbeatMs);
  const silenceMs = Number(root.dataset.silenceMs);
  const confirmMs = Number(root.dataset.confirmMs);
  const $ = (id) => document.getElementById(id);
  let socket = null;
  let backoff = 250;
  let heard = Date.now();
  let snapshot = null;
  let pending = null; // an action waiting for the connection
  let sentFor = null; // the instruction id a Done or problem was sent for
  let confirms = false; // this screen confirms the cell's steps
  let shownAt = 0; // when the instruction on screen appeared
  let lastKey = 0; // when a key other than Enter was last typed (a scanner types fast)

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
        if (pending.instruction_id) {
          sentFor = pending.instruction_id;
        }
        pending = null;
      }
      doneButton();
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
        render();
      } else if (message.type === "confirms") {
        confirms = message.confirms;
        render();
      } else if (message.type === "error") {
        // Refused (e.g. "the change could not be saved; try again"): what was sent did not
        // count, so the same instruction's Done may be pressed again.
        sentFor = null;
        doneButton();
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

  function current() {
    const run = snapshot && snapshot.run;
    return run && run.instruction ? run.instruction : null;
  }

  function dialogOpen() {
    return !$("problem-dialog").hidden || !$("abort-dialog").hidden || !$("help-dialog").hidden;
  }

  function render() {
    if (!snapshot) {
      return;
    }
    const open = window.TandemView.render(snapshot, signedIn);
    const acting = signedIn && confirms;
    $("read-only").hidden = !signedIn || confirms;
    $("abort").hidden = !(open && acting);
    helpStatus(snapshot.help, acting);
    $("start-run").disabled = !acting;
    startWarning();
    const ins = current();
    if (!open) {
      $("problem-dialog").hidden = true;
      $("abort-dialog").hidden = true;
    }
    if (!ins || ins.id !== root.dataset.instruction) {
      root.dataset.instruction = ins ? ins.id : "";
      $("problem-dialog").hidden = true;
      $("note").value = "";
      shownAt = Date.now();
      arm();
    }
    $("buttons").hidden = !ins || !acting;
    doneButton();
  }

  // A new instruction: Done fills up over the confirm time, then counts.
  function arm() {
    const fill = $("done-fill");
    fill.style.transitionDuration = "0ms";
    fill.style.width = "0%";
    void fill.offsetWidth; // start the fill from empty
    fill.style.transitionDuration = confirmMs + "ms";
    fill.style.width = "100%";
    clearTimeout(arm.timer);
    arm.timer = setTimeout(doneButton, confirmMs);
  }

  function armed() {
    return Date.now() - shownAt >= confirmMs;
  }

  function doneButton() {
    const ins = current();
    const button = $("done");
    const queued = !!ins && !!pending && pending.instruction_id === ins.id;
    button.disabled = !ins || !confirms || !armed() || sentFor === ins.id || queued || dialogOpen();
    button.className = "done" + (queued ? " queued" : "");
    $("done-label").textContent = queued ? "Done: sent when the connection is back" : "Done";
  }

  function done() {
    const ins = current();
    if (!ins || !confirms || !armed() || sentFor === ins.id || dialogOpen()) {
      return;
    }
    if (socket && socket.readyState === WebSocket.OPEN) {
      sentFor = ins.id;
    }
    send({ type: "done", instruction_id: ins.id });
    doneButton();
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
    doneButton();
  }

  // The start form warns ahead of a run that cannot finish without a robot that is away.
  function startWarning() {
    const option = $("job").selectedOptions[0];
    const needs = option && option.dataset.needs ? option.dataset.needs.split(" ") : [];
    const away = needs.filter(function (robot) {
      const r = ((snapshot && snapshot.robots) || []).find(function (x) { return x.actor === robot; });
      return !r || !r.connected;
    });
    const box = $("start-warning");
    box.hidden = away.length === 0;
    box.textContent = away.length
      ? option.textContent + " cannot be finished without the robot " + away.join(", ") +
        ", which is not connected. A run started now stops where it needs the robot, and goes on when it is back."
      : "";
  }

  // Call for help: a reason from the short list and an optional note; the board shows it
  // at once, and this screen shows who is coming once a supervisor answers.
  let helpReason = "";
  function helpStatus(help, acting) {
    $("call-help").hidden = !acting || !!help;
    const box = $("help-status");
    box.hidden = !help;
    if (help) {
      box.textContent = help.coming
        ? "Help is coming: " + help.coming + "."
        : "Help called (" + help.words + "). A supervisor has been told.";
      box.classList.toggle("coming", !!help.coming);
      $("help-dialog").hidden = true;
    }
  }
  function openHelp() {
    helpReason = "";
    $("help-note").value = "";
    $("help-needs").hidden = true;
    document.querySelectorAll("#help-reasons .reason").forEach(function (b) { b.classList.remove("chosen"); });
    $("help-dialog").hidden = false;
    doneButton();
  }
  document.querySelectorAll("#help-reasons .reason").forEach(function (b) {
    b.addEventListener("click", function () {
      helpReason = b.dataset.reason;
      document.querySelectorAll("#help-reasons .reason").forEach(function (x) { x.classList.toggle("chosen", x === b); });
      $("help-needs").hidden = true;
    });
  });
  $("help-send").addEventListener("click", function () {
    if (!helpReason) {
      $("help-needs").hidden = false;
      return;
    }
    const note = $("help-note").value.trim();
    send({ type: "call_help", reason: helpReason, note: note || undefined });
    $("help-dialog").hidden = true;
    doneButton();
  });
  $("help-cancel").addEventListener("click", function () { $("help-dialog").hidden = true; doneButton(); });
  $("call-help").addEventListener("click", openHelp);

  // Abort: a confirmation with preset reasons, never without one.
  let abortReason = "";
  function openAbort() {
    abortReason = "";
    $("abort-other").value = "";
    $("abort-needs").hidden = true;
    document.querySelectorAll("#abort-reasons .reason").forEach(function (b) { b.classList.remove("chosen"); });
    $("abort-dialog").hidden = false;
    doneButton();
  }
  document.querySelectorAll("#abort-reasons .reason").forEach(function (b) {
    b.addEventListener("click", function () {
      abortReason = b.dataset.reason;
      $("abort-other").value = "";
      document.querySelectorAll("#abort-reasons .reason").forEach(function (x) { x.classList.toggle("chosen", x === b); });
      $("abort-needs").hidden = true;
    });
  });
  $("abort-confirm").addEventListener("click", function () {
    const reason = $("abort-other").value.trim() || abortReason;
    if (!reason) {
      $("abort-needs").hidden = false;
      return;
    }
    send({ type: "abort", reason: reason });
    $("abort-dialog").hidden = true;
    doneButton();
  });
  $("abort-cancel").addEventListener("click", function () { $("abort-dialog").hidden = true; doneButton(); });
  $("abort").addEventListener("click", openAbort);

  $("done").addEventListener("click", done);
  $("problem").addEventListener("click", function () {
    if (current()) {
      $("problem-dialog").hidden = false;
      doneButton();
    }
  });
  $("retry").addEventListener("click", function () { problem(true); });
  $("cannot").addEventListener("click", function () { problem(false); });
  $("cancel-problem").addEventListener("click", function () { $("problem-dialog").hidden = true; doneButton(); });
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
  $("job").addEventListener("change", startWarning);
  $("still-here").addEventListener("click", stillHere);
  document.addEventListener("pointerdown", stillHere, true);
  document.addEventListener("keydown", function (event) {
    stillHere();
    if (event.key !== " " && event.key !== "Enter") {
      lastKey = Date.now();
      return;
    }
    const target = event.target;
    const inControl = target && target !== document.body && /^(INPUT|SELECT|TEXTAREA|BUTTON)$/.test(target.tagName);
    // A badge scanner types its code then Enter within milliseconds: that Enter is not Done.
    const scanned = event.key === "Enter" && Date.now() - lastKey < 100;
    if (inControl || scanned || $("work").hidden || dialogOpen()) {
      return;
    }
    event.preventDefault();
    done();
  });

  connect();
})();
