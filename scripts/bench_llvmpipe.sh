#!/usr/bin/env bash
# Reruns issue 10's llvmpipe table in one run: for each row, meshshot and llvmpipe turns
# alternated (M L M L ..., the order flipped every turn), medians over the turns.
#
# In:  a meshshot release binary (MESHSHOT), the peer scripts in ../shared/peers (used in
#      place), gen_mesh.py's binary meshes in MESHES (made here when missing), the peer's venv.
# Out: OUT_DIR/turns.tsv   one line per turn: row, side, turn, seconds, fastest seconds, load
#                          average before the turn, minor faults, peak RSS KB, stages
#      OUT_DIR/summary.md  the table: per row the median meshshot and llvmpipe time, the ratio
#                          of the medians, the range of the per-turn ratios, the loads
#      OUT_DIR/raw/        every command's output
#
# Rows (1000x1000 unless named; "2 threads" = meshshot --threads 2, LP_NUM_THREADS=2):
#   torus_10k torus_100k torus_1m torus_4m torus_1m_4000 heightfield_1m   frame times
#   torus_1m_1core torus_10k_1core   both under `taskset -c 0`, meshshot --threads 1,
#                                    LP_NUM_THREADS=0 (llvmpipe rasterizes in the calling thread)
#   process_torus_4m process_torus_4m_1core   whole processes under /usr/bin/time -v:
#       `meshshot course 1e --edition 2016 --stats` (read + scene + render + PNG) against
#       `python peer_llvmpipe.py FILE --frames 0 --png OUT` (start-up + EGL + load + frame + PNG)
# meshshot's frame is `meshshot bench --repeat MS_REPEAT --only =NAME` (median after a warm-up:
# scene build + render into a kept framebuffer); llvmpipe's is peer_llvmpipe.py's `frame_s`
# (clear + draw + readback, median of FRAMES frames after its first).
#
# usage: scripts/bench_llvmpipe.sh [OUT_DIR]      (default /tmp/bench_llvmpipe)
#   env: MESHSHOT (default target/release/meshshot), PEERS (../shared/peers), VENV
#        (/work/peer-venv), MESHES (/work/bench-meshes), TURNS (3), FRAMES (10), MS_REPEAT (7),
#        ONLY (space-separated row keys)
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(dirname "$HERE")
MESHSHOT=${MESHSHOT:-$ROOT/target/release/meshshot}
PEERS=$(cd "${PEERS:-$ROOT/../shared/peers}" && pwd)
VENV=${VENV:-/work/peer-venv}
MESHES=${MESHES:-/work/bench-meshes}
TURNS=${TURNS:-3}
FRAMES=${FRAMES:-10}
MS_REPEAT=${MS_REPEAT:-7}
ONLY=${ONLY:-}
OUT=${1:-/tmp/bench_llvmpipe}
PY="$VENV/bin/python"
TSV="$OUT/turns.tsv"
mkdir -p "$OUT/raw"

log() { echo "[bench_llvmpipe] $*" >&2; }
load() { cut -d' ' -f1 /proc/loadavg; }
now() { date +%s.%N; }
want() { [ -z "$ONLY" ] || [[ " $ONLY " == *" $1 "* ]]; }

[ -x "$MESHSHOT" ] || { echo "no meshshot binary at $MESHSHOT" >&2; exit 1; }
[ -x /usr/bin/time ] || { echo "/usr/bin/time missing (apt-get install time)" >&2; exit 1; }
if ! "$PY" -c 'import numpy, moderngl, glcontext, PIL' >/dev/null 2>&1; then
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install --quiet -r "$PEERS/requirements.txt"
fi
mkdir -p "$MESHES"
for s in 10k 100k 1m 4m; do
    [ -s "$MESHES/torus_${s}_binary.vtk" ] ||
        "$PY" "$PEERS/gen_mesh.py" --outdir "$MESHES" --shape torus --sizes "$s" --formats binary
done
[ -s "$MESHES/heightfield_1m_binary.vtk" ] ||
    "$PY" "$PEERS/gen_mesh.py" --outdir "$MESHES" --shape heightfield --sizes 1m --formats binary

export EGL_PLATFORM=surfaceless LIBGL_ALWAYS_SOFTWARE=1 GALLIUM_DRIVER=llvmpipe

# The environment and pinning of a row's llvmpipe and meshshot runs.
lp_env() { if [ "$1" = 1 ]; then echo "env LP_NUM_THREADS=0 taskset -c 0"; else echo "env LP_NUM_THREADS=2"; fi; }
ms_pre() { if [ "$1" = 1 ]; then echo "taskset -c 0"; fi; }

