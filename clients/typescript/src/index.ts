/**
 * A typed client for the stepstare service.
 *
 * Every request and answer type comes from `schema.ts`, which
 * `openapi-typescript` generates from the service's OpenAPI document
 * (`npm run generate`); calls go through `openapi-fetch`. What this file
 * adds is what the raw client leaves to each caller: problem+json errors
 * thrown as one typed error that names the fields, ETags kept beside the
 * profiles they version, the three answer formats of `POST /v1/plans`
 * narrowed apart, the NDJSON batch read line by line as it arrives, and
 * terrain files uploaded from a `Blob` (a browser `File` is one).
 */
import createClient, { type Client } from "openapi-fetch";
import type { components, paths } from "./schema.js";

export type { components, paths };

/** The OpenAPI document's schemas, by name. */
export type Schemas = components["schemas"];
export type Profile = Schemas["Profile"];
export type StoredProfile = Schemas["StoredProfile"];
export type PlanRequest = Schemas["PlanRequest"];
export type PlanResponse = Schemas["PlanResponse"];
export type PlanFeatureCollection = Schemas["PlanFeatureCollection"];
export type PlanFeature = Schemas["PlanFeature"];
export type QgcPlanFile = Schemas["QgcPlanFile"];
export type BatchLine = Schemas["BatchLine"];
export type BatchResponse = Schemas["BatchResponse"];
export type Problem = Schemas["Problem"];
export type FieldError = Schemas["FieldError"];
export type StoredTerrain = Schemas["StoredTerrain"];

/** A stored profile and the `ETag` of that version. */
export interface Versioned<T> {
  value: T;
  etag: string;
}

/**
 * A non-2xx answer. `problem` is the service's problem+json body when it
 * sent one; a failure below HTTP (refused connection, CORS, abort) is not
 * a `ProblemError` but the `TypeError`/`DOMException` that `fetch` threw.
 */
export class ProblemError extends Error {
  readonly status: number;
  readonly problem: Problem;

  constructor(status: number, problem: Problem) {
    const fields = problem.errors?.map((e) => `${e.field}: ${e.message}`).join("; ");
    super(`${status} ${problem.title}: ${fields || problem.detail}`);
    this.name = "ProblemError";
    this.status = status;
    this.problem = problem;
  }

  /** The names of the fields at fault (`roi.vertices_m[3]`, …). */
  get fields(): string[] {
    return this.problem.errors?.map((e) => e.field) ?? [];
  }

  /** What is wrong with `field`, if it is named. */
  messageFor(field: string): string | undefined {
    return this.problem.errors?.find((e) => e.field === field)?.message;
  }
}

/** How to reach the service. */
export interface ClientOptions {
  /** Where the service is, e.g. `http://127.0.0.1:8080`. */
  baseUrl: string;
  /** The write token (`STEPSTARE_API_TOKEN`), sent as a bearer token. */
  token?: string;
  /** A `fetch` to use instead of the global one. */
  fetch?: typeof globalThis.fetch;
}

/** Options of any call. */
export interface CallOptions {
  /** Aborts the call (the service then stops the plan, where it is still running). */
  signal?: AbortSignal;
}

/** Options of a streamed batch. */
export interface StreamOptions extends CallOptions {
  /** `input` (default): line i after every line before it; `completion`: as soon as planned. */
  order?: "input" | "completion";
}

type Answer<T> = { data?: T; error?: unknown; response: Response };

/** `data`, or the error as a `ProblemError` (a non-problem body becomes `detail`). */
function unwrap<T>({ data, error, response }: Answer<T>): T {
  if (response.ok) return data as T;
  throw toProblemError(response.status, error);
}

function toProblemError(status: number, body: unknown): ProblemError {
  if (isProblem(body)) return new ProblemError(status, body);
  const detail = typeof body === "string" ? body : JSON.stringify(body ?? "");
  return new ProblemError(status, { type: "about:blank", title: `HTTP ${status}`, status, detail });
}

function isProblem(body: unknown): body is Problem {
  return typeof body === "object" && body !== null && "title" in body && "status" in body && "detail" in body;
}

function etagOf(response: Response): string {
  const tag = response.headers.get("etag");
  // Behind CORS the header is readable only where the server exposes it (stepstare does).
  if (!tag) throw new Error("the answer carries no ETag header");
  return tag;
}

/** A `PlanResponse` rather than a mission file. */
export function isPlanResponse(a: Schemas["PlanAnswer"] | Schemas["PlanJsonAnswer"]): a is PlanResponse {
  return "cells" in a;
}

