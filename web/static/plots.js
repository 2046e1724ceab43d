// The plots page: every curve comes from the service's /v1 API (same origin), drawn with the
// plotly.js bundle served by the service from /web-static/vendor (nothing from outside).
"use strict";

const DARK = {
  paper_bgcolor: "#1c1f24", plot_bgcolor: "#1c1f24", font: { color: "#ccc", size: 11 },
  margin: { l: 60, r: 15, t: 36, b: 45 }, legend: { orientation: "h", y: -0.2 },
  xaxis: { gridcolor: "#333", zerolinecolor: "#444" },
  yaxis: { gridcolor: "#333", zerolinecolor: "#444" },
};
const CONFIG = { responsive: true, displaylogo: false };
window.envcorePlots = { done: {}, errors: {} };

function layout(title, xtitle, ytitle, extra = {}) {
  const l = JSON.parse(JSON.stringify(DARK));
  l.title = { text: title, font: { size: 13 } };
  l.xaxis.title = { text: xtitle };
  l.yaxis.title = { text: ytitle };
  for (const [k, v] of Object.entries(extra)) {
    l[k] = typeof v === "object" && !Array.isArray(v) ? Object.assign(l[k] || {}, v) : v;
  }
  return l;
}

async function api(path, body) {
  const opts = body === undefined ? {} : {
    method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body),
  };
  const r = await fetch(path, opts);
  const js = await r.json();
  if (!r.ok) throw new Error(`${path}: ${r.status} ${js.detail || JSON.stringify(js)}`);
  return js;
}

function status(id, text) { document.getElementById(id).textContent = text; }
function finished(section, note) {
  window.envcorePlots.done[section] = true;
  status(section + "-status", note || "");
}
function failed(section, err) {
  window.envcorePlots.errors[section] = String(err);
  status(section + "-status", "error: " + err);
}
function linspace(a, b, n) { return Array.from({ length: n }, (_, i) => a + (b - a) * i / (n - 1)); }

let ENV = null;
async function environment() {
  if (!ENV) ENV = await api("/v1/environments/default");
  return ENV;
}

// ---------------------------------------------------------------------------- atmosphere
async function atmosphere() {
  const section = "atm";
  try {
    const env = await environment();
    const models = await api("/v1/models/atmosphere");
    const tr = { T: [], rho: [], p: [] };
    const skipped = [];
    for (const [name, info] of Object.entries(models)) {
      const v = (info.validity || {}).alt_m || {};
      if (typeof v.min === "string" || typeof v.max === "string") { skipped.push(name); continue; }
      const lo = Math.max(0, v.min ?? 0), hi = Math.min(1e6, v.max ?? 1e6);
      const alt = linspace(lo, hi, 501);
      let res;
      try {
        res = await api("/v1/atmosphere", { model: name, alt_m: alt, epoch: env.epoch });
      } catch (e) { skipped.push(`${name} (${e.message})`); continue; }
      const km = alt.map((a) => a / 1000);
      tr.T.push({ x: res.temperature_K, y: km, name, mode: "lines" });
      tr.rho.push({ x: res.density_kg_m3, y: km, name, mode: "lines" });
      tr.p.push({ x: res.pressure_Pa, y: km, name, mode: "lines" });
    }
    Plotly.newPlot("atm-T", tr.T, layout("Temperature", "T (K)", "altitude (km)"), CONFIG);
    Plotly.newPlot("atm-rho", tr.rho, layout("Density", "rho (kg/m^3)", "altitude (km)",
      { xaxis: { type: "log", exponentformat: "power" } }), CONFIG);
    Plotly.newPlot("atm-p", tr.p, layout("Pressure", "p (Pa)", "altitude (km)",
      { xaxis: { type: "log", exponentformat: "power" } }), CONFIG);
    finished(section, `${tr.T.length} models` + (skipped.length ? `; not drawn: ${skipped.join(", ")} (needs a user table)` : ""));
  } catch (e) { failed(section, e); }
}

// ------------------------------------------------------------------------------- gravity
const GRAVITY = [
  { model: "point" }, { model: "j2" }, { model: "zonal6" },
  { model: "egm96", options: { degree: 20 }, label: "egm96 (20x20)" },
  { model: "egm2008", options: { degree: 20 }, label: "egm2008 (20x20)" },
];
async function gravity() {
  const section = "grav";
  try {
    const track = await api("/plots/api/iss-track?revolutions=2&step_s=30");
    const tmin = track.t_s.map((t) => t / 60);
    Plotly.newPlot("grav-track", [{
      x: track.lon_deg, y: track.lat_deg, mode: "markers", name: track.name,
      marker: { size: 4, color: track.alt_m.map((a) => a / 1000), colorscale: "Viridis",
                colorbar: { title: { text: "alt km" } } },
    }], layout(`${track.name} ground track (TLE epoch ${track.epoch.slice(0, 16)})`,
               "longitude (deg)", "latitude (deg)",
               { xaxis: { range: [-180, 180] }, yaxis: { range: [-90, 90] } }), CONFIG);
    const mags = {};
    const drawn = [];
    for (const g of GRAVITY) {
      try {
        const res = await api("/v1/gravity", { model: g.model, r_ecef_m: track.r_ecef_m,
          epoch: track.epochs, options: g.options || {} });
        mags[g.label || g.model] = res.acceleration_m_s2.map((a) => Math.hypot(a[0], a[1], a[2]));
        drawn.push(g.label || g.model);
      } catch (e) { console.warn(e); }
    }
    const ref = mags.j2;
    Plotly.newPlot("grav-mag", drawn.map((n) => ({ x: tmin, y: mags[n], name: n, mode: "lines" })),
      layout("|g| along the track", "time since TLE epoch (min)", "|g| (m/s^2)"), CONFIG);
    Plotly.newPlot("grav-diff", drawn.filter((n) => n !== "point" && n !== "j2").map((n) => ({
      x: tmin, y: mags[n].map((v, i) => (v - ref[i]) * 1e5), name: n, mode: "lines" })),
      layout("|g| - |g J2|", "time since TLE epoch (min)", "difference (mGal)"), CONFIG);
    finished(section, `${drawn.length} models, ${track.t_s.length} points`);
  } catch (e) { failed(section, e); }
}

