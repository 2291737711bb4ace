// The sample observations an image agent's registration carries, offered next to the upload
// on "/agents/{name}": picking one fetches its PNG (GET /v1/agents/{name}/samples/{sample})
// and hands it to the panel, which asks POST /explain with it as with an uploaded image.
"use strict";

const XRLSamples = (() => {
  const { api, el } = XRL;

  function dataUrl(blob) {
    return new Promise((resolve, reject) => {
      const reader = new FileReader();
      reader.onload = () => resolve(reader.result);
      reader.onerror = () => reject(reader.error);
      reader.readAsDataURL(blob);
    });
  }

  // A choice of `agent.samples` with a preview of the chosen one. `pick(url, name)` gets the
  // chosen sample's image as a data: URL (null for none); `fail(error)` hears why one could
  // not be loaded.
  function picker(agent, pick, fail) {
    const select = el("select", { id: "sample", name: "sample" },
      el("option", { value: "" }, "none (I upload an image)"));
    agent.samples.forEach((s) => select.append(el("option", { value: s.name }, s.name)));
    const preview = el("img", { id: "sample-preview", alt: "", hidden: true,
      style: { width: "8rem", height: "auto", imageRendering: "pixelated", display: "block",
               marginTop: "0.5rem" } });
    const node = el("div", { class: "wide" },
      el("label", { for: "sample" }, "Or pick one of its sample views"), select, preview);
    let asked = 0;  // only the latest choice is shown, however the loads finish

    async function choose(name) {
      const mine = ++asked;
      select.value = name;
      preview.hidden = true;
      if (!name) return pick(null, null);
      const sample = agent.samples.find((s) => s.name === name);
      try {
        if (!sample) throw new Error("this agent has no sample named " + JSON.stringify(name));
        const url = await dataUrl((await api(sample.href)).body);
        if (mine !== asked) return;
        preview.src = url;
        preview.alt = "The robot's view in sample " + name;
        preview.hidden = false;
        pick(url, name);
      } catch (err) {
        if (mine === asked) fail(err);
      }
    }

    select.addEventListener("change", () => choose(select.value));
    return { node, choose, clear: () => { asked++; select.value = ""; preview.hidden = true; } };
  }

  return { picker };
})();
