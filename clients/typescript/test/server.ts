// Starts a real stepstare server for the tests: the release binary of this
// repository (or $STEPSTARE_BIN), on a free loopback port, with its own
// SQLite file and a write token. Builds the binary first when it is not
// there, so `npm ci && npm test` works on a clean clone.
import { spawn, spawnSync, type ChildProcess } from "node:child_process";
import { existsSync, mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";
import { createInterface } from "node:readline";

const root = resolve(import.meta.dirname, "../../..");

function binary(): string {
  const given = process.env.STEPSTARE_BIN;
  if (given) return given;
  const built = join(root, "target/release/stepstare");
  if (!existsSync(built)) {
    console.error("# no target/release/stepstare: building it (cargo build --release)");
    const r = spawnSync("cargo", ["build", "--release", "--locked", "--bin", "stepstare"], { cwd: root, stdio: "inherit" });
    if (r.status !== 0) throw new Error("cargo build --release failed; set STEPSTARE_BIN to a stepstare binary instead");
  }
  return built;
}

export interface Server {
  baseUrl: string;
  token: string;
  stop(): Promise<void>;
}

export async function startServer(extraEnv: Record<string, string> = {}): Promise<Server> {
  const dir = mkdtempSync(join(tmpdir(), "stepstare-client-"));
  const token = "client-test-token";
  const child: ChildProcess = spawn(binary(), ["serve", "--listen", "127.0.0.1:0", "--database", `sqlite://${join(dir, "profiles.db")}`], {
    env: { ...process.env, STEPSTARE_API_TOKEN: token, STEPSTARE_LOG_FORMAT: "text", NO_COLOR: "1", ...extraEnv },
    stdio: ["ignore", "ignore", "pipe"],
  });
  const lines = createInterface({ input: child.stderr! });
  const baseUrl = await new Promise<string>((ok, fail) => {
    const timer = setTimeout(() => fail(new Error("the server did not report its address within 20 s")), 20_000);
    child.once("exit", (code) => fail(new Error(`the server exited (${code}) before listening`)));
    lines.on("line", (line) => {
      const m = /http:\/\/127\.0\.0\.1:\d+/.exec(line);
      if (m) {
        clearTimeout(timer);
        ok(m[0]);
      }
    });
  });
  return {
    baseUrl,
    token,
    async stop() {
      const exited = new Promise((ok) => child.once("exit", ok));
      child.kill("SIGTERM");
      await exited;
      rmSync(dir, { recursive: true, force: true });
    },
  };
}
