// "/agents/{name}": choose a state (and optionally the chosen action, the actions compared,
// the method and the style); the page shows POST /explain's answer. The URL holds the
// question (?state=...&chosen=...&actions=a,b&method=...&style=...&version=...; for image
// agents ?sample=... names a sample observation), so a link gives the same panel.
"use strict";

(async () => {
  const { api, el, status, renderAnswer, ratingForm, METHOD_WORDS, cap } = XRL;
  const name = decodeURIComponent(location.pathname.split("/")[2] || "");
  const form = document.getElementById("ask");
  const msg = document.getElementById("status");
  const out = document.getElementById("answer");
  const rating = document.getElementById("rating");
  document.getElementById("live-link").href = "/agents/" + encodeURIComponent(name) + "/live";
  const params = new URLSearchParams(location.search);
  let agent;
  try {
    agent = (await api("/v1/agents/" + encodeURIComponent(name))).body;
  } catch (err) {
    document.getElementById("title").textContent = "Unknown agent";
    return status(msg, "Could not load agent " + name + ": " + err.message, "error");
  }
  document.title = "xrl-explain: " + agent.name;
  document.getElementById("title").textContent = agent.name;
  document.getElementById("goal").textContent = "Goal: " + agent.goal
    + (agent.description ? ". " + agent.description : "");
  const discrete = agent.observation.type === "discrete";
  let image = null;  // a data: URL of the uploaded PNG, or of the sample picked
  let sample = null;  // the sample's name
  let samples = null;  // the choice of the agent's sample observations (samples.js)

  // The form, built from the agent's own words.
  let stateInput;
  if (discrete) {
    stateInput = el("select", { id: "state", name: "state" });
    const labels = agent.observation.labels
      || Array.from({ length: agent.observation.n }, (_, i) => String(i));
    labels.forEach((label) => stateInput.append(el("option", { value: label }, label)));
    form.append(el("div", {}, el("label", { for: "state" }, "Where is the robot?"), stateInput));
  } else {
    const shape = agent.observation.shape.join(" \u00d7 ");
    stateInput = el("input", { type: "file", id: "state", name: "state", accept: "image/png",
                               "aria-describedby": "state-help" });
    stateInput.addEventListener("change", () => {
      const file = stateInput.files[0];
      if (!file) return;
      const reader = new FileReader();
      reader.onload = () => {
        image = reader.result;
        sample = null;
        if (samples) samples.clear();
        ask();
      };
      reader.readAsDataURL(file);
    });
    form.append(el("div", { class: "wide" },
      el("label", { for: "state" }, "What does the robot see? (a PNG image)"), stateInput,
      el("p", { class: "muted", id: "state-help" }, "An image of " + shape + " pixels from the robot's camera.")));
    if (agent.samples && agent.samples.length) {
      samples = XRLSamples.picker(agent, (url, name) => {
        image = url;
        sample = name;
        stateInput.value = "";
        if (url) ask();
      }, (err) => status(msg, "Could not load the sample: " + err.message, "error"));
      form.append(samples.node);
    }
  }
  const chosenInput = el("select", { id: "chosen", name: "chosen" },
    el("option", { value: "" }, "the robot's own choice"));
  agent.actions.forEach((a) => chosenInput.append(el("option", { value: a.id }, cap(a.phrase))));
  form.append(el("div", {}, el("label", { for: "chosen" }, "Which action was chosen?"), chosenInput));
  const versionInput = el("select", { id: "version", name: "version" });
  for (const [alias, v] of Object.entries(agent.aliases)) {
    versionInput.append(el("option", { value: alias }, alias + " (version " + v + ")"));
  }
  if (agent.aliases.production !== undefined) versionInput.value = "production";
  form.append(el("div", {}, el("label", { for: "version" }, "Which version?"), versionInput));

  const compared = el("fieldset", { class: "wide" }, el("legend", {}, "Actions compared"));
  agent.actions.forEach((a) => {
    const id = "cmp-" + a.id;
    compared.append(el("label", { for: id },
      el("input", { type: "checkbox", id, value: a.id, checked: true }), cap(a.phrase)));
  });
  form.append(compared);
  const styleSet = el("fieldset", {}, el("legend", {}, "Explain with"));
  [["probability", "probability of success"], ["q_value", "Q-values (the baseline)"]]
    .forEach(([v, words]) => styleSet.append(el("label", { for: "style-" + v },
      el("input", { type: "radio", name: "style", id: "style-" + v, value: v,
                    checked: v === "probability" }), words)));
  form.append(styleSet);
  const methodSet = el("fieldset", { id: "methods" }, el("legend", {}, "Probability estimated"));
  form.append(methodSet);
  form.append(el("div", {}, el("button", { type: "submit" }, "Explain")));

  // The question in the URL fills the form.
  if (params.get("state") !== null && discrete) stateInput.value = params.get("state");
  if (params.get("chosen")) chosenInput.value = params.get("chosen");
  if (params.get("version")) versionInput.value = params.get("version");
  if (params.get("style") === "q_value") document.getElementById("style-q_value").checked = true;
  if (params.get("actions")) {
    const wanted = new Set(params.get("actions").split(","));
    compared.querySelectorAll("input").forEach((c) => { c.checked = wanted.has(c.value); });
  }
  let method = params.get("method") || null;

  function methodRadios(available, used) {
    methodSet.querySelectorAll("label").forEach((n) => n.remove());
    for (const m of available) {
      const input = el("input", { type: "radio", name: "method", id: "method-" + m, value: m,
                                  checked: m === used });
      input.addEventListener("change", () => { method = m; ask(); });
      methodSet.append(el("label", { for: "method-" + m }, input, METHOD_WORDS[m]));
    }
  }

  function question() {
    const body = { agent: agent.name };
    const v = versionInput.value;
    if (v) body.alias = v;
    body.state = discrete ? stateValue(stateInput.value) : image;
    if (chosenInput.value) body.chosen_action = chosenInput.value;
    const acts = [...compared.querySelectorAll("input:checked")].map((c) => c.value);
    if (acts.length && acts.length < agent.actions.length) body.actions = acts;
    const style = form.querySelector("input[name=style]:checked").value;
    if (style !== "probability") body.style = style;
    if (method) {
      body.methods = [method, ...["memory", "learning", "introspection"].filter((m) => m !== method)];
    }
    return body;
  }

  function stateValue(text) {
    const labels = agent.observation.labels;
    return labels ? text : Number(text);
  }

  function remember(body) {
    const p = new URLSearchParams();
    if (discrete) p.set("state", String(body.state));
    if (sample) p.set("sample", sample);
    if (body.chosen_action) p.set("chosen", body.chosen_action);
    if (body.actions) p.set("actions", body.actions.join(","));
    if (method) p.set("method", method);
    if (body.style) p.set("style", body.style);
    if (body.alias && body.alias !== "production") p.set("version", body.alias);
    history.replaceState(null, "", location.pathname + (p.toString() ? "?" + p : ""));
  }

  async function ask() {
    if (!discrete && !image) return status(msg, "Choose a PNG image first.");
    const body = question();
    if (body.methods) {
      // A method this version lacks: ask again without it (the service says which it has).
      body.methods = body.methods.filter((m) => !unavailable.has(m));
    }
    status(msg, "Asking the robot…");
    let answer;
    try {
      answer = (await api("/explain", { json: body })).body;
    } catch (err) {
      const missing = /method '(\w+)' is not available/.exec(err.message);
      if (err.status === 422 && missing && !unavailable.has(missing[1])) {
        unavailable.add(missing[1]);
        if (method === missing[1]) method = null;
        return ask();
      }
      out.replaceChildren();
      rating.replaceChildren();
      return status(msg, "The robot could not explain this: " + err.message, "error");
    }
    status(msg, "");
    remember(body);
    methodRadios(XRL.methodsOf(answer), answer.method);
    renderAnswer(out, answer, agent);
    rating.replaceChildren(ratingForm("rate", (r) => api("/v1/ratings", { json: {
      agent: answer.agent, version: answer.version,
      state: answer.state_label !== null ? answer.state_label
        : answer.state !== null ? answer.state : "image",
      chosen_action: answer.chosen_action, style: answer.style, method: answer.method,
      explanation: answer.explanation, rating: r, source: "panel" } })));
  }
  const unavailable = new Set();

  form.addEventListener("submit", (e) => { e.preventDefault(); ask(); });
  for (const input of [stateInput, chosenInput, versionInput]) {
    if (input !== stateInput || discrete) input.addEventListener("change", ask);
  }
  form.querySelectorAll("input[name=style], #ask fieldset input[type=checkbox]")
    .forEach((i) => i.addEventListener("change", ask));
  if (discrete) ask();
  else if (samples && params.get("sample")) samples.choose(params.get("sample"));
})();
