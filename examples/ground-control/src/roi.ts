// The region being drawn: parts, each an outer ring and its holes, as the
// clicks place their corners.
import type { PlanRequest } from "@stepstare/client";

/** `[lon, lat]`. */
export type LonLat = [number, number];

/** One part: its outer ring and its holes, open rings of clicked corners. */
export interface Part {
  outer: LonLat[];
  holes: LonLat[][];
}

/** What a click adds to. */
export type Target = { kind: "outer"; part: number } | { kind: "hole"; part: number; hole: number };

export class Drawing {
  parts: Part[] = [];
  target: Target | null = null;

  /** The next clicks draw a new part's outer ring. */
  newPart(): void {
    this.parts.push({ outer: [], holes: [] });
    this.target = { kind: "outer", part: this.parts.length - 1 };
  }

  /** The next clicks draw a hole in the last part; false when there is no part yet. */
  newHole(): boolean {
    const part = this.parts.length - 1;
    const p = this.parts[part];
    if (!p || p.outer.length < 3) return false;
    p.holes.push([]);
    this.target = { kind: "hole", part, hole: p.holes.length - 1 };
    return true;
  }

  add(point: LonLat): void {
    const t = this.target;
    if (!t) return;
    const part = this.parts[t.part];
    if (!part) return;
    if (t.kind === "outer") part.outer.push(point);
    else part.holes[t.hole]?.push(point);
  }

  clear(): void {
    this.parts = [];
    this.target = null;
  }

  /** The parts with at least three corners, holes likewise. */
  complete(): Part[] {
    return this.parts
      .filter((p) => p.outer.length >= 3)
      .map((p) => ({ outer: p.outer, holes: p.holes.filter((h) => h.length >= 3) }));
  }

  /** The ROI as a GeoJSON Polygon or MultiPolygon, rings closed; null before a part has three corners. */
  roi(): PlanRequest["roi"] | null {
    const parts = this.complete();
    if (parts.length === 0) return null;
    const close = (ring: LonLat[]): LonLat[] => [...ring, ring[0]!];
    const polygons = parts.map((p) => [close(p.outer), ...p.holes.map(close)]);
    const geometry = polygons.length === 1 ? { type: "Polygon", coordinates: polygons[0] } : { type: "MultiPolygon", coordinates: polygons };
    return { type: "geojson", geometry };
  }

  summary(): string {
    const parts = this.complete();
    if (parts.length === 0) return "Click “New part”, then click the map at each corner.";
    const holes = parts.reduce((n, p) => n + p.holes.length, 0);
    const plural = (n: number, w: string) => `${n} ${w}${n === 1 ? "" : "s"}`;
    return `${plural(parts.length, "part")}, ${plural(holes, "hole")}.`;
  }
}
