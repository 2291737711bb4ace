// Shared by xrl-explain's pages: API calls (with the key a person typed, if the service
// wants one), building elements from text only (never markup), and one explanation's view.
"use strict";

const XRL = (() => {
  const KEY = "xrl-explain-key";

  class ApiError extends Error {
    constructor(status, detail) {
      super(detail);
      this.status = status;
    }
  }

  // The request headers of this service's API: the key a person typed, if any.
  function headers(extra) {
    const h = Object.assign({}, extra || {});
    const key = sessionStorage.getItem(KEY);
    if (key) h.Authorization = "Bearer " + key;
    return h;
  }

  function detailOf(body) {
    if (!body || body.detail === undefined) return "";
    if (typeof body.detail === "string") return body.detail;
    return body.detail.map((d) => d.msg).join("; ");
  }

  // fetch() a JSON endpoint of this service; a 401 shows the key form and rejects.
  async function api(path, options) {
    const opts = Object.assign({}, options || {});
    opts.headers = headers(opts.headers);
    if (opts.json !== undefined) {
      opts.method = opts.method || "POST";
      opts.headers["Content-Type"] = "application/json";
      opts.body = JSON.stringify(opts.json);
      delete opts.json;
    }
    const res = await fetch(path, opts);
    if (res.status === 401) askForKey();
    if (res.status === 204 || res.status === 304) return { status: res.status, body: null, res };
    let body = null;
    const type = res.headers.get("content-type") || "";
    body = type.includes("json") ? await res.json()
      : type.startsWith("image/") ? await res.blob() : await res.text();
    if (!res.ok) throw new ApiError(res.status, detailOf(body) || res.statusText);
    return { status: res.status, body, res };
  }

  // el("p", {class: "x"}, "text", child): strings become text nodes, never HTML; `style`
  // takes an object of CSS properties.
  function el(tag, attrs, ...children) {
    const node = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (v === null || v === undefined || v === false) continue;
      if (k === "text") node.textContent = v;
      else if (k === "style") Object.assign(node.style, v);  // CSSOM: allowed by the CSP
      else node.setAttribute(k, v === true ? "" : String(v));
    }
    for (const c of children) {
      if (c === null || c === undefined) continue;
      node.append(typeof c === "string" ? document.createTextNode(c) : c);
    }
    return node;
  }

  // The service's own percent format (xrl_core.explain.format_percent): 0.958 -> "95.8%",
  // never 100% or 0% for a value that is not exactly that.
  function percent(p) {
    const v = Math.min(Math.max(Number(p), 0), 1);
    const w = v * 100, t = w * 10;
    let s = w.toFixed(1);
    if (t - Math.floor(t) === 0.5) {  // an exact tie: Python rounds it to even
      let r = Math.floor(t);
      if (r % 2 === 1) r += 1;
      s = (r / 10).toFixed(1);
    }
    if (s === "100.0" && v < 1) s = "99.9";
    else if (s === "0.0" && v > 0) s = "0.1";
    if (s.endsWith(".0")) s = s.slice(0, -2);
    return s + "%";
  }

  function qText(q) {
    let s = Number(q).toFixed(3).replace(/0+$/, "").replace(/\.$/, "");
    if (s === "-0" || s === "") s = "0";
    return s;
  }

  function status(node, text, kind) {
    node.textContent = text;
    node.className = "status" + (kind ? " " + kind : "");
  }

  function askForKey() {
    const box = document.getElementById("keybox");
    if (!box || box.childElementCount) return;
    const input = el("input", { type: "password", id: "api-key", autocomplete: "off" });
    const form = el("form", {},
      el("div", {}, el("label", { for: "api-key" }, "API key"), input),
      el("button", { type: "submit" }, "Use this key"));
    form.addEventListener("submit", (e) => {
      e.preventDefault();
      sessionStorage.setItem(KEY, input.value.trim());
      location.reload();
    });
    box.append(el("p", {}, "This service asks for an API key to read explanations."), form);
    box.hidden = false;
  }

  function methodsOf(answer) {
    const p = answer.actions[0].probabilities;
    return ["memory", "learning", "introspection"].filter((m) => p[m]);
  }

  const METHOD_WORDS = {
    memory: "from experience (memory)",
    learning: "learned (learning)",
    introspection: "from its values (introspection)",
  };

  // One answer of POST /explain: the sentence large, the counterfactuals, one bar per
  // action, and the numbers behind them in "details". Every number is the answer's.
  function renderAnswer(container, answer, agent) {
    container.replaceChildren();
    const m = answer.method;
    const chosen = answer.chosen_action;
    const where = answer.state_label !== null ? answer.state_label
      : answer.state !== null ? "state " + answer.state : "this situation";
    container.append(
      el("p", { class: "situation" }, "In " + where + ", the robot chose to "
        + phraseOf(answer, chosen) + "."),
      el("p", { class: "sentence", id: "sentence" }, answer.explanation));
    if (answer.counterfactuals.length) {
      const ul = el("ul", { class: "counterfactuals", "aria-label": "Why not the others" });
      for (const c of answer.counterfactuals) ul.append(el("li", {}, c));
      container.append(ul);
    }
    const qStyle = answer.style === "q_value";
    const goal = agent && agent.goal ? agent.goal : "success";
    const bars = el("ul", { class: "bars", id: "bars", "aria-label": qStyle
      ? "Q-value of each action" : "Probability of " + goal + " for each action" });
    const qs = answer.actions.map((a) => a.q_value);
    const qMin = Math.min(0, ...qs), qMax = Math.max(...qs, qMin + 1e-9);
    for (const a of answer.actions) {
      const pm = a.probabilities[m];
      const li = el("li", { class: a.action === chosen ? "bar chosen" : "bar",
                            "data-action": a.action });
      const value = qStyle ? "Q-value " + qText(a.q_value) : percent(pm.p);
      const width = qStyle ? (a.q_value - qMin) / (qMax - qMin) : pm.p;
      const track = el("div", { class: "track", "aria-hidden": "true" },
        el("div", { class: "fill", style: { width: (100 * Math.max(width, 0)).toFixed(2) + "%" } }));
      if (!qStyle && pm.low !== undefined) {
        track.append(el("div", { class: "band", style: { left: (100 * pm.low).toFixed(2) + "%",
          width: (100 * (pm.high - pm.low)).toFixed(2) + "%" } }));
      }
      li.append(el("div", { class: "bar-head" },
        el("span", { class: "name" }, cap(a.phrase)),
        el("span", { class: "value" }, value)), track);
      const mem = a.probabilities.memory;  // the evidence, whichever method is shown
      if (!qStyle && mem) {
        li.append(el("span", { class: "evidence" }, mem.evidence === 0 ? "never tried here"
          : mem.evidence === 1 ? "tried once here" : "tried " + mem.evidence + " times here"));
      }
      bars.append(li);
    }
    container.append(bars);
    container.append(detailsOf(answer));
  }

  function detailsOf(answer) {
    const methods = methodsOf(answer);
    const head = el("tr", {}, el("th", { scope: "col" }, "Action"),
      el("th", { scope: "col" }, "Q-value"), el("th", { scope: "col" }, "Steps to goal (n)"),
      el("th", { scope: "col" }, "Policy probability"),
      ...methods.map((x) => el("th", { scope: "col" }, "P (" + x + ")")));
    const body = el("tbody");
    for (const a of answer.actions) {
      const cells = methods.map((x) => {
        const p = a.probabilities[x];
        const text = x === "memory" ? p.p.toFixed(6) + " [" + p.low.toFixed(3) + ", "
          + p.high.toFixed(3) + "], tried " + p.evidence : p.p.toFixed(6);
        return el("td", {}, text);
      });
      body.append(el("tr", {}, el("th", { scope: "row" }, a.action),
        el("td", {}, String(a.q_value)), el("td", {}, a.distance === null ? "-" : String(a.distance)),
        el("td", {}, a.policy_probability === null ? "-" : String(a.policy_probability)),
        ...cells));
    }
    return el("details", {}, el("summary", {}, "Details: Q-values, intervals and methods"),
      el("p", {}, "Agent " + answer.agent + ", version " + answer.version
        + "; the sentences use the " + answer.method + " method, "
        + (answer.style === "q_value" ? "Q-value" : "probability") + " style."),
      el("div", { class: "table-wrap" }, el("table", {}, el("thead", {}, head), body)));
  }

  function phraseOf(answer, id) {
    const a = answer.actions.find((x) => x.action === id);
    return a ? a.phrase : id;
  }

  function cap(s) {
    return s.charAt(0).toUpperCase() + s.slice(1);
  }

  // The 1-5 usefulness question of the paper's real-world test; `send(rating)` stores it.
  function ratingForm(id, send) {
    const fs = el("fieldset", {},
      el("legend", {}, "How useful was this explanation to understand the robot's behaviour?"));
    const scale = el("div", { class: "scale" });
    const words = { 1: "1 (not useful)", 2: "2", 3: "3", 4: "4", 5: "5 (very useful)" };
    for (let r = 1; r <= 5; r++) {
      const input = el("input", { type: "radio", name: id + "-rating", value: r,
                                  id: id + "-r" + r, required: r === 1 });
      scale.append(el("label", { for: id + "-r" + r }, input, words[r]));
    }
    fs.append(scale);
    const msg = el("p", { class: "status", id: id + "-status", role: "status" });
    const button = el("button", { type: "submit" }, "Send my rating");
    const form = el("form", { class: "rate", id }, fs, button, msg);
    let sending = false;  // a double click (or Enter twice) sends one rating
    form.addEventListener("submit", async (e) => {
      e.preventDefault();
      if (sending) return;
      const picked = form.querySelector("input[type=radio]:checked");
      if (!picked) return status(msg, "Choose a number from 1 to 5 first.", "error");
      sending = true;
      button.disabled = true;
      try {
        await send(Number(picked.value));
        status(msg, "Thank you: your rating was saved.", "ok");
      } catch (err) {
        status(msg, "The rating was not saved: " + err.message, "error");
      } finally {
        sending = false;
        button.disabled = false;
      }
    });
    return form;
  }

  return { api, el, percent, qText, status, renderAnswer, ratingForm, methodsOf, METHOD_WORDS,
           ApiError, cap, headers };
})();
