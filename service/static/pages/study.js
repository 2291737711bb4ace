// "/study/{study}?token=...": an invited participant goes through the study as its definition
// says: the consent text, the trials (each explanation shown as their condition dictates, then
// the per-trial items), the questionnaire, the debrief. Every step asks the service where the
// participant stands (POST .../session), so a reload resumes where it stopped. Without a token,
// a participant enters their id, which the service takes only in local mode or with the
// owner's key. The service picks each trial's condition; this page never learns it.
// "/study/{study}?owner" shows the study's owner the summary (with the API key where the
// service has one) and the latest responses.
"use strict";

(async () => {
  const { api, el, status } = XRL;
  const study = decodeURIComponent(location.pathname.split("/")[2] || "");
  const base = "/v1/studies/" + encodeURIComponent(study);
  const msg = document.getElementById("status");
  const join = document.getElementById("join");
  const box = document.getElementById("trial");
  const idInput = document.getElementById("participant");
  const remembered = "xrl-study-" + study;
  document.title = "xrl-explain: study " + study;
  document.getElementById("title").textContent = "Study: " + study;

  const params = new URLSearchParams(location.search);
  if (params.has("owner")) return owner();
  const token = params.get("token");

  join.addEventListener("submit", (e) => {
    e.preventDefault();
    const id = idInput.value.trim();
    if (!id) return;
    sessionStorage.setItem(remembered, id);
    go(id, "/session", {});
  });

  // Who the participant is, as the API takes it: their token, else their id.
  function who(participant) {
    return token ? { token } : { participant };
  }

  // One request at a time: a double click on a button, or Enter twice, sends once.
  let busy = null;
  function go(participant, path, body) {
    if (!busy) busy = step(participant, path, body).finally(() => { busy = null; });
    return busy;
  }

  async function step(participant, path, body) {
    let res;
    try {
      res = await api(base + path, { json: Object.assign(who(participant), body) });
      if (path !== "/session" && path !== "/consent") {
        res = await api(base + "/session", { json: who(participant) });
      }
    } catch (err) {
      if (err.status === 404 && path === "/session") join.hidden = true;
      return status(msg, "Could not go on: " + err.message, "error");
    }
    join.hidden = true;
    box.hidden = false;
    status(msg, "");
    show(participant, res.body);
  }

  // Paragraphs of a researcher's text (consent, debrief): blank lines part them.
  function paragraphs(text) {
    return text.split(/\n\s*\n/).filter((t) => t.trim()).map((t) => el("p", {}, t.trim()));
  }

  // A fieldset per item: a Likert item's integers with its anchors, or a choice's options.
  function itemsForm(id, items, label, send) {
    const form = el("form", { class: "rate", id });
    items.forEach((item, n) => {
      const fs = el("fieldset", {}, el("legend", {}, item.text));
      const scale = el("div", { class: "scale" });
      const choices = item.kind === "choice"
        ? item.options.map((o) => [o.value, o.label])
        : Array.from({ length: item.max - item.min + 1 }, (_, k) => {
          const v = item.min + k;
          const anchor = v === item.min ? item.low : v === item.max ? item.high : "";
          return [v, anchor ? v + " (" + anchor + ")" : String(v)];
        });
      choices.forEach(([value, text], k) => {
        const inputId = id + "-" + item.id + "-" + value;
        const input = el("input", { type: "radio", name: id + "-" + item.id, value,
                                    id: inputId, required: k === 0,
                                    "data-number": item.kind === "choice" ? null : "1" });
        scale.append(el("label", { for: inputId }, input, text));
      });
      fs.append(scale);
      form.append(fs);
      if (n === 0) form.dataset.first = item.id;
    });
    const note = el("p", { class: "status", id: id + "-status", role: "status" });
    const button = el("button", { type: "submit" }, label);
    form.append(button, note);
    form.addEventListener("submit", (e) => {
      e.preventDefault();
      const answers = {};
      for (const item of items) {
        const picked = form.querySelector("input[name='" + id + "-" + item.id + "']:checked");
        if (!picked) return status(note, "Answer every question first.", "error");
        answers[item.id] = picked.dataset.number ? Number(picked.value) : picked.value;
      }
      send(answers);
    });
    return form;
  }

  function show(participant, s) {
    if (s.stage === "consent") {
      const agree = el("button", { type: "button", id: "agree" }, "I agree to take part");
      agree.addEventListener("click", () => go(participant, "/consent", { agree: true }));
      box.replaceChildren(el("h2", { id: "stage" }, "Consent"), ...paragraphs(s.consent),
        el("p", {}, "If you do not agree, close this page: nothing is recorded."),
        el("p", {}, agree));
      agree.focus();
      return;
    }
    if (s.stage === "trial") {
      const t = s.trial;
      box.replaceChildren(
        el("h2", { id: "stage" }, "Explanation " + t.number + " of " + t.total),
        el("p", { class: "situation" }, t.state_label ? "The robot is in " + t.state_label + "."
          : ""),
        t.explanation ? el("p", { class: "sentence", id: "sentence" }, t.explanation)
          : el("p", { class: "sentence", id: "sentence" }, "The robot chose: "
            + t.chosen_action + "."));
      if (t.counterfactuals.length) {
        const ul = el("ul", { class: "counterfactuals", "aria-label": "Why not the others" });
        t.counterfactuals.forEach((c) => ul.append(el("li", {}, c)));
        box.append(ul);
      }
      box.append(itemsForm("rate", t.items, "Next", (answers) =>
        go(participant, "/trials/" + t.trial + "/responses", { responses: answers })));
      box.querySelector("input[type=radio]").focus();
      return;
    }
    if (s.stage === "questionnaire") {
      box.replaceChildren(el("h2", { id: "stage" }, "A few last questions"),
        itemsForm("questionnaire", s.questionnaire, "Send my answers", (answers) =>
          go(participant, "/questionnaire", { responses: answers })));
      box.querySelector("input[type=radio]").focus();
      return;
    }
    box.replaceChildren(el("h2", { id: "stage" }, "Thank you!"),
      ...(s.debrief ? paragraphs(s.debrief)
        : [el("p", { class: "sentence" }, "You have answered every question of this study.")]));
  }

  // An invited participant starts (or resumes) at once; a remembered id too.
  const again = sessionStorage.getItem(remembered);
  if (token) go(null, "/session", {});
  else if (again) go(again, "/session", {});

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
      body.append(el("tr", { "data-style": r.style }, el("th", { scope: "row" }, words[r.style] || r.style),
        el("td", {}, fmt(r.mean)),
        el("td", {}, r.low === null ? "-" : fmt(r.low) + " to " + fmt(r.high)),
        el("td", {}, String(r.count))));
    }
    out.replaceChildren(
      el("p", {}, s.count + " ratings from " + s.participants + " participants."),
      el("div", { class: "table-wrap", tabindex: "0", role: "region",
        "aria-label": "Usefulness by condition" }, el("table", { id: "summary-table" },
        el("caption", {}, "Usefulness (1 to 5) by explanation style"),
        el("thead", {}, el("tr", {}, el("th", { scope: "col" }, "Style"),
          el("th", { scope: "col" }, "Mean rating"),
          el("th", { scope: "col" }, "95% interval"), el("th", { scope: "col" }, "Ratings"))),
        body)),
      el("p", {}, el("button", { type: "button", id: "csv", class: "secondary" },
        "Download the responses (CSV)")));
    // Per item and condition (the participant is the unit), and the design's test.
    const items = el("tbody");
    for (const it of s.items) {
      for (const c of it.conditions) {
        items.append(el("tr", {}, el("th", { scope: "row" }, it.item), el("td", {}, c.condition),
          el("td", {}, String(c.n)), el("td", {}, fmt(c.mean)), el("td", {}, fmt(c.median)),
          el("td", {}, c.low === null ? "-" : fmt(c.low) + " to " + fmt(c.high))));
      }
      const t = it.test;
      items.append(el("tr", {}, el("td", { colspan: "6" }, t
        ? t.name + ": statistic " + t.statistic.toFixed(3) + ", p = "
          + (t.p === null ? "-" : t.p.toPrecision(3)) + ", " + t.effect + " "
          + (t.effect_size === null ? "-" : t.effect_size.toFixed(3)) + " (n = " + t.n + ")"
        : it.note)));
    }
    out.append(el("div", { class: "table-wrap", tabindex: "0", role: "region",
      "aria-label": "Items by condition" }, el("table", { id: "items-table" },
      el("caption", {}, "Each item by condition, and the design's test"),
      el("thead", {}, el("tr", {}, ...["Item", "Condition", "Participants", "Mean", "Median",
        "95% interval"].map((h) => el("th", { scope: "col" }, h)))), items)));
    document.getElementById("csv").addEventListener("click", async () => {
      const res = await api(base + "/export?format=csv");
      const url = URL.createObjectURL(new Blob([res.body], { type: "text/csv" }));
      const a = el("a", { href: url, download: study + "-responses.csv" });
      document.body.append(a);
      a.click();
      a.remove();
    });
    const latest = el("tbody");
    rows.data.slice(-20).reverse().forEach((r) => latest.append(el("tr", {},
      el("td", {}, r.participant), el("td", {}, words[r.style] || r.style), el("td", {}, r.state),
      el("td", {}, String(r.rating)), el("td", {}, new Date(r.rated_at).toLocaleString()))));
    out.append(el("h2", {}, "Latest ratings"), el("div", { class: "table-wrap",
      tabindex: "0", role: "region", "aria-label": "Latest ratings" },
      el("table", { id: "latest" }, el("thead", {}, el("tr", {},
        ...["Participant", "Style", "State", "Rating", "Rated at"].map((h) =>
          el("th", { scope: "col" }, h)))), latest)));
  }
})();
