# rss.sh — resident-memory sampling for the soak tests (sourced).
# sample_rss PID FILE [INTERVAL]: appends "milliseconds rss_kb" (VmRSS of /proc/PID/status) while PID lives.
# rss_growth FILE [WARMUP_FRACTION] [WARMUP_MS]: prints "growth_mb peak_mb base_mb samples", where growth is
# the median of the last 10% of samples minus the median of the 10% just after warm-up; warm-up is the
# first WARMUP_FRACTION of the run (default 0.2), but at least WARMUP_MS (default 0: start-up and first
# frames, where the driver, the layer and the pipelines are allocated).
sample_rss() {
  local pid=$1 file=$2 interval=${3:-0.5} start; start=$(date +%s%N)
  : >"$file"
  while kill -0 "$pid" 2>/dev/null; do
    local kb; kb=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null)
    [ -n "$kb" ] && echo "$(( ($(date +%s%N) - start) / 1000000 )) $kb" >>"$file"
    sleep "$interval"
  done
}
rss_growth() {
  python3 - "$1" "${2:-0.2}" "${3:-0}" <<'PY'
import statistics, sys
rows = [tuple(map(float, l.split())) for l in open(sys.argv[1]) if len(l.split()) == 2]
end_ms = rows[-1][0] if rows else 0
cut = max(float(sys.argv[2]) * end_ms, float(sys.argv[3]))
w = sum(1 for r in rows if r[0] < cut)
if len(rows) - w < 10:
    print("nan nan nan %d" % (len(rows) - w))
    sys.exit(0)
kb = [r[1] for r in rows]
n = len(kb)
tail = max(1, (n - w) // 10)
base, last = statistics.median(kb[w:w + tail]), statistics.median(kb[-tail:])
print("%.1f %.1f %.1f %d" % ((last - base) / 1024.0, max(kb) / 1024.0, base / 1024.0, n - w))
PY
}
