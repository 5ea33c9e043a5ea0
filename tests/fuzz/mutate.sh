#!/usr/bin/env bash
# Long local fuzz campaigns (issue 9): mutate the shipped cases (one to three numbers replaced by
# hostile or scaled values, lines deleted or duplicated) and run `check` and `flutter --json` on
# each through the release binary, as the suite's tests/fuzz.rs does in small numbers.
#
#   tests/fuzz/mutate.sh [RUNS] [SEED]      # defaults: 1000 runs, seed 1
#
# Counts panics, aborts/signals, hangs (> 20 s), exit codes other than 0/1/2 and non-finite
# numbers (NaN/inf, or a null outside "flutter"/"divergence"/"subcritical_damping_ratio") printed at exit 0. Every failing
# input is kept under target/fuzz-failures/ with the command and its output. Exit 1 if any.
set -u
runs=${1:-1000}
RANDOM=${2:-1}
root=$(cd "$(dirname "$0")/../.." && pwd)
bin="$root/target/release/barchain"
[ -x "$bin" ] || cargo build --release --manifest-path "$root/Cargo.toml" >&2 || exit 1
work=$(mktemp -d)
failures="$root/target/fuzz-failures"
mkdir -p "$failures"
trap 'rm -rf "$work"' EXIT
hostile=(0 0.0 -1 nan inf -inf 1e-300 1e300 1e-30 1e30 1e-9 1e9 2.5e-12 18446744073709551617 1000000000 '"text"' 400 200 3)
cases=("$root"/cases/*.toml)
declare -A seen=([ok]=0 [bad_input]=0 [failed]=0 [panic]=0 [signal]=0 [hang]=0 [nonfinite]=0)

mutate() { # FILE → mutated text on stdout
    local text lines n k edits i line key
    text=$(cat "$1")
    edits=$((1 + RANDOM % 3))
    for ((i = 0; i < edits; i++)); do
        mapfile -t lines < <(printf '%s\n' "$text" | grep -n '=' | grep -v '^[0-9]*:[[:space:]]*#' | cut -d: -f1)
        n=${#lines[@]}
        [ "$n" -gt 0 ] || break
        k=${lines[$((RANDOM % n))]}
        case $((RANDOM % 8)) in
            0) text=$(printf '%s\n' "$text" | sed "${k}d") ;;
            1) text=$(printf '%s\n' "$text" | sed "${k}p") ;;
            2|3|4) line=$(printf '%s\n' "$text" | sed -n "${k}p"); key=${line%%=*}
               text=$(printf '%s\n' "$text" | sed "${k}s|.*|${key}= ${hostile[$((RANDOM % ${#hostile[@]}))]}|") ;;
            *) factor=$(awk -v r=$RANDOM 'BEGIN { printf "%.6g", 10 ^ ((r / 32767.0) * 6 - 3) }')
               text=$(printf '%s\n' "$text" | awk -v k="$k" -v f="$factor" 'NR == k && match($0, /[0-9]+(\.[0-9]*)?([eE][-+]?[0-9]+)?/) {
                   x = substr($0, RSTART, RLENGTH); v = x * f
                   y = (x ~ /[.eE]/) ? sprintf("%.6e", v) : sprintf("%d", v + 0.5)
                   $0 = substr($0, 1, RSTART - 1) y substr($0, RSTART + RLENGTH) } { print }') ;;
        esac
    done
    printf '%s\n' "$text"
}

null_in_json() { # FILE → success when a null sits outside "flutter"/"divergence"/"subcritical_damping_ratio"
    python3 - "$1" <<'PY'
import json, sys
def walk(v, key):
    if v is None and key not in ("flutter", "divergence", "subcritical_damping_ratio"):
        sys.exit(0)
    for k, x in (v.items() if isinstance(v, dict) else ((key, x) for x in v) if isinstance(v, list) else ()):
        walk(x, k)
try:
    walk(json.load(open(sys.argv[1])), "")
except ValueError:
    sys.exit(0)
sys.exit(1)
PY
}

classify() { # RC STDOUT STDERR → class
    local rc=$1
    if [ "$rc" -eq 124 ]; then echo hang
    elif grep -q panicked "$3"; then echo panic
    elif [ "$rc" -gt 2 ]; then echo signal
    elif [ "$rc" -eq 0 ] && grep -Eqi '(^|[^a-z])(nan|inf|infinity)([^a-z]|$)' "$2"; then echo nonfinite
    elif [ "$rc" -eq 0 ] && grep -q '^{' "$2" && null_in_json "$2"; then echo nonfinite
    elif [ "$rc" -eq 0 ]; then echo ok
    elif [ "$rc" -eq 2 ]; then echo bad_input
    else echo failed; fi
}

for ((run = 1; run <= runs; run++)); do
    case_file=${cases[$((RANDOM % ${#cases[@]}))]}
    mutate "$case_file" > "$work/case.toml"
    for command in check "flutter --json"; do
        # shellcheck disable=SC2086
        timeout 20 "$bin" $command "$work/case.toml" > "$work/out" 2> "$work/err"
        rc=$?
        class=$(classify "$rc" "$work/out" "$work/err")
        seen[$class]=$((seen[$class] + 1))
        [ "$class" = failed ] && echo "note: exit 1 (analysis failure) for barchain $command: $(tail -n 1 "$work/err")" >&2
        case $class in ok|bad_input|failed) ;; *)
            keep="$failures/run$run-${command%% *}"
            mkdir -p "$keep"; cp "$work/case.toml" "$work/out" "$work/err" "$keep/"
            echo "$class: barchain $command $keep/case.toml (from $(basename "$case_file"))" >&2 ;;
        esac
    done
done
summary=""
for class in ok bad_input failed panic signal hang nonfinite; do summary+="$class=${seen[$class]} "; done
echo "$runs mutated cases, $((2 * runs)) commands: $summary"
[ $((seen[panic] + seen[signal] + seen[hang] + seen[nonfinite])) -eq 0 ]