// ------------------------------------------------------------------------------ magnetic
let MAG_MODELS = {};
async function magneticSetup() {
  MAG_MODELS = await api("/v1/models/magnetic");
  const sel = document.getElementById("mag-model");
  for (const name of Object.keys(MAG_MODELS)) {
    const o = document.createElement("option");
    o.value = o.textContent = name;
    sel.appendChild(o);
  }
  sel.value = MAG_MODELS.wmm2025 ? "wmm2025" : Object.keys(MAG_MODELS)[0];
  for (const id of ["mag-model", "mag-quantity", "mag-alt"]) {
    document.getElementById(id).addEventListener("change", magnetic);
  }
  await magnetic();
}
async function magnetic() {
  const section = "mag";
  try {
    const model = document.getElementById("mag-model").value;
    const q = document.getElementById("mag-quantity").value;
    const alt = Number(document.getElementById("mag-alt").value);
    const yr = (MAG_MODELS[model].validity || {}).decimal_year || { min: 2025, max: 2030 };
    const mid = Math.floor((yr.min + yr.max) / 2);
    const epoch = `${mid}-07-01T00:00:00Z`;
    const lats = linspace(-90, 90, 73), lons = linspace(-180, 180, 145);
    const lat = [], lon = [];
    for (const a of lats) for (const o of lons) { lat.push(a); lon.push(o); }
    status("mag-status", "computing...");
    const res = await api("/v1/magnetic", { model, lat_deg: lat, lon_deg: lon, alt_m: alt, epoch });
    const z = lats.map((_, i) => res[q].slice(i * lons.length, (i + 1) * lons.length));
    const diverging = q === "declination_deg" || q === "inclination_deg" || q === "down_nT";
    Plotly.newPlot("mag-map", [
      { type: "heatmap", x: lons, y: lats, z, colorscale: diverging ? "RdBu" : "Viridis",
        zmid: diverging ? 0 : undefined, colorbar: { title: { text: q } } },
      { type: "contour", x: lons, y: lats, z, showscale: false, contours: { coloring: "none" },
        line: { color: "rgba(255,255,255,0.45)", width: 1 }, hoverinfo: "skip" },
    ], layout(`${model}: ${q} at ${alt / 1000} km, ${epoch.slice(0, 10)}`, "longitude (deg)",
              "latitude (deg)", { yaxis: { scaleanchor: "x", range: [-90, 90] },
                                  xaxis: { range: [-180, 180] } }), CONFIG);
    finished(section, `${lat.length} points`);
  } catch (e) { failed(section, e); }
}

// -------------------------------------------------------------------------------- flight
async function flight() {
  const section = "fl";
  try {
    const r = await fetch("/plots/api/flights/last");
    if (r.status === 404) {
      const js = await r.json();
      finished(section, js.detail || "no flight yet");
      window.envcorePlots.done.fl_empty = true;
      return;
    }
    const f = await r.json();
    const c = f.columns;
    const t = c.t_s;
    const plot = (id, y, title, ytitle) => Plotly.newPlot(id, [{ x: t, y, mode: "lines",
      name: title }], layout(title, "t (s)", ytitle), CONFIG);
    plot("fl-alt", c.alt_m.map((v) => v / 1000), "Altitude", "km");
    plot("fl-speed", c.speed_m_s.map((v) => v / 1000), "Speed (Earth-relative)", "km/s");
    plot("fl-mach", c.mach, "Mach", "-");
    plot("fl-qbar", c.qbar_Pa.map((v) => v / 1000), "Dynamic pressure", "kPa");
    const s = f.summary || {};
    finished(section, `${f.rows} rows (${f.meta.script || ""} in ${f.meta.environment || "?"}, epoch ${f.meta.epoch || "?"})` +
      (s.apogee_alt_m ? `; apogee ${(s.apogee_alt_m / 1000).toFixed(0)} km` : ""));
  } catch (e) { failed(section, e); }
}

atmosphere();
gravity();
magneticSetup().catch((e) => failed("mag", e));
flight();
