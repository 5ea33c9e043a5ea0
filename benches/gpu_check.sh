#!/usr/bin/env bash
# GPU check for real hardware (issue 10 item 5): build, the GPU tests with
# BARCHAIN_REQUIRE_GPU=1, the `gpu_screen` bench (eigenproblems/s, transfers included), and the
# goland_doe sweep with --backend gpu and --backend cpu compared row by row (below). Writes
# one summary file; exit 0 only when every step passed. Each step has a time limit.
#
#   bash benches/gpu_check.sh                 # full check (10⁴ designs), sized for < 8 min on a
#                                             # 16-core H100 machine
#   SAMPLES=40 ALLOW_SOFTWARE=1 bash benches/gpu_check.sh   # a quick run on llvmpipe
#
# Environment: OUT_DIR (default target/gpu_check), SAMPLES (designs of goland_doe; default the
# spec's 10 000), ALLOW_SOFTWARE=1 to accept a software adapter (llvmpipe) — otherwise a
# software adapter fails the check, since the point is the hardware path.
set -u
cd "$(dirname "$0")/.."
OUT_DIR=${OUT_DIR:-target/gpu_check}
mkdir -p "$OUT_DIR"
SUMMARY="$OUT_DIR/summary.txt"
LOG="$OUT_DIR/log.txt"
: >"$LOG"
START=$(date +%s)
FAILED=0
{
    echo "barchain GPU check — $(date -u '+%Y-%m-%d %H:%M:%S UTC')"
    echo "host: $(uname -n), $(nproc) cores; commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')"
    command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader | sed 's/^/nvidia-smi: /'
} >"$SUMMARY"

# step NAME LIMIT_S COMMAND…: runs with a time limit, logs, records pass/fail and seconds.
step() {
    local name=$1 limit=$2
    shift 2
    local t0=$(date +%s)
    echo "== $name: $*" >>"$LOG"
    timeout "$limit" "$@" >>"$LOG" 2>&1
    local rc=$?
    local status=ok
    [ "$rc" -eq 0 ] || { status="FAILED (exit $rc$([ "$rc" -eq 124 ] && echo ", over ${limit} s"))"; FAILED=1; }
    echo "$name: $status, $(($(date +%s) - t0)) s" >>"$SUMMARY"
    return "$rc"
}

step build 240 cargo build --release --benches --tests || { echo "build failed; see $LOG" >>"$SUMMARY"; exit 1; }
step gpu_tests 90 env BARCHAIN_REQUIRE_GPU=1 cargo test --release --test gpu --test sweep_gpu -- --nocapture
grep -m1 '^adapter:' "$LOG" >>"$SUMMARY"
if grep -m1 '^adapter:' "$LOG" | grep -q 'software: true' && [ "${ALLOW_SOFTWARE:-0}" != 1 ]; then
    echo "adapter: FAILED — a software adapter ran the tests (set ALLOW_SOFTWARE=1 to accept)" >>"$SUMMARY"
    FAILED=1
fi
step gpu_screen_bench 150 cargo bench --bench gpu_screen -- --warm-up-time 1 --measurement-time 3
# Criterion prints the bench name, then `time:` and `thrpt:` (elements = eigenproblems).
awk '/^screen\//{name=$1} /thrpt:/{print "  " name " " $0}' "$LOG" | sed 's/  */ /g' >>"$SUMMARY"

SPEC="$OUT_DIR/goland_doe.toml"
sed -e "s|^case = .*|case = \"$PWD/cases/goland.toml\"|" ${SAMPLES:+-e "s|^samples = .*|samples = $SAMPLES|"} \
    cases/sweeps/goland_doe.toml >"$SPEC"
for backend in gpu cpu; do
    step "sweep_$backend" 120 ./target/release/barchain sweep "$SPEC" --backend "$backend" --out "$OUT_DIR/doe_$backend.csv" --force --quiet --no-plot
    python3 - "$OUT_DIR/doe_$backend.csv.manifest.json" "$backend" >>"$SUMMARY" <<'PY' || FAILED=1
import json, sys
m = json.load(open(sys.argv[1]))
t = m.get("throughput", {})
print(f"  {sys.argv[2]}: backend {m['backend']}, adapter {m.get('adapter')}, {t.get('designs_per_s', 0):.0f} designs/s, "
      f"{t.get('screen_eigenproblems_per_s', 0):.3g} screen eigenproblems/s, time split {m.get('timings_s')}")
PY
done
# Flags, speeds, frequencies and labels come from the f64 refinement on both backends and must
# be identical; the margin `subcritical_damping_ratio` is sampled from the screen, f32 on the
# GPU, so it is compared to 1e-5 absolute (≈ 100 f32 epsilons of a damping ratio).
python3 - "$OUT_DIR/doe_gpu.csv" "$OUT_DIR/doe_cpu.csv" >>"$SUMMARY" <<'PY' || FAILED=1
import csv, sys
SCREEN, TOL = "subcritical_damping_ratio", 1e-5
gpu, cpu = (list(csv.DictReader(open(p))) for p in sys.argv[1:3])
def same(k, a, b):
    if k != SCREEN or a == b:
        return a == b
    try:
        return abs(float(a) - float(b)) <= TOL
    except ValueError:
        return False
def differing(g, c):
    return [k for k in g if k != "backend" and not same(k, g[k], c.get(k))]
diff = [i for i, (g, c) in enumerate(zip(gpu, cpu)) if differing(g, c)]
worst = max((abs(float(g[SCREEN]) - float(c[SCREEN])) for g, c in zip(gpu, cpu) if g.get(SCREEN) and c.get(SCREEN)), default=0.0)
ok = len(gpu) == len(cpu) and not diff
print(f"row-by-row gpu vs cpu: {'ok' if ok else 'FAILED'} — {len(gpu)} / {len(cpu)} rows, {len(diff)} differ "
      f"(every column but backend exactly; {SCREEN} to {TOL:g}, largest difference {worst:.2e})")
for i in diff[:10]:
    print(f"  design {gpu[i].get('design')}: " + "; ".join(f"{k} gpu={gpu[i][k]} cpu={cpu[i].get(k)}" for k in differing(gpu[i], cpu[i])))
sys.exit(0 if ok else 1)
PY
echo "total: $(($(date +%s) - START)) s; $([ $FAILED -eq 0 ] && echo PASSED || echo FAILED)" >>"$SUMMARY"
cat "$SUMMARY"
exit $FAILED
