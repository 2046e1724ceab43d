import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { EnvClient, ServiceError } from "../dist/index.js";
import { startServer } from "../support/live.mjs";

let server;
let c;
before(async () => { server = await startServer(); c = new EnvClient(server.url); });
after(() => server?.stop());

test("health and catalogue", async () => {
  assert.deepEqual(await c.health(), { status: "ok" });
  const cat = await c.models();
  assert.ok("rotation" in cat.domains);
});

test("time: 2026-12-12T12:00:00Z is JD 2461387.0 UTC, TT = UTC + 69.184 s", async () => {
  const t = await c.time("2026-12-12T12:00:00Z");
  assert.equal(t.jd.utc, 2461387.0);
  assert.ok(Math.abs((t.jd.tt - t.jd.utc) * 86400 - 69.184) < 1e-4);
  const many = await c.time(["2026-12-12T12:00:00Z", "2026-12-13T12:00:00Z"]);
  assert.deepEqual(many.jd.utc, [2461387.0, 2461388.0]);
});

test("geodesy round trip, GET and POST", async () => {
  const one = await c.ecefToGeodetic([6378137, 0, 0]);
  assert.equal(one.lat_deg, 0);
  assert.ok(Math.abs(one.alt_m) < 1e-6);
  const r = await c.geodeticToEcef([0, 90], [0, 0], [0, 0]);
  assert.ok(Math.abs(r.r_ecef_m[0][0] - 6378137) < 1e-6);
  assert.ok(Math.abs(r.r_ecef_m[1][2] - 6356752.314245) < 1e-5);
  const back = await c.ecefToGeodetic(r.r_ecef_m);
  assert.ok(Math.abs(back.lat_deg[1] - 90) < 1e-9);
});

test("frames transform answers the rotation matrix", async () => {
  const out = await c.transform("ecef", "eci", [6378137, 0, 0], { epoch: "2026-12-12T12:00:00Z" });
  const norm = Math.hypot(...out.r_m);
  assert.ok(Math.abs(norm - 6378137) < 1e-6);
  assert.equal(out.matrix.length, 3);
});

test("environments: create, sample, delete; errors are ServiceError", async () => {
  const cfg = await c.createEnvironment({ name: "ts-env", rotation: "era" });
  assert.equal(cfg.rotation, "era");
  const s = await c.sample("ts-env", { t: 10, r_ecef_m: [7e6, 0, 0] });
  assert.equal(s.environment, "ts-env");
  assert.ok(Math.abs(s.alt_m - (7e6 - 6378137)) < 1e-6);
  await c.deleteEnvironment("ts-env");
  await assert.rejects(c.environment("ts-env"), (e) => e instanceof ServiceError && e.status === 404
    && e.validRange[0] === "default");
  await assert.rejects(c.geodeticToEcef([10, 95], 0), (e) => e instanceof ServiceError
    && e.field === "lat_deg" && e.index === 1 && e.body.type === "InputError");
});

test("vehicle stream: ordered replies, malformed message survives", async () => {
  const s = await c.stream("default", "ts-vehicle");
  for (let i = 0; i < 20; i++) s.send(i * 0.5, [7e6 + i, 0, 0], [0, 7500, 0]);
  const seqs = [];
  for (let i = 0; i < 20; i++) seqs.push((await s.recv()).seq);
  assert.deepEqual(seqs, [...Array(20).keys()]);
  s.sendRaw("not json");
  const err = await s.recv();
  assert.equal(err.type, "error");
  const sample = await s.step(1, [7e6, 0, 0]);
  assert.ok(Math.abs(sample.alt_m - (7e6 - 6378137)) < 1e-6);
  s.close();
});

test("scene stream: snapshot, then published states", async () => {
  const sc = await c.scene("default");
  const snap = await sc.recv();
  assert.equal(snap.type, "snapshot");
  sc.publish("ts-sat", [7e6, 0, 0], { t: 1 });
  let m = await sc.recv();
  while (m.type !== "states") m = await sc.recv();
  assert.equal(m.states[0].id, "ts-sat");
  sc.close();
});

test("wind, effects and TLE methods", async () => {
  const w = await c.wind(100, { model: "log-profile", options: { speed_ref_m_s: 8 } });
  assert.equal(w.wind_ned_m_s.length, 3);
  assert.ok(w.speed_m_s > 8);                 // above the 10 m reference height
  const iss = ["1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927",
               "2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537"];
  const t = await c.tle({ line1: iss[0], line2: iss[1], epoch: "2008-09-20T13:00:00Z" });
  const radius = Math.hypot(...t.r_m);
  assert.ok(radius > 6.6e6 && radius < 6.8e6, `ISS radius ${radius}`);
  const g = await c.gravityGradient({ inertia_kg_m2: [[1, 0, 0], [0, 2, 0], [0, 0, 3]], r_m: [7e6, 1e6, 0] });
  assert.equal(g.torque_N_m.length, 3);
  const s = await c.shadow([-7e6, 0, 0], { epoch: "2026-12-12T12:00:00Z" });
  assert.ok(s.shadow_factor >= 0 && s.shadow_factor <= 1);
  await assert.rejects(c.tle({ line1: iss[0].slice(0, -1) + "0", line2: iss[1] }),
    (e) => e instanceof ServiceError && e.status === 422 && /checksum/.test(e.body.detail));
});
