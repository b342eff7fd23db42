// Injected into a copy of the Snakemake HTML report (tests/workflow/test_report_browser.py) and run
// by headless Chromium: opens every result entry of the report as a reader does (each category
// and subcategory, both values of any toggle, the entry's "eye" button, then its "info" button)
// and records, per entry, whether its figure loaded (decoded, naturalWidth > 0, not a blank
// panel) and whether its caption is shown. The record goes into <pre id="lvae-report-check">.
(function () {
  const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
  const out = { opened: {}, captions: {}, errors: [], categories: 0 };

  function contentImage() {
    // the content panel is the app's second column (the navbar is the first)
    const imgs = document.querySelectorAll("#app img");
    return imgs.length ? imgs[imgs.length - 1] : null;
  }

  async function imageRecord(img) {
    if (!img) return { loaded: false, why: "no <img> in the content panel" };
    // wait for its load (a broken image completes too, with no size); no img.decode(): headless
    // Chromium's virtual time runs on while a decode is pending, the drawing below decodes
    for (let i = 0; i < 200 && !img.complete; i++) await sleep(10);
    const w = img.naturalWidth, h = img.naturalHeight;
    if (!img.complete || !(w > 0 && h > 0)) {
      return { loaded: false, complete: img.complete, width: w, height: h };
    }
    // a blank panel: every pixel of a downscaled copy the same colour
    const c = document.createElement("canvas");
    c.width = 64;
    c.height = 64;
    const ctx = c.getContext("2d");
    ctx.drawImage(img, 0, 0, 64, 64);
    const px = ctx.getImageData(0, 0, 64, 64).data;
    let differ = 0;
    for (let i = 4; i < px.length; i += 4) {
      if (px[i] !== px[0] || px[i + 1] !== px[1] || px[i + 2] !== px[2]) differ++;
    }
    return { loaded: w > 0 && h > 0, width: w, height: h, nonuniform_pixels: differ };
  }

  async function clickMenuItem(label) {
    for (let i = 0; i < 100; i++) {
      const a = Array.from(document.querySelectorAll("li > a")).find(
        (x) => x.textContent.trim() === label
      );
      if (a) {
        a.click();
        await sleep(50);
        return;
      }
      await sleep(20);
    }
    throw new Error("no menu item " + label);
  }

  async function tableRows(n) {
    // the results table of the navbar, once (re-)rendered with n rows (any, when n is null)
    for (let i = 0; i < 100; i++) {
      const rows = Array.from(document.querySelectorAll("table tbody tr")).filter(
        (tr) => tr.querySelectorAll("a").length >= 2
      );
      if (rows.length && (n === null || rows.length === n)) return rows;
      await sleep(20);
    }
    throw new Error("the results table of " + app.state.category + " / " + app.state.subcategory + " did not render");
  }

  async function openRows() {
    const n = (await tableRows(null)).length;
    for (let r = 0; r < n; r++) {
      (await tableRows(n))[r].querySelectorAll("a")[0].click(); // the eye: show the result
      await sleep(30);
      const path = app.state.resultPath;
      if (!path) {
        out.errors.push("an entry opened no result");
        continue;
      }
      const img = contentImage();
      out.opened[path] = await imageRecord(img);
      // the panel shows this entry's own figure
      out.opened[path].shows_entry = !!img && img.getAttribute("src") === results[path].data_uri;
      const back = { navbarMode: app.state.navbarMode, category: app.state.category, subcategory: app.state.subcategory };
      (await tableRows(n))[r].querySelectorAll("a")[1].click(); // the info: caption and details
      let prose = null;
      for (let i = 0; i < 100 && !(prose = document.querySelector(".prose-invert")); i++) await sleep(20);
      out.captions[path] = prose ? prose.textContent.trim().length : 0;
      app.setView(back);
      await sleep(30);
    }
  }

  async function run() {
    for (let i = 0; i < 100 && typeof app === "undefined"; i++) await sleep(50);
    for (const cat of Object.keys(categories).sort()) {
      out.categories++;
      for (const sub of Object.keys(categories[cat]).sort()) {
        // as a reader: the menu, the category's item, then the subcategory's item (a category
        // with one subcategory opens it at once)
        app.setView({ navbarMode: "menu" });
        await sleep(50);
        await clickMenuItem(Object.keys(categories).length === 1 ? "Results" : cat);
        if (app.state.navbarMode === "category") await clickMenuItem(sub);
        if (app.state.category !== cat || app.state.subcategory !== sub) {
          throw new Error("the menu did not open " + cat + " / " + sub);
        }
        const radios = Array.from(document.querySelectorAll("input[type=radio]"));
        if (radios.length === 0) {
          await openRows();
        } else {
          for (let k = 0; k < radios.length; k++) {
            document.querySelectorAll("input[type=radio]")[k].click();
            await sleep(50);
            await openRows();
          }
        }
      }
    }
  }

  run()
    .catch((err) => out.errors.push(String(err && err.stack ? err.stack : err)))
    .finally(() => {
      const pre = document.createElement("pre");
      pre.id = "lvae-report-check";
      pre.textContent = JSON.stringify(out);
      document.body.appendChild(pre);
    });
})();
