// "/": the agents, each with its goal, versions and aliases, and links to its pages.
"use strict";

(async () => {
  const { api, el, status } = XRL;
  const list = document.getElementById("agents");
  const msg = document.getElementById("status");
  try {
    const { body } = await api("/v1/agents?limit=1000");
    if (!body.count) status(msg, "No agents are registered yet.");
    for (const a of body.data) {
      const page = "/agents/" + encodeURIComponent(a.name);
      const aliases = el("ul", { class: "chips", "aria-label": "Aliases of " + a.name });
      for (const [alias, v] of Object.entries(a.aliases)) {
        aliases.append(el("li", {}, alias + " \u2192 version " + v));
      }
      list.append(el("li", {},
        el("h2", {}, el("a", { href: page }, a.name)),
        el("p", { class: "goal" }, "Goal: " + a.goal),
        a.description ? el("p", { class: "muted" }, a.description) : null,
        el("p", {}, a.versions === 1 ? "1 version" : a.versions + " versions"),
        aliases,
        el("p", {}, el("a", { href: page }, "Ask why it acts"), " \u00b7 ",
          el("a", { href: page + "/live" }, "Live view"))));
    }
  } catch (err) {
    status(msg, "Could not load the agents: " + err.message, "error");
  }
})();
