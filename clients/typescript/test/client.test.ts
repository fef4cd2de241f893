// The client against a real stepstare server (test/server.ts starts one).
import assert from "node:assert/strict";
import { after, before, describe, test } from "node:test";
import { ProblemError, Stepstare, type PlanRequest, type Profile } from "../src/index.ts";
import { startServer, type Server } from "./server.ts";

const camera = { focal_length_mm: 50, pixel_size_um: 12, pixels_x: 640, pixels_y: 480 };
const gimbal = { pitch_limits_deg: [-80, 80], roll_limits_deg: [-80, 80] };
const lwir: Profile = { name: "lwir-50mm", camera, gimbal, resolution_threshold_m: 2 };

/** The README's example: a 900 m circle 1.2 km east and 300 m south of the nadir. */
const circle: PlanRequest = {
  profile: { camera, gimbal, resolution_threshold_m: 2 },
  platform: { altitude_m: 5000, heading_deg: 20, position_m: [0, 0] },
  roi: { type: "circle", center_m: [1200, -300], radius_m: 900 },
  path: "tour",
};

/** The same platform over Zermatt, for the geodetic formats. */
const geodetic = (roi: PlanRequest["roi"]): PlanRequest => ({
  ...circle,
  platform: { altitude_m: 5000, heading_deg: 20, position_wgs84: [7.75, 46.017] },
  roi,
  include_footprints: true,
});

let server: Server;
let api: Stepstare;

before(async () => {
  server = await startServer();
  api = new Stepstare({ baseUrl: server.baseUrl, token: server.token });
});
after(async () => server?.stop());

async function rejects(p: Promise<unknown>): Promise<ProblemError> {
  try {
    await p;
  } catch (e) {
    assert.ok(e instanceof ProblemError, `expected a ProblemError, got ${e}`);
    return e;
  }
  assert.fail("expected the call to fail");
}

describe("profiles", () => {
  test("create, read, replace with If-Match, delete", async () => {
    assert.deepEqual(await api.healthz(), { status: "ok" });
    const created = await api.createProfile(lwir);
    assert.equal(created.value.name, "lwir-50mm");
    assert.match(created.etag, /^".+"$/);
    const id = created.value.id;
    assert.ok((await api.listProfiles()).some((p) => p.id === id));

    const read = await api.getProfile(id);
    assert.equal(read.etag, created.etag);
    assert.deepEqual(read.value.camera, camera);

    const replaced = await api.replaceProfile(id, { ...lwir, resolution_threshold_m: 3 }, read.etag);
    assert.equal(replaced.value.resolution_threshold_m, 3);
    assert.notEqual(replaced.etag, read.etag);

    // The old version is gone: both writes naming it are refused with 412.
    const stale = await rejects(api.replaceProfile(id, lwir, read.etag));
    assert.equal(stale.status, 412);
    assert.equal(stale.problem.status, 412);
    assert.equal((await rejects(api.deleteProfile(id, read.etag))).status, 412);

    // A stored profile plans by its id.
    const { profile: _, ...byId } = circle;
    const plan = await api.plan({ ...byId, profile_id: id });
    assert.equal(plan.metrics.coverage_rate, 1);

    await api.deleteProfile(id, replaced.etag);
    const gone = await rejects(api.getProfile(id));
    assert.equal(gone.status, 404);
  });

  test("writes need the token, and a duplicate name is a 409", async () => {
    const anonymous = new Stepstare({ baseUrl: server.baseUrl });
    const refused = await rejects(anonymous.createProfile({ ...lwir, name: "no-token" }));
    assert.equal(refused.status, 401);
    const first = await api.createProfile({ ...lwir, name: "twice" });
    assert.equal((await rejects(api.createProfile({ ...lwir, name: "twice" }))).status, 409);
    await api.deleteProfile(first.value.id);
  });
});

