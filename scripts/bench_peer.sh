#!/usr/bin/env bash
# Sets up and runs the Mesa llvmpipe peer (../shared/peers) on meshshot's standard workloads,
# optionally interleaved with meshshot's own runs of the same workload (back to back).
#
# In:  the peer scripts in ../shared/peers (referenced in place, never copied); with MESHSHOT=BIN,
#      a meshshot binary.
# Out: a key=value file (default /tmp/peer_llvmpipe.txt) for `meshshot bench --peer FILE`:
#        <workload>.frame_s        median clear+draw+readback of FRAMES frames, LP_NUM_THREADS=2
#        <workload>.<key>          every other figure peer_llvmpipe.py printed (load_s, draw_s,
#                                  frame_min_s, covered_px, renderer, ...)
#        <workload>.process_s      median wall clock over PROCESS_RUNS runs of a whole
#                                  `python peer_llvmpipe.py FILE --frames 0 --png OUT` process
#                                  (start-up + load + one frame + PNG); process_min_s the fastest
#        torus_1m_1core.*          torus 1M at LP_NUM_THREADS=0 under `taskset -c 0` (one core)
#      With MESHSHOT=BIN, also OUT with .txt replaced by .meshshot.md: right after each peer
#      workload, `BIN bench --markdown` rows of the same workload (2 threads; 1 thread pinned to
#      core 0 for torus_1m_1core) with llvmpipe's figures and the ratios, and the median wall clock
#      of PROCESS_RUNS whole `BIN course 1e` processes on the same torus 1M file (in
#      OUT with .txt replaced by .meshshot.process.txt: <key>.meshshot_process_s, ..._min_s).
#
# Steps: apt-get install of the Mesa EGL/DRI packages (when missing), a venv under /tmp with
# ../shared/peers/requirements.txt, gen_mesh.py for the binary meshes, then the peer per workload.
#
# usage: scripts/bench_peer.sh [OUT_FILE]
#   env: PEERS (peer dir), VENV (/tmp/peer-venv), MESHES (/tmp/meshes), FRAMES (10),
#        PROCESS_RUNS (3), ONLY (space-separated workload keys, e.g. "torus_1m torus_4m"),
#        SKIP_SETUP=1 (assume all is installed), MESHSHOT (meshshot binary: interleave its runs),
#        MS_REPEAT (7: meshshot's --repeat), PASSES (1; with N > 1 every file gets .passI before
#        its extension, the last pass's figures are copied to OUT_FILE, and with MESHSHOT a
#        summary, OUT with .txt replaced by .summary.md, gives each row's median over passes)
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(dirname "$HERE")
PEERS=${PEERS:-$ROOT/../shared/peers}
PEERS=$(cd "$PEERS" && pwd)
VENV=${VENV:-/tmp/peer-venv}
MESHES=${MESHES:-/tmp/meshes}
FRAMES=${FRAMES:-10}
PROCESS_RUNS=${PROCESS_RUNS:-3}
ONLY=${ONLY:-}
MESHSHOT=${MESHSHOT:-}
MS_REPEAT=${MS_REPEAT:-7}
OUT=${1:-/tmp/peer_llvmpipe.txt}
MD="${OUT%.txt}.meshshot.md"
PY="$VENV/bin/python"
mkdir -p "$(dirname "$OUT")"

log() { echo "[bench_peer] $*" >&2; }

setup() {
    local pkgs=(libegl-mesa0 libgl1-mesa-dri libegl1)
    if ! dpkg -s "${pkgs[@]}" >/dev/null 2>&1; then
        log "installing ${pkgs[*]}"
        apt-get update
        DEBIAN_FRONTEND=noninteractive apt-get install -y "${pkgs[@]}"
    fi
    if ! "$PY" -c 'import numpy, moderngl, glcontext, PIL' >/dev/null 2>&1; then
        log "creating $VENV"
        python3 -m venv "$VENV"
        "$VENV/bin/pip" install --quiet -r "$PEERS/requirements.txt"
    fi
    mkdir -p "$MESHES"
    local s
    for s in 10k 100k 1m 4m; do
        if [ ! -s "$MESHES/torus_${s}_binary.vtk" ]; then
            "$PY" "$PEERS/gen_mesh.py" --outdir "$MESHES" --shape torus --sizes "$s" --formats binary
        fi
    done
    if [ ! -s "$MESHES/heightfield_1m_binary.vtk" ]; then
        "$PY" "$PEERS/gen_mesh.py" --outdir "$MESHES" --shape heightfield --sizes 1m --formats binary
    fi
}

export EGL_PLATFORM=surfaceless LIBGL_ALWAYS_SOFTWARE=1 GALLIUM_DRIVER=llvmpipe

# Turns the peer's one line into "<key>.<name>=<value>" lines (numeric figures and the renderer).
emit() {
    local key=$1 line=$2
    echo "$line" | tr ' ' '\n' | grep -E '^[a-z_]+_s=|^covered_px=|^lp_threads=|^tris=' \
        | sed "s/^/$key./"
    echo "$line" | sed -n 's/.*renderer="\([^"]*\)".*/'"$key"'.renderer=\1/p'
}

