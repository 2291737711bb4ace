// "/agents/{name}/live": the latest explanation a robot asked for about this agent. Polls
// GET /v1/agents/{name}/live four times a second with the last ETag (an unchanged answer
// costs a 304), so it keeps up with a robot asking several times a second, and it keeps
// polling through errors, so it comes back by itself when the service restarts.
"use strict";

(async () => {
  const { api, el, renderAnswer, ratingForm } = XRL;
  const name = decodeURIComponent(location.pathname.split("/")[2] || "");
  const meta = document.getElementById("meta");
  const out = document.getElementById("answer");
  const rating = document.getElementById("rating");
  const PERIOD_MS = 250;
  document.getElementById("title").textContent = "Live: " + name;
  document.title = "xrl-explain: live view of " + name;
  let agent = null;
  let etag = null;
  let shown = null;

  async function loadAgent() {
    try {
      agent = (await api("/v1/agents/" + encodeURIComponent(name))).body;
      document.getElementById("goal").textContent = "Goal: " + agent.goal;
    } catch (err) {
      agent = null;
    }
  }

  async function poll() {
    try {
      if (agent === null) await loadAgent();
      const res = await api("/v1/agents/" + encodeURIComponent(name) + "/live",
        { headers: etag ? { "If-None-Match": etag } : {}, cache: "no-store" });
      if (res.status === 200) {
        etag = res.res.headers.get("ETag");
        show(res.body);
      }
    } catch (err) {
      if (err.status === 404) {
        meta.textContent = "Waiting for the robot to ask for an explanation\u2026";
      } else {
        meta.textContent = "Reconnecting to the service\u2026"
          + (shown ? " (showing the explanation asked at " + time(shown.asked_at) + ")" : "");
      }
    }
    setTimeout(poll, PERIOD_MS);
  }

  function time(iso) {
    return new Date(iso).toLocaleTimeString();
  }

  function show(live) {
    shown = live;
    meta.textContent = "Asked at " + time(live.asked_at) + " (updates by itself).";
    out.setAttribute("data-asked-at", live.asked_at);
    renderAnswer(out, live.answer, agent);
    const a = live.answer;
    rating.replaceChildren(ratingForm("rate", (r) => api("/v1/ratings", { json: {
      agent: a.agent, version: a.version,
      state: a.state_label !== null ? a.state_label : a.state !== null ? a.state : "image",
      chosen_action: a.chosen_action, style: a.style, method: a.method,
      explanation: a.explanation, rating: r, source: "live" } })));
  }

  poll();
})();