describe("plans", () => {
  test("JSON: the README's circle is 12 cells on an optimal closed tour", async () => {
    const plan = await api.plan(circle);
    assert.equal(plan.cells.length, 12);
    assert.equal(plan.metrics.cell_count, 12);
    assert.equal(plan.metrics.coverage_rate, 1);
    assert.equal(plan.path?.closed, true);
    assert.equal(plan.path?.optimal, true);
    assert.deepEqual([...(plan.path?.order ?? [])].sort((a, b) => a - b), plan.cells.map((c) => c.index));
  });

  test("GeoJSON: one footprint per cell, the path, the nadir, in WGS84", async () => {
    const roi: PlanRequest["roi"] = { type: "circle", center_wgs84: [7.765, 46.014], radius_m: 900 };
    const plan = await api.plan(geodetic(roi));
    const map = await api.planGeoJson(geodetic(roi));
    assert.equal(map.type, "FeatureCollection");
    const kinds = map.features.map((f) => f.properties.kind);
    assert.equal(kinds.filter((k) => k === "footprint").length, plan.cells.length);
    assert.equal(kinds.filter((k) => k === "roi").length, 1);
    assert.equal(kinds.filter((k) => k === "path").length, 1);
    const nadir = map.features.find((f) => f.properties.kind === "nadir");
    assert.deepEqual(nadir?.geometry.type === "Point" && nadir.geometry.coordinates, [7.75, 46.017]);
    for (const f of map.features) {
      if (f.properties.kind !== "footprint") continue;
      assert.equal(f.geometry.type, "Polygon");
      const ring = f.geometry.type === "Polygon" ? f.geometry.coordinates[0]! : [];
      assert.equal(ring.length, 5);
      for (const [lon, lat] of ring) assert.ok(lon! > 7.6 && lon! < 7.9 && lat! > 45.9 && lat! < 46.1, `${lon}, ${lat}`);
    }
    assert.equal(map.metrics.cell_count, plan.cells.length);
  });

  test("a region with a hole is covered completely, the hole a ring of its own", async () => {
    const request: PlanRequest = {
      ...circle,
      roi: {
        type: "polygon",
        vertices_m: [[-900, -600], [1500, -500], [1200, 1100], [-600, 900]],
        holes_m: [[[0, 0], [500, 0], [300, 400]]],
      },
    };
    const plan = await api.plan(request);
    assert.equal(plan.metrics.coverage_rate, 1);
    const ll = (x: number, y: number): [number, number] => [7.75 + x / 77_000, 46.017 + y / 111_000];
    const outer = [ll(-900, -600), ll(1500, -500), ll(1200, 1100), ll(-600, 900), ll(-900, -600)];
    const hole = [ll(0, 0), ll(300, 400), ll(500, 0), ll(0, 0)];
    const map = await api.planGeoJson(geodetic({ type: "geojson", geometry: { type: "Polygon", coordinates: [outer, hole] } }));
    const roi = map.features.find((f) => f.properties.kind === "roi");
    assert.equal(roi?.geometry.type, "Polygon");
    assert.equal(roi?.geometry.type === "Polygon" && roi.geometry.coordinates.length, 2);
    assert.equal(map.metrics.coverage_rate, 1);
  });

  test("a QGroundControl mission captures once per cell", async () => {
    const request = geodetic({ type: "circle", center_wgs84: [7.765, 46.014], radius_m: 900 });
    const plan = await api.plan(request);
    const mission = await api.planMission(request);
    assert.equal(mission.fileType, "Plan");
    assert.equal(mission.groundStation, "stepstare");
    const commands = mission.mission.items.map((i) => i.command);
    assert.equal(commands.filter((c) => c === 2000).length, plan.cells.length, "IMAGE_START_CAPTURE per stare");
    assert.equal(commands.filter((c) => c === 195).length, plan.cells.length, "DO_SET_ROI_LOCATION per stare");
    assert.equal(commands[0], 16);
    assert.equal(commands.at(-1), 197);
    assert.deepEqual(mission.mission.plannedHomePosition.slice(0, 2), [46.017, 7.75]);
  });

  test("an aborted call rejects with the abort, not a ProblemError", async () => {
    const abort = new AbortController();
    const pending = api.plan({ ...circle, method: "pso" }, { signal: abort.signal });
    abort.abort();
    await assert.rejects(pending, (e: unknown) => e instanceof Error && e.name === "AbortError" && !(e instanceof ProblemError));
    assert.equal((await api.plan(circle)).cells.length, 12);
  });

  test("SVG: a picture", async () => {
    const svg = await api.planSvg(circle);
    assert.match(svg, /^<svg[\s\S]*<\/svg>\s*$/);
  });

  test("a bad request names its fields", async () => {
    const bad = await rejects(api.plan({ ...circle, roi: { type: "circle", center_m: [1200, -300], radius_m: -1 } }));
    assert.equal(bad.status, 422);
    assert.deepEqual(bad.fields, ["roi.radius_m"]);
    assert.ok(bad.messageFor("roi.radius_m"));
    assert.match(bad.message, /roi\.radius_m/);
    const hole = await rejects(
      api.plan({ ...circle, roi: { type: "polygon", vertices_m: [[0, 0], [1000, 0], [0, 1000]], holes_m: [[[100, 100], [Number.NaN, 0], [200, 300]]] } }),
    );
    assert.equal(hole.status, 422);
    // NaN has no JSON form: it goes out as null, and the field is named.
    assert.deepEqual(hole.fields, ["roi.holes_m[0][1][0]"]);
    const geo = await rejects(api.planGeoJson(circle));
    assert.equal(geo.status, 422);
    assert.deepEqual(geo.fields, ["platform.position_wgs84"]);
  });
});

