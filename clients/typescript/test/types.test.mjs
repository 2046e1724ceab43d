// The committed types equal what openapi-typescript generates from the committed document.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import openapiTS, { astToString } from "openapi-typescript";

test("src/openapi.d.ts is generated from ../openapi.json", async () => {
  const doc = new URL("../../openapi.json", import.meta.url);
  const fresh = astToString(await openapiTS(doc));
  const committed = readFileSync(new URL("../src/openapi.d.ts", import.meta.url), "utf8");
  const strip = (s) => s.replace(/^\/\*\*[\s\S]*?\*\/\s*/, "").trim();
  assert.equal(strip(committed), strip(fresh), "run `npm run generate` in clients/typescript");
});
