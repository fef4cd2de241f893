// A plan's FeatureCollection drawn on the map: footprints numbered in
// visiting order, the path, the platform's track and nadir, the ROI.
import L from "leaflet";
import type { PlanFeature, PlanFeatureCollection } from "@stepstare/client";

type Geometry = PlanFeature["geometry"];

const latLngs = (ring: number[][]): L.LatLngExpression[] => ring.map(([lon, lat]) => [lat!, lon!] as [number, number]);

function polygonRings(g: Geometry): L.LatLngExpression[][][] {
  if (g.type === "Polygon") return [g.coordinates.map(latLngs)];
  if (g.type === "MultiPolygon") return g.coordinates.map((p) => p.map(latLngs));
  return [];
}

/** Replaces what `layer` shows with `plan`; returns the footprints' bounds. */
export function drawPlan(layer: L.LayerGroup, plan: PlanFeatureCollection): L.LatLngBounds | null {
  layer.clearLayers();
  let bounds: L.LatLngBounds | null = null;
  const extend = (l: L.Polygon | L.Polyline) => {
    bounds = bounds ? bounds.extend(l.getBounds()) : l.getBounds();
  };
  for (const f of plan.features) {
    const p = f.properties;
    const g = f.geometry;
    switch (p.kind) {
      case "roi":
        for (const rings of polygonRings(g)) {
          layer.addLayer(L.polygon(rings, { color: "#1f4e79", weight: 2, fillOpacity: 0.05, className: "roi", interactive: false }));
        }
        break;
      case "footprint": {
        const [rings] = polygonRings(g);
        if (!rings) break;
        const poly = L.polygon(rings, { color: "#c0392b", weight: 1, fillColor: "#e67e22", fillOpacity: 0.18, className: "footprint" });
        const visit = p.visit ?? p.index;
        const other = p.yaw_deg != null ? `yaw ${p.yaw_deg.toFixed(2)}°` : `roll ${(p.roll_deg ?? 0).toFixed(2)}°`;
        poly.bindTooltip(`stare ${visit + 1}: pitch ${p.pitch_deg.toFixed(2)}°, ${other}, zone ${p.zone}`);
        layer.addLayer(poly);
        extend(poly);
        const centre = poly.getBounds().getCenter();
        layer.addLayer(L.marker(centre, { icon: L.divIcon({ className: "visit", html: String(visit + 1), iconSize: [20, 14] }), interactive: false }));
        break;
      }
      case "path":
        if (g.type === "LineString") layer.addLayer(L.polyline(latLngs(g.coordinates), { color: "#2c3e50", weight: 2, dashArray: "4 4", className: "path" }));
        break;
      case "track":
        if (g.type === "LineString") {
          const line = L.polyline(latLngs(g.coordinates), { color: "#16a085", weight: 3, className: "track" });
          line.bindTooltip(`track: ${p.scan_time_s.toFixed(3)} s at [${p.velocity_m_s.join(", ")}] m/s`);
          layer.addLayer(line);
        }
        break;
      case "nadir":
        if (g.type === "Point") {
          const [lon, lat] = g.coordinates;
          layer.addLayer(L.circleMarker([lat!, lon!], { radius: 5, color: "#16a085", fillOpacity: 1, className: "nadir" }).bindTooltip(`nadir, ${p.altitude_m} m`));
        }
        break;
    }
  }
  return bounds;
}
