#!/usr/bin/env bash
# Upload a one-degree 1" DEM tile (load/make_tile.py) to a fresh server and
# plan on it: the upload's wall time and the server's extra peak RSS, then a
# plan after a restart (the grid read from the store and decoded: cold) and
# the same plan again (cached: warm). Needs curl, jq and GDAL's Python
# bindings with numpy (Debian's python3-gdal); the release binary built.
#
# Usage: load/terrain_upload.sh [PREDICTOR] [DATABASE]   (defaults: 2, a temporary SQLite file)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$root/target/release/stepstare
work=$(mktemp -d)
trap 'kill $pid 2>/dev/null || true; rm -rf "$work"' EXIT
predictor=${1:-2}
db=${2:-sqlite://$work/store.db}
port=18181
B=http://127.0.0.1:$port
/usr/bin/python3 "$root/load/make_tile.py" "$work/tile.tif" "$predictor"
bytes=$(stat -c %s "$work/tile.tif")

start() {
  "$bin" serve --listen 127.0.0.1:$port --database "$db" >"$work/server.log" 2>&1 &
  pid=$!
  for _ in $(seq 100); do curl -sf -o /dev/null $B/healthz && return; sleep 0.1; done
  echo "the server did not start" >&2; exit 1
}
kb() { awk -v k="$1:" '$1 == k {print $2}' /proc/$pid/status; }

start
before=$(kb VmRSS)
read -r status seconds < <(curl -s -o "$work/terrain.json" -w '%{http_code} %{time_total}\n' \
  -H 'content-type: image/tiff' --data-binary @"$work/tile.tif" $B/v1/terrains)
[[ $status == 201 ]] || { echo "upload: $status $(cat "$work/terrain.json")" >&2; exit 1; }
peak=$(kb VmHWM)
echo "upload of $((bytes / 1000)) kB (predictor $predictor): ${seconds} s, RSS $((before / 1024)) MB before, peak $((peak / 1024)) MB (+$(((peak - before) / 1024)) MB)"
id=$(jq -r .id "$work/terrain.json")

# A 2 km square about 5 km north-east of a platform 3000 m above the datum
# at 7.5 E, 46.5 N.
plan='{"profile": {"camera": {"focal_length_mm": 50, "pixel_size_um": 12, "pixels_x": 640, "pixels_y": 480}},
  "terrain": {"type": "dem", "terrain_id": "'$id'"},
  "platform": {"altitude_amsl_m": 5000, "heading_deg": 45, "position_wgs84": [7.5, 46.5]},
  "roi": {"type": "geojson", "geometry": {"type": "Polygon", "coordinates":
    [[[7.540, 46.530], [7.566, 46.530], [7.566, 46.548], [7.540, 46.548], [7.540, 46.530]]]}}}'
if [[ $db != memory://* ]]; then
  kill $pid; wait $pid 2>/dev/null || true
  start
fi
for round in cold warm; do
  read -r status seconds < <(curl -s -o "$work/plan.json" -w '%{http_code} %{time_total}\n' \
    -H 'content-type: application/json' -d "$plan" $B/v1/plans)
  [[ $status == 200 ]] || { echo "plan: $status $(cat "$work/plan.json")" >&2; exit 1; }
  echo "plan ($round): ${seconds} s, $(jq -c '{cells: .metrics.cell_count, occluded: .metrics.occluded_fraction, total_time_us: .metrics.total_time_us}' "$work/plan.json")"
done
echo "server RSS after: $(($(kb VmRSS) / 1024)) MB, peak $(($(kb VmHWM) / 1024)) MB"
