// The ground-control page: draw an ROI on a map, set the platform, plan
// through the stepstare client, show and download the answer. Every request
// and answer type is the client's, generated from the OpenAPI document.
import L from "leaflet";
import "leaflet/dist/leaflet.css";
import "./style.css";
import { ProblemError, Stepstare, type PlanFeatureCollection, type PlanRequest, type Profile } from "@stepstare/client";
import { graticule } from "./graticule";
import { Drawing, type LonLat } from "./roi";
import { drawPlan } from "./render";

const $ = <T extends HTMLElement = HTMLInputElement>(id: string) => document.getElementById(id) as T;
const num = (id: string) => Number($(id).value);
const query = new URLSearchParams(location.search);

// Settings: the query string first (`?api=…&tiles=…`), then what this browser kept.
const apiUrl = $("api-url");
apiUrl.value = query.get("api") ?? localStorage.getItem("stepstare.api") ?? "http://127.0.0.1:8080";
const tiles = $("tiles");
tiles.value = query.get("tiles") ?? localStorage.getItem("stepstare.tiles") ?? "";

const map = L.map("map", { zoomControl: false, attributionControl: true }).setView([46.017, 7.75], 13);
L.control.zoom({ position: "topright" }).addTo(map);
L.control.scale({ imperial: false, position: "bottomleft" }).addTo(map);
graticule(map);
let tileLayer: L.TileLayer | null = null;
function applyTiles(): void {
  tileLayer?.remove();
  tileLayer = null;
  const url = tiles.value.trim();
  if (url) tileLayer = L.tileLayer(url, { maxZoom: 19, attribution: new URL(url, location.href).host }).addTo(map);
}
applyTiles();

const sketch = L.layerGroup().addTo(map);
const planLayer = L.layerGroup().addTo(map);
const drawing = new Drawing();
let platform: LonLat = [7.75, 46.017];
let placingPlatform = false;
let lastRequest: PlanRequest | null = null;
let lastAnswer: PlanFeatureCollection | null = null;

const status = $<HTMLParagraphElement>("status");
function say(text: string, kind: "info" | "error" = "info"): void {
  status.textContent = text;
  status.className = kind;
}

function client(): Stepstare {
  const token = $("token").value.trim();
  return new Stepstare({ baseUrl: apiUrl.value.trim().replace(/\/$/, ""), ...(token ? { token } : {}) });
}

/** A readable sentence for a failed call: the problem's fields, or why no answer came. */
function explain(e: unknown): string {
  if (e instanceof ProblemError) {
    const fields = e.problem.errors?.map((f) => `${f.field}: ${f.message}`) ?? [];
    return `${e.status} ${e.problem.title}. ${fields.length ? fields.join("; ") : e.problem.detail}`;
  }
  if (e instanceof TypeError) {
    return (
      `No answer from ${apiUrl.value}: the browser refused the request or could not connect. ` +
      `If the service runs, it must allow this page's origin (${location.origin}): ` +
      `start it with STEPSTARE_CORS_ORIGINS=${location.origin}. Otherwise check the URL.`
    );
  }
  return `Unexpected failure: ${String(e)}`;
}

function redrawSketch(): void {
  sketch.clearLayers();
  const ll = (p: LonLat): [number, number] => [p[1], p[0]];
  for (const part of drawing.parts) {
    for (const [i, ring] of [part.outer, ...part.holes].entries()) {
      const style = { color: i === 0 ? "#1f4e79" : "#7d3c98", weight: 2, dashArray: i === 0 ? undefined : "3 3", className: "sketch" };
      if (ring.length >= 3) sketch.addLayer(L.polygon(ring.map(ll), { ...style, fillOpacity: 0.08 }));
      else if (ring.length === 2) sketch.addLayer(L.polyline(ring.map(ll), style));
      for (const p of ring) sketch.addLayer(L.circleMarker(ll(p), { radius: 3, color: style.color, className: "corner" }));
    }
  }
  sketch.addLayer(L.circleMarker(ll(platform), { radius: 7, color: "#16a085", weight: 2, fillOpacity: 0.3, className: "platform" }));
  $("position").textContent = `${platform[0].toFixed(5)}°, ${platform[1].toFixed(5)}°`;
  $("roi-summary").textContent = drawing.summary();
}

function setMode(id: string | null): void {
  for (const b of document.querySelectorAll<HTMLButtonElement>("button.mode")) b.classList.toggle("active", b.id === id);
  map.getContainer().style.cursor = id ? "crosshair" : "";
}

map.on("click", (e: L.LeafletMouseEvent) => {
  const point: LonLat = [e.latlng.lng, e.latlng.lat];
  if (placingPlatform) {
    platform = point;
    placingPlatform = false;
    setMode(drawing.target ? (drawing.target.kind === "outer" ? "mode-part" : "mode-hole") : null);
  } else {
    drawing.add(point);
  }
  redrawSketch();
});

$("mode-platform").addEventListener("click", () => {
  placingPlatform = true;
  setMode("mode-platform");
  say("Click the map where the platform's nadir is at the scan's start.");
});
$("mode-part").addEventListener("click", () => {
  placingPlatform = false;
  drawing.newPart();
  setMode("mode-part");
  say("Click the map at each corner of the new part.");
});
$("mode-hole").addEventListener("click", () => {
  placingPlatform = false;
  if (!drawing.newHole()) return say("Draw a part with three corners before a hole in it.", "error");
  setMode("mode-hole");
  say("Click the map at each corner of the hole.");
});
$("clear").addEventListener("click", () => {
  drawing.clear();
  planLayer.clearLayers();
  setMode(null);
  redrawSketch();
});

