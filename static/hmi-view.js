// The station screen's view: writes a snapshot from /ws/hmi/{cell} onto the page, in the
// operator's words (no task ids, no scheduler terms). It decides nothing and sends
// nothing; hmi.js owns the connection, the buttons and when Done may count.
(function () {
  "use strict";
  const $ = (id) => document.getElementById(id);

  const PHASES = {
    operator: "Your turn",
    robot: "The robot is working",
    recovery: "Fixing a problem",
    waiting: "Please wait",
    blocked: "Stopped",
    supervisor: "Waiting for a supervisor",
  };

  function show(id, visible) {
    $(id).hidden = !visible;
  }

  // The header names the run only while it is open: a finished run is the start form's news.
  function header(run, open) {
    if (open) {
      $("serial").value = ""; // the next product gets its own
    }
    const product = open ? [run.order && "order " + run.order, run.serial].filter(Boolean).join(" · ") : "";
    $("run-line").textContent = open ? run.job + (product ? " · " + product : "") + " · " + run.operator + " (level " + run.level + ")" : "";
  }

  function outcome(run) {
    const box = $("last-outcome");
    if (run && run.status === "finished") {
      box.textContent = "Run " + run.id + " finished: " + run.job + " is complete.";
    } else if (run && run.status === "aborted") {
      box.textContent = "Run " + run.id + " was aborted: " + (run.reason || "");
    } else {
      box.hidden = true;
      return;
    }
    box.hidden = false;
    $("start-title").textContent = "Start the next run";
  }

  // The robots' state, always in the same place: big, one line per robot.
  function robots(list) {
    const parts = (list || []).map(function (r) {
      const name = "Robot " + r.actor;
      if (!r.connected) {
        return name + ": OFFLINE";
      }
      if (r.doing) {
        return name + ": " + r.doing.title + " (" + Math.round(r.doing.progress * 100) + "%)";
      }
      return name + ": idle";
    });
    $("robot-status").textContent = parts.length ? parts.join(" · ") : "No robot in this cell";
    const away = (list || []).some(function (r) { return !r.connected; });
    $("robot").className = "robot" + (away ? " robot-away" : "");
  }

  // A robot that dropped out with work in hand: at once, what it was doing and what to
  // check; the countdown to its grace's end; then what changed when it ended.
  function offline(list, open) {
    const r = open ? (list || []).find(function (x) { return !x.connected && (x.doing || x.lost); }) : null;
    show("robot-offline", !!r);
    clearInterval(offline.timer);
    if (!r) {
      return;
    }
    if (r.doing) {
      $("robot-offline-title").textContent = "The robot " + r.actor + " is offline";
      $("robot-offline-text").textContent = "It was doing “" + r.doing.title +
        "” and may have stopped part way. Before you reach into the cell, check that the robot stands still, " +
        "its arm is clear of the part, and the part sits where it should.";
      const next = $("robot-offline-next");
      let left = r.grace_left_s || 0;
      const say = function () {
        next.textContent = left > 0
          ? "If it is not back within " + left + " s, “" + r.doing.title + "” counts as not done and the run goes on without the robot where it can."
          : "It did not come back in time: “" + r.doing.title + "” counts as not done.";
      };
      say();
      offline.timer = setInterval(function () { left = Math.max(0, left - 1); say(); }, 1000);
    } else {
      $("robot-offline-title").textContent = "The robot " + r.actor + " did not come back";
      $("robot-offline-text").textContent = "“" + r.lost + "” was not finished. Check the part before you go on.";
      $("robot-offline-next").textContent = "The run goes on with the work that can be done without the robot; it takes its work again once it is back.";
    }
  }

  function media(ins) {
    const image = $("image");
    const video = $("video");
    const src = ins.image ? "/media/" + encodeURIComponent(ins.image) : "";
    const isVideo = /\.(mp4|webm)$/i.test(src);
    show("media", !!src);
    show("media-missing", false);
    image.hidden = !src || isVideo;
    video.hidden = !src || !isVideo;
    if (isVideo && video.getAttribute("src") !== src) {
      video.src = src;
    } else if (src && !isVideo && image.getAttribute("src") !== src) {
      image.src = src;
    }
    $("instruction").className = "instruction" + (src ? " with-media" : "");
  }

  // A picture that does not load says so, instead of an empty frame.
  function broken() {
    $("image").hidden = true;
    $("video").hidden = true;
    show("media-missing", true);
  }
  $("image").addEventListener("error", broken);
  $("video").addEventListener("error", broken);

  function recovery(ins) {
    const box = $("recovery");
    if (!ins.recovery_title) {
      box.hidden = true;
      box.textContent = "";
      return;
    }
    box.textContent = ins.recovery_kind === "correct"
      ? "Instead of “" + ins.recovery_title + "”"
      : "Before “" + ins.recovery_title + "” is tried again";
    box.hidden = false;
  }

  function instruction(ins) {
    $("title").textContent = ins.title;
    // The default recovery tasks have no text of their own: the title says it all.
    $("text").textContent = ins.text === ins.title ? "" : ins.text;
    media(ins);
    recovery(ins);
  }

  // The step count follows the run: when the total changes, the screen says so once.
  function progress(run) {
    const line = "Step " + run.step + " of " + run.steps;
    const before = progress.steps;
    progress.steps = run.id + ":" + run.steps;
    const changed = before && before.split(":")[0] === String(run.id) && before !== progress.steps;
    $("progress").textContent = line + (changed ? " (the plan changed)" : "");
  }

  function work(run, robotsList) {
    const ins = run.instruction;
    const held = run.status === "waiting_for_supervisor";
    $("phase").textContent = PHASES[run.phase] || "";
    $("phase").className = "phase phase-" + run.phase;
    progress(run);
    show("instruction", !!ins);
    show("buttons", !!ins);
    show("blocked", run.status === "blocked" && !ins);
    show("held", held);
    show("waiting", !ins && run.status === "running");
    $("blocked-reason").textContent = run.status === "blocked" ? run.reason || "" : "";
    $("held-reason").textContent = held ? run.reason || "" : "";
    const told = run.held && run.held.told.length ? run.held.told.join(", ") : "";
    $("held-told").textContent = held
      ? (told ? "Told: " + told + ". " : "") + "A supervisor decides on the run's page whether the step is tried again, done by hand, or the run stopped. The screen changes by itself."
      : "";
    const busy = (robotsList || []).find(function (r) { return r.doing; });
    $("waiting-text").textContent = busy && busy.connected
      ? "The robot is doing “" + busy.doing.title + "”. Your next instruction appears here."
      : busy ? "The robot is offline; see above." : "Your next instruction appears here.";
    if (ins) {
      instruction(ins);
    } else {
      $("recovery").hidden = true;
    }
  }

  // The whole screen for one snapshot; `signedIn`: someone is signed in here.
  function render(snap, signedIn) {
    const run = snap.run;
    const open = !!run && ["running", "blocked", "waiting_for_supervisor"].indexOf(run.status) >= 0;
    show("start", !open && signedIn);
    show("work", open && signedIn);
    header(run, open);
    outcome(run);
    if (open) {
      work(run, snap.robots);
    }
    robots(snap.robots);
    offline(snap.robots, open);
    return open;
  }

  window.TandemView = { render: render };
})();