# wall CMD...: runs CMD PROCESS_RUNS times; prints "median min" of the wall clock in seconds.
wall() {
    local t0 t1 times=()
    for _ in $(seq "$PROCESS_RUNS"); do
        t0=$(date +%s.%N)
        "$@" >/dev/null 2>&1
        t1=$(date +%s.%N)
        times+=("$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.4f", b - a }')")
    done
    printf '%s\n' "${times[@]}" | sort -g | awk '{ v[NR] = $1 }
        END { m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2; printf "%.4f %.4f\n", m, v[1] }'
}

# meshshot THREADS NAME...: meshshot's rows of the named workloads, against the figures so far.
meshshot() {
    [ -n "$MESHSHOT" ] || return 0
    local threads=$1 pre=()
    shift
    if [ "$threads" = 1 ]; then pre=(taskset -c 0); fi
    local only=() n
    for n in "$@"; do only+=(--only "=$n"); done
    log "  meshshot --threads $threads ${*}"
    "${pre[@]}" "$MESHSHOT" bench --threads "$threads" --repeat "$MS_REPEAT" "${only[@]}" \
        --peer "$OUT" --markdown 2>/dev/null | grep '^| ' | grep -v '^| workload ' >>"$MD"
}

# meshshot_process THREADS: whole `meshshot course 1e` processes on torus 1M.
meshshot_process() {
    [ -n "$MESHSHOT" ] || return 0
    local threads=$1 pre=() png key=torus_1m
    if [ "$threads" = 1 ]; then pre=(taskset -c 0) key=torus_1m_1core; fi
    png=$(mktemp /tmp/meshshot_XXXXXX.png)
    local r
    r=$(wall "${pre[@]}" "$MESHSHOT" course 1e --edition 2016 --threads "$threads" \
        --input "$MESHES/torus_1m_binary.vtk" -o "$png")
    rm -f "$png"
    {
        echo "$key.meshshot_process_s=${r% *}"
        echo "$key.meshshot_process_min_s=${r#* }"
    } >>"${MD%.md}.process.txt"
    log "  meshshot course 1e process (median min): $r"
}

# want KEY: whether ONLY selects the workload.
want() { [ -z "$ONLY" ] || [[ " $ONLY " == *" $1 "* ]]; }

# run KEY FILE SIZE [single]: timed frames, then PROCESS_RUNS whole processes with PNG output.
run() {
    local key=$1 file=$2 size=$3 mode=${4:-}
    local pre=(env LP_NUM_THREADS=2)
    if [ "$mode" = single ]; then pre=(env LP_NUM_THREADS=0 taskset -c 0); fi
    log "$key: $(basename "$file") at ${size}x${size} (${pre[*]})"
    local line
    line=$("${pre[@]}" "$PY" "$PEERS/peer_llvmpipe.py" "$file" --size "$size" --frames "$FRAMES")
    log "  $line"
    emit "$key" "$line" >>"$OUT"
    local png r
    png=$(mktemp /tmp/peer_XXXXXX.png)
    r=$(wall "${pre[@]}" "$PY" "$PEERS/peer_llvmpipe.py" "$file" --size "$size" --frames 0 --png "$png")
    rm -f "$png"
    echo "$key.process_s=${r% *}" >>"$OUT"
    echo "$key.process_min_s=${r#* }" >>"$OUT"
}

if [ "${SKIP_SETUP:-0}" != 1 ]; then setup; fi

# one_pass: every selected workload once, the peer's figures into $OUT, meshshot's rows into $MD.
one_pass() {
    {
        echo "# llvmpipe figures from scripts/bench_peer.sh"
        echo "date=$(date -u +%Y-%m-%dT%H:%M:%SZ)"
        echo "cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)"
        echo "frames=$FRAMES"
        echo "load_before=$(cut -d' ' -f1 /proc/loadavg)"
    } >"$OUT"
    if [ -n "$MESHSHOT" ]; then
        {
            echo "| workload | triangles | size | threads | meshshot ms | stages ms | llvmpipe ms | ratio | ratio, fastest runs |"
            echo "|---|---:|---|---:|---:|---|---:|---:|---:|"
        } >"$MD"
        : >"${MD%.md}.process.txt"
    fi
    if want torus_10k; then
        run torus_10k "$MESHES/torus_10k_binary.vtk" 1000
        meshshot 2 "torus 10k"
    fi
    if want torus_100k; then
        run torus_100k "$MESHES/torus_100k_binary.vtk" 1000
        meshshot 2 "torus 100k"
    fi
    if want torus_1m; then
        run torus_1m "$MESHES/torus_1m_binary.vtk" 1000
        meshshot 2 "torus 1M" "whole process torus 1M"
        meshshot_process 2
    fi
    if want torus_4m; then
        run torus_4m "$MESHES/torus_4m_binary.vtk" 1000
        meshshot 2 "torus 4M"
    fi
    if want torus_1m_4000; then
        run torus_1m_4000 "$MESHES/torus_1m_binary.vtk" 4000
        meshshot 2 "torus 1M 4000x4000"
    fi
    if want heightfield_1m; then
        run heightfield_1m "$MESHES/heightfield_1m_binary.vtk" 1000
        meshshot 2 "heightfield 1M"
    fi
    if want torus_1m_1core; then
        run torus_1m_1core "$MESHES/torus_1m_binary.vtk" 1000 single
        meshshot 1 "torus 1M" "whole process torus 1M"
        meshshot_process 1
    fi
    echo "load_after=$(cut -d' ' -f1 /proc/loadavg)" >>"$OUT"
    log "wrote $OUT${MESHSHOT:+ and $MD}"
}