/** The camera and gimbal as the fields give them. */
function profileFromFields(): Profile {
  const rate = $("rate").value.trim();
  const kind = $<HTMLSelectElement>("kind").value as "roll_pitch" | "pitch_roll" | "yaw_pitch";
  const gimbal = {
    kind,
    ...(rate ? { max_rate_deg_s: [Number(rate), Number(rate)], max_accel_deg_s2: [4 * Number(rate), 4 * Number(rate)] } : {}),
  };
  const threshold = $("threshold").value.trim();
  return {
    camera: { focal_length_mm: num("focal"), pixel_size_um: num("pixel"), pixels_x: num("pixels-x"), pixels_y: num("pixels-y") },
    gimbal,
    ...(threshold ? { resolution_threshold_m: Number(threshold) } : {}),
  };
}

function buildRequest(): PlanRequest | null {
  const roi = drawing.roi();
  if (!roi) return null;
  const id = $<HTMLSelectElement>("profile").value;
  return {
    ...(id ? { profile_id: id } : { profile: profileFromFields() }),
    platform: {
      altitude_m: num("altitude"),
      heading_deg: num("heading"),
      position_wgs84: platform,
      velocity_m_s: [num("vel-east"), num("vel-north")],
    },
    roi,
    method: $<HTMLSelectElement>("method").value as PlanRequest["method"],
    path: $<HTMLSelectElement>("path").value as PlanRequest["path"],
  };
}

function showMetrics(plan: PlanFeatureCollection | null): void {
  const m = plan?.metrics;
  $("cell-count").textContent = m ? String(m.cell_count) : "–";
  $("coverage").textContent = m ? `${(m.coverage_rate * 100).toFixed(4)} %` : "–";
  $("path-length").textContent = m?.path_length_deg != null ? `${m.path_length_deg.toFixed(2)}°` : "–";
  $("scan-time").textContent = m?.scan_time_s != null ? `${m.scan_time_s.toFixed(3)} s` : "–";
}

$("plan-button").addEventListener("click", async () => {
  const request = buildRequest();
  if (!request) return say("Draw a region of interest first: “New part”, then three or more clicks on the map.", "error");
  say("Planning…");
  try {
    const plan = await client().planGeoJson(request);
    lastRequest = request;
    lastAnswer = plan;
    const bounds = drawPlan(planLayer, plan);
    if (bounds) map.fitBounds(bounds.pad(0.15));
    showMetrics(plan);
    $<HTMLButtonElement>("download-geojson").disabled = false;
    $<HTMLButtonElement>("download-plan").disabled = false;
    say(`Planned: ${plan.metrics.cell_count} stares, coverage ${(plan.metrics.coverage_rate * 100).toFixed(4)} %.`);
  } catch (e) {
    lastAnswer = null;
    planLayer.clearLayers();
    showMetrics(null);
    say(explain(e), "error");
  }
});

function download(name: string, body: unknown, type: string): void {
  document.getElementById("download-link")?.remove();
  const a = document.createElement("a");
  a.id = "download-link";
  a.download = name;
  a.href = URL.createObjectURL(new Blob([JSON.stringify(body, null, 1)], { type }));
  a.textContent = name;
  $("status").after(a);
  a.click();
}

$("download-geojson").addEventListener("click", () => {
  if (lastAnswer) download("stepstare.geojson", lastAnswer, "application/geo+json");
});
$("download-plan").addEventListener("click", async () => {
  if (!lastRequest) return;
  try {
    download("stepstare.plan", await client().planMission(lastRequest), "application/json");
    say("Mission written: stepstare.plan (QGroundControl; the vehicle's gimbal must have the plan's kinematics for these footprints).");
  } catch (e) {
    say(explain(e), "error");
  }
});

async function loadProfiles(): Promise<void> {
  const select = $<HTMLSelectElement>("profile");
  const keep = select.value;
  try {
    const profiles = await client().listProfiles();
    select.replaceChildren(new Option("inline (the fields below)", ""), ...profiles.map((p) => new Option(p.name, p.id)));
    select.value = profiles.some((p) => p.id === keep) ? keep : "";
  } catch (e) {
    say(explain(e), "error");
  }
}

$("save-profile").addEventListener("click", async () => {
  try {
    const { value } = await client().createProfile({ ...profileFromFields(), name: $("profile-name").value.trim() });
    await loadProfiles();
    $<HTMLSelectElement>("profile").value = value.id;
    say(`Profile “${value.name}” saved.`);
  } catch (e) {
    say(explain(e), "error");
  }
});

apiUrl.addEventListener("change", () => {
  localStorage.setItem("stepstare.api", apiUrl.value);
  void loadProfiles();
});
tiles.addEventListener("change", () => {
  localStorage.setItem("stepstare.tiles", tiles.value);
  applyTiles();
});

declare global {
  interface Window {
    /** For tests and the console: the map and the last exchange with the service. */
    groundControl: {
      map: L.Map;
      buildRequest: () => PlanRequest | null;
      last: () => { request: PlanRequest | null; answer: PlanFeatureCollection | null };
      /** Viewport pixel of `[lon, lat]`. */
      pixel: (p: LonLat) => [number, number];
    };
  }
}
window.groundControl = {
  map,
  buildRequest,
  last: () => ({ request: lastRequest, answer: lastAnswer }),
  pixel: ([lon, lat]) => {
    const p = map.latLngToContainerPoint([lat, lon]);
    const r = map.getContainer().getBoundingClientRect();
    return [r.left + p.x, r.top + p.y];
  },
};

redrawSketch();
void loadProfiles();