# record ROW SIDE TURN SECONDS FASTEST LOAD FAULTS RSS STAGES
record() { printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$@" >>"$TSV"; }

# ms_frame ROW TURN NAME THREADS: one `meshshot bench` turn.
ms_frame() {
    local row=$1 turn=$2 name=$3 threads=$4 l raw="$OUT/raw/$1.meshshot.$2.json"
    l=$(load)
    # shellcheck disable=SC2046
    $(ms_pre "$threads") "$MESHSHOT" bench --threads "$threads" --repeat "$MS_REPEAT" \
        --only "=$name" --json >"$raw" 2>/dev/null
    python3 - "$raw" "$row" "$turn" "$l" >>"$TSV" <<'PY'
import json, sys
raw, row, turn, load = sys.argv[1:]
r = json.load(open(raw))[0]
st = " + ".join(f"{k} {v * 1e3:.1f}" for k, v in r["stages_s"].items())
print(f"{row}\tmeshshot\t{turn}\t{r['frame_s']:.6f}\t{r['fastest_frame_s']:.6f}\t{load}\t-\t-\t{st}")
PY
    log "  $row turn $turn meshshot $(tail -1 "$TSV" | cut -f4,9) (load $l)"
}

# lp_frame ROW TURN FILE SIZE THREADS: one peer_llvmpipe.py turn.
lp_frame() {
    local row=$1 turn=$2 file=$3 size=$4 threads=$5 l line
    l=$(load)
    # shellcheck disable=SC2046
    line=$($(lp_env "$threads") "$PY" "$PEERS/peer_llvmpipe.py" "$file" --size "$size" --frames "$FRAMES")
    echo "$line" >"$OUT/raw/$row.llvmpipe.$turn.txt"
    local f fm d rb
    f=$(echo "$line" | tr ' ' '\n' | sed -n 's/^frame_s=//p')
    fm=$(echo "$line" | tr ' ' '\n' | sed -n 's/^frame_min_s=//p')
    d=$(echo "$line" | tr ' ' '\n' | sed -n 's/^draw_s=//p')
    rb=$(echo "$line" | tr ' ' '\n' | sed -n 's/^readback_s=//p')
    record "$row" llvmpipe "$turn" "$f" "$fm" "$l" - - "draw $d + readback $rb"
    log "  $row turn $turn llvmpipe $f (load $l)"
}

# timed ROW SIDE TURN CMD...: one whole process under /usr/bin/time -v (wall from `date`).
timed() {
    local row=$1 side=$2 turn=$3 l t0 t1 raw="$OUT/raw/$1.$2.$3.txt"
    shift 3
    l=$(load)
    t0=$(now)
    /usr/bin/time -v "$@" >"$raw" 2>&1
    t1=$(now)
    local s faults rss stages
    s=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.6f", b - a }')
    faults=$(sed -n 's/.*Minor (reclaiming a frame) page faults: //p' "$raw")
    rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$raw")
    stages=$(sed -n 's/^stats: read/read/p' "$raw" | head -1)
    [ -n "$stages" ] || stages=$(tr ' ' '\n' <"$raw" | grep -E '^(ctx|load|prep|compile|upload|first_frame|png)_s=' | tr '\n' ' ')
    record "$row" "$side" "$turn" "$s" "$s" "$l" "$faults" "$rss" "$stages"
    log "  $row turn $turn $side ${s}s, $faults faults, $rss KB (load $l)"
}

# frame_row KEY NAME FILE SIZE THREADS: TURNS alternated turns of a frame-time row.
frame_row() {
    local key=$1 name=$2 file=$3 size=$4 threads=$5 t
    want "$key" || return 0
    log "$key ($name, $threads thread(s))"
    for t in $(seq "$TURNS"); do
        if [ $((t % 2)) = 1 ]; then
            ms_frame "$key" "$t" "$name" "$threads"
            lp_frame "$key" "$t" "$file" "$size" "$threads"
        else
            lp_frame "$key" "$t" "$file" "$size" "$threads"
            ms_frame "$key" "$t" "$name" "$threads"
        fi
    done
}

# process_row KEY FILE THREADS: TURNS alternated whole processes on each side.
process_row() {
    local key=$1 file=$2 threads=$3 t png
    want "$key" || return 0
    log "$key (whole processes, $threads thread(s))"
    png=$(mktemp /tmp/bench_llvmpipe_XXXXXX.png)
    local ms lp
    # shellcheck disable=SC2206
    ms=($(ms_pre "$threads") "$MESHSHOT" course 1e --edition 2016 --threads "$threads" --stats
        --input "$file" -o "$png")
    # shellcheck disable=SC2206
    lp=($(lp_env "$threads") "$PY" "$PEERS/peer_llvmpipe.py" "$file" --size 1000 --frames 0 --png "$png")
    for t in $(seq "$TURNS"); do
        if [ $((t % 2)) = 1 ]; then
            timed "$key" meshshot "$t" "${ms[@]}"
            timed "$key" llvmpipe "$t" "${lp[@]}"
        else
            timed "$key" llvmpipe "$t" "${lp[@]}"
            timed "$key" meshshot "$t" "${ms[@]}"
        fi
    done
    rm -f "$png"
}

{
    echo "date=$(date -u +%Y-%m-%dT%H:%M:%SZ)"
    echo "meshshot=$MESHSHOT ($("$MESHSHOT" --version 2>/dev/null || true))"
    echo "commit=$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)"
    echo "cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores"
    echo "turns=$TURNS frames=$FRAMES ms_repeat=$MS_REPEAT"
    echo "load_start=$(cut -d' ' -f1-3 /proc/loadavg)"
} >"$OUT/run.txt"
printf 'row\tside\tturn\tseconds\tfastest_s\tload\tminor_faults\tpeak_rss_kb\tstages\n' >"$TSV"

M=$MESHES
frame_row torus_10k "torus 10k" "$M/torus_10k_binary.vtk" 1000 2
frame_row torus_100k "torus 100k" "$M/torus_100k_binary.vtk" 1000 2
frame_row torus_1m "torus 1M" "$M/torus_1m_binary.vtk" 1000 2
frame_row torus_4m "torus 4M" "$M/torus_4m_binary.vtk" 1000 2
frame_row torus_1m_4000 "torus 1M 4000x4000" "$M/torus_1m_binary.vtk" 4000 2
frame_row heightfield_1m "heightfield 1M" "$M/heightfield_1m_binary.vtk" 1000 2
frame_row torus_1m_1core "torus 1M" "$M/torus_1m_binary.vtk" 1000 1
frame_row torus_10k_1core "torus 10k" "$M/torus_10k_binary.vtk" 1000 1
process_row process_torus_4m "$M/torus_4m_binary.vtk" 2
process_row process_torus_4m_1core "$M/torus_4m_binary.vtk" 1
echo "load_end=$(cut -d' ' -f1-3 /proc/loadavg)" >>"$OUT/run.txt"

python3 - "$TSV" >"$OUT/summary.md" <<'PY'
import csv, statistics as st, sys
rows, order = {}, []
for r in csv.DictReader(open(sys.argv[1]), delimiter="\t"):
    if r["row"] not in rows:
        order.append(r["row"])
    rows.setdefault(r["row"], {}).setdefault(r["side"], {})[int(r["turn"])] = r
print("| row | meshshot ms (median; turns) | llvmpipe ms (median; turns) | ratio | per-turn ratios | load | faults M / L | peak MB M / L |")
print("|---|---|---|---:|---|---|---|---|")
for key in order:
    m, l = rows[key].get("meshshot", {}), rows[key].get("llvmpipe", {})
    ms = [float(m[t]["seconds"]) for t in sorted(m)]
    ls = [float(l[t]["seconds"]) for t in sorted(l)]
    turns = sorted(set(m) & set(l))
    per = [float(l[t]["seconds"]) / float(m[t]["seconds"]) for t in turns]
    loads = [float(x["load"]) for x in list(m.values()) + list(l.values())]
    fmt = lambda v: ", ".join(f"{x * 1e3:.1f}" for x in v)
    def mem(side, col, scale):
        v = [float(x[col]) for x in side.values() if x[col] != "-"]
        return f"{st.median(v) / scale:.0f}" if v else "-"
    faults = f"{mem(m, 'minor_faults', 1)} / {mem(l, 'minor_faults', 1)}"
    peak = f"{mem(m, 'peak_rss_kb', 1024)} / {mem(l, 'peak_rss_kb', 1024)}"
    print(f"| {key} | {st.median(ms) * 1e3:.1f} ({fmt(ms)}) | {st.median(ls) * 1e3:.1f} ({fmt(ls)}) "
          f"| {st.median(ls) / st.median(ms):.2f}x | {', '.join(f'{x:.2f}' for x in per)} "
          f"| {min(loads):.1f}-{max(loads):.1f} | {faults} | {peak} |")
PY
cat "$OUT/run.txt" "$OUT/summary.md"