# summary BASE N: the median over passes of each row's times and ratios, with the ratio's range.
summary() {
    "$PY" - "$1" "$2" <<'PY'
import statistics as st, sys
base, n = sys.argv[1], int(sys.argv[2])
rows, order, proc = {}, [], {}
for i in range(1, n + 1):
    for line in open(f"{base}.pass{i}.meshshot.md"):
        c = [x.strip() for x in line.strip().strip("|").split("|")]
        if len(c) != 9 or c[0] == "workload" or c[0].startswith("---"):
            continue
        key = (c[0], c[3])
        if key not in rows:
            order.append(key)
        rows.setdefault(key, []).append(c)
    for line in open(f"{base}.pass{i}.meshshot.process.txt"):
        k, v = line.strip().split("=")
        proc.setdefault(k, []).append(float(v))
    for line in open(f"{base}.pass{i}.txt"):
        if ".process_s=" in line or ".process_min_s=" in line:
            k, v = line.strip().split("=")
            proc.setdefault("llvmpipe:" + k, []).append(float(v))
num = lambda s: float(s.rstrip("x")) if s not in ("-", "") else None
med = lambda v: st.median(v) if v else None
fmt = lambda v, f: "-" if v is None else f.format(v)
print(f"Median of {n} passes (each pass: llvmpipe, then meshshot, per workload); range = lowest to highest pass.\n")
print("| workload | triangles | size | threads | meshshot ms | meshshot stages ms | llvmpipe ms | ratio | ratio range | ratio, fastest runs |")
print("|---|---:|---|---:|---:|---|---:|---:|---|---:|")
for key in order:
    rs = rows[key]
    ms = med([num(r[4]) for r in rs])
    lp = med([num(r[6]) for r in rs if num(r[6]) is not None])
    ra = [num(r[7]) for r in rs if num(r[7]) is not None]
    rf = [num(r[8]) for r in rs if num(r[8]) is not None]
    rng = f"{min(ra):.2f}-{max(ra):.2f}x" if ra else "-"
    names = [p.rsplit(" ", 1)[0] for p in rs[0][5].split(" + ")]
    stages = " + ".join(
        f"{nm} {st.median(float(dict(p.rsplit(' ', 1) for p in r[5].split(' + '))[nm]) for r in rs):.1f}"
        for nm in names)
    print(f"| {key[0]} | {rs[0][1]} | {rs[0][2]} | {key[1]} | {fmt(ms, '{:.1f}')} | {stages} | {fmt(lp, '{:.1f}')} "
          f"| {fmt(med(ra), '{:.2f}x')} | {rng} | {fmt(med(rf), '{:.2f}x')} |")
for k in ("torus_1m", "torus_1m_1core"):
    m, l = med(proc.get(f"{k}.meshshot_process_s", [])), med(proc.get(f"llvmpipe:{k}.process_s", []))
    if m and l:
        t = "1 thread, pinned" if k.endswith("1core") else "2 threads"
        print(f"\nWhole process, `meshshot course 1e` vs `python peer_llvmpipe.py --frames 0 --png` on "
              f"torus 1M ({t}): meshshot {m * 1e3:.0f} ms, llvmpipe {l * 1e3:.0f} ms, ratio {l / m:.2f}x "
              f"(medians over {n} passes of each pass's median process).")
PY
}

PASSES=${PASSES:-1}
if [ "$PASSES" -le 1 ]; then
    one_pass
    cat "$OUT"
    if [ -n "$MESHSHOT" ]; then cat "$MD" "${MD%.md}.process.txt"; fi
else
    BASE=${OUT%.txt}
    for i in $(seq "$PASSES"); do
        log "pass $i of $PASSES"
        OUT="$BASE.pass$i.txt"
        MD="$BASE.pass$i.meshshot.md"
        one_pass
    done
    cp "$OUT" "$BASE.txt"
    if [ -n "$MESHSHOT" ]; then
        summary "$BASE" "$PASSES" >"$BASE.summary.md"
        log "wrote $BASE.summary.md"
        cat "$BASE.summary.md"
    fi
fi