/** A mission file rather than a plan. */
export function isMission(a: Schemas["PlanAnswer"] | Schemas["PlanJsonAnswer"]): a is QgcPlanFile {
  return "fileType" in a;
}

/** The stepstare client: typed calls, each resolving to the answer or throwing `ProblemError`. */
export class Stepstare {
  /** The generated client, for anything the helpers do not cover. */
  readonly raw: Client<paths>;
  private readonly options: ClientOptions;

  constructor(options: ClientOptions) {
    this.options = options;
    const headers: Record<string, string> = {};
    if (options.token) headers.authorization = `Bearer ${options.token}`;
    this.raw = createClient<paths>({ baseUrl: options.baseUrl, headers, fetch: options.fetch });
  }

  /** `GET /healthz`. */
  async healthz(options: CallOptions = {}): Promise<Schemas["Status"]> {
    return unwrap(await this.raw.GET("/healthz", { ...options }));
  }

  /** Every stored profile. */
  async listProfiles(options: CallOptions = {}): Promise<StoredProfile[]> {
    return unwrap(await this.raw.GET("/v1/profiles", { ...options }));
  }

  /** Store a profile; its `ETag` comes back with it. */
  async createProfile(profile: Profile, options: CallOptions = {}): Promise<Versioned<StoredProfile>> {
    const answer = await this.raw.POST("/v1/profiles", { body: profile, ...options });
    return { value: unwrap(answer), etag: etagOf(answer.response) };
  }

  /** One stored profile and its `ETag`. */
  async getProfile(id: string, options: CallOptions = {}): Promise<Versioned<StoredProfile>> {
    const answer = await this.raw.GET("/v1/profiles/{id}", { params: { path: { id } }, ...options });
    return { value: unwrap(answer), etag: etagOf(answer.response) };
  }

  /** Replace a profile; with `ifMatch`, only if it is still that version (else 412). */
  async replaceProfile(id: string, profile: Profile, ifMatch?: string, options: CallOptions = {}): Promise<Versioned<StoredProfile>> {
    const header = ifMatch === undefined ? {} : { "If-Match": ifMatch };
    const answer = await this.raw.PUT("/v1/profiles/{id}", { params: { path: { id }, header }, body: profile, ...options });
    return { value: unwrap(answer), etag: etagOf(answer.response) };
  }

  /** Delete a profile; with `ifMatch`, only if it is still that version (else 412). */
  async deleteProfile(id: string, ifMatch?: string, options: CallOptions = {}): Promise<void> {
    const header = ifMatch === undefined ? {} : { "If-Match": ifMatch };
    unwrap(await this.raw.DELETE("/v1/profiles/{id}", { params: { path: { id }, header }, ...options }));
  }

  /** Store a GeoTIFF terrain (EPSG:4326, one band of heights): a `File` or `Blob` in a browser, bytes anywhere. */
  async uploadTerrain(file: Blob | ArrayBuffer | Uint8Array, options: CallOptions = {}): Promise<StoredTerrain> {
    const answer = await this.raw.POST("/v1/terrains", {
      // The file goes as it is, not through the JSON serialiser.
      body: file as never,
      bodySerializer: (b: unknown) => b as BodyInit,
      headers: { "content-type": "image/tiff" },
      ...options,
    });
    return unwrap(answer);
  }

  /** Every stored terrain. */
  async listTerrains(options: CallOptions = {}): Promise<StoredTerrain[]> {
    return unwrap(await this.raw.GET("/v1/terrains", { ...options }));
  }

  /** One stored terrain's description. */
  async getTerrain(id: string, options: CallOptions = {}): Promise<StoredTerrain> {
    const answer = unwrap(await this.raw.GET("/v1/terrains/{id}", { params: { path: { id } }, headers: { accept: "application/json" }, ...options }));
    if (typeof answer !== "object") throw new Error("the service answered something other than a terrain's description");
    return answer;
  }

  /** One stored terrain's file, as uploaded. */
  async terrainFile(id: string, options: CallOptions = {}): Promise<Blob> {
    const answer = await this.raw.GET("/v1/terrains/{id}", { params: { path: { id } }, headers: { accept: "image/tiff" }, parseAs: "blob", ...options });
    return unwrap(answer) as Blob;
  }

