// Start the service (uvicorn, the repository's venv) on a free port for the tests.
import { spawn } from "node:child_process";
import { mkdtempSync, existsSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";
import { createServer } from "node:net";

const root = resolve(new URL("../../..", import.meta.url).pathname);

function freePort() {
  return new Promise((res) => {
    const s = createServer();
    s.listen(0, "127.0.0.1", () => { const p = s.address().port; s.close(() => res(p)); });
  });
}

export async function startServer() {
  const python = process.env.ENVCORE_PYTHON
    ?? (existsSync(join(root, ".venv/bin/python")) ? join(root, ".venv/bin/python") : "python3");
  const port = await freePort();
  const dataDir = mkdtempSync(join(tmpdir(), "envcore-ts-"));
  const proc = spawn(python, ["-m", "uvicorn", "server.app:create_app", "--factory",
    "--host", "127.0.0.1", "--port", String(port), "--log-level", "warning"],
    { cwd: root, env: { ...process.env, ENVCORE_DATA_DIR: dataDir, PYTHONPATH: root }, stdio: ["ignore", "ignore", "inherit"] });
  const url = `http://127.0.0.1:${port}`;
  const deadline = Date.now() + 30000;
  while (Date.now() < deadline) {
    if (proc.exitCode !== null) throw new Error("the service exited at start-up");
    try { if ((await fetch(url + "/healthz")).ok) return { url, stop: () => proc.kill() }; } catch { /* not yet */ }
    await new Promise((r) => setTimeout(r, 100));
  }
  proc.kill();
  throw new Error("the service did not start");
}