describe("terrains", () => {
  test("a GeoTIFF goes up from a Blob, is described, comes back as it was, and goes", async () => {
    const { readFile } = await import("node:fs/promises");
    const bytes = await readFile(new URL("./fixtures/zermatt-4x3.tif", import.meta.url));
    const stored = await api.uploadTerrain(new Blob([bytes], { type: "image/tiff" }));
    // The grid of fixtures/zermatt-4x3.asc: samples at the 0.001° cells' centres.
    assert.deepEqual(stored.size, [4, 3]);
    const want = [7.7005, 46.0005, 7.7035, 46.0025];
    stored.bounds_wgs84.forEach((v, i) => assert.ok(Math.abs(v - want[i]!) < 1e-9, `${stored.bounds_wgs84}`));
    assert.deepEqual(stored.height_range_m, [1001, 1012]);
    assert.equal(stored.nodata, -9999);
    assert.equal(stored.file_bytes, bytes.length);
    assert.deepEqual(await api.getTerrain(stored.id), stored);
    assert.ok((await api.listTerrains()).some((t) => t.id === stored.id));
    const back = new Uint8Array(await (await api.terrainFile(stored.id)).arrayBuffer());
    assert.deepEqual(back, new Uint8Array(bytes));
    const refused = await rejects(api.uploadTerrain(new TextEncoder().encode("not a tiff")));
    assert.equal(refused.status, 422);
    assert.deepEqual(refused.fields, ["body"]);
    await api.deleteTerrain(stored.id);
    assert.equal((await rejects(api.getTerrain(stored.id))).status, 404);
  });
});

describe("batches", () => {
  const items: PlanRequest[] = [
    circle,
    { ...circle, roi: { type: "circle", center_m: [0, 2000], radius_m: 600 } },
    { ...circle, roi: { type: "circle", center_m: [0, 0], radius_m: -5 } },
    { ...circle, path: "boustrophedon" },
  ];

  test("JSON: each item a plan or its own problem", async () => {
    const { results } = await api.batch(items);
    assert.equal(results.length, 4);
    assert.ok("cells" in results[0]!);
    const problem = results[2]!;
    assert.ok("status" in problem && problem.status === 422);
  });

  test("NDJSON: one line per item, as the answers arrive, in input order or as completed", async () => {
    for (const order of ["input", "completion"] as const) {
      const lines = [];
      for await (const line of api.streamBatch(items, { order })) lines.push(line);
      assert.equal(lines.length, items.length);
      const byIndex = [...lines].sort((a, b) => a.index - b.index);
      assert.deepEqual(byIndex.map((l) => l.index), [0, 1, 2, 3]);
      if (order === "input") assert.deepEqual(lines.map((l) => l.index), [0, 1, 2, 3]);
      assert.deepEqual(byIndex.map((l) => l.status), [200, 200, 422, 200]);
      const first = byIndex[0]!.plan;
      assert.ok(first && "cells" in first && first.cells.length === 12);
      assert.deepEqual(byIndex[2]!.problem?.errors?.map((e) => e.field), ["roi.radius_m"]);
    }
  });

  test("NDJSON: leaving the loop early ends the request", async () => {
    const many = Array.from({ length: 50 }, () => circle);
    let seen = 0;
    for await (const line of api.streamBatch(many)) {
      assert.equal(line.status, 200);
      seen += 1;
      if (seen === 2) break;
    }
    assert.equal(seen, 2);
    // The server is still there for the next request.
    assert.equal((await api.plan(circle)).cells.length, 12);
  });

  test("NDJSON: past the server's line limit, a 413 line ends the stream", async () => {
    const small = await startServer({ STEPSTARE_MAX_BATCH_LINES: "3" });
    try {
      const limited = new Stepstare({ baseUrl: small.baseUrl });
      const lines = [];
      for await (const line of limited.streamBatch(Array.from({ length: 6 }, () => circle))) lines.push(line);
      assert.deepEqual(lines.map((l) => [l.index, l.status]), [[0, 200], [1, 200], [2, 200], [3, 413]]);
      assert.equal(lines[3]!.problem?.status, 413);
    } finally {
      await small.stop();
    }
  });
});
