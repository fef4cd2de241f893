// Lines of equal longitude and latitude over the view, spaced for the zoom,
// with their values: the map's reference where no tile server is reachable.
import L from "leaflet";

/** A step of 1, 2 or 5 × 10^k degrees giving 4 to 10 lines across `span`. */
export function step(spanDeg: number): number {
  const raw = spanDeg / 6;
  const decade = 10 ** Math.floor(Math.log10(raw));
  const k = raw / decade;
  return decade * (k < 1.5 ? 1 : k < 3.5 ? 2 : 5);
}

function label(v: number, step: number, pos: string, neg: string): string {
  const digits = Math.max(0, -Math.floor(Math.log10(step)));
  return `${Math.abs(v).toFixed(digits)}° ${v >= 0 ? pos : neg}`;
}

/** Draws the graticule into `layer` for `map`'s view, now and after every move. */
export function graticule(map: L.Map): L.LayerGroup {
  const layer = L.layerGroup().addTo(map);
  const draw = () => {
    layer.clearLayers();
    const b = map.getBounds();
    const s = step(Math.max(b.getEast() - b.getWest(), b.getNorth() - b.getSouth()));
    const style = { color: "#8a9bb0", weight: 1, opacity: 0.6, interactive: false, className: "graticule" };
    for (let lon = Math.ceil(b.getWest() / s) * s; lon <= b.getEast(); lon += s) {
      layer.addLayer(L.polyline([[b.getSouth(), lon], [b.getNorth(), lon]], style));
      const tip = L.tooltip({ permanent: true, direction: "bottom", className: "graticule-label" });
      layer.addLayer(tip.setLatLng([b.getNorth(), lon]).setContent(label(lon, s, "E", "W")));
    }
    for (let lat = Math.ceil(b.getSouth() / s) * s; lat <= b.getNorth(); lat += s) {
      layer.addLayer(L.polyline([[lat, b.getWest()], [lat, b.getEast()]], style));
      const tip = L.tooltip({ permanent: true, direction: "right", className: "graticule-label" });
      layer.addLayer(tip.setLatLng([lat, b.getWest()]).setContent(label(lat, s, "N", "S")));
    }
  };
  map.on("moveend zoomend resize", draw);
  draw();
  return layer;
}
