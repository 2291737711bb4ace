// The agent page's "Does the robot tell the truth?" section: GET /v1/agents/{name}/calibration
// in plain words (per method: "When I said about 80%, it worked 76% of the time, over 412
// outcomes"), the statements' counts, the reliability diagram, and the ECE and Brier score
// behind "details". Every number is the endpoint's; everything is built from text nodes.
"use strict";

(() => {
  const { api, el, status, METHOD_WORDS, cap } = XRL;
  const name = decodeURIComponent(location.pathname.split("/")[2] || "");
  const section = document.getElementById("calibration");
  const body = document.getElementById("calibration-body");
  const msg = document.getElementById("calibration-status");
  const again = document.getElementById("calibration-refresh");
  if (!section || !name) return;

  // What each source measured, in the words of its lines.
  const SOURCES = {
    statements: {
      title: "What I told the robots",
      intro: "Each time a robot asked me about a step of an episode, I said how likely "
        + "success was. When the robot reported how the episode ended, I checked.",
      line: (mean, seen, count) => "When I said about " + mean + ", it worked " + seen
        + " of the time, over " + count + (count === 1 ? " outcome." : " outcomes."),
      unit: "outcomes",
    },
    episodes: {
      title: "What the reported episodes show",
      intro: "Every step of every reported episode, against how that episode ended, with my "
        + "estimate as it was before the episode was added.",
      line: (mean, seen, count) => "When my estimate for a step was about " + mean
        + ", its episode worked " + seen + " of the time, over " + count
        + (count === 1 ? " step." : " steps."),
      unit: "steps",
    },
  };

  function pct(x) {
    return Math.round(100 * Number(x)) + "%";
  }

  function fixed(x, digits) {
    return x === null || x === undefined ? "-" : Number(x).toFixed(digits);
  }

  function methodWords(m) {
    return cap(METHOD_WORDS[m] || m);
  }

  function overall(d, unit) {
    if (d.bias === null) return "";
    const points = Math.round(100 * Math.abs(d.bias));
    const over = "Over " + d.n + " " + unit + ", ";
    if (points === 0) return over + "my estimates matched what happened, on average.";
    return over + "my estimates were " + points + (points === 1 ? " point" : " points")
      + (d.bias > 0 ? " too high on average (too optimistic)."
        : " too low on average (too pessimistic).");
  }

  function counts(c) {
    const items = [
      ["resolved", "Checked against how their episode ended: "],
      ["pending", "Waiting for their episode: "],
      ["unresolved", "Never got an outcome (they expired; not counted as failures): "],
    ];
    const ul = el("ul", { class: "calibration-counts", id: "calibration-counts",
                          "aria-label": "My statements" });
    for (const [key, words] of items) {
      ul.append(el("li", { "data-count": key }, words, el("strong", {}, String(c[key]))));
    }
    return ul;
  }

  function methodBlock(d, source) {
    const words = SOURCES[source];
    const id = "calibration-" + source + "-" + d.method;
    const lines = el("ul", { class: "calibration-bins" });
    for (const b of d.bins) {
      lines.append(el("li", { "data-low": b.low, "data-count": b.count },
        words.line(pct(b.mean_p), pct(b.observed), b.count)));
    }
    return el("div", { class: "calibration-method", id, "data-method": d.method,
                       "data-source": source },
      el("h4", { id: id + "-title" }, methodWords(d.method)),
      el("p", { class: "calibration-overall" }, overall(d, words.unit)),
      lines);
  }

  function details(data) {
    const head = el("tr", {}, ...["Method", "Source", "n", "ECE", "Brier score", "Bias"]
      .map((t) => el("th", { scope: "col" }, t)));
    const rows = el("tbody");
    for (const d of data) {
      rows.append(el("tr", { "data-method": d.method, "data-source": d.source },
        el("th", { scope: "row" }, d.method), el("td", {}, d.source),
        el("td", { class: "n" }, String(d.n)), el("td", { class: "ece" }, fixed(d.ece, 4)),
        el("td", { class: "brier" }, fixed(d.brier, 4)),
        el("td", { class: "bias" }, fixed(d.bias, 4))));
    }
    const binHead = el("tr", {}, ...["Method", "Source", "Stated", "Count", "Mean stated",
      "Observed", "95% interval"].map((t) => el("th", { scope: "col" }, t)));
    const bins = el("tbody");
    for (const d of data) {
      for (const b of d.bins) {
        bins.append(el("tr", {}, el("th", { scope: "row" }, d.method), el("td", {}, d.source),
          el("td", {}, fixed(b.low, 1) + "\u2013" + fixed(b.high, 1)),
          el("td", {}, String(b.count)), el("td", {}, fixed(b.mean_p, 4)),
          el("td", {}, fixed(b.observed, 4)),
          el("td", {}, fixed(b.low_ci, 4) + "\u2013" + fixed(b.high_ci, 4))));
      }
    }
    return el("details", { id: "calibration-details" },
      el("summary", {}, "Details: calibration error (ECE) and Brier score"),
      el("p", {}, "ECE: the mean gap between what was stated and what was observed, over the "
        + "probability bins, weighted by their counts (0 is perfect). Brier score: the mean "
        + "squared difference between the stated probability and the outcome (0 or 1). "
        + "Bias: mean stated minus observed; above 0 is too optimistic."),
      scrolling("Per method and source", el("table", { id: "calibration-scores" },
        el("caption", {}, "Per method and source"), el("thead", {}, head), rows)),
      scrolling("The reliability table", el("table", { id: "calibration-table" },
        el("caption", {}, "The reliability table"), el("thead", {}, binHead), bins)));
  }

  // A wide table scrolls sideways at phone width: its box takes the keyboard's focus.
  function scrolling(label, table) {
    return el("div", { class: "table-wrap", tabindex: 0, role: "region", "aria-label": label },
      table);
  }

  // The diagram through fetch (it carries the API key, an <img src> could not), shown as a
  // data: URL, which the pages' Content-Security-Policy allows.
  async function diagram(version, source) {
    const path = "/v1/agents/" + encodeURIComponent(name) + "/calibration.png?version="
      + version + "&source=" + source;
    const figure = el("figure", { class: "calibration-figure" });
    const caption = el("figcaption", {}, "The reliability diagram (" + SOURCES[source].title
      .toLowerCase() + "): how often things worked against what I said, per method; on the "
      + "dashed diagonal they would match exactly.");
    try {
      const res = await fetch(path, { headers: XRL.headers() });
      if (!res.ok) throw new Error(res.status + " " + res.statusText);
      const blob = await res.blob();
      const url = await new Promise((resolve, reject) => {
        const reader = new FileReader();
        reader.onload = () => resolve(reader.result);
        reader.onerror = () => reject(reader.error);
        reader.readAsDataURL(blob);
      });
      figure.append(el("img", { src: url, id: "calibration-png-" + source, width: 500,
                                height: 500, alt: "Reliability diagram: observed frequency of "
                                  + "success against stated probability, per method (the "
                                  + "lines above give the same numbers in words)." }), caption);
    } catch (err) {
      figure.append(el("p", { class: "status error" }, "The diagram could not be loaded: "
        + err.message), caption);
    }
    return figure;
  }

  async function load() {
    status(msg, "Reading how my estimates turned out\u2026");
    let cal;
    try {
      cal = (await api("/v1/agents/" + encodeURIComponent(name) + "/calibration")).body;
    } catch (err) {
      body.replaceChildren();
      if (err.status === 404) section.hidden = true;  // no such agent: its page says so
      return status(msg, "Could not read the calibration: " + err.message, "error");
    }
    status(msg, "");
    const parts = [el("p", { id: "calibration-version" }, "Version " + cal.version + ".")];
    const c = cal.statements;
    parts.push(el("h3", {}, "My statements"), counts(c));
    if (!cal.data.length) {
      parts.push(el("p", { id: "calibration-none", class: "calibration-none" },
        "No outcomes have been reported for this version yet, so I cannot say yet how often "
        + "things turned out as I said."
        + (c.pending ? " " + c.pending + (c.pending === 1 ? " statement is waiting for its "
          + "episode." : " statements are waiting for their episodes.") : "")));
      body.replaceChildren(...parts);
      return;
    }
    for (const source of Object.keys(SOURCES)) {
      const data = cal.data.filter((d) => d.source === source);
      if (!data.length) continue;
      const words = SOURCES[source];
      const part = el("div", { class: "calibration-source", id: "calibration-" + source },
        el("h3", {}, words.title), el("p", { class: "muted" }, words.intro),
        ...data.map((d) => methodBlock(d, source)));
      part.append(await diagram(cal.version, source));
      parts.push(part);
    }
    parts.push(details(cal.data));
    body.replaceChildren(...parts);
  }

  again.addEventListener("click", load);
  section.hidden = false;
  load();
})();
