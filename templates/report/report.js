// actgen report: the trace player, findings, Gantt hover and code beside the model. No network.
"use strict";
(function () {
  const data = JSON.parse(document.getElementById("report-data").textContent);
  const tooltip = document.getElementById("tooltip");
  const views = new Map();

  function escapeText(text) {
    const span = document.createElement("span");
    span.textContent = text;
    return span.innerHTML;
  }

  function setup(section, info) {
    const view = { section, info, traces: new Map(), trace: null, step: 0, lit: [], timer: null };
    for (const trace of info.traces) view.traces.set(trace.id, trace);
    view.nodes = new Map();
    section.querySelectorAll("svg.diagram g.node").forEach((g) => view.nodes.set(g.dataset.node, g));
    view.edges = new Map();
    section.querySelectorAll("svg.diagram g.edge").forEach((g) => view.edges.set(Number(g.dataset.edge), g));
    view.lanes = new Map();
    section.querySelectorAll("svg.diagram g.lane").forEach((g) => view.lanes.set(g.dataset.lane, g));
    const q = (cls) => section.querySelector("." + cls);
    view.select = q("trace-select");
    view.scrub = q("scrub");
    view.stepNo = q("step-no");
    view.stepLabel = q("step-label");
    view.playButton = q("play");
    view.select.addEventListener("change", () => setTrace(view, view.select.value));
    q("first").addEventListener("click", () => go(view, 0));
    q("prev").addEventListener("click", () => go(view, view.step - 1));
    q("next").addEventListener("click", () => go(view, view.step + 1));
    q("last").addEventListener("click", () => go(view, Infinity));
    view.playButton.addEventListener("click", () => togglePlay(view));
    view.scrub.addEventListener("input", () => go(view, Number(view.scrub.value)));
    section.querySelectorAll("tr.finding").forEach((row) => {
      const jump = () => {
        section.querySelectorAll("tr.finding.selected").forEach((r) => r.classList.remove("selected"));
        row.classList.add("selected");
        setTrace(view, row.dataset.trace);
        go(view, 0);
        view.section.querySelector(".player").scrollIntoView({ block: "nearest" });
      };
      row.addEventListener("click", jump);
      row.addEventListener("keydown", (e) => { if (e.key === "Enter") jump(); });
    });
    view.nodes.forEach((g, id) => g.addEventListener("click", () => showCode(view, id)));
    section.querySelectorAll("rect.g-bar").forEach((bar) => {
      bar.addEventListener("mousemove", (e) => {
        const d = bar.dataset;
        tooltip.innerHTML = "<b>" + escapeText(d.node) + "</b><br>" + escapeText(d.path) + "<br>lane " + escapeText(d.lane || "(none)") +
          "<br>" + escapeText(d.start) + " s \u2013 " + escapeText(d.end) + " s";
        tooltip.hidden = false;
        tooltip.style.left = e.pageX + 12 + "px";
        tooltip.style.top = e.pageY + 12 + "px";
      });
      bar.addEventListener("mouseleave", () => { tooltip.hidden = true; });
    });
    if (info.traces.length) setTrace(view, info.traces[0].id);
    else view.stepLabel.textContent = "no trace";
    return view;
  }

  function setTrace(view, id) {
    const trace = view.traces.get(id);
    if (!trace) return;
    stop(view);
    view.trace = trace;
    view.select.value = id;
    view.scrub.max = String(trace.steps.length - 1);
    go(view, 0);
  }

  function clear(view) {
    for (const [el, cls] of view.lit) el.classList.remove(cls);
    view.lit.length = 0;
  }

  function light(view, el, cls) {
    if (!el) return;
    el.classList.add(cls);
    view.lit.push([el, cls]);
  }

  function go(view, index) {
    if (!view.trace) return;
    const steps = view.trace.steps;
    const i = Math.max(0, Math.min(steps.length - 1, index));
    const step = steps[i];
    clear(view);
    for (const id of step.active) light(view, view.nodes.get(id), "active");
    for (const id of step.current) light(view, view.nodes.get(id), "current");
    if (step.edges) for (const e of step.edges) light(view, view.edges.get(e), "marked");
    if (step.bad) for (const id of step.bad) light(view, view.nodes.get(id), "bad");
    if (step.lane !== undefined) light(view, view.lanes.get(step.lane), "bad");
    view.step = i;
    view.scrub.value = String(i);
    view.stepNo.textContent = "step " + (i + 1) + " / " + steps.length;
    view.stepLabel.textContent = step.label;
    if (i === steps.length - 1) stop(view);
  }

  function stop(view) {
    if (view.timer !== null) clearInterval(view.timer);
    view.timer = null;
    view.playButton.textContent = "\u25b6";
  }

  function togglePlay(view) {
    if (view.timer !== null) return stop(view);
    if (view.trace && view.step >= view.trace.steps.length - 1) go(view, 0);
    view.playButton.textContent = "\u275a\u275a";
    view.timer = setInterval(() => go(view, view.step + 1), 250);
  }

  function showCode(view, id) {
    const body = view.section.querySelector(".code-body");
    body.textContent = "";
    view.nodes.forEach((g) => g.classList.remove("selected"));
    const g = view.nodes.get(id);
    if (g) g.classList.add("selected");
    const heading = document.createElement("h3");
    heading.textContent = "node " + id;
    body.appendChild(heading);
    if (!view.info.code.length) {
      body.appendChild(Object.assign(document.createElement("p"), { textContent: "No generated code for this activity." }));
      return;
    }
    for (const code of view.info.code) {
      const hits = new Set(code.nodes[id] || []);
      const block = document.createElement("div");
      block.className = "lang";
      block.dataset.language = code.language;
      const title = document.createElement("h4");
      title.textContent = code.language + " \u2014 " + code.file + (hits.size ? " (" + hits.size + " line" + (hits.size > 1 ? "s" : "") + ")" : " (no lines of its own)");
      block.appendChild(title);
      const pre = document.createElement("pre");
      code.lines.forEach((text, k) => {
        const line = document.createElement("span");
        const number = code.first + k;
        line.className = "line" + (hits.has(number) ? " hit" : "");
        line.dataset.line = String(number);
        line.textContent = String(number).padStart(5) + "  " + text + "\n";
        pre.appendChild(line);
      });
      block.appendChild(pre);
      body.appendChild(block);
      const first = pre.querySelector(".hit");
      if (first) pre.scrollTop = first.offsetTop - pre.offsetTop - 20;
    }
  }

  function showView(name) {
    document.querySelectorAll("section.view").forEach((s) => { s.hidden = s.dataset.view !== name; });
    document.querySelectorAll("button.view-tab").forEach((b) => b.classList.toggle("on", b.dataset.view === name));
    current = views.get(name);
  }

  let current = null;
  document.querySelectorAll("section.view").forEach((section, k) => views.set(section.dataset.view, setup(section, data.views[k])));
  document.querySelectorAll("button.view-tab").forEach((b) => b.addEventListener("click", () => showView(b.dataset.view)));
  document.addEventListener("keydown", (e) => {
    if (!current || e.target.tagName === "SELECT" || e.target.tagName === "INPUT") return;
    const keys = { ArrowRight: 1, ArrowLeft: -1 };
    if (e.key in keys) go(current, current.step + keys[e.key]);
    else if (e.key === "Home") go(current, 0);
    else if (e.key === "End") go(current, Infinity);
    else if (e.key === " ") { e.preventDefault(); togglePlay(current); }
  });
  if (data.views.length) showView(data.views[0].name);
  // for scripted use (and the browser tests): the same operations the buttons perform
  window.actgenReport = {
    view: (name) => showView(name),
    trace: (id) => setTrace(current, id),
    go: (i) => go(current, i),
    state: () => ({ view: current && current.info.name, trace: current && current.trace && current.trace.id, step: current && current.step }),
  };
})();