  /** Delete a stored terrain. */
  async deleteTerrain(id: string, options: CallOptions = {}): Promise<void> {
    unwrap(await this.raw.DELETE("/v1/terrains/{id}", { params: { path: { id } }, ...options }));
  }

  /** A plan (the request's `format` is set to `json`). */
  async plan(request: PlanRequest, options: CallOptions = {}): Promise<PlanResponse> {
    const answer = unwrap(await this.raw.POST("/v1/plans", { body: { ...request, format: "json" }, ...options }));
    if (!isPlanResponse(answer)) throw new Error("the service answered something other than a plan");
    return answer;
  }

  /** The plan as an RFC 7946 FeatureCollection in WGS84 (needs `platform.position_wgs84`). */
  async planGeoJson(request: PlanRequest, options: CallOptions = {}): Promise<PlanFeatureCollection> {
    const answer = unwrap(await this.raw.POST("/v1/plans", { body: { ...request, format: "geojson" }, ...options }));
    if (!("features" in answer)) throw new Error("the service answered something other than a FeatureCollection");
    return answer;
  }

  /** The plan as a QGroundControl `.plan` mission (needs `platform.position_wgs84`). */
  async planMission(request: PlanRequest, options: CallOptions = {}): Promise<QgcPlanFile> {
    const answer = unwrap(await this.raw.POST("/v1/plans", { body: { ...request, format: "qgc_plan" }, ...options }));
    if (!isMission(answer)) throw new Error("the service answered something other than a mission");
    return answer;
  }

  /** The plan as an SVG picture. */
  async planSvg(request: PlanRequest, options: CallOptions = {}): Promise<string> {
    return unwrap(await this.raw.POST("/v1/plans/svg", { body: request, parseAs: "text", ...options }));
  }

  /** Many plans in one JSON answer; each item is a plan or that item's own problem. */
  async batch(requests: PlanRequest[], options: CallOptions = {}): Promise<BatchResponse> {
    const answer = unwrap(await this.raw.POST("/v1/plans/batch", { body: { requests }, ...options }));
    if (!("results" in answer)) throw new Error("the service answered something other than a batch");
    return answer;
  }

  /**
   * Many plans streamed: one request per NDJSON line goes up, and each
   * answer line is yielded as soon as it arrives. A line's own failure is
   * in the line (`status`, `problem`); a failure of the whole request
   * throws `ProblemError`. Leaving the loop early aborts the request, so
   * the service stops planning the rest.
   */
  async *streamBatch(requests: Iterable<PlanRequest>, options: StreamOptions = {}): AsyncGenerator<BatchLine> {
    const body = Array.from(requests, (r) => JSON.stringify(r) + "\n").join("");
    const abort = new AbortController();
    const onAbort = () => abort.abort(options.signal?.reason);
    options.signal?.addEventListener("abort", onAbort, { once: true });
    try {
      const { response } = await this.raw.POST("/v1/plans/batch", {
        params: { query: options.order ? { order: options.order } : {} },
        // The body is NDJSON text, not the JSON batch the default serialiser writes.
        body: body as never,
        bodySerializer: (b: unknown) => b as string,
        headers: { "content-type": "application/x-ndjson", accept: "application/x-ndjson" },
        parseAs: "stream",
        signal: abort.signal,
      });
      if (!response.ok) {
        const text = await response.text();
        let parsed: unknown = text;
        try {
          parsed = JSON.parse(text);
        } catch {
          // a body that is not JSON stays text
        }
        throw toProblemError(response.status, parsed);
      }
      if (!response.body) throw new Error("the streamed answer has no body");
      yield* ndjsonLines(response.body);
    } finally {
      options.signal?.removeEventListener("abort", onAbort);
      abort.abort();
    }
  }
}

/** The JSON values of an NDJSON byte stream, one per line, as the lines arrive. */
export async function* ndjsonLines(stream: ReadableStream<Uint8Array>): AsyncGenerator<BatchLine> {
  const reader = stream.getReader();
  const decoder = new TextDecoder();
  let pending = "";
  try {
    for (;;) {
      const { value, done } = await reader.read();
      if (done) break;
      pending += decoder.decode(value, { stream: true });
      let end: number;
      while ((end = pending.indexOf("\n")) >= 0) {
        const line = pending.slice(0, end).trim();
        pending = pending.slice(end + 1);
        if (line) yield JSON.parse(line) as BatchLine;
      }
    }
    pending += decoder.decode();
    if (pending.trim()) yield JSON.parse(pending) as BatchLine;
  } finally {
    reader.releaseLock();
  }
}
