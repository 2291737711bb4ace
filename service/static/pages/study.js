// "/study/{study}?token=...": an invited participant (the token their study's owner was given
// for them) reads and rates one explanation after another; without a token, a participant
// enters their id, which the service takes only in local mode or with the owner's key. The
// service picks each explanation's style; this page never learns it.
// "/study/{study}?owner" shows the study's owner the mean rating per style (with the API key
// where the service has one) and the latest ratings.
"use strict";

(async () => {
  const { api, el, status, ratingForm } = XRL;
  const study = decodeURIComponent(location.pathname.split("/")[2] || "");
  const base = "/v1/studies/" + encodeURIComponent(study);
  const msg = document.getElementById("status");
  const join = document.getElementById("join");
  const trialBox = document.getElementById("trial");
  const idInput = document.getElementById("participant");
  const remembered = "xrl-study-" + study;
  document.title = "xrl-explain: study " + study;
  document.getElementById("title").textContent = "Study: " + study;

  const params = new URLSearchParams(location.search);
  if (params.has("owner")) return owner();
  const token = params.get("token");

  try {
    await api(base);
  } catch (err) {
    join.hidden = true;
    return status(msg, "This study could not be found: " + err.message, "error");
  }

  join.addEventListener("submit", (e) => {
    e.preventDefault();
    const id = idInput.value.trim();
    if (!id) return;
    sessionStorage.setItem(remembered, id);
    next(id);
  });
  // One request at a time: a double click on Start, or on the rating's button, asks once.
  let loading = null;
  function next(participant) {
    if (!loading) loading = load(participant).finally(() => { loading = null; });
    return loading;
  }

  // Who the participant is, as the API takes it: their token, else their id.
  function who(participant) {
    return token ? { token } : { participant };
  }

  // After `loading` is declared (next() reads it): an invited participant starts at once.
  const again = sessionStorage.getItem(remembered);
  if (token) next(null);
  else if (again) next(again);

  async function load(participant) {
    let res;
    try {
      res = await api(base + "/trials", { json: who(participant) });
    } catch (err) {
      return status(msg, "Could not load the next explanation: " + err.message, "error");
    }
    join.hidden = true;
    trialBox.hidden = false;
    status(msg, "");
    if (res.status === 204) {
      trialBox.replaceChildren(el("h2", {}, "Thank you!"),
        el("p", { class: "sentence" }, "You have rated every explanation of this study."));
      return;
    }
    const t = res.body;
    trialBox.replaceChildren(
      el("h2", {}, "Explanation " + t.number + " of " + t.total),
      el("p", { class: "situation" }, t.state_label ? "The robot is in " + t.state_label + "."
        : ""),
      el("p", { class: "sentence", id: "sentence" }, t.explanation));
    if (t.counterfactuals.length) {
      const ul = el("ul", { class: "counterfactuals", "aria-label": "Why not the others" });
      t.counterfactuals.forEach((c) => ul.append(el("li", {}, c)));
      trialBox.append(ul);
    }
    const form = ratingForm("rate", async (r) => {
      await api(base + "/trials/" + t.trial + "/rating",
        { json: Object.assign(who(participant), { rating: r }) });
      await next(participant);
    });
    trialBox.append(form);
    trialBox.querySelector("input[type=radio]").focus();
  }

  async function owner() {
    join.hidden = true;
    document.getElementById("intro").textContent = "The study's results: the mean usefulness "
      + "rating of each explanation style, with its 95% interval.";
    const box = document.getElementById("owner");
    const out = document.getElementById("summary");
    box.hidden = false;
    let s, rows;
    try {
      s = (await api(base + "/summary")).body;
      rows = (await api(base + "/ratings")).body;
    } catch (err) {
      return status(msg, "Could not load the results: " + err.message, "error");
    }
    const words = { probability: "Probability of success", q_value: "Q-value" };
    const fmt = (x) => (x === null ? "-" : x.toFixed(2));
    const body = el("tbody");
    for (const r of s.styles) {
      body.append(el("tr", { "data-style": r.style }, el("th", { scope: "row" }, words[r.style]),
        el("td", {}, fmt(r.mean)),
        el("td", {}, r.low === null ? "-" : fmt(r.low) + " to " + fmt(r.high)),
        el("td", {}, String(r.count))));
    }
    out.replaceChildren(
      el("p", {}, s.count + " ratings from " + s.participants + " participants."),
      el("div", { class: "table-wrap" }, el("table", { id: "summary-table" },
        el("caption", {}, "Usefulness (1 to 5) by explanation style"),
        el("thead", {}, el("tr", {}, el("th", { scope: "col" }, "Style"),
          el("th", { scope: "col" }, "Mean rating"),
          el("th", { scope: "col" }, "95% interval"), el("th", { scope: "col" }, "Ratings"))),
        body)),
      el("p", {}, el("button", { type: "button", id: "csv", class: "secondary" },
        "Download the ratings (CSV)")));
    document.getElementById("csv").addEventListener("click", async () => {
      const res = await api(base + "/ratings?format=csv");
      const url = URL.createObjectURL(new Blob([res.body], { type: "text/csv" }));
      const a = el("a", { href: url, download: study + "-ratings.csv" });
      document.body.append(a);
      a.click();
      a.remove();
    });
    const latest = el("tbody");
    rows.data.slice(-20).reverse().forEach((r) => latest.append(el("tr", {},
      el("td", {}, r.participant), el("td", {}, words[r.style]), el("td", {}, r.state),
      el("td", {}, String(r.rating)), el("td", {}, new Date(r.rated_at).toLocaleString()))));
    out.append(el("h2", {}, "Latest ratings"), el("div", { class: "table-wrap" },
      el("table", { id: "latest" }, el("thead", {}, el("tr", {},
        ...["Participant", "Style", "State", "Rating", "Rated at"].map((h) =>
          el("th", { scope: "col" }, h)))), latest)));
  }
})();
